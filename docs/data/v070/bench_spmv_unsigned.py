"""numba CSR products, signed against unsigned indices, 1 and 2 threads, against SciPy (a 2D
Poisson pattern of 51,200 rows, Kronecker with 2x2 blocks).

usage: python bench_spmv_unsigned.py
"""
import time, numpy as np, numba
from numba import njit, prange
import pyamg, scipy.sparse as sp
A = (pyamg.gallery.poisson((160,160), format="csr")).tocsr()
A = sp.kron(A, np.ones((2,2))).tocsr() + sp.eye(2*25600)
A=A.tocsr(); print(A.shape, A.nnz)
x = np.random.rand(A.shape[0]); y = np.empty_like(x)
def _mv(ip, ix, d, x, y):
    for i in prange(y.size):
        a = 0.0
        for e in range(ip[i], ip[i+1]):
            a += d[e]*x[ix[e]]
        y[i] = a
# the same loop compiled twice: without parallel=True, numba runs prange as range
mv_serial, mv_par = njit(_mv), njit(parallel=True)(_mv)
B=2048
@njit(parallel=True)
def mv_blk(ip, ix, d, x, y, part):
    n=y.size
    for k in prange(part.size):
        s=0.0
        for i in range(k*B, min(n,(k+1)*B)):
            a = 0.0
            for e in range(ip[i], ip[i+1]):
                a += d[e]*x[ix[e]]
            y[i] = a
            s += a*x[i]
        part[k]=s
part=np.empty((y.size+B-1)//B)
def t(f, *a, n=200):
    f(*a); t0=time.perf_counter()
    for _ in range(n): f(*a)
    return round((time.perf_counter()-t0)/n*1e3,3)
for idx in (A.indices, A.indices.astype(np.int64)):
  ip = A.indptr if idx.dtype==np.int32 else A.indptr.astype(np.int64)
  for nt in (1,2):
    numba.set_num_threads(nt)
    print(idx.dtype, nt, "scipy", t(lambda: A@x), "serial", t(mv_serial, ip, idx, A.data, x, y), "par", t(mv_par, ip, idx, A.data, x, y), "blk", t(mv_blk, ip, idx, A.data, x, y, part))
@njit(parallel=True)
def mv_u(ip, ix, d, x, y):
    for i in prange(y.size):
        a = 0.0
        lo = np.uint64(ip[i]); hi = np.uint64(ip[i+1])
        e = lo
        while e < hi:
            a += d[e]*x[ix[e]]
            e += np.uint64(1)
        y[i] = a
ipu = A.indptr.astype(np.uint64); ixu = A.indices.astype(np.uint32)
for nt in (1,2):
    numba.set_num_threads(nt)
    print("unsigned", nt, "scipy", t(lambda: A@x), "u", t(mv_u, ipu, ixu, A.data, x, y))
