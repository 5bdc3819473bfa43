"""Scene sections: the eight frozen dataclasses of a scene and the validation of their fields.

Holds one frozen dataclass per TOML table of a scene (:class:`Hopper`, :class:`Intruder`,
:class:`Grains`, :class:`Inflow`, :class:`Model`, :class:`Window`, :class:`MeshSpec`,
:class:`Numerics`), the field helpers that attach bounds and choices as field metadata, the
``_Section`` mixin that checks every field's type and bounds from that metadata on
construction (errors name the offending ``section.key`` and value), the resolution factors
:data:`RESOLUTIONS` and the registry ``_SECTIONS`` (table name -> section class).
:mod:`kinetic_flow.scene` composes the sections into a ``Scene`` and re-exports them; its
docstring gives the units and coordinates.
"""
from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass, field

__all__ = ["Hopper", "Intruder", "Grains", "Inflow", "Model", "Window", "MeshSpec", "Numerics", "RESOLUTIONS"]

RESOLUTIONS = {"xcoarse": 2.0 * 2.0 ** 0.5, "coarse": 2.0, "default": 1.0, "fine": 0.5}
_BCS = ("slip", "noslip", "johnson_jackson")


def _f(default, *, lo=None, hi=None, lo_open=False, hi_open=False, finite=True, doc=""):
    """A float field with bounds metadata used by the validator."""
    return field(default=default, metadata=dict(lo=lo, hi=hi, lo_open=lo_open,
                                                hi_open=hi_open, finite=finite, doc=doc))


def _choice(default, choices, doc=""):
    return field(default=default, metadata=dict(choices=tuple(choices), doc=doc))


class _Section:
    """Mixin: type and bound checks driven by field metadata."""

    _section = ""

    def __post_init__(self):
        hints = typing.get_type_hints(type(self))
        for f in dataclasses.fields(self):
            key = f"{self._section}.{f.name}"
            val = getattr(self, f.name)
            typ = hints[f.name]
            if typ is float:
                if isinstance(val, bool) or not isinstance(val, (int, float)):
                    raise ValueError(f"{key}: expected a number, got {val!r} ({type(val).__name__})")
                val = float(val)
                object.__setattr__(self, f.name, val)
                md = f.metadata
                if math.isnan(val):
                    raise ValueError(f"{key}: must not be NaN, got {val!r}")
                if md.get("finite", True) and math.isinf(val):
                    raise ValueError(f"{key}: must be finite, got {val!r}")
                lo, hi = md.get("lo"), md.get("hi")
                if lo is not None and (val < lo or (md.get("lo_open") and val == lo)):
                    op = ">" if md.get("lo_open") else ">="
                    raise ValueError(f"{key}: must be {op} {lo}, got {val!r}")
                if hi is not None and (val > hi or (md.get("hi_open") and val == hi)):
                    op = "<" if md.get("hi_open") else "<="
                    raise ValueError(f"{key}: must be {op} {hi}, got {val!r}")
            elif typ is int:
                if isinstance(val, bool) or not isinstance(val, int):
                    raise ValueError(f"{key}: expected an integer, got {val!r}")
                lo, hi = f.metadata.get("lo"), f.metadata.get("hi")
                if lo is not None and val < lo:
                    raise ValueError(f"{key}: must be >= {lo}, got {val!r}")
                if hi is not None and val > hi:
                    raise ValueError(f"{key}: must be <= {hi}, got {val!r}")
            elif typ is bool:
                if not isinstance(val, bool):
                    raise ValueError(f"{key}: expected true or false, got {val!r}")
            elif typ is str:
                if not isinstance(val, str):
                    raise ValueError(f"{key}: expected a string, got {val!r}")
                choices = f.metadata.get("choices")
                if choices and val not in choices:
                    raise ValueError(f"{key}: must be one of {list(choices)}, got {val!r}")
        self._check()

    def _check(self):  # cross-field checks of a section
        pass


@dataclass(frozen=True)
class Hopper(_Section):
    """The quasi-2D hopper (m)."""
    _section = "hopper"
    width: float = _f(0.558, lo=0, lo_open=True, doc="inner width")
    height: float = _f(0.90, lo=0, lo_open=True, doc="height below the reservoir exit")
    depth: float = _f(0.0125, lo=0, lo_open=True, doc="cell depth (front to back plate), w_cell")


@dataclass(frozen=True)
class Intruder(_Section):
    """The intruder: a superdisk quadrant, a polygon from a file, or a random-feature shape."""
    _section = "intruder"
    shape: str = _choice("superdisk", ("superdisk", "polygon", "random"))
    n: float = _f(2.0, lo=0, finite=False, doc="superdisk exponent (inf = square)")
    R: float = _f(0.1016, lo=0, lo_open=True, doc="straight-edge length (m)")
    h: float = _f(0.57, lo=0, lo_open=True, doc="depth of the centre of mass below the reservoir (m)")
    x_center: float = _f(0.0, doc="x of the bounding-box centre (m; 0 = hopper centre line)")
    thickness: float = _f(0.05, lo=0, lo_open=True, hi=0.5, hi_open=True,
                          doc="leg thickness of the 'L' united with the superdisk for n < 1 (units of R)")
    outline_file: str = field(default="", metadata=dict(doc="CSV/JSON of outline points (units of R), shape = polygon"))
    seed: int = field(default=0, metadata=dict(lo=0, doc="seed of the random-feature generator"))

    def _check(self):
        if self.shape == "polygon" and not self.outline_file:
            raise ValueError("intruder.outline_file: required when intruder.shape = 'polygon'")


@dataclass(frozen=True)
class Grains(_Section):
    """The beads."""
    _section = "grains"
    diameter: float = _f(0.003, lo=0, lo_open=True, doc="bead diameter d (m)")
    density: float = _f(2500.0, lo=0, lo_open=True, doc="material density rho_p (kg/m³)")
    restitution: float = _f(0.9, lo=0, hi=1, lo_open=True, doc="normal restitution e")
    friction: float = _f(0.1, lo=0, doc="grain–grain sliding friction μ: the sphere closure's effective "
                                        "restitution in the cooling (Chialvo & Sundaresan 2013)")


@dataclass(frozen=True)
class Inflow(_Section):
    """The free-falling stream entering the window."""
    _section = "inflow"
    number_flux: float = _f(4.0e6, lo=0, lo_open=True, doc="feed Q, grains per m² per s (400 cm⁻² s⁻¹)")
    exit_speed: float = _f(0.0, lo=0, doc="grain speed at the reservoir exit (m/s); 0 gives v0 = sqrt(2 g h)")
    temperature_ratio: float = _f(1.0e-4, lo=0, lo_open=True, doc="inflow theta / v_in²")


@dataclass(frozen=True)
class Model(_Section):
    """Physical model choices (registries) and their constants."""
    _section = "model"
    closure: str = _choice("sphere", ("disk", "sphere", "haff", "ideal_gas"),
                           doc="kinetic closure (registry name): 2D disks, 3D spheres (Lun et al.), Haff, ideal gas")
    gamma: float = _f(2.0, lo=1, lo_open=True, doc="adiabatic index of the ideal_gas closure")
    nu_rcp: float = _f(0.82, lo=0, hi=1, lo_open=True, hi_open=True, doc="random close packing (disks)")
    frictional: str = _choice("johnson_jackson", ("none", "johnson_jackson"), doc="dense/frictional stress")
    friction_onset: float = _f(0.45, lo=0, hi=1, lo_open=True, hi_open=True, doc="nu_min of the frictional pressure")
    friction_angle: float = _f(28.5, lo=0, hi=90, hi_open=True, doc="internal friction angle (deg)")
    plate_friction: float = _f(0.1, lo=0, doc="effective Coulomb friction against the front/back plates mu_w")
    plate_pressure: str = _choice("total", ("frictional", "total"),
                                  doc="pressure in the plates' Coulomb law: frictional (contacts) or total")
    plate_knudsen: bool = field(default=False, metadata=dict(
        doc="cap the mean free path of the transport coefficients by the cell depth"))
    plate_restitution: float = _f(0.8, lo=0, hi=1, doc="grain–plate restitution e_w")
    wall_bc: str = _choice("slip", _BCS, doc="side walls boundary condition")
    intruder_bc: str = _choice("noslip", _BCS, doc="intruder boundary condition")
    specularity: float = _f(0.5, lo=0, hi=1, doc="Johnson–Jackson specularity phi'")
    wall_restitution: float = _f(0.9, lo=0, hi=1, doc="grain–wall restitution for Johnson–Jackson walls")
    gravity: bool = field(default=True, metadata=dict(doc="gravity on (off for verification)"))

    def _check(self):
        if self.closure == "sphere":
            if self.nu_rcp != 0.82:
                raise ValueError(f"model.nu_rcp: {self.nu_rcp!r} sets the disks' packing; the sphere closure "
                                 "diverges at its own 0.64 (kinetic_flow.closures.spheres.NU_RCP_SPHERES)")
            if self.plate_knudsen:
                raise ValueError("model.plate_knudsen: true uses the hard-disk mean free path; it is not "
                                 "available with model.closure = 'sphere'")


@dataclass(frozen=True)
class Window(_Section):
    """Computational window; upstream of it the stream is analytic free fall."""
    _section = "window"
    above: float = _f(2.5, lo=0, lo_open=True, doc="window top above the intruder corner (units of R)")
    below: float = _f(1.0, lo=0, lo_open=True, doc="window bottom below the intruder corner (units of R)")
    half_width: float = _f(0.279, lo=0, lo_open=True, doc="half width about the hopper centre line (m)")


@dataclass(frozen=True)
class MeshSpec(_Section):
    """Mesh-size field (sizes in units of R, before the resolution factor)."""
    _section = "mesh"
    size_intruder: float = _f(0.03, lo=0, lo_open=True, doc="element size on the intruder and shock band")
    size_far: float = _f(0.12, lo=0, lo_open=True, doc="element size far from the intruder")
    band: float = _f(1.6, lo=0, doc="height of the refined band above the intruder (units of R)")
    grading: float = _f(1.0, lo=0, lo_open=True, doc="distance over which size grows to size_far (units of R)")

    def _check(self):
        if self.size_far < self.size_intruder:
            raise ValueError(f"mesh.size_far: {self.size_far!r} must be >= mesh.size_intruder "
                             f"{self.size_intruder!r}")


@dataclass(frozen=True)
class Numerics(_Section):
    """Time stepping and steady-state control."""
    _section = "numerics"
    resolution: str = _choice("default", tuple(RESOLUTIONS))
    order: int = field(default=2, metadata=dict(lo=1, hi=2, doc="1: graph viscosity only; 2: convex limiting"))
    stepper: str = _choice("ssprk22", ("ssprk22", "ssprk33", "euler"),
                           doc="time stepper (registry name): ssprk22 (default since 0.6.0) has the "
                               "steady states of ssprk33 at 2/3 of its stages; ssprk33 for transients")
    high_order: str = _choice("gradient", ("gradient", "indicator"),
                              doc="high-order viscosity at order 2 (registry name, solver.high_order); "
                                  "before version 0.2.0 the only one was indicator")
    split: str = _choice("delta", ("lie", "delta"), doc=(
        "how the implicit viscous/conduction step joins the explicit part (registry name, "
        "solver.splits.SPLITS): lie, the step after the stages (steady states move by O(Δt) with "
        "the CFL number); delta, the parabolic rate at the step's start added to every stage and "
        "the implicit step solved for the change from that state (steady states independent of Δt "
        "but for the limiter's and the sources' splitting; the default since 0.10.0)"))
    source_split: str = _choice("stage", ("strang", "stage"), doc=(
        "how gravity, cooling and plate friction join the stages (registry name, "
        "solver.splits.SOURCE_SPLITS): strang, exact half steps before and after the stages "
        "(second order in time; a resting node holds only half the plate friction's deceleration); "
        "stage, after every forward-Euler stage with coefficients frozen at its input state, so "
        "that a steady state does not move with Δt through the sources (first order in time: for "
        "steady runs; the default since 0.10.0, with plate friction calibrated for it; strang for "
        "time-accurate runs)"))
    limiter_cfl: float = _f(0.9, lo=0, hi=1, doc=(
        "κ of the convex limiter: 0 limits each Runge–Kutta stage as it is (the limiting, and so a steady "
        "state, scales with Δt); κ in (0, 1] limits a virtual stage of κ times each node's admissible "
        "step and takes the stage's share of it (solver.limiter.ConvexLimiter.virtual_stage), so for "
        "cfl <= κ the limiting does not depend on Δt (0.9, the default since 0.10.0: a "
        "spatial-scheme parameter, the steady answers move with κ, not with cfl)"))
    cfl: float = _f(0.9, lo=0, lo_open=True, hi=1, doc="fraction of the admissible time step")
    stage_bound: str = _choice("shorten", ("restart", "shorten"), doc=(
        "what a later Runge–Kutta stage does at nodes where its IDP bound lies below the Δt in use "
        "(registry name, solver.simulation.STAGE_BOUNDS): restart, the whole step again with "
        "min(cfl, 0.98) of that bound there; shorten, with local time steps, that stage alone takes it "
        "(pseudo-time: a steady state of the rates is a fixed point whatever each stage's length; "
        "one global step still restarts; shorten is the default since 0.10.0: on the default scene the "
        "same answers to 1e-7 with 5 restarts instead of 1022, 0.83x the wall time in one pinned pair, "
        "reports, Version 0.10.0)"))
    local_time_stepping: bool = field(default=True, metadata=dict(
        doc="pseudo-time for steady scenes (the default since version 0.3.0); false: one global, "
            "time-accurate step"))
    coarse_levels: int = field(default=1, metadata=dict(
        lo=0, hi=3, doc="mesh sequencing: first run to steady on this many meshes, each twice as coarse, "
                        "and start from the last (solver.sequencing; 1 since version 0.3.0); "
                        "0: start from free fall"))
    acceleration: str = _choice("rre_drift", ("rre_drift", "rre", "none"),
                                doc="steady runs (local time steps): rre extrapolates the pseudo-time "
                                    "iterates where the residual, still above steady_tol, falls slowly and "
                                    "geometrically (solver.extrapolation; the default 0.6.0-0.10.2); "
                                    "rre_drift (the default since 0.11.0) also below steady_tol while the pile "
                                    "mass still drifts, restarting the stopping rule's window, and lets a few "
                                    "near-vacuum nodes keep their last iterate where a jump leaves the domain "
                                    "(reports, Version 0.11.0); none: plain iteration")
    wave_speed_sweeps: int = field(default=4, metadata=dict(
        lo=0, hi=16, doc="bracketing sweeps that tighten the guaranteed λ_max bound towards the exact "
                         "fastest wave speed, stopped within 1 % of it (solver.riemann); 0: the "
                         "one-shot bound (two-rarefaction / two-shock), as ryujin's Euler solver: a 4–9 % "
                         "cheaper stage, not a faster run (reports, Version 0.7.7)"))
    t_end: float = _f(6.0, lo=0, lo_open=True, doc=(
        "simulated-time limit (s); steady runs stop before it on the steady criterion (6 s since 0.10.0: "
        "with the Δt-free scheme n = 0's pile approaches its steady state slowly, steady at 3.04 s on the "
        "coarse mesh; reports, Version 0.9.6)"))
    steady_tol: float = _f(1e-3, lo=0, lo_open=True, doc=(
        "relative steady residual that stops the run; plain RRE (acceleration = rre) extrapolates only "
        "while the residual is above it, so 1e-4 also takes out the pile's slow drift: on the default scene "
        "the answers at their fixed point (the dense-zone area 0.56 % lower than with 1e-3) at 7-8 % "
        "more work, 29 % more node-steps in a warm convergence study (reports, Version 0.9.2); the default "
        "rre_drift also extrapolates the drift below it and stops with the area 0.29 % above the fixed point "
        "instead of 0.59 % (reports, Version 0.11.0)"))
    checkpoint_every: float = _f(60.0, lo=0, lo_open=True, doc="wall seconds between checkpoints")

    def _check(self):
        if 0.0 < self.limiter_cfl < self.cfl:
            raise ValueError(f"numerics.limiter_cfl: {self.limiter_cfl!r} is below numerics.cfl {self.cfl!r}; "
                             "the limiting is Δt-free only for steps up to limiter_cfl of the admissible one "
                             "(set it >= cfl, or 0 to limit each stage as it is)")


_SECTIONS = {"hopper": Hopper, "intruder": Intruder, "grains": Grains, "inflow": Inflow,
             "model": Model, "window": Window, "mesh": MeshSpec, "numerics": Numerics}
