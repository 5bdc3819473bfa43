"""Compiled (numba) Jacobi-preconditioned conjugate gradients on a CSR matrix.

The implicit parabolic step (:mod:`~kinetic_flow.solver.parabolic`) solves most
of its systems with Jacobi-PCG; through :func:`scipy.sparse.linalg.cg` each
iteration is a dozen NumPy calls on short vectors (the default scene's velocity
system: 25k unknowns, about 37 iterations per solve while the pile settles),
and the sparse product is only part of the time.  :func:`jacobi_pcg` runs the
same iteration as SciPy's ``cg`` (the same recurrences, the same stopping test
‖r‖ < rtol ‖b‖, checked before each iteration) in four passes per iteration,
each a ``prange`` loop.

Its inner products are not NumPy's: they are sums over fixed blocks of
:data:`BLOCK` entries, added block by block, so that the result does not depend
on the number of threads; they differ from ``np.dot`` by round-off, and the
iterates from SciPy's by a few ulps per iteration (the solution agrees to the
CG tolerance, the iteration count to ±1; tests/solver/test_kernels_cg.py).  Below
:data:`PARALLEL_MIN` unknowns, or on one thread, the same code runs serially (the same
bits).  The threaded kernels are compiled from copies of the functions under their own names
(:func:`~.kernels.variant`): until version 0.7.8 both shared numba's cache entry with the
serial ones and ran serially on any number of threads.
"""
from __future__ import annotations

import numpy as np

from .kernels import HAVE_NUMBA, current_threads, jit, prange, variant

__all__ = ["jacobi_pcg", "csr_product", "unsigned_pattern", "BLOCK", "PARALLEL_MIN"]

#: Entries per block of the inner products (the unit of their summation order).
BLOCK = 2048


def _nblocks(n):
    return (n + BLOCK - 1) // BLOCK


def _row_dot(indptr, indices, data, x, i):
    """Σ_e data[e] x[indices[e]] over row i, accumulated from zero in CSR order (SciPy's
    ``csr_matvec``).  The pattern is unsigned (:func:`unsigned_pattern`): with signed
    indices numba checks each access for a negative index, which made the product
    twice as slow as SciPy's."""
    a = 0.0
    e, hi = indptr[i], indptr[i + 1]
    while e < hi:
        a += data[e] * x[indices[e]]
        e += np.uint64(1)
    return a


def _total(part):
    """Σ_k part[k] in order: the blocks' partial sums added serially (the fixed summation order)."""
    s = 0.0
    for k in range(part.size):
        s += part[k]
    return s


def _pcg(indptr, indices, data, b, x, dinv, rtol, maxiter, r, z, p, q, part):
    """Jacobi-PCG in place on ``x``; returns (iterations, info) as SciPy's ``cg`` (info 0: converged)."""
    n = b.size
    nb = part.size
    for k in prange(nb):   # ‖b‖²
        s = 0.0
        for i in range(k * BLOCK, min(n, (k + 1) * BLOCK)):
            s += b[i] * b[i]
        part[k] = s
    bb = _total(part)
    if bb == 0.0:
        for i in range(n):
            x[i] = 0.0
        return 0, 0
    tol2 = rtol * rtol * bb
    for k in prange(nb):   # r = b − A x and ‖r‖²
        s = 0.0
        for i in range(k * BLOCK, min(n, (k + 1) * BLOCK)):
            a = _row_dot(indptr, indices, data, x, i)
            ri = b[i] - a
            r[i] = ri
            s += ri * ri
        part[k] = s
    rho_prev = 0.0
    for it in range(maxiter):
        if _total(part) < tol2:   # ‖r‖² of the last pass
            return it, 0
        for k in prange(nb):   # z = D⁻¹ r and ρ = r·z
            s = 0.0
            for i in range(k * BLOCK, min(n, (k + 1) * BLOCK)):
                zi = dinv[i] * r[i]
                z[i] = zi
                s += r[i] * zi
            part[k] = s
        rho = _total(part)
        beta = rho / rho_prev if it > 0 else 0.0
        for i in prange(n):   # p = z + β p
            p[i] = z[i] + beta * p[i] if it > 0 else z[i]
        for k in prange(nb):   # q = A p and p·q
            s = 0.0
            for i in range(k * BLOCK, min(n, (k + 1) * BLOCK)):
                a = _row_dot(indptr, indices, data, p, i)
                q[i] = a
                s += p[i] * a
            part[k] = s
        alpha = rho / _total(part)
        for k in prange(nb):   # x += α p, r −= α q and ‖r‖²
            s = 0.0
            for i in range(k * BLOCK, min(n, (k + 1) * BLOCK)):
                x[i] += alpha * p[i]
                ri = r[i] - alpha * q[i]
                r[i] = ri
                s += ri * ri
            part[k] = s
        rho_prev = rho
    return maxiter, maxiter


def _spmv(indptr, indices, data, x, y):
    """y = A x, row by row (each row's sum as :func:`_row_dot`: SciPy's order, so the same bits)."""
    for i in prange(y.size):
        y[i] = _row_dot(indptr, indices, data, x, i)


_pcg_serial, _spmv_serial = _pcg, _spmv
if HAVE_NUMBA:
    _row_dot, _total = jit(_row_dot, inline=True), jit(_total, inline=True)
    # the threaded twins are copies under other names: one function jitted twice shares numba's
    # cache entry, and both ran serially (kernels.variant)
    _pcg_serial, _pcg = jit(_pcg), jit(variant(_pcg, "_threaded"), parallel=True)
    _spmv_serial, _spmv = jit(_spmv), jit(variant(_spmv, "_threaded"), parallel=True)

#: Unknowns from which the threaded CG and product are used when numba runs on more than one
#: thread (two blocks: below, the threaded CG would have one block to share); otherwise the
#: serial ones (the same bits).  Two threads against one, on the default scene's systems
#: (3.3k–25.5k unknowns): the CG 1.2–1.7× faster (reports, *Version 0.7.8*).
PARALLEL_MIN = BLOCK + 1


def _threaded(n):
    """Whether a system of n unknowns takes the threaded kernels (:data:`PARALLEL_MIN`)."""
    return n >= PARALLEL_MIN and current_threads() > 1


def unsigned_pattern(A):
    """(indptr as uint64, indices as uint32) of the CSR matrix ``A``, for :func:`jacobi_pcg`."""
    if A.shape[1] >= 2 ** 32:
        raise ValueError(f"matrix of {A.shape[1]} columns: more than uint32 indices hold")
    return A.indptr.astype(np.uint64), A.indices.astype(np.uint32)


def csr_product(pattern, data, x):
    """A x for the CSR matrix with :func:`unsigned_pattern` ``pattern`` and values ``data``.

    The same bits as SciPy's ``A @ x`` (each row summed from zero in CSR order), on numba's
    threads from :data:`PARALLEL_MIN` rows.  The parabolic step maps its element coefficients
    to matrix values with such products (rows: the system's pattern entries).
    """
    indptr, indices = pattern
    y = np.empty(indptr.size - 1)
    kernel = _spmv if _threaded(y.size) else _spmv_serial
    kernel(indptr, indices, np.ascontiguousarray(data, dtype=float), np.ascontiguousarray(x, dtype=float), y)
    return y


def jacobi_pcg(A, b, x0, *, rtol: float, maxiter: int = 1000, pattern=None, diagonal=None):
    """Solve A x = b (A symmetric positive definite, CSR) by Jacobi-PCG from ``x0``.

    Parameters
    ----------
    A : scipy.sparse.csr_matrix
        With a non-zero diagonal.
    b, x0 : ndarray (n,)
        Right-hand side and starting point (not modified).
    rtol : float
        Stop when ‖b − A x‖₂ < rtol ‖b‖₂ (SciPy's ``cg`` with ``atol = 0``).
    maxiter : int
        Most iterations.
    pattern : tuple, optional
        :func:`unsigned_pattern` of ``A`` (computed here if not given; a caller solving
        on a fixed pattern keeps it).
    diagonal : ndarray (n,), optional
        The diagonal of ``A`` (``A.diagonal()`` if not given; a caller that knows where the
        diagonal sits in ``A.data`` passes it).

    Returns
    -------
    x : ndarray (n,)
    iterations : int
    info : int
        0 if converged, else ``maxiter`` (SciPy's convention).

    Notes
    -----
    Preconditioned CG (Saad, *Iterative Methods for Sparse Linear Systems*,
    2nd ed. (2003), Algorithm 9.1) with M = diag(A).
    """
    n = b.size
    x = np.array(x0, dtype=float)
    dinv = 1.0 / (A.diagonal() if diagonal is None else diagonal)
    r, z, p, q = np.empty(n), np.empty(n), np.zeros(n), np.empty(n)
    indptr, indices = unsigned_pattern(A) if pattern is None else pattern
    kernel = _pcg if _threaded(n) else _pcg_serial
    it, info = kernel(indptr, indices, np.ascontiguousarray(A.data, dtype=float), np.ascontiguousarray(b, float),
                    x, dinv, float(rtol), int(maxiter), r, z, p, q, np.empty(_nblocks(n)))
    return x, int(it), int(info)
