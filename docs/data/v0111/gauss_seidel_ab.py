"""A/B of backward Gauss-Seidel sweeps on the 1e6 stiff velocity matrix: CSR order + division vs reordered + inverse."""
import sys, time
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3] / "benchmarks"))
import numpy as np, numba as nb
from bench_util import granular_problem, side_for_nodes
import linear_solvers as ls
from kinetic_flow.solver.kernels_amg import _diagonal_positions, _unsigned_csr
from kinetic_flow.solver.kernels_amg import _gs_backward as bwd_new            # the shipped sweeps
from kinetic_flow.solver.kernels_amg import _gs_forward_from_zero as fwd_inv
ONE = np.uint64(1)
@nb.njit(cache=False, error_model="numpy")
def bwd_old(p, j, a, d, dinv, x, b):
    for i in range(x.size - 1, -1, -1):
        s = 0.0
        e, hi, di = p[i], p[i + 1], d[i]
        while e < hi:
            if e != di:
                s += a[e] * x[j[e]]
            e += ONE
        x[i] = (b[i] - s) / a[di]
@nb.njit(cache=False, error_model="numpy")
def bwd_div(p, j, a, d, dinv, x, b):
    for i in range(x.size - 1, -1, -1):
        s = 0.0
        e, di = p[i], d[i]
        while e < di:
            s += a[e] * x[j[e]]
            e += ONE
        e = p[i + 1]
        while e > di + ONE:
            e -= ONE
            s += a[e] * x[j[e]]
        x[i] = (b[i] - s) / a[di]
@nb.njit(cache=False, error_model="numpy")
def fwd_div(p, j, a, d, dinv, x, b):
    for i in range(x.size):
        s = 0.0
        e, di = p[i], d[i]
        while e < di:
            s += a[e] * x[j[e]]
            e += ONE
        x[i] = (b[i] - s) / a[di]
pb = granular_problem(side_for_nodes(float(sys.argv[1]), 2), 1, full_step=True)
A, b, x0, info = ls._systems(pb, ["velocity"], 0.01)["velocity", "stiff"]
p, j, a = _unsigned_csr(A)
d = np.empty(A.shape[0], np.uint64); _diagonal_positions(p, j, d); dinv = 1.0 / a[d.astype(np.int64)]
fs = dict(bwd_old=bwd_old, bwd_div=bwd_div, bwd_new=bwd_new, fwd_div=fwd_div, fwd_inv=fwd_inv)
x = np.random.default_rng(0).standard_normal(A.shape[0])
for f in fs.values(): f(p, j, a, d, dinv, x.copy(), b)
t = {k: [] for k in fs}
for rep in range(11):
    for k, f in fs.items():
        y = x.copy(); c = time.perf_counter(); f(p, j, a, d, dinv, y, b); t[k].append((time.perf_counter() - c) * 1e3)
print({k: round(float(np.median(v)), 2) for k, v in t.items()})
