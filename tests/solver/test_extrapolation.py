"""Reduced-rank extrapolation of pseudo-time iterates (solver.extrapolation)."""
import numpy as np
import pytest

from kinetic_flow.solver.extrapolation import ACCELERATIONS, RRE, rre_combination
from kinetic_flow.solver.hyperbolic import OutsideDomain


def _linear_iterates(n_samples, eigenvalues, seed=0):
    """x_{j+1} = A x_j + b on (N, 2) states, A diagonal with the given distinct eigenvalues."""
    rng = np.random.default_rng(seed)
    N = 40
    lam = rng.choice(eigenvalues, size=(N, 2))
    lam[: len(eigenvalues), 0] = eigenvalues          # every eigenvalue present
    fixed = rng.uniform(1.0, 2.0, size=(N, 2))
    x = fixed + rng.normal(size=(N, 2))
    X = [x]
    for _ in range(n_samples - 1):
        x = fixed + lam * (x - fixed)
        X.append(x)
    return np.array(X), fixed


def test_rre_gives_the_fixed_point_of_a_linear_map_with_as_many_modes_as_differences():
    """k = 4 distinct eigenvalues, k + 2 = 6 samples (k + 1 differences): the degree-k minimal
    polynomial is found and the combination is the fixed point to round-off (Sidi 2017, Ch. 1),
    while the last iterate is still 0.97^5 ≈ 0.86 of the initial error away."""
    eig = np.array([0.97, 0.8, 0.5, -0.3])
    X, fixed = _linear_iterates(6, eig)
    g = rre_combination(X, np.ones(40), np.ones(2))
    assert g.sum() == pytest.approx(1.0, abs=1e-12)
    s = np.tensordot(g, X[1:], axes=1)
    assert np.abs(s - fixed).max() < 1e-8 * np.abs(X[0] - fixed).max()
    assert np.abs(X[-1] - fixed).max() > 0.1 * np.abs(X[0] - fixed).max()


def test_rre_with_fewer_differences_than_modes_minimises_the_combined_difference():
    """6 modes, 4 differences: not exact, but the combined difference is the least-squares
    minimum, so at most the last difference (γ = (0, …, 0, 1) is feasible); measured 0.63 of
    it, and the error 0.88 of the last iterate's (seed 0)."""
    eig = np.array([0.97, 0.9, 0.8, 0.5, 0.2, -0.3])
    X, fixed = _linear_iterates(5, eig)
    g = rre_combination(X, np.ones(40), np.ones(2))
    D = np.diff(X, axis=0).reshape(4, -1)
    assert np.linalg.norm(g @ D) < 0.7 * np.linalg.norm(D[-1])
    s = np.tensordot(g, X[1:], axes=1)
    assert np.linalg.norm(s - fixed) < 0.95 * np.linalg.norm(X[-1] - fixed)


def test_rre_rejects_too_few_samples():
    with pytest.raises(ValueError, match="at least 3 samples"):
        rre_combination(np.zeros((2, 4, 4)), np.ones(4), np.ones(4))


class _Sim:
    """The part of a Simulation that RRE.observe touches."""

    def __init__(self, U, admissible=True):
        self.U, self.steps, self.t, self.parabolic = U, 0, 0.0, None
        outer = self

        class _B:
            def apply(self, U, t):
                pass

        class _H:
            def primitive_checked(self, U):
                if not outer.admissible:
                    raise OutsideDomain("test: not admissible")

        self.boundaries, self.hyperbolic, self.admissible = _B(), _H(), admissible


def _drive(sim, acc, X, residuals=None, tol=1e-3):
    """Feed the iterates X as the states after steps every, 2 every, ..., calling ``observe`` at
    each with the given residuals (default: 1, 0.9, 0.81, ..., above ``tol``); return the
    (step, outcome) pairs that were not None."""
    out = []
    for j, x in enumerate(X):
        sim.steps += acc.every
        sim.U = x.copy()
        r = 0.9 ** j if residuals is None else residuals[j]
        res = acc.observe(sim, np.ones(len(x)), r, tol)
        if res is not None:
            out.append((sim.steps, res))
    return out


def test_rre_samples_every_so_many_steps_and_jumps_on_a_full_buffer():
    eig = np.array([0.97, 0.8, 0.5])
    X, fixed = _linear_iterates(5, eig)
    acc = RRE(every=20, depth=3)
    sim = _Sim(X[0].copy())
    assert _drive(sim, acc, X) == [(100, "jump")]        # samples at steps 20, 40, ..., 100
    assert acc.jumps == 1 and acc.rejected == 0 and acc.samples == []
    assert np.abs(sim.U - fixed).max() < 1e-8 * np.abs(X[0] - fixed).max()
    np.testing.assert_array_equal(acc.pending[0], X[-1])  # to be judged at the next sample


def test_a_jump_is_undone_when_the_next_residual_is_larger_and_rre_pauses():
    X, _ = _linear_iterates(7, np.array([0.97, 0.8, 0.5]))
    acc = RRE(every=20, depth=3, pause_cycles=2)
    sim = _Sim(X[0].copy())
    r = [1.0, 0.9, 0.8, 0.7, 0.6, 0.65]     # larger after the jump at the 5th sample
    assert _drive(sim, acc, X[:6], r) == [(100, "jump"), (120, "revert")]
    np.testing.assert_array_equal(sim.U, X[4])  # the state before the jump
    assert acc.reverted == 1 and acc.paused == 2 * 5
    assert _drive(sim, acc, X[:5] , 0.5 * 0.9 ** np.arange(5)) == [] and acc.samples == []
    assert acc.paused == 5
    assert _drive(sim, acc, X[:5], 0.5 * 0.9 ** np.arange(5)) == []   # paused to 0
    assert acc.paused == 0
    start = sim.steps
    assert _drive(sim, acc, X[:5], 0.5 * 0.9 ** np.arange(5)) == [(start + 100, "jump")]


def test_a_jump_is_kept_when_the_next_residual_is_not_larger():
    X, fixed = _linear_iterates(6, np.array([0.97, 0.8, 0.5]))
    acc = RRE(every=20, depth=3)
    sim = _Sim(X[0].copy())
    _drive(sim, acc, X[:5])
    jumped = sim.U.copy()
    assert acc.observe(sim, np.ones(40), 0.5, 1e-3) is None and acc.pending is None
    assert acc.reverted == 0 and acc.paused == 0
    np.testing.assert_array_equal(sim.U, jumped)


def test_rre_does_nothing_once_steady_and_drops_its_buffer():
    X, _ = _linear_iterates(5, np.array([0.97, 0.8, 0.5, -0.3]))
    acc = RRE(every=20, depth=3)
    sim = _Sim(X[0].copy())
    _drive(sim, acc, X[:3])
    assert len(acc.samples) == 3
    assert _drive(sim, acc, X[3:], [1e-4, 1e-4]) == [] and acc.samples == []
    np.testing.assert_array_equal(sim.U, X[-1])


def test_an_extrapolation_outside_the_domain_is_not_used():
    X, _ = _linear_iterates(5, np.array([0.97, 0.8, 0.5, -0.3]))
    acc = RRE(every=20, depth=3)
    sim = _Sim(X[0].copy(), admissible=False)
    assert _drive(sim, acc, X) == []
    assert acc.jumps == 0 and acc.rejected == 1
    np.testing.assert_array_equal(sim.U, X[-1])     # the run goes on from its last iterate


def test_checkpoint_state_round_trips():
    X, _ = _linear_iterates(5, np.array([0.9, 0.5]))
    acc = RRE(every=20, depth=3)
    _drive(_Sim(X[0].copy()), acc, X)                # a jump, pending
    _drive(_Sim(X[0].copy()), acc, X[:2], [0.1, 0.09])   # judged (kept), two new samples
    for a in (acc, RRE(every=20, depth=3, jumps=2, reverted=1, paused=7, skipped=3,
                       pending=(X[0].copy(), 0.25))):
        twin = RRE(every=20, depth=3)
        twin.restore(a.state())
        assert ((twin.jumps, twin.rejected, twin.reverted, twin.paused, twin.skipped)
                == (a.jumps, a.rejected, a.reverted, a.paused, a.skipped))
        assert len(twin.samples) == len(a.samples)
        for x, y in zip(a.samples, twin.samples):
            np.testing.assert_array_equal(x, y)
        assert (twin.pending is None) == (a.pending is None)
        if a.pending is not None:
            np.testing.assert_array_equal(twin.pending[0], a.pending[0])
            assert twin.pending[1] == a.pending[1]


def test_registry_and_bad_parameters():
    assert ACCELERATIONS["none"]() is None and isinstance(ACCELERATIONS["rre"](), RRE)
    with pytest.raises(ValueError, match="depth=0"):
        RRE(every=20, depth=0)
    with pytest.raises(ValueError, match="slow=1.5"):
        RRE(slow=1.5)


@pytest.mark.parametrize("residuals", [[1.0, 0.9, 0.95, 0.8, 0.7], [1.0, 0.5, 0.25, 0.12, 0.06]],
                         ids=["not-monotone", "fast"])
def test_rre_jumps_only_on_a_slow_geometric_decrease(residuals):
    X, _ = _linear_iterates(5, np.array([0.97, 0.8, 0.5]))
    acc = RRE(every=20, depth=3)
    sim = _Sim(X[0].copy())
    assert _drive(sim, acc, X, residuals) == []
    assert acc.skipped == 1 and acc.jumps == 0 and acc.samples == []
    np.testing.assert_array_equal(sim.U, X[-1])


def test_on_the_free_fall_strip_rre_stays_out_of_the_way():
    """Second-order free fall with local steps from a uniform stream: the transient is a front
    moving down the strip (a flat, then quickly falling residual), not the slow geometric
    convergence RRE is for.  Without the gate RRE jumped 56 times and was not steady after
    8000 steps (738 plain); with it, no jump is tried and the run is the plain one bit for bit."""
    from kinetic_flow.verification.cases import _fall_run, _SteadyStop

    class _Accelerated(_SteadyStop):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            self.acc = RRE(every=20, depth=5)

        def __call__(self, sim):
            go = super().__call__(sim)
            if go and self.steps % 10 == 0:
                if self.acc.observe(sim, sim.hyperbolic.ops.lumped_mass, self.rate, 1e-6):
                    self._U = sim.U          # the next rate is that of a step from the new state
            return go

    runs = {}
    for name, cls in (("plain", _SteadyStop), ("rre", _Accelerated)):
        stop = cls(tol=1e-8, max_steps=8000)
        _fall_run(24, order=2, t_end=100.0, callback=stop, local_dt=True, stepper="ssprk22")
        assert stop.steady, f"{name}: not steady after {stop.steps} steps"
        runs[name] = stop
    acc = runs["rre"].acc
    assert acc.jumps == 0 and acc.skipped > 0
    assert runs["rre"].steps == runs["plain"].steps
    np.testing.assert_array_equal(runs["rre"].sim.U, runs["plain"].sim.U)
