"""Compiled (numba) convex limiting, part 2: the limiter passes of :meth:`ConvexLimiter.update`.

After the prologue (:mod:`~kinetic_flow.solver.kernels_limiter`: antidiffusive
fluxes P_ij, the convex state V and the bounds of ρ and q per row), each pass
finds the closed-form density factor of every active pair
(:func:`_limit_rho`), brackets the root of Ψ = ρθ − q_min ρ^{γ_s} on the
pairs that still violate Ψ ≥ 0 by secant/Newton sweeps narrowed by a quadratic model's root
(:func:`_psi_sweeps`; :mod:`~kinetic_flow.solver.limiter_rays` Notes)
and applies the limited fluxes (:func:`_apply_pass`); the mathematics is that
of :mod:`~kinetic_flow.solver.limiter`, operation for operation, so the result
is bitwise that of the NumPy path under the conditions stated in
:mod:`~kinetic_flow.solver.kernels_limiter`.  Two details keep even the
control flow identical: the Newton sweeps stop only when the whole set of
pairs limited by Ψ has converged, as the vectorised sweeps do, and the
frictional pressure p_f, a Python callable of the closure, is evaluated by
NumPy between sweeps on the states that are above the frictional onset
(nowhere else is it non-zero).  Passes after the first visit only the pairs
still limited (and, in the second pass, only their rows), where the NumPy
code computes exact zeros elsewhere.  Ψ at a ray state is formed only where
its sign is not already fixed by the prologue's bound of q_min ρ^{γ_s} per
row (:func:`~.kernels_limiter._q_bound`; the power is a libm call of ~20 ns,
once per pair otherwise): the same bits.  The driver is
:mod:`~kinetic_flow.solver.compiled_limiter`.
"""
from __future__ import annotations

import math

import numpy as np

from .kernels import HAVE_NUMBA, jit, prange
from .kernels import _pow, _psi
from .kernels_limiter import _CV, _GS, _NU_ON, _RHO_ON, _RHO_P, _flux_row, _pairsum_row, _ray, _rho_eps, _row
from .kernels_riemann import _mn

__all__: list[str] = []   # kernels only; the driver is compiled_limiter.CompiledLimiter

#: relative half-width of the bracket placed around the root t_q of the quadratic model of Ψ along the
#: ray (both twins: here and limiter_rays.RayLimit._limit_psi); t_q (1 ± 2.5e-4) meets the sweeps'
#: 1e-3 t_r tolerance in one sweep where the model is that accurate
QUAD_HALF = 2.5e-4


def _limit_rho(V, P, lo_b, hi_b, q_b, q_hi, oi, alist, nact, t, kbuf, psi_k, lbuf, eos, sx, sc, fbuf, flag):
    """Density factor t of the active pairs (all if ``nact < 0``, else alist[:nact]; the
    others keep t = 1).  Returns (nk, nl): kbuf[:nk] the pairs then violating Ψ ≥ 0 (Ψ in
    psi_k), lbuf[:nl] those with t < 1, both in the order of the active pairs.
    Ψ = ρε/c_v − q_min ρ^{γ_s} is formed only where ρε/c_v < ``q_hi`` (the prologue's bound
    of the second term): elsewhere Ψ ≥ 0 holds without the power, and only the sign of Ψ is
    used there, so the result is the same bits.
    ``fbuf``, ``flag``: scratch, one entry per active pair (the parallel loop writes
    them, a serial one compacts)."""
    rho_p, cv, rho_on, nu_on, gs = eos[_RHO_P], eos[_CV], eos[_RHO_ON], eos[_NU_ON], eos[_GS]
    m = oi.size if nact < 0 else nact
    for e in prange(m):
        k = np.int64(e) if nact < 0 else alist[e]
        i = oi[k]
        r0, rp = V[i, 0], P[k, 0]
        hi, lo = hi_b[i], lo_b[i]
        rn = r0 + rp
        tk = 1.0
        fl = 0
        if rn > hi or rn < lo:
            to = ((hi - r0) if rn > hi else (lo - r0)) / rp
            tk = _mn(to if to > 0.0 else 0.0, 1.0)   # NaN -> 0
            fl = 1
        t[k] = tk
        x0, x1, x2, x3 = _ray(V, i, P, k, tk)
        re = _rho_eps(x0, x1, x2, x3)
        if x0 > rho_on:
            re -= x0 * _psi(x0 / rho_p, nu_on, sx, sc)
        a = re / cv
        if not (a >= q_hi[i]):      # else Ψ = a − q_min ρ^{γ_s} ≥ 0 (prologue), no power needed
            f = a - q_b[i] * _pow(x0, gs)
            if not (f >= 0.0) and tk > 0.0:
                fl += 2
            fbuf[e] = f
        flag[e] = fl
    nk = 0
    nl = 0
    for e in range(m):
        fl = flag[e]
        if fl != 0:
            k = np.int64(e) if nact < 0 else alist[e]
            if fl & 1:
                lbuf[nl] = k
                nl += 1
            if fl & 2:
                kbuf[nk] = k
                psi_k[nk] = fbuf[e]
                nk += 1
    return nk, nl


def _psi_sweeps(V, P, q_b, oi, ks, st, pfr, sweeps, eos, sx, sc):
    """Secant/Newton sweeps over all pairs ks, as ``ConvexLimiter._limit_psi``.

    ``sweeps == 0`` initialises the brackets st = (t_l, t_r, Ψ_l, Ψ_r, ok) from st[1] = t_r
    and st[3] = Ψ(t_r); otherwise runs one sweep over the brackets wider than 1e-3 t_r (p_f(ν)/ρ
    at V + t_r P in ``pfr``) and returns True when every bracket is within 1e-3 t_r.
    """
    rho_p, cv, rho_on, nu_on, gs = eos[_RHO_P], eos[_CV], eos[_RHO_ON], eos[_NU_ON], eos[_GS]
    if sweeps == 0:
        for e in prange(ks.size):
            i = oi[ks[e]]
            x0, x1, x2, x3 = _row(V, i)
            re = _rho_eps(x0, x1, x2, x3)
            if x0 > rho_on:
                re -= x0 * _psi(x0 / rho_p, nu_on, sx, sc)
            pl = re / cv - q_b[i] * _pow(x0, gs)
            ok = pl >= 0.0
            st[0, e], st[2, e], st[4, e] = 0.0, pl if ok else 0.0, ok
        return True
    wide = 0
    for e in prange(ks.size):
        k = ks[e]
        i = oi[k]
        qm = q_b[i]
        tl, tr, fl, fr = st[0, e], st[1, e], st[2, e], st[3, e]
        if tr - tl > 1e-3 * tr:            # else converged: left as it is (the NumPy ``active``)
            x0, x1, x2, x3 = _ray(V, i, P, k, tr)
            ux, uy = x1 / x0, x2 / x0
            nu = x0 / rho_p
            g = (_psi(nu, nu_on, sx, sc) if nu > nu_on else 0.0) + pfr[e]
            dkin = (P[k, 3] - ux * P[k, 1] - uy * P[k, 2] + 0.5 * (ux * ux + uy * uy) * P[k, 0]
                    - g * P[k, 0]) / cv
            dps = dkin - gs * qm * _pow(x0, gs - 1.0) * P[k, 0]
            ts = tl + fl * (tr - tl) / (fl - fr)     # secant root: good if concave
            tn = tr - fr / dps                       # Newton from t_r: bad if concave
            c0 = ts if (math.isfinite(ts) and ts > tl and ts < tr) else tl   # tl: no candidate
            c1 = tn if (math.isfinite(tn) and tn > tl and tn < tr) else tl
            # the root t_q of the quadratic through (t_l, Ψ_l), (t_r, Ψ_r) with slope dps at t_r:
            # t_q (1 ± QUAD_HALF), kept inside [c0, c1], bracket the root within 1e-3 t_r in one sweep
            # where the model holds (limiter_rays Notes)
            sl = tl - tr
            qa = (fl - fr - dps * sl) / (sl * sl)
            disc = dps * dps - 4.0 * qa * fr
            if disc >= 0.0:
                qq = -0.5 * (dps + math.copysign(math.sqrt(disc), dps))
                tq = tr + fr / qq
                q0, q1 = tq - QUAD_HALF * tq, tq + QUAD_HALF * tq
                if c0 > tl and c0 > q0:
                    q0 = c0
                if c1 > tl and c1 < q1:
                    q1 = c1
                if math.isfinite(q0) and math.isfinite(q1) and q0 > tl and q0 < q1 and q1 < tr:
                    c0, c1 = q0, q1
            for m in range(2):
                c = c0 if m == 0 else c1
                if c > tl:          # else neither good nor worse: Ψ(c) is not needed
                    x0, x1, x2, x3 = _ray(V, i, P, k, c)
                    re = _rho_eps(x0, x1, x2, x3)
                    if x0 > rho_on:
                        re -= x0 * _psi(x0 / rho_p, nu_on, sx, sc)
                    fc = re / cv - qm * _pow(x0, gs)
                    if fc >= 0.0:
                        tl, fl = c, fc
                    elif fc < 0.0 and c < tr:
                        tr, fr = c, fc
            st[0, e], st[1, e], st[2, e], st[3, e] = tl, tr, fl, fr
            if not (tr - tl <= 1e-3 * tr):
                wide += 1
    return wide == 0


def _apply_pass(U, rateH, t, tr, ltot, ddiff, m_ij, pptr, oi, oj, inv_m, dtv, UL, V, P, alist, nact,
                lbuf, nl, ks, last, w, wd, wm, mark, anew, G, hx, hy, buf):
    """One limiter pass after the l_ij of the active pairs are known (in ``t``).

    Symmetrises l (min(l_ij, l_ji), needed only where l < 1: lbuf[:nl] and ks), adds
    Σ_j w_ij P_ij, w = l (1 − Σ l of the earlier passes), to U^L (and V), keeps (1 − l) P,
    writes the next active pairs into ``anew`` and returns their number.  ``nact >= 0``
    (second pass only: every inactive pair then has w = 0 exactly) visits only the rows
    holding an active pair; ``nact < 0`` visits all.
    """
    n = U.shape[0]
    mass = m_ij.size > 0
    for e in range(nl + ks.size):
        k = lbuf[e] if e < nl else ks[e - nl]
        j = tr[k]
        s = _mn(t[k], t[j])
        t[k] = s
        t[j] = s
    dense = nact < 0
    if not dense:
        for i in range(n):
            mark[i] = False
        for e in range(nact):
            mark[oi[alist[e]]] = True
    for i in prange(n):
        f = dtv[i] * inv_m[i]
        x0 = x1 = x2 = x3 = 0.0
        if dense or mark[i]:
            a, b = pptr[i], pptr[i + 1]
            for k in range(a, b):
                wk = t[k] * (1.0 - ltot[k])
                w[k] = wk
                wd[k] = wk * ddiff[k]
                if mass:
                    wm[k] = wk * m_ij[k]
            if G.shape[0] > 0:
                x0, x1, x2, x3 = _flux_row(wd, G, hx, hy, oj, a, b, i, buf)
            else:
                x0, x1, x2, x3 = _pairsum_row(wd, U, a, b, oj, i)
            if mass:  # minus the consistent-mass part
                y0, y1, y2, y3 = _pairsum_row(wm, rateH, a, b, oj, i)
                x0, x1, x2, x3 = x0 - y0, x1 - y1, x2 - y2, x3 - y3
            x0, x1, x2, x3 = x0 * f, x1 * f, x2 * f, x3 * f
        UL[i, 0] += x0
        UL[i, 1] += x1
        UL[i, 2] += x2
        UL[i, 3] += x3
        if not last:
            V[i, 0] += x0
            V[i, 1] += x1
            V[i, 2] += x2
            V[i, 3] += x3
    na = 0
    for e in range(t.size if dense else nact):
        k = e if dense else alist[e]
        ltot[k] += w[k]
        if not last:
            f = 1.0 - t[k]
            if f > 0.0:
                P[k, 0] *= f
                P[k, 1] *= f
                P[k, 2] *= f
                P[k, 3] *= f
                anew[na] = k
                na += 1
    return na


if HAVE_NUMBA:
    _limit_rho, _psi_sweeps, _apply_pass = (jit(f, parallel=True) for f in (_limit_rho, _psi_sweeps, _apply_pass))
