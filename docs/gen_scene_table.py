"""Generate the scene-key table of docs/user-guide.md from the Scene dataclasses.

Every field of every scene section (kinetic_flow.scene) becomes one row
``| `section.key` | type | unit | default | allowed | meaning |``; the type,
default, bounds/choices and the meaning come from the dataclass fields and
their metadata, the unit from :data:`UNITS` below (the metadata has none).

Usage (from the repository root)::

    python docs/gen_scene_table.py            # print the table
    python docs/gen_scene_table.py --write    # replace the table in docs/user-guide.md
    python docs/gen_scene_table.py --check    # exit 1 if docs/user-guide.md is stale

The table sits between the markers ``<!-- scene-table:start -->`` and
``<!-- scene-table:end -->``.  tests/test_docs.py checks that every field is
documented and that no documented key is unknown.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import typing
from pathlib import Path

from kinetic_flow.scene import _SECTIONS  # noqa: PLC2701 - the registry of sections

START, END = "<!-- scene-table:start -->", "<!-- scene-table:end -->"
GUIDE = Path(__file__).with_name("user-guide.md")

#: Unit of every key ("-" for dimensionless, choices and flags).  A key missing
#: here is flagged "?" (and reported on stderr) so that a new field is noticed.
UNITS = {
    "hopper.width": "m", "hopper.height": "m", "hopper.depth": "m",
    "intruder.shape": "-", "intruder.n": "-", "intruder.R": "m", "intruder.h": "m",
    "intruder.x_center": "m", "intruder.thickness": "R", "intruder.outline_file": "path",
    "intruder.seed": "-",
    "grains.diameter": "m", "grains.density": "kg/m³", "grains.restitution": "-", "grains.friction": "-",
    "inflow.number_flux": "m⁻² s⁻¹", "inflow.exit_speed": "m/s", "inflow.temperature_ratio": "-",
    "model.closure": "-", "model.gamma": "-", "model.nu_rcp": "-", "model.frictional": "-",
    "model.friction_onset": "-", "model.friction_angle": "deg", "model.plate_friction": "-",
    "model.plate_pressure": "-", "model.plate_knudsen": "-", "model.plate_restitution": "-", "model.wall_bc": "-",
    "model.intruder_bc": "-", "model.specularity": "-", "model.wall_restitution": "-",
    "model.gravity": "-",
    "window.above": "R", "window.below": "R", "window.half_width": "m",
    "mesh.size_intruder": "R", "mesh.size_far": "R", "mesh.band": "R", "mesh.grading": "R",
    "numerics.resolution": "-", "numerics.order": "-", "numerics.stepper": "-", "numerics.high_order": "-",
    "numerics.split": "-", "numerics.source_split": "-", "numerics.limiter_cfl": "-", "numerics.cfl": "-", "numerics.stage_bound": "-", "numerics.local_time_stepping": "-", "numerics.coarse_levels": "-",
    "numerics.acceleration": "-", "numerics.wave_speed_sweeps": "-", "numerics.t_end": "s", "numerics.steady_tol": "-",
    "numerics.checkpoint_every": "s (wall clock)",
}

#: Meaning for fields whose metadata has no doc string.
MISSING_DOC = {
    "intruder.shape": "intruder family: superdisk quadrant (`intruder.n`), polygon from "
                      "`intruder.outline_file`, or random-feature shape (`intruder.seed`)",
    "numerics.resolution": "mesh resolution: the element sizes of `[mesh]` are multiplied by "
                           "2√2 (xcoarse, for sweeps and convergence studies), 2 (coarse), 1 (default) or 0.5 (fine)",
}

#: Remarks appended to the meaning (what the code does with the key today).
NOTES = {
    "model.gamma": "Used only by `closure = \"ideal_gas\"`.",
    "numerics.cfl": ("With the default Δt-free scheme (split delta, source_split stage, limiter_cfl >= cfl; since "
                     "0.10.0) the steady state does not depend on it (default mesh: CFL 0.25 and 0.5 fields within 1e-5, "
                     "reports, *Version 0.9.6*); with split lie or source_split strang it moves at O(Δt) (coarse mesh: "
                     "w by 0.05 per unit of CFL, *Version 0.5.1*). A step restarted because a later stage's "
                     "bound is below Δt goes to min(cfl, 0.98) of that bound."),
    "grains.friction": "Used only by `closure = \"sphere\"`; 0 gives smooth spheres.",
    "model.nu_rcp": "Used only by `closure = \"disk\"` (g0 diverges there).",
    "model.friction_onset": ("ν_max = 0.63 of the Johnson–Jackson pressure is fixed. The default lies 0.05 below "
                             "the dense zone's threshold ν = 0.5, so the zone's rim carries frictional stress "
                             "(Johnson–Jackson's and OpenFOAM's 0.5 leaves it none; reports, *Version 0.9.0*)."),
    "model.friction_angle": "Angle of the Schaeffer frictional viscosity.",
    "model.plate_friction": "0 switches the plate-friction source off.",
    "model.plate_restitution": "1 switches the plate-collision cooling off.",
    "model.wall_bc": "`johnson_jackson`: partial slip and wall energy flux in the parabolic step.",
    "model.intruder_bc": "`johnson_jackson`: partial slip and wall energy flux in the parabolic step.",
    "model.specularity": "Used by Johnson–Jackson walls only.",
    "model.wall_restitution": "Used by Johnson–Jackson walls only.",
    "numerics.order": "Only 1 and 2 exist.",
    "numerics.high_order": ("gradient: the first-order viscosity acts on U_j − U_i − ½(G_i + G_j)·(x_j − x_i), "
                            "which damps grid-scale modes only (second order on the cold free fall, steady default "
                            "scene); indicator: d^H = α d^L, α from ρ and p. See theory §8."),
    "numerics.local_time_stepping": ("Each node steps at its own CFL-limited Δt; the clock (t, t_end, the steady "
                                     "window) advances by the median step. For steady scenes only: not time "
                                     "accurate, mass is not audited per step."),
    "numerics.coarse_levels": ("Each stage stops by the steady rule (the warm ones after one window, not "
                               "min_time); t_end applies per stage; the summary's solver.coarse_stages "
                               "lists them. Ignored when a checkpoint is resumed or a warm start is given."),
    "model.plate_knudsen": "Scales viscosity and conductivity by D/(D + λ) (solver/setup.plate_knudsen_factor).",
    "numerics.wave_speed_sweeps": ("Every value gives a guaranteed upper bound, so positivity holds with any; "
                                   "where the one-shot bound is looser it means more graph viscosity and a smaller "
                                   "admissible step there (default scene at its steady state: 1 % of the d_ij "
                                   "more than 1 % above the 4-sweep value, at most 28 %). Used for the node "
                                   "pairs and the weak inflow."),
    "numerics.split": ("delta (reports, Versions 0.9.4 and 0.9.6): alone, on the default mesh the lift and drag "
                       "still move with the CFL number nearly as much as with lie; with source_split = stage and "
                       "limiter_cfl >= cfl the steady state no longer depends on it (the default since 0.10.0). "
                       "The summary's solver.split_fallbacks counts the steps taken as Lie."),
    "numerics.limiter_cfl": ("Measured (reports, Version 0.9.5): the limited rate of stages up to κ of the "
                             "bound agrees to round-off (unit test). κ changes the answers a little (default mesh, "
                             "Δt-free scheme: κ 0.9 against 0.5 moves w by 1.4 %, the lift by 0.3 %; Version 0.9.6); "
                             "cfl above κ is refused."),
    "numerics.source_split": ("Measured (reports, Version 0.9.6): with split = delta and limiter_cfl >= cfl the "
                              "default scene's steady states at CFL 0.25 and 0.5 agree to 4e-6 (fields) on the "
                              "default mesh, and CFL 0.9 gives the answers of CFL 0.5 at 0.61x the time; the "
                              "drag is 3.8 % and the lift 4.2 % below the Strang split's. The plate friction "
                              "of the embedded default was recalibrated with stage (calibration version 4, "
                              "0.10.0); with strang use version 3's 0.2321."),
    "numerics.checkpoint_every": "Only when a checkpoint file is given (`kinetic-flow run` does).",
    "intruder.thickness": "Ignored for n ≥ 1.",
    "intruder.outline_file": "Required when `intruder.shape = \"polygon\"`.",
    "intruder.seed": "Used only by `intruder.shape = \"random\"`.",
}


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '""' if not v else f'"{v}"'
    return str(v)


def _allowed(f, typ) -> str:
    md = f.metadata
    if md.get("choices"):
        return ", ".join(f"`{_value(c)}`" for c in md["choices"])
    if typ is bool:
        return "true, false"
    if typ is str:
        return "any string"
    lo, hi = md.get("lo"), md.get("hi")
    if typ is int:
        if lo is not None and hi is not None:
            return f"{lo}–{hi}"
        return f"≥ {lo}" if lo is not None else ("any integer" if hi is None else f"≤ {hi}")
    inf_ok = md.get("finite", True) is False
    if lo is not None and hi is not None:
        left = "(" if md.get("lo_open") else "["
        right = ")" if md.get("hi_open") else "]"
        out = f"{left}{_value(float(lo))}, {_value(float(hi))}{right}"
    elif lo is not None:
        out = f"{'>' if md.get('lo_open') else '≥'} {_value(float(lo))}"
    elif hi is not None:
        out = f"{'<' if md.get('hi_open') else '≤'} {_value(float(hi))}"
    else:
        out = "any finite number"
    return out + (" (inf allowed)" if inf_ok else "")


def rows() -> list[tuple[str, ...]]:
    """One tuple per scene field: (key, type, unit, default, allowed, meaning).

    The default is the embedded default scene's value (``default_scene()``:
    ``data/default.toml`` with the calibrated values of ``data/calibration.toml``).
    """
    from kinetic_flow.calibration import load_calibration
    from kinetic_flow.scene import default_scene

    cal = load_calibration()
    defaults = default_scene().to_dict()
    out = []
    for sec, cls in _SECTIONS.items():
        hints = typing.get_type_hints(cls)
        for f in dataclasses.fields(cls):
            key = f"{sec}.{f.name}"
            typ = hints[f.name]
            unit = UNITS.get(key)
            if unit is None:
                print(f"gen_scene_table: no unit for {key}; add it to UNITS", file=sys.stderr)
                unit = "?"
            doc = f.metadata.get("doc") or MISSING_DOC.get(key, "")
            if not doc:
                print(f"gen_scene_table: no doc string for {key}", file=sys.stderr)
            note = NOTES.get(key)
            meaning = doc + ("." if doc and not doc.endswith(".") else "")
            if note:
                meaning += " " + note
            if key in cal.values:
                meaning += (f" Calibrated: the default comes from `kinetic_flow/data/calibration.toml` "
                            f"(version {cal.version}; uncalibrated `{_value(f.default)}`).")
            out.append((f"`{key}`", typ.__name__, unit, f"`{_value(defaults[sec][f.name])}`", _allowed(f, typ),
                        meaning.replace("|", "\\|")))
    return out


def table() -> str:
    head = ("| key | type | unit | default | allowed | meaning |\n"
            "|---|---|---|---|---|---|\n")
    return head + "".join("| " + " | ".join(r) + " |\n" for r in rows())


def _replace(text: str, new_table: str) -> str:
    try:
        a = text.index(START) + len(START)
        b = text.index(END)
    except ValueError:
        raise SystemExit(f"{GUIDE}: markers {START} / {END} not found") from None
    return text[:a] + "\n" + new_table + text[b:]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--write", action="store_true", help="replace the table in docs/user-guide.md")
    g.add_argument("--check", action="store_true", help="exit 1 if docs/user-guide.md differs")
    args = ap.parse_args(argv)
    new = table()
    if args.write or args.check:
        text = GUIDE.read_text()
        updated = _replace(text, new)
        if args.check:
            if updated != text:
                print(f"{GUIDE}: scene table is stale; run python docs/gen_scene_table.py --write",
                      file=sys.stderr)
                return 1
            return 0
        GUIDE.write_text(updated)
        return 0
    sys.stdout.write(new)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
