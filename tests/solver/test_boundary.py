"""Boundary conditions as nodal post-processing, addressed by physical-group name."""
import numpy as np
import pytest

from kinetic_flow.solver import kernels
from kinetic_flow.solver.boundary import BOUNDARY_KINDS, BoundarySet

from .helpers import internal_energy, random_states

EPS = np.finfo(float).eps


@pytest.fixture(params=["walls", "disc"])
def wall(request, walls_ops, disc_ops, disk_thermo):
    """(ops, group, random state) on the one-group square or the disc."""
    ops, group = {"walls": (walls_ops, "walls"), "disc": (disc_ops, "rim")}[request.param]
    U, _ = random_states(disk_thermo, ops.n_nodes, seed=5, log_theta=(-4.0, 0.0))
    return ops, group, U


def _others(ops, nodes):
    return np.setdiff1d(np.arange(ops.n_nodes), nodes)


def _ie_close(V, U):
    # the kinetic-energy correction of E is one add of O(E) terms: a few ulps of E
    return np.all(np.abs(internal_energy(V) - internal_energy(U)) <= 16 * EPS * np.abs(U[:, 3]))


def test_slip_removes_the_normal_momentum(wall):
    ops, group, U = wall
    V = BoundarySet.from_spec(ops, {group: "slip"}).apply(U.copy())
    nodes, n = ops.boundary_nodes[group], ops.boundary_normals[group]
    m_old, m_new = U[nodes, 1:3], V[nodes, 1:3]
    scale = np.linalg.norm(m_old, axis=1)
    assert np.all(np.abs((m_new * n).sum(1)) <= 4 * EPS * scale)
    tangent = np.column_stack([-n[:, 1], n[:, 0]])
    np.testing.assert_allclose((m_new * tangent).sum(1), (m_old * tangent).sum(1), rtol=0, atol=4 * EPS * scale.max())
    assert _ie_close(V, U)
    np.testing.assert_array_equal(V[:, 0], U[:, 0])
    other = _others(ops, nodes)
    np.testing.assert_array_equal(V[other], U[other])


def test_slip_is_a_projection(wall):
    ops, group, U = wall
    bcs = BoundarySet.from_spec(ops, {group: "slip"})
    once = bcs.apply(U.copy())
    twice = bcs.apply(once.copy())
    # the first pass leaves a normal residue of a few ulps of the original |m|; the second
    # removes it, so the change is bounded by ulps of the node's original state
    assert np.all(np.abs(twice - once) <= 8 * EPS * np.abs(U).max(1, keepdims=True))


def test_noslip_zeroes_the_momentum_and_keeps_internal_energy(wall):
    ops, group, U = wall
    V = BoundarySet.from_spec(ops, {group: "noslip"}).apply(U.copy())
    nodes = ops.boundary_nodes[group]
    np.testing.assert_array_equal(V[nodes, 1:3], 0.0)
    assert _ie_close(V, U)
    other = _others(ops, nodes)
    np.testing.assert_array_equal(V[other], U[other])


def test_johnson_jackson_wall_is_slip_in_the_hyperbolic_step(wall):
    ops, group, U = wall
    slip = BoundarySet.from_spec(ops, {group: "slip"}).apply(U.copy())
    jj = BoundarySet.from_spec(ops, {group: "johnson_jackson"}).apply(U.copy())
    np.testing.assert_array_equal(jj, slip)


def test_outflow_changes_nothing(wall):
    ops, group, U = wall
    np.testing.assert_array_equal(BoundarySet.from_spec(ops, {group: "outflow"}).apply(U.copy()), U)


def test_inflow_sets_the_state_and_wins_at_corners(box_ops, disk_thermo):
    U, _ = random_states(disk_thermo, box_ops.n_nodes, seed=6)
    inlet = box_ops.boundary_nodes["top"]
    state = disk_thermo.conserved(np.full(len(inlet), 0.05), np.tile([0.0, -2.0], (len(inlet), 1)),
                                  np.full(len(inlet), 1e-3))
    calls = []

    def prescribed(t):
        calls.append(t)
        return state

    # inflow listed first: it must still be applied after the walls (priority), so the
    # corner nodes shared by "top" and "left"/"right" carry the prescribed state
    spec = {"top": ("inflow", {"state": prescribed}), "left": "noslip", "right": "slip", "bottom": "outflow"}
    bcs = BoundarySet.from_spec(box_ops, spec)
    assert list(bcs.conditions)[-1] == "top"
    V = bcs.apply(U.copy(), t=0.25)
    np.testing.assert_array_equal(V[inlet], state)
    assert calls == [0.25]
    corners = np.intersect1d(inlet, np.r_[box_ops.boundary_nodes["left"], box_ops.boundary_nodes["right"]])
    assert len(corners) == 2
    left_only = np.setdiff1d(box_ops.boundary_nodes["left"], inlet)
    np.testing.assert_array_equal(V[left_only, 1:3], 0.0)
    assert bcs.kind("top") == "inflow" and bcs.kind("left") == "noslip"


def test_weak_inflow_leaves_the_nodes_to_the_boundary_flux(box_ops, disk_thermo):
    U, _ = random_states(disk_thermo, box_ops.n_nodes, seed=7)
    inlet = box_ops.boundary_nodes["top"]
    bcs = BoundarySet.from_spec(box_ops, {"top": ("weak_inflow", {"state": lambda t: U[inlet]})})
    np.testing.assert_array_equal(bcs.apply(U.copy()), U)  # no nodal reset
    (weak,) = bcs.weak.values()
    assert list(bcs.weak) == ["top"]  # keyed by physical-group name
    # the flux needs N_i = oint phi_i n ds: (0, w_i) on the top side
    np.testing.assert_allclose(weak.nvec, np.column_stack([np.zeros(len(inlet)), box_ops.boundary_weights["top"]]),
                               atol=1e-15)


def test_from_spec_rejects_a_missing_physical_group(walls_ops):
    with pytest.raises(ValueError, match=r"physical group 'inlet' missing.*walls"):
        BoundarySet.from_spec(walls_ops, {"walls": "slip", "inlet": "outflow"})


def test_from_spec_rejects_an_unknown_kind(walls_ops):
    with pytest.raises(ValueError, match=r"boundary 'walls': unknown kind 'sticky'") as info:
        BoundarySet.from_spec(walls_ops, {"walls": "sticky"})
    for known in ("inflow", "noslip", "slip"):  # the message lists the registry
        assert known in str(info.value)
    assert set(BOUNDARY_KINDS) >= {"inflow", "outflow", "slip", "noslip", "johnson_jackson"}


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "numpy"])
def test_weak_inflow_flux_matches_the_two_bound_formula(compiled):
    """The weak inlet flux with one shared star-pressure bound (and the cached exterior state)
    equals the textbook construction with two separate guaranteed bounds: λ_max of (U_i, U_ext)
    and the slowest-wave lower bound of the mirrored problem (U_ext, U_i) — to round-off; with
    the compiled bound (kernels_riemann.star_bounds) and with the NumPy one."""
    from kinetic_flow.scene import load_scene
    from kinetic_flow.solver import kernels
    from kinetic_flow.solver.riemann import lambda_max, star_pressure_upper_bound
    from kinetic_flow.solver.setup import build_problem
    from pathlib import Path

    pb = build_problem(load_scene(Path(__file__).resolve().parents[1] / "data" / "tiny.toml"))
    sim, th = pb.sim, pb.thermo
    for _ in range(30):          # a developed state: the inlet nodes differ from the exterior
        sim.step()
    hyp = sim.hyperbolic
    (bc,) = hyp.weak_boundaries.values()
    for _ in range(2):           # the second call uses the cached exterior state
        with kernels.use_numba(compiled):
            data = hyp.prepare(sim.U)
        got = bc.last_flux.copy()
    U, i = sim.U, bc.nodes
    nu, u, theta, p = data.prim
    Ue = bc.state(hyp.t_stage)
    pe = th.primitive(Ue)
    Fxe, Fye = hyp.flux(Ue, pe)
    N = bc.nvec
    Nn = np.hypot(N[:, 0], N[:, 1])
    n = N / Nn[:, None]
    ui, ue = (u[i] * n).sum(1), (pe[1] * n).sum(1)
    gam = np.minimum(th.gamma_eff(nu[i], theta[i], p[i]), th.gamma_eff(pe[0], pe[2], pe[3]))
    lam = lambda_max(U[i, 0], ui, p[i], Ue[:, 0], ue, pe[3], gam)
    c_i = np.sqrt(th.sound_speed2(nu[i], theta[i], p[i] - th.pf(nu[i])))
    c_e = np.sqrt(th.sound_speed2(pe[0], pe[2], pe[3] - th.pf(pe[0])))
    lam = np.maximum(lam, np.maximum(c_i - ui, ue + c_e))
    p_hat = star_pressure_upper_bound(Ue[:, 0], -ue, pe[3], U[i, 0], -ui, p[i], gam)   # mirrored
    a_e = np.sqrt(gam * pe[3] / Ue[:, 0])
    inward = -ue - a_e * np.sqrt(1 + (gam + 1) / (2 * gam) * np.maximum(p_hat - pe[3], 0) / pe[3]) >= 0
    FiN = data.Fx[i] * N[:, :1] + data.Fy[i] * N[:, 1:]
    FeN = Fxe * N[:, :1] + Fye * N[:, 1:]
    Fhat = np.where(inward[:, None], FeN, 0.5 * (FiN + FeN) - 0.5 * (lam * Nn)[:, None] * (Ue - U[i]))
    np.testing.assert_allclose(got, -Fhat, rtol=1e-12, atol=1e-12 * np.abs(Fhat).max())


@pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("kind", ["slip", "noslip", "johnson_jackson"])
def test_compiled_walls_are_numpy_bitwise(wall, kind):
    """The compiled wall post-processing (boundary._wall) gives the NumPy path's bits; a group
    with a repeated node (where a fancy-index update applies once) keeps the NumPy path."""
    ops, group, U = wall
    nodes, normals = ops.boundary_nodes[group], ops.boundary_normals[group]
    bc = BOUNDARY_KINDS[kind](nodes, normals)
    with kernels.use_numba(False):
        ref = bc.apply(U.copy(), 0.0)
    with kernels.use_numba(True):
        got = bc.apply(U.copy(), 0.0)
    assert bc.nodes_distinct and bc._wall_arrays   # the compiled path ran
    np.testing.assert_array_equal(got.view(np.int64), ref.view(np.int64))
    twice = BOUNDARY_KINDS[kind](np.r_[nodes, nodes[:1]], np.r_[normals, normals[:1]])
    with kernels.use_numba(False):
        ref = twice.apply(U.copy(), 0.0)
    with kernels.use_numba(True):
        got = twice.apply(U.copy(), 0.0)
    assert not twice.nodes_distinct and twice._wall_arrays == ()
    np.testing.assert_array_equal(got, ref)


@pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")
def test_compiled_weak_inflow_terms_are_numpy_bitwise():
    """kernels_riemann.weak_inflow_terms (used when the stage's (γ_Z, c) are known) adds the same
    bits to the rate and d_ii as the NumPy body of Hyperbolic._weak_flux, on a developed state."""
    from pathlib import Path

    from kinetic_flow.scene import load_scene
    from kinetic_flow.solver.setup import build_problem

    pb = build_problem(load_scene(Path(__file__).resolve().parents[1] / "data" / "tiny.toml"))
    sim = pb.sim
    for _ in range(30):
        sim.step()
    hyp = sim.hyperbolic
    (bc,) = hyp.weak_boundaries.values()
    U = sim.U
    with kernels.use_numba(True):
        prim, waves = hyp.primitive_waves(U)
        Fx, Fy = hyp.flux(U, prim)
        rng = np.random.default_rng(2)
        rhs0, dsum0 = rng.normal(size=U.shape), rng.random(U.shape[0])
        out = {}
        for key, w in (("compiled", waves), ("numpy", None)):
            rhs, dsum = rhs0.copy(), dsum0.copy()
            hyp._weak_flux(bc, U, prim, Fx, Fy, rhs, dsum, w)
            out[key] = rhs, dsum, bc.last_flux.copy()
    assert bc.nodes_distinct
    for a, b in zip(out["compiled"], out["numpy"]):
        np.testing.assert_array_equal(a.view(np.int64), b.view(np.int64))
    assert not np.array_equal(out["numpy"][0], rhs0)   # the term is not zero
