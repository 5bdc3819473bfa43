"""Where a step's time goes on a real state: ``sim.step()`` with the compiled limiter's kernels and
``prepare`` timed (wall), per node and stage.

Usage (from the top folder): ``NUMBA_NUM_THREADS=1 python docs/data/v078/step_split.py coarse|default STATE.npz STEPS``
"""
import sys, time
import numpy as np
import kinetic_flow.scene as S
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.solver.setup import build_problem
from kinetic_flow.solver.sequencing import coarse_scenes
import kinetic_flow.solver.compiled_limiter as CL
which, state, steps = sys.argv[1], sys.argv[2], int(sys.argv[3])
sc = S.default_scene()
if which == "coarse":
    sc = coarse_scenes(sc)[0]
sim = build_problem(sc, load_mesh(build_mesh(sc))).sim
d = np.load(state); sim.U[:] = np.array(d["state"] if "state" in d else d["U"], float)
hyp = sim.hyperbolic; N = sim.U.shape[0]
acc, cnt = {}, {}
def wrap(name, f):
    def g(*a, **k):
        t0 = time.perf_counter(); r = f(*a, **k)
        acc[name] = acc.get(name, 0.0) + time.perf_counter() - t0; cnt[name] = cnt.get(name, 0) + 1
        return r
    return g
for nm in ("_prologue", "_limit_rho", "_psi_sweeps", "_apply_pass"):
    setattr(CL, nm, wrap(nm, getattr(CL, nm)))
CL.CompiledLimiter._pf_over_rho = wrap("pf", CL.CompiledLimiter._pf_over_rho)
CL.CompiledLimiter.update = wrap("update", CL.CompiledLimiter.update)
type(hyp).prepare = wrap("prepare", type(hyp).prepare)
ho = hyp.limiter.high_order
ho.nodal_gradients = wrap("nodal_grad", ho.nodal_gradients)
for _ in range(10): sim.step()
acc.clear(); cnt.clear()
t0 = time.perf_counter()
for _ in range(steps): sim.step()
wall = time.perf_counter() - t0
stages = cnt["update"]
print(f"{which} N {N}: {wall / steps * 1e3:.2f} ms/step, {stages / steps:.1f} stages/step; per node and stage (us):")
for k, v in sorted(acc.items(), key=lambda kv: -kv[1]):
    print(f"  {k:12s} {v / stages / N * 1e6:.3f}  ({cnt[k] / stages:.2f} calls/stage)")
print(f"  step rest    {(wall - acc['update'] - acc['prepare']) / stages / N * 1e6:.3f}")
