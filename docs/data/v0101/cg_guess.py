"""CG starting points of the δ-form parabolic step, from a run's final state (reports, Version 0.10.1).

    python docs/data/v0101/cg_guess.py RESULT.npz VARIANT [--steps 60]

Rebuilds the run's problem from the scene stored in RESULT.npz (run from a directory whose
``meshes/`` holds its mesh), steps ``--steps`` times from the run's final state on one thread
with the parabolic step's CG started from (X0 = U^n the origin, s = X* − X0 the stages' change,
δ the step's change from X0, primes the last step's, r = Δt/Δt', g = D_ii/A_ii;
:meth:`Parabolic._start`)

- ``code``: what the solver does (0.10.1): X0 + g s + r (δ' − g s');
- ``origin``: X0 + r δ' (g = 0);
- ``ustar``: X* + r (δ' − s') (g = 1: the start of 0.10.0, U* plus the last implicit change);
- ``n``: X0 alone;  ``star``: X* alone (no history),

and prints the CG iterations per solve (median, mean) of the velocity and temperature systems
and the wall time; the final state goes to ``cg_guess_VARIANT.npy`` (for comparing the variants:
equal to the CG tolerance).  At refresh steps (every 20) the history terms are dropped.
"""
from __future__ import annotations

import argparse
import time

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("result")
    ap.add_argument("variant", choices=["code", "origin", "ustar", "n", "star"])
    ap.add_argument("--steps", type=int, default=60)
    args = ap.parse_args()
    from threadpoolctl import threadpool_limits
    from kinetic_flow.scene import parse_scene
    from kinetic_flow.solver.parabolic import Parabolic
    from kinetic_flow.solver.results import load_result
    from kinetic_flow.solver.setup import build_problem

    res = load_result(args.result)
    U = res.state
    scene = parse_scene(res.provenance["scene_toml"])
    code = Parabolic._start

    def start(self, last, form, key, origin, star, g, dt):
        v = args.variant
        if v == "code" or form != "delta":
            return code(self, last, form, key, origin, star, g, dt)
        fresh = self.refresh or last is None or last["form"] != form
        d, s_ = (None, None) if fresh else last[key]
        r = None if fresh else self._ratio(dt, last["dt"], key)
        if v == "origin":
            x0 = origin.copy() if fresh else origin + r * d
        elif v == "ustar":
            x0 = star.copy() if fresh else star + r * (d - s_)
        else:
            x0 = (origin if v == "n" else star).copy()
        fixed = (self.sys_v if key == "v" else self.sys_t).fixed
        x0[fixed] = star[fixed]
        return x0

    Parabolic._start = start
    sim = build_problem(scene).sim
    para = sim.parabolic
    with threadpool_limits(limits=1, user_api="blas"):
        sim.U = U.copy()
        t0 = time.perf_counter()
        for _ in range(args.steps):
            sim.step()
        wall = time.perf_counter() - t0
    iv, it = np.array(para.sys_v.iters), np.array(para.sys_t.iters)
    print(f"{args.variant:6s} {args.steps} steps, {wall:.1f} s; CG iterations per solve: velocity median "
          f"{np.median(iv):.0f} (mean {iv.mean():.1f}), temperature median {np.median(it):.0f} (mean {it.mean():.1f}); "
          f"restarts {sim.rejected}")
    np.save(f"cg_guess_{args.variant}.npy", sim.U)


if __name__ == "__main__":
    main()
