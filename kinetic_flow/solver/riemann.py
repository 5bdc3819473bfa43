"""Guaranteed upper bound on the maximum wave speed of a 1D Riemann problem.

For a polytropic gas with adiabatic index γ the bound follows Guermond &
Popov (2016): take the two-rarefaction pressure

.. math:: \\tilde p = \\left(\\frac{a_L + a_R - \\tfrac{\\gamma-1}{2}(u_R - u_L)}
          {a_L p_L^{-q} + a_R p_R^{-q}}\\right)_+^{1/q}, \\quad q = \\frac{\\gamma-1}{2\\gamma},

bracket the star pressure p* between it, p_min, p_max and — where
φ(p_max) < 0 (two shocks) — the root of a quadratic lower bound of φ (see
:func:`lambda_max`; the pressure function
:math:`\\phi(p) = f_L(p) + f_R(p) + u_R - u_L` is increasing, so
:math:`\\phi(\\hat p) \\ge 0 \\iff \\hat p \\ge p^*`), tighten the bracket until the
speeds at its two ends differ by less than 1 %, and take its upper end p̂:

.. math:: \\lambda_{max} = \\max\\Big(\\big(u_L - a_L\\sqrt{1 + \\tfrac{\\gamma+1}{2\\gamma}
          (\\hat p - p_L)_+/p_L}\\big)_-,\\ \\big(u_R + a_R\\sqrt{1 + \\tfrac{\\gamma+1}{2\\gamma}
          (\\hat p - p_R)_+/p_R}\\big)_+\\Big),

which bounds the fastest wave from above because both wave speeds are
monotone in the star pressure.  For a general equation of state the local
surrogate index :math:`\\gamma_{min} = \\min(\\gamma_L, \\gamma_R)`,
:math:`\\gamma_Z = 1 + p_Z/(\\rho_Z e_Z)`, of Clayton et al. (2022) is used in the
same formula (with zero covolume).

References
----------
.. [1] J.-L. Guermond and B. Popov, "Fast estimation from above of the maximum
   wave speed in the Riemann problem for the Euler equations", J. Comput. Phys.
   321 (2016) 908–926, Eqs. (4.1)–(4.3) and Lemma 4.2.
.. [2] B. Clayton, J.-L. Guermond, B. Popov, "Invariant domain-preserving
   approximations for the Euler equations with tabulated equation of state",
   SIAM J. Sci. Comput. 44 (2022), Sec. 4 (interpolating γ_min) and Eq. (5.11)
   (two-shock bound; the equation number as cited in ryujin's Riemann solver).
.. [3] E. F. Toro, *Riemann Solvers and Numerical Methods for Fluid Dynamics*,
   3rd ed., Sec. 4.2–4.3 (pressure function f_K).
"""
from __future__ import annotations

import numpy as np

__all__ = ["lambda_max", "pressure_function", "star_pressure_exact", "star_pressure_upper_bound"]


def _rare_power(p, pz, e):
    """(p/p_K)^e as exp(e (ln p − ln p_K)), as the compiled kernel evaluates it (0 for p ≤ 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.exp(e * (np.log(np.maximum(p, 0.0)) - np.log(pz)))


def _shock_factor(p, rho, pz, gamma):
    """√(A_K/(p + B_K)), A_K = 2/((γ + 1)ρ_K), B_K = (γ − 1)/(γ + 1) p_K: f_K(p) = (p − p_K) times
    this on the shock branch."""
    return np.sqrt(2.0 / ((gamma + 1.0) * rho) / (p + (gamma - 1.0) / (gamma + 1.0) * pz))


def _f_side(p, rho, pz, a, gamma):
    """Toro's f_K(p): shock branch for p > p_K, rarefaction branch otherwise."""
    shock = (p - pz) * _shock_factor(p, rho, pz, gamma)
    with np.errstate(divide="ignore", invalid="ignore"):
        rare = 2.0 * a / (gamma - 1.0) * (_rare_power(p, pz, (gamma - 1.0) / (2.0 * gamma)) - 1.0)
    return np.where(p > pz, shock, rare)


def _f_tr(t, p_tr, rho, pz, a, gamma):
    """f_K(p̃) at the two-rarefaction pressure, given t = (p̃/p_K)^q: the rarefaction branch as
    2a/(γ − 1)(t − 1), without a power (where t > 1, the shock branch)."""
    with np.errstate(invalid="ignore"):
        shock = (p_tr - pz) * _shock_factor(p_tr, rho, pz, gamma)
    return np.where(t > 1.0, shock, 2.0 * a / (gamma - 1.0) * (t - 1.0))


def pressure_function(p, rhoL, uL, pL, rhoR, uR, pR, gamma):
    """φ(p) = f_L(p) + f_R(p) + u_R − u_L (zero at the star pressure)."""
    aL = np.sqrt(gamma * pL / rhoL)
    aR = np.sqrt(gamma * pR / rhoR)
    return _f_side(p, rhoL, pL, aL, gamma) + _f_side(p, rhoR, pR, aR, gamma) + (uR - uL)


def star_pressure_exact(rhoL, uL, pL, rhoR, uR, pR, gamma, iters: int = 100):
    """Star pressure by bisection on φ (for tests and verification; not for the time loop)."""
    args = np.broadcast_arrays(*(np.asarray(a, float) for a in (rhoL, uL, pL, rhoR, uR, pR, gamma)))
    rhoL, uL, pL, rhoR, uR, pR, gamma = args
    lo = np.zeros_like(pL)
    hi = np.maximum(pL, pR)
    for _ in range(200):  # grow the bracket
        bad = pressure_function(hi, rhoL, uL, pL, rhoR, uR, pR, gamma) < 0
        if not bad.any():
            break
        hi = np.where(bad, 2.0 * hi, hi)
    # bisect in log p (relative resolution at any magnitude), then linearly
    lo = np.full_like(hi, np.finfo(float).tiny)
    for _ in range(2 * iters):
        mid = np.sqrt(lo * hi)
        neg = pressure_function(mid, rhoL, uL, pL, rhoR, uR, pR, gamma) < 0
        lo = np.where(neg, mid, lo)
        hi = np.where(neg, hi, mid)
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        neg = pressure_function(mid, rhoL, uL, pL, rhoR, uR, pR, gamma) < 0
        lo = np.where(neg, mid, lo)
        hi = np.where(neg, hi, mid)
    vac = pressure_function(np.zeros_like(pL), rhoL, uL, pL, rhoR, uR, pR, gamma) >= 0
    return np.where(vac, 0.0, hi)


def _speeds(p_hat, uL, pL, aL, uR, pR, aR, gamma):
    g = (gamma + 1.0) / (2.0 * gamma)
    l1 = uL - aL * np.sqrt(1.0 + g * np.maximum(p_hat - pL, 0.0) / pL)
    l3 = uR + aR * np.sqrt(1.0 + g * np.maximum(p_hat - pR, 0.0) / pR)
    return np.maximum(np.maximum(-l1, l3), 0.0)


def _dphi_side(p, rho, pz, a, gamma):
    A = 2.0 / ((gamma + 1.0) * rho)
    B = (gamma - 1.0) / (gamma + 1.0) * pz
    shock = np.sqrt(A / (p + B)) * (1.0 - 0.5 * (p - pz) / (p + B))
    q = (gamma - 1.0) / (2.0 * gamma)
    with np.errstate(divide="ignore", invalid="ignore"):
        rare = _rare_power(np.maximum(p, 1e-300), pz, -(q + 1.0 / gamma)) / (rho * a)
    return np.where(p > pz, shock, rare)


#: Default tightening of the bound: at most ``ITERATIONS`` bracketing sweeps, stopped
#: once λ(p_hi) <= (1 + ``TOL``) λ(p_lo), i.e. within 1 % of the exact speed.
ITERATIONS, TOL = 4, 0.01


def lambda_max(rhoL, uL, pL, rhoR, uR, pR, gamma, *, iterations: int = ITERATIONS, tol: float = TOL,
               return_pressure: bool = False):
    r"""Upper bound on the maximum wave speed of the Riemann problem (L, R) along a normal.

    Parameters
    ----------
    rhoL, uL, pL, rhoR, uR, pR : array_like
        Density, normal velocity and pressure of the left and right states.
    gamma : array_like
        Adiabatic index (surrogate γ_min for a general EOS), > 1.
    iterations, tol : int, float
        Bracketing sweeps (a Newton step from below, a secant step and a
        geometric-mean step) that tighten ``p_lo <= p* <= p_hi`` until
        ``λ(p_hi) <= (1 + tol) λ(p_lo)``.  Because φ is increasing and concave,
        Newton iterates stay below p* and secant roots above it; every candidate
        is classified by the sign of φ, so the bracket holds throughout and the
        bound stays guaranteed whatever the number of sweeps.  As λ(p_lo) ≤
        λ(p*), a converged bound is within ``tol`` of the exact speed.

    Returns
    -------
    ndarray
        λ_max ≥ the exact maximum wave speed (see Notes).

    Notes
    -----
    With :math:`\tilde p` the two-rarefaction pressure (module Notes):

    - :math:`\tilde p \le p_{min}`: two rarefactions, :math:`p^* = \tilde p`;
    - :math:`\phi(p_{max}) < 0`: two shocks, :math:`p^* > p_{max}`.  For
      :math:`p \ge p_{max}` each shock term satisfies
      :math:`f_K(p) \ge (p - p_K)\,x_K/\sqrt p`, with
      :math:`x_K = \sqrt{2p_{max}/(\rho_K((\gamma+1)p_{max} + (\gamma-1)p_K))}`
      (:math:`p/((\gamma+1)p + (\gamma-1)p_K)` increases with p), so the positive
      root s of :math:`(x_L + x_R)s^2 + (u_R - u_L)s - (p_Lx_L + p_Rx_R) = 0`
      has :math:`\phi(s^2) \ge 0`: :math:`p_{lo} = p_{max}`, :math:`p_{hi} = s^2`
      (the "failsafe" bound of Clayton, Guermond & Popov 2022, Eq. (5.11), as
      quoted in ryujin's ``riemann_solver.h``; derived here as stated);
    - otherwise :math:`p_{min} < p^* \le p_{max}`: :math:`p_{hi} = \tilde p` where
      :math:`\phi(\tilde p) \ge 0` (always for γ ≤ 5/3, Guermond & Popov 2016), else
      :math:`p_{lo} = \tilde p`, :math:`p_{hi} = p_{max}`.

    The branches are told apart by :math:`t_K = (\tilde p/p_K)^q = r\,p_K^{-q}`,
    :math:`r = \tilde p^{\,q}` the ratio of the module Notes (:math:`\tilde p > p_K`
    exactly when :math:`t_K > 1`), and the rarefaction terms of
    :math:`\phi(\tilde p)` are :math:`2a_K/(\gamma - 1)\,(t_K - 1)`: no pressure
    function with a fractional power is evaluated outside the tightening sweeps.
    """
    args = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, float)) for a in (rhoL, uL, pL, rhoR, uR, pR, gamma)))
    scalar = all(np.ndim(a) == 0 for a in (rhoL, uL, pL, rhoR, uR, pR, gamma))
    rhoL, uL, pL, rhoR, uR, pR, gamma = args
    aL = np.sqrt(gamma * pL / rhoL)
    aR = np.sqrt(gamma * pR / rhoR)
    q = (gamma - 1.0) / (2.0 * gamma)
    num = np.maximum(aL + aR - 0.5 * (gamma - 1.0) * (uR - uL), 0.0)
    with np.errstate(divide="ignore"):
        eL, eR = np.exp(-q * np.log(pL)), np.exp(-q * np.log(pR))
        r = num / (aL * eL + aR * eR)      # p̃^q
        lr = np.log(np.maximum(r, 1e-300)) / q
    # (p̃/p_K)^q = r e_K: p̃ > p_K where t_K > 1, and f_K(p̃)'s rarefaction branch needs no power
    with np.errstate(invalid="ignore", over="ignore"):
        tL, tR = r * eL, r * eR
    p_min, p_max = np.minimum(pL, pR), np.maximum(pL, pR)
    # where the two-rarefaction pressure overflows (hypersonic collisions at γ → 1) start
    # from 4 p_max (then not an upper bound: the two-shock branch below takes over)
    with np.errstate(over="ignore"):
        p_tr = np.where(lr < 700.0, np.exp(np.minimum(lr, 700.0)), 4.0 * p_max)

    def phi(pp, idx):
        return (_f_side(pp, rhoL[idx], pL[idx], aL[idx], gamma[idx])
                + _f_side(pp, rhoR[idx], pR[idx], aR[idx], gamma[idx]) + (uR[idx] - uL[idx]))

    def speed(pp, idx):
        return _speeds(pp, uL[idx], pL[idx], aL[idx], uR[idx], pR[idx], aR[idx], gamma[idx])

    p_hat = p_tr.copy()
    w = np.flatnonzero(np.maximum(tL, tR) > 1.0)   # p̃ > p_min: not two rarefactions
    if w.size:
        g, du, pm = gamma[w], uR[w] - uL[w], p_max[w]
        sL, sR = _shock_factor(pm, rhoL[w], pL[w], g), _shock_factor(pm, rhoR[w], pR[w], g)
        shocks = (pm - pL[w]) * sL + (pm - pR[w]) * sR + du < 0.0
        rm = np.sqrt(pm)
        xL, xR = rm * sL, rm * sR
        a, c = xL + xR, pL[w] * xL + pR[w] * xR
        root = (np.sqrt(du * du + 4.0 * a * c) - du) / (2.0 * a)
        lo = np.where(shocks, pm, p_min[w])
        hi = np.where(shocks, root * root, pm)
        k = np.flatnonzero(~shocks & (np.minimum(tL[w], tR[w]) < 1.0))   # p̃ < p_max
        if k.size:
            v = w[k]
            good = (_f_tr(tL[v], p_tr[v], rhoL[v], pL[v], aL[v], gamma[v])
                    + _f_tr(tR[v], p_tr[v], rhoR[v], pR[v], aR[v], gamma[v]) + (uR[v] - uL[v])) >= 0.0
            hi[k[good]] = p_tr[w[k[good]]]
            lo[k[~good]] = p_tr[w[k[~good]]]
        act = np.arange(w.size) if iterations > 0 else np.empty(0, int)
        act = act[speed(hi[act], w[act]) > (1.0 + tol) * speed(lo[act], w[act])]
        if act.size:
            philo, phihi = np.zeros(w.size), np.zeros(w.size)
            philo[act], phihi[act] = phi(lo[act], w[act]), phi(hi[act], w[act])
        for _ in range(iterations):
            if not act.size:
                break
            v = w[act]
            l, h, fl, fh = lo[act], hi[act], philo[act], phihi[act]
            dphi = (_dphi_side(l, rhoL[v], pL[v], aL[v], gamma[v])
                    + _dphi_side(l, rhoR[v], pR[v], aR[v], gamma[v]))
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                sec = np.where(fh != fl, h - fh * (h - l) / (fh - fl), h)
                newt = np.where(dphi > 0, l - fl / dphi, l)
            sec = np.where((sec >= l) & (sec <= h), sec, h)
            # also try the geometric mean so a wild upper bound shrinks fast
            gm = np.sqrt(np.maximum(l, 1e-300) * h)
            for cand in (sec, gm):
                fc = phi(cand, v)
                up = (fc >= 0) & (cand < h)
                h = np.where(up, cand, h)
                fh = np.where(up, fc, fh)
                dn = (fc < 0) & (cand > l) & ~up
                l = np.where(dn, cand, l)
                fl = np.where(dn, fc, fl)
            newt = np.where((newt >= l) & (newt <= h), newt, l)
            fn = phi(newt, v)
            dn = fn <= 0
            l = np.where(dn, newt, l)
            fl = np.where(dn, fn, fl)
            lo[act], hi[act], philo[act], phihi[act] = l, h, fl, fh
            act = act[speed(h, v) > (1.0 + tol) * speed(l, v)]
        p_hat[w] = hi
    out = p_hat if return_pressure else _speeds(p_hat, uL, pL, aL, uR, pR, aR, gamma)
    return out[0] if scalar else out


def star_pressure_upper_bound(rhoL, uL, pL, rhoR, uR, pR, gamma, **kw):
    """The guaranteed upper bound p̂ ≥ p* that :func:`lambda_max` uses."""
    return lambda_max(rhoL, uL, pL, rhoR, uR, pR, gamma, return_pressure=True, **kw)
