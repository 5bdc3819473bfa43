"""Kinetic theory of smooth inelastic hard spheres (3D, Lun et al. 1984), read depth-averaged.

The quasi-2D cell is about four grains deep (3 mm beads, 12.5 mm between the plates), so its
grains collide as spheres, at the 3D volume fraction ν that the scene's number flux gives.
This closure uses the 3D coefficients per unit volume of Lun, Savage, Jeffrey & Chepurniy
(1984), in the form MFIX implements (``calc_mu_s.f``, kinetic theory ``Lun_1984`` with the
factor (2 + α)/3 set to 1, the original theory), for the in-plane fields of the 2D model.

Against the disk closure (:mod:`.kinetic`) at the same ν and θ a sphere gas collides three
times as often (collision frequency 24 ν g0 √θ/(√π d) against 8 ν g0 √θ/(√π d)), stores
3/2 θ of fluctuation energy per unit mass (``cv = 1.5``) instead of θ, and so cools twice as
fast; its dilute viscosity is 5/12 and its dilute conductivity 25/64 of the disks' (per unit
volume), and its mean free path d/(6√2 ν g0) is 0.42 of the disks' πd/(8√2 ν g0).

Conventions as in :mod:`.kinetic`: θ per unit mass per degree of freedom (the in-plane PIV
temperature is still T = 2θ), q = −k ∇θ, units per unit volume (the 2D fields read per unit
depth).  With η = (1 + e)/2.  g0 is Carnahan–Starling's, continued (C1) above
``nu_freeze`` to diverge at random close packing ``nu_rcp`` (0.64), as :mod:`.radial` does
for disks.
"""
from __future__ import annotations

import numpy as np

from ._util import as_float_array
from .radial import continued

__all__ = ["NU_RCP_SPHERES", "NU_FREEZE_SPHERES", "CV_SPHERES", "g0", "dg0_dnu", "compressibility",
           "pressure", "dp_dnu", "dp_dtheta", "dilute_viscosity", "shear_viscosity", "bulk_viscosity",
           "conductivity", "effective_restitution", "cooling_rate"]

#: Random close packing of monodisperse spheres (≈ 0.64).
NU_RCP_SPHERES = 0.64
#: Onset of the continuation of Carnahan–Starling's g0: the hard-sphere freezing fraction 0.494.
NU_FREEZE_SPHERES = 0.49
#: Fluctuation energy per unit mass per unit θ of a sphere gas (three translational degrees of freedom).
CV_SPHERES = 1.5

_SQRT_PI = np.sqrt(np.pi)


# powers as products: NumPy's float power takes ~14 ns per element where a product takes
# ~0.5 (12.7k nodes: 180 us against 8), and g0 is evaluated ~18 times per step
def _cs(nu):
    x = 1.0 - nu
    return (1.0 - 0.5 * nu) / (x * x * x)


def _dcs(nu):
    x = 1.0 - nu
    x2 = x * x
    return (2.5 - nu) / (x2 * x2)


def _check(nu_rcp, nu_freeze):
    if not 0.0 < nu_freeze < nu_rcp < 1.0:
        raise ValueError(f"need 0 < nu_freeze < nu_rcp < 1, got nu_freeze={nu_freeze!r}, nu_rcp={nu_rcp!r}")


def g0(nu, *, nu_rcp=NU_RCP_SPHERES, nu_freeze=NU_FREEZE_SPHERES):
    r"""Contact value of the pair distribution of hard spheres, continued to diverge at ν_rcp.

    Parameters
    ----------
    nu : array_like
        Solid (volume) fraction.
    nu_rcp, nu_freeze : float, optional
        Divergence point and onset of the continuation, ``0 < nu_freeze < nu_rcp < 1``.

    Returns
    -------
    numpy.ndarray
        g0; ``+inf`` where ``nu >= nu_rcp``.

    Notes
    -----
    .. math:: g_0 = \frac{1 - \nu/2}{(1-\nu)^3} \ (\nu \le \nu_f), \qquad
              g_0 = \frac{A}{\nu_c - \nu} + B \ (\nu_f < \nu < \nu_c),

    A = g_0'(ν_f)(ν_c − ν_f)², B = g_0(ν_f) − A/(ν_c − ν_f): value and slope continuous at ν_f.

    References
    ----------
    N. F. Carnahan & K. E. Starling, J. Chem. Phys. 51, 635 (1969) (g0 as in OpenFOAM's
    ``CarnahanStarling`` radial model and the project notes, physics.md); continuation as
    :func:`kinetic_flow.closures.radial.g0` (our C1 form of Torquato's).
    """
    _check(nu_rcp, nu_freeze)
    return continued(nu, _cs, _dcs, nu_rcp, nu_freeze)


def dg0_dnu(nu, *, nu_rcp=NU_RCP_SPHERES, nu_freeze=NU_FREEZE_SPHERES):
    r"""Analytic derivative of :func:`g0`.

    Notes
    -----
    .. math:: g_0' = \frac{5/2 - \nu}{(1-\nu)^4}\ (\nu \le \nu_f), \qquad \frac{A}{(\nu_c-\nu)^2}\ (\nu > \nu_f).

    Derived here (quotient rule); checked against central differences in the tests.

    References
    ----------
    As for :func:`g0`.
    """
    _check(nu_rcp, nu_freeze)
    return continued(nu, _cs, _dcs, nu_rcp, nu_freeze, derivative=True)


def compressibility(nu, *, restitution, nu_rcp=NU_RCP_SPHERES, nu_freeze=NU_FREEZE_SPHERES):
    r"""Z = p/(ρθ) of the sphere gas.

    Notes
    -----
    .. math:: Z = 1 + 2(1+e)\,\nu g_0 = 1 + 4\eta\,\nu g_0 .

    References
    ----------
    Lun et al., J. Fluid Mech. 140, 223 (1984); MFIX ``calc_mu_s.f`` (P_s = ROP_s (1 + 4 η ε_s g0) Θ),
    read at the source.
    """
    nu = as_float_array(nu)
    return 1.0 + 2.0 * (1.0 + restitution) * nu * g0(nu, nu_rcp=nu_rcp, nu_freeze=nu_freeze)


def pressure(nu, theta, *, rho_p, restitution, nu_rcp=NU_RCP_SPHERES, nu_freeze=NU_FREEZE_SPHERES):
    r"""Kinetic + collisional pressure p = ρ_p ν θ Z (Pa).

    Notes
    -----
    .. math:: p = \rho_p\nu\theta\,[1 + 2(1+e)\nu g_0].

    References
    ----------
    As for :func:`compressibility`.
    """
    z = compressibility(nu, restitution=restitution, nu_rcp=nu_rcp, nu_freeze=nu_freeze)
    return rho_p * as_float_array(nu) * as_float_array(theta) * z


def dp_dnu(nu, theta, *, rho_p, restitution, nu_rcp=NU_RCP_SPHERES, nu_freeze=NU_FREEZE_SPHERES):
    r"""∂p/∂ν at fixed θ (Pa).

    Notes
    -----
    .. math:: \partial_\nu p = \rho_p\theta\,[1 + 2(1+e)(2\nu g_0 + \nu^2 g_0')] > 0 .

    Derived here; checked against central differences in the tests.

    References
    ----------
    Derivative of :func:`pressure`.
    """
    nu = as_float_array(nu)
    kw = dict(nu_rcp=nu_rcp, nu_freeze=nu_freeze)
    bracket = 1.0 + 2.0 * (1.0 + restitution) * (2.0 * nu * g0(nu, **kw) + nu * nu * dg0_dnu(nu, **kw))
    return rho_p * as_float_array(theta) * bracket


def dp_dtheta(nu, theta, *, rho_p, restitution, nu_rcp=NU_RCP_SPHERES, nu_freeze=NU_FREEZE_SPHERES):
    r"""∂p/∂θ at fixed ν (kg/m³): ρ_p ν Z.

    References
    ----------
    Derivative of :func:`pressure`.
    """
    nu = as_float_array(nu)
    z = compressibility(nu, restitution=restitution, nu_rcp=nu_rcp, nu_freeze=nu_freeze)
    return rho_p * nu * z * np.ones_like(as_float_array(theta))


def dilute_viscosity(theta, *, rho_p, d):
    r"""Dilute (Boltzmann) shear viscosity of hard spheres, μ = 5√π ρ_p d √θ / 96 (Pa s).

    Notes
    -----
    .. math:: \mu = \frac{5\sqrt{\pi}}{96}\,\rho_p d\sqrt{\theta} = \frac{5}{16 d^2}\sqrt{\frac{mT}{\pi}},
              \quad m = \rho_p\pi d^3/6,\ T = m\theta .

    References
    ----------
    Chapman & Cowling; MFIX ``calc_mu_s.f`` (Mu = 5 √(π Θ) D_p RO_s / 96), read at the source.
    """
    return (5.0 * _SQRT_PI / 96.0) * rho_p * d * np.sqrt(as_float_array(theta))


def _parts(nu, theta, rho_p, d, restitution, nu_rcp, nu_freeze):
    nu = as_float_array(nu)
    g = g0(nu, nu_rcp=nu_rcp, nu_freeze=nu_freeze)
    mu = dilute_viscosity(theta, rho_p=rho_p, d=d)
    mu_b = 256.0 * mu * nu * nu * g / (5.0 * np.pi)
    return nu, g, mu, mu_b, 0.5 * (1.0 + restitution)


def shear_viscosity(nu, theta, *, rho_p, d, restitution, nu_rcp=NU_RCP_SPHERES, nu_freeze=NU_FREEZE_SPHERES):
    r"""Shear viscosity of inelastic spheres (Lun et al. 1984) (Pa s).

    Notes
    -----
    With η = (1+e)/2, μ from :func:`dilute_viscosity` and :math:`\mu_b = \frac{256}{5\pi}\mu\nu^2 g_0`:

    .. math:: \mu_s = \frac{\mu}{\eta(2-\eta)g_0}\,\big(1 + \tfrac85\eta\nu g_0\big)
              \big(1 + \tfrac85\eta(3\eta-2)\nu g_0\big) + \tfrac35\eta\,\mu_b .

    Positive for e ≥ 1/3 (then 3η − 2 ≥ 0); for smaller e the second factor turns negative at
    large ν g0, a limitation of the theory.

    References
    ----------
    C. K. K. Lun, S. B. Savage, D. J. Jeffrey & N. Chepurniy, J. Fluid Mech. 140, 223 (1984);
    the form of MFIX ``calc_mu_s.f`` with (2 + α)/3 = 1 (MFIX's comment: α = 1 recovers the
    original theory), read at the source.
    """
    nu, g, mu, mu_b, eta = _parts(nu, theta, rho_p, d, restitution, nu_rcp, nu_freeze)
    G = nu * g
    return (mu / (eta * (2.0 - eta) * g) * (1.0 + 1.6 * eta * G) * (1.0 + 1.6 * eta * (3.0 * eta - 2.0) * G)
            + 0.6 * eta * mu_b)


def bulk_viscosity(nu, theta, *, rho_p, d, restitution, nu_rcp=NU_RCP_SPHERES, nu_freeze=NU_FREEZE_SPHERES):
    r"""Bulk viscosity η μ_b = (4/3)(1+e) ρ_p d ν² g0 √(θ/π) (Pa s).

    References
    ----------
    Lun et al. (1984); MFIX ``calc_mu_s.f`` (λ_s = η Mu_b − 2μ_s/3, the Lamé form of the same
    bulk viscosity), read at the source; physics.md.
    """
    nu, g, mu, mu_b, eta = _parts(nu, theta, rho_p, d, restitution, nu_rcp, nu_freeze)
    return eta * mu_b


def conductivity(nu, theta, *, rho_p, d, restitution, nu_rcp=NU_RCP_SPHERES, nu_freeze=NU_FREEZE_SPHERES):
    r"""Granular conductivity of inelastic spheres, q = −k ∇θ (kg/(m s)).

    Notes
    -----
    .. math:: k = \frac{75\sqrt\pi\,\rho_p d\sqrt\theta}{48\,\eta(41-33\eta)}
              \Big[\big(\tfrac1{g_0} + \tfrac{12}5\eta\nu\big)\big(1 + \tfrac{12}5\eta^2(4\eta-3)\nu g_0\big)
              + \tfrac{64}{25\pi}(41-33\eta)\,\eta^2\nu^2 g_0\Big].

    Elastic dilute limit 75√π ρ_p d √θ/384 (Chapman–Enskog).  The factor (4η − 3) is negative
    for e < 1/2; k stays positive at e = 0.9 on 0 ≤ ν < ν_rcp (tests).

    References
    ----------
    Lun et al. (1984); MFIX ``calc_mu_s.f`` (Kth, Kth_s), read at the source.
    """
    nu = as_float_array(nu)
    g = g0(nu, nu_rcp=nu_rcp, nu_freeze=nu_freeze)
    eta = 0.5 * (1.0 + restitution)
    k_dil = 75.0 * _SQRT_PI * rho_p * d * np.sqrt(as_float_array(theta)) / (48.0 * eta * (41.0 - 33.0 * eta))
    bracket = ((1.0 / g + 2.4 * eta * nu) * (1.0 + 2.4 * eta * eta * (4.0 * eta - 3.0) * nu * g)
               + 64.0 / (25.0 * np.pi) * (41.0 - 33.0 * eta) * (eta * nu) ** 2 * g)
    return k_dil * bracket


def effective_restitution(restitution, friction):
    r"""Effective restitution of rough (frictional) spheres in the energy loss, Chialvo & Sundaresan.

    Parameters
    ----------
    restitution : float
        Normal coefficient of restitution e of a grain–grain collision.
    friction : float
        Grain–grain (sliding) friction coefficient μ ≥ 0.

    Returns
    -------
    float
        :math:`e_\mathrm{eff}`; equal to e for μ = 0.

    Notes
    -----
    .. math:: e_\mathrm{eff} = e - \tfrac32\,\mu\,e^{-3\mu}.

    A fit to DEM simulations of frictional spheres: the energy that sliding and rotation take
    out of the translational fluctuations, charged to the collisional loss by replacing
    :math:`1-e^2` with :math:`1-e_\mathrm{eff}^2` there only (pressure and transport keep e).
    The shift is largest, 0.18, at μ = 1/3. Raises ``ValueError`` unless μ ≥ 0 and
    :math:`e_\mathrm{eff} > 0`.

    References
    ----------
    Chialvo & Sundaresan, Phys. Fluids 25, 070603 (2013), the effective restitution and the
    modified dissipation K' = K (1 − e_eff²)/(1 − e²) (as implemented in a public
    OpenFOAM kinetic-theory model, read at the source).
    """
    restitution, friction = float(restitution), float(friction)
    if not (friction >= 0.0 and np.isfinite(friction)):
        raise ValueError(f"friction: expected a finite value >= 0, got {friction!r}")
    e_eff = restitution - 1.5 * friction * np.exp(-3.0 * friction)
    if not e_eff > 0.0:
        raise ValueError(f"friction: {friction!r} with restitution {restitution!r} gives effective "
                         f"restitution {e_eff:.4g} <= 0, outside the Chialvo–Sundaresan fit")
    return float(e_eff)


def cooling_rate(nu, theta, *, d, restitution, friction=0.0, nu_rcp=NU_RCP_SPHERES,
                 nu_freeze=NU_FREEZE_SPHERES):
    r"""Collisional cooling rate ζ of inelastic spheres, dθ/dt = −ζθ (1/s).

    Parameters
    ----------
    nu, theta : array_like
        Volume fraction and granular temperature (m²/s²).
    d : float
        Grain diameter (m).
    restitution : float
        Normal restitution e.
    friction : float, optional
        Grain–grain friction μ; 0 (smooth spheres) by default. See :func:`effective_restitution`.
    nu_rcp, nu_freeze : float, optional
        Parameters of :func:`g0`.

    Notes
    -----
    The energy loss per unit volume of Lun et al.,
    :math:`\gamma = \frac{12(1-e^2)}{\sqrt\pi}\rho_p\frac{\nu^2 g_0\theta^{3/2}}{d}`, over the
    fluctuation energy :math:`\rho\,c_v\theta` with c_v = 3/2:

    .. math:: \zeta = \frac{\gamma}{\tfrac32\rho_p\nu\theta} = \frac{8(1-e_\mathrm{eff}^2)}{\sqrt\pi}
              \frac{\nu g_0\sqrt\theta}{d},

    with :math:`e_\mathrm{eff} = e` for smooth spheres (μ = 0), else :func:`effective_restitution`.

    References
    ----------
    Lun et al. (1984); MFIX ``calc_mu_s.f`` (K_4m = 12(1 − e²) RO_s g0/(D_p √π)), read at the
    source; physics.md. Chialvo & Sundaresan (2013) for μ > 0.
    """
    e = restitution if friction == 0.0 else effective_restitution(restitution, friction)
    nu = as_float_array(nu)
    g = g0(nu, nu_rcp=nu_rcp, nu_freeze=nu_freeze)
    return (8.0 / _SQRT_PI) * (1.0 - e ** 2) * nu * g * np.sqrt(as_float_array(theta)) / d
