"""The Jacobi-PCG solves of one pseudo-time step (velocity, temperature) captured from the default scene at a
state and re-solved: the serial kernel, the threaded one on 1 and on 2 threads (ms, medians of 5 rounds of 10),
with the iteration counts and whether serial and threaded give the same bits.
Usage (from the top folder): ``NUMBA_NUM_THREADS=2 python docs/data/v078/cg_scale.py STATE.npz [coarse]``
"""
import sys, time, numba
import numpy as np
import kinetic_flow.scene as S
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.solver.setup import build_problem
import kinetic_flow.solver.kernels_cg as KC
import kinetic_flow.solver.parabolic as PB
sc = S.default_scene()
if len(sys.argv) > 2 and sys.argv[2] == "coarse":
    from kinetic_flow.solver.sequencing import coarse_scenes
    sc = coarse_scenes(sc)[0]
sim = build_problem(sc, load_mesh(build_mesh(sc))).sim
d = np.load(sys.argv[1]); sim.U[:] = np.array(d["state"] if "state" in d else d["U"], float)
cap = []
orig = PB.jacobi_pcg
def grab(A, b, x0, **kw):
    cap.append((A, b.copy(), np.array(x0).copy(), kw))
    return orig(A, b, x0, **kw)
PB.jacobi_pcg = grab
for _ in range(3): sim.step()
for A, b, x0, kw in cap[-2:]:
    n = b.size
    ip, ix = KC.unsigned_pattern(A)
    dinv = 1.0 / A.diagonal()
    def run(kern):
        x = x0.copy(); r, z, p, q = np.empty(n), np.empty(n), np.zeros(n), np.empty(n)
        return kern(ip, ix, np.ascontiguousarray(A.data), b, x, dinv, float(kw["rtol"]), 1000, r, z, p, q, np.empty(KC._nblocks(n))), x
    (it_s, _), xs = run(KC._pcg_serial); (it_p, _), xp = run(KC._pcg)
    res = {}
    for rnd in range(5):
        for name, kern, th in (("serial", KC._pcg_serial, 1), ("par1", KC._pcg, 1), ("par2", KC._pcg, 2)):
            numba.set_num_threads(th)
            t0 = time.perf_counter()
            for _ in range(10): run(kern)
            res.setdefault(name, []).append((time.perf_counter() - t0) / 10 * 1e3)
    numba.set_num_threads(2)
    print(f"n {n}: its {it_s}/{it_p}, same bits {np.array_equal(xs, xp)};", ", ".join(f"{k} {np.median(v):.3f} ms" for k, v in res.items()))
