"""Where the compiled convex limiter's time goes, from a run's final state (reports, Version 0.10.1).

    python docs/data/v0101/limiter_parts.py RESULT.npz KAPPA

Rebuilds the run's problem from the scene stored in RESULT.npz (run from a directory whose
``meshes/`` holds its mesh) with ``numerics.limiter_cfl = KAPPA``, steps 40 times from the run's
final state on one thread (after one warm-up step) and prints the time per step and the calls per
step of the compiled limiter's parts (:mod:`kinetic_flow.solver.compiled_limiter`): the prologue
(indicator, bounds, P_ij, U^L), the density factor per pass, the Ψ secant/Newton sweeps, the
frictional-pressure look-ups between them, and the pass application.
"""
import sys
import time
from collections import defaultdict
from threadpoolctl import threadpool_limits
from kinetic_flow.scene import parse_scene
from kinetic_flow.solver import compiled_limiter as cl
from kinetic_flow.solver.results import load_result
from kinetic_flow.solver.setup import build_problem
res, kappa = sys.argv[1], float(sys.argv[2])
result = load_result(res); U = result.state
scene = parse_scene(result.provenance["scene_toml"]).with_(**{"numerics.limiter_cfl": kappa})
spent = defaultdict(float); calls = defaultdict(int)
def wrap(name):
    f = getattr(cl, name)
    def w(*a, **k):
        t0 = time.perf_counter()
        try: return f(*a, **k)
        finally: spent[name] += time.perf_counter() - t0; calls[name] += 1
    setattr(cl, name, w)
for n in ("_prologue", "_limit_rho", "_psi_sweeps", "_apply_pass"): wrap(n)
orig = cl.CompiledLimiter._pf_over_rho
def pf(self, *a):
    t0 = time.perf_counter()
    try: return orig(self, *a)
    finally: spent["_pf_over_rho"] += time.perf_counter() - t0; calls["_pf_over_rho"] += 1
cl.CompiledLimiter._pf_over_rho = pf
sim = build_problem(scene).sim
with threadpool_limits(limits=1, user_api="blas"):
    sim.U = U.copy(); sim.step(); spent.clear(); calls.clear()
    t0 = time.perf_counter()
    for _ in range(40): sim.step()
    wall = time.perf_counter() - t0
print(f"kappa {kappa}: step {1e3*wall/40:.1f} ms")
for k, v in spent.items(): print(f"  {k:14s} {1e3*v/40:6.2f} ms/step  calls/step {calls[k]/40:.1f}")
