"""Tests of the inelastic hard-disk kinetic theory closures."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from kinetic_flow.closures import kinetic
from kinetic_flow.closures.radial import NU_RCP_DISKS, g0

from closure_args import D, RHO_P, kw

PROFILE = settings.get_profile("closures")

nus = st.floats(1e-6, NU_RCP_DISKS - 1e-4)
thetas = st.floats(1e-8, 10.0)
restitutions = st.floats(0.5, 1.0)


@given(nu=nus, theta=thetas, e=restitutions)
@PROFILE
def test_positivity(nu, theta, e):
    assert kinetic.pressure(nu, theta, **kw(e, d=False)) > 0.0
    assert kinetic.shear_viscosity(nu, theta, **kw(e)) > 0.0
    assert kinetic.bulk_viscosity(nu, theta, **kw(e)) > 0.0
    assert kinetic.conductivity(nu, theta, **kw(e)) > 0.0
    assert kinetic.cooling_rate(nu, theta, d=D, restitution=e) >= 0.0
    assert kinetic.cooling(nu, theta, **kw(e)) >= 0.0


def test_viscosity_positive_for_all_restitutions_and_conductivity_down_to_012():
    nu = np.linspace(0.0, NU_RCP_DISKS - 1e-5, 20001)
    for e in np.linspace(0.0, 1.0, 11):
        assert np.all(kinetic.shear_viscosity(nu, 1.0, **kw(e)) > 0.0)
    for e in np.linspace(0.12, 1.0, 45):
        assert np.all(kinetic.conductivity(nu, 1.0, **kw(e)) > 0.0)


@given(e=restitutions, theta=thetas)
@PROFILE
def test_pressure_monotone_in_nu(e, theta):
    nu = np.linspace(0.0, NU_RCP_DISKS - 1e-6, 4001)
    p = kinetic.pressure(nu, theta, **kw(e, d=False))
    assert np.all(np.diff(p) > 0.0)
    assert np.all(kinetic.dp_dnu(nu, theta, **kw(e, d=False)) > 0.0)


@given(nu=st.floats(1e-3, NU_RCP_DISKS - 0.02), theta=thetas, e=st.floats(0.0, 1.0))
@PROFILE
def test_pressure_derivatives_match_central_differences(nu, theta, e):
    k = kw(e, d=False)
    h = 1e-7
    fd_nu = (kinetic.pressure(nu + h, theta, **k) - kinetic.pressure(nu - h, theta, **k)) / (2 * h)
    # same budget as for g0 (test_closures_radial): truncation ~1e-10, kink at nu_freeze
    # <= 1e-6, rounding ~1e-9 relative -> rtol 1e-5
    assert kinetic.dp_dnu(nu, theta, **k) == pytest.approx(fd_nu, rel=1e-5)
    ht = 1e-6 * theta
    fd_th = (kinetic.pressure(nu, theta + ht, **k) - kinetic.pressure(nu, theta - ht, **k)) / (2 * ht)
    # p is linear in theta: no truncation error, rounding ~ 1e-16/1e-6 -> rtol 1e-8
    assert kinetic.dp_dtheta(nu, theta, **k) == pytest.approx(fd_th, rel=1e-8)


@given(theta=thetas, e=restitutions)
@PROFILE
def test_dilute_limit(theta, e):
    nu = 1e-9
    p = kinetic.pressure(nu, theta, **kw(e, d=False))
    assert p / (RHO_P * nu * theta) == pytest.approx(1.0, rel=1e-8)      # p -> rho theta
    assert 1.0 + kinetic.compressibility(nu, restitution=e) == pytest.approx(2.0, rel=1e-8)
    eta0 = kinetic.dilute_viscosity(theta, rho_p=RHO_P, d=D)
    # dilute inelastic viscosity: eta0 / (nu_eta* - zeta*/2) = 8 eta0 / ((1+e)(5-e))
    assert kinetic.shear_viscosity(0.0, theta, **kw(e)) == pytest.approx(
        8.0 * eta0 / ((1 + e) * (5 - e)), rel=1e-12)
    assert kinetic.bulk_viscosity(0.0, theta, **kw(e)) == 0.0


def test_elastic_limit_zero_cooling_and_enskog_values():
    nu = np.linspace(0.0, 0.8, 81)
    theta = 0.3
    assert np.all(kinetic.cooling_rate(nu, theta, d=D, restitution=1.0) == 0.0)
    assert np.all(kinetic.cooling(nu, theta, **kw(1.0)) == 0.0)
    g = g0(nu)
    eta0 = kinetic.dilute_viscosity(theta, rho_p=RHO_P, d=D)
    eta_enskog = eta0 * (1 / g + 2 * nu + (1 + 8 / np.pi) * nu**2 * g)
    k_enskog = 4 * eta0 * (1 / g + 3 * nu + (9 / 4 + 4 / np.pi) * nu**2 * g)
    np.testing.assert_allclose(kinetic.shear_viscosity(nu, theta, **kw(1.0)), eta_enskog, rtol=1e-12)
    np.testing.assert_allclose(kinetic.conductivity(nu, theta, **kw(1.0)), k_enskog, rtol=1e-12)


def test_cooling_rate_formula_and_energy_loss():
    nu, theta, e = 0.3, 0.05, 0.9
    zeta = kinetic.cooling_rate(nu, theta, d=D, restitution=e)
    # zeta = sqrt(pi)(1-e^2) g0 n d sqrt(theta) with n = 4 nu/(pi d^2)
    n = 4 * nu / (np.pi * D**2)
    assert zeta == pytest.approx(np.sqrt(np.pi) * (1 - e**2) * g0(nu) * n * D * np.sqrt(theta), rel=1e-13)
    gamma = kinetic.cooling(nu, theta, **kw(e))
    assert gamma == pytest.approx(RHO_P * nu * zeta * theta, rel=1e-14)
    # zeta proportional to sqrt(theta) at fixed nu
    assert kinetic.cooling_rate(nu, 4 * theta, d=D, restitution=e) == pytest.approx(2 * zeta, rel=1e-14)


def test_broadcasting():
    nu = np.linspace(0.01, 0.7, 5)[:, None]
    theta = np.linspace(0.1, 1.0, 3)[None, :]
    for f in (kinetic.shear_viscosity, kinetic.bulk_viscosity, kinetic.conductivity, kinetic.cooling):
        assert f(nu, theta, **kw(0.9)).shape == (5, 3)
    for f in (kinetic.pressure, kinetic.dp_dnu, kinetic.dp_dtheta):
        assert f(nu, theta, **kw(0.9, d=False)).shape == (5, 3)
