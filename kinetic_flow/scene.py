"""The scene: a frozen, validated description of one simulation.

A :class:`Scene` is composed of small frozen dataclasses (hopper, intruder,
grains, inflow, model, window, mesh, numerics; defined in
``kinetic_flow.scene_sections`` and re-exported here).  It is validated on
construction, loaded from TOML (:func:`load_scene`, :meth:`Scene.from_dict`),
written back exactly (:func:`dump_scene`) and changed with
:func:`dataclasses.replace` (or :meth:`Scene.with_` for nested keys).

Units are SI unless a field's docstring says "units of R".

Coordinates: x horizontal, y vertically up; the hopper spans
``-width/2 <= x <= width/2`` and ``-height <= y <= 0`` with the reservoir exit at
``y = 0``.  The intruder's centre of mass lies ``h`` below the reservoir exit.

Notes
-----
The feed is given as a number flux ``Q`` [1]_ (grains per m² of horizontal
cross-section per second; the paper's 400 cm⁻² s⁻¹ is ``4e6``).  In free fall
the solid volume fraction at speed ``v`` is

.. math:: \\phi(v) = Q\\,\\frac{\\pi d^3}{6}\\,\\frac{1}{v},

so at the intruder (``v0 = sqrt(2 g h) = 3.34 m/s``) the default feed gives
``phi ≈ 0.017``; at the top of the default window (slower grains) about 0.02.
The paper's φ_d ≈ 0.03 was read from images, which see the projection through
the 1.25 cm cell.

References
----------
.. [1] Karim & Corwin, main text (setup paragraph) and supplement Eq. (S2).
"""
from __future__ import annotations

import dataclasses
import functools
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .io import read_text
from .scene_sections import (_SECTIONS, RESOLUTIONS, Grains, Hopper, Inflow, Intruder, MeshSpec, Model,
                             Numerics, Window)

__all__ = [
    "Hopper", "Intruder", "Grains", "Inflow", "Model", "Window", "MeshSpec", "Numerics",
    "Scene", "load_scene", "parse_scene", "dump_scene", "default_scene", "RESOLUTIONS", "G",
]

G = 9.81  # m/s², standard gravity used throughout


@dataclass(frozen=True)
class Scene:
    """A complete, validated scene.  See the module docstring for conventions."""
    hopper: Hopper = field(default_factory=Hopper)
    intruder: Intruder = field(default_factory=Intruder)
    grains: Grains = field(default_factory=Grains)
    inflow: Inflow = field(default_factory=Inflow)
    model: Model = field(default_factory=Model)
    window: Window = field(default_factory=Window)
    mesh: MeshSpec = field(default_factory=MeshSpec)
    numerics: Numerics = field(default_factory=Numerics)
    name: str = "default"

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name: expected a non-empty string, got {self.name!r}")
        for key, cls in _SECTIONS.items():
            if not isinstance(getattr(self, key), cls):
                raise ValueError(f"{key}: expected a {cls.__name__}, got {getattr(self, key)!r}")
        self._check_fit()
        self._check_friction()

    # -- derived quantities ------------------------------------------------
    @property
    def v0(self) -> float:
        """Free-fall speed at the intruder's centre of mass, sqrt(v_in² + 2 g h) (m/s)."""
        return math.sqrt(self.inflow.exit_speed ** 2 + 2 * G * self.intruder.h)

    def free_fall_speed(self, y):
        """Free-fall speed at height ``y`` (m, y = 0 at the reservoir exit, negative below)."""
        import numpy as np
        return np.sqrt(self.inflow.exit_speed ** 2 + 2 * G * np.maximum(-np.asarray(y, float), 0.0))

    @property
    def inflow_temperature(self) -> float:
        """Granular temperature theta of the stream entering the window top (m²/s²)."""
        v = float(self.free_fall_speed(self.window_box[3]))
        return self.inflow.temperature_ratio * v * v

    def free_fall_fraction(self, y):
        """Free-fall solid fraction at height ``y`` from the number flux (see Notes of the module)."""
        vol = math.pi * self.grains.diameter ** 3 / 6
        return self.inflow.number_flux * vol / self.free_fall_speed(y)

    @property
    def corner(self) -> tuple[float, float]:
        """Hopper coordinates (m) of the intruder's corner (x = 0, y = 0 of the geometry)."""
        from .intruders import build_shape
        shape = build_shape(self.intruder)
        R = self.intruder.R
        xs = shape.outline(0.05)[:, 0]
        x0 = self.intruder.x_center - R * 0.5 * (xs.min() + xs.max())
        return (float(x0), float(-self.intruder.h - R * shape.centroid[1]))

    @property
    def window_box(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the computational window in hopper coordinates (m)."""
        x0, y0 = self.corner
        R = self.intruder.R
        return (-self.window.half_width, self.window.half_width,
                y0 - self.window.below * R, y0 + self.window.above * R)

    def _check_friction(self):
        # grains.friction is used only by a closure that takes it (the sphere closure), like
        # model.gamma by ideal_gas; solver.setup.closure_for passes it by the same rule
        from .closures import closure_parameters
        if self.grains.friction == 0.0 or "friction" not in closure_parameters(self.model.closure):
            return
        from .closures.spheres import effective_restitution
        try:
            effective_restitution(self.grains.restitution, self.grains.friction)
        except ValueError as exc:   # the closure's message starts with its parameter's name
            raise ValueError(f"grains.{exc}") from None

    def _check_fit(self):
        hop, R = self.hopper, self.intruder.R
        clear = 5 * self.grains.diameter
        x0, y0 = self.corner
        from .intruders import build_shape
        pts = build_shape(self.intruder).outline(0.05) * R + [x0, y0]
        if self.grains.diameter >= R:
            raise ValueError(f"grains.diameter: {self.grains.diameter!r} must be much smaller than intruder.R")
        span = float(pts[:, 0].max() - pts[:, 0].min())
        if span > hop.width - 2 * clear:
            raise ValueError(f"intruder.R: {R!r} makes the intruder {span:.4g} m wide, which does not fit the "
                             f"hopper width {hop.width!r} m with clearance {clear:.3g} m on both sides")
        if pts[:, 0].min() < -hop.width / 2 + clear or pts[:, 0].max() > hop.width / 2 - clear:
            raise ValueError(
                f"intruder.x_center: with {self.intruder.x_center!r} the intruder (x from "
                f"{pts[:, 0].min():.4g} to {pts[:, 0].max():.4g} m) "
                f"does not fit inside the hopper (|x| <= {hop.width / 2:.4g} m) with clearance {clear:.3g} m")
        if self.window.half_width > hop.width / 2:
            raise ValueError(f"window.half_width: {self.window.half_width!r} exceeds half the hopper width "
                             f"{hop.width / 2!r}")
        if pts[:, 0].min() < -self.window.half_width + clear or pts[:, 0].max() > self.window.half_width - clear:
            raise ValueError(f"window.half_width: window ({self.window.half_width!r} m) does not contain "
                             "the intruder with clearance")
        xmin, xmax, ymin, ymax = self.window_box
        if ymax > 0 or ymin < -hop.height:
            raise ValueError(f"window.above/below: above = {self.window.above!r} R, below = "
                             f"{self.window.below!r} R give window y in [{ymin:.4g}, {ymax:.4g}] m, which "
                             f"leaves the hopper [{-hop.height:.4g}, 0] (check intruder.h = {self.intruder.h!r})")
        if pts[:, 1].max() > ymax - clear:
            raise ValueError(f"window.above: {self.window.above!r} R does not clear the intruder top")
        phi = float(self.free_fall_fraction(ymax))
        if phi >= self.model.friction_onset:
            raise ValueError(f"inflow.number_flux: {self.inflow.number_flux!r} gives free-fall fraction "
                             f"{phi:.3g} at the window top, which is not dilute "
                             f"(>= model.friction_onset {self.model.friction_onset})")

    # -- dict / TOML -------------------------------------------------------
    def to_dict(self) -> dict:
        out = {"name": self.name}
        for key in _SECTIONS:
            out[key] = dataclasses.asdict(getattr(self, key))
        return out

    @classmethod
    def from_dict(cls, data: dict, *, base: "Scene | None" = None) -> "Scene":
        """Build a scene from a nested dict; missing keys take ``base``'s values (default: :func:`default_scene`)."""
        if not isinstance(data, dict):
            raise ValueError(f"scene: expected a table, got {type(data).__name__}")
        base = base or default_scene()
        kwargs = {}
        for key, val in data.items():
            if key == "name":
                kwargs["name"] = val
                continue
            if key not in _SECTIONS:
                raise ValueError(f"{key}: unknown section (known: name, {', '.join(_SECTIONS)})")
            if not isinstance(val, dict):
                raise ValueError(f"{key}: expected a table, got {val!r}")
            cls_ = _SECTIONS[key]
            known = {f.name for f in dataclasses.fields(cls_)}
            for k in val:
                if k not in known:
                    raise ValueError(f"{key}.{k}: unknown key (known: {', '.join(sorted(known))})")
            kwargs[key] = dataclasses.replace(getattr(base, key), **val)
        return dataclasses.replace(base, **kwargs)

    def with_(self, **dotted) -> "Scene":
        """Copy with nested keys replaced: ``scene.with_(**{"intruder.n": 1.0})``."""
        data: dict = {}
        for k, v in dotted.items():
            sec, _, key = k.partition(".")
            data.setdefault(sec, {})[key] = v
        return Scene.from_dict(data, base=self)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    raise TypeError(f"cannot write {v!r} to TOML")


def dump_scene(scene: Scene) -> str:
    """The scene as TOML text; ``load_scene`` of it gives an equal scene."""
    d = scene.to_dict()
    lines = [f"name = {_toml_value(d.pop('name'))}"]
    for sec, vals in d.items():
        lines += ["", f"[{sec}]"] + [f"{k} = {_toml_value(v)}" for k, v in vals.items()]
    return "\n".join(lines) + "\n"


def parse_scene(text: str, source: str = "<string>") -> Scene:
    """Parse TOML text into a scene; syntax errors name the source and line."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{source}: TOML syntax error: {exc}") from None
    try:
        return Scene.from_dict(data)
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None


def load_scene(path: str | Path) -> Scene:
    """Load a scene from a TOML file (missing keys take the embedded defaults, :func:`default_scene`)."""
    path = Path(path)
    text = read_text(path, "scene file")
    return parse_scene(text, str(path))


def default_scene() -> Scene:
    """The embedded default scene (the paper's standard setup, n = 2): ``data/default.toml`` with the
    calibrated values of ``data/calibration.toml`` applied (:mod:`kinetic_flow.calibration`).

    Built once per process (scenes are immutable).
    """
    return _default_scene()


@functools.lru_cache(maxsize=1)
def _default_scene() -> Scene:
    from importlib.resources import files

    from .calibration import load_calibration

    text = files("kinetic_flow").joinpath("data/default.toml").read_text()
    try:
        base = Scene.from_dict(tomllib.loads(text), base=Scene())
    except (tomllib.TOMLDecodeError, ValueError) as exc:
        raise ValueError(f"default.toml: {exc}") from None
    cal = load_calibration()
    try:
        return base.with_(**cal.values)
    except ValueError as exc:
        raise ValueError(f"{cal.source} [values]: {exc}") from None

