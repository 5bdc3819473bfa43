"""Tests of the disk contact value g0(nu) and its derivative."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from kinetic_flow.closures import radial
from kinetic_flow.closures.radial import continuation_coefficients, dg0_dnu, g0

PROFILE = settings.get_profile("closures")
NU_C, NU_F = radial.NU_RCP_DISKS, radial.NU_FREEZE_DISKS


def central(f, x, h):
    return (f(x + h) - f(x - h)) / (2.0 * h)


def test_henderson_matches_its_equation_of_state():
    nu = np.linspace(0.0, 0.9, 91)
    z_eos = (1.0 + nu**2 / 8.0) / (1.0 - nu) ** 2          # Henderson (1975), Eq. (5)
    np.testing.assert_allclose(1.0 + 2.0 * nu * radial.henderson_g0(nu), z_eos, rtol=1e-14)


def test_dilute_limit_and_positivity_below_rcp():
    nu = np.linspace(0.0, NU_C - 1e-6, 5001)
    g = g0(nu)
    assert g[0] == 1.0
    assert np.all(np.isfinite(g)) and np.all(g >= 1.0)
    assert np.all(np.diff(g) > 0.0) and np.all(dg0_dnu(nu) > 0.0)


def test_diverges_at_rcp():
    a, b = continuation_coefficients()
    for eps in (1e-3, 1e-6, 1e-9):
        assert g0(NU_C - eps) == pytest.approx(a / eps + b, rel=1e-6)
    assert g0(NU_C - 1e-9) > 1e8
    assert np.all(np.isinf(g0(np.array([NU_C, 0.9, 1.0, 2.0]))))
    assert np.all(np.isinf(dg0_dnu(np.array([NU_C, 0.95]))))


@given(nu_c=st.floats(0.72, 0.95), frac=st.floats(0.1, 0.95))
@PROFILE
def test_c1_at_continuation_point(nu_c, frac):
    nu_f = frac * nu_c
    a, b = continuation_coefficients(nu_c, nu_f)
    # left limits (Henderson) equal the continuation's formulas at nu_f: value and slope
    assert radial.henderson_g0(nu_f) == pytest.approx(a / (nu_c - nu_f) + b, rel=1e-12)
    assert radial.henderson_dg0(nu_f) == pytest.approx(a / (nu_c - nu_f) ** 2, rel=1e-12)
    kw = dict(nu_rcp=nu_c, nu_freeze=nu_f)
    h = 1e-9
    # continuity of g0 and of its derivative across nu_f (jumps would be O(1))
    assert abs(g0(nu_f + h, **kw) - g0(nu_f - h, **kw)) < 1e-6 * g0(nu_f, **kw)
    assert dg0_dnu(nu_f + h, **kw) == pytest.approx(dg0_dnu(nu_f - h, **kw), rel=1e-5)


@given(nu_c=st.floats(0.72, 0.95), frac_f=st.floats(0.3, 0.9), frac=st.floats(0.0, 1.0))
@PROFILE
def test_derivative_matches_central_difference(nu_c, frac_f, frac):
    nu_f = frac_f * nu_c
    nu = 1e-3 + frac * (nu_c - 0.02 - 1e-3)     # stay 0.02 below the pole
    kw = dict(nu_rcp=nu_c, nu_freeze=nu_f)
    h = 1e-7
    fd = central(lambda x: g0(x, **kw), nu, h)
    # Error budget (relative): truncation h^2 g'''/(6 g') <= (h/(nu_c - nu))^2 ~ 1e-10;
    # a straddled kink in g'' at nu_f contributes <= h |jump g''|/(2 g') ~ 1e-6;
    # rounding ~ 1e-16 g/(h g') ~ 1e-9. Hence rtol 1e-5.
    assert dg0_dnu(nu, **kw) == pytest.approx(fd, rel=1e-5)


def test_vectorised_shapes_and_scalars():
    nu = np.random.default_rng(0).uniform(0.0, 0.8, size=(3, 4))
    assert g0(nu).shape == (3, 4) and dg0_dnu(nu).shape == (3, 4)
    assert np.ndim(g0(0.3)) == 0


@pytest.mark.parametrize("nu_c, nu_f", [(0.8, 0.8), (0.8, 0.9), (0.8, 0.0), (1.2, 1.0)])
def test_rejects_bad_parameters(nu_c, nu_f):
    with pytest.raises(ValueError):
        g0(0.1, nu_rcp=nu_c, nu_freeze=nu_f)


@pytest.mark.parametrize("derivative", [False, True])
@pytest.mark.parametrize("module", ["disks", "spheres"])
def test_continuation_on_the_dense_subset_is_the_whole_array_formula(module, derivative):
    """``continued`` evaluates the continuation only above ν_f (and at NaN); that must give the
    bits of the formula evaluated on the whole array, in every branch (below ν_f, between ν_f
    and ν_rcp, at and above ν_rcp, NaN and ±inf)."""
    from kinetic_flow.closures import spheres
    if module == "disks":
        base, dbase, nu_c, nu_f = radial.henderson_g0, radial.henderson_dg0, NU_C, NU_F
    else:
        base, dbase, nu_c, nu_f = spheres._cs, spheres._dcs, spheres.NU_RCP_SPHERES, spheres.NU_FREEZE_SPHERES
    rng = np.random.default_rng(3)
    nu = np.r_[rng.uniform(-0.1, 1.2, 4000), [nu_f, np.nextafter(nu_f, 1), nu_c, np.nextafter(nu_c, 0),
                                              np.nan, np.inf, -np.inf, 0.0]]
    a, b = radial._coefficients(base, dbase, nu_c, nu_f)
    with np.errstate(all="ignore"):
        whole = radial._branches(nu, (dbase if derivative else base)(np.minimum(nu, nu_f)), a, b, nu_c, nu_f,
                                 derivative)
        got = radial.continued(nu, base, dbase, nu_c, nu_f, derivative=derivative)
        only_dilute = radial.continued(np.linspace(0.0, 0.5 * nu_f, 7), base, dbase, nu_c, nu_f,
                                       derivative=derivative)
    np.testing.assert_array_equal(got.view(np.int64), whole.view(np.int64))
    assert np.sum((nu > nu_f) & (nu < nu_c)) > 200 and np.isinf(got[nu >= nu_c]).all()
    np.testing.assert_array_equal(only_dilute, (dbase if derivative else base)(np.linspace(0.0, 0.5 * nu_f, 7)))
