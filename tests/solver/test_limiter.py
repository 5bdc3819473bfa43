"""Convex limiting (order=2): accuracy, invariant domain, conservation.

Meshes are strips one or two cells high.  The smooth test uses a "crossed"
strip (every cell split into four triangles at its centre): on the
one-diagonal tensor strip every node is a wall node whose lumped P1 stencil
is biased (1/3 backward + 2/3 forward difference), and there even the pure
Galerkin scheme is only first order for a 1D profile.
"""
from __future__ import annotations

import numpy as np
import pytest
from skfem import MeshTri

from kinetic_flow.solver.boundary import BoundarySet
from kinetic_flow.solver.hyperbolic import Hyperbolic
from kinetic_flow.solver.operators import build_operators
from kinetic_flow.solver.simulation import Simulation
from kinetic_flow.solver.thermo import Thermo
from kinetic_flow.verification.exact import riemann_exact


def ideal_gas(gamma):
    return Thermo.build(rho_p=1.0, pk=lambda nu, t: nu * t, dpk_dnu=lambda nu, t: t,
                        dpk_dtheta=lambda nu, t: nu, cv=1.0 / (gamma - 1.0))


def tensor_strip(N, H, ny):
    """The Sod strip of /tmp/sod.py: [0, 1] × [0, H], walls top/bottom, outflow at the ends."""
    m = MeshTri.init_tensor(np.linspace(0, 1, N + 1), np.linspace(0, H, ny + 1))
    return m.with_boundaries({"walls": lambda x: np.isclose(x[1], 0) | np.isclose(x[1], H),
                              "outlet": lambda x: np.isclose(x[0], 0) | np.isclose(x[0], 1)})


def crossed_strip(N):
    """[0, 1] × [0, 1/N], N cells each split into four triangles at the centre."""
    H = 1.0 / N
    x = np.linspace(0, 1, N + 1)
    xc = 0.5 * (x[1:] + x[:-1])
    p = np.hstack([np.vstack([x, 0 * x]), np.vstack([x, 0 * x + H]), np.vstack([xc, 0 * xc + H / 2])])
    k = np.arange(N)
    b0, b1, t0, t1, c = k, k + 1, N + 1 + k, N + 2 + k, 2 * (N + 1) + k
    t = np.hstack([np.vstack([b0, b1, c]), np.vstack([b1, t1, c]), np.vstack([t1, t0, c]),
                   np.vstack([t0, b0, c])])
    return MeshTri(p, t).with_boundaries({
        "walls": lambda x: np.isclose(x[1], 0) | np.isclose(x[1], H),
        "outlet": lambda x: np.isclose(x[0], 0) | np.isclose(x[0], 1)})


def simulate(mesh, thermo, U0_fn, T, order, spec, limiter_options=None, hook=None, cfl=0.9):
    ops = build_operators(mesh)
    U = U0_fn(mesh.p[0], mesh.p[1])
    sim = Simulation(Hyperbolic(ops, thermo, order=order, limiter_options=limiter_options),
                     BoundarySet.from_spec(ops, spec), U, cfl=cfl, stage_hook=hook)
    sim.run_until(T)
    return ops, sim


def l1(ops, a, b):
    m = ops.lumped_mass
    return float(np.sum(m * np.abs(a - b)) / m.sum())


def rates(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


# -- Riemann problems on the strip ------------------------------------------
def riemann_run(N, gamma, left, right, x0, T, order, ny=1, H=None, hook=None, high_order="gradient"):
    th = ideal_gas(gamma)
    mesh = tensor_strip(N, 1.0 / N if H is None else H, ny)

    def U0(x, y):
        L = x < x0
        rho, u, p = (np.where(L, a, b) for a, b in zip(left, right))
        return th.conserved(rho, np.column_stack([u, 0 * u]), p / rho)

    ops, sim = simulate(mesh, th, U0, T, order, {"walls": "slip", "outlet": "outflow"}, hook=hook,
                        limiter_options=dict(high_order=high_order))
    rho_exact, _, _ = riemann_exact((mesh.p[0] - x0) / T, left, right, gamma)
    return l1(ops, sim.U[:, 0], rho_exact), sim, th


SOD = dict(gamma=1.4, left=(1.0, 0.0, 1.0), right=(0.125, 0.0, 0.1), x0=0.5, T=0.2)


def sod_errors(order, Ns):
    return [riemann_run(N, order=order, ny=2, H=0.02, **SOD)[0] for N in Ns]


def test_sod_order2_more_accurate_and_converges():
    Ns = (50, 100, 200)
    e1, e2 = sod_errors(1, Ns), sod_errors(2, Ns)
    # measured: order 1 4.25e-2, 2.74e-2, 1.72e-2; order 2 2.15e-2, 1.10e-2, 5.64e-3
    assert all(b < 0.6 * a for a, b in zip(e1, e2)), (e1, e2)
    assert np.all(rates(e2) >= 0.7), rates(e2)     # measured 0.96, 0.97


@pytest.mark.slow
def test_sod_four_refinements():
    e2 = sod_errors(2, (50, 100, 200, 400))
    r = rates(e2)                                   # measured 0.96, 0.97, 0.78
    assert np.all(r >= 0.7), r
    assert np.log2(e2[0] / e2[-1]) / 3 >= 0.8       # measured 0.90


# -- smooth density wave ----------------------------------------------------
def bump(x):
    s = np.clip((x - 0.1) / 0.5, 0.0, 1.0)
    return 1.0 + 0.5 * np.sin(np.pi * s) ** 6


def smooth_errors(order, Ns, mesh_fn=crossed_strip, T=0.1, limiter_options=None):
    """Density bump advected at u = 1, p = 1 (exact: translation); boundaries see a constant state."""
    th = ideal_gas(1.4)

    def U0(x, y):
        rho = bump(x)
        return th.conserved(rho, np.column_stack([np.ones_like(x), 0 * x]), 1.0 / rho)

    out = []
    for N in Ns:
        mesh = mesh_fn(N)
        ops, sim = simulate(mesh, th, U0, T, order, {"walls": "slip", "outlet": "outflow"},
                            limiter_options=limiter_options)
        out.append(l1(ops, sim.U[:, 0], bump(mesh.p[0] - T)))
    return out


def test_smooth_wave_second_order():
    Ns = (50, 100, 200)
    r1, r2 = rates(smooth_errors(1, Ns)), rates(smooth_errors(2, Ns))
    # measured: order 1 0.80, 0.88 (errors 2.4e-2 ... 7.4e-3); order 2 1.85, 1.98 (3.3e-3 ... 2.3e-4)
    assert np.all((r1 > 0.6) & (r1 < 1.2)), r1
    assert r2[-1] >= 1.8 and np.all(r2 >= 1.6), r2


def perturbed_crossed_strip(N, amplitude=0.3, seed=1):
    m = crossed_strip(N)
    dx = np.r_[0.0, np.random.default_rng(seed).uniform(-amplitude, amplitude, N - 1) / N, 0.0]
    xn = np.linspace(0, 1, N + 1) + dx
    p = m.p.copy()
    p[0, :N + 1], p[0, N + 1:2 * N + 2], p[0, 2 * N + 2:] = xn, xn, 0.5 * (xn[1:] + xn[:-1])
    H = 1.0 / N
    return MeshTri(p, m.t).with_boundaries({
        "walls": lambda x: np.isclose(x[1], 0) | np.isclose(x[1], H),
        "outlet": lambda x: np.isclose(x[0], 0) | np.isclose(x[0], 1)})


@pytest.mark.slow
@pytest.mark.parametrize("mass_correction", [False, True])
def test_smooth_wave_nonuniform_mesh(mass_correction):
    """Columns moved by up to ±30 % of h: measured rates 1.51, 1.92, 2.03 (lumped) and
    1.97, 2.05, 2.08 with the mass correction (errors about 30 % smaller)."""
    e = smooth_errors(2, (50, 100, 200, 400), mesh_fn=perturbed_crossed_strip,
                      limiter_options=dict(mass_correction=mass_correction))
    assert np.all(rates(e)[1:] >= 1.8), rates(e)


# -- invariant domain -------------------------------------------------------
class Extremes:
    """Stage hook recording min ρ and min ρε over every stage."""

    def __init__(self, thermo):
        self.thermo, self.rho, self.rho_e, self.n = thermo, np.inf, np.inf, 0

    def __call__(self, U):
        rho = U[:, 0]
        rho_e = U[:, 3] - 0.5 * (U[:, 1] ** 2 + U[:, 2] ** 2) / rho
        self.rho, self.rho_e = min(self.rho, rho.min()), min(self.rho_e, rho_e.min())
        self.n += 1


@pytest.mark.parametrize("high_order", ["gradient", "indicator"])
@pytest.mark.parametrize("case", [
    # Leblanc (γ = 5/3): density ratio 1e3, pressure ratio 1e9
    dict(gamma=5 / 3, left=(1.0, 0.0, 2 / 3 * 0.1), right=(1e-3, 0.0, 2 / 3 * 1e-10), x0=0.33, T=0.5),
    # 123 problem (Toro): two strong rarefactions, near vacuum in the middle
    dict(gamma=1.4, left=(1.0, -2.0, 0.4), right=(1.0, 2.0, 0.4), x0=0.5, T=0.15),
])
def test_positivity_every_stage(case, high_order):
    th = ideal_gas(case["gamma"])
    hook = Extremes(th)
    err2, sim, _ = riemann_run(100, order=2, hook=hook, high_order=high_order, **case)
    assert hook.n >= 3 * sim.steps
    assert hook.rho > 0 and hook.rho_e > 0, (hook.rho, hook.rho_e)
    # Leblanc: both minima are at t = 0, and the bar states of its fan keep ρ >= ρ0 and the
    # specific entropy q >= q0.  The limiter's bounds are relaxed by r_i (<= 0.063 here), so
    # the guarantee is ρ >= (1 - r) ρ0 and q >= (1 - r) q0, i.e. ρε = c_v q ρ^γ >= (1 - r)^(1+γ) ρε0.
    # The 123 problem's rarefactions go far below the data (the "> 0.01" alternatives).
    # Measured on Leblanc: no undershoot with the indicator; with the gradient viscosity
    # ρ 1.5e-10 and ρε 8.2 % below the data (inside the 16 % the relaxation allows).
    rho0 = min(case["left"][0], case["right"][0])
    rho_e0 = min(case["left"][2], case["right"][2]) / (case["gamma"] - 1)
    r = sim.hyperbolic.limiter.r.max()
    assert hook.rho >= rho0 * (1 - r) or hook.rho > 0.01
    assert hook.rho_e >= rho_e0 * (1 - r) ** (1 + case["gamma"]) or hook.rho_e > 0.01
    err1 = riemann_run(100, order=1, **case)[0]
    assert err2 < err1        # measured: Leblanc 7.6e-3 vs 1.37e-2, 123: 1.9e-2 vs 4.2e-2


def test_vacuum_generation_stays_positive():
    """u = ∓5, p = 0.4: the exact solution has a vacuum (2c/(γ−1) < 10)."""
    th = ideal_gas(1.4)
    hook = Extremes(th)
    mesh = tensor_strip(100, 0.01, 1)

    def U0(x, y):
        u = np.where(x < 0.5, -5.0, 5.0)
        return th.conserved(np.ones_like(x), np.column_stack([u, 0 * u]), np.full_like(x, 0.4))

    simulate(mesh, th, U0, 0.05, 2, {"walls": "slip", "outlet": "outflow"}, hook=hook)
    assert hook.rho > 0 and hook.rho_e > 0


# -- conservation -----------------------------------------------------------
def box_blast(n=21, order=2, steps=40, limiter_options=None):
    th = ideal_gas(1.4)
    m = MeshTri.init_tensor(np.linspace(0, 1, n), np.linspace(0, 1, n)).with_boundaries(
        {"box": lambda x: np.isclose(x[0], 0) | np.isclose(x[0], 1) | np.isclose(x[1], 0) | np.isclose(x[1], 1)})
    ops = build_operators(m)
    x, y = m.p
    r = np.hypot(x - 0.4, y - 0.45)
    rho = np.where(r < 0.2, 1.0, 0.125)
    p = np.where(r < 0.2, 1.0, 0.1)
    U = th.conserved(rho, np.column_stack([0.2 * np.sin(3 * y), 0 * x]), p / rho)
    limited = []
    sim = Simulation(Hyperbolic(ops, th, order=order, limiter_options=limiter_options),
                     BoundarySet.from_spec(ops, {"box": "slip"}), U, cfl=0.9)
    sim.stage_hook = lambda U: limited.append(float(np.mean(sim.hyperbolic.limiter.last_l < 1)))
    mass0 = float(ops.lumped_mass @ sim.U[:, 0])
    for _ in range(steps):
        sim.step()
    return ops, sim, mass0, limited


@pytest.mark.parametrize("mass_correction", [False, True])
def test_mass_conserved_in_closed_box(mass_correction):
    ops, sim, mass0, limited = box_blast(limiter_options=dict(mass_correction=mass_correction))
    mass = float(ops.lumped_mass @ sim.U[:, 0])
    assert abs(mass / mass0 - 1) < 1e-13
    assert max(limited) > 0      # the limiter was active


def test_limited_update_inside_bounds_symmetric_and_conservative():
    """One stage on a rough state: every node's convex part lies inside its (strict) bounds."""
    ops, sim, _, _ = box_blast(steps=3)
    hyp = Hyperbolic(ops, sim.hyperbolic.thermo, order=2,
                     limiter_options=dict(relaxation=0.0, density_relaxation=0.0))
    lim, U = hyp.limiter, sim.U
    data = hyp.prepare(U)
    dt = 0.9 * data.tau
    Unew = hyp.update(U, dt, data)
    l = lim.last_l
    assert np.all((l >= 0) & (l <= 1)) and np.array_equal(l, l[lim.tr]) and l.min() < 1
    # conservation of the antidiffusive correction (any boundary conditions)
    corr = ops.lumped_mass @ (Unew - (U + dt * data.rate))
    assert np.all(np.abs(corr) <= 1e-13 * (ops.lumped_mass @ np.abs(U)))
    rho_min, rho_max, q_min = lim.bounds(np.ascontiguousarray(U.T), data)
    V = (Unew + (dt / ops.lumped_mass)[:, None] * (data.Fx * lim.csum[0][:, None]
                                                     + data.Fy * lim.csum[1][:, None])).T
    tol = 1e-12
    assert np.all(V[0] >= rho_min * (1 - tol)) and np.all(V[0] <= rho_max * (1 + tol))
    assert np.all(lim.q(V) >= q_min * (1 - 1e-10))


def test_limit_is_nearly_maximal():
    """limit(): each returned l is feasible and (unless 1) a slightly larger l is not."""
    ops, sim, _, _ = box_blast(n=11, steps=0)
    lim = Hyperbolic(ops, sim.hyperbolic.thermo, order=2).limiter
    rng = np.random.default_rng(3)
    n, k = ops.n_nodes, lim.oi.size
    th = lim.thermo
    V = np.ascontiguousarray(th.conserved(rng.uniform(0.5, 1.5, n), rng.normal(0, 0.5, (n, 2)),
                                          rng.uniform(0.5, 2.0, n)).T)
    P = np.vstack([rng.normal(0, 0.3, k), rng.normal(0, 0.5, (2, k)), rng.normal(0, 1.0, k)])
    bounds = (0.9 * V[0], 1.1 * V[0], 0.8 * lim.q(V))
    t = lim.limit(V, P, bounds)
    i = lim.oi

    def feasible(s):
        X = V[:, i] + s * P
        return ((X[0] >= bounds[0][i] * (1 - 1e-12)) & (X[0] <= bounds[1][i] * (1 + 1e-12))
                & (lim._psi(X, bounds[2][i]) >= -1e-12 * np.abs(X[3])))

    assert np.all(feasible(t))
    lim_pairs = t < 1
    assert 0.05 < lim_pairs.mean() < 0.95
    assert not np.any(feasible(np.minimum(t * (1 + 2e-3) + 1e-9, 1.0))[lim_pairs])


def test_quadratic_psi_is_bracketed_in_one_sweep(monkeypatch):
    """With ρ constant along the ray Ψ(t) is a concave quadratic: one sweep brackets its root within
    1e-3 (the quadratic model's root, limiter_rays Notes); secant and Newton alone do not."""
    from kinetic_flow.solver import limiter_rays

    ops, sim, _, _ = box_blast(n=11, steps=0)
    lim = Hyperbolic(ops, sim.hyperbolic.thermo, order=2, limiter_options=dict(newton_steps=1)).limiter
    rng = np.random.default_rng(5)
    n, k = ops.n_nodes, lim.oi.size
    th = lim.thermo
    V = np.ascontiguousarray(th.conserved(rng.uniform(0.5, 1.5, n), rng.normal(0, 0.5, (n, 2)),
                                          rng.uniform(0.5, 2.0, n)).T)
    P = np.vstack([np.zeros(k), rng.normal(0, 0.5, (2, k)), rng.normal(0, 1.0, k)])   # ρ fixed on the ray
    bounds = (0.5 * V[0], 2.0 * V[0], 0.8 * lim.q(V))
    i = lim.oi
    rho, m, E, q = V[0, i], V[1:3, i], V[3, i], bounds[2][i]
    # Ψ(t) = a t² + b t + c exactly (ρ^γ_s is a constant), c = Ψ(0) > 0, a < 0: its positive root
    a = -0.5 * (P[1] ** 2 + P[2] ** 2) / rho / th.cv
    b = (P[3] - (m[0] * P[1] + m[1] * P[2]) / rho) / th.cv
    c = lim._psi(V[:, i], q)
    assert np.all(c > 0) and np.all(a < 0)
    root = 2 * c / (-b + np.sqrt(b * b - 4 * a * c))
    exact = np.minimum(root, 1.0)
    lim_pairs = root < 1.0
    assert 0.05 < lim_pairs.mean() < 0.95
    t = lim.limit(V, P, bounds)
    assert np.all(t <= exact * (1 + 1e-12))
    assert np.all(t[lim_pairs] >= exact[lim_pairs] * (1 - 1e-3))
    # without the model (its candidates NaN: secant and Newton only) one sweep leaves most brackets open
    monkeypatch.setattr(limiter_rays, "QUAD_HALF", np.nan)
    t_old = lim.limit(V, P, bounds)
    assert np.all(t_old <= exact * (1 + 1e-12))
    assert np.mean(t_old[lim_pairs] < exact[lim_pairs] * (1 - 1e-3)) > 0.9   # 0.975 of 243 pairs here


def test_order1_unchanged_and_order_validated():
    ops, sim, _, _ = box_blast(n=11, steps=0)
    hyp = Hyperbolic(ops, sim.hyperbolic.thermo)
    data = hyp.prepare(sim.U)
    assert hyp.limiter is None
    np.testing.assert_array_equal(hyp.update(sim.U, 0.5 * data.tau, data), sim.U + 0.5 * data.tau * data.rate)
    with pytest.raises(ValueError, match="order"):
        Hyperbolic(ops, sim.hyperbolic.thermo, order=3)


# -- granular EOS with the frictional (dense) pressure ------------------------
def granular_collision(N, order, nu0=0.45, v=2.0, T=0.05, L=0.1):
    """Two granular streams colliding head-on in a closed strip: compaction into the frictional
    regime (ν up to about 0.60 with onset 0.5 and ν_max = 0.63)."""
    from kinetic_flow.closures import get_closure
    from kinetic_flow.solver.setup import thermo_for
    closure = get_closure("disk", rho_p=2500.0, d=1e-3, restitution=0.9, nu_rcp=0.82,
                          frictional="johnson_jackson", frictional_params={"nu_min": 0.5})
    th = thermo_for(closure, 2500.0)
    H = L / N
    m = MeshTri.init_tensor(np.linspace(0, L, N + 1), np.linspace(0, H, 2)).with_boundaries(
        {"box": lambda x: np.isclose(x[0], 0) | np.isclose(x[0], L) | np.isclose(x[1], 0) | np.isclose(x[1], H)})
    seen = dict(nu=0.0, theta=np.inf)

    def hook(U):
        nu, _, theta, _ = th.primitive(U)
        seen["nu"], seen["theta"] = max(seen["nu"], nu.max()), min(seen["theta"], theta.min())

    def U0(x, y):
        u = np.where(x < L / 2, v, -v) * np.tanh(x / (3 * H)) * np.tanh((L - x) / (3 * H))
        return th.conserved(np.full_like(x, nu0), np.column_stack([u, 0 * u]), np.full_like(x, 1e-4))

    ops, sim = simulate(m, th, U0, T, order, {"box": "slip"}, hook=hook)
    return th, seen, sim


@pytest.mark.slow
def test_granular_compaction_stays_admissible():
    th, seen, sim = granular_collision(100, 2)
    assert th.nu_onset < seen["nu"] < th.nu_max and seen["theta"] > 0


def _stage_rate(hyp, U, data, dt):
    """(update(U, dt) − U) / dt and l of one stage (dt a scalar or one value per node)."""
    out = hyp.update(U, dt, data)
    return (out - U) / (dt[:, None] if np.ndim(dt) else dt), hyp.limiter.last_l


@pytest.mark.parametrize("local", [False, True])
def test_virtual_stage_makes_the_limiting_step_free(local):
    """limiter_cfl κ = 0.5: stages of 0.5 and 0.2 of the IDP bound apply the same limited rate (to
    round-off); without it (κ = 0) the rate and l move with the step.  So with κ the steady states
    (rate = 0) do not depend on the CFL number up to κ.

    Measured on this state (global / local steps): κ = 0 rates differ by 1.2e-2 / 2.2e-2 of their
    largest entry, l by 0.16 / 0.31; κ = 0.5 rates by 8e-15 / 4e-15, l identical (smallest l 0.69,
    0.3 % of the pairs limited)."""
    ops, sim, _, _ = box_blast(steps=3)
    U = sim.U
    diffs = {}
    for kappa in (0.0, 0.5):
        hyp = Hyperbolic(ops, sim.hyperbolic.thermo, order=2, limiter_options=dict(limiter_cfl=kappa))
        data = hyp.prepare(U)
        bound = ops.lumped_mass / (2.0 * data.dsum) if local else data.tau
        (r5, l5), (r2, l2) = (_stage_rate(hyp, U, data, f * bound) for f in (0.5, 0.2))
        diffs[kappa] = (np.max(np.abs(r5 - r2)) / np.max(np.abs(r2)), np.max(np.abs(l5 - l2)), l5.min())
    assert diffs[0.0][0] > 5e-3 and diffs[0.0][1] > 0.1
    assert diffs[0.5][0] < 1e-12 and diffs[0.5][1] == 0.0 and diffs[0.5][2] < 0.9


def test_virtual_stage_inside_bounds_conservative_and_plain_above_kappa():
    """κ = 0.5, a global step of 0.2 of τ_max: every node's convex part inside its strict bounds, the
    correction conservative (θ_i τ_i = Δt, l symmetric).  And a step longer than κ of a node's own
    bound is the plain update there: with κ below 0.9 τ_max / bound_i at every node, the stage of
    0.9 τ_max equals the plain one to round-off."""
    ops, sim, _, _ = box_blast(steps=3)
    th = sim.hyperbolic.thermo
    hyp = Hyperbolic(ops, th, order=2, limiter_options=dict(relaxation=0.0, density_relaxation=0.0,
                                                            limiter_cfl=0.5))
    lim, U = hyp.limiter, sim.U
    data = hyp.prepare(U)
    dt = 0.2 * data.tau
    Unew = hyp.update(U, dt, data)
    l = lim.last_l
    assert np.array_equal(l, l[lim.tr]) and l.min() < 1
    corr = ops.lumped_mass @ (Unew - (U + dt * data.rate))
    assert np.all(np.abs(corr) <= 1e-13 * (ops.lumped_mass @ np.abs(U)))
    rho_min, rho_max, q_min = lim.bounds(np.ascontiguousarray(U.T), data)
    V = (Unew + (dt / ops.lumped_mass)[:, None] * (data.Fx * lim.csum[0][:, None]
                                                     + data.Fy * lim.csum[1][:, None])).T
    assert np.all(V[0] >= rho_min * (1 - 1e-12)) and np.all(V[0] <= rho_max * (1 + 1e-12))
    assert np.all(lim.q(V) >= q_min * (1 - 1e-10))
    bound = ops.lumped_mass / (2.0 * data.dsum)
    kappa = 0.5 * float(np.min(0.9 * data.tau / bound))
    plain = Hyperbolic(ops, th, order=2).update(U, 0.9 * data.tau, data)
    above = Hyperbolic(ops, th, order=2, limiter_options=dict(limiter_cfl=kappa)).update(U, 0.9 * data.tau, data)
    np.testing.assert_allclose(above, plain, rtol=1e-13, atol=1e-13 * np.abs(U).max())


def test_limiter_cfl_validated():
    ops, sim, _, _ = box_blast(n=7, steps=0)
    for bad in (-0.1, 1.5):
        with pytest.raises(ValueError, match="numerics.limiter_cfl"):
            Hyperbolic(ops, sim.hyperbolic.thermo, order=2, limiter_options=dict(limiter_cfl=bad))


def test_scene_sets_limiter_cfl(tmp_path, monkeypatch):
    """numerics.limiter_cfl reaches the limiter of a built scene (default 0.9 since 0.10.0; 0: the plain stage)."""
    from pathlib import Path

    from kinetic_flow.scene import load_scene
    from kinetic_flow.solver.setup import build_problem
    monkeypatch.setenv("KINETIC_FLOW_MESH_DIR", str(tmp_path))
    scene = load_scene(Path(__file__).parents[1] / "data" / "tiny.toml")
    assert scene.numerics.limiter_cfl == 0.9
    lims = {k: build_problem(scene.with_(**{"numerics.limiter_cfl": k})).sim.hyperbolic.limiter
            for k in (0.0, 0.75)}
    assert {k: lim.limiter_cfl for k, lim in lims.items()} == {0.0: 0.0, 0.75: 0.75}
