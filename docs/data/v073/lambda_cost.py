"""What λ_max costs in the low-order kernel: the λ_max loop of ``kernels._low_order`` alone (with
the bound's 4 tightening iterations and with none) and the acoustic speeds alone, µs per node on the
throughput benchmark's box at N nodes, one thread, medians of 9.

usage: NUMBA_NUM_THREADS=1 python lambda_cost.py N        (output of 0.7.3: lambda_cost.txt)"""
import sys, time, math
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
import numpy as np
from numba import njit, prange
from bench_util import granular_problem, side_for_nodes
from kinetic_flow.solver import kernels as K
from kinetic_flow.solver.kernels_riemann import _lambda_one
n = float(sys.argv[1])
ops, hyp, sim, _ = granular_problem(side_for_nodes(n), 2, full_step=True)
U = sim.U.copy(); prim = hyp.primitive_checked(U)
gam, c = hyp._wave_inputs(prim)
N = ops.n_nodes
p = np.ascontiguousarray(prim[3]); lnp = np.log(p); u = np.ascontiguousarray(prim[1])
@njit
def lam_only(U, u, p, lnp, gam, c, ev, oi, oj, nx, ny, cn, Dfull, it, tol):
    rho = U[:, 0]
    for k in range(ev.size):
        a, b = oi[k], oj[k]
        ua = u[a, 0] * nx[k] + u[a, 1] * ny[k]
        ub = u[b, 0] * nx[k] + u[b, 1] * ny[k]
        lam = _lambda_one(rho[a], ua, p[a], lnp[a], rho[b], ub, p[b], lnp[b], min(gam[a], gam[b]), it, tol)
        lam = max(lam, c[a] - ua, ub + c[b])
        Dfull[ev[k]] = lam * cn[k]
@njit
def acoustic_only(U, u, p, lnp, gam, c, ev, oi, oj, nx, ny, cn, Dfull, it, tol):
    for k in range(ev.size):
        a, b = oi[k], oj[k]
        ua = u[a, 0] * nx[k] + u[a, 1] * ny[k]
        ub = u[b, 0] * nx[k] + u[b, 1] * ny[k]
        lam = max(c[a] - ua, ub + c[b])
        Dfull[ev[k]] = lam * cn[k]
D = np.zeros(ops.nnz)
args = (U, u, p, lnp, gam, c, hyp.off, hyp.oi, hyp.oj, hyp.nx, hyp.ny, hyp.cn, D)
for f, it in ((lam_only, 4), (lam_only, 0), (acoustic_only, 0)):
    f(*args, it, K.TOL); ts = []
    for _ in range(9):
        t0 = time.perf_counter(); f(*args, it, K.TOL); ts.append(time.perf_counter() - t0)
    print(f.__name__, it, "us/node", 1e6 * np.median(ts) / N)
