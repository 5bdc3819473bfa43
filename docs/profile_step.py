"""Where does a step of a finished run go?  Per-step cost of its parts at its final state.

Rebuilds the run's problem from the scene stored in ``RESULT.npz``, starts from the
state stored there, takes ``--warmup`` steps and then times ``--steps`` steps, with the
parts of the step wrapped by timers: the Runge–Kutta stages (``Hyperbolic.prepare``:
wave speeds, fluxes, low-order rate; ``Hyperbolic.update``: the limited update), the
parabolic step and its two CG solves.  Prints milliseconds per step (medians of the
whole steps; the parts as totals over the timed steps / steps) and the CG iteration counts.
BLAS runs on one thread, as in :func:`kinetic_flow.solver.steady.solve`.

The figures of ``docs/reports.md`` (section *Version 0.5.1*)::

    kinetic-flow run --out runs/default_n2
    python docs/profile_step.py runs/default_n2/result.npz --steps 60
    python docs/profile_step.py runs/default_n2/result.npz --steps 60 --jacobi-limit 40
"""
from __future__ import annotations

import argparse
import json
import time
from collections import defaultdict

import numpy as np


def _timed(obj, name, acc, key):
    fn = getattr(obj, name)

    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            acc[key] += time.perf_counter() - t0
    setattr(obj, name, wrapper)


def profile(result: str, steps: int, warmup: int = 20, jacobi_limit: int | None = None) -> dict:
    from threadpoolctl import threadpool_limits

    from kinetic_flow.scene import parse_scene
    from kinetic_flow.solver.results import load_result
    from kinetic_flow.solver.setup import build_problem

    res = load_result(result)
    scene = parse_scene(res.provenance["scene_toml"])
    pb = build_problem(scene)
    sim = pb.sim
    if sim.U.shape != res.state.shape:
        raise ValueError(f"{result}: state of shape {res.state.shape} does not fit the scene's mesh "
                         f"({sim.U.shape[0]} nodes); was the mesh rebuilt differently?")
    sim.U = np.array(res.state, float)
    par = sim.parabolic
    if jacobi_limit is not None and par is not None:
        par.sys_v.jacobi_limit = par.sys_t.jacobi_limit = int(jacobi_limit)
    acc: dict = defaultdict(float)
    _timed(sim.hyperbolic, "prepare", acc, "stages: prepare")
    _timed(sim.hyperbolic, "update", acc, "stages: update (limiter)")
    if par is not None:
        _timed(par, "step", acc, "parabolic step")
        _timed(par.sys_v, "solve", acc, "parabolic: velocity CG")
        _timed(par.sys_t, "solve", acc, "parabolic: temperature CG")
    with threadpool_limits(limits=1, user_api="blas"):
        for _ in range(warmup):
            sim.step()
        acc.clear()
        n_v = len(par.sys_v.iters) if par is not None else 0
        n_t = len(par.sys_t.iters) if par is not None else 0
        times = []
        for _ in range(steps):
            t0 = time.perf_counter()
            sim.step()
            times.append(time.perf_counter() - t0)
    out = {"result": str(result), "nodes": int(sim.U.shape[0]), "steps": steps, "warmup": warmup,
           "step_ms_median": 1e3 * float(np.median(times)), "step_ms_mean": 1e3 * float(np.mean(times)),
           "parts_ms_per_step": {k: 1e3 * v / steps for k, v in sorted(acc.items())}}
    if par is not None:
        for name, sys_, n0 in (("velocity", par.sys_v, n_v), ("temperature", par.sys_t, n_t)):
            it = sys_.iters[n0:]
            out[f"{name}_cg"] = {"preconditioner": "amg" if sys_.use_amg else "jacobi",
                                 "jacobi_limit": sys_.jacobi_limit,
                                 "iterations_median": float(np.median(it)) if it else None,
                                 "iterations_max": int(max(it)) if it else None}
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("result", help="result.npz of a finished run")
    ap.add_argument("--steps", type=int, default=60, help="timed steps (default 60)")
    ap.add_argument("--warmup", type=int, default=20, help="untimed steps first (default 20)")
    ap.add_argument("--jacobi-limit", type=int, help="override the Jacobi-to-AMG switch of both CG solves")
    ap.add_argument("--json", action="store_true", help="print JSON")
    a = ap.parse_args(argv)
    if a.steps < 1 or a.warmup < 0:
        ap.error(f"--steps must be >= 1 and --warmup >= 0, got {a.steps} and {a.warmup}")
    out = profile(a.result, a.steps, a.warmup, a.jacobi_limit)
    if a.json:
        print(json.dumps(out, indent=2))
        return
    print(f"{out['nodes']} nodes, {a.steps} steps after {a.warmup}: {out['step_ms_median']:.1f} ms per step (median)")
    for k, v in out["parts_ms_per_step"].items():
        print(f"  {k:28s} {v:8.1f} ms")
    for name in ("velocity", "temperature"):
        if f"{name}_cg" in out:
            c = out[f"{name}_cg"]
            print(f"  {name} CG: {c['preconditioner']} (limit {c['jacobi_limit']}), iterations median "
                  f"{c['iterations_median']}, max {c['iterations_max']}")


if __name__ == "__main__":
    main()
