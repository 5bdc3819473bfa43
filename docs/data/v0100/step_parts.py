"""Where a step's time goes, from a run's final state (reports, Version 0.10.0).

    python docs/data/v0100/step_parts.py RESULT.npz [--steps 40] [--set KEY=VALUE ...]

Rebuilds the run's problem from the scene stored in RESULT.npz (run from a directory whose
``meshes/`` holds its mesh; ``--set`` changes numerics keys of that scene, e.g.
``numerics.split=lie``), steps ``--steps`` times from the run's final state (one thread) and
prints the median wall time of a step and the summed time of its parts: the δ-form's explicit
parabolic rate (``Parabolic.explicit_rate``), the Runge–Kutta stages (``Simulation._rk``) with
their stage data (``Hyperbolic.prepare``) and limited updates (``ConvexLimiter._update``), the
implicit step (``Parabolic.step``) with its CG solves (``_System.solve``) and their
iteration counts.
"""
from __future__ import annotations

import argparse
import json
import time
from collections import defaultdict

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("result")
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()
    from threadpoolctl import threadpool_limits
    from kinetic_flow.scene import parse_scene
    from kinetic_flow.solver import hyperbolic, limiter, parabolic, parabolic_systems, simulation
    from kinetic_flow.solver.setup import build_problem

    with np.load(args.result) as z:
        prov = json.loads(str(z["provenance_json"]))
        U = np.array(z["state"])
    scene = parse_scene(prov["scene_toml"])
    over = {}
    for kv in args.set:
        k, _, v = kv.partition("=")
        old = getattr(getattr(scene, k.split(".")[0]), k.split(".")[1])
        over[k] = type(old)(v) if not isinstance(old, bool) else v.lower() == "true"
    scene = scene.with_(**over) if over else scene
    sim = build_problem(scene).sim
    assert sim.U.shape == U.shape, "the stored state is on another mesh"
    spent = defaultdict(float)

    def timed(cls, name):
        f = getattr(cls, name)

        def wrapper(*a, **k):
            t0 = time.perf_counter()
            try:
                return f(*a, **k)
            finally:
                spent[f"{cls.__name__}.{name}"] += time.perf_counter() - t0
        setattr(cls, name, wrapper)

    for cls, name in ((parabolic.Parabolic, "explicit_rate"), (simulation.Simulation, "_rk"),
                      (hyperbolic.Hyperbolic, "prepare"), (limiter.ConvexLimiter, "_update"),
                      (parabolic.Parabolic, "step"), (parabolic_systems._System, "solve")):
        timed(cls, name)
    para = sim.parabolic
    with threadpool_limits(limits=1, user_api="blas"):
        sim.U = U.copy()
        sim.step()                      # compile, warm up
        spent.clear()
        n_v, n_t = len(para.sys_v.iters), len(para.sys_t.iters)
        r0, s0 = sim.rejected, sim.stages_shortened
        times = []
        for _ in range(args.steps):
            t0 = time.perf_counter()
            sim.step()
            times.append(time.perf_counter() - t0)
    it_v, it_t = para.sys_v.iters[n_v:], para.sys_t.iters[n_t:]
    nm = scene.numerics
    print(f"nodes {U.shape[0]}; split {nm.split}, source_split {nm.source_split}, limiter_cfl {nm.limiter_cfl:g}, "
          f"cfl {nm.cfl:g}, stage_bound {nm.stage_bound}; {args.steps} steps")
    print(f"step: median {1e3 * np.median(times):.1f} ms, mean {1e3 * np.mean(times):.1f} ms; "
          f"restarts {sim.rejected - r0}, stages shortened {sim.stages_shortened - s0}")
    for k, v in spent.items():
        print(f"  {k:32s} {1e3 * v / args.steps:7.1f} ms per step")
    print(f"  CG iterations per solve, median: velocity {np.median(it_v):.0f}, temperature {np.median(it_t):.0f}")


if __name__ == "__main__":
    main()
