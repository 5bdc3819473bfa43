"""Guaranteed upper bound on the maximum wave speed of a 1D Riemann problem.

For a polytropic gas with adiabatic index γ the bound follows Guermond &
Popov (2016): take the two-rarefaction pressure

.. math:: \\tilde p = \\left(\\frac{a_L + a_R - \\tfrac{\\gamma-1}{2}(u_R - u_L)}
          {a_L p_L^{-q} + a_R p_R^{-q}}\\right)_+^{1/q}, \\quad q = \\frac{\\gamma-1}{2\\gamma},

check that it is not below the star pressure p* — the pressure function
:math:`\\phi(p) = f_L(p) + f_R(p) + u_R - u_L` is increasing, so
:math:`\\phi(\\hat p) \\ge 0 \\iff \\hat p \\ge p^*` — and enlarge it where it is
(this happens for γ > 5/3); then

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
   SIAM J. Sci. Comput. 44 (2022), Sec. 4 (interpolating γ_min).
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


def _f_side(p, rho, pz, a, gamma):
    """Toro's f_K(p): shock branch for p > p_K, rarefaction branch otherwise."""
    A = 2.0 / ((gamma + 1.0) * rho)
    B = (gamma - 1.0) / (gamma + 1.0) * pz
    shock = (p - pz) * np.sqrt(A / (p + B))
    with np.errstate(divide="ignore", invalid="ignore"):
        rare = 2.0 * a / (gamma - 1.0) * (_rare_power(p, pz, (gamma - 1.0) / (2.0 * gamma)) - 1.0)
    return np.where(p > pz, shock, rare)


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


def lambda_max(rhoL, uL, pL, rhoR, uR, pR, gamma, *, iterations: int = 4, tol: float = 0.05,
               max_growth: int = 200, return_pressure: bool = False):
    """Upper bound on the maximum wave speed of the Riemann problem (L, R) along a normal.

    Parameters
    ----------
    rhoL, uL, pL, rhoR, uR, pR : array_like
        Density, normal velocity and pressure of the left and right states.
    gamma : array_like
        Adiabatic index (surrogate γ_min for a general EOS), > 1.
    iterations, tol : int, float
        Bracketing sweeps that tighten the bound until ``p_hi <= (1 + tol) p_lo``:
        a Newton step from below, a secant step and a geometric-mean step.
        Because φ is increasing and concave, Newton iterates stay below p* and
        secant roots above it; every candidate is classified by the sign of φ,
        so ``p_lo <= p* <= p_hi`` holds throughout and the bound stays
        guaranteed whatever the number of sweeps.

    Returns
    -------
    ndarray
        λ_max ≥ the exact maximum wave speed (see module Notes).

    Notes
    -----
    Where ``p* <= min(p_L, p_R)`` (two rarefactions) the two-rarefaction
    pressure is exact.  Otherwise ``p_lo = min(p_L, p_R) <= p* <= p_hi`` with
    ``p_hi`` the (enlarged) two-rarefaction pressure, and the bracket is
    tightened.  A final check ``φ(p_hi) >= 0`` guards against round-off.
    """
    args = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, float)) for a in (rhoL, uL, pL, rhoR, uR, pR, gamma)))
    scalar = all(np.ndim(a) == 0 for a in (rhoL, uL, pL, rhoR, uR, pR, gamma))
    rhoL, uL, pL, rhoR, uR, pR, gamma = args
    aL = np.sqrt(gamma * pL / rhoL)
    aR = np.sqrt(gamma * pR / rhoR)
    q = (gamma - 1.0) / (2.0 * gamma)
    num = np.maximum(aL + aR - 0.5 * (gamma - 1.0) * (uR - uL), 0.0)
    with np.errstate(divide="ignore"):
        den = aL * np.exp(-q * np.log(pL)) + aR * np.exp(-q * np.log(pR))
        lr = np.log(np.maximum(num / den, 1e-300)) / q
    # where the two-rarefaction pressure overflows (hypersonic collisions at γ → 1) start
    # the bracket from the larger pressure; the enlarging loop below finds an upper bound
    with np.errstate(over="ignore"):
        p_tr = np.where(lr < 700.0, np.exp(np.minimum(lr, 700.0)), 4.0 * np.maximum(pL, pR))

    def phi(pp, idx):
        return (_f_side(pp, rhoL[idx], pL[idx], aL[idx], gamma[idx])
                + _f_side(pp, rhoR[idx], pR[idx], aR[idx], gamma[idx]) + (uR[idx] - uL[idx]))

    p_min = np.minimum(pL, pR)
    p_hat = p_tr.copy()
    work = np.flatnonzero(p_tr > p_min)  # a shock is possible: verify (γ > 5/3) and tighten
    if work.size:
        hi = p_tr[work]
        phihi = phi(hi, work)
        sel = np.flatnonzero(~(phihi >= 0) | (hi > (1.0 + tol) * p_min[work]))
        work, hi, phihi = work[sel], hi[sel], phihi[sel]
    if work.size:
        lo = p_min[work]
        philo = phi(lo, work)
        for _ in range(max_growth):  # enlarge until phi(hi) >= 0 (γ > 5/3 may need it)
            bad = ~(phihi >= 0)
            if not bad.any():
                break
            hi = np.where(bad, 4.0 * np.maximum(hi, lo), hi)
            phihi = np.where(bad, phi(hi, work), phihi)
        else:
            raise FloatingPointError("lambda_max: no upper bound on the star pressure found")
        # tighten on the active set until p_hi <= (1 + tol) p_lo (at most `iterations` sweeps)
        act = np.arange(work.size)
        for _ in range(iterations):
            act = act[~(hi[act] <= (1.0 + tol) * lo[act])]
            if not act.size:
                break
            w = work[act]
            l, h, fl, fh = lo[act], hi[act], philo[act], phihi[act]
            dphi = (_dphi_side(l, rhoL[w], pL[w], aL[w], gamma[w])
                    + _dphi_side(l, rhoR[w], pR[w], aR[w], gamma[w]))
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                sec = h - fh * (h - l) / (fh - fl)
                newt = l - fl / dphi
            sec = np.where(np.isfinite(sec) & (sec >= l) & (sec <= h), sec, h)
            # also try the geometric mean so a wild upper bound shrinks fast
            gm = np.sqrt(np.maximum(l, 1e-300) * h)
            for cand in (sec, gm):
                fc = phi(cand, w)
                up = (fc >= 0) & (cand < h)
                h = np.where(up, cand, h)
                fh = np.where(up, fc, fh)
                dn = (fc < 0) & (cand > l)
                l = np.where(dn, cand, l)
                fl = np.where(dn, fc, fl)
            newt = np.where(np.isfinite(newt) & (newt >= l) & (newt <= h), newt, l)
            fn = phi(newt, w)
            dn = fn <= 0
            l = np.where(dn, newt, l)
            fl = np.where(dn, fn, fl)
            lo[act], hi[act], philo[act], phihi[act] = l, h, fl, fh
        p_hat[work] = hi
    out = p_hat if return_pressure else _speeds(p_hat, uL, pL, aL, uR, pR, aR, gamma)
    return out[0] if scalar else out


def star_pressure_upper_bound(rhoL, uL, pL, rhoR, uR, pR, gamma, **kw):
    """The guaranteed upper bound p̂ ≥ p* that :func:`lambda_max` uses."""
    return lambda_max(rhoL, uL, pL, rhoR, uR, pR, gamma, return_pressure=True, **kw)
