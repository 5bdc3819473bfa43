"""Default-mesh pseudo-time steps at 2 threads from a steady state, the CG serial (PARALLEL_MIN 10⁹) and threaded
(2049) alternated in 16 rounds of 10 steps in one process: medians and the per-round ratio.
Usage (from the top folder): ``NUMBA_NUM_THREADS=2 python docs/data/v078/cg_ab.py STATE.npz`` (key ``state``)
"""
import sys, time, numba, numpy as np
import kinetic_flow.scene as S
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.solver import kernels_cg
from kinetic_flow.solver.setup import build_problem
sim = build_problem(S.default_scene(), load_mesh(build_mesh(S.default_scene()))).sim
d = np.load(sys.argv[1]); sim.U[:] = np.array(d["state"], float)
numba.set_num_threads(2)
for _ in range(10): sim.step()
res = {}
for r in range(16):
    for pmin in ((10**9, 2049) if r % 2 == 0 else (2049, 10**9)):
        kernels_cg.PARALLEL_MIN = pmin
        ts = []
        for _ in range(10):
            t0 = time.perf_counter(); sim.step(); ts.append(time.perf_counter() - t0)
        res.setdefault(pmin, []).append(np.median(ts) * 1e3)
a, b = np.array(res[10**9]), np.array(res[2049])
print("serial CG %.2f, threaded %.2f ms/step; ratio per round median %.3f (quartiles %.3f %.3f)" % (np.median(a), np.median(b), np.median(b / a), *np.quantile(b / a, [0.25, 0.75])))
