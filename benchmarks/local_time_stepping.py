"""``local_time_stepping``: global against local time steps, each run to the steady criterion.

Two cases, both run twice in one process (global steps, then
``numerics.local_time_stepping = true``):

- ``free-fall``: the first-order falling stream of ``kinetic-flow verify
  free-fall`` (24, 48, 96 cells) stepped until the steady residual of ρ, m_y and E
  is below ``--strip-tol`` (1/s), at most ``--max-steps`` steps (``_SteadyStop``);
  steps, CPU seconds, the L1 error of ν against exact free fall, and the largest
  relative difference of the two final states;
- ``scene``: SCENE (default: the embedded default scene) at ``--resolution``
  (default xcoarse) through :func:`kinetic_flow.pipeline.run_scene` (solver with
  its stopping rule, then the analysis): converged, clock time, steps, wall
  seconds, the catenary (w, c, p, peak) and the direct lift, and the absolute
  differences between the two runs; with ``--converge FILE``
  (``kinetic-flow converge --json``) they are set against the mesh error of the
  level with the same node count.

The ratios local/global of steps and wall time are the numbers to compare;
wall times are of a shared 2-core machine.
"""
from __future__ import annotations

import json
import logging
import math
import tempfile
import time
from pathlib import Path

import numpy as np

__all__ = ["add_arguments", "run", "format_text", "scene_differences"]

log = logging.getLogger("benchmarks.local_time_stepping")

SCENE_KEYS = ("w", "c", "p", "peak", "lift_direct")


def add_arguments(p):
    p.add_argument("scene", nargs="?", help="scene TOML (default: the embedded default scene)")
    p.add_argument("--resolution", default="xcoarse", help="numerics.resolution of the scene runs (default xcoarse)")
    p.add_argument("--converge", metavar="FILE", help="converge --json result: mesh errors to compare with")
    p.add_argument("--cells", type=int, nargs="*", default=[24, 48, 96], help="free-fall strip levels")
    p.add_argument("--strip-tol", type=float, default=1e-6, help="steady rate of the strip runs (1/s)")
    p.add_argument("--max-steps", type=int, default=20000, help="step limit of the strip runs")
    p.add_argument("--no-scene", action="store_true", help="only the free-fall strip")


def _strip(n, local, tol, max_steps):
    from kinetic_flow.verification.cases import _fall_run, _SteadyStop
    stop = _SteadyStop(tol, max_steps)
    c0 = time.process_time()
    _h, err, *_ = _fall_run(n, order=1, t_end=1e3, callback=stop, local_dt=local)
    cpu = time.process_time() - c0
    return dict(steps=stop.steps, cpu_s=cpu, steady=stop.steady, rate=stop.rate, l1_error=err), stop.sim.U


def free_fall_rows(cells, tol, max_steps):
    rows = []
    for n in cells:
        log.info("free fall, %d cells", n)
        (g, Ug), (lo, Ul) = _strip(n, False, tol, max_steps), _strip(n, True, tol, max_steps)
        scale = np.abs(Ug).max(0)
        diff = np.abs(Ul - Ug).max(0) / np.where(scale > 0, scale, 1.0)
        rows.append(dict(cells=n, global_=g, local=lo, steps_ratio=lo["steps"] / g["steps"],
                         cpu_ratio=lo["cpu_s"] / g["cpu_s"], state_rel_diff=float(max(diff[0], diff[2], diff[3]))))
    return rows


def _scene_run(scene, out):
    from kinetic_flow.pipeline import run_scene
    s = run_scene(scene, out)
    sol, cat = s["solver"], s.get("catenary") or {}
    return dict(converged=bool(sol["converged"]), t=sol["t"], steps=sol["steps"], wall_s=sol["wall_time_s"],
                nodes=sol["nodes"], steady_residual=sol["steady_residual"], lift_direct=sol["lift_direct"],
                **{k: cat.get(k, math.nan) for k in ("w", "c", "p", "peak")})


def scene_differences(g: dict, lo: dict, converge: dict | None = None) -> dict:
    """|local − global| per quantity, and the mesh error of the level with the same nodes."""
    out = {k: abs(lo[k] - g[k]) for k in SCENE_KEYS}
    err = {}
    if converge:
        lv = [i for i, L in enumerate(converge["levels"]) if L["nodes"] == g["nodes"]]
        q = converge.get("quantities", {})
        names = {"peak": "front_height"}  # the front height at x = c is the catenary's peak
        for k in SCENE_KEYS:
            e = q.get(names.get(k, k), {}).get("errors")
            if lv and e is not None and lv[0] < len(e):
                err[k] = e[lv[0]]
    return dict(abs_diff=out, mesh_error=err)


def run(args) -> dict:
    res = dict(benchmark="local_time_stepping", free_fall=free_fall_rows(args.cells, args.strip_tol, args.max_steps))
    if not args.no_scene:
        from kinetic_flow.scene import default_scene, load_scene
        base = load_scene(args.scene) if args.scene else default_scene()
        base = base.with_(**{"numerics.resolution": args.resolution})
        runs = {}
        with tempfile.TemporaryDirectory() as tmp:
            for local in (False, True):
                log.info("scene %s at %s, local time stepping %s", base.name, args.resolution, local)
                sc = base.with_(**{"numerics.local_time_stepping": local})
                runs[local] = _scene_run(sc, Path(tmp) / ("local" if local else "global"))
        conv = json.loads(Path(args.converge).read_text()) if args.converge else None
        g, lo = runs[False], runs[True]
        res["scene"] = dict(name=base.name, resolution=args.resolution, global_=g, local=lo,
                            steps_ratio=lo["steps"] / g["steps"], wall_ratio=lo["wall_s"] / g["wall_s"],
                            **scene_differences(g, lo, conv))
    return res


def format_text(res) -> str:
    lines = ["free fall (order 1): cells, steps global/local, CPU s global/local, steady, L1 error, state diff"]
    for r in res["free_fall"]:
        g, lo = r["global_"], r["local"]
        lines.append(f"  {r['cells']:4d}  {g['steps']:6d} {lo['steps']:6d} ({r['steps_ratio']:.2f})  "
                     f"{g['cpu_s']:7.2f} {lo['cpu_s']:7.2f} ({r['cpu_ratio']:.2f})  {g['steady']}/{lo['steady']}  "
                     f"{g['l1_error']:.4e} {lo['l1_error']:.4e}  {r['state_rel_diff']:.2e}")
    sc = res.get("scene")
    if sc:
        g, lo = sc["global_"], sc["local"]
        lines.append(f"scene {sc['name']} ({sc['resolution']}, {g['nodes']} nodes): steps {g['steps']} -> {lo['steps']} "
                     f"({sc['steps_ratio']:.2f}), wall {g['wall_s']:.1f} -> {lo['wall_s']:.1f} s ({sc['wall_ratio']:.2f}), "
                     f"converged {g['converged']}/{lo['converged']}")
        for k in SCENE_KEYS:
            e = sc["mesh_error"].get(k)
            lines.append(f"  {k:12s} {g[k]: .5f} {lo[k]: .5f}  |diff| {sc['abs_diff'][k]:.2e}"
                         + (f"  mesh error {e:.2e}" if e is not None else ""))
    return "\n".join(lines)

