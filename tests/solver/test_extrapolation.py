"""Reduced-rank extrapolation of pseudo-time iterates (solver.extrapolation)."""
import numpy as np
import pytest

from kinetic_flow.solver.extrapolation import ACCELERATIONS, RRE, geometric_drift, rre_combination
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
                if not outer.admissible or not np.all(U[:, 0] > 0):
                    raise OutsideDomain("test: not admissible")

            def admissible(self, U):     # component 0 plays the density
                return U[:, 0] > 0

        self.boundaries, self.hyperbolic, self.admissible = _B(), _H(), admissible


def _drive(sim, acc, X, residuals=None, tol=1e-3, dt=0.0, window=0.0):
    """Feed the iterates X as the states after steps every, 2 every, ..., the clock advancing by
    ``dt`` per sample, calling ``observe`` at each with the given residuals (default: 1, 0.9,
    0.81, ..., above ``tol``) and the rule's ``window``; return the (step, outcome) pairs that
    were not None."""
    out = []
    for j, x in enumerate(X):
        sim.steps += acc.every
        sim.t += dt
        sim.U = x.copy()
        r = 0.9 ** j if residuals is None else residuals[j]
        res = acc.observe(sim, np.ones(len(x)), r, tol, window=window)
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


def test_drift_mode_extrapolates_below_the_tolerance_then_holds_for_a_window():
    """Below the tolerance plain RRE drops its samples (the test above); in drift mode it jumps
    to the fixed point of the slow modes, records when (the stopping rule's window must start
    after it) and takes no samples for one window (0.305 s here)."""
    X, fixed = _linear_iterates(60, np.array([0.97, 0.8, 0.5]))
    r = 5e-4 * 0.97 ** np.arange(60)                  # below tol = 1e-3, slowly falling
    plain, drift = RRE(every=20, depth=3), RRE(every=20, depth=3, drift=True)
    assert _drive(_Sim(X[0].copy()), plain, X[:5], r, dt=0.01) == [] and plain.changed_at == -np.inf
    sim = _Sim(X[0].copy())
    assert _drive(sim, drift, X[:5], r, dt=0.01, window=0.305) == [(100, "jump")]
    assert np.abs(sim.U - fixed).max() < 1e-8 * np.abs(X[0] - fixed).max()
    assert drift.changed_at == pytest.approx(0.05) and drift.hold_until == pytest.approx(0.355)
    # judged at the next sample: a residual still below the tolerance keeps it, though larger
    assert _drive(sim, drift, [sim.U], [8e-4], dt=0.01) == [] and drift.pending is None
    assert drift.reverted == 0
    # no samples until the hold ends (t = 0.355 s), then a new buffer
    _drive(sim, drift, X[:28], r[:28], dt=0.01)
    assert sim.t == pytest.approx(0.34) and drift.samples == []
    _drive(sim, drift, X[:2], r[:2], dt=0.01)
    assert len(drift.samples) == 1


def test_drift_mode_undoes_a_jump_that_lifts_the_residual_above_the_tolerance():
    X, _ = _linear_iterates(6, np.array([0.97, 0.8, 0.5]))
    acc = RRE(every=20, depth=3, drift=True)
    sim = _Sim(X[0].copy())
    r = [5e-4, 4.9e-4, 4.8e-4, 4.7e-4, 4.6e-4, 1.2e-3]
    assert _drive(sim, acc, X[:6], r, dt=0.01, window=0.3) == [(100, "jump"), (120, "revert")]
    np.testing.assert_array_equal(sim.U, X[4])
    assert acc.changed_at == pytest.approx(0.06) and acc.hold_until == -np.inf and acc.paused == 4 * 5


def test_an_extrapolation_outside_the_domain_is_not_used():
    X, _ = _linear_iterates(5, np.array([0.97, 0.8, 0.5, -0.3]))
    acc = RRE(every=20, depth=3)
    sim = _Sim(X[0].copy(), admissible=False)
    assert _drive(sim, acc, X) == []
    assert acc.jumps == 0 and acc.rejected == 1
    np.testing.assert_array_equal(sim.U, X[-1])     # the run goes on from its last iterate


@pytest.mark.parametrize("share, used", [(1e-3, True), (1e-6, False)])
def test_nodes_outside_the_domain_keep_their_last_iterate_if_they_weigh_little(share, used):
    """One mode (factor 0.5): RRE gives the fixed point exactly.  Node 0's density heads for
    -1e-3 (a near-vacuum node the limit puts outside the domain) while its last sample is still
    9.4e-4 > 0; it holds 9.4e-4 / 60.9 = 1.5e-5 of the mass.  With ``patch_share`` 1e-3 it keeps
    its last iterate and the other nodes jump; with 1e-6 the jump is not used."""
    N = 40
    fixed = np.linspace(1.0, 2.0, 2 * N).reshape(N, 2)
    fixed[0, 0] = -1e-3
    x0 = fixed + 0.5
    x0[0, 0] = 0.03
    X = np.array([fixed + 0.5 ** j * (x0 - fixed) for j in range(5)])
    assert X[-1][0, 0] == pytest.approx(9.375e-4)
    acc = RRE(every=20, depth=3, patch_share=share)
    sim = _Sim(X[0].copy())
    out = _drive(sim, acc, X)
    if used:
        assert out == [(100, "jump")] and acc.patched == 1 and acc.rejected == 0
        np.testing.assert_array_equal(sim.U[0], X[-1][0])
        np.testing.assert_allclose(sim.U[1:], fixed[1:], rtol=0, atol=1e-12)
    else:
        assert out == [] and acc.patched == 0 and acc.rejected == 1
        np.testing.assert_array_equal(sim.U, X[-1])


def test_checkpoint_state_round_trips():
    X, _ = _linear_iterates(5, np.array([0.9, 0.5]))
    acc = RRE(every=20, depth=3)
    _drive(_Sim(X[0].copy()), acc, X)                # a jump, pending
    _drive(_Sim(X[0].copy()), acc, X[:2], [0.1, 0.09])   # judged (kept), two new samples
    for a in (acc, RRE(every=20, depth=3, jumps=2, reverted=1, paused=7, skipped=3,
                       pending=(X[0].copy(), 0.25), changed_at=0.5, hold_until=0.8, patched=4)):
        twin = RRE(every=20, depth=3)
        twin.restore(a.state())
        assert ((twin.jumps, twin.rejected, twin.reverted, twin.paused, twin.skipped, twin.changed_at,
                 twin.hold_until, twin.patched)
                == (a.jumps, a.rejected, a.reverted, a.paused, a.skipped, a.changed_at, a.hold_until,
                    a.patched))
        assert len(twin.samples) == len(a.samples)
        for x, y in zip(a.samples, twin.samples):
            np.testing.assert_array_equal(x, y)
        assert (twin.pending is None) == (a.pending is None)
        if a.pending is not None:
            np.testing.assert_array_equal(twin.pending[0], a.pending[0])
            assert twin.pending[1] == a.pending[1]


def test_registry_and_bad_parameters():
    assert ACCELERATIONS["none"]() is None and isinstance(ACCELERATIONS["rre"](), RRE)
    assert not ACCELERATIONS["rre"]().drift and ACCELERATIONS["rre_drift"]().drift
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


def test_geometric_drift_is_exact_for_an_exponential_approach():
    """y = 2 + 0.1 exp(-t/τ): the change over the next H is 0.1 exp(-t_end/τ) (1 - exp(-H/τ)) / 2;
    a constant series has none, a linear one no geometric limit (NaN)."""
    tau, H = 0.3, 0.3
    t = np.linspace(0.0, 0.12, 13)
    y = 2.0 + 0.1 * np.exp(-t / tau)
    expect = 0.1 * np.exp(-t[-1] / tau) * (1 - np.exp(-H / tau)) / 2.0
    assert geometric_drift(t, y, H) == pytest.approx(expect, rel=1e-10)
    assert geometric_drift(t, np.full(13, 2.0), H) == 0.0
    assert np.isnan(geometric_drift(t, 1.0 + t, H))
