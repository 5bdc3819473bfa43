"""The :class:`Closure` bundle and the part types the registries build.

A :class:`Closure` combines a kinetic model with optional frictional and plate parts;
``get_closure`` in :mod:`.registry` builds it. Everything here is picklable (module-level
functions bound with ``functools.partial``).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Callable, Mapping, Optional

import numpy as np

from ._util import as_float_array, masked_apply

__all__ = ["KineticModel", "FrictionalModel", "PlatesModel", "Closure", "assemble"]


@dataclass(frozen=True)
class KineticModel:
    """Bound kinetic callables: ``compressibility(nu)``; the others ``f(nu, theta)``.

    ``cv`` is the fluctuation energy per unit mass per unit θ (1 for disks and the closures
    written with e = θ, 3/2 for spheres); ``g0(nu)``, where given, is the closure's contact
    value (used by the Johnson–Jackson wall condition).
    """

    compressibility: Callable
    pressure: Callable
    dp_dnu: Callable
    dp_dtheta: Callable
    shear_viscosity: Callable
    bulk_viscosity: Callable
    conductivity: Callable
    cooling_rate: Callable
    cv: float = 1.0
    g0: Optional[Callable] = None


@dataclass(frozen=True)
class FrictionalModel:
    """Bound frictional callables: ``pressure(nu)``, ``dp_dnu(nu)``, ``viscosity(p_f, I2)``."""

    pressure: Callable
    dp_dnu: Callable
    viscosity: Callable


@dataclass(frozen=True)
class PlatesModel:
    """Bound plate callables: ``friction_rate(p_over_rho, speed)``, ``cooling_rate(nu, theta)``."""

    friction_rate: Callable
    cooling_rate: Callable


# ------------------------------------------------------------------ combinators
def _total_pressure(nu, theta, *, kin, fric):
    return kin.pressure(nu, theta) + fric.pressure(as_float_array(nu))


def _total_dp_dnu(nu, theta, *, kin, fric):
    return kin.dp_dnu(nu, theta) + fric.dp_dnu(as_float_array(nu))


def _total_shear_viscosity(nu, theta, strain_invariant=None, *, kin, fric):
    mu = kin.shear_viscosity(nu, theta)
    if fric is not None and strain_invariant is not None:
        mu = mu + fric.viscosity(fric.pressure(as_float_array(nu)), strain_invariant)
    return mu


def _total_cooling_rate(nu, theta, *, kin, plates):
    return kin.cooling_rate(nu, theta) + plates.cooling_rate(nu, theta)


@dataclass(frozen=True)
class Closure:
    """A kinetic closure with optional frictional and plate parts, parameters bound.

    Attributes
    ----------
    name : str
        Registry name of the kinetic closure.
    params, frictional_params, plates_params : Mapping
        Resolved parameters (defaults filled in; read-only).
    kinetic, frictional, plates : KineticModel, FrictionalModel or None, PlatesModel or None
        The parts.
    pressure, dp_dnu, dp_dtheta : callable ``(nu, theta)``
        Total pressure (Pa; kinetic + frictional) and its partial derivatives.
    shear_viscosity : callable ``(nu, theta, strain_invariant=None)``
        Kinetic viscosity (Pa s), plus Schaeffer's if ``strain_invariant`` (I_2D, 1/s^2)
        is given and a frictional part is present.
    bulk_viscosity, conductivity : callable ``(nu, theta)``
        Pa s and kg/(m s) (heat flux -k grad theta).
    cooling_rate : callable ``(nu, theta)``
        zeta in 1/s, collisional plus plate collisions: d(theta)/dt = -zeta theta.
    """

    name: str
    params: Mapping
    frictional_params: Optional[Mapping]
    plates_params: Optional[Mapping]
    kinetic: KineticModel
    frictional: Optional[FrictionalModel]
    plates: Optional[PlatesModel]
    pressure: Callable
    dp_dnu: Callable
    dp_dtheta: Callable
    shear_viscosity: Callable
    bulk_viscosity: Callable
    conductivity: Callable
    cooling_rate: Callable

    def _rho_p(self):
        return self.params["rho_p"]

    @property
    def cv(self) -> float:
        """Fluctuation energy per unit mass per unit θ of the kinetic model (1 for disks, 3/2 for spheres)."""
        return self.kinetic.cv

    def frictional_pressure(self, nu):
        """Frictional pressure p_f(nu).

        Parameters
        ----------
        nu : array_like
            Solid fraction.

        Returns
        -------
        numpy.ndarray
            p_f in Pa (zeros without a frictional part).

        Notes
        -----
        The frictional part's pressure, e.g. Johnson & Jackson (1987), see
        :func:`kinetic_flow.closures.frictional.johnson_jackson_pressure`.
        """
        nu = as_float_array(nu)
        return np.zeros(nu.shape) if self.frictional is None else self.frictional.pressure(nu)

    def p_over_rho(self, nu, theta):
        r"""Total pressure per unit bulk density, finite at nu = 0.

        Parameters
        ----------
        nu, theta : array_like
            Solid fraction and granular temperature (m^2/s^2).

        Returns
        -------
        numpy.ndarray
            p/rho in m^2/s^2.

        Notes
        -----
        :math:`p/\rho = Z(\nu)\,\theta + p_f/(\rho_p\nu)`, with the kinetic
        compressibility Z (no 0/0 in a vacuum; p_f vanishes there).

        References
        ----------
        Identity p = rho theta Z + p_f; Z from the kinetic closure's module.
        """
        nu = as_float_array(nu)
        out = self.kinetic.compressibility(nu) * as_float_array(theta)
        if self.frictional is not None:
            pf = self.frictional.pressure(nu)
            out = out + masked_apply(pf > 0.0, lambda a, b: a / (self._rho_p() * b), pf, nu)
        return out

    def gamma_eff(self, nu, theta):
        r"""Local surrogate adiabatic index gamma_eff = 1 + p/(rho e), e = c_v theta.

        Parameters
        ----------
        nu, theta : array_like
            Solid fraction and granular temperature (m^2/s^2).

        Returns
        -------
        numpy.ndarray
            gamma_eff (dimensionless): 2 for a dilute disk gas, 5/3 for a dilute sphere gas,
            gamma for the ideal gas.

        Notes
        -----
        .. math:: \gamma_{eff} = 1 + \frac{Z(\nu)}{c_v} + \frac{p_f(\nu)}{c_v\rho_p \nu \theta}.

        The kinetic part is evaluated as 1 + Z/c_v (exact, no 0/0). Here e = c_v theta; the
        frictional part is then unbounded as theta -> 0 in a cold pile (inf at
        theta = 0). The solver's ``Thermo`` instead uses e = c_v theta + psi(nu) with the
        frictional potential psi (same value without a frictional part).

        References
        ----------
        B. Clayton, J.-L. Guermond & B. Popov, SIAM J. Sci. Comput. (2022), surrogate
        gamma for a general EOS (as summarised in the project's numerics notes; not
        verified at the source).
        """
        nu = as_float_array(nu)
        theta = as_float_array(theta)
        cv = self.cv
        g = 1.0 + self.kinetic.compressibility(nu) / cv * np.ones_like(theta)
        if self.frictional is not None:
            pf = self.frictional.pressure(nu)
            with np.errstate(divide="ignore", invalid="ignore"):
                extra = pf / (cv * self._rho_p() * nu * theta)
            g = g + np.where(pf > 0.0, extra, 0.0)
        return g

    def sound_speed(self, nu, theta):
        r"""Isentropic sound speed, the frictional pressure taken as barotropic.

        Parameters
        ----------
        nu, theta : array_like
            Solid fraction and granular temperature (m^2/s^2).

        Returns
        -------
        numpy.ndarray
            c in m/s.

        Notes
        -----
        With the specific internal energy :math:`\varepsilon = c_v\theta + \psi(\nu)`,
        :math:`p_f = \rho^2 d\psi/d\rho` (compression work against p_f is stored in the
        potential psi, as in the solver's ``Thermo``), along an isentrope
        :math:`c_v\,d\theta = (p_k/\rho^2) d\rho` and

        .. math:: c^2 = \frac{1}{\rho_p}\frac{\partial (p_k + p_f)}{\partial\nu}
                  + \frac{p_k}{c_v\rho^2}\frac{\partial p_k}{\partial\theta}
                  = \frac{1}{\rho_p}\frac{\partial p}{\partial\nu} + \frac{Z^2\theta}{c_v},

        using :math:`\partial p_k/\partial\theta = \rho Z` for the theta-linear kinetic
        pressure. Without a frictional part this is the usual
        :math:`(\partial p/\partial\rho)_e + (p/\rho^2)(\partial p/\partial e)_\rho`.
        A local quantity, not a bound on Riemann wave speeds.

        References
        ----------
        Thermodynamic identity c^2 = (dp/drho)_s; derived here (matches the solver's
        ``Thermo.sound_speed2``).
        """
        nu = as_float_array(nu)
        z = self.kinetic.compressibility(nu)
        c2 = self.dp_dnu(nu, theta) / self._rho_p() + z * z * as_float_array(theta) / self.cv
        return np.sqrt(np.maximum(c2, 0.0))

    def cooling(self, nu, theta):
        r"""Energy loss per unit volume and time (collisions and plate collisions).

        Parameters
        ----------
        nu, theta : array_like
            Solid fraction and granular temperature (m^2/s^2).

        Returns
        -------
        numpy.ndarray
            gamma in W/m^3.

        Notes
        -----
        :math:`\gamma = c_v\rho_p\nu\,\zeta\,\theta` with :attr:`cooling_rate` zeta.

        References
        ----------
        Definition of zeta, d(theta)/dt = -zeta theta, with e = c_v theta.
        """
        nu, theta = as_float_array(nu), as_float_array(theta)
        return self.cv * self._rho_p() * nu * self.cooling_rate(nu, theta) * theta

    def plate_friction_rate(self, nu, theta, speed):
        r"""Plate-friction rate c (acceleration a = -c u) from the total pressure.

        Parameters
        ----------
        nu, theta : array_like
            Solid fraction and granular temperature (m^2/s^2).
        speed : array_like
            Speed ``|u|`` in m/s.

        Returns
        -------
        numpy.ndarray
            c in 1/s (zeros without a plates part).

        Notes
        -----
        :math:`c = 2\mu_w (p/\rho) / (W\sqrt{|u|^2 + u_\epsilon^2})`, see
        :func:`kinetic_flow.closures.plates.friction_rate`.

        References
        ----------
        A model of this project (see :mod:`kinetic_flow.closures.plates`).
        """
        if self.plates is None:
            return np.zeros(np.broadcast_shapes(np.shape(nu), np.shape(theta), np.shape(speed)))
        return self.plates.friction_rate(self.p_over_rho(nu, theta), speed)


def assemble(name, kinetic, params, *, frictional=None, frictional_params=None, plates=None,
             plates_params=None):
    """Combine built parts into a :class:`Closure` (used by ``get_closure``).

    Parameters
    ----------
    name : str
        Kinetic closure name.
    kinetic : KineticModel
        Bound kinetic callables.
    params : Mapping
        Resolved kinetic parameters (must contain ``rho_p``).
    frictional : FrictionalModel, optional
        Frictional part.
    frictional_params : Mapping, optional
        Its resolved parameters.
    plates : PlatesModel, optional
        Plate part.
    plates_params : Mapping, optional
        Its resolved parameters.

    Returns
    -------
    Closure
        Totals: pressure = kinetic + frictional, cooling rate = collisional + plates.
    """
    if frictional is None:
        pressure, dp_dnu = kinetic.pressure, kinetic.dp_dnu
    else:
        pressure = partial(_total_pressure, kin=kinetic, fric=frictional)
        dp_dnu = partial(_total_dp_dnu, kin=kinetic, fric=frictional)
    cooling_rate = kinetic.cooling_rate if plates is None else partial(
        _total_cooling_rate, kin=kinetic, plates=plates)
    return Closure(
        name=name, params=params, frictional_params=frictional_params,
        plates_params=plates_params, kinetic=kinetic, frictional=frictional, plates=plates,
        pressure=pressure, dp_dnu=dp_dnu, dp_dtheta=kinetic.dp_dtheta,
        shear_viscosity=partial(_total_shear_viscosity, kin=kinetic, fric=frictional),
        bulk_viscosity=kinetic.bulk_viscosity, conductivity=kinetic.conductivity,
        cooling_rate=cooling_rate)
