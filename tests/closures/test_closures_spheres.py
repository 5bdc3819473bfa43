"""Tests of the inelastic hard-sphere closure (Lun et al. 1984, c_v = 3/2)."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from kinetic_flow.closures import get_closure, kinetic, radial, spheres

from closure_args import D, RHO_P, kw

PROFILE = settings.get_profile("closures")
RCP = spheres.NU_RCP_SPHERES

nus = st.floats(1e-6, RCP - 1e-4)
thetas = st.floats(1e-8, 10.0)
restitutions = st.floats(0.5, 1.0)


@given(nu=nus, theta=thetas, e=restitutions)
@PROFILE
def test_positivity(nu, theta, e):
    assert spheres.pressure(nu, theta, **kw(e, d=False)) > 0.0
    assert spheres.shear_viscosity(nu, theta, **kw(e)) > 0.0
    assert spheres.bulk_viscosity(nu, theta, **kw(e)) > 0.0
    assert spheres.conductivity(nu, theta, **kw(e)) > 0.0
    assert spheres.cooling_rate(nu, theta, d=D, restitution=e) >= 0.0


def test_transport_positive_on_a_dense_grid_down_to_e_half():
    nu = np.linspace(0.0, RCP - 1e-5, 20001)
    for e in np.linspace(0.5, 1.0, 11):
        assert np.all(spheres.shear_viscosity(nu, 1.0, **kw(e)) > 0.0)
        assert np.all(spheres.conductivity(nu, 1.0, **kw(e)) > 0.0)


@given(e=restitutions, theta=thetas)
@PROFILE
def test_pressure_monotone_in_nu_and_divergent_at_packing(e, theta):
    nu = np.linspace(0.0, RCP - 1e-6, 4001)
    p = spheres.pressure(nu, theta, **kw(e, d=False))
    assert np.all(np.diff(p) > 0.0)
    assert np.all(spheres.dp_dnu(nu, theta, **kw(e, d=False)) > 0.0)
    assert np.isinf(spheres.g0(RCP)) and np.isinf(spheres.g0(0.7))


@given(nu=st.floats(1e-3, RCP - 0.02), theta=thetas, e=st.floats(0.0, 1.0))
@PROFILE
def test_derivatives_match_central_differences(nu, theta, e):
    h = 1e-7
    # truncation ~ g''' h^2 ~ 1e-11 relative, the kink of g'' at nu_freeze <= h g''/g' ~ 1e-6,
    # rounding ~ 1e-16/1e-7 -> rtol 1e-5 (the budget of the disk tests)
    fd_g = (spheres.g0(nu + h) - spheres.g0(nu - h)) / (2 * h)
    assert spheres.dg0_dnu(nu) == pytest.approx(fd_g, rel=1e-5)
    k = kw(e, d=False)
    fd = (spheres.pressure(nu + h, theta, **k) - spheres.pressure(nu - h, theta, **k)) / (2 * h)
    assert spheres.dp_dnu(nu, theta, **k) == pytest.approx(fd, rel=1e-5)
    ht = 1e-6 * theta
    fd_th = (spheres.pressure(nu, theta + ht, **k) - spheres.pressure(nu, theta - ht, **k)) / (2 * ht)
    assert spheres.dp_dtheta(nu, theta, **k) == pytest.approx(fd_th, rel=1e-8)  # linear in theta


def test_g0_is_carnahan_starling_below_freezing_and_c1_at_the_onset():
    nu = np.linspace(0.0, spheres.NU_FREEZE_SPHERES, 50)
    np.testing.assert_allclose(spheres.g0(nu), (1 - nu / 2) / (1 - nu) ** 3, rtol=1e-15)
    f, eps = spheres.NU_FREEZE_SPHERES, 1e-9
    assert spheres.g0(f + eps) == pytest.approx(spheres.g0(f), rel=1e-8)
    assert spheres.dg0_dnu(f + eps) == pytest.approx(spheres.dg0_dnu(f), rel=1e-7)
    with pytest.raises(ValueError, match="nu_freeze"):
        spheres.g0(0.1, nu_rcp=0.5, nu_freeze=0.55)


def test_dilute_and_elastic_limits():
    theta = 0.7
    mu0 = 5 * np.sqrt(np.pi) / 96 * RHO_P * D * np.sqrt(theta)
    k0 = 75 * np.sqrt(np.pi) / 384 * RHO_P * D * np.sqrt(theta)    # Chapman–Enskog, elastic dilute
    assert spheres.shear_viscosity(0.0, theta, **kw(1.0)) == pytest.approx(mu0, rel=1e-14)
    assert spheres.conductivity(0.0, theta, **kw(1.0)) == pytest.approx(k0, rel=1e-14)
    assert spheres.bulk_viscosity(0.0, theta, **kw(0.9)) == 0.0
    assert spheres.pressure(1e-9, theta, **kw(0.9, d=False)) / (RHO_P * 1e-9 * theta) == pytest.approx(1.0, rel=1e-8)
    # elastic Enskog, first Sonine: the linear terms are the classic 0.8 b rho and 1.2 b rho (b rho = 4 nu)
    nu = np.linspace(0.0, 0.6, 61)
    g = spheres.g0(nu)
    mu_e = mu0 * (1 / g + 16 / 5 * nu + 64 / 25 * (1 + 12 / np.pi) * nu ** 2 * g)
    k_e = k0 * (1 / g + 24 / 5 * nu + 16 / 25 * (9 + 32 / np.pi) * nu ** 2 * g)
    np.testing.assert_allclose(spheres.shear_viscosity(nu, theta, **kw(1.0)), mu_e, rtol=1e-12)
    np.testing.assert_allclose(spheres.conductivity(nu, theta, **kw(1.0)), k_e, rtol=1e-12)
    assert np.all(spheres.cooling_rate(nu, theta, d=D, restitution=1.0) == 0.0)


def test_cooling_is_luns_energy_loss_over_three_halves_theta():
    nu, theta, e = 0.3, 0.05, 0.9
    zeta = spheres.cooling_rate(nu, theta, d=D, restitution=e)
    gamma_lun = 12 * (1 - e ** 2) * RHO_P * nu ** 2 * spheres.g0(nu) * theta ** 1.5 / (D * np.sqrt(np.pi))
    assert 1.5 * RHO_P * nu * zeta * theta == pytest.approx(gamma_lun, rel=1e-14)
    c = get_closure("sphere", restitution=e, d=D)
    assert c.cooling(nu, theta) == pytest.approx(gamma_lun, rel=1e-14)
    # at equal nu, theta a sphere gas cools (8 g0_CS)/(4 g0_Henderson) as fast as a disk gas: twice, dilute
    ratio = zeta / kinetic.cooling_rate(nu, theta, d=D, restitution=e)
    assert ratio == pytest.approx(2 * spheres.g0(nu) / radial.g0(nu), rel=1e-13)
    assert spheres.cooling_rate(1e-9, theta, d=D, restitution=e) / kinetic.cooling_rate(
        1e-9, theta, d=D, restitution=e) == pytest.approx(2.0, rel=1e-8)


def test_friction_enters_only_the_cooling_through_the_effective_restitution():
    # Chialvo & Sundaresan (2013): e_eff = e - 3/2 mu exp(-3 mu); largest shift 1/(2e) at mu = 1/3
    assert spheres.effective_restitution(0.9, 0.0) == 0.9
    assert spheres.effective_restitution(0.9, 1.0 / 3.0) == pytest.approx(0.9 - 0.5 / np.e, rel=1e-15)
    mus = np.linspace(0.0, 2.0, 2001)
    shifts = [0.9 - spheres.effective_restitution(0.9, m) for m in mus]
    assert mus[int(np.argmax(shifts))] == pytest.approx(1.0 / 3.0, abs=1e-3)
    nu, theta, e, mu = np.array([1e-3, 0.2, 0.45, 0.6]), 0.05, 0.9, 0.2
    e_eff = 0.9 - 0.3 * np.exp(-0.6)
    smooth, rough = get_closure("sphere", restitution=e), get_closure("sphere", restitution=e, friction=mu)
    ratio = rough.kinetic.cooling_rate(nu, theta) / smooth.kinetic.cooling_rate(nu, theta)
    np.testing.assert_allclose(ratio, (1 - e_eff ** 2) / (1 - e ** 2), rtol=1e-14)
    for name in ("pressure", "shear_viscosity", "bulk_viscosity", "conductivity"):
        np.testing.assert_array_equal(getattr(rough.kinetic, name)(nu, theta), getattr(smooth.kinetic, name)(nu, theta))
    # an elastic rough gas still cools: the friction's loss does not vanish with 1 - e^2
    assert get_closure("sphere", restitution=1.0, friction=mu).kinetic.cooling_rate(0.2, theta) > 0
    with pytest.raises(ValueError, match="friction"):
        get_closure("sphere", friction=-0.1)
    with pytest.raises(ValueError, match="effective restitution"):
        get_closure("sphere", restitution=0.1, friction=0.3)


def test_closure_heat_capacity_gamma_and_sound_speed():
    c = get_closure("sphere", frictional="johnson_jackson")
    assert c.cv == 1.5 and get_closure("disk").cv == 1.0
    assert c.gamma_eff(0.0, 0.3) == pytest.approx(5.0 / 3.0, rel=1e-15)     # dilute monatomic gas
    assert c.sound_speed(0.0, 0.3) ** 2 == pytest.approx(5.0 / 3.0 * 0.3, rel=1e-14)
    assert c.kinetic.g0(0.3) == spheres.g0(0.3)
    with pytest.raises(ValueError, match="nu_freeze"):
        get_closure("sphere", nu_rcp=0.4)
