"""Cost of one step with the sources as Strang halves and inside the stages (reports, Version 0.9.6).

    python docs/data/v096/step_cost.py RESULT.npz [--repeats 30]

Rebuilds the run's problem from the scene stored in RESULT.npz (run from a directory whose
``meshes/`` holds its mesh), and from the run's final state times ``Simulation.step`` with
``source_split`` = strang and = stage, interleaved in one process (compiled kernels, one
thread; each timed step starts from the same state with the same first Δt request, the AMG
refresh as at step 1). Prints per split the median wall time (ms) of a step, the restarts
the steps took, and the ratio stage / strang.
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("result")
    ap.add_argument("--repeats", type=int, default=30)
    args = ap.parse_args()
    from threadpoolctl import threadpool_limits
    from kinetic_flow.scene import parse_scene
    from kinetic_flow.solver.setup import build_problem

    with np.load(args.result) as z:
        prov = json.loads(str(z["provenance_json"]))
        U = np.array(z["state"])
    sim = build_problem(parse_scene(prov["scene_toml"])).sim
    assert sim.U.shape == U.shape, "the stored state is on another mesh"
    splits = ("strang", "stage")
    times = {s: [] for s in splits}
    restarts = {s: 0 for s in splits}
    with threadpool_limits(limits=1, user_api="blas"):
        sim.U = U.copy()
        sim.step()                      # compile, warm up; fixes the first request below
        dtv, tau = sim.last_dtv.copy(), sim.last_tau
        for rep in range(args.repeats + 1):
            for s in splits:
                sim.source_split, sim.U, sim.steps = s, U.copy(), 1
                sim.last_dtv, sim.last_tau, r0 = dtv.copy(), tau, sim.rejected
                t0 = time.perf_counter()
                sim.step()
                if rep:                 # the first round warms the stage form up
                    times[s].append(time.perf_counter() - t0)
                    restarts[s] += sim.rejected - r0
    med = {s: 1e3 * float(np.median(t)) for s, t in times.items()}
    print(f"nodes {U.shape[0]}, repeats {args.repeats}")
    for s in splits:
        print(f"source_split {s}: median {med[s]:.2f} ms per step, {restarts[s]} restarts in {args.repeats} steps")
    print(f"stage / strang: {med['stage'] / med['strang']:.3f}")


if __name__ == "__main__":
    main()
