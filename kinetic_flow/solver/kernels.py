"""Compiled (numba) kernels of the hyperbolic stage, with a switch between them and NumPy.

* :func:`~.kernels_riemann.lambda_max_pairs` (module
  :mod:`~kinetic_flow.solver.kernels_riemann`): λ_max over node pairs, the
  algorithm of :func:`kinetic_flow.solver.riemann.lambda_max`.
* :func:`low_order_terms`: the whole low-order right-hand side of
  :meth:`~kinetic_flow.solver.hyperbolic.Hyperbolic.prepare` in one kernel —
  λ_max on the evaluated pairs, d_ij = max(d_ij, d_ji) on the pattern, the
  Euler fluxes and, in one pass over the CSR rows, the row sums
  Σ_j d_ij, the Galerkin divergence Σ_j F(U_j)·c_ij and the diffusion
  Σ_j d_ij U_j.
* :mod:`~kinetic_flow.solver.kernels_limiter` and :mod:`~kinetic_flow.solver.kernels_passes`:
  the convex limiter's prologue and passes (driven by :mod:`~kinetic_flow.solver.compiled_limiter`).

The kernels reproduce the NumPy reference operation for operation: sparse
products accumulate each row from zero in CSR order (SciPy's ``csr_matvec``),
row sums follow NumPy's reduction order (:func:`reduceat_sum`), so that the
two paths agree bitwise except where NumPy evaluates a power other than
0.5, 1 and 2 with its own vectorised ``pow``, and in λ_max (NumPy's ``exp``/``log``
against libm's): there to a few ulps.

The NumPy path stays the reference and the fallback: it is used when numba
is not importable (:data:`HAVE_NUMBA`), when the environment variable
``KINETIC_FLOW_NUMBA=0`` is set, or while :data:`USE_NUMBA` is false (see
:func:`use_numba`); the switch is read at every call, so both paths can be
run in one process.  ``benchmarks/run.py throughput`` and ``kernels``
measure what the kernels gain.

The low-order kernel and the limiter's passes (and the compiled CG of
:mod:`~kinetic_flow.solver.kernels_cg`) run their loops over nodes and pairs in
``prange``, on numba's threads: as many as the machine has cores unless
``NUMBA_NUM_THREADS`` says otherwise, and one in a sweep's worker
(:func:`threads`).  Each iteration of such a loop writes only its own entries and
no floating-point sum crosses iterations, so the results are the same bits on
any number of threads (tests/solver/test_kernels.py); the compaction of the
limited pairs into lists stays serial, so their order is the serial one.

Compiled code is cached next to the sources (``cache=True``; the first run
compiles for about 10 s), in a folder named by a hash of all kernel sources
(:mod:`~kinetic_flow.solver.numba_cache`): numba's own cache does not follow edits
across files, and before version 0.7.8 a changed helper here left the cached
callers in ``kernels_limiter`` stale until ``__pycache__/*.nb[ic]`` was deleted.
"""
from __future__ import annotations

import math
import os
import types
from contextlib import contextmanager

import numpy as np

try:  # optional accelerator
    from numba import prange
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only without numba
    HAVE_NUMBA = False
    prange = range

from .kernels_riemann import _side_terms, _sound, _star_core, lambda_max_pairs, no_bound
from .numba_cache import cached_njit
from .riemann import TOL

__all__ = ["HAVE_NUMBA", "MAX_ROW", "USE_NUMBA", "jit", "variant", "lambda_max_pairs", "low_order_terms", "prange",
           "psi_table", "reduceat_sum", "rows_supported", "threads", "current_threads", "use_numba"]

#: Module-level switch: the compiled kernels are used while this is true (needs numba).
USE_NUMBA = HAVE_NUMBA and os.environ.get("KINETIC_FLOW_NUMBA", "1") != "0"


@contextmanager
def use_numba(flag: bool = True):
    """Context manager selecting the compiled (``True``) or the NumPy (``False``) path.

    Parameters
    ----------
    flag : bool
        Use the compiled kernels inside the block (ignored without numba).

    Yields
    ------
    bool
        Whether the compiled kernels are in use inside the block.
    """
    global USE_NUMBA
    old = USE_NUMBA
    USE_NUMBA = bool(flag) and HAVE_NUMBA
    try:
        yield USE_NUMBA
    finally:
        USE_NUMBA = old


def jit(fn=None, *, inline: bool = False, parallel: bool = False):
    """``numba.njit(cache=True, error_model="numpy")`` when numba is importable, else ``fn``.

    The cache is :func:`~.numba_cache.cached_njit`'s: a folder named by a hash of all kernel
    sources, so that an edit to a helper in one file recompiles its callers in the others.

    The NumPy error model makes x/0 give ±inf or NaN, as in the NumPy reference.
    ``inline=True`` inlines the function into its (compiled) callers: a call that
    passes arrays costs tens of nanoseconds of reference counting otherwise.
    ``parallel=True`` runs the kernel's ``prange`` loops on numba's threads
    (:func:`numba.set_num_threads`; see :func:`threads`).  Every such loop writes
    only its own iteration's entries and reduces nothing in floating point, so the
    result does not depend on the number of threads (bitwise).
    """
    if fn is None:
        return lambda f: jit(f, inline=inline, parallel=parallel)
    if HAVE_NUMBA:
        return cached_njit(error_model="numpy", inline="always" if inline else "never", parallel=parallel)(fn)
    return fn


def variant(fn, suffix: str):
    """A copy of the plain function ``fn`` named ``fn.__name__ + suffix``, to compile it a second way.

    numba's on-disk cache names its files by the function's module and qualified name and keys
    their index by signature and bytecode, not by the compiler options, so ``jit(f)`` and
    ``jit(f, parallel=True)`` share one cache entry and the second dispatcher loads the first
    one's machine code (numba issue #6845): both ran serially, or both threaded, whichever was
    compiled first.  The copy has cache files of its own.
    """
    g = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + suffix, fn.__defaults__, fn.__closure__)
    g.__qualname__ = fn.__qualname__ + suffix
    g.__doc__, g.__module__, g.__kwdefaults__ = fn.__doc__, fn.__module__, fn.__kwdefaults__
    return g


def current_threads() -> int:
    """The number of threads the parallel kernels run on now (1 without numba)."""
    if not HAVE_NUMBA:
        return 1
    import numba
    return int(numba.get_num_threads())


@contextmanager
def threads(n: int | None):
    """Run the parallel kernels inside the block on ``n`` threads (None: leave numba's setting).

    Parameters
    ----------
    n : int or None
        At least 1 and at most numba's ``NUMBA_NUM_THREADS`` (the machine's cores
        unless that environment variable says otherwise).

    Raises
    ------
    ValueError
        If ``n`` is outside that range.
    """
    if n is None or not HAVE_NUMBA:
        yield
        return
    import numba
    top = numba.config.NUMBA_NUM_THREADS
    if not 1 <= int(n) <= top:
        raise ValueError(f"threads: {n!r} must be between 1 and {top} (NUMBA_NUM_THREADS)")
    old = numba.get_num_threads()
    numba.set_num_threads(int(n))
    try:
        yield
    finally:
        numba.set_num_threads(old)


def _block_sum(a, lo, n):
    """NumPy's pairwise sum of a[lo:lo+n] for n <= 128 (the inner loop of its float add reduction)."""
    if n < 8:
        res = -0.0
        for k in range(lo, lo + n):
            res += a[k]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        k = lo + i
        r0 += a[k]
        r1 += a[k + 1]
        r2 += a[k + 2]
        r3 += a[k + 3]
        r4 += a[k + 4]
        r5 += a[k + 5]
        r6 += a[k + 6]
        r7 += a[k + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


#: Longest CSR row (entries) whose sum :func:`reduceat_sum` reproduces bitwise.
MAX_ROW = 129


def reduceat_sum(a, lo, hi):
    """``np.add.reduceat`` of one segment a[lo:hi], a[lo] + pairwise(rest): bitwise for
    ``0 < hi - lo <= MAX_ROW`` (longer rows: NumPy splits the sum further; the wrappers
    use the NumPy path then)."""
    if hi - lo == 1:
        return a[lo]
    return a[lo] + _block_sum(a, lo + 1, hi - lo - 1)


def rows_supported(indptr) -> bool:
    """Whether every CSR row of ``indptr`` is short enough for the compiled row sums."""
    return indptr.size < 2 or int(np.max(np.diff(indptr))) <= MAX_ROW


def _pow(x, e):
    """x ** e as NumPy computes an array to a scalar power (exact fast paths for 0, ±1, 0.5, 2)."""
    if e == 1.0:
        return x
    if e == 2.0:
        return x * x
    if e == 0.5:
        return math.sqrt(x)
    if e == 0.0:
        return 1.0
    if e == -1.0:
        return 1.0 / x
    return x ** e


def _psi(nu, nu_on, sx, sc):
    """ψ(ν) as :meth:`Thermo.psi`: SciPy's PPoly evaluation of the table above the onset, else 0."""
    m = sx.size
    if m == 0 or not (nu > nu_on):
        return 0.0
    if nu >= sx[m - 1]:
        k = m - 2
    elif nu < sx[0]:
        k = 0
    else:  # sx[k] <= nu < sx[k + 1]
        lo, hi = 0, m - 2
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if nu < sx[mid]:
                hi = mid - 1
            else:
                lo = mid
        k = lo
    s = nu - sx[k]
    res = 0.0
    z = 1.0
    deg = sc.shape[0]
    for kp in range(deg):
        res = res + sc[deg - kp - 1, k] * z
        if kp < deg - 1:
            z *= s
    return res


def psi_table(thermo):
    """(breakpoints, coefficients) of the ψ table of a :class:`Thermo` for :func:`_psi`, or None
    if the table is not a plain 1-D SciPy ``PPoly``."""
    if not thermo._psi_table:
        return np.empty(0), np.empty((1, 0))
    sp, = thermo._psi_table
    x, c = getattr(sp, "x", None), getattr(sp, "c", None)
    if (x is None or c is None or c.ndim != 2 or c.dtype != np.float64 or sp.extrapolate is not True
            or getattr(sp, "axis", 0) != 0 or not np.all(np.diff(x) > 0)):
        return None
    return np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(c)


def _low_order(U, u, p, lnp, gam, c, ev, oi, oj, nx, ny, cn, mirror, transpose, indptr, cols, cx, cy,
               iterations, tol, Dfull, d, dsum, rhs, Fx, Fy):
    """The kernel of :func:`low_order_terms`; False if some λ_max is not finite.

    λ_max per pair is :func:`~.kernels_riemann._star_bound`'s, with a side's √(γ p/ρ) and
    e^{−q ln p} formed once per node at its own γ_Z and used where the pair's γ is that γ_Z
    (:func:`~.kernels_riemann._side_terms`): the same bits, one ``sqrt`` and one ``exp`` fewer
    per pair on average.
    """
    rho = U[:, 0]
    n = U.shape[0]
    # each node's a = √(γ_Z p/ρ) and e^{−q ln p}, q = (γ_Z − 1)/(2γ_Z): a pair at γ = min(γ_Z,i, γ_Z,j)
    # takes them from the side whose γ_Z that is (one function, _sound, so the same bits)
    az, ez = np.empty(n), np.empty(n)
    for i in prange(n):
        az[i], ez[i] = _sound(gam[i], rho[i], p[i], lnp[i])
    bad = 0
    for k in prange(ev.size):
        a, b = oi[k], oj[k]
        ua = u[a, 0] * nx[k] + u[a, 1] * ny[k]
        ub = u[b, 0] * nx[k] + u[b, 1] * ny[k]
        g = min(gam[a], gam[b])
        aa, ea = _side_terms(g, gam[a], rho[a], p[a], lnp[a], az[a], ez[a])
        ab, eb = _side_terms(g, gam[b], rho[b], p[b], lnp[b], az[b], ez[b])
        lam = _star_core(rho[a], ua, p[a], lnp[a], aa, ea, rho[b], ub, p[b], lnp[b], ab, eb, g,
                         iterations, tol)[1]
        lam = max(lam, c[a] - ua, ub + c[b])  # never below the acoustic speeds
        if not math.isfinite(lam):
            bad += 1
        Dfull[ev[k]] = lam * cn[k]
    if bad:
        return False
    for k in prange(mirror.size):
        Dfull[transpose[mirror[k]]] = Dfull[mirror[k]]
    for e in prange(d.size):
        x, y = Dfull[e], Dfull[transpose[e]]
        d[e] = x if (x >= y or x != x) else y  # np.maximum
    for i in prange(n):
        ux, uy, pi = u[i, 0], u[i, 1], p[i]
        Fx[i, 0] = U[i, 1]
        Fx[i, 1] = U[i, 1] * ux + pi
        Fx[i, 2] = U[i, 2] * ux
        Fx[i, 3] = ux * (U[i, 3] + pi)
        Fy[i, 0] = U[i, 2]
        Fy[i, 1] = U[i, 1] * uy
        Fy[i, 2] = U[i, 2] * uy + pi
        Fy[i, 3] = uy * (U[i, 3] + pi)
    for i in prange(n):  # one pass per row, each sum accumulated from zero in CSR order
        lo, hi = indptr[i], indptr[i + 1]
        s = reduceat_sum(d, lo, hi)
        dsum[i] = s
        # Σ c^x F^x, Σ c^y F^y, Σ d U per component
        fx0 = fx1 = fx2 = fx3 = fy0 = fy1 = fy2 = fy3 = du0 = du1 = du2 = du3 = 0.0
        for e in range(lo, hi):
            j = cols[e]
            a, b, w = cx[e], cy[e], d[e]
            fx0 += a * Fx[j, 0]
            fx1 += a * Fx[j, 1]
            fx2 += a * Fx[j, 2]
            fx3 += a * Fx[j, 3]
            fy0 += b * Fy[j, 0]
            fy1 += b * Fy[j, 1]
            fy2 += b * Fy[j, 2]
            fy3 += b * Fy[j, 3]
            du0 += w * U[j, 0]
            du1 += w * U[j, 1]
            du2 += w * U[j, 2]
            du3 += w * U[j, 3]
        rhs[i, 0] = (du0 - s * U[i, 0]) - (fx0 + fy0)
        rhs[i, 1] = (du1 - s * U[i, 1]) - (fx1 + fy1)
        rhs[i, 2] = (du2 - s * U[i, 2]) - (fx2 + fy2)
        rhs[i, 3] = (du3 - s * U[i, 3]) - (fx3 + fy3)
    return True


if HAVE_NUMBA:
    _block_sum = jit(_block_sum, inline=True)
    _pow, _psi = jit(_pow), jit(_psi)
    reduceat_sum = jit(reduceat_sum, inline=True)
    _low_order = jit(_low_order, parallel=True)


def low_order_terms(hyp, U, prim, waves=None):
    """Graph viscosity, fluxes and low-order right-hand side of one stage (compiled).

    Parameters
    ----------
    hyp : Hyperbolic
        Supplies the pattern, the evaluated pairs, their unit normals and γ_Z, c.
    U : ndarray, shape (N, 4)
        Conserved state.
    prim : tuple
        Its primitive state (ν, u, θ, p), as :meth:`Hyperbolic.primitive_checked`.
    waves : tuple, optional
        (γ_Z, c) per node, as :meth:`Hyperbolic._wave_inputs` (computed if not given).

    Returns
    -------
    tuple or None
        ``(d, dsum, rhs, Fx, Fy)``: d_ij on the pattern (zero diagonal) and Σ_j d_ij, as
        :meth:`Hyperbolic.graph_viscosity`; Σ_j [d_ij (U_j − U_i) − F(U_j)·c_ij] (N, 4)
        before the weak boundary terms; the Euler fluxes, as :meth:`Hyperbolic.flux`.
        None where the pattern has a row longer than :data:`MAX_ROW`.
    """
    ops = hyp.ops
    if ops.max_row > MAX_ROW:   # rows_supported(ops.indptr), cached on the operators
        return None
    n = ops.n_nodes
    gam, c = hyp._wave_inputs(prim) if waves is None else waves
    U = np.ascontiguousarray(U, dtype=float)
    d, dsum = np.empty(ops.nnz), np.empty(n)
    rhs, Fx, Fy = np.empty((n, 4)), np.empty((n, 4)), np.empty((n, 4))
    p = np.ascontiguousarray(prim[3])
    with np.errstate(divide="ignore"):
        lnp = np.log(p)
    ok = _low_order(U, np.ascontiguousarray(prim[1]), p, lnp, np.ascontiguousarray(gam),
                    np.ascontiguousarray(c), hyp.off, hyp.oi, hyp.oj, hyp.nx, hyp.ny, hyp.cn, hyp.mirror,
                    ops.transpose, ops.indptr, ops.cols, ops.cx, ops.cy, hyp.sweeps, TOL, hyp._Dfull,
                    d, dsum, rhs, Fx, Fy)
    if not ok:
        raise no_bound()
    return d, dsum, rhs, Fx, Fy
