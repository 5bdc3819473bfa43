"""Upper bound on the maximum wave speed of the ideal-gas Riemann problem.

The reference is the exact maximum wave speed: the star pressure p* from
``star_pressure_exact`` and Toro's wave speeds (Toro 2009, Ch. 4):
a shock on side K (p* > p_K) moves at u_K -+ a_K sqrt((g+1)/(2g) p*/p_K + (g-1)/(2g)),
a rarefaction's head at u_K -+ a_K.  ``star_pressure_exact`` bisects linearly on
[0, max p] in log then linear steps; only shock speeds depend on
p*, and a shock needs p* > p_K >= 1e-6 here, 1e24 times that resolution.
"""
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from kinetic_flow.solver.riemann import lambda_max, pressure_function, star_pressure_exact

from .helpers import riemann_pairs

# Round-off of the bound: the two-rarefaction pressure is (num/den)^(2g/(g-1)), which
# amplifies a few ulps of num/den by 2g/(g-1) <= 2000 for g - 1 >= 1e-3; wave speeds go
# as sqrt(p).  1e-10 is far above that (~1e-13) and far below any real violation.
RTOL = 1e-10


def exact_max_speed(rhoL, uL, pL, rhoR, uR, pR, gamma):
    ps = star_pressure_exact(rhoL, uL, pL, rhoR, uR, pR, gamma)
    aL, aR = np.sqrt(gamma * pL / rhoL), np.sqrt(gamma * pR / rhoR)
    g1, g2 = (gamma + 1) / (2 * gamma), (gamma - 1) / (2 * gamma)
    with np.errstate(invalid="ignore"):
        sL = np.where(ps > pL, uL - aL * np.sqrt(g1 * ps / pL + g2), uL - aL)
        sR = np.where(ps > pR, uR + aR * np.sqrt(g1 * ps / pR + g2), uR + aR)
    return np.maximum(np.maximum(-sL, sR), 0.0)


def log_two_rarefaction_pressure(rhoL, uL, pL, rhoR, uR, pR, gamma):
    """log of the (unenlarged) two-rarefaction pressure, computed without overflow."""
    aL, aR = np.sqrt(gamma * pL / rhoL), np.sqrt(gamma * pR / rhoR)
    q = (gamma - 1) / (2 * gamma)
    num = aL + aR - 0.5 * (gamma - 1) * (uR - uL)
    if num <= 0:
        return -np.inf
    return (np.log(num) - np.log(aL * pL ** -q + aR * pR ** -q)) / q


def arrays(*values):
    return [np.atleast_1d(np.asarray(v, float)) for v in values]


decades = st.floats(-6.0, 6.0)  # log10 of densities and pressures: 12 decades
velocity = st.one_of(st.just(0.0), st.tuples(st.sampled_from([-1.0, 1.0]), st.floats(-3.0, 3.0))
                     .map(lambda t: t[0] * 10.0 ** t[1]))
gammas = st.floats(-3.0, np.log10(4.0)).map(lambda s: 1.0 + 10.0 ** s)  # g - 1 in [1e-3, 4]


@given(lrL=decades, uL=velocity, lpL=decades, lrR=decades, uR=velocity, lpR=decades, gamma=gammas)
def test_lambda_max_bounds_the_exact_maximum_wave_speed(lrL, uL, lpL, lrR, uR, lpR, gamma):
    state = (10.0 ** lrL, uL, 10.0 ** lpL, 10.0 ** lrR, uR, 10.0 ** lpR, gamma)
    # the two-rarefaction pressure overflows a double for hypersonic collisions of a nearly
    # isothermal gas: that region has its own test below, not this property
    assume(log_two_rarefaction_pressure(*state) < 700.0)
    lam = lambda_max(*arrays(*state))
    exact = exact_max_speed(*arrays(*state))
    assert np.all(np.isfinite(lam))
    assert lam[0] >= exact[0] * (1 - RTOL)


def _random_states(n, seed):
    rng = np.random.default_rng(seed)
    rL, rR, pL, pR = 10.0 ** rng.uniform(-6, 6, (4, n))
    uL, uR = rng.choice([-1.0, 1.0], (2, n)) * 10.0 ** rng.uniform(-3, 3, (2, n))
    gamma = rng.uniform(1.05, 5.0, n)
    return rL, uL, pL, rR, uR, pR, gamma


@pytest.fixture(scope="module")
def random_ratios():
    states = _random_states(4000, seed=7)
    return lambda_max(*states) / exact_max_speed(*states), states


def test_lambda_max_is_tight_on_random_states(random_ratios):
    ratio, _ = random_ratios
    assert np.all(ratio >= 1 - RTOL)
    # the bracket stops once λ(p_hi) <= 1.01 λ(p_lo) <= 1.01 λ(p*); two-rarefaction states
    # are exact.  Measured (seed 7): median 1.000, 90 % 1.002, 99 % 1.03, max 1.12 (states
    # where 4 bracketing sweeps do not reach the tolerance).
    assert np.median(ratio) < 1.01
    assert np.quantile(ratio, 0.9) < 1.01
    assert ratio.max() < 1.5


def test_one_shot_bound_is_an_upper_bound_above_the_tightened_one(random_ratios):
    """iterations=0 (numerics.wave_speed_sweeps = 0): the bracket's initial upper end, so
    never below the tightened bound (sweeps only lower p_hi and λ is increasing in p̂) and
    never below the exact speed."""
    ratio, states = random_ratios
    lam0 = lambda_max(*states, iterations=0)
    lam4 = lambda_max(*states)
    assert np.all(lam0 >= lam4)
    exact = lam4 / ratio
    assert np.all(lam0 >= exact * (1 - RTOL))
    # it is looser: measured (seed 7) 3.3 % of the states above 1.01 × exact after 4 sweeps, 36 %
    # with none (90 % quantile 2.3, max 6e4: p_max where p_tr < p*; 12 decades of ρ and p here)
    assert np.mean(lam0 > 1.01 * exact) > 2 * np.mean(lam4 > 1.01 * exact)


def test_lambda_max_is_mirror_symmetric(random_ratios):
    # (n; L, R) and (-n; R, L) are the same Riemann problem seen from the other side; the
    # implementation is symmetric operation by operation, so equality is bitwise
    _, (rL, uL, pL, rR, uR, pR, g) = random_ratios
    np.testing.assert_array_equal(lambda_max(rL, uL, pL, rR, uR, pR, g),
                                  lambda_max(rR, -uR, pR, rL, -uL, pL, g))


@pytest.mark.parametrize("state", [
    (1.0, -10.0, 1.0, 1.0, 10.0, 1.0, 1.4),        # strong double rarefaction: vacuum forms
    (1.0, -1.0, 1e-12, 1.0, 1.0, 1e-12, 5.0),      # cold gas pulled apart
    (1e-12, -3.0, 1e-14, 1.0, 3.0, 1e-12, 1.4),    # near-vacuum on one side
    (2.0, -4.0, 0.5, 0.1, 6.0, 0.05, 1.67),        # asymmetric
])
def test_vacuum_generating_states(state):
    rL, uL, pL, rR, uR, pR, g = state
    aL, aR = np.sqrt(g * pL / rL), np.sqrt(g * pR / rR)
    assert uR - uL > 2 * (aL + aR) / (g - 1)  # vacuum generation (Toro 2009, Ch. 4)
    lam = lambda_max(*arrays(*state))
    assert np.isfinite(lam).all()
    assert float(star_pressure_exact(*state)) == 0.0
    # with p* = 0 both waves are rarefactions and the fastest is a head: exact, no bound slack
    assert lam[0] == pytest.approx(max(-(uL - aL), uR + aR), rel=1e-14)


def test_shock_tube_value():
    # Sod (Toro 2009, Ch. 4, Test 1): p* = 0.30313; the right shock then moves at
    # u_R + a_R sqrt((g+1)/(2g) p*/p_R + (g-1)/(2g)) = 1.75216
    lam = lambda_max(*arrays(1.0, 0.0, 1.0, 0.125, 0.0, 0.1, 1.4))
    assert float(star_pressure_exact(1.0, 0.0, 1.0, 0.125, 0.0, 0.1, 1.4)) == pytest.approx(0.30313, abs=5e-6)
    # the bound is at most 1 % above the exact speed (the tightening tolerance)
    assert 1.75216 * (1 - 1e-5) <= lam[0] <= 1.75216 * 1.01


def test_lambda_max_accepts_scalars():
    assert lambda_max(1.0, 0.0, 1.0, 0.125, 0.0, 0.1, 1.4) == lambda_max(*arrays(1.0, 0.0, 1.0, 0.125, 0.0, 0.1, 1.4))[0]


def test_lambda_max_survives_overflow_of_the_two_rarefaction_pressure():
    state = (1.0, 10.0, 1e-6, 1.0, -10.0, 1e-6, 1.01)
    assert log_two_rarefaction_pressure(*state) > np.log(np.finfo(float).max)
    with np.errstate(over="ignore", invalid="ignore"):
        lam = lambda_max(*arrays(*state))
    assert np.isfinite(lam[0]) and lam[0] >= exact_max_speed(*arrays(*state))[0]


def _star_pressure_log_bisection(state, lo=1e-300, hi=1e300, steps=200):
    """p* by bisection in log p: 200 halvings of 600 decades resolve p* to 1e-58 relative."""
    for _ in range(steps):
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if pressure_function(mid, *state) < 0 else (lo, mid)
    return hi


def test_star_pressure_is_relatively_accurate_for_tiny_star_pressures():
    state = (1e-40, 0.0, 1e-40, 1.0, 0.0, 1.0, 1.4)
    ref = _star_pressure_log_bisection(state)
    assert ref == pytest.approx(4.4136e-39, rel=1e-4, abs=0)  # the reference itself
    assert float(star_pressure_exact(*state)) == pytest.approx(ref, rel=1e-6, abs=0)


def test_two_rarefaction_terms_without_a_power():
    """At p̃ = r^{1/q} (r the ratio of the module Notes), t_K = r p_K^{−q} = (p̃/p_K)^q: t_K > 1
    exactly where p̃ > p_K (to round-off), and f_L(p̃) + f_R(p̃) + Δu from ``_f_tr`` is the pressure
    function at p̃.  Tolerance: p̃ carries the 2γ/(γ − 1) ≤ 80 amplification of r's few ulps
    (γ ≥ 1.05), so f(p̃) agrees to 1e-12 of the sum of its terms' magnitudes."""
    from kinetic_flow.solver.riemann import _f_tr
    rL, uL, pL, rR, uR, pR, g = riemann_pairs(5, 20000)
    aL, aR = np.sqrt(g * pL / rL), np.sqrt(g * pR / rR)
    q = (g - 1) / (2 * g)
    num = np.maximum(aL + aR - 0.5 * (g - 1) * (uR - uL), 0.0)
    eL, eR = pL ** -q, pR ** -q
    r = num / (aL * eL + aR * eR)
    keep = r > 0
    p_tr = r ** (1 / q)
    tL, tR = r * eL, r * eR
    far = keep & (np.abs(p_tr / pL - 1) > 1e-9)
    np.testing.assert_array_equal(tL[far] > 1, p_tr[far] > pL[far])
    # both branches (a side in shock, a side in rarefaction) are exercised
    assert 0.2 < np.mean(tL[keep] > 1) < 0.8
    f = _f_tr(tL, p_tr, rL, pL, aL, g) + _f_tr(tR, p_tr, rR, pR, aR, g) + (uR - uL)
    ref = pressure_function(p_tr, rL, uL, pL, rR, uR, pR, g)
    scale = (np.abs(f - (uR - uL)) + np.abs(uR - uL))
    assert np.all(np.abs(f - ref)[keep] <= 1e-12 * scale[keep])
