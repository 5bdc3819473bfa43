"""Time integration: SSP Runge–Kutta with the IDP time step, restarts, stepper registry."""
import dataclasses

import numpy as np
import pytest

from kinetic_flow.solver.hyperbolic import OutsideDomain
from kinetic_flow.solver.simulation import Simulation
from kinetic_flow.verification.problems import box_mesh, make_simulation, strip_mesh

GAMMA = 1.4


def blast(th, xy):
    """A 2D blast: p = 1e4 inside r < 0.1, 0.1 outside (ratio 1e5), uniform density, at rest."""
    r2 = ((xy - 0.5) ** 2).sum(1)
    rho = np.ones(len(xy))
    p = np.where(r2 < 0.1 ** 2, 1e4, 1e-1)
    return th.conserved(rho, np.zeros((len(xy), 2)), p / ((GAMMA - 1) * rho))


def double_rarefaction(speed):
    """Toro's test 2 (rho = 1, p = 0.4) pulled apart at +-speed; vacuum forms beyond 3.74."""
    def init(th, xy):
        x = xy[:, 0]
        u = np.column_stack([np.where(x < 0.5, -speed, speed), np.zeros_like(x)])
        return th.conserved(np.ones(len(x)), u, np.full(len(x), 0.4 / ((GAMMA - 1) * 1.0)))
    return init


def blast_sim(**kw):
    return make_simulation(box_mesh(16), "ideal_gas", {"walls": "slip"}, blast,
                           closure_params=dict(rho_p=1.0, gamma=GAMMA), **kw)


class StageRecorder:
    """stage_hook that records min rho and min theta of every stage state."""

    def __init__(self, thermo):
        self.thermo, self.rho, self.theta = thermo, [], []

    def __call__(self, U):
        self.rho.append(U[:, 0].min())
        self.theta.append(self.thermo.primitive(U)[2].min())


def test_blast_stays_in_the_domain_at_every_stage():
    sim, th, ops, _ = blast_sim()
    rec = StageRecorder(th)
    sim.stage_hook = rec
    mass0 = ops.lumped_mass @ sim.U[:, 0]
    sim.run_until(6e-3)
    # the blast has reached the walls (at t ~ 3.5e-3) and reflects: wall pressure 0.1 -> ~120
    assert th.primitive(sim.U)[3][ops.boundary_nodes["walls"]].max() > 10.0
    assert sim.steps > 20 and sim.rejected == 0
    assert len(rec.rho) == 3 * sim.steps  # SSPRK(3,3): three stages per step
    # IDP: every stage is a convex combination of bar states, so rho > 0 and theta > 0;
    # theta >= its initial minimum 0.25 is not guaranteed, positivity is
    assert min(rec.rho) > 0 and min(rec.theta) > 0
    # slip walls and the closed box: mass is conserved to round-off, step by step (the
    # simulation's own audit against the zero boundary flux) and over the run
    assert sim.last_mass_error <= 1e-13
    assert ops.lumped_mass @ sim.U[:, 0] == pytest.approx(mass0, rel=1e-13)


@pytest.mark.parametrize("speed", [3.5, 5.0], ids=["near-vacuum", "vacuum"])
def test_double_rarefaction_stays_in_the_domain(speed):
    # 3.5: exact centre density 1.1e-6; 5.0: a vacuum opens (u_R - u_L > 2(a_L + a_R)/(g - 1) = 7.48)
    mesh = strip_mesh(50, 1.0)
    sim, th, ops, _ = make_simulation(mesh, "ideal_gas", {"left": "outflow", "right": "outflow", "sides": "slip"},
                                      double_rarefaction(speed), closure_params=dict(rho_p=1.0, gamma=GAMMA))
    rec = StageRecorder(th)
    sim.stage_hook = rec
    sim.run_until(0.1)
    # CFL restarts (a later stage's IDP bound below the Δt in use) are legitimate; a stage
    # leaving the invariant domain is not
    assert sim.restarts_domain == 0
    assert min(rec.rho) > 0 and min(rec.theta) > 0
    # the centre has emptied out (first-order smearing keeps it well above the exact value)
    assert sim.U[:, 0].min() < 0.05


def test_a_stage_leaving_the_domain_restarts_the_step():
    """An over-estimated IDP bound (8x) makes the first attempt leave the domain."""
    sim, th, ops, _ = blast_sim(cfl=1.0)
    hyp = sim.hyperbolic
    honest = hyp.prepare

    def overconfident(U):
        return dataclasses.replace(honest(U), tau=8.0 * honest(U).tau)

    hyp.prepare = overconfident
    rec = StageRecorder(th)
    sim.stage_hook = rec
    U0 = sim.U.copy()
    dt = sim.step()
    assert sim.rejected >= 1
    assert min(rec.theta) < 0  # a stage did leave the domain ...
    assert dt < 8.0 * honest(U0).tau  # ... and the step was retaken with a smaller dt
    hyp.primitive_checked(sim.U)  # the accepted state is admissible
    # no clamp: the accepted state is exactly SSPRK(3,3) (Gottlieb-Shu-Tadmor Eq. 4.2) with dt
    L = lambda U: honest(U).rate  # noqa: E731
    bc = lambda U: sim.boundaries.apply(U, dt)  # noqa: E731
    U1 = bc(U0 + dt * L(U0))
    U2 = bc(0.75 * U0 + 0.25 * (U1 + dt * L(U1)))
    U3 = bc(U0 / 3 + 2 / 3 * (U2 + dt * L(U2)))
    np.testing.assert_allclose(sim.U, U3, rtol=1e-13, atol=1e-13 * np.abs(U3).max())


def test_restarts_are_bounded():
    """A stage that can never be admissible ends in StepRejected, not in a clamped state."""
    from kinetic_flow.solver.simulation import StepRejected

    sim, th, ops, _ = blast_sim()

    def poison(U, dt, ctx):  # removes all internal energy and more, whatever dt
        U[:, 3] -= 2 * (U[:, 3] - 0.5 * (U[:, 1] ** 2 + U[:, 2] ** 2) / U[:, 0])
        return U

    sim.sources = [poison]
    U0 = sim.U.copy()
    with pytest.raises(StepRejected, match="left the invariant domain"):
        sim.step(max_restarts=4)
    assert sim.rejected == 4
    np.testing.assert_array_equal(sim.U, U0)  # the state is not touched
    with pytest.raises(OutsideDomain):
        sim.hyperbolic.primitive_checked(poison(U0.copy(), 0.0, None))


@pytest.mark.parametrize("name, order", [("euler", 1), ("ssprk22", 2), ("ssprk33", 3)])
def test_stepper_tables_have_their_order(name, order):
    """The Shu–Osher recursion of the module Notes on y' = z y gives R(z): the Taylor
    polynomial of e^z to degree ``order`` exactly (all three methods have as many stages as
    their order, so R is that polynomial)."""
    from math import factorial
    from kinetic_flow.solver.simulation import STEPPERS
    for z in (-0.7, 0.3 + 0.4j, -1.9):
        y = 1.0
        for a in STEPPERS[name]:
            y = a * 1.0 + (1.0 - a) * (y + z * y)
        assert y == pytest.approx(sum(z ** k / factorial(k) for k in range(order + 1)), abs=1e-14)
        assert abs(y - np.exp(z)) > 1e-6      # and not beyond: the next term is missing


def test_ssprk22_has_the_steady_state_of_ssprk33_up_to_second_order_in_the_step():
    """Second-order free fall with local steps run to its fixed point with both steppers at
    CFL 0.5 and 0.25: the stability polynomials agree with e^z to O(z²), so the fixed points
    differ at O(Δt²) (measured: 7.2e-4 and 1.35e-4 relative, observed order 2.4; forward Euler
    differs from SSPRK(3,3) at O(Δt), 8.6e-3 at CFL 0.5, and does not settle at CFL 0.25)."""
    from kinetic_flow.verification.cases import _fall_run, _SteadyStop
    diff = []
    for cfl in (0.5, 0.25):
        states = {}
        for name in ("ssprk22", "ssprk33"):
            stop = _SteadyStop(tol=1e-8, max_steps=8000)
            _fall_run(24, order=2, t_end=100.0, callback=stop, local_dt=True, stepper=name, cfl=cfl)
            assert stop.steady, f"{name}, CFL {cfl}: not steady after {stop.steps} steps"
            states[name] = stop.sim.U
        rel = np.abs(states["ssprk22"] - states["ssprk33"]).max(0) / np.abs(states["ssprk33"]).max(0)
        diff.append(rel[[0, 2, 3]].max())     # ν, v, energy (the horizontal momentum is ~0)
    assert 0 < diff[1] and np.log2(diff[0] / diff[1]) >= 1.8


def test_unknown_stepper_is_rejected():
    sim, *_ = blast_sim()
    with pytest.raises(ValueError, match=r"numerics\.stepper.*'rk4'"):
        Simulation(sim.hyperbolic, sim.boundaries, sim.U.copy(), stepper="rk4")


# -- local time stepping -------------------------------------------------------------------

@pytest.mark.parametrize("order", [1, 2])
def test_local_time_steps_keep_the_blast_in_the_domain(order):
    """Every node at its own IDP bound: each stage is still a convex combination per node."""
    sim, th, ops, _ = blast_sim(order=order)
    sim.local_dt = True
    rec = StageRecorder(th)
    sim.stage_hook = rec
    while sim.t < 6e-3:
        # no sources here, so the first stage starts from the state itself: each node's
        # step is at most the CFL fraction (0.5) of its own IDP bound m_i / (2 d_ii)
        tau = ops.lumped_mass / (2.0 * sim.hyperbolic.prepare(sim.U).dsum)
        sim.step()
        assert np.all(sim.last_dtv <= 0.5 * tau * (1 + 1e-12))
    assert sim.restarts_domain == 0
    assert min(rec.rho) > 0 and min(rec.theta) > 0
    # the steps differ from node to node (the blast's core is fast, the quiet gas slow)
    assert sim.last_dtv.max() > 2.0 * sim.last_dtv.min()
    assert np.isnan(sim.last_mass_error)  # not conservative in pseudo-time: no audit


def test_local_time_steps_reach_the_same_steady_state_in_fewer_steps():
    """First-order free fall of the ``free-fall`` case (exact steady solution ν v = const):
    the local steps grow 2.8x down the strip as the stream accelerates.  Both fixed points
    are the scheme's steady state up to the O(Δt²) of the Strang split (measured: 442
    against 890 steps, states within 1.7e-4 relative, against a discretisation error of
    1.7e-2 at this resolution)."""
    from kinetic_flow.verification.cases import _fall_run, _SteadyStop
    steps, states = {}, {}
    for local in (False, True):
        stop = _SteadyStop(tol=1e-7, max_steps=5000)
        _fall_run(24, order=1, t_end=100.0, callback=stop, local_dt=local)
        assert stop.steady, f"not steady after {stop.steps} steps (local={local})"
        steps[local], states[local] = stop.steps, stop.sim.U
    assert steps[True] < 0.8 * steps[False]
    rel = np.abs(states[True] - states[False]).max(0) / np.abs(states[False]).max(0)
    assert rel[0] < 1e-3 and rel[2] < 1e-3 and rel[3] < 1e-3



def test_cfl_one_steps_on_although_a_later_stages_bound_moves_with_the_step():
    """The default scene (xcoarse) at CFL 1, local steps: a later Runge–Kutta stage's IDP bound
    lies below the Δt in use and moves with it; a restart exactly at the bound crept towards it
    and the first step failed after 12 restarts (until session 9).  Restarting at 0.98 of
    it, the steps are taken, each within the bound of its first stage."""
    from kinetic_flow.scene import default_scene
    from kinetic_flow.solver.setup import build_problem
    s = default_scene()
    s = dataclasses.replace(s, numerics=dataclasses.replace(s.numerics, cfl=1.0, limiter_cfl=1.0,
                                                            resolution="xcoarse", coarse_levels=0,
                                                            stage_bound="restart"))
    sim = build_problem(s).sim
    for _ in range(5):
        sim.step()
    assert sim.steps == 5 and sim.restarts_domain == 0
    assert sim.restarts_cfl > 0          # the case this test is about did occur
    assert np.all(sim.last_dtv <= sim.last_tau * (1 + 1e-12))


@pytest.mark.parametrize("n", [1, 2, 3, 4, 7, 8, 1683, 1684])
def test_clock_is_numpys_median_bitwise(n):
    """Simulation.clock's median (simulation._median) is float(np.median(dt)) bit for bit, for odd
    and even lengths, with ties, over the decades local steps span; NaN stays NaN."""
    from kinetic_flow.solver.simulation import _median

    rng = np.random.default_rng(n)
    for _ in range(40):
        dt = rng.random(n) * 10.0 ** rng.uniform(-9, -3, n)
        if n > 2:
            dt[: n // 3] = dt[-1]   # ties
        assert np.float64(Simulation.clock(dt)).view(np.int64) == np.float64(np.median(dt)).view(np.int64)
    dt[0] = np.nan
    assert np.isnan(_median(dt))
    assert Simulation.clock(2.5e-4) == 2.5e-4


# -- how the parabolic step joins the stages (numerics.split) ---------------------------------

def _viscous_fall(cfl, split, n=24, mu=0.2, kappa=0.5):
    """The free-fall strip (order 1, gravity, local steps, SSPRK(2,2)) with an implicit viscous and
    conduction step of constant μ, κ, Dirichlet at the inlet: its steady state has
    velocity and temperature gradients, so the parabolic step is not idle there."""
    from kinetic_flow.solver import sources as src
    from kinetic_flow.solver.parabolic import Parabolic
    from kinetic_flow.solver.simulation import SourceContext
    from kinetic_flow.verification.cases import _falling_stream
    mesh = strip_mesh(n, 0.3, vertical=True, groups=("outlet", "inlet", "walls"))
    init, spec = _falling_stream(0.02, 1.0, 1e-2, {"walls": "slip", "outlet": "outflow"})
    sim, th, ops, _ = make_simulation(mesh, "ideal_gas", spec, init, closure_params=dict(rho_p=2500.0, gamma=2.0),
                                      sources=[src.gravity], cfl=cfl)
    sim.ctx = SourceContext(thermo=th, g=(0.0, -9.81))
    inlet = ops.boundary_nodes["inlet"]

    def coefficients(nu, theta, grad_u):
        return np.full(len(nu), mu), np.zeros(len(nu)), np.full(len(nu), kappa)
    sim.parabolic = Parabolic(ops.basis, th, ops.lumped_mass, coefficients, fixed_velocity=inlet,
                              fixed_temperature=inlet)
    sim.local_dt, sim.stepper, sim.split = True, "ssprk22", split
    return sim


def test_delta_split_steady_state_moves_with_the_step_at_second_order_only():
    """Lie (P after the stages) has a fixed point O(Δt) away from the steady state of the summed
    operators; the δ-form's moves only by the O(Δt²) of the sources' Strang split.  The
    strip's fixed points at CFL 0.8, 0.4 and 0.2 (measured: ν differs by 1.08e-3 and 5.3e-4
    with Lie, order 1.04; by 7.5e-4 and 1.6e-4 with δ, order 2.25; v: order 1.48 and 2.04)."""
    from kinetic_flow.verification.cases import _SteadyStop
    diff = {}
    for split in ("lie", "delta"):
        states = []
        for cfl in (0.8, 0.4, 0.2):
            sim = _viscous_fall(cfl, split)
            stop = _SteadyStop(tol=3e-7, max_steps=4000)
            sim.run_until(1e3, stop)
            assert stop.steady, f"{split}, CFL {cfl}: not steady after {stop.steps} steps"
            assert sim.split_fallbacks == 0
            states.append(sim.U)
        diff[split] = np.array([np.abs(a - b).max(0) / np.abs(states[-1]).max(0)
                                for a, b in zip(states, states[1:])])[:, [0, 2]]   # ν, v
    order = {k: np.log2(d[0] / d[1]) for k, d in diff.items()}
    assert np.all(order["delta"] >= 1.8)
    assert order["lie"][0] <= 1.3
    assert diff["lie"][1, 0] >= 2.0 * diff["delta"][1, 0]


def test_stage_sources_with_the_delta_split_make_the_steady_state_step_free():
    """With the sources inside the stages (``source_split = "stage"``, their work booked
    backward-Euler, the slip walls' reaction too) and the δ-form, the strip's fixed points at CFL
    0.8, 0.4 and 0.2 agree to the stopping tolerance: measured 4.5e-9 and 6.3e-9 in ν, 6.6e-9 and
    9.9e-9 in v (relative), where the Strang-split sources leave 7.5e-4 and 1.6e-4 (test above);
    without the walls' booking it was 1.2e-4 and 6.0e-5 (first order)."""
    from kinetic_flow.verification.cases import _SteadyStop
    states = []
    for cfl in (0.8, 0.4, 0.2):
        sim = _viscous_fall(cfl, "delta")
        sim.source_split = "stage"
        stop = _SteadyStop(tol=3e-7, max_steps=4000)
        sim.run_until(1e3, stop)
        assert stop.steady and sim.split_fallbacks == 0
        states.append(sim.U)
    diff = np.array([np.abs(a - b).max(0) / np.abs(states[-1]).max(0) for a, b in zip(states, states[1:])])
    assert np.all(diff[:, [0, 2, 3]] <= 1e-7)


def test_shortened_later_stages_keep_the_step_free_steady_state():
    """``stage_bound = "shorten"``: a later stage whose bound lies below Δt_i takes the shorter
    length at those nodes instead of restarting the step.  A state whose rates balance is left as
    it is by every stage whatever its length, so the strip's fixed point with shortened stages at
    CFL 1 is the one of the restarted steps at CFL 0.4, to the stopping tolerance."""
    from kinetic_flow.verification.cases import _SteadyStop
    states, shortened = [], []
    for cfl, bound in ((1.0, "shorten"), (0.4, "restart")):
        sim = _viscous_fall(cfl, "delta")
        sim.source_split, sim.stage_bound = "stage", bound
        stop = _SteadyStop(tol=3e-7, max_steps=4000)
        sim.run_until(1e3, stop)
        assert stop.steady and sim.split_fallbacks == 0
        states.append(sim.U)
        shortened.append(sim.stages_shortened)
    assert shortened[0] > 0 and shortened[1] == 0      # the case this test is about did occur
    diff = np.abs(states[0] - states[1]).max(0) / np.abs(states[1]).max(0)
    assert np.all(diff[[0, 2, 3]] <= 1e-7)


def test_a_global_step_restarts_whatever_the_stage_bound_choice():
    """One global (time-accurate) step keeps one Δt for all its stages: with ``shorten`` a later
    stage's bound below Δt restarts the step as with ``restart``, and nothing is shortened."""
    from kinetic_flow.solver.simulation import _Restart, _shorten_stage
    sim, *_ = blast_sim()
    sim.local_dt = False
    with pytest.raises(_Restart) as exc:
        _shorten_stage(sim, 2e-3, 1e-3)
    assert exc.value.later and exc.value.dt == pytest.approx(min(sim.cfl, 0.98) * 1e-3, rel=1e-15)
    assert sim.stages_shortened == 0
    with pytest.raises(ValueError, match=r"numerics\.stage_bound.*'halve'"):
        Simulation(sim.hyperbolic, sim.boundaries, sim.U.copy(), stage_bound="halve")


def test_unknown_source_split_is_rejected():
    sim, *_ = blast_sim()
    with pytest.raises(ValueError, match=r"numerics\.source_split.*'midpoint'"):
        Simulation(sim.hyperbolic, sim.boundaries, sim.U.copy(), source_split="midpoint")


def test_admissible_fraction_keeps_the_given_share_of_theta():
    """s ≤ 1 per node with θ(U + s dU) ≥ keep θ(U), at equality where s < 1 (the root of the
    quadratic in s, to round-off)."""
    from kinetic_flow.solver.splits import admissible_fraction

    from .helpers import ideal_thermo
    th = ideal_thermo(2.0)
    rng = np.random.default_rng(11)
    n = 4000
    U = th.conserved(rng.uniform(0.01, 1.0, n), rng.normal(size=(n, 2)), rng.uniform(0.1, 2.0, n))
    dU = np.zeros_like(U)
    dU[:, 1:] = rng.normal(size=(n, 3)) * 10.0 ** rng.uniform(-3, 1, (n, 1))
    dU[::7, 1:3] = 0.0                     # a = 0: the linear case
    s = admissible_fraction(th, U, dU, keep=0.5)
    theta0 = th.state(U)[2]
    theta1 = th.state(U + s[:, None] * dU)[2]
    assert np.all((s > 0) & (s <= 1))
    assert np.all(theta1 >= 0.5 * theta0 * (1 - 1e-9))
    cut = s < 1
    assert 0.2 * n < cut.sum() < 0.9 * n
    np.testing.assert_allclose(theta1[cut], 0.5 * theta0[cut], rtol=1e-8)


def test_delta_step_outside_the_domain_is_taken_as_a_lie_step(monkeypatch):
    """A δ-form step whose parabolic part leaves the domain is retried at the same Δt as a Lie
    step (counted in ``split_fallbacks``): the same bits as the Lie scheme's step."""
    lie, delta = _viscous_fall(0.5, "lie"), _viscous_fall(0.5, "delta")
    step = delta.parabolic.step

    def refuse(U, dt, explicit=None, scale=None):
        if explicit is not None:
            raise OutsideDomain("refused for the test")
        return step(U, dt, explicit, scale)
    monkeypatch.setattr(delta.parabolic, "step", refuse)
    for sim in (lie, delta):
        for _ in range(3):
            sim.step()
    assert delta.split_fallbacks == 3 and delta.restarts_domain == 3 and lie.split_fallbacks == 0
    np.testing.assert_array_equal(delta.U, lie.U)


def test_unknown_split_is_rejected():
    sim, *_ = blast_sim()
    with pytest.raises(ValueError, match=r"numerics\.split.*'strang'"):
        Simulation(sim.hyperbolic, sim.boundaries, sim.U.copy(), split="strang")


def test_restarts_reuse_the_first_stage_and_change_no_bit(monkeypatch):
    """A step restarted for a later stage's bound repeats its first stage on the same input: with
    the stage-form sources and κ >= cfl the first stage's data and its virtual limited update are
    kept (Simulation._first_stage, ConvexLimiter._virtual).  The default scene (xcoarse, CFL 0.9,
    from free fall) restarts in its first steps; 12 steps with and without the reuse give the same
    bits, and the reuse prepares fewer stages."""
    from kinetic_flow.scene import default_scene
    from kinetic_flow.solver.hyperbolic import Hyperbolic
    from kinetic_flow.solver.limiter import ConvexLimiter
    from kinetic_flow.solver.setup import build_problem
    s = default_scene().with_(**{"numerics.resolution": "xcoarse", "numerics.coarse_levels": 0,
                                 "numerics.stage_bound": "restart"})
    assert (s.numerics.source_split, s.numerics.cfl, s.numerics.limiter_cfl) == ("stage", 0.9, 0.9)

    def run():
        calls = []
        prepare = Hyperbolic.prepare
        monkeypatch.setattr(Hyperbolic, "prepare", lambda self, U: calls.append(1) or prepare(self, U))
        sim = build_problem(s).sim
        for _ in range(12):
            sim.step()
        monkeypatch.undo()
        return sim, len(calls)

    sim, n_reused = run()
    assert sim.restarts_cfl > 0                    # the case this test is about did occur
    monkeypatch.setattr(Simulation, "_first_stage", lambda self, U0, first: self.hyperbolic.prepare(U0))
    monkeypatch.setattr(ConvexLimiter, "_virtual", lambda self, U, tau, data: self._update(U, tau, data))
    ref, n_plain = run()
    assert (ref.steps, ref.restarts_cfl) == (sim.steps, sim.restarts_cfl)
    assert np.array_equal(sim.U, ref.U)
    assert n_reused < n_plain


def test_default_scene_shortens_later_stages_instead_of_restarting():
    """The default scene (xcoarse, from free fall, ``stage_bound = "shorten"``): its first steps
    exceed a later stage's bound somewhere, and take the shorter stage there instead of a restart;
    every stage stays admissible (ν, θ > 0) and each step's first stage within its bound."""
    from kinetic_flow.scene import default_scene
    from kinetic_flow.solver.setup import build_problem
    s = default_scene().with_(**{"numerics.resolution": "xcoarse", "numerics.coarse_levels": 0})
    assert s.numerics.stage_bound == "shorten"
    sim = build_problem(s).sim
    thermo = sim.hyperbolic.thermo
    mins = []
    sim.stage_hook = lambda W: mins.append(min(W[:, 0].min(), thermo.state(W)[2].min()))
    for _ in range(12):
        sim.step()
        assert np.all(sim.last_dtv <= sim.last_tau * (1 + 1e-12))
    assert sim.stages_shortened > 0 and sim.restarts_domain == 0
    assert min(mins) > 0
