"""Exact local sources: gravity, Haff cooling and Coulomb friction against the plates."""
import numpy as np
import pytest

from kinetic_flow.closures import haff_time
from kinetic_flow.solver import sources as src
from kinetic_flow.solver.simulation import SourceContext
from kinetic_flow.verification.exact import haff_theta

from .helpers import internal_energy, random_states, theta_roundoff

EPS = np.finfo(float).eps


@pytest.fixture
def states(disk_thermo):
    """500 random disk states below and above the frictional onset (seeded)."""
    U, prim = random_states(disk_thermo, 500, seed=11, log_theta=(-4.0, 0.0))
    return U, prim


def _ie_tolerance(U):
    # internal energy = E - |m|^2/(2 rho): recomputing it loses ulps of E
    return 16 * EPS * np.abs(U[:, 3])


def test_gravity_is_exact_over_one_step(disk_thermo, states):
    U, _ = states
    g, dt = (0.3, -9.81), 0.0123
    V = src.gravity(U.copy(), dt, SourceContext(thermo=disk_thermo, g=g))
    np.testing.assert_array_equal(V[:, 0], U[:, 0])
    # momentum: m + rho g dt (one multiply-add per component: a couple of ulps)
    for k in (0, 1):
        dm = U[:, 0] * g[k] * dt
        assert np.all(np.abs(V[:, 1 + k] - (U[:, 1 + k] + dm)) <= 4 * EPS * (np.abs(U[:, 1 + k]) + np.abs(dm)))
    assert np.all(np.abs(internal_energy(V) - internal_energy(U)) <= _ie_tolerance(V))


def test_gravity_composes_to_a_uniform_acceleration(disk_thermo, states):
    # exact for frozen density: n steps of dt equal one step of n dt, and u(t) = u0 + g t
    U, (nu, u, theta) = states
    ctx = SourceContext(thermo=disk_thermo, g=(0.0, -9.81))
    V = U.copy()
    for _ in range(8):
        V = src.gravity(V, 0.01, ctx)
    u_new = disk_thermo.primitive(V)[1]
    np.testing.assert_allclose(u_new[:, 0], u[:, 0], rtol=1e-14)
    np.testing.assert_allclose(u_new[:, 1], u[:, 1] - 9.81 * 0.08, rtol=0, atol=1e-13)


@pytest.fixture
def cooling_ctx(disk_thermo, disk_closure):
    return SourceContext(thermo=disk_thermo, cooling_rate=disk_closure.cooling_rate)


def test_cooling_half_steps_compose_exactly(cooling_ctx, states):
    # zeta = A sqrt(theta): theta0/(1 + zeta0 dt/4)^2, then the same with zeta(theta_half),
    # equals theta0/(1 + zeta0 dt/2)^2 algebraically -- the update is the exact flow
    U, (nu, u, theta) = states
    dt = 0.05
    one = src.cooling(U.copy(), dt, cooling_ctx)
    two = src.cooling(src.cooling(U.copy(), dt / 2, cooling_ctx), dt / 2, cooling_ctx)
    th = cooling_ctx.thermo
    t1, t2 = th.primitive(one)[2], th.primitive(two)[2]
    # 1e-12 relative for the formula, plus theta's round-off from E (two recoveries)
    assert np.all(np.abs(t2 - t1) <= 1e-12 * t1 + 2 * theta_roundoff(th, nu, u, theta))


def test_cooling_follows_haff_law_and_keeps_the_rest(cooling_ctx, disk_closure, states):
    U, (nu, u, theta) = states
    th = cooling_ctx.thermo
    # Haff time from the closed form tau = sqrt(pi) d / (2 (1 - e^2) nu g0 sqrt(theta0)),
    # independent of the closure's cooling_rate callable
    p = disk_closure.params
    tau = haff_time(nu, theta, d=p["d"], restitution=p["restitution"], nu_rcp=p["nu_rcp"],
                    nu_freeze=p["nu_freeze"])
    V = U.copy()
    t = 0.0
    for dt in (0.01, 0.03, 0.1, 0.3):  # uneven steps: the law must not depend on the splitting
        V = src.cooling(V, dt, cooling_ctx)
        t += dt
        nu2, u2, theta2, _ = th.primitive(V)
        # 1e-12 relative for the formula, plus theta's round-off (one recovery per step)
        err = np.abs(theta2 - haff_theta(t, theta, tau))
        assert np.all(err <= 1e-12 * theta2 + 4 * theta_roundoff(th, nu, u, theta))
    np.testing.assert_array_equal(V[:, :3], U[:, :3])  # density and momentum untouched
    assert np.all(theta2 < theta)


@pytest.fixture
def plate_ctx(disk_thermo):
    return SourceContext(thermo=disk_thermo, plate_mu=0.3, depth=0.0125, plate_pressure="total")


def _deceleration(ctx, U):
    nu, _, theta, _ = ctx.thermo.primitive(U)
    return 2 * ctx.plate_mu * ctx.thermo.pressure(nu, theta) / (U[:, 0] * ctx.depth)


def test_plate_friction_decelerates_by_a_dt_and_stops(plate_ctx, states):
    U, (nu, u, theta) = states
    th = plate_ctx.thermo
    a = _deceleration(plate_ctx, U)
    speed = np.hypot(u[:, 0], u[:, 1])
    dt = float(np.median(speed / a))  # about half of the grains stop in this step
    V = src.plate_friction(U.copy(), dt, plate_ctx)
    u2 = th.primitive(V)[1]
    speed2 = np.hypot(u2[:, 0], u2[:, 1])
    moving = speed > a * dt
    assert 100 < moving.sum() < 400  # both branches are exercised
    np.testing.assert_allclose(speed2[moving], speed[moving] - a[moving] * dt, rtol=1e-10)
    # direction kept (never reversed): u2 is a non-negative multiple of u
    cross = u[:, 0] * u2[:, 1] - u[:, 1] * u2[:, 0]
    assert np.all(np.abs(cross) <= 1e-12 * speed * (speed2 + 1e-300))
    assert np.all((u * u2).sum(1) >= 0)
    np.testing.assert_array_equal(V[~moving, 1:3], 0.0)  # stopped, not reversed
    assert np.all(np.abs(internal_energy(V) - internal_energy(U)) <= _ie_tolerance(U))
    ke = 0.5 * (U[:, 1] ** 2 + U[:, 2] ** 2) / U[:, 0]
    ke2 = 0.5 * (V[:, 1] ** 2 + V[:, 2] ** 2) / V[:, 0]
    assert np.all(ke2 <= ke)
    np.testing.assert_array_equal(V[:, 0], U[:, 0])


def test_plate_friction_composes_and_never_increases_kinetic_energy(plate_ctx, states):
    U, (nu, u, theta) = states
    a = _deceleration(plate_ctx, U)  # constant: nu and theta do not change
    speed = np.hypot(u[:, 0], u[:, 1])
    steps = np.geomspace(1e-3, 1.0, 12) * np.median(speed / a) / 3
    ke = [0.5 * ((U[:, 1:3] ** 2).sum(1) / U[:, 0])]
    V = U.copy()
    for dt in steps:
        V = src.plate_friction(V, dt, plate_ctx)
        ke.append(0.5 * (V[:, 1:3] ** 2).sum(1) / V[:, 0])
    assert np.all(np.diff(np.array(ke), axis=0) <= 0)
    # the steps compose to one of their total length: |u| = max(|u0| - a T, 0)
    expected = np.maximum(speed - a * steps.sum(), 0.0)
    assert 100 < (expected == 0).sum() < 400
    np.testing.assert_allclose(np.hypot(*(V[:, 1:3] / V[:, :1]).T), expected, rtol=1e-9, atol=1e-12 * speed.max())


def test_plate_friction_with_frictional_pressure_only_spares_dilute_grains(disk_thermo, states):
    # plate_pressure = "frictional": only enduring contacts (p_f > 0, nu > 0.5) feel the plates
    U, (nu, u, theta) = states
    ctx = SourceContext(thermo=disk_thermo, plate_mu=0.3, depth=0.0125, plate_pressure="frictional")
    V = src.plate_friction(U.copy(), 1e-3, ctx)
    dilute = nu <= disk_thermo.nu_onset
    np.testing.assert_array_equal(V[dilute], U[dilute])
    dense_speed = np.hypot(*(V[~dilute, 1:3] / V[~dilute, :1]).T)
    assert np.all(dense_speed < np.hypot(u[~dilute, 0], u[~dilute, 1]))


def test_sphere_gas_cools_by_haffs_law_through_the_full_step():
    """c_v = 3/2 end to end: the cooling source, the EOS and the fluxes of a homogeneous sphere gas.

    ζ = 8(1 − e²)ν g0 √θ/(√π d) ∝ √θ gives θ0/(1 + t/τ)² with τ = 2/ζ(θ0); the source is
    integrated exactly, so the tolerance is that of the disk case (verify ``haff-cooling``, 1e-4).
    """
    from kinetic_flow.closures import spheres
    from kinetic_flow.verification.problems import box_mesh, make_simulation
    e, d, nu0, th0 = 0.9, 3e-3, 0.1, 1.0
    tau = 2.0 / float(spheres.cooling_rate(nu0, th0, d=d, restitution=e))

    def init(th, xy):
        n = len(xy)
        return th.conserved(np.full(n, nu0), np.zeros((n, 2)), np.full(n, th0))

    sim, thermo, ops, closure = make_simulation(box_mesh(4, 0.05), "sphere", {"walls": "slip"}, init,
                                                closure_params=dict(d=d, restitution=e), sources=[src.cooling],
                                                ctx=None)
    assert thermo.cv == 1.5
    sim.ctx = SourceContext(thermo=thermo, cooling_rate=closure.cooling_rate)
    E0 = sim.U[:, 3].copy()
    assert E0 == pytest.approx(2500.0 * nu0 * 1.5 * th0, rel=1e-15)
    t_end = 5 * tau
    while sim.t < t_end * (1 - 1e-14):
        sim.step(dt_max=min(t_end - sim.t, tau / 20))
    theta = thermo.primitive(sim.U)[2]
    exact = th0 / (1 + t_end / tau) ** 2
    assert np.max(np.abs(theta - exact)) / exact <= 1e-4


# -- the stage forms (numerics.source_split = "stage") ----------------------------------------

def _balanced(thermo, closure, states, ctx, at_rest=0.4, seed=3):
    """U* and a rate R (hyperbolic + parabolic, per unit volume) that the sources balance at U*:
    no mass rate; the momentum rate ρ(f − g) with f = a û at sliding nodes (friction at its
    Coulomb limit) and |f| < a at resting nodes (a share ``at_rest`` of them, u = 0); the
    internal-energy rate ρ c_v ζ θ (the cooling's) plus the work u·R_m."""
    rng = np.random.default_rng(seed)
    _, (nu, u, theta) = states
    u = u.copy()
    rest = rng.random(len(nu)) < at_rest
    u[rest] = 0.0
    U = thermo.conserved(nu, u, theta)
    prim = thermo.primitive(U)
    rho = U[:, 0]
    a = 2 * ctx.plate_mu * prim[3] / (rho * ctx.depth)
    speed = np.hypot(u[:, 0], u[:, 1])
    f = np.where(rest[:, None], 0.0, a[:, None] * u / np.where(speed > 0, speed, 1.0)[:, None])
    phi = rng.uniform(0, 2 * np.pi, rest.sum())
    r = rng.uniform(0, 0.95, rest.sum()) * a[rest]
    f[rest] = np.c_[r * np.cos(phi), r * np.sin(phi)]
    R = np.zeros_like(U)
    R[:, 1:3] = rho[:, None] * (f - np.asarray(ctx.g))
    R[:, 3] = rho * thermo.cv * closure.cooling_rate(nu, theta) * theta + (u * R[:, 1:3]).sum(1)
    return U, prim, R, rest, a


def test_stage_step_leaves_a_balanced_state_unchanged_for_every_step(disk_thermo, disk_closure, states):
    """A forward-Euler stage W = U* + Δt R followed by the stage forms returns U* for every Δt when
    R balances gravity, Haff cooling and the Coulomb plate friction at U* (sliding nodes at the
    friction's limit, resting ones below it): the Δt-free fixed point of ``source_split = "stage"``.
    Without the work booking Δe the internal energy would keep −Δt²|R_m|²/(2ρ)."""
    ctx = SourceContext(thermo=disk_thermo, g=(0.0, -9.81), cooling_rate=disk_closure.cooling_rate,
                        plate_mu=0.3, depth=0.0125)
    U, prim, R, rest, a = _balanced(disk_thermo, disk_closure, states, ctx)
    step = src.stage_step([src.gravity, src.cooling, src.plate_friction])
    nu, u, theta = prim[:3]
    for dt in (1e-5, 1e-4, 1e-3):
        W = U + dt * R
        V = step(W.copy(), dt, ctx, prim)
        np.testing.assert_array_equal(V[:, 0], U[:, 0])
        np.testing.assert_array_equal(V[rest, 1:3], 0.0)   # held exactly, not creeping
        # sliding nodes: u* + Δt a û shrunk by a Δt — a few ulps of |u*| + Δt a
        dm = np.abs(V[:, 1:3] - U[:, 1:3]).max(1)
        assert np.all(dm <= 8 * EPS * U[:, 0] * (np.hypot(u[:, 0], u[:, 1]) + dt * a))
        # θ from E: the round-off of recovering θ from W's and V's E (kinetic energy included)
        th2 = disk_thermo.state(V)[2]
        tol = 8 * theta_roundoff(disk_thermo, nu, u + dt * np.abs(R[:, 1:3]) / U[:, :1], theta)
        assert np.all(np.abs(th2 - theta) <= tol)
        # the tolerance is narrower, at every node, than what a missing Δe would leave: θ short by
        # Δt²|R_m|²/(2ρ²c_v)
        miss = dt ** 2 * (R[:, 1] ** 2 + R[:, 2] ** 2) / (2 * U[:, 0] ** 2 * disk_thermo.cv)
        assert np.all(miss > tol)


def test_stage_friction_holds_a_resting_node_that_strang_halves_let_creep(disk_thermo, disk_closure, states):
    """A node at rest under other accelerations |f| = 0.75 a: the stage form holds it for every Δt;
    the Strang halves around the same stage hold only a/2 and leave it moving at (|f| − a/2)Δt."""
    ctx = SourceContext(thermo=disk_thermo, plate_mu=0.3, depth=0.0125)
    U, prim, R, rest, a = _balanced(disk_thermo, disk_closure, states, ctx, at_rest=1.0)
    fmag = np.hypot(R[:, 1], R[:, 2]) / U[:, 0]
    R[:, 1:3] *= (0.75 * a / fmag)[:, None]
    dt = 1e-3
    W = U.copy()   # the stage's momentum change, the internal energy kept (so a stays a)
    W[:, 1:3] += dt * R[:, 1:3]
    W[:, 3] += 0.5 * (W[:, 1] ** 2 + W[:, 2] ** 2) / W[:, 0]
    V = src.stage_step([src.plate_friction])(W.copy(), dt, ctx, prim)
    np.testing.assert_array_equal(V[:, 1:3], 0.0)
    S = src.plate_friction(src.plate_friction(U.copy(), dt / 2, ctx) + (W - U), dt / 2, ctx)
    speed = np.hypot(S[:, 1], S[:, 2]) / S[:, 0]
    np.testing.assert_allclose(speed, 0.25 * a * dt, rtol=1e-12)


def test_stage_step_needs_a_stage_form_of_every_source():
    def heating(U, dt, ctx):
        return U
    with pytest.raises(ValueError, match=r"numerics.source_split.*heating"):
        src.stage_step([src.gravity, heating])
