"""The low-order kernel's row loop, signed against unsigned CSR indices (12,722 rows of 7 random
columns), 1 and 2 threads; prints ms per call and whether the results agree.

usage: python bench_rows_unsigned.py
"""
import time, numpy as np, numba
from numba import njit, prange
from kinetic_flow.solver.kernels import reduceat_sum
n, deg = 12722, 7
rng = np.random.default_rng(0)
indptr = np.arange(0, n * deg + 1, deg, dtype=np.int64)
cols = rng.integers(0, n, n * deg).astype(np.int64)
cx, cy, d = rng.random(n*deg), rng.random(n*deg), rng.random(n*deg)
Fx, Fy, U = rng.random((n,4)), rng.random((n,4)), rng.random((n,4))
rhs = np.empty((n,4)); dsum = np.empty(n)
def body(U, indptr, cols, cx, cy, d, Fx, Fy, rhs, dsum):
    n = U.shape[0]
    for i in prange(n):
        lo, hi = indptr[i], indptr[i + 1]
        s = reduceat_sum(d, np.int64(lo), np.int64(hi))
        dsum[i] = s
        fx0 = fx1 = fx2 = fx3 = fy0 = fy1 = fy2 = fy3 = du0 = du1 = du2 = du3 = 0.0
        e = lo
        while e < hi:
            j = cols[e]
            a, b, w = cx[e], cy[e], d[e]
            fx0 += a * Fx[j, 0]; fx1 += a * Fx[j, 1]; fx2 += a * Fx[j, 2]; fx3 += a * Fx[j, 3]
            fy0 += b * Fy[j, 0]; fy1 += b * Fy[j, 1]; fy2 += b * Fy[j, 2]; fy3 += b * Fy[j, 3]
            du0 += w * U[j, 0]; du1 += w * U[j, 1]; du2 += w * U[j, 2]; du3 += w * U[j, 3]
            e += 1
        rhs[i, 0] = (du0 - s * U[i, 0]) - (fx0 + fy0)
        rhs[i, 1] = (du1 - s * U[i, 1]) - (fx1 + fy1)
        rhs[i, 2] = (du2 - s * U[i, 2]) - (fx2 + fy2)
        rhs[i, 3] = (du3 - s * U[i, 3]) - (fx3 + fy3)
src = body
signed = njit(parallel=True)(body)
import inspect, textwrap
code = inspect.getsource(body).replace("def body", "def body_u").replace("e += 1", "e += np.uint64(1)")
ns = {"np": np, "prange": prange, "reduceat_sum": reduceat_sum}; exec(code, ns)
uns = njit(parallel=True)(ns["body_u"])
def t(f, *a, n=300):
    f(*a); t0 = time.perf_counter()
    for _ in range(n): f(*a)
    return round((time.perf_counter() - t0) / n * 1e3, 3)
ipu, cu = indptr.astype(np.uint64), cols.astype(np.uint32)
r1 = rhs.copy()
for nt in (1, 2, 1, 2):
    numba.set_num_threads(nt)
    a = t(signed, U, indptr, cols, cx, cy, d, Fx, Fy, rhs, dsum); r1[:] = rhs
    b = t(uns, U, ipu, cu, cx, cy, d, Fx, Fy, rhs, dsum)
    print(nt, "signed", a, "unsigned", b, np.array_equal(r1, rhs))
