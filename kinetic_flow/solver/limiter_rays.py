r"""The admissible set of convex limiting and the largest step along a ray inside it.

For a ray V_i + t P_ij (V_i a state inside row i's bounds, P_ij an antidiffusive flux), the
largest t ∈ [0, 1] that keeps the density in [ρ_min, ρ_max] (closed form) and
Ψ = ρθ − q_min ρ^{γ_s} ≥ 0 (a concave function of the state: secant/Newton bracketing, narrowed by
a quadratic model's root; Notes).  The
mathematics is in :mod:`~kinetic_flow.solver.limiter`, whose
:class:`~kinetic_flow.solver.limiter.ConvexLimiter` inherits these methods; the compiled twin
of :meth:`RayLimit.limit` is :func:`~kinetic_flow.solver.kernels_passes._limit_rho` with
:func:`~kinetic_flow.solver.kernels_passes._psi_sweeps`.

Notes
-----
Each sweep of :meth:`RayLimit._limit_psi` places two candidates inside the bracket
(t_l, t_r) and classifies them by the sign of Ψ alone.  The secant root t_s (good when Ψ is
concave) and the Newton step from t_r, t_n (bad when concave), are narrowed by the root t_q
of the quadratic model :math:`m(t) = \Psi_r + \Psi'_r (t - t_r) + a (t - t_r)^2` with a fixed
by :math:`m(t_l) = \Psi_l`, in the cancellation-free form of the quadratic formula [2]_:

.. math:: t_q = t_r + \Psi_r / s, \qquad
          s = -\tfrac12\big(\Psi'_r + \operatorname{sgn}(\Psi'_r)\sqrt{\Psi'^2_r - 4a\Psi_r}\big).

The candidates are :math:`\max(t_s, t_q(1 - \epsilon))` and :math:`\min(t_n, t_q(1 + \epsilon))`,
ε = ``QUAD_HALF`` = 2.5·10⁻⁴, where they lie ordered inside the bracket, else t_s and t_n.  They
stay inside [t_s, t_n], which for concave Ψ holds the root, and give a bracket within 10⁻³ t_r
after a single sweep wherever the model's root is within ε t_q of Ψ's; where the model
overestimates the root by more, the first candidate is bad, t_l stays where it was and the
bracket can end wider than t_s and t_n would have left it (the next sweep starts from it).

Along a ray ρ, ρu and E are linear in t, so Ψ = (E − |ρu|²/2ρ)/c_v − q_min ρ^{γ_s} is quadratic
in t up to the variation of 1/ρ (and of ρ^{γ_s} when γ_s ≠ 2, and of ρψ(ρ) above the frictional
onset).  From the default scene's steady state (version 0.10.2) 73 % of the pairs that the first
pass limits by Ψ are bracketed after the first sweep (5 % with t_s and t_n alone), and the
sweeps after the second see only ~60 pairs, whose brackets close slowly.

References
----------
.. [1] J.-L. Guermond, M. Nazarov, B. Popov and I. Tomas, "Second-order invariant domain
   preserving approximation of the Euler equations using convex limiting", SIAM J. Sci.
   Comput. 40 (2018) A3211–A3239 (arXiv:1710.00417), Sec. 4.
.. [2] W. H. Press, S. A. Teukolsky, W. T. Vetterling and B. P. Flannery, *Numerical Recipes*,
   3rd ed., Cambridge University Press (2007), Sec. 5.6 (the quadratic formula without
   cancellation).
"""
from __future__ import annotations

import numpy as np

from .kernels_passes import QUAD_HALF

__all__ = ["RayLimit"]


def _axpy(X, t, P):
    """Component list X + t P (t per pair)."""
    return [x + t * p for x, p in zip(X, P)]


class RayLimit:
    """q, Ψ and the line search of :class:`~kinetic_flow.solver.limiter.ConvexLimiter` (which sets
    ``thermo``, ``gamma_s``, ``oi`` and ``newton_steps``) [1]_."""

    def _rho_theta(self, X):
        """ρθ of component-major states X (4, k)."""
        th = self.thermo
        rho = X[0]
        rho_eps = X[3] - 0.5 * (X[1] * X[1] + X[2] * X[2]) / rho
        if np.isfinite(th.nu_onset):
            dense = np.flatnonzero(rho > th.rho_p * th.nu_onset)
            if dense.size:
                rho_eps[dense] -= rho[dense] * th.psi(rho[dense] / th.rho_p)
        return rho_eps / th.cv

    def _rho_pow(self, rho, e):
        return rho if e == 1.0 else (rho * rho if e == 2.0 else rho ** e)

    def q(self, X):
        """q = θ ρ^{1−γ_s} of component-major states (the specific entropy p/ρ^γ of a
        polytropic gas when γ_s = γ)."""
        return self._rho_theta(X) / self._rho_pow(X[0], self.gamma_s)

    def _psi(self, X, qmin):
        """Ψ = ρθ − q_min ρ^{γ_s} of component-major states (concave in the state)."""
        return self._rho_theta(X) - qmin * self._rho_pow(X[0], self.gamma_s)

    def _dpsi(self, X, P, qmin):
        """dΨ(X + tP)/dt at t = 0."""
        th = self.thermo
        rho = X[0]
        ux, uy = X[1] / rho, X[2] / rho
        nu = rho / th.rho_p
        dkin = (P[3] - ux * P[1] - uy * P[2] + 0.5 * (ux * ux + uy * uy) * P[0]
                - (th.psi(nu) + th.pf(nu) / rho) * P[0]) / th.cv
        return dkin - self.gamma_s * qmin * self._rho_pow(rho, self.gamma_s - 1.0) * P[0]

    def limit(self, V, P, bounds, pairs=None):
        """Largest l_ij ∈ [0, 1] (not symmetrised) with V_i + l_ij P_ij inside the bounds of row i.

        ``V`` (4, N) are states inside their bounds (the convex part of U^L), ``P``
        (4, n_pairs), ``bounds`` = (ρ_min, ρ_max, q_min) per node; only ``pairs`` (default:
        all) are limited, the others get 1.
        """
        rho_min, rho_max, q_min = bounds
        if pairs is None:
            i, Pp = self.oi, P
        else:
            i, Pp = self.oi[pairs], P[:, pairs]
        Vi = [np.take(v, i) for v in V]
        # density: closed form where V_i + P_ij leaves [ρ_min, ρ_max]
        r0, rp = Vi[0], Pp[0]
        lo, hi = np.take(rho_min, i), np.take(rho_max, i)
        rn = r0 + rp
        t = np.ones_like(r0)
        out = np.flatnonzero((rn > hi) | (rn < lo))
        if out.size:
            with np.errstate(divide="ignore", invalid="ignore"):
                to = np.where(rn[out] > hi[out], hi[out] - r0[out], lo[out] - r0[out]) / rp[out]
            t[out] = np.minimum(np.where(to > 0.0, to, 0.0), 1.0)   # NaN -> 0
        # entropy-type bound on the pairs where the density-limited state violates it
        qi = np.take(q_min, i)
        k = np.flatnonzero(~(self._psi(_axpy(Vi, t, Pp), qi) >= 0) & (t > 0))
        if k.size:
            t[k] = self._limit_psi([v[k] for v in Vi], [p[k] for p in Pp], qi[k], t[k])
        if pairs is None:
            return t
        full = np.ones(self.oi.size)
        full[pairs] = t
        return full

    def _limit_psi(self, Vk, Pk, qk, tr):
        """Largest t ∈ [0, t_r] with Ψ(V + tP) ≥ 0 (secant/Newton bracketing, module Notes)."""
        psi_r = self._psi(_axpy(Vk, tr, Pk), qk)
        tl = np.zeros_like(tr)
        psi_l = self._psi(Vk, qk)
        ok = psi_l >= 0                      # the left state must be good (else l = 0)
        psi_l = np.where(ok, psi_l, 0.0)
        for _ in range(self.newton_steps):
            active = tr - tl > 1e-3 * tr            # a converged bracket is left as it is
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                ts = tl + psi_l * (tr - tl) / (psi_l - psi_r)     # secant root: good if concave
                dps = self._dpsi(_axpy(Vk, tr, Pk), Pk, qk)
                tn = tr - psi_r / dps                              # Newton from t_r: bad if concave
                # candidates strictly inside (t_l, t_r) (t_l: none), classified by the sign of Ψ only
                c0, c1 = (np.where(active & np.isfinite(c) & (c > tl) & (c < tr), c, tl) for c in (ts, tn))
                # the quadratic model's root t_q ± QUAD_HALF t_q, kept inside [c0, c1] (module Notes)
                sl = tl - tr
                qa = (psi_l - psi_r - dps * sl) / (sl * sl)
                disc = dps * dps - 4.0 * qa * psi_r
                qq = -0.5 * (dps + np.copysign(np.sqrt(np.where(disc >= 0.0, disc, np.nan)), dps))
                tq = tr + psi_r / qq
                q0, q1 = tq - QUAD_HALF * tq, tq + QUAD_HALF * tq
                q0 = np.where((c0 > tl) & (c0 > q0), c0, q0)
                q1 = np.where((c1 > tl) & (c1 < q1), c1, q1)
                quad = active & np.isfinite(q0) & np.isfinite(q1) & (q0 > tl) & (q0 < q1) & (q1 < tr)
                c0, c1 = np.where(quad, q0, c0), np.where(quad, q1, c1)
            for c in (c0, c1):
                fc = self._psi(_axpy(Vk, c, Pk), qk)
                good = (fc >= 0) & (c > tl)
                tl, psi_l = np.where(good, c, tl), np.where(good, fc, psi_l)
                worse = (fc < 0) & (c < tr) & (c > tl)
                tr, psi_r = np.where(worse, c, tr), np.where(worse, fc, psi_r)
            if np.all(tr - tl <= 1e-3 * tr):
                break
        return np.where(ok, tl, 0.0)
