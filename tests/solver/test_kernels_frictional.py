"""The compiled Johnson–Jackson p_f and ∂p_f/∂ν (kinetic_flow.solver.kernels_frictional) against
the closure's NumPy functions.

Bit for bit where NumPy's ``pow`` is the C library's (no AVX-512 SVML loops); else within
``helpers.MAXULP_SVML`` (its comment says why; measured on an AVX-512 host: 4 ulp).
"""
from functools import partial

import numpy as np
import pytest

from kinetic_flow.closures import frictional as fr
from kinetic_flow.closures import get_closure
from kinetic_flow.solver import kernels
from kinetic_flow.solver.kernels_frictional import FrictionalKernel, compiled_frictional
from kinetic_flow.solver.setup import thermo_for

from .helpers import MAXULP_SVML, RHO_P_DISKS, assert_bits_or_ulps

pytestmark = pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")

PARAMS = [{}, dict(r=2.5, s=3.0), dict(r=3.0, s=0.5, coeff=2.0), dict(nu_min=0.45, nu_max=0.7, delta=0.05, s=2.0)]


def _nu(p, seed):
    lo, hi = p.get("nu_min", 0.5), p.get("nu_max", 0.63)
    reg = hi - p.get("delta", 0.01)
    rng = np.random.default_rng(seed)
    edges = [lo, np.nextafter(lo, 1), reg, np.nextafter(reg, 0), np.nextafter(reg, 1), hi, hi + 0.1, 0.0,
             np.nan, np.inf]
    return np.r_[rng.uniform(lo - 0.1, hi + 0.05, 20000), edges]


@pytest.mark.parametrize("params", PARAMS, ids=str)
@pytest.mark.parametrize("which", ["pressure", "dp_dnu"])
def test_kernel_is_the_closure_function(params, which):
    f = get_closure("disk", frictional="johnson_jackson", frictional_params=params).frictional
    fn = getattr(f, which)
    k = compiled_frictional(fn)
    assert isinstance(k, FrictionalKernel)
    for seed in range(3):
        nu = _nu(params, seed)
        ref, got = fn(nu), k(nu)
        assert got.shape == ref.shape and got.dtype == ref.dtype
        with np.errstate(invalid="ignore"):
            assert np.array_equal(np.isfinite(got), np.isfinite(ref))
        assert_bits_or_ulps(got, ref, MAXULP_SVML)
        assert got[np.isnan(nu)] == 0.0 and np.all(got[nu <= params.get("nu_min", 0.5)] == 0.0)


def test_numpy_path_scalars_and_other_functions_are_left_alone():
    f = get_closure("disk", frictional="johnson_jackson").frictional
    k = compiled_frictional(f.pressure)
    nu = np.linspace(0.4, 0.7, 31)
    with kernels.use_numba(False):
        np.testing.assert_array_equal(k(nu), f.pressure(nu))
    assert k(0.6) == f.pressure(0.6) and np.ndim(k(0.6)) == 0          # 0-d: the closure's function
    np.testing.assert_array_equal(k(nu.reshape(1, -1)), f.pressure(nu.reshape(1, -1)))
    own = partial(fr.johnson_jackson_pressure, 0.6)                      # positional argument
    other = partial(fr.schaeffer_viscosity, friction_angle=30.0)
    extra = partial(fr.johnson_jackson_pressure, coeff=0.1, unknown=1)
    for fn in (own, other, extra, fr.johnson_jackson_pressure, lambda nu: nu):
        assert compiled_frictional(fn) is fn


def test_thermo_uses_the_kernels_and_keeps_its_bits():
    th = thermo_for(get_closure("sphere", frictional="johnson_jackson"), RHO_P_DISKS)
    assert isinstance(th.pf, FrictionalKernel) and isinstance(th.dpf_dnu, FrictionalKernel)
    nu = np.linspace(0.3, 0.66, 2001)
    theta = np.full(nu.size, 1e-3)
    with kernels.use_numba(False):
        ref = th.pressure_waves(nu, theta)
    got = th.pressure_waves(nu, theta)
    for a, b in zip(got, ref):
        assert_bits_or_ulps(a, b, MAXULP_SVML)
