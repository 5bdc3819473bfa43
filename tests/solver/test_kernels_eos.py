"""The compiled pressure / γ_Z / sound speed (kinetic_flow.solver.kernels_eos) against NumPy, bit for bit
where NumPy's powers are libm's (:func:`.helpers.numpy_math_is_libm`)."""
from dataclasses import replace
from functools import partial

import numpy as np
import pytest

from kinetic_flow.closures import get_closure
from kinetic_flow.closures import kinetic as disk_closure_module
from kinetic_flow.solver import kernels, kernels_eos
from kinetic_flow.solver.setup import thermo_for

from .helpers import MAXULP_SVML, RHO_P_DISKS, assert_bits_or_ulps, ideal_thermo

# Where NumPy's ``**`` is SVML's, p_f differs by MAXULP_SVML at most; p, γ_Z and c add the same
# roundings to both paths (measured: at most 3 ulp).

pytestmark = pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")

CASES = {   # closure, its parameters; the top of the ν range (beyond ν_max: p = inf there)
    "disk": (dict(), 0.85),   # through the continuation above ν_f = 0.69 to past ν_c = 0.82
    "disk+JJ": (dict(frictional="johnson_jackson"), 0.64),
    "disk e=0.6, nu_rcp=0.8": (dict(restitution=0.6, nu_rcp=0.8, nu_freeze=0.6), 0.83),
    "sphere": (dict(), 0.66),   # ν_f = 0.49, ν_c = 0.64
    "sphere+JJ": (dict(frictional="johnson_jackson"), 0.64),
    "ideal_gas": (dict(gamma=1.4), 0.9),
    "ideal_gas gamma=2": (dict(), 0.9),
}


def _thermo(name):
    params, _ = CASES[name]
    rho_p = 1.0 if name.startswith("ideal") else RHO_P_DISKS
    return thermo_for(get_closure(name.split("+")[0].split()[0], **params), rho_p)


def _nodes(th, top, seed, n=4000):
    """ν across every branch of g0 (and at its breakpoints), θ over eight decades."""
    rng = np.random.default_rng(seed)
    nu = rng.uniform(1e-4, top, n)
    args = kernels_eos.eos_args(th)
    if np.isfinite(args[3]):
        nu[:3] = args[3:5] + (0.5,)      # exactly ν_c and ν_f, and 0.5 (the JJ onset)
    theta = 10.0 ** rng.uniform(-7.0, 1.0, n)
    return nu, theta


def _numpy(th, nu, theta):
    with kernels.use_numba(False), np.errstate(all="ignore"):
        return th.pressure_waves(nu, theta)


@pytest.mark.parametrize("name", list(CASES))
def test_pressure_waves_compiled_is_numpy_bitwise(name, monkeypatch):
    th = _thermo(name)
    calls = []
    real = kernels_eos.pressure_waves
    monkeypatch.setattr(kernels_eos, "pressure_waves", lambda *a: calls.append(1) or real(*a))
    for seed in range(3):
        nu, theta = _nodes(th, CASES[name][1], seed)
        ref = _numpy(th, nu, theta)
        with kernels.use_numba(True):
            got = th.pressure_waves(nu, theta) + (th.pressure(nu, theta),)
        with kernels.use_numba(False):
            ref = ref + (th.pressure(nu, theta),)
        for a, b in zip(got, ref):
            assert_bits_or_ulps(a, b, MAXULP_SVML)
    assert len(calls) == 3   # the compiled path ran
    args = kernels_eos.eos_args(th)
    top = CASES[name][1]
    if top > args[4]:   # the continuation of g0 was part of the check, and ν ≥ ν_c (g0 = inf)
        assert np.sum(nu > args[4]) > 100
    if top > args[3]:
        assert np.sum(nu >= args[3]) > 10
    if th._psi_table:
        assert np.sum(nu > th.nu_onset) > 100   # and ψ, p_f > 0


def test_numpy_form_is_the_separate_methods(disk_thermo):
    """The NumPy form of pressure_waves is what _wave_inputs computed before it (the reference)."""
    th = thermo_for(get_closure("disk", frictional="johnson_jackson"), RHO_P_DISKS)
    nu, theta = _nodes(th, 0.62, 5)
    p, gam, c = _numpy(th, nu, theta)
    with kernels.use_numba(False):   # NumPy against NumPy (the compiled p_f is tested above)
        np.testing.assert_array_equal(p, th.pressure(nu, theta))
        np.testing.assert_array_equal(gam, th.gamma_eff(nu, theta, p))
        np.testing.assert_array_equal(c, np.sqrt(th.sound_speed2(nu, theta, p - th.pf(nu))))


def test_waves_are_the_sound_speed_of_the_eos():
    """Physics, not bits: c² = ∂p/∂ρ|_s by finite differences along an isentrope
    (dε = p/ρ² dρ) for the disk + JJ gas, in the dilute gas and in the pile."""
    th = _thermo("disk+JJ")
    nu = np.array([0.03, 0.3, 0.55, 0.6])
    theta = np.array([1e-2, 1e-3, 1e-4, 1e-5])
    with kernels.use_numba(True):
        p, gam, c = th.pressure_waves(nu, theta)
    rho = th.rho_p * nu
    eps = th.internal_energy(nu, theta)
    h = 1e-6 * rho

    def p_of(r):   # p at ρ ± h on the isentrope through (ρ, ε), to first order in h
        e = eps + p / rho ** 2 * (r - rho)
        n = r / th.rho_p
        return th.pressure(n, th.theta_from_energy(n, e))
    c2_fd = (p_of(rho + h) - p_of(rho - h)) / (2 * h)
    np.testing.assert_allclose(c ** 2, c2_fd, rtol=1e-5)
    np.testing.assert_allclose(gam, 1.0 + p / (rho * eps), rtol=1e-15)


def test_unknown_closures_keep_numpy():
    haff = thermo_for(get_closure("haff"), RHO_P_DISKS)
    assert kernels_eos.eos_args(haff) is None and haff._eos_kernel is None
    assert ideal_thermo(1.4)._eos_kernel is not None
    th = _thermo("disk")
    # a kinetic pressure that is not the registry's partial: not recognised
    mine = replace(th, pk=lambda nu, theta: th.pk(nu, theta))
    assert kernels_eos.eos_args(mine) is None
    # mismatched keywords between p and its derivatives: not recognised
    odd = replace(th, dpk_dnu=partial(disk_closure_module.dp_dnu, **{**th.pk.keywords, "restitution": 0.5}))
    assert kernels_eos.eos_args(odd) is None
    nu, theta = _nodes(th, 0.8, 1, n=200)
    with kernels.use_numba(True):
        got = mine.pressure_waves(nu, theta)
    for a, b in zip(got, _numpy(th, nu, theta)):
        np.testing.assert_array_equal(a, b)


def test_primitive_waves_is_primitive_checked_and_wave_inputs():
    """Hyperbolic.primitive_waves returns what primitive_checked and _wave_inputs return."""
    from kinetic_flow.solver.hyperbolic import Hyperbolic, OutsideDomain
    from kinetic_flow.solver.operators import build_operators
    from kinetic_flow.verification.problems import box_mesh

    th = _thermo("sphere+JJ")
    ops = build_operators(box_mesh(12, 0.3))
    rng = np.random.default_rng(3)
    nu = rng.uniform(0.01, 0.6, ops.n_nodes)
    U = th.conserved(nu, rng.normal(size=(ops.n_nodes, 2)), 10.0 ** rng.uniform(-5, -1, ops.n_nodes))
    hyp = Hyperbolic(ops, th, order=1)
    with kernels.use_numba(True):
        prim, waves = hyp.primitive_waves(U)
    ref = hyp.primitive_checked(U)
    for a, b in zip(prim + waves, ref + hyp._wave_inputs(ref)):
        np.testing.assert_array_equal(a, b)
    U[7, 0] = th.rho_p * 0.58   # node 7 in the pile (ψ > 0) with E its kinetic energy: θ < 0
    U[7, 3] = 0.5 * (U[7, 1] ** 2 + U[7, 2] ** 2) / U[7, 0]
    for flag in (True, False):
        with kernels.use_numba(flag), pytest.raises(OutsideDomain, match="node 7"):
            hyp.primitive_waves(U)
