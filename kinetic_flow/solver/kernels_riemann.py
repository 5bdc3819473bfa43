"""Compiled (numba) λ_max over node pairs: the algorithm of :func:`~.riemann.lambda_max`.

The bound is that of :func:`kinetic_flow.solver.riemann.lambda_max` (two-rarefaction
pressure where it is exact or verified, the two-shock "failsafe" root where
φ(p_max) < 0, bracket tightened by Newton-from-below / secant / geometric-mean
steps until λ is within ``TOL`` of its lower end), written as a scalar function
applied in one pass over the pairs, so no temporaries are allocated.

Powers with a non-integer exponent are evaluated as :math:`x^q = e^{q\\ln x}`
with :math:`\\ln p` taken once per node (``lnp``), not once per pair and power:
the rarefaction branch :math:`(p/p_K)^q = e^{q(\\ln p - \\ln p_K)}` needs one
``exp`` per side and one ``log`` per candidate pressure (shared by both sides,
and only when a side is in rarefaction).  The two-rarefaction pressure is carried
as :math:`r = \\tilde p^{\\,q}`: with :math:`e_K = e^{-q\\ln p_K}` (formed per node),
:math:`(\\tilde p/p_K)^q = r e_K`, so the branch tests and the rarefaction terms of
:math:`\\phi(\\tilde p)` need no power, and :math:`\\tilde p` itself is formed only
where it lies strictly between p_min and p_max (or is returned).  The NumPy
reference uses the same formulas, so the two paths agree to a few ulps (libm
against NumPy's ``exp``/``log``); ``benchmarks/run.py throughput`` measures what
it gains.

Without numba the functions are the plain Python ones (used by nobody: the
NumPy path of :mod:`~kinetic_flow.solver.hyperbolic` calls
:func:`~.riemann.lambda_max`).
"""
from __future__ import annotations

import math

import numpy as np

from .numba_cache import cached_njit
from .riemann import ITERATIONS, TOL

try:  # optional accelerator
    import numba  # noqa: F401
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only without numba
    HAVE_NUMBA = False

__all__ = ["lambda_max_pairs", "no_bound", "star_bounds", "weak_inflow_terms"]


def _ln(p):
    """ln p, −inf for p ≤ 0 (where (p/p_K)^q is 0)."""
    return math.log(p) if p > 0.0 else -math.inf


def _shock_factor(p, rho, pz, g):
    """√(A_K/(p + B_K)), A_K = 2/((γ + 1)ρ_K), B_K = (γ − 1)/(γ + 1) p_K: f_K(p) = (p − p_K) times
    this on the shock branch."""
    return math.sqrt(2.0 / ((g + 1.0) * rho) / (p + (g - 1.0) / (g + 1.0) * pz))


def _f_side(p, lnp, rho, pz, lnpz, a, g, q):
    """Toro's f_K(p) (shock branch for p > p_K), with ln p and ln p_K given."""
    if p > pz:
        return (p - pz) * _shock_factor(p, rho, pz, g)
    return 2.0 * a / (g - 1.0) * (math.exp(q * (lnp - lnpz)) - 1.0)


def _df_side(p, lnp, rho, pz, lnpz, a, g, q):
    """f_K'(p); the rarefaction branch (p/p_K)^(−(γ+1)/(2γ))/(ρ a), (γ+1)/(2γ) = q + 1/γ."""
    if p > pz:
        A = 2.0 / ((g + 1.0) * rho)
        B = (g - 1.0) / (g + 1.0) * pz
        return math.sqrt(A / (p + B)) * (1.0 - 0.5 * (p - pz) / (p + B))
    return math.exp(-(q + 1.0 / g) * (lnp - lnpz)) / (rho * a)


def _phi(p, rL, pL, lpL, aL, rR, pR, lpR, aR, g, q, du):
    """φ(p) = f_L(p) + f_R(p) + u_R − u_L; ln p only when a side is in rarefaction."""
    lnp = _ln(p) if p <= max(pL, pR) else 0.0
    return _f_side(p, lnp, rL, pL, lpL, aL, g, q) + _f_side(p, lnp, rR, pR, lpR, aR, g, q) + du


def _speed(p_hat, uL, pL, aL, uR, pR, aR, gg):
    """max(−λ_1⁻, λ_3⁺, 0) for a star pressure p̂ (Guermond–Popov 2016, Eq. (3.9))."""
    l1 = uL - aL * math.sqrt(1.0 + gg * max(p_hat - pL, 0.0) / pL)
    l3 = uR + aR * math.sqrt(1.0 + gg * max(p_hat - pR, 0.0) / pR)
    return max(-l1, l3, 0.0)


def _lambda_one(rL, uL, pL, lpL, rR, uR, pR, lpR, g, iterations, tol):
    return _star_bound(rL, uL, pL, lpL, rR, uR, pR, lpR, g, iterations, tol)[1]


def _star_bound(rL, uL, pL, lpL, rR, uR, pR, lpR, g, iterations, tol):
    """(p̂, λ(p̂)): the guaranteed upper bound on the star pressure and the wave speed it gives."""
    aL, eL = _sound(g, rL, pL, lpL)
    aR, eR = _sound(g, rR, pR, lpR)
    return _star_core(rL, uL, pL, lpL, aL, eL, rR, uR, pR, lpR, aR, eR, g, iterations, tol)


def _sound(g, rho, p, lp):
    """(a, e^{−q ln p}) of one side at γ = g: a = √(γ p/ρ), q = (γ − 1)/(2γ)."""
    return math.sqrt(g * p / rho), math.exp(-((g - 1.0) / (2.0 * g)) * lp)


def _side_terms(g, gz, rho, p, lp, a_z, e_z):
    """:func:`_sound` of one side at γ = g: the node's own values (a_z, e_z, :func:`_sound` at its
    γ_Z = gz) when g is that γ_Z, else evaluated here."""
    if gz == g:
        return a_z, e_z
    return _sound(g, rho, p, lp)


def _p_tr(r, q, p_max):
    """The two-rarefaction pressure p̃ = r^{1/q} from r = p̃^q (4 p_max where it overflows)."""
    # (num/den)^(1/q) overflows for hypersonic collisions at γ → 1: then start from 4 p_max
    lr = math.log(max(r, 1e-300)) / q
    return math.exp(lr) if lr < 700.0 else 4.0 * p_max


def _f_tr(t, p_tr, rho, pz, a, g):
    """f_K(p̃) given t = (p̃/p_K)^q = r e^{−q ln p_K}: shock branch where t > 1, else no power."""
    if t > 1.0:
        return (p_tr - pz) * _shock_factor(p_tr, rho, pz, g)
    return 2.0 * a / (g - 1.0) * (t - 1.0)


def _star_core(rL, uL, pL, lpL, aL, eL, rR, uR, pR, lpR, aR, eR, g, iterations, tol):
    """:func:`_star_bound` given each side's sound speed a_K = √(γ p_K/ρ_K) and e_K = e^{−q ln p_K}.

    The two-rarefaction pressure enters as r = p̃^q = num/den: p̃ > p_K exactly when
    t_K = r e_K = (p̃/p_K)^q > 1, and the rarefaction branch of f_K(p̃) is 2a_K/(γ − 1)(t_K − 1),
    so p̃ itself (one ``log``, one ``exp``) is formed only where p_min < p̃ < p_max, or returned.
    """
    q = (g - 1.0) / (2.0 * g)
    gg = (g + 1.0) / (2.0 * g)
    num = max(aL + aR - 0.5 * (g - 1.0) * (uR - uL), 0.0)
    r = num / (aL * eL + aR * eR)
    tL, tR = r * eL, r * eR
    p_min, p_max = min(pL, pR), max(pL, pR)
    if not (max(tL, tR) > 1.0):  # p̃ <= p_min, two rarefactions: p̃ is p*; λ(p̃) needs no p̃
        l1, l3 = uL - aL, uR + aR
        return _p_tr(r, q, p_max), max(-l1, l3, 0.0)
    du = uR - uL
    # shock factors sqrt(A_K/(p_max + B_K)); φ(p_max) needs no power
    sL, sR = _shock_factor(p_max, rL, pL, g), _shock_factor(p_max, rR, pR, g)
    phi_max = (p_max - pL) * sL + (p_max - pR) * sR + du
    if phi_max < 0.0:  # p* > p_max, two shocks: the failsafe root
        rm = math.sqrt(p_max)
        xL, xR = rm * sL, rm * sR
        a = xL + xR
        c = pL * xL + pR * xR
        root = (math.sqrt(du * du + 4.0 * a * c) - du) / (2.0 * a)
        lo, hi = p_max, root * root
    else:  # p* <= p_max; the two-rarefaction pressure when it is an upper bound
        lo, hi = p_min, p_max
        if min(tL, tR) < 1.0:  # p̃ < p_max
            p_tr = _p_tr(r, q, p_max)
            if _f_tr(tL, p_tr, rL, pL, aL, g) + _f_tr(tR, p_tr, rR, pR, aR, g) + du >= 0.0:
                hi = p_tr
            else:
                lo = p_tr
    lam_hi = _speed(hi, uL, pL, aL, uR, pR, aR, gg)
    if iterations > 0 and lam_hi > (1.0 + tol) * _speed(lo, uL, pL, aL, uR, pR, aR, gg):
        fl = _phi(lo, rL, pL, lpL, aL, rR, pR, lpR, aR, g, q, du)
        fh = _phi(hi, rL, pL, lpL, aL, rR, pR, lpR, aR, g, q, du)
        for _ in range(iterations):
            llo = _ln(max(lo, 1e-300))
            dphi = (_df_side(lo, llo, rL, pL, lpL, aL, g, q)
                    + _df_side(lo, llo, rR, pR, lpR, aR, g, q))
            sec = hi - fh * (hi - lo) / (fh - fl) if fh != fl else hi
            newt = lo - fl / dphi if dphi > 0 else lo
            if not (lo <= sec <= hi):
                sec = hi
            gm = math.sqrt(max(lo, 1e-300) * hi)
            for cand in (sec, gm):
                fc = _phi(cand, rL, pL, lpL, aL, rR, pR, lpR, aR, g, q, du)
                if fc >= 0.0 and cand < hi:
                    hi, fh = cand, fc
                elif fc < 0.0 and cand > lo:
                    lo, fl = cand, fc
            if not (lo <= newt <= hi):
                newt = lo
            fn = _phi(newt, rL, pL, lpL, aL, rR, pR, lpR, aR, g, q, du)
            if fn <= 0.0:
                lo, fl = newt, fn
            lam_hi = _speed(hi, uL, pL, aL, uR, pR, aR, gg)
            if lam_hi <= (1.0 + tol) * _speed(lo, uL, pL, aL, uR, pR, aR, gg):
                break
    return hi, lam_hi


def _bounds(rL, uL, pL, lpL, rR, uR, pR, lpR, g, iterations, tol, p_hat, lam):
    for k in range(rL.size):
        p_hat[k], lam[k] = _star_bound(rL[k], uL[k], pL[k], lpL[k], rR[k], uR[k], pR[k], lpR[k], g[k],
                                       iterations, tol)


def _pairs(rho, un_i, un_j, p, lnp, gam, c, i, j, iterations, tol, out):
    for k in range(len(i)):
        a, b = i[k], j[k]
        g = min(gam[a], gam[b])
        lam = _lambda_one(rho[a], un_i[k], p[a], lnp[a], rho[b], un_j[k], p[b], lnp[b], g, iterations, tol)
        lam = max(lam, c[a] - un_i[k], un_j[k] + c[b])
        out[k] = lam
    return out


def _mx(a, b):
    """np.maximum of two floats (NaN propagates)."""
    return a if (a >= b or a != a) else b


def _mn(a, b):
    """np.minimum of two floats (NaN propagates)."""
    return a if (a <= b or a != a) else b


def _weak(i, U, u, p, lpL, gam, c, Fx, Fy, Ue, n, N, Nn, ue, pe, lpR, gam_e, c_e, FeN, iterations, tol,
          rhs, dsum, last):
    for k in range(i.size):
        a = i[k]
        ui = u[a, 0] * n[k, 0] + u[a, 1] * n[k, 1]
        g = _mn(gam[a], gam_e[k])
        a_eg = math.sqrt(g * pe[k] / Ue[k, 0])
        p_hat, lam = _star_bound(U[a, 0], ui, p[a], lpL[k], Ue[k, 0], ue[k], pe[k], lpR[k], g, iterations, tol)
        lam = _mx(lam, _mx(c[a] - ui, ue[k] + c_e[k]))
        gg = (g + 1.0) / (2.0 * g)
        inward = -ue[k] - a_eg * math.sqrt(1.0 + gg * _mx(p_hat - pe[k], 0.0) / pe[k]) >= 0.0
        w = lam * Nn[k]
        for q in range(4):
            FiN = Fx[a, q] * N[k, 0] + Fy[a, q] * N[k, 1]
            if inward:
                Fhat = FeN[k, q]
            else:
                Fhat = 0.5 * (FiN + FeN[k, q]) - 0.5 * w * (Ue[k, q] - U[a, q])
            rhs[a, q] += FiN - Fhat
            last[k, q] = -Fhat
        dsum[a] += w if inward else 0.5 * lam * Nn[k]


if HAVE_NUMBA:
    _plain, _inlined = cached_njit(fastmath=False), cached_njit(fastmath=False, inline="always")
    _ln, _f_side, _df_side, _phi, _speed, _lambda_one, _bounds, _pairs, _mx, _mn = map(
        _plain, (_ln, _f_side, _df_side, _phi, _speed, _lambda_one, _bounds, _pairs, _mx, _mn))
    _star_core, _star_bound, _side_terms, _sound, _p_tr, _f_tr, _shock_factor = map(
        _inlined, (_star_core, _star_bound, _side_terms, _sound, _p_tr, _f_tr, _shock_factor))
    _weak = cached_njit(fastmath=False, error_model="numpy")(_weak)


def no_bound():
    """The error raised when no finite upper bound on the star pressure was found."""
    return FloatingPointError("lambda_max: no upper bound on the star pressure found")


def lambda_max_pairs(rho, un_i, un_j, p, gam, c, i, j, *, iterations: int = ITERATIONS, tol: float = TOL):
    """λ_max for pairs (i[k], j[k]) with normal velocities un_i, un_j; safeguarded by the sound speeds c.

    Node arrays: ρ, p, γ_Z, c (length N); pair arrays: i, j, un_i, un_j.
    """
    out = np.empty(len(i))
    with np.errstate(divide="ignore"):
        lnp = np.log(p)
    res = _pairs(rho, un_i, un_j, p, lnp, gam, c, i, j, iterations, tol, out)
    if not np.all(np.isfinite(res)):
        raise no_bound()
    return res


def star_bounds(rhoL, uL, pL, rhoR, uR, pR, gamma, *, iterations: int = ITERATIONS, tol: float = TOL):
    """(p̂, λ_max) of the Riemann problems (L_k, R_k), element by element (arrays of one length).

    The compiled twin of ``riemann.star_pressure_upper_bound`` and of ``riemann._speeds`` at
    its p̂ (what :meth:`~kinetic_flow.solver.hyperbolic.Hyperbolic._weak_flux` needs): the
    same bracket and sweeps, so the same bound to a few ulps where both take the same branches,
    and within ``tol`` of the exact speed in any case.
    """
    args = [np.ascontiguousarray(a, dtype=float) for a in (rhoL, uL, pL, rhoR, uR, pR, gamma)]
    rL, uL, pL, rR, uR, pR, g = args
    with np.errstate(divide="ignore", invalid="ignore"):
        lpL, lpR = np.log(pL), np.log(pR)
    p_hat, lam = np.empty(rL.size), np.empty(rL.size)
    _bounds(rL, uL, pL, lpL, rR, uR, pR, lpR, g, int(iterations), float(tol), p_hat, lam)
    return p_hat, lam


def weak_inflow_terms(i, U, prim, waves, Fx, Fy, Ue, ext, rhs, dsum, *, iterations: int = ITERATIONS,
                      tol: float = TOL):
    """The weak inflow's boundary term, added to ``rhs`` and ``dsum`` in place; returns the flux into
    the domain per node (N_i-weighted, (len(i), 4)).

    The compiled twin of the NumPy body of :meth:`~kinetic_flow.solver.hyperbolic.Hyperbolic._weak_flux`
    after its exterior state ``ext`` (``_exterior``) and the interior's (γ_Z, c) per node
    (``waves``) are known: the same operations node by node, in the same order, with the star
    pressure bound of :func:`star_bounds` (ln p by NumPy, as there), so the same bits.  ``i``:
    the group's nodes, distinct (``rhs[i] += …`` adds once per index; the caller checks).
    """
    nu, u, theta, p = prim
    p_i = p[i]
    with np.errstate(divide="ignore", invalid="ignore"):
        lpL, lpR = np.log(np.ascontiguousarray(p_i, dtype=float)), np.log(np.ascontiguousarray(ext["p"], dtype=float))
    last = np.empty((i.size, 4))
    f = np.ascontiguousarray
    _weak(f(i, dtype=np.int64), f(U, dtype=float), f(u, dtype=float), f(p, dtype=float), lpL,
          f(waves[0], dtype=float), f(waves[1], dtype=float), f(Fx, dtype=float), f(Fy, dtype=float),
          f(Ue, dtype=float), f(ext["n"], dtype=float), f(ext["N"], dtype=float), f(ext["Nn"], dtype=float),
          f(ext["ue"], dtype=float), f(ext["p"], dtype=float), lpR, f(ext["gam"], dtype=float),
          f(ext["c"], dtype=float), f(ext["FN"], dtype=float), int(iterations), float(tol), rhs, dsum, last)
    return last
