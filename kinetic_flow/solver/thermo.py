"""Equation of state of the hyperbolic system, built from the closures.

The conserved state per node is ``U = (ρ, m_x, m_y, E)`` with ρ = ρ_p ν,
m = ρu and total energy

.. math:: E = \\rho\\,(c_v\\theta + \\psi(\\nu)) + \\tfrac12 \\rho |u|^2 ,

where θ is the granular temperature per unit mass per degree of freedom
(``c_v = 1`` for every registered closure: the 2D disks' fluctuation energy
per unit mass is θ, and the ideal-gas closure is written with e = θ, p =
(γ−1)ρθ), and ψ(ν) is the
potential of the frictional (dense) pressure, :math:`p_f = \\rho^2 d\\psi/d\\rho`,
so that the dense stress enters as a proper (barotropic) part of the equation
of state: :math:`p(\\rho, \\varepsilon) = p_k(\\nu, \\theta) + p_f(\\nu)` with
specific internal energy :math:`\\varepsilon = c_v\\theta + \\psi`.

The sound speed (∂p/∂ρ at constant entropy, using ∂θ/∂ρ|_ε = −p_f/(c_v ρ²)) is
:math:`c^2 = \\partial_\\rho p_k|_\\theta + \\partial_\\rho p_f + \\frac{p_k\\,\\partial_\\theta p_k}{c_v\\rho^2}`,
and the surrogate index of the wave-speed bound is
:math:`\\gamma_Z = 1 + p/(\\rho\\varepsilon)`.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Callable

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from . import kernels as _kernels
from . import kernels_eos as _keos
from . import kernels_state as _kstate

__all__ = ["Thermo"]


def _zero(nu):
    return np.zeros_like(nu)


@dataclass(frozen=True)
class Thermo:
    """Pressure, energy and sound speed as functions of (ν, θ); see module Notes.

    Parameters
    ----------
    rho_p : float
        Material density (kg/m³), ρ = ρ_p ν.
    pk, dpk_dnu, dpk_dtheta : callable
        Kinetic pressure ``p_k(ν, θ)`` (Pa) and its partial derivatives.
    cv : float
        Internal energy per unit mass per unit θ.
    pf, dpf_dnu : callable
        Frictional pressure ``p_f(ν)`` (Pa), exactly zero below its onset.
    nu_max : float
        Fraction at which ``p_f`` (or g0) diverges; states at or above it are
        outside the model.
    """

    rho_p: float
    pk: Callable
    dpk_dnu: Callable
    dpk_dtheta: Callable
    cv: float = 1.0
    pf: Callable = _zero
    dpf_dnu: Callable = _zero
    nu_max: float = np.inf
    nu_onset: float = np.inf
    _psi_table: tuple = ()

    @classmethod
    def build(cls, *, rho_p, pk, dpk_dnu, dpk_dtheta, cv=1.0, pf=None, dpf_dnu=None,
              nu_onset=np.inf, nu_max=np.inf, table_size=8000):
        """Build the EOS; tabulates ψ(ν) = ∫_{ν_onset}^{ν} p_f/(ρ_p ν'^2) dν' when p_f is given."""
        if pf is None:
            return cls(rho_p, pk, dpk_dnu, dpk_dtheta, cv, nu_max=nu_max)
        # ψ on a grid clustered towards nu_max (where p_f grows fastest)
        # Chebyshev-like clustering at both ends: p_f starts as (ν − ν_onset)^r and
        # diverges (or steepens) towards ν_max
        s = np.linspace(0.0, 1.0, table_size)
        nu = nu_onset + (nu_max - nu_onset) * 0.5 * (1.0 - np.cos(np.pi * s)) * (1 - 1e-9)
        integrand = pf(nu) / (rho_p * nu ** 2)
        # ψ by trapezoids on a grid clustered where p_f grows, interpolated by a cubic
        # Hermite spline whose slopes are the exact dψ/dν = p_f/(ρ_p ν²), so that
        # p_f = ρ² dψ/dρ holds at the nodes exactly and between them to O(Δν²)
        psi = np.r_[0.0, np.cumsum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(nu))]
        spline = CubicHermiteSpline(nu, psi, integrand)
        return cls(rho_p, pk, dpk_dnu, dpk_dtheta, cv, pf, dpf_dnu, nu_max, nu_onset, (spline,))

    # -- ψ and its inverse use ---------------------------------------------
    def psi(self, nu):
        """Frictional potential energy per unit mass (J/kg); zero below the onset."""
        if not self._psi_table:
            return np.zeros_like(nu)
        spline, = self._psi_table
        nu = np.asarray(nu, float)
        out = np.zeros(nu.shape)
        hot = nu > self.nu_onset   # the spline only where ψ ≠ 0: the pile is a few % of the nodes
        if hot.any():
            out[hot] = spline(nu[hot])
        return out

    def pressure(self, nu, theta):
        """p = p_k(ν, θ) + p_f(ν); compiled as :meth:`pressure_waves` is (the same bits)."""
        fast = self._compiled_eos(nu, theta)
        if fast is not None:
            return _keos.pressure(nu, theta, self.pf(nu), fast[0])
        return self.pk(nu, theta) + self.pf(nu)

    def internal_energy(self, nu, theta):
        """Specific internal energy ε = c_v θ + ψ(ν)."""
        return self.cv * theta + self.psi(nu)

    def theta_from_energy(self, nu, eps):
        """θ from the specific internal energy (may be ≤ 0 for states outside the domain)."""
        return (eps - self.psi(nu)) / self.cv

    def sound_speed2(self, nu, theta, p_k=None):
        """c² = ∂p/∂ρ at constant entropy (m²/s²)."""
        rho = self.rho_p * nu
        p_k = self.pk(nu, theta) if p_k is None else p_k
        return ((self.dpk_dnu(nu, theta) + self.dpf_dnu(nu)) / self.rho_p
                + p_k * self.dpk_dtheta(nu, theta) / (self.cv * rho * rho))

    def gamma_eff(self, nu, theta, p=None):
        """Surrogate index γ_Z = 1 + p/(ρ ε) of the wave-speed bound."""
        rho = self.rho_p * nu
        p = self.pressure(nu, theta) if p is None else p
        return 1.0 + p / (rho * self.internal_energy(nu, theta))

    def pressure_waves(self, nu, theta):
        """(p, γ_Z, c): :meth:`pressure`, :meth:`gamma_eff` and √:meth:`sound_speed2` at once.

        Compiled for the disk and sphere closures (:func:`~.kernels_eos.pressure_waves`, one
        evaluation of g0 and g0' per node; the same bits where NumPy's powers are libm's, else
        within a few ulp) while ``kernels.USE_NUMBA`` is true;
        else these methods' NumPy forms.  c is NaN where c² < 0 (no admissible state has it);
        neither path warns on states outside the domain (the caller checks them).
        """
        fast = self._compiled_eos(nu, theta)
        if fast is not None:
            args, table = fast
            return _keos.pressure_waves(nu, theta, self.pf(nu), self.dpf_dnu(nu), args, self.rho_p, self.cv,
                                        self.nu_onset, *table)
        p = self.pressure(nu, theta)
        with np.errstate(invalid="ignore", divide="ignore"):   # only states outside the domain
            return p, self.gamma_eff(nu, theta, p), np.sqrt(self.sound_speed2(nu, theta, p - self.pf(nu)))

    def _compiled_eos(self, nu, theta):
        """:attr:`_eos_kernel` where the compiled EOS applies (kernels on, ν and θ 1-D of one
        shape), else None."""
        if _kernels.USE_NUMBA and np.ndim(nu) == 1 and np.shape(theta) == np.shape(nu):
            return self._eos_kernel
        return None

    @cached_property
    def _eos_kernel(self):
        """(:func:`~.kernels_eos.eos_args`, ψ table) of the compiled :meth:`pressure_waves`, made
        once; None for closures the kernel does not know or a ψ that is not a plain ``PPoly``."""
        args, table = _keos.eos_args(self), self._kernel_table
        return None if args is None or table is None else (args, table)

    @cached_property
    def _kernel_table(self):
        """The ψ table in the compiled kernels' form (:func:`~.kernels.psi_table`), made once;
        None if ψ is not a plain ``PPoly`` (then the NumPy path is used)."""
        return _kernels.psi_table(self)

    # -- conserved <-> primitive -------------------------------------------
    def state(self, U):
        """(ν, u (N,2), θ) from U (N,4): :meth:`primitive` without the pressure.

        Compiled (:func:`~kinetic_flow.solver.kernels_state.state`, the same bits) while
        ``kernels.USE_NUMBA`` is true and the ψ table is a plain ``PPoly``; else NumPy.
        """
        table = self._kernel_table if _kernels.USE_NUMBA else None
        if table is not None and np.ndim(U) == 2 and U.shape[1] == 4 and U.dtype == np.float64:
            return _kstate.state(np.ascontiguousarray(U), self.rho_p, self.cv, self.nu_onset, *table)
        rho = U[:, 0]
        u = U[:, 1:3] / rho[:, None]
        nu = rho / self.rho_p
        # u_x² + u_y² written out: the same bits as (u * u).sum(1), which NumPy reduces over
        # the short axis ~10x slower (258 against 22 us on 12.7k nodes)
        eps = U[:, 3] / rho - 0.5 * (u[:, 0] * u[:, 0] + u[:, 1] * u[:, 1])
        return nu, u, self.theta_from_energy(nu, eps)

    def primitive(self, U):
        """(ν, u (N,2), θ, p) from U (N,4)."""
        nu, u, theta = self.state(U)
        return nu, u, theta, self.pressure(nu, theta)

    def conserved(self, nu, u, theta):
        """U (N,4) from ν, u (N,2) and θ."""
        nu = np.asarray(nu, float)
        rho = self.rho_p * nu
        U = np.empty(nu.shape + (4,))
        U[..., 0] = rho
        U[..., 1] = rho * u[..., 0]
        U[..., 2] = rho * u[..., 1]
        U[..., 3] = rho * (self.internal_energy(nu, theta) + 0.5 * (u[..., 0] * u[..., 0] + u[..., 1] * u[..., 1]))
        return U
