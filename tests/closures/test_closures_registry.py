"""Tests of the closure registries and the Closure bundle."""
import dataclasses
import pickle

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from kinetic_flow import closures
from kinetic_flow.closures import get_closure, kinetic, registry

PROFILE = settings.get_profile("closures")


def test_registered_names():
    names = closures.available_closures()
    assert {"disk", "sphere", "haff", "ideal_gas"} <= set(names["closures"])
    assert "johnson_jackson" in names["frictional"] and "coulomb" in names["plates"]


def test_unknown_names_and_parameters_raise():
    with pytest.raises(KeyError):
        get_closure("no_such_closure")
    with pytest.raises(TypeError):
        get_closure("disk", no_such_param=1.0)
    with pytest.raises(TypeError):
        get_closure("disk", frictional="johnson_jackson", frictional_params={"bogus": 1})
    with pytest.raises(ValueError):
        get_closure("disk", restitution=1.5)


def test_closure_is_frozen_bound_and_picklable():
    c = get_closure("disk", restitution=0.8, d=2e-3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.name = "other"
    assert c.params["restitution"] == 0.8 and c.params["rho_p"] == 2500.0
    with pytest.raises(TypeError):
        c.params["d"] = 1.0
    nu, th = 0.4, 0.02
    assert c.pressure(nu, th) == kinetic.pressure(nu, th, rho_p=2500.0, restitution=0.8)
    assert c.cooling_rate(nu, th) == kinetic.cooling_rate(nu, th, d=2e-3, restitution=0.8)
    c2 = pickle.loads(pickle.dumps(c))
    assert c2.conductivity(nu, th) == c.conductivity(nu, th)


@given(e=st.floats(0.0, 1.0), theta=st.floats(1e-8, 10.0))
@PROFILE
def test_dilute_gamma_eff(e, theta):
    c = get_closure("disk", restitution=e)
    assert c.gamma_eff(0.0, theta) == 2.0
    assert c.gamma_eff(1e-9, theta) == pytest.approx(2.0, rel=1e-8)
    assert c.gamma_eff(0.0, 0.0) == 2.0                     # no 0/0 in a vacuum


@pytest.mark.parametrize("gamma", [1.4, 5 / 3, 2.0, 3.0])
def test_ideal_gas_gamma_eff_and_sound_speed(gamma):
    c = get_closure("ideal_gas", gamma=gamma)
    nu, th = np.array([0.0, 0.1, 0.5]), np.array([1.0, 0.3, 2.0])
    np.testing.assert_allclose(c.gamma_eff(nu, th), gamma)
    rho = 2500.0 * nu
    with np.errstate(invalid="ignore", divide="ignore"):
        c_ref = np.sqrt(np.where(rho > 0, gamma * c.pressure(nu, th) / rho, gamma * (gamma - 1) * th))
    np.testing.assert_allclose(c.sound_speed(nu, th), c_ref, rtol=1e-14)
    assert np.all(c.cooling_rate(nu, th) == 0.0)


@pytest.mark.parametrize("name, kw", [("disk", {}), ("sphere", {}), ("haff", {}), ("ideal_gas", {"gamma": 1.4})])
@pytest.mark.parametrize("fric", [None, "johnson_jackson"])
def test_sound_speed_is_isentropic_derivative(name, kw, fric):
    c = get_closure(name, frictional=fric, **kw)
    rho_p = c.params["rho_p"]
    for nu, th in [(0.1, 0.5), (0.45, 0.01), (0.55, 0.02), (0.6, 1e-3)]:
        rho = rho_p * nu
        p_of = lambda r, e: c.pressure(r / rho_p, e)  # noqa: E731
        h = 1e-6 * rho
        # at fixed entropy c_v d(theta) = (p_k/rho^2) drho: the work against the (barotropic)
        # frictional pressure goes into its potential, not into theta
        p_k = c.kinetic.pressure(nu, th)
        dth = p_k / (c.cv * rho**2)
        c2_fd = (p_of(rho + h, th + dth * h) - p_of(rho - h, th - dth * h)) / (2 * h)
        # O(h^2) truncation along the chord of the isentrope, h/rho = 1e-6 -> rtol 1e-6
        assert c.sound_speed(nu, th) ** 2 == pytest.approx(c2_fd, rel=1e-6)


def test_frictional_and_plate_parts_combine_with_any_kinetic_closure():
    nu = np.array([0.2, 0.5, 0.55, 0.6])
    th = np.array([0.1, 0.01, 1e-3, 0.0])
    for name in ("disk", "sphere", "haff", "ideal_gas"):
        base = get_closure(name)
        c = get_closure(name, frictional="johnson_jackson", frictional_params={"nu_min": 0.5},
                        plates="coulomb", plates_params={"mu_w": 0.3, "e_w": 0.8})
        pf = closures.frictional.johnson_jackson_pressure(nu, nu_min=0.5)
        np.testing.assert_allclose(c.pressure(nu, th), base.pressure(nu, th) + pf, rtol=1e-14)
        np.testing.assert_allclose(c.frictional_pressure(nu), pf)
        np.testing.assert_allclose(
            c.dp_dnu(nu, th),
            base.dp_dnu(nu, th) + closures.frictional.johnson_jackson_dp_dnu(nu, nu_min=0.5))
        zw = closures.plates.wall_cooling_rate(nu, th, e_w=0.8)
        np.testing.assert_allclose(c.cooling_rate(nu, th), base.cooling_rate(nu, th) + zw)
        np.testing.assert_allclose(c.cooling(nu, th), c.cv * 2500.0 * nu * c.cooling_rate(nu, th) * th)
        # frictional viscosity only when a strain-rate invariant is supplied
        np.testing.assert_allclose(c.shear_viscosity(nu, th), base.shear_viscosity(nu, th))
        mu = c.shear_viscosity(nu, th, strain_invariant=np.ones(4))
        assert np.all(mu[pf > 0] > base.shear_viscosity(nu, th)[pf > 0])
        assert mu[0] == base.shear_viscosity(nu[0], th[0])
        # plate friction uses the total p/rho
        rate = c.plate_friction_rate(nu, th, 1.0)
        p_over_rho = c.pressure(nu, th) / (2500.0 * nu)
        np.testing.assert_allclose(rate, closures.plates.friction_rate(p_over_rho, 1.0), rtol=1e-13)
        assert np.all(base.plate_friction_rate(nu, th, 1.0) == 0.0)


def test_gamma_eff_with_frictional_pressure_in_a_cold_pile():
    c = get_closure("disk", frictional="johnson_jackson")
    assert np.isinf(c.gamma_eff(0.6, 0.0))
    assert c.gamma_eff(0.4, 0.0) == 1.0 + kinetic.compressibility(0.4, restitution=0.9)
    assert np.isfinite(c.sound_speed(0.6, 0.0)) and c.sound_speed(0.6, 0.0) > 0


def test_register_closure_decorator():
    name = "test_only_scaled_disk"

    @closures.register_closure(name)
    def _factory(*, rho_p=1000.0, restitution=1.0):
        parts = registry._disk(rho_p=rho_p, restitution=restitution)
        return parts

    try:
        c = get_closure(name)
        assert c.params == {"rho_p": 1000.0, "restitution": 1.0}
        assert c.gamma_eff(0.0, 1.0) == 2.0
        with pytest.raises(ValueError):
            closures.register_closure(name)(_factory)
    finally:
        del registry._KINETIC[name]


def test_closure_parameters_are_the_factory_keywords():
    """The rule that passes grains.friction (scene check and solver.setup): only a closure that takes it."""
    from kinetic_flow.closures import available_closures, closure_parameters
    takes = {name: "friction" in closure_parameters(name) for name in available_closures()["closures"]}
    assert takes == {"disk": False, "haff": False, "ideal_gas": False, "sphere": True}
    assert {"rho_p", "gamma"} <= closure_parameters("ideal_gas")
    with pytest.raises(KeyError, match="unknown closure 'rod'"):
        closure_parameters("rod")
