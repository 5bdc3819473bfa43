"""Compiled (numba) CG preconditioned by one V-cycle of a pyamg smoothed-aggregation hierarchy.

The parabolic step's AMG path (:meth:`~kinetic_flow.solver.parabolic_systems._System.solve`)
used SciPy's ``cg`` with pyamg's ``aspreconditioner()``.  That preconditioner is
``MultilevelSolver.solve(b, maxiter=1)``: besides the cycle, each application forms the
residual norm ‖b − A x‖ twice on the finest level (before and after the cycle; pyamg 5.4,
``multilevel.py``), and each level's smoother, residual, restriction and prolongation is a
separate Python call.  :func:`amg_pcg` runs the same V-cycle on the same hierarchy, and the
CG around it, in compiled loops:

- pre-smoothing: one forward Gauss–Seidel sweep from x = 0 (only the entries left of the
  diagonal meet non-zeros, so only they are read; the rows' indices must be sorted);
- the residual b − A x, from the entries right of the diagonal only (after a forward sweep
  from zero the others cancel b: :func:`_residual_after_forward`), then the restriction Pᵀ r
  as a product with Pᵀ stored as CSR;
- on the coarsest level x = A⁺ b with the pseudo-inverse (pyamg's default coarse solver
  ``'pinv'``);
- the prolongation x += P x_c and one backward Gauss–Seidel sweep (the pre-smoother's
  adjoint: the cycle is symmetric, as CG needs).

That is the cycle :func:`~kinetic_flow.solver.parabolic_systems.amg_hierarchy` asks pyamg for
(forward sweep before, backward after); levels pyamg stores as 2 × 2 blocks (BSR) are run
point by point in CSR, which is what pyamg's block Gauss–Seidel computes.  It differs from
pyamg's in the order of some sums (the residual's cancelled half, the backward sweep's, the
dense coarse product, the block products), in multiplying by the inverse diagonal instead of
dividing (the forward sweep 10 % faster): to round-off (tests/solver/test_kernels_amg.py).
On the stiff velocity system of ``benchmarks/run.py linear_solvers`` at 1e6 unknowns the first
version (sums in CSR order, divisions) took 57 ms per cycle against pyamg's 97 ms, the CG 2.8 s
against 4.6 s, with the same 39 iterations (one thread, session 35).

The loops are serial: a Gauss–Seidel sweep is a recurrence over the rows.  The CG's inner
products are plain serial sums (not the fixed blocks of :mod:`~.kernels_cg`: there is no
threaded twin whose bits they must match).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .kernels import jit
from .kernels_cg import unsigned_pattern

__all__ = ["CompiledHierarchy", "compile_hierarchy", "amg_pcg", "vcycle"]

_ONE = np.uint64(1)


def _gs_forward_from_zero(p, j, a, d, dinv, x, b):
    """One forward Gauss–Seidel sweep on x = 0: x_i = (b_i − Σ_{k<i} a_ik x_k) / a_ii, in row order
    (``dinv`` = 1 / a_ii)."""
    for i in range(x.size):
        s = 0.0
        e, di = p[i], d[i]
        while e < di:
            s += a[e] * x[j[e]]
            e += _ONE
        x[i] = (b[i] - s) * dinv[i]


def _residual_after_forward(p, j, a, d, x, r):
    """r = b − A x right after :func:`_gs_forward_from_zero`: there b_i − Σ_{k≤i} a_ik x_k = 0 up to
    round-off (that is how x_i was made), so r_i = −Σ_{k>i} a_ik x_k, the entries right of the
    diagonal only."""
    for i in range(x.size):
        s = 0.0
        e, hi = d[i] + _ONE, p[i + 1]
        while e < hi:
            s += a[e] * x[j[e]]
            e += _ONE
        r[i] = -s


def _gs_backward(p, j, a, d, dinv, x, b):
    """One backward Gauss–Seidel sweep: x_i = (b_i − Σ_{k≠i} a_ik x_k) / a_ii, rows last to first.

    Each row sums the entries left of the diagonal first, then those right of it from the
    last to the first: the entry of x_{i+1}, written by the row just before, comes last, so
    the sum's dependence chain on the sweep's previous row is one multiply-add long (in CSR
    order it ran through every entry right of the diagonal).
    """
    for i in range(x.size - 1, -1, -1):
        s = 0.0
        e, di = p[i], d[i]
        while e < di:
            s += a[e] * x[j[e]]
            e += _ONE
        e = p[i + 1]
        while e > di + _ONE:
            e -= _ONE
            s += a[e] * x[j[e]]
        x[i] = (b[i] - s) * dinv[i]


def _rows(p, j, a, x, y, b, mode):
    """Each row's product (M x)_i, summed from zero in CSR order, into y: y = M x (``mode`` 0),
    y += M x (1), or y = b − M x (2; the residual)."""
    for i in range(y.size):
        s = 0.0
        e, hi = p[i], p[i + 1]
        while e < hi:
            s += a[e] * x[j[e]]
            e += _ONE
        if mode == 0:
            y[i] = s
        elif mode == 1:
            y[i] += s
        else:
            y[i] = b[i] - s


def _vcycle(Ap, Aj, Ax, Ad, Adinv, Pp, Pj, Px, Rp, Rj, Rx, coarse_inv, bs, xs, rs, b, x):
    """x = one V-cycle applied to b from x = 0 (x is overwritten); the levels as tuples of arrays."""
    L = len(Ap)
    for lvl in range(L):   # down: smooth, restrict the residual
        bl = b if lvl == 0 else bs[lvl]
        xl = x if lvl == 0 else xs[lvl]
        _gs_forward_from_zero(Ap[lvl], Aj[lvl], Ax[lvl], Ad[lvl], Adinv[lvl], xl, bl)
        _residual_after_forward(Ap[lvl], Aj[lvl], Ax[lvl], Ad[lvl], xl, rs[lvl])
        _rows(Rp[lvl], Rj[lvl], Rx[lvl], rs[lvl], bs[lvl + 1], bl, 0)
    bc, xc = bs[L], xs[L]
    for i in range(xc.size):   # coarsest: x = A⁺ b
        s = 0.0
        for k in range(bc.size):
            s += coarse_inv[i, k] * bc[k]
        xc[i] = s
    for lvl in range(L - 1, -1, -1):   # up: prolong, smooth
        bl = b if lvl == 0 else bs[lvl]
        xl = x if lvl == 0 else xs[lvl]
        _rows(Pp[lvl], Pj[lvl], Px[lvl], xs[lvl + 1], xl, bl, 1)
        _gs_backward(Ap[lvl], Aj[lvl], Ax[lvl], Ad[lvl], Adinv[lvl], xl, bl)


def _dot(u, v):
    s = 0.0
    for i in range(u.size):
        s += u[i] * v[i]
    return s


def _pcg(indptr, indices, data, b, x, hier, rtol, maxiter, r, z, p, q):
    """AMG-PCG in place on ``x``: SciPy's ``cg`` recurrences and stopping test ‖r‖ < rtol ‖b‖,
    checked before each iteration; returns (iterations, info) (info 0: converged)."""
    bb = _dot(b, b)
    if bb == 0.0:
        x[:] = 0.0
        return 0, 0
    tol2 = rtol * rtol * bb
    _rows(indptr, indices, data, x, r, b, 2)
    rr = _dot(r, r)
    rho_prev = 0.0
    for it in range(maxiter):
        if rr < tol2:
            return it, 0
        _vcycle(*hier, r, z)
        rho = _dot(r, z)
        beta = rho / rho_prev if it > 0 else 0.0
        for i in range(p.size):
            p[i] = z[i] + beta * p[i] if it > 0 else z[i]
        pq = 0.0
        for i in range(q.size):   # q = A p and p·q
            a = 0.0
            e, hi = indptr[i], indptr[i + 1]
            while e < hi:
                a += data[e] * p[indices[e]]
                e += _ONE
            q[i] = a
            pq += p[i] * a
        alpha = rho / pq
        rr = 0.0
        for i in range(x.size):
            x[i] += alpha * p[i]
            ri = r[i] - alpha * q[i]
            r[i] = ri
            rr += ri * ri
        rho_prev = rho
    return maxiter, maxiter


_gs_forward_from_zero, _residual_after_forward, _gs_backward, _rows, _dot = (
    jit(f, inline=True) for f in (_gs_forward_from_zero, _residual_after_forward, _gs_backward, _rows, _dot))


def _diagonal_positions(p, j, d):
    """d[i] = the position of row i's diagonal entry (its last one); returns the rows without one."""
    missing = 0
    for i in range(d.size):
        d[i] = p[i + 1]
        e = p[i]
        while e < p[i + 1]:
            if j[e] == i:
                d[i] = e
            e += _ONE
        if d[i] == p[i + 1]:
            missing += 1
    return missing


_vcycle, _diagonal_positions = jit(_vcycle), jit(_diagonal_positions)
_pcg = jit(_pcg)


@dataclass(frozen=True)
class CompiledHierarchy:
    """A pyamg hierarchy's arrays for :func:`amg_pcg` (made by :func:`compile_hierarchy`).

    ``levels`` is the tuple of 17 arguments of the compiled cycle: per level above the coarsest
    the CSR arrays of A (indptr uint64, indices uint32, data), its diagonal's positions and
    inverse, P and Pᵀ (their values of ``transfer``'s type); the coarsest level's
    pseudo-inverse; and work vectors (b, x per level, r per level above the coarsest).
    """
    levels: tuple
    unknowns: int


def _unsigned_csr(M, values=float):
    """(indptr uint64, indices uint32, data as ``values``) of M as CSR with sorted indices (a copy if need be)."""
    M = M.tocsr()
    if not M.has_sorted_indices:
        M = M.sorted_indices()
    return *unsigned_pattern(M), np.ascontiguousarray(M.data, dtype=values)


def compile_hierarchy(ml, finest=None, *, transfer=np.float64) -> CompiledHierarchy:
    """The arrays of :func:`amg_pcg` for the pyamg ``MultilevelSolver`` ``ml`` (at least two levels).

    ``finest``, optional: the finest level's matrix as CSR, the one the hierarchy was built
    from (pyamg may hold it as BSR; converting 14M entries back took 0.1–0.2 s at 1e6 unknowns).
    ``transfer``: the type the prolongations P and restrictions Pᵀ are stored in (double by
    default).  ``np.float32`` keeps the cycle symmetric (Pᵀ is the transpose of the rounded P)
    and positive definite (the levels' matrices, pyamg's Galerkin products, stay double) and
    moves it by about 2e-8 relative, but did not pay: on the stiff velocity system of
    ``linear_solvers`` at 1e6 unknowns the same 39 iterations and the same solve time (1.00×
    in the median of seven interleaved rounds, ``docs/data/v0111/amg_transfer_precision.py``;
    one earlier measurement's 0.91× was not reproduced).  The whole cycle in single precision
    gave 0.91× but was not taken: a rounded level matrix may lose definiteness on a badly
    conditioned system.

    Raises
    ------
    ValueError
        With one level (pyamg then solves directly), or if a level's matrix lacks a diagonal entry.
    """
    lv = ml.levels
    if len(lv) < 2:
        raise ValueError("compile_hierarchy: the hierarchy has one level; nothing to cycle over")
    if finest is not None and finest.shape != lv[0].A.shape:
        raise ValueError(f"compile_hierarchy: finest is {finest.shape}, the hierarchy's level 0 {lv[0].A.shape}")
    A = [_unsigned_csr(finest if k == 0 and finest is not None else level.A) for k, level in enumerate(lv[:-1])]
    diag, dinv = [], []
    for k, (p, j, _) in enumerate(A):
        d = np.empty(p.size - 1, dtype=np.uint64)
        missing = _diagonal_positions(p, j, d)
        if missing:
            raise ValueError(f"compile_hierarchy: level {k}'s matrix lacks {missing} diagonal entries")
        diag.append(d)
        dinv.append(1.0 / A[k][2][d.astype(np.int64)])
    P = [_unsigned_csr(level.P, transfer) for level in lv[:-1]]
    R = [_unsigned_csr(level.P.T, transfer) for level in lv[:-1]]
    coarse_inv = np.ascontiguousarray(sla.pinv(lv[-1].A.toarray()))
    sizes = [level.A.shape[0] for level in lv]
    arrays = (tuple(a[0] for a in A), tuple(a[1] for a in A), tuple(a[2] for a in A), tuple(diag), tuple(dinv),
              tuple(a[0] for a in P), tuple(a[1] for a in P), tuple(a[2] for a in P),
              tuple(a[0] for a in R), tuple(a[1] for a in R), tuple(a[2] for a in R), coarse_inv,
              tuple(np.zeros(n) for n in sizes), tuple(np.zeros(n) for n in sizes),
              tuple(np.zeros(n) for n in sizes[:-1]))
    return CompiledHierarchy(levels=arrays, unknowns=sizes[0])


def vcycle(hier: CompiledHierarchy, b):
    """One V-cycle of ``hier`` applied to ``b`` from zero: pyamg's ``aspreconditioner() @ b``
    for the hierarchies of :func:`~.parabolic_systems.amg_hierarchy` (to round-off)."""
    x = np.zeros(hier.unknowns)
    _vcycle(*hier.levels, np.ascontiguousarray(b, dtype=float), x)
    return x


def amg_pcg(A, b, x0, hier: CompiledHierarchy, *, rtol: float, maxiter: int = 1000, pattern=None):
    """Solve A x = b (A symmetric positive definite, CSR) by CG preconditioned with ``hier``'s V-cycle.

    The arguments and the returned (x, iterations, info) are those of
    :func:`~.kernels_cg.jacobi_pcg` (the same stopping test, ‖b − A x‖₂ < rtol ‖b‖₂), with
    ``hier`` (:func:`compile_hierarchy`) in place of the diagonal; ``A`` may differ from the
    matrix the hierarchy was built from (a hierarchy reused across steps on one pattern).

    Notes
    -----
    Preconditioned CG (Saad, *Iterative Methods for Sparse Linear Systems*, 2nd ed. (2003),
    Algorithm 9.1) with M⁻¹ one symmetric V-cycle (the module docstring).
    """
    n = b.size
    if hier.unknowns != n:
        raise ValueError(f"amg_pcg: the hierarchy has {hier.unknowns} unknowns, the system {n}")
    if pattern is None:
        pattern = unsigned_pattern(A)
    x = np.array(x0, dtype=float)
    it, info = _pcg(pattern[0], pattern[1], np.ascontiguousarray(A.data, dtype=float), np.ascontiguousarray(b, float),
                    x, hier.levels, float(rtol), int(maxiter), np.empty(n), np.empty(n), np.zeros(n), np.empty(n))
    return x, int(it), int(info)
