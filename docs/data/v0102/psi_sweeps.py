"""The compiled limiter's Ψ sweeps, sweep by sweep, from a run's final state (reports, Version 0.10.2).

    python docs/data/v0102/psi_sweeps.py RESULT.npz [--steps 40]

Rebuilds the run's problem from the scene stored in RESULT.npz (run from a directory whose
``meshes/`` holds its mesh), steps once from the run's final state and prints, for each call of
:func:`kinetic_flow.solver.kernels_passes._psi_sweeps` in that step (two stages, two passes each,
sweep 0 the brackets' initialisation), the pairs it works on and how many brackets are still wider
than 1e-3 t_r after it; then times ``--steps`` further steps on one thread and prints the time per
step spent in each sweep index.
"""
import argparse
import time
from collections import defaultdict

import numpy as np
from threadpoolctl import threadpool_limits

from kinetic_flow.scene import parse_scene
from kinetic_flow.solver import compiled_limiter as cl
from kinetic_flow.solver.results import load_result
from kinetic_flow.solver.setup import build_problem

ap = argparse.ArgumentParser()
ap.add_argument("result")
ap.add_argument("--steps", type=int, default=40)
args = ap.parse_args()
res = load_result(args.result)
scene = parse_scene(res.provenance["scene_toml"])
counts, spent, calls, pairs = [], defaultdict(float), defaultdict(int), defaultdict(int)
sweeps = cl._psi_sweeps


def wrapped(V, P, q_b, oi, ks, st, pfr, s, *rest):
    t0 = time.perf_counter()
    out = sweeps(V, P, q_b, oi, ks, st, pfr, s, *rest)
    spent[s] += time.perf_counter() - t0
    calls[s] += 1
    pairs[s] += ks.size
    counts.append((s, ks.size, int(np.sum(st[1] - st[0] > 1e-3 * st[1]))))
    return out


cl._psi_sweeps = wrapped
sim = build_problem(scene).sim
with threadpool_limits(limits=1, user_api="blas"):
    sim.U = res.state.copy()
    sim.step()
    print("one step from the final state: sweep, pairs limited by Psi, brackets still wider than 1e-3 t_r")
    for s, k, wide in counts:
        print(f"  sweep {s}: {k:6d} pairs, {wide:6d} open")
    spent.clear(); calls.clear(); pairs.clear()
    t0 = time.perf_counter()
    for _ in range(args.steps):
        sim.step()
    wall = time.perf_counter() - t0
print(f"{args.steps} steps: {1e3 * wall / args.steps:.1f} ms per step")
for s in sorted(spent):
    print(f"  sweep {s}: {1e3 * spent[s] / args.steps:5.2f} ms per step, {calls[s] / args.steps:.0f} calls, "
          f"{1e9 * spent[s] / max(pairs[s], 1):6.1f} ns per pair")
