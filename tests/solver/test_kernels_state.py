"""The compiled node-wise EOS kernels (kinetic_flow.solver.kernels_state) against NumPy, bit for bit."""
import math

import numpy as np
import pytest

from kinetic_flow.closures import get_closure
from kinetic_flow.solver import kernels, kernels_state
from kinetic_flow.solver.setup import thermo_for

from .helpers import RHO_P_DISKS, ideal_thermo, random_states

pytestmark = pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")


def _thermos(disk_thermo):
    spheres = thermo_for(get_closure("sphere", frictional="johnson_jackson"), RHO_P_DISKS)
    return {"disk+JJ": disk_thermo, "sphere+JJ": spheres, "ideal gas": ideal_thermo(1.4)}


def _states(th, seed):
    """Random states across the frictional onset (ψ > 0 there), a few outside the domain
    (θ ≤ 0: E below the kinetic + ψ energy) and a non-finite one."""
    top = th.nu_max if math.isfinite(th.nu_max) else 0.9
    U, _ = random_states(th, 3000, seed, nu_range=(1e-4, 0.999 * top), log_theta=(-7.0, 1.0))
    U[:20, 3] *= 0.5
    U[20, 1] = np.inf
    return U


@pytest.mark.parametrize("name", ["disk+JJ", "sphere+JJ", "ideal gas"])
def test_state_compiled_is_numpy_bitwise(disk_thermo, name, monkeypatch):
    th = _thermos(disk_thermo)[name]
    calls = []
    real = kernels_state.state
    monkeypatch.setattr(kernels_state, "state", lambda *a: calls.append(1) or real(*a))
    for seed in range(3):
        U = _states(th, seed)
        with kernels.use_numba(False):
            ref = th.state(U)
        with kernels.use_numba(True):
            got = th.state(U)
            from_view = th.state(np.asfortranarray(U))   # any memory layout
        for a, b, c in zip(got, ref, from_view):
            np.testing.assert_array_equal(a.view(np.int64), b.view(np.int64))
            np.testing.assert_array_equal(c.view(np.int64), b.view(np.int64))
    assert len(calls) == 6   # the compiled path ran (not the NumPy fallback)
    nu = ref[0]
    if th._psi_table:   # states above the onset were part of the check, and θ ≤ 0 ones
        assert np.sum(nu > th.nu_onset) > 100
    assert np.sum(ref[2] <= 0) >= 10


def _pf_reference(lim_thermo, nu_pf, V, P, oi, ks, st):
    """The NumPy selection the compiled one replaced (0.7.3's CompiledLimiter._pf_over_rho)."""
    out = np.zeros(ks.size)
    tl, tr = st[0], st[1]
    act = np.flatnonzero(tr - tl > 1e-3 * tr)
    ka = ks[act]
    rho = V[oi[ka], 0] + tr[act] * P[ka, 0]
    nu = rho / lim_thermo.rho_p
    hot = np.flatnonzero(nu > nu_pf)
    if hot.size:
        out[act[hot]] = lim_thermo.pf(nu[hot]) / rho[hot]
    return out


def test_hot_pairs_select_as_numpy(disk_thermo):
    th = disk_thermo
    rng = np.random.default_rng(7)
    n, npair = 400, 2400
    V = np.column_stack([th.rho_p * rng.uniform(0.3, 0.62, n), rng.normal(size=(n, 3))])
    P = rng.normal(scale=0.05 * th.rho_p, size=(npair, 4))
    oi = rng.integers(0, n, npair)
    ks = np.sort(rng.choice(npair, 900, replace=False))
    st = np.empty((5, ks.size))
    st[1] = rng.uniform(0.0, 1.0, ks.size)
    st[0] = st[1] * rng.choice([0.0, 0.5, 0.9995, 1.0], ks.size)   # open and closed brackets
    idx, rho, nu = kernels_state.hot_pairs(V, P, oi, ks, st, th.rho_p, th.nu_onset)
    ref = _pf_reference(th, th.nu_onset, V, P, oi, ks, st)
    out = np.zeros(ks.size)
    out[idx] = th.pf(nu) / rho
    np.testing.assert_array_equal(out, ref)
    assert 50 < idx.size < ks.size and np.count_nonzero(ref) == np.count_nonzero(out)
