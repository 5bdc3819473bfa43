"""Closure registries: kinetic closures, frictional (dense) stress, plate sinks.

``get_closure(name, **params)`` returns a frozen :class:`Closure` whose callables are the
module functions with their parameters bound (``functools.partial``, so a Closure
pickles). Frictional and plate parts come from their own registries and combine with any
kinetic closure::

    c = get_closure("disk", restitution=0.9,
                    frictional="johnson_jackson", frictional_params={"nu_min": 0.5},
                    plates="coulomb", plates_params={"mu_w": 0.3, "e_w": 0.8})
    p = c.pressure(nu, theta)        # kinetic + frictional, Pa
    zeta = c.cooling_rate(nu, theta) # collisional + plate collisions, 1/s

New entries are added with the decorators :func:`register_closure`,
:func:`register_frictional` and :func:`register_plates` on a factory taking keyword
parameters (with defaults) and returning a :class:`KineticModel`,
:class:`FrictionalModel` or :class:`PlatesModel`.

A kinetic model must have a pressure linear in theta, p = rho_p nu theta Z(nu), and
expose Z as ``compressibility``; ``gamma_eff`` and ``sound_speed`` rely on it.
"""
from __future__ import annotations

import inspect
from functools import partial
from typing import Callable, Iterator, Mapping

import numpy as np

from . import frictional as _fr
from . import haff as _haff
from . import ideal_gas as _ig
from . import kinetic as _kin
from . import plates as _pl
from . import spheres as _sph
from ._util import check_positive, check_restitution
from .closure import Closure, FrictionalModel, KineticModel, PlatesModel, assemble
from .radial import NU_FREEZE_DISKS, NU_RCP_DISKS
from .radial import g0 as _radial_g0

__all__ = [
    "Params",
    "KineticModel",
    "FrictionalModel",
    "PlatesModel",
    "Closure",
    "register_closure",
    "register_frictional",
    "register_plates",
    "available_closures",
    "closure_parameters",
    "get_closure",
]

_KINETIC: dict[str, Callable] = {}
_FRICTIONAL: dict[str, Callable] = {}
_PLATES: dict[str, Callable] = {}


class Params(Mapping):
    """Read-only, picklable mapping of resolved closure parameters."""

    def __init__(self, items):
        self._d = dict(items)

    def __getitem__(self, key):
        return self._d[key]

    def __iter__(self) -> Iterator:
        return iter(self._d)

    def __len__(self):
        return len(self._d)

    def __repr__(self):
        return f"Params({self._d!r})"


def _register(table, kind, name):
    def decorator(factory):
        if name in table:
            raise ValueError(f"{kind} {name!r} is already registered")
        table[name] = factory
        return factory
    return decorator


def register_closure(name):
    """Decorator registering a kinetic-closure factory under ``name``.

    Parameters
    ----------
    name : str
        Registry key used by :func:`get_closure`.

    Returns
    -------
    callable
        Decorator; the factory takes keyword parameters (with defaults), returns a
        :class:`KineticModel`, and is returned unchanged.

    Notes
    -----
    Raises ``ValueError`` (when applied) if ``name`` is taken. The factory's keyword
    signature defines the accepted parameters; their resolved values become
    ``Closure.params`` and must include ``rho_p``.
    """
    return _register(_KINETIC, "closure", name)


def register_frictional(name):
    """Decorator registering a frictional-stress factory (returns a :class:`FrictionalModel`).

    Parameters
    ----------
    name : str
        Registry key, the ``frictional=`` argument of :func:`get_closure`.

    Returns
    -------
    callable
        Decorator returning the factory unchanged.

    Notes
    -----
    As :func:`register_closure`.
    """
    return _register(_FRICTIONAL, "frictional model", name)


def register_plates(name):
    """Decorator registering a plate-sink factory (returns a :class:`PlatesModel`).

    Parameters
    ----------
    name : str
        Registry key, the ``plates=`` argument of :func:`get_closure`.

    Returns
    -------
    callable
        Decorator returning the factory unchanged.

    Notes
    -----
    As :func:`register_closure`.
    """
    return _register(_PLATES, "plates model", name)


def available_closures():
    """Names in the three registries.

    Returns
    -------
    dict
        ``{"closures": [...], "frictional": [...], "plates": [...]}``.
    """
    return {"closures": sorted(_KINETIC), "frictional": sorted(_FRICTIONAL),
            "plates": sorted(_PLATES)}


def closure_parameters(name: str) -> frozenset:
    """The keyword parameters the kinetic closure ``name`` takes (its factory's signature).

    Raises
    ------
    KeyError
        For an unknown closure.
    """
    try:
        return frozenset(inspect.signature(_KINETIC[name]).parameters)
    except KeyError:
        raise KeyError(f"unknown closure {name!r}; known: {sorted(_KINETIC)}") from None


def _build(table, kind, name, params):
    try:
        factory = table[name]
    except KeyError:
        raise KeyError(f"unknown {kind} {name!r}; known: {sorted(table)}") from None
    bound = inspect.signature(factory).bind(**dict(params or {}))  # TypeError if unknown
    bound.apply_defaults()
    resolved = dict(bound.arguments)
    return factory(**resolved), Params(resolved)


# ---------------------------------------------------------------- kinetic closures
@register_closure("disk")
def _disk(*, rho_p=2500.0, d=3e-3, restitution=0.9, nu_rcp=NU_RCP_DISKS,
          nu_freeze=NU_FREEZE_DISKS):
    """Inelastic hard disks (:mod:`.kinetic`); defaults: 3 mm glass beads, e = 0.9."""
    check_positive(rho_p, "rho_p")
    check_positive(d, "d")
    check_restitution(restitution)
    g = dict(nu_rcp=nu_rcp, nu_freeze=nu_freeze)
    p = dict(rho_p=rho_p, restitution=restitution, **g)
    t = dict(p, d=d)
    return KineticModel(
        compressibility=partial(_kin.compressibility, restitution=restitution, **g),
        pressure=partial(_kin.pressure, **p), dp_dnu=partial(_kin.dp_dnu, **p),
        dp_dtheta=partial(_kin.dp_dtheta, **p),
        shear_viscosity=partial(_kin.shear_viscosity, **t),
        bulk_viscosity=partial(_kin.bulk_viscosity, **t),
        conductivity=partial(_kin.conductivity, **t),
        cooling_rate=partial(_kin.cooling_rate, d=d, restitution=restitution, **g),
        g0=partial(_radial_g0, **g))


@register_closure("sphere")
def _sphere(*, rho_p=2500.0, d=3e-3, restitution=0.9, friction=0.0, nu_rcp=_sph.NU_RCP_SPHERES,
            nu_freeze=_sph.NU_FREEZE_SPHERES):
    """Inelastic hard spheres, Lun et al. (1984) (:mod:`.spheres`); c_v = 3/2, packing at 0.64.

    ``friction`` (grain–grain μ) enters the cooling rate only, through Chialvo & Sundaresan's
    effective restitution (:func:`.spheres.effective_restitution`)."""
    check_positive(rho_p, "rho_p")
    check_positive(d, "d")
    check_restitution(restitution)
    _sph.effective_restitution(restitution, friction)  # validates friction
    g = dict(nu_rcp=nu_rcp, nu_freeze=nu_freeze)
    _sph.g0(0.0, **g)  # validates nu_rcp, nu_freeze
    p = dict(rho_p=rho_p, restitution=restitution, **g)
    t = dict(p, d=d)
    return KineticModel(
        compressibility=partial(_sph.compressibility, restitution=restitution, **g),
        pressure=partial(_sph.pressure, **p), dp_dnu=partial(_sph.dp_dnu, **p),
        dp_dtheta=partial(_sph.dp_dtheta, **p),
        shear_viscosity=partial(_sph.shear_viscosity, **t),
        bulk_viscosity=partial(_sph.bulk_viscosity, **t),
        conductivity=partial(_sph.conductivity, **t),
        cooling_rate=partial(_sph.cooling_rate, d=d, restitution=restitution, friction=friction, **g),
        cv=_sph.CV_SPHERES, g0=partial(_sph.g0, **g))


@register_closure("haff")
def _haff_closure(*, rho_p=2500.0, d=3e-3, restitution=0.9, nu_max=NU_RCP_DISKS, c_p=1.0,
                  c_mu=1.0, c_k=1.0, c_diss=1.0, dimension=2):
    """Haff (1983) gap closures (:mod:`.haff`)."""
    check_positive(rho_p, "rho_p")
    check_positive(d, "d")
    check_restitution(restitution)
    common = dict(nu_max=nu_max, dimension=dimension)
    p = dict(rho_p=rho_p, c_p=c_p, **common)
    return KineticModel(
        compressibility=partial(_haff.compressibility, c_p=c_p, **common),
        pressure=partial(_haff.pressure, **p), dp_dnu=partial(_haff.dp_dnu, **p),
        dp_dtheta=partial(_haff.dp_dtheta, **p),
        shear_viscosity=partial(_haff.shear_viscosity, rho_p=rho_p, d=d, c_mu=c_mu, **common),
        bulk_viscosity=partial(_haff.bulk_viscosity, dimension=dimension),
        conductivity=partial(_haff.conductivity, rho_p=rho_p, d=d, c_k=c_k, **common),
        cooling_rate=partial(_haff.cooling_rate, d=d, restitution=restitution, c_diss=c_diss,
                             **common))


@register_closure("ideal_gas")
def _ideal_gas(*, rho_p=2500.0, gamma=2.0, mu=0.0, mu_b=0.0, kappa=0.0):
    """Elastic polytropic gas (:mod:`.ideal_gas`); gamma = 2 is the dilute disk gas."""
    check_positive(rho_p, "rho_p")
    if not gamma > 1.0:
        raise ValueError(f"gamma must be > 1, got {gamma!r}")
    p = dict(rho_p=rho_p, gamma=gamma)
    return KineticModel(
        compressibility=partial(_ig.compressibility, gamma=gamma),
        pressure=partial(_ig.pressure, **p), dp_dnu=partial(_ig.dp_dnu, **p),
        dp_dtheta=partial(_ig.dp_dtheta, **p),
        shear_viscosity=partial(_ig.shear_viscosity, mu=mu),
        bulk_viscosity=partial(_ig.bulk_viscosity, mu_b=mu_b),
        conductivity=partial(_ig.conductivity, kappa=kappa),
        cooling_rate=_ig.cooling_rate)


# ------------------------------------------------------------- frictional, plates
@register_frictional("johnson_jackson")
def _johnson_jackson(*, coeff=0.05, nu_min=0.5, nu_max=0.63, r=2.0, s=5.0, delta=0.01,
                     friction_angle=28.5, strain_rate_floor=1e-3, mu_max=np.inf):
    """Johnson-Jackson pressure with Schaeffer viscosity (:mod:`.frictional`)."""
    p = dict(coeff=coeff, nu_min=nu_min, nu_max=nu_max, r=r, s=s, delta=delta)
    _fr.johnson_jackson_pressure(nu_min, **p)  # validates the parameters
    return FrictionalModel(
        pressure=partial(_fr.johnson_jackson_pressure, **p),
        dp_dnu=partial(_fr.johnson_jackson_dp_dnu, **p),
        viscosity=partial(_fr.schaeffer_viscosity, friction_angle=friction_angle,
                          strain_rate_floor=strain_rate_floor, mu_max=mu_max))


@register_plates("coulomb")
def _coulomb_plates(*, depth=0.0125, mu_w=0.3, speed_floor=1e-3, e_w=0.8,
                    factor=_pl.WALL_COOLING_FACTOR_ISOTROPIC):
    """Coulomb plate friction and plate-collision cooling (:mod:`.plates`)."""
    check_positive(depth, "depth")
    check_restitution(e_w, "e_w")
    return PlatesModel(
        friction_rate=partial(_pl.friction_rate, depth=depth, mu_w=mu_w, speed_floor=speed_floor),
        cooling_rate=partial(_pl.wall_cooling_rate, depth=depth, e_w=e_w, factor=factor))


def get_closure(name, *, frictional=None, frictional_params=None, plates=None,
                plates_params=None, **params):
    """Build a :class:`Closure` from the registries.

    Parameters
    ----------
    name : str
        Kinetic closure: ``"disk"``, ``"sphere"``, ``"haff"``, ``"ideal_gas"`` or a registered name.
    frictional : str, optional
        Frictional-stress model, e.g. ``"johnson_jackson"``; none by default.
    frictional_params : Mapping, optional
        Its parameters.
    plates : str, optional
        Plate-sink model, e.g. ``"coulomb"``; none by default.
    plates_params : Mapping, optional
        Its parameters.
    **params
        Parameters of the kinetic closure (see its factory; unknown names raise TypeError).

    Returns
    -------
    Closure
        Frozen bundle of bound callables.

    Notes
    -----
    Totals: pressure and dp/dnu are kinetic + frictional; the cooling rate is
    collisional + plate collisions; the shear viscosity adds Schaeffer's only when called
    with ``strain_invariant``. See each part's module for formulas and references.
    """
    kin, kp = _build(_KINETIC, "closure", name, params)
    fric = fp = plate = pp = None
    if frictional is not None:
        fric, fp = _build(_FRICTIONAL, "frictional model", frictional, frictional_params)
    if plates is not None:
        plate, pp = _build(_PLATES, "plates model", plates, plates_params)
    return assemble(name, kin, kp, frictional=fric, frictional_params=fp, plates=plate,
                    plates_params=pp)
