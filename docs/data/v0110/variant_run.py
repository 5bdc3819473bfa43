"""Run a scene with a variant of the drift-mode extrapolation (reports, Version 0.11.0).

    python docs/data/v0110/variant_run.py SCENE.toml OUT [--every 20] [--depth 5] [--patch 1e-3]
                                          [--no-drift] [--no-gate]

Runs ``SCENE.toml`` (its ``numerics.acceleration`` must be ``"rre_drift"``, the default) through
:func:`kinetic_flow.pipeline.run_scene` into ``OUT`` on one kernel thread, with the registry's
``rre_drift`` entry replaced by ``RRE(every, depth, drift, patch_share)``; ``--no-gate`` makes
drift mode extrapolate below the tolerance whatever the pile does (``steady._pile_drifting``
always true).  The extrapolation's events (DEBUG records of ``kinetic_flow.solver.extrapolation``)
go to ``OUT/rre.log``; the summary line is printed.  The variants of the reports:

    variant_run.py default.toml d8                                 # the shipped drift mode
    variant_run.py default.toml d7 --no-drift                      # patching alone
    variant_run.py default.toml d6 --no-gate                       # drift mode without its gate
    variant_run.py default.toml d3 --patch 0 --no-gate             # neither patching nor gate
    variant_run.py default.toml d4 --patch 0 --no-gate --every 40
    variant_run.py default.toml d5 --patch 0 --no-gate --depth 8

(``default.toml``: ``kinetic-flow scene > default.toml``, the embedded default scene.)
"""
from __future__ import annotations

import argparse
import logging
from pathlib import Path


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("out")
    ap.add_argument("--every", type=int, default=20)
    ap.add_argument("--depth", type=int, default=5)
    ap.add_argument("--patch", type=float, default=1e-3)
    ap.add_argument("--no-drift", action="store_true")
    ap.add_argument("--no-gate", action="store_true")
    args = ap.parse_args()
    from kinetic_flow.pipeline import run_scene
    from kinetic_flow.scene import load_scene
    from kinetic_flow.solver import extrapolation, steady
    from kinetic_flow.solver.kernels import threads

    scene = load_scene(args.scene)
    if scene.numerics.acceleration != "rre_drift":
        raise SystemExit(f"numerics.acceleration = {scene.numerics.acceleration!r}: expected 'rre_drift'")
    extrapolation.ACCELERATIONS["rre_drift"] = lambda: extrapolation.RRE(
        every=args.every, depth=args.depth, drift=not args.no_drift, patch_share=args.patch)
    if args.no_gate:
        steady._pile_drifting = lambda *a: True
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    handler = logging.FileHandler(out / "rre.log", mode="w")
    handler.setFormatter(logging.Formatter("%(message)s"))
    log = logging.getLogger("kinetic_flow.solver.extrapolation")
    log.setLevel(logging.DEBUG)
    log.addHandler(handler)
    with threads(1):
        s = run_scene(scene, out)["solver"]
    stages = " ".join(f"{c['name']}: {c['steps']} steps, {c['wall_time_s']:.1f} s" for c in s.get("coarse_stages") or [])
    print(f"{out}: {stages}; main level {s['steps']} steps, {s['wall_time_s']:.1f} s; "
          f"extrapolations {s['extrapolations']} (rejected {s['extrapolations_rejected']}, "
          f"reverted {s['extrapolations_reverted']}, patched nodes {s['extrapolations_patched_nodes']})")


if __name__ == "__main__":
    main()
