"""Implicit parabolic step: viscous stress and heat conduction.

Velocity (lumped mass, implicit Euler), for all test functions v:

.. math:: \\sum_i \\frac{\\rho_i m_i}{\\Delta t}(\\mathbf u_i^{+} - \\mathbf u_i^{*})\\cdot\\mathbf v_i
          + \\int_\\Omega \\mu(\\nabla\\mathbf u^+ + \\nabla\\mathbf u^{+T}):\\nabla\\mathbf v
          + (\\lambda_b - \\mu)(\\nabla\\cdot\\mathbf u^+)(\\nabla\\cdot\\mathbf v) = 0 ,

i.e. the 2D deviatoric stress :math:`\\mu(\\nabla u + \\nabla u^T - (\\nabla\\cdot u) I)` plus
the bulk stress :math:`\\lambda_b(\\nabla\\cdot u)I`; the form is symmetric and
coercive for μ > 0, λ_b ≥ 0.  Temperature, with the (non-negative) viscous
dissipation :math:`\\Phi = \\boldsymbol\\tau:\\nabla\\mathbf u^+` lumped to nodes:

.. math:: \\frac{\\rho_i m_i c_v}{\\Delta t}(\\theta_i^{+} - \\theta_i^{*})
          + \\int_\\Omega \\kappa\\nabla\\theta^+\\cdot\\nabla\\varphi_i = \\int_\\Omega \\Phi\\,\\varphi_i .

Coefficients are element-constant (evaluated at element means).  Element
matrices come from scikit-fem's P1 basis once (gradients and areas); each
step only rescales them (O(elements) work, no re-assembly) and solves with
pyamg-preconditioned CG, reusing the AMG hierarchy while the iteration count
stays low.  Dirichlet nodes (inflow, no-slip) are eliminated symmetrically.
Slip walls are natural here; the boundary post-processing removes the
normal velocity afterwards.  Because the heating is non-negative and the
temperature matrix is an M-matrix on non-obtuse meshes, θ stays positive;
on other meshes the simulation's domain check restarts the step.

δ-form (``numerics.split = "delta"``, :mod:`~kinetic_flow.solver.simulation`): with
``explicit`` from :meth:`Parabolic.explicit_rate` at the step's initial state U^n (its
coefficients, (K + R_v) u^n and (K_θ + R_θ)θ^n − H(u^n), K, R the viscous/conduction matrices
and the walls' Robin terms, H the heating), the same systems are solved with those
terms added to the right-hand sides,

.. math:: \\frac{\\rho_i m_i}{\\Delta t}(\\mathbf u_i^{+} - \\mathbf u_i^{*})
          + ((K + R_v)(\\mathbf u^{+} - \\mathbf u^{n}))_i = 0, \\qquad
          \\frac{\\rho_i m_i c_v}{\\Delta t}(\\theta_i^{+} - \\theta_i^{*})
          + ((K_\\theta + R_\\theta)(\\theta^{+} - \\theta^{n}))_i = H_i(\\mathbf u^+) - H_i(\\mathbf u^n),

so U* = U^n gives U+ = U^n at any Δt; the explicit rate itself goes into the stages.  The
heat's positivity argument above then no longer holds (the right-hand side may be negative);
the simulation's domain check catches a negative θ and retakes the step as a Lie step.

References
----------
.. [1] J.-L. Guermond, M. Maier, B. Popov, I. Tomas, "Second-order
   invariant domain preserving approximation of the compressible
   Navier–Stokes equations", CMAME 375 (2021) 113608, Sec. 3–4 (the
   velocity-then-internal-energy splitting).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .p1_elements import (P1Templates, element_pattern, laplace_templates, scalar_dofs, vector_dofs,
                          vector_translations, viscous_templates)
from .parabolic_systems import _System, element_scatter

__all__ = ["Parabolic", "JohnsonJacksonWall"]

log = logging.getLogger(__name__)


@dataclass
class JohnsonJacksonWall:
    r"""Johnson–Jackson partial slip and wall energy flux on one boundary group.

    Notes
    -----
    Wall shear stress and granular heat flux into the gas (3D constants of
    Johnson & Jackson 1987 as implemented in MFIX/OpenFOAM; the 2D-disk
    constants are not verified):

    .. math:: \tau_w = -\beta\,\mathbf u_{sl}, \qquad
              \beta = \frac{\pi\sqrt3}{6}\frac{\varphi'\rho_p\nu g_0\sqrt\theta}{\nu_{max}},

    .. math:: q_w = \beta |\mathbf u_{sl}|^2
              - \frac{\pi\sqrt3}{4}\frac{(1-e_w^2)\rho_p\nu g_0\theta^{3/2}}{\nu_{max}} .

    β enters the implicit velocity solve as a lumped Robin term (both
    components; the slip post-processing then removes the normal one), the
    dissipation implicitly in θ (so θ stays positive), the production as a
    non-negative source.

    References
    ----------
    .. [1] P. C. Johnson and R. Jackson, J. Fluid Mech. 176 (1987) 67–93,
       Eqs. (24)–(25) (as transcribed in the MFIX theory guide; not checked at the paper).
    """
    nodes: np.ndarray
    weights: np.ndarray  # ∫ φ_i ds over the group
    rho_p: float
    specularity: float
    restitution: float
    nu_max: float
    g0: Callable

    def coefficients(self, nu, theta):
        base = self.rho_p * nu * self.g0(nu) * np.sqrt(np.maximum(theta, 0.0)) / self.nu_max
        beta = np.pi * np.sqrt(3.0) / 6.0 * self.specularity * base
        diss = np.pi * np.sqrt(3.0) / 4.0 * (1.0 - self.restitution ** 2) * base  # × θ_new (implicit)
        return beta, diss


@dataclass(frozen=True)
class _Coefficients:
    mu: np.ndarray       # per element (Pa s)
    lam: np.ndarray      # bulk viscosity per element (Pa s)
    kappa: np.ndarray    # conductivity per element (kg/(m s))
    robin_v: np.ndarray  # per node: Σ_walls β ∫φ_i ds
    robin_t: np.ndarray  # per node: the walls' implicit dissipation coefficient
    betas: list          # per wall: β at its nodes (slip work)


@dataclass(frozen=True)
class _Explicit:
    """What :meth:`Parabolic.explicit_rate` hands the δ-form step: the coefficients at U^n, the
    systems' stiffness values made from them (not modified: the step copies them), the
    explicit terms (K + R_v) u^n and (K_θ + R_θ)θ^n − H(u^n), and u^n, θ^n themselves (the
    origin of the CG starting point, :meth:`Parabolic._start`)."""
    c: _Coefficients
    kv: np.ndarray        # velocity stiffness, pattern values
    kt: np.ndarray | None  # conduction, pattern values (None without conduction)
    fv: np.ndarray
    ft: np.ndarray
    u: np.ndarray         # u^n, interleaved (2N,)
    theta: np.ndarray     # θ^n (N,)


class Parabolic:
    """Implicit viscous + conduction step (see module Notes).

    Parameters
    ----------
    basis : skfem.Basis
        P1 basis of the mesh.
    thermo : Thermo
        Equation of state (ρ_p, c_v, ψ).
    lumped_mass : ndarray
        m_i.
    coefficients : callable
        ``(nu_e, theta_e, grad_u_e) -> (mu_e, lambda_e, kappa_e)`` per element (Pa s, Pa s, kg/(m s)).
    fixed_velocity, fixed_temperature : ndarray of int
        Dirichlet nodes; their values are taken from the incoming state.
    """

    def __init__(self, basis, thermo, lumped_mass, coefficients: Callable,
                 fixed_velocity=(), fixed_temperature=(), conduction=True, walls=()):
        self.tpl = P1Templates.from_basis(basis)
        self.thermo = thermo
        self.m = lumped_mass
        self.coefficients = coefficients
        self.conduction = conduction
        self.walls = list(walls)  # JohnsonJacksonWall objects
        n = len(lumped_mass)
        t, g, area = self.tpl.t, self.tpl.grads, self.tpl.area
        # scalar 3x3 element pattern (temperature)
        ip, ic, inv, r = element_pattern(*scalar_dofs(t), n)
        fixed_t = np.zeros(n, bool)
        fixed_t[np.asarray(fixed_temperature, int)] = True
        self.sys_t = _System(n, ip, ic, r, fixed_t)
        # element coefficients -> matrix values as sparse products (no per-step scatter of ne x 9 values)
        self.S_lap = element_scatter(inv, laplace_templates(g, area), ic.size)
        # vector 6x6 element pattern, interleaved dofs 2*node + comp (velocity)
        ip, ic, inv, r = element_pattern(*vector_dofs(t), 2 * n)
        fixed_v = np.zeros(2 * n, bool)
        fv = np.asarray(fixed_velocity, int)
        fixed_v[2 * fv] = True
        fixed_v[2 * fv + 1] = True
        self.sys_v = _System(2 * n, ip, ic, r, fixed_v, near_null=vector_translations(n), blocksize=2)
        self.S_v1, self.S_v2 = (element_scatter(inv, v, ic.size) for v in viscous_templates(g, area))
        self.lump_e = self.tpl.area / 3.0
        self.refresh = True  # rebuild the AMG hierarchy at the next solve (set by the driver)
        self._last = None    # the last step's form, Δt and changes per system, for the CG start (_start)

    def _coefficients(self, nu, u, theta):
        """Element μ, λ_b, κ and the walls' lumped Robin terms at the nodal state (ν, u, θ);
        None where the step changes nothing (no viscosity, no conduction)."""
        t = self.tpl.t
        nu_e, th_e = nu[t].mean(0), theta[t].mean(0)
        grad_u = self.tpl.element_gradient(u)  # (ne, 2 comps, 2 dirs)
        mu, lam, kappa = self.coefficients(nu_e, th_e, grad_u)
        if not (np.any(mu) or np.any(lam) or (self.conduction and np.any(kappa))):
            return None
        robin_v = np.zeros(len(nu))
        robin_t = np.zeros(len(nu))
        betas = []
        for w in self.walls:  # Johnson–Jackson partial slip (implicit wall drag, lumped)
            beta, diss = w.coefficients(nu[w.nodes], theta[w.nodes])
            robin_v[w.nodes] += beta * w.weights
            robin_t[w.nodes] += diss * w.weights
            betas.append(beta)
        return _Coefficients(mu, lam, kappa, robin_v, robin_t, betas)

    def _heat(self, u, c):
        """Nodal heating: the dissipation Φ = τ:∇u ≥ 0 per element, lumped, plus the walls' slip work."""
        t = self.tpl.t
        G = self.tpl.element_gradient(u)
        div = G[:, 0, 0] + G[:, 1, 1]
        S = 0.5 * (G + G.transpose(0, 2, 1))
        # S:S written out in (S ** 2).sum((1, 2))'s order and bits, without its slow short-axis reduction
        Sdev2 = (S[:, 0, 0] ** 2 + S[:, 0, 1] ** 2 + S[:, 1, 0] ** 2 + S[:, 1, 1] ** 2) - 0.5 * div ** 2
        phi = 2.0 * c.mu * Sdev2 + c.lam * div ** 2
        heat = np.bincount(t.ravel(), weights=np.tile(phi * self.lump_e, 3), minlength=len(self.m))
        for w, beta in zip(self.walls, c.betas):  # slip work at the wall heats the gas: β |u_slip|² per unit length
            heat[w.nodes] += beta * (u[w.nodes] * u[w.nodes]).sum(1) * w.weights
        return heat

    def explicit_rate(self, U):
        """The parabolic rate at ``U`` in conserved variables (N, 4), for the δ-form step.

        Returns ``(rate, explicit)``: the operator of the implicit step evaluated explicitly at U
        (its coefficients too), and what :meth:`step` needs to solve for the change from U
        (module Notes, δ-form); ``(None, None)`` where the step changes nothing.
        """
        th = self.thermo
        nu, u, theta = th.state(U)
        c = self._coefficients(nu, u, theta)
        if c is None:
            return None, None
        u_flat = u.reshape(-1)
        kv = self.S_v1 @ c.mu + self.S_v2 @ (c.lam - c.mu)
        fv = self.sys_v.product(kv, u_flat)
        fv += np.repeat(c.robin_v, 2) * u_flat
        fv[self.sys_v.fixed] = 0.0
        ft = c.robin_t * theta - self._heat(u, c)
        kt = self.S_lap @ c.kappa if self.conduction and np.any(c.kappa) else None
        if kt is not None:
            ft += self.sys_t.product(kt, theta)
        ft[self.sys_t.fixed] = 0.0
        rate = np.zeros_like(U)
        force = -fv.reshape(-1, 2) / self.m[:, None]          # ρ du/dt
        rate[:, 1:3] = force
        rate[:, 3] = -ft / self.m + (u[:, 0] * force[:, 0] + u[:, 1] * force[:, 1])
        return rate, _Explicit(c, kv, kt, fv, ft, u_flat, theta)

    def step(self, U, dt, explicit=None, scale=None):
        """Implicit Euler over ``dt`` (scalar or per node) from ``U``; with ``explicit`` (from
        :meth:`explicit_rate` at the step's initial state) in δ-form, with that state's
        coefficients (module Notes)."""
        th = self.thermo
        nu, u, theta = th.state(U)
        rho = U[:, 0]
        ex = explicit
        c = ex.c if ex is not None else self._coefficients(nu, u, theta)
        if c is None:
            self._last = None   # no implicit change this step: nothing to extrapolate from
            return U
        # --- velocity
        rm = rho * self.m / dt
        diag_v = np.repeat(rm, 2)
        # the δ-form's values are reused as they are (a copy: ``matrix`` adds the diagonal in place,
        # and a restarted step passes the same ``explicit`` again)
        data = self.S_v1 @ c.mu + self.S_v2 @ (c.lam - c.mu) if ex is None else ex.kv.copy()
        Av = self.sys_v.matrix(data, diag_v + np.repeat(c.robin_v, 2))
        u_star = u.reshape(-1)
        # the change is extrapolated from U^n in δ-form (its fixed point: U+ = U^n), else from U*
        form, u0, th0 = ("delta", ex.u, ex.theta) if ex is not None else ("lie", u_star, theta)
        last, self._last = self._last, None
        x0_v = self._start(last, form, "v", u0, u_star, diag_v / Av.data[self.sys_v.diag_idx], dt)
        rhs_v = diag_v * u_star
        if ex is not None:   # s times the explicit terms, s the fraction of the rate the stages took
            rhs_v += ex.fv if scale is None else ex.fv * np.repeat(scale, 2)
        u_new = self.sys_v.solve(Av, rhs_v, u_star, x0_v, refresh=self.refresh)
        hist = {"form": form, "dt": dt, "v": (u_new - u0, u_star - u0)}
        u_new = u_new.reshape(-1, 2)
        # --- temperature
        rc = rho * self.m * th.cv / dt
        rhs = rc * theta + self._heat(u_new, c)
        if ex is not None:
            rhs += ex.ft if scale is None else ex.ft * scale
        if self.conduction and np.any(c.kappa):
            kt = self.S_lap @ c.kappa if ex is None else ex.kt.copy()
            At = self.sys_t.matrix(kt, rc + c.robin_t)
            x0_t = self._start(last, form, "t", th0, theta, rc / At.data[self.sys_t.diag_idx], dt)
            theta_new = self.sys_t.solve(At, rhs, theta, x0_t, refresh=self.refresh)
        else:
            theta_new = rhs / (rc + c.robin_t)
        hist["t"] = (theta_new - th0, theta - th0)
        self._last = hist
        out = th.conserved(nu, u_new, theta_new)
        return out

    def _start(self, last, form, key, origin, star, g, dt):
        r"""The CG starting point of system ``key`` ("v" or "t"; Dirichlet dofs from ``star``).

        With s = X* − X0 the stages' change from the origin X0 (U^n in δ-form, whose implicit
        step has U^n as its fixed point; U* in Lie form, s = 0), δ the step's change from X0,
        g_i = D_ii/A_ii the lumped-mass share of the system's diagonal (Jacobi's estimate of
        δ = (D + K)^{-1} D s in δ-form), and (δ', s', Δt') the last step's:

        .. math:: x_0 = X_0 + g\,s + \frac{\Delta t}{\Delta t'}\,(\delta' - g\,s').

        Exact where the last step's correction repeats; with g → 1 (the lumped mass dominates:
        the dilute stream) it is U* plus the last implicit change (the start up to 0.10.0), with
        g → 0 (stiff: the pile) U^n plus the last change, which near a steady state is the slow
        drift of the state, nearly the same from step to step, while U+ − U* carries the stages'
        increment, which is not (`docs/data/v0101/cg_guess.py`).

        The answer is the same to the CG tolerance; the price: near a steady state the iterate
        stops at a different point inside the 1e-9 tolerance every step, so the steady residual
        levels off at ≈ 3e-8 per flow time instead of round-off (measured on the quick stress
        grid, with the start of 0.10.0).  At a refresh step (``self.refresh``, every
        ``Simulation.refresh_every`` steps, where checkpoints are taken), after a step of the
        other form, or without history, the history term is dropped (x0 = X0 + g s), so a resumed
        run repeats the uninterrupted one bit for bit.
        """
        fresh = self.refresh or last is None or last["form"] != form or last[key][0].shape != origin.shape
        # Lie form: origin = star, s = s' = 0 exactly, so this is 0.10.0's U* + r δ' (its values)
        x0 = origin + g * (star - origin)
        if not fresh:
            d_last, s_last = last[key]
            x0 += self._ratio(dt, last["dt"], key) * (d_last - g * s_last)
        fixed = (self.sys_v if key == "v" else self.sys_t).fixed
        x0[fixed] = star[fixed]
        return x0

    @staticmethod
    def _ratio(dt, dt_last, key):
        """Δt/Δt' per dof of system ``key`` (scalar for a global step)."""
        r = np.asarray(dt, float) / np.asarray(dt_last, float)
        return np.repeat(r, 2) if (r.ndim and key == "v") else r
