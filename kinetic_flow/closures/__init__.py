"""Closures for granular hydrodynamics: pure vectorised numpy functions of the fields.

Conventions: ``nu`` solid fraction, ``rho = rho_p * nu``, ``theta`` granular temperature
per unit mass per degree of freedom (m^2/s^2; in 2D the internal energy per unit mass is
e = theta; the paper's PIV temperature is T = 2 theta), ``d`` grain diameter.

Modules
-------
==========  =============================================================================
radial      g0(nu) for disks (Henderson, C1-continued to diverge at random close packing)
kinetic     inelastic hard disks: pressure, viscosities, conductivity, cooling
spheres     inelastic hard spheres (Lun et al. 1984, c_v = 3/2), read depth-averaged
haff        Haff (1983) gap closures
hcs         Haff's homogeneous-cooling law: haff_time, haff_temperature
ideal_gas   elastic polytropic gas (reference)
frictional  Johnson-Jackson frictional pressure, Schaeffer viscosity
plates      quasi-2D cell plates: Coulomb friction and plate-collision cooling (a model)
closure     the Closure bundle (totals, gamma_eff, sound_speed) and its part types
registry    ``get_closure(name, **params) -> Closure``; ``register_*`` decorators
==========  =============================================================================
"""
from . import closure, frictional, haff, hcs, ideal_gas, kinetic, plates, radial, registry, spheres
from .hcs import haff_temperature, haff_time
from .radial import NU_FREEZE_DISKS, NU_RCP_DISKS, dg0_dnu, g0
from .closure import Closure, FrictionalModel, KineticModel, PlatesModel
from .registry import (
    Params,
    available_closures,
    closure_parameters,
    get_closure,
    register_closure,
    register_frictional,
    register_plates,
)

__all__ = [
    "Closure",
    "FrictionalModel",
    "KineticModel",
    "PlatesModel",
    "Params",
    "available_closures",
    "closure_parameters",
    "get_closure",
    "register_closure",
    "register_frictional",
    "register_plates",
    "g0",
    "dg0_dnu",
    "NU_RCP_DISKS",
    "NU_FREEZE_DISKS",
    "haff_time",
    "haff_temperature",
    "radial",
    "spheres",
    "kinetic",
    "haff",
    "hcs",
    "ideal_gas",
    "frictional",
    "plates",
    "closure",
    "registry",
]
