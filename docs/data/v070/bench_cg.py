"""Median ms of one default-mesh velocity solve: SciPy's Jacobi-PCG against the compiled one on 1 and 2 threads.

usage: python bench_cg.py RUN/result.npz (a finished default-scene run)
"""
import sys, time, numpy as np, numba
from threadpoolctl import threadpool_limits
import scipy.sparse.linalg as spla
from kinetic_flow.scene import parse_scene
from kinetic_flow.solver.results import load_result
from kinetic_flow.solver.setup import build_problem
from kinetic_flow.solver import kernels, parabolic
from kinetic_flow.solver.kernels_cg import jacobi_pcg
res = load_result(sys.argv[1])
scene = parse_scene(res.provenance["scene_toml"])
pb = build_problem(scene); sim = pb.sim
sim.U = np.array(res.state, float)
cap = {}
orig = parabolic._System.solve
def grab(self, A, rhs, x_fixed, x0, tol=1e-9, refresh=True):
    cap.setdefault(self.n, (A.copy(), rhs.copy(), x_fixed.copy(), x0.copy()))
    return orig(self, A, rhs, x_fixed, x0, tol, refresh)
parabolic._System.solve = grab
sim.step()
A, rhs, xf, x0 = cap[max(cap)]
x0 = x0 + 1e-3 * np.random.default_rng(0).standard_normal(x0.size) * np.abs(x0).max()
print("n", A.shape[0], "nnz", A.nnz, A.indptr.dtype)
def sc():
    dinv = 1.0 / A.diagonal(); c=[0]
    M = spla.LinearOperator(A.shape, matvec=lambda r: dinv * r, dtype=float)
    x, info = spla.cg(A, rhs, x0=x0, rtol=1e-9, atol=0.0, M=M, maxiter=1000, callback=lambda _: c.__setitem__(0,c[0]+1))
    return c[0]
def nb(): return jacobi_pcg(A, rhs, x0, rtol=1e-9)[1]
def med(f, n=30):
    f(); ts=[]
    for _ in range(n):
        t=time.perf_counter(); it=f(); ts.append(time.perf_counter()-t)
    return round(1e3*np.median(ts),2), it
with threadpool_limits(1, user_api="blas"):
    for r in range(3):
        print("scipy", med(sc), end=" ")
        for nt in (1, 2):
            numba.set_num_threads(nt); print(f"numba{nt}", med(nb), end=" ")
        t=time.perf_counter(); [A@x0 for _ in range(200)]; print("spmv", round((time.perf_counter()-t)/200*1e3,3))
