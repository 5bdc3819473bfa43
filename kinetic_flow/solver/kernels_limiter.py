"""Compiled (numba) convex limiting, part 1: the prologue of :meth:`ConvexLimiter.update`.

The mathematics is that of :mod:`~kinetic_flow.solver.limiter` (read its
Notes), computed pair by pair instead of on whole arrays: smoothness
indicator, antidiffusive fluxes, U^L and its convex part, the bar-state
bounds of ρ and q; the passes that limit the fluxes against them are in
:mod:`~kinetic_flow.solver.kernels_passes`.  Every floating-point operation
is the one NumPy performs, in the same order (row sums as NumPy's reduction,
:func:`~.kernels.reduceat_sum`; sparse products accumulated from zero in CSR
order; ψ(ν) evaluated as SciPy's ``PPoly``), so the result is bitwise that
of the NumPy path unless γ_s or p_α is a power other than 0.5, 1 and 2
(NumPy then uses its own vectorised ``pow``: a few ulps).  Rows of at most
8 pairs sum their four components in one loop, in
:func:`~.kernels.reduceat_sum`'s order, instead of through a buffer (the
same bits).  The helpers here (the row sums, the state on a ray) are shared
with the passes.  The driver that calls these kernels is
:mod:`~kinetic_flow.solver.compiled_limiter`.
"""
from __future__ import annotations

import math

from .kernels import HAVE_NUMBA, jit, prange, reduceat_sum
from .kernels import _pow, _psi
from .kernels_riemann import _mn, _mx

__all__: list[str] = []   # kernels only; the driver is compiled_limiter.CompiledLimiter

# layout of the ``eos`` vector passed to the kernels
_RHO_P, _CV, _RHO_ON, _NU_ON, _GS = range(5)

# The helpers take scalars, or arrays but call nothing themselves; ψ (arrays sx, sc) is called
# from the kernel loops, in the branch of states above the onset.  Numba reference-counts the
# arrays handed through a helper that calls further: tens of nanoseconds per call.


def _rho_eps(x0, x1, x2, x3):
    """ρε = E − |m|²/(2ρ) of the state x; ρθ = (ρε − ρψ(ν))/c_v, the ψ term only above the onset."""
    return x3 - 0.5 * (x1 * x1 + x2 * x2) / x0


def _row(X, i):
    """The state X_i."""
    return X[i, 0], X[i, 1], X[i, 2], X[i, 3]


def _ray(V, i, P, k, t):
    """The state V_i + t P_k."""
    return V[i, 0] + t * P[k, 0], V[i, 1] + t * P[k, 1], V[i, 2] + t * P[k, 2], V[i, 3] + t * P[k, 3]


def _prologue(U, rate, gp, d, Fx, Fy, dtv, pptr, oi, oj, off, ev, mfrom, mto, cx, cy, beta, abs_beta,
              beta_sum, abs_beta_sum, inv_mlam, inv_m, r, csum, m_ij, power, drel, cap, eos, sx, sc,
              alpha, ddiff, P, rateH, UL, V, lo_b, hi_b, q_b, q_hi, G, hx, hy, var, rho, buf, rfull, qfull, qn):
    """Indicator, antidiffusive fluxes, U^L, its convex part V and the enlarged bounds.

    ``G`` (N, 8): nodal gradients (G_x | G_y) of the gradient viscosity, whose differences
    δ_ij are formed from G, hx, hy (:mod:`~kinetic_flow.solver.high_order`); empty: U_j − U_i.
    ``var``, ``rho`` (N), ``buf``, ``rfull``, ``qfull`` (pairs) and ``qn`` (2N) are scratch,
    written before they are read: the driver keeps them between calls, because arrays of
    pairs at 1e6 nodes are fresh pages from the kernel at every allocation.
    ``q_hi`` (N) receives :func:`_q_bound` of each row, for the test of :func:`_limit_rho`
    that skips the power.
    """
    rho_p, cv, rho_on, nu_on, gs = eos[_RHO_P], eos[_CV], eos[_RHO_ON], eos[_NU_ON], eos[_GS]
    n = U.shape[0]
    npair = oi.size
    for i in prange(n):
        rho[i] = U[i, 0]
    for i in prange(n):  # smoothness indicator of ρ and p
        a, b = pptr[i], pptr[i + 1]
        al = 0.0
        for g in range(2 if gp.size > 0 else 1):   # gp empty: ρ only
            gv = rho if g == 0 else gp
            gi = gv[i]
            s = 0.0
            if 0 < b - a <= 8:   # the row sum of reduceat_sum without the buffer (_flux_row)
                gj = gv[oj[a]]
                s += beta[a] * gj
                den0 = abs_beta[a] * abs(gj - gi)
                rest = -0.0
                for k in range(a + 1, b):
                    gj = gv[oj[k]]
                    s += beta[k] * gj
                    rest += abs_beta[k] * abs(gj - gi)
                den = den0 + rest
            else:
                for k in range(a, b):
                    gj = gv[oj[k]]
                    s += beta[k] * gj
                    buf[k] = abs_beta[k] * abs(gj - gi)
                den = reduceat_sum(buf, a, b)
            num = abs(s - beta_sum[i] * gi)
            if g == 0:
                var[i] = num / abs_beta_sum[i]
            al = _mx(al, num / (den + 1e-12 * abs(gi) * abs_beta_sum[i] + 1e-300))
        alpha[i] = _pow(_mn(al, 1.0), power)
    for k in prange(npair):
        i, j = oi[k], oj[k]
        ddiff[k] = d[off[k]] * (_mx(alpha[i], alpha[j]) - 1.0)
        w0 = (dtv[i] * inv_mlam[k]) * ddiff[k]
        if G.shape[0] > 0:
            for c in range(4):
                P[k, c] = w0 * _delta(G, hx, hy, i, j, k, c)
        else:
            for c in range(4):
                P[k, c] = w0 * (U[j, c] - U[i, c])
    if m_ij.size > 0:  # consistent-mass correction with the lumped high-order rate
        for i in prange(n):
            if G.shape[0] > 0:
                x0, x1, x2, x3 = _flux_row(ddiff, G, hx, hy, oj, pptr[i], pptr[i + 1], i, buf)
            else:
                x0, x1, x2, x3 = _pairsum_row(ddiff, U, pptr[i], pptr[i + 1], oj, i)
            rateH[i, 0] = rate[i, 0] + inv_m[i] * x0
            rateH[i, 1] = rate[i, 1] + inv_m[i] * x1
            rateH[i, 2] = rate[i, 2] + inv_m[i] * x2
            rateH[i, 3] = rate[i, 3] + inv_m[i] * x3
        for k in prange(npair):
            i, j = oi[k], oj[k]
            w1 = (dtv[i] * inv_mlam[k]) * m_ij[k]
            for c in range(4):
                P[k, c] += w1 * (rateH[i, c] - rateH[j, c])
    for i in prange(n):
        f = dtv[i] * inv_m[i]
        for c in range(4):
            UL[i, c] = U[i, c] + dtv[i] * rate[i, c]
            V[i, c] = UL[i, c] + f * (Fx[i, c] * csum[0, i] + Fy[i, c] * csum[1, i])
    # bar states on the evaluated pairs, mirrored to the others (ρ and q); q at U and V
    for e in prange(ev.size):
        k = ev[e]
        i, j = oi[k], oj[k]
        h = 0.5 / d[off[k]]
        ca, cb = cx[k] * h, cy[k] * h
        x0 = 0.5 * (U[i, 0] + U[j, 0]) - ((Fx[j, 0] - Fx[i, 0]) * ca + (Fy[j, 0] - Fy[i, 0]) * cb)
        x1 = 0.5 * (U[i, 1] + U[j, 1]) - ((Fx[j, 1] - Fx[i, 1]) * ca + (Fy[j, 1] - Fy[i, 1]) * cb)
        x2 = 0.5 * (U[i, 2] + U[j, 2]) - ((Fx[j, 2] - Fx[i, 2]) * ca + (Fy[j, 2] - Fy[i, 2]) * cb)
        x3 = 0.5 * (U[i, 3] + U[j, 3]) - ((Fx[j, 3] - Fx[i, 3]) * ca + (Fy[j, 3] - Fy[i, 3]) * cb)
        re = _rho_eps(x0, x1, x2, x3)
        if x0 > rho_on:
            re -= x0 * _psi(x0 / rho_p, nu_on, sx, sc)
        rfull[k], qfull[k] = x0, re / cv / _pow(x0, gs)
    for e in prange(2 * n):
        x0, x1, x2, x3 = _row(U, e) if e < n else _row(V, e - n)
        re = _rho_eps(x0, x1, x2, x3)
        if x0 > rho_on:
            re -= x0 * _psi(x0 / rho_p, nu_on, sx, sc)
        qn[e] = re / cv / _pow(x0, gs)
    for e in prange(mfrom.size):
        rfull[mto[e]] = rfull[mfrom[e]]
        qfull[mto[e]] = qfull[mfrom[e]]
    for i in prange(n):
        a, b = pptr[i], pptr[i + 1]
        rmin, rmax, qmin, qmax, vmax = rfull[a], rfull[a], qfull[a], qfull[a], var[oj[a]]
        for k in range(a + 1, b):
            rmin, rmax = _mn(rmin, rfull[k]), _mx(rmax, rfull[k])
            qmin, qmax = _mn(qmin, qfull[k]), _mx(qmax, qfull[k])
            vmax = _mx(vmax, var[oj[k]])
        rmin, rmax = _mn(rmin, U[i, 0]), _mx(rmax, U[i, 0])
        qmin, qmax = _mn(qmin, qn[i]), _mx(qmax, qn[i])
        drho = drel * _mx(var[i], vmax)
        rho_min = _mx((1.0 - r[i]) * rmin, rmin - drho)
        rho_max = _mn((1.0 + r[i]) * rmax, rmax + drho)
        if math.isfinite(cap):  # keep the relaxed bound inside ν < ν_max
            rho_max = _mn(rho_max, rmax + 0.5 * _mx(cap - rmax, 0.0))
        q_min = _mx(_mx((1.0 - r[i]) * qmin, 2.0 * qmin - qmax), 0.0)
        lo_b[i], hi_b[i] = _mn(rho_min, V[i, 0]), _mx(rho_max, V[i, 0])
        q_b[i] = _mn(q_min, _mx(qn[n + i], 0.0))
        q_hi[i] = _q_bound(q_b[i], hi_b[i], gs)


def _q_bound(q_min, rho_max, gs):
    """An upper bound of every rounded q_min · pow(ρ, γ_s) with ρ ≤ ρ_max (up to a few ulps), NaN if none.

    ρ ↦ q_min ρ^{γ_s} is increasing for γ_s > 0, and every ray state V_i + t P_ij that
    :func:`_limit_rho` tests has ρ ≤ ρ_max of its row up to a few ulps (t from the density
    bounds); the factor 1 + 1e-12 (about 4500 ulps) covers those and the roundings of the
    power and the products.
    """
    qh = q_min * _pow(rho_max, gs) * (1.0 + 1e-12)
    return qh if (gs > 0.0 and math.isfinite(qh)) else math.nan


def _pairsum_row(w, X, a, b, oj, i):
    """Σ_j w_ij (X_j − X_i) of row i (pairs a:b), as ``ConvexLimiter._pairsum`` (S @ X − Σ_j w_ij X_i)."""
    ws = reduceat_sum(w, a, b)
    s0 = s1 = s2 = s3 = 0.0
    for k in range(a, b):
        j, wk = oj[k], w[k]
        s0 += wk * X[j, 0]
        s1 += wk * X[j, 1]
        s2 += wk * X[j, 2]
        s3 += wk * X[j, 3]
    return s0 - ws * X[i, 0], s1 - ws * X[i, 1], s2 - ws * X[i, 2], s3 - ws * X[i, 3]


def _delta(G, hx, hy, i, j, k, c):
    """δ_ij of component c on pair k = (i, j), the expression of ``GradientDifferences``."""
    return (G[i, c] + G[j, c]) * hx[k] + (G[i, 4 + c] + G[j, 4 + c]) * hy[k]


def _flux_row(w, G, hx, hy, oj, a, b, i, buf):
    """Σ_j w_ij δ_ij of row i (pairs a:b), as ``np.add.reduceat(w * D[c])``; buf: scratch.

    Rows of at most 8 pairs (nearly all) in one loop over the four components: their sum is
    the first term plus the rest added in order from −0.0 (:func:`~.kernels.reduceat_sum`),
    the same operations as the per-component buffers that longer rows use."""
    if 0 < b - a <= 8:
        j = oj[a]
        s0 = w[a] * _delta(G, hx, hy, i, j, a, 0)
        s1 = w[a] * _delta(G, hx, hy, i, j, a, 1)
        s2 = w[a] * _delta(G, hx, hy, i, j, a, 2)
        s3 = w[a] * _delta(G, hx, hy, i, j, a, 3)
        r0 = r1 = r2 = r3 = -0.0
        for k in range(a + 1, b):
            j = oj[k]
            wk = w[k]
            r0 += wk * _delta(G, hx, hy, i, j, k, 0)
            r1 += wk * _delta(G, hx, hy, i, j, k, 1)
            r2 += wk * _delta(G, hx, hy, i, j, k, 2)
            r3 += wk * _delta(G, hx, hy, i, j, k, 3)
        return s0 + r0, s1 + r1, s2 + r2, s3 + r3
    for k in range(a, b):
        buf[k] = w[k] * _delta(G, hx, hy, i, oj[k], k, 0)
    s0 = reduceat_sum(buf, a, b)
    for k in range(a, b):
        buf[k] = w[k] * _delta(G, hx, hy, i, oj[k], k, 1)
    s1 = reduceat_sum(buf, a, b)
    for k in range(a, b):
        buf[k] = w[k] * _delta(G, hx, hy, i, oj[k], k, 2)
    s2 = reduceat_sum(buf, a, b)
    for k in range(a, b):
        buf[k] = w[k] * _delta(G, hx, hy, i, oj[k], k, 3)
    return s0, s1, s2, reduceat_sum(buf, a, b)


if HAVE_NUMBA:
    _rho_eps, _row, _ray, _q_bound = jit(_rho_eps), jit(_row), jit(_ray), jit(_q_bound)
    _pairsum_row = jit(_pairsum_row)
    _prologue = jit(_prologue, parallel=True)
    _delta, _flux_row = jit(_delta, inline=True), jit(_flux_row)
