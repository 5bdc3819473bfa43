"""Implicit viscous and conduction step on a box with constant coefficients.

The velocity step is implicit Euler with the lumped mass M = diag(rho_i m_i) and a
symmetric positive semi-definite viscous matrix K: (M/dt + K) u+ = M u*/dt.  Testing
with u+ gives the discrete energy identity

    1/2|u*|_M^2 - 1/2|u+|_M^2 = dt u+.K u+ + 1/2|u+ - u*|_M^2,

and dt u+.K u+ = dt ∫Φ(u+) is exactly the heat the step adds (Φ = τ:∇u+ lumped), so
kinetic energy never increases, the heat is never negative and the only energy lost is
implicit Euler's 1/2|u+ - u*|_M^2.  The CG tolerance (1e-9 relative residual) bounds the
error of these identities at ~1e-8 relative.
"""
import numpy as np
import pytest

from kinetic_flow.solver.operators import build_operators
from kinetic_flow.solver.parabolic import Parabolic
from kinetic_flow.verification.problems import box_mesh

from .helpers import ideal_thermo

MU, LAM, KAPPA = 0.1, 0.05, 0.2
CG = 1e-7  # relative error allowed by the 1e-9 CG residual (condition numbers <= 1e2 here)


def constant(mu=MU, lam=LAM, kappa=KAPPA):
    def coefficients(nu, theta, grad_u):
        n = len(nu)
        return np.full(n, mu), np.full(n, lam), np.full(n, kappa)
    return coefficients


@pytest.fixture(scope="module")
def box():
    return build_operators(box_mesh(10))


@pytest.fixture(scope="module")
def thermo():
    return ideal_thermo(2.0)


def _random_state(thermo, n, seed):
    rng = np.random.default_rng(seed)
    nu, u, theta = rng.uniform(0.5, 2.0, n), rng.normal(size=(n, 2)), rng.uniform(0.5, 1.5, n)
    return thermo.conserved(nu, u, theta), nu, u, theta


def _step(box, thermo, U, dt, coefficients=None, **kw):
    P = Parabolic(box.basis, thermo, box.lumped_mass, coefficients or constant(), **kw)
    return thermo.primitive(P.step(U.copy(), dt))


@pytest.mark.parametrize("dt", [1e-3, 1e-1, 10.0])
def test_uniform_state_is_unchanged(box, thermo, dt):
    n = box.n_nodes
    nu = np.random.default_rng(0).uniform(0.5, 2.0, n)  # density may vary: u and theta uniform
    U = thermo.conserved(nu, np.tile([0.3, -0.7], (n, 1)), np.full(n, 0.8))
    _, u, theta, _ = _step(box, thermo, U, dt)
    # grad u = grad theta = 0: the rows of K and of the Laplacian sum to zero, so the
    # incoming state solves the system and CG starting from it stops at once
    np.testing.assert_allclose(u, np.tile([0.3, -0.7], (n, 1)), rtol=1e-13)
    np.testing.assert_allclose(theta, 0.8, rtol=1e-13)


@pytest.mark.parametrize("dt", [1e-3, 1e-1, 10.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_viscous_step_dissipates_kinetic_energy_into_heat(box, thermo, dt, seed):
    U, nu, u, theta = _random_state(thermo, box.n_nodes, seed)
    # no conduction, so the nodal heat is exactly rho m (theta+ - theta*)
    nu2, u2, theta2, _ = _step(box, thermo, U, dt, constant(kappa=0.0))
    w = U[:, 0] * box.lumped_mass
    ke0, ke1 = 0.5 * w @ (u * u).sum(1), 0.5 * w @ (u2 * u2).sum(1)
    heat = w @ (theta2 - theta)
    assert ke1 < ke0
    assert np.all(theta2 >= theta)  # Φ >= 0 node by node
    # energy identity (module docstring): the loss beyond the heat is implicit Euler's
    euler = 0.5 * w @ ((u2 - u) ** 2).sum(1)
    assert ke0 - ke1 - heat == pytest.approx(euler, rel=CG)
    np.testing.assert_array_equal(nu2, nu)


@pytest.mark.parametrize("dt", [1e-3, 1e-1, 10.0])
def test_heating_and_conduction_keep_theta_above_its_initial_minimum(box, thermo, dt):
    # box_mesh has right triangles (non-obtuse), so M/dt + kappa L is an M-matrix and the
    # heat is >= 0: discrete minimum principle.  Allowance: the CG error, 1e-7 of theta
    U, nu, u, theta = _random_state(thermo, box.n_nodes, seed=3)
    _, u2, theta2, _ = _step(box, thermo, U, dt)
    assert theta2.min() >= theta.min() * (1 - CG)
    # with conduction the heat is spread, not lost: sum rho m theta grows by the viscous work
    w = U[:, 0] * box.lumped_mass
    ke_loss = 0.5 * w @ ((u * u).sum(1) - (u2 * u2).sum(1))
    assert 0 < w @ (theta2 - theta) <= ke_loss * (1 + CG)


def test_dirichlet_nodes_keep_their_values(box, thermo):
    U, nu, u, theta = _random_state(thermo, box.n_nodes, seed=4)
    walls = box.boundary_nodes["walls"]
    hot = walls[::3]  # a subset: temperature fixed there only
    _, u2, theta2, _ = _step(box, thermo, U, 0.1, fixed_velocity=walls, fixed_temperature=hot)
    # eliminated symmetrically: exact up to the conserved <-> primitive round trip (ulps)
    np.testing.assert_allclose(u2[walls], u[walls], rtol=0, atol=1e-14 * np.abs(u).max())
    np.testing.assert_allclose(theta2[hot], theta[hot], rtol=1e-14)
    free_t = np.setdiff1d(walls, hot)
    assert np.abs(theta2[free_t] - theta[free_t]).max() > 1e-3  # the others do change
    interior = np.setdiff1d(np.arange(box.n_nodes), walls)
    assert np.abs(u2[interior] - u[interior]).max() > 1e-2


def test_zero_coefficients_return_the_state(box, thermo):
    U, *_ = _random_state(thermo, box.n_nodes, seed=5)
    P = Parabolic(box.basis, thermo, box.lumped_mass, constant(0.0, 0.0, 0.0))
    assert P.step(U, 0.1) is U


@pytest.mark.parametrize("shape", [(), (2,)])
def test_element_gradient_is_exact_on_linear_fields_and_equals_the_explicit_sum(box, shape):
    """The sparse element gradient: exact for linear f, and bitwise the sum Σ_a f(t_a) ∇φ_a."""
    from kinetic_flow.solver.p1_elements import P1Templates

    tpl = P1Templates.from_basis(box.basis)
    x, y = box.basis.mesh.p
    a = np.array([[1.5, -0.5], [0.25, 2.0]])[: (shape[0] if shape else 1)]
    f = (a[:, 0][None] * x[:, None] + a[:, 1][None] * y[:, None] + 3.0).reshape((-1,) + shape)
    G = tpl.element_gradient(f)
    assert G.shape == (tpl.t.shape[1],) + shape + (2,)
    np.testing.assert_allclose(G.reshape(-1, 2), np.broadcast_to(a, (G.shape[0],) + a.shape).reshape(-1, 2)
                               if shape else np.broadcast_to(a[0], (G.shape[0], 2)), rtol=0, atol=1e-12)
    g, t = tpl.grads, tpl.t
    rng = np.random.default_rng(3)
    f = rng.normal(size=f.shape)
    ex = [f[t[k]][..., None] * (g[:, None, k] if shape else g[:, k]) for k in range(3)]
    assert np.array_equal(tpl.element_gradient(f), ex[0] + ex[1] + ex[2])


# -- δ-form (numerics.split = "delta") -------------------------------------------------------

def _jj_walls(box):
    """A Johnson–Jackson wall on the box's walls (so the Robin drag, its dissipation and the
    slip work enter the operator too)."""
    from kinetic_flow.solver.parabolic import JohnsonJacksonWall
    nodes = box.boundary_nodes["walls"]
    return [JohnsonJacksonWall(nodes, box.boundary_weights["walls"], rho_p=1.0, specularity=0.5,
                               restitution=0.9, nu_max=0.8, g0=lambda nu: 1.0 / (1.0 - nu / 0.8))]


def _box_state(thermo, n, seed):
    rng = np.random.default_rng(seed)
    nu, u, theta = rng.uniform(0.1, 0.5, n), rng.normal(size=(n, 2)), rng.uniform(0.5, 1.5, n)
    return thermo.conserved(nu, u, theta)


def test_explicit_rate_is_the_limit_of_the_implicit_step(box, thermo):
    """(P(U, Δt) − U)/Δt → the explicit rate at U as Δt → 0, at first order (implicit Euler's
    error; the kinetic energy's ½ρ|Δu|² is O(Δt²)): the rate is the operator P solves with."""
    U = _box_state(thermo, box.n_nodes, seed=6)
    fixed = box.boundary_nodes["walls"][::4]
    P = Parabolic(box.basis, thermo, box.lumped_mass, constant(), fixed_velocity=fixed,
                  fixed_temperature=fixed, walls=_jj_walls(box))
    rate, _ = P.explicit_rate(U)
    assert np.all(rate[:, 0] == 0) and np.all(rate[fixed] == 0)
    err = []
    for dt in (1e-5, 1e-6):   # the random field is rough: Δt |K|/(ρ m) ~ 1 at Δt ~ 1e-3
        P._last = None
        err.append(np.abs((P.step(U.copy(), dt) - U) / dt - rate).max(0)[1:] / np.abs(rate).max(0)[1:])
    err = np.array(err)
    assert err[0].max() < 2e-2                                      # measured 4.7e-3 .. 8.4e-3
    assert np.all(np.log10(err[0] / err[1]) > 0.9)                  # measured 1.00


@pytest.mark.parametrize("dt", [1e-3, 1e-1, 10.0])
def test_delta_step_keeps_the_state_its_rate_was_taken_at(box, thermo, dt):
    """The δ-form solves for the change from the step's initial state U^n: if the stages left
    U^n as it was (U* = U^n: the state is steady), the step returns it, at any Δt — so a
    steady state of the split step is one of the summed operators, independent of Δt.  The
    Lie step moves the same state (by Δt times the rate, damped)."""
    U = _box_state(thermo, box.n_nodes, seed=7)
    P = Parabolic(box.basis, thermo, box.lumped_mass, constant(), walls=_jj_walls(box))
    _, explicit = P.explicit_rate(U)
    out = P.step(U.copy(), dt, explicit)
    scale = np.abs(U).max(0)
    assert np.abs(out - U).max(0)[1:].max() / scale[3] < CG
    assert np.abs(P.step(U.copy(), dt) - U).max(0)[3] > 1e-3 * scale[3]


def test_delta_step_starts_cg_from_the_initial_state_the_stages_and_the_last_change(box, thermo):
    """δ-form: the CG start is X0 + g s + (Δt/Δt')(δ' − g s') (X0 = U^n, s = X* − X0 the stages'
    change, δ the step's change from X0, g = D_ii/A_ii), with the Dirichlet dofs from U*; at a
    refresh step X0 + g s; after a step of the other form the Lie start (U*); the same step again
    from its own history starts at its answer."""
    U = _box_state(thermo, box.n_nodes, seed=8)
    fixed = box.boundary_nodes["walls"][::3]
    P = Parabolic(box.basis, thermo, box.lumped_mass, constant(), fixed_velocity=fixed,
                  fixed_temperature=fixed, walls=_jj_walls(box))
    _, explicit = P.explicit_rate(U)
    nu, u, theta = thermo.state(U)
    rng = np.random.default_rng(9)
    Ustar = thermo.conserved(nu, u + 0.1 * rng.normal(size=u.shape), theta * rng.uniform(0.9, 1.1, theta.size))
    _, u_s, th_s = thermo.state(Ustar)
    u, u_s = u.reshape(-1), u_s.reshape(-1)
    dt = 1e-3
    P.refresh = True
    _, u1, th1 = thermo.state(P.step(Ustar.copy(), dt, explicit))
    last = P._last
    assert last["form"] == "delta" and last["dt"] == dt
    # (u1, th1 come back through the conserved variables: equal to round-off)
    np.testing.assert_allclose(last["v"][0], u1.reshape(-1) - u, rtol=0, atol=1e-13 * np.abs(u).max())
    np.testing.assert_allclose(last["t"][0], th1 - theta, rtol=0, atol=1e-13 * theta.max())
    np.testing.assert_array_equal(last["v"][1], u_s - u)
    np.testing.assert_array_equal(last["t"][1], th_s - theta)
    fv, ft = P.sys_v.fixed, P.sys_t.fixed
    assert fv.any() and ft.any()
    for key, x, xs, fx in (("v", u, u_s, fv), ("t", theta, th_s, ft)):
        g = rng.uniform(0.0, 1.0, x.size)
        d, s_ = last[key]
        P.refresh = False
        x0 = P._start(last, "delta", key, x, xs, g, 2 * dt)
        np.testing.assert_array_equal(x0[~fx], (x + g * (xs - x) + 2.0 * (d - g * s_))[~fx])
        np.testing.assert_array_equal(x0[fx], xs[fx])
        P.refresh = True
        np.testing.assert_array_equal(P._start(last, "delta", key, x, xs, g, dt)[~fx], (x + g * (xs - x))[~fx])
        P.refresh = False
        # a Lie step after a δ-form one: its own start, U* (no extrapolation across forms)
        np.testing.assert_array_equal(P._start(last, "lie", key, xs, xs, g, dt), xs)
    P._last = last
    n_v, n_t = len(P.sys_v.iters), len(P.sys_t.iters)
    _, u2, th2 = thermo.state(P.step(Ustar.copy(), dt, explicit))
    assert P.sys_v.iters[n_v:] == [0] and P.sys_t.iters[n_t:] == [0]
    assert np.abs(u2 - u1).max() <= CG * np.abs(u1).max() and np.abs(th2 - th1).max() <= CG * th1.max()
