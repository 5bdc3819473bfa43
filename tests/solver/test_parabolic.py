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


def test_amg_preconditioned_solve_is_reproducible_bit_for_bit():
    """Two hierarchies of one matrix, built with different global random states, precondition
    CG identically (pyamg's default Jacobi weighting draws a random vector; see amg_hierarchy)."""
    import pyamg
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from kinetic_flow.solver.parabolic import amg_hierarchy

    A = (pyamg.gallery.poisson((60, 60), format="csr") * 1e3 + 1e-2 * sp.eye(3600)).tocsr()
    b = np.random.default_rng(3).standard_normal(3600)
    xs = []
    for seed in (1, 2):
        np.random.seed(seed)
        ml = amg_hierarchy(A)
        xs.append(spla.cg(A, b, rtol=1e-9, atol=0.0, M=ml.aspreconditioner(), maxiter=200)[0])
    np.testing.assert_array_equal(xs[0], xs[1])
    # the default weighting does depend on the random state (what the local weighting avoids)
    ys = []
    for seed in (1, 2):
        np.random.seed(seed)
        ml = pyamg.smoothed_aggregation_solver(A, symmetry="hermitian", max_coarse=200)
        ys.append(spla.cg(A, b, rtol=1e-9, atol=0.0, M=ml.aspreconditioner(), maxiter=200)[0])
    assert not np.array_equal(ys[0], ys[1])


def _poisson_system(**kw):
    import pyamg
    import scipy.sparse as sp

    from kinetic_flow.solver.p1_elements import element_pattern
    from kinetic_flow.solver.parabolic import _System

    A = (pyamg.gallery.poisson((40, 40), format="csr") * 1e2 + sp.eye(1600)).tocsr()
    coo = A.tocoo()
    ip, ic, _, r = element_pattern(coo.row, coo.col, 1600)
    return A, _System(1600, ip, ic, r, np.zeros(1600, bool), **kw)


@pytest.mark.parametrize("case", ["never", "window", "spike"])
def test_jacobi_cg_hands_over_to_amg_when_its_solves_are_too_slow(case):
    """``_System`` keeps Jacobi-PCG while its solves need ≤ ``jacobi_limit`` iterations on
    average over ``jacobi_window`` solves, or switches at once after one solve above
    ``jacobi_spike`` × the limit; only later solves use AMG.  All reach the answer to the CG
    tolerance."""
    import scipy.sparse as sp
    kw = {"never": dict(jacobi_limit=10_000),
          "window": dict(jacobi_limit=5, jacobi_window=3, jacobi_spike=1e9),
          "spike": dict(jacobi_limit=5, jacobi_window=1000, jacobi_spike=2.0)}[case]
    A, sys_ = _poisson_system(**kw)
    b = np.random.default_rng(5).standard_normal(1600)
    xs, amg = [], []
    for _ in range(4):
        xs.append(sys_.solve(A.copy(), b, np.zeros(1600), np.zeros(1600)))
        amg.append(sys_.use_amg)
    n_jacobi = sys_.iters[0]
    assert n_jacobi > 10                        # more than twice the small limit
    if case == "never":
        assert amg == [False] * 4 and sys_.iters == [n_jacobi] * 4
    elif case == "window":                      # the third solve fills the window: mean > 5
        assert amg == [False, False, True, True] and sys_.iters[:3] == [n_jacobi] * 3
        assert sys_.iters[3] < n_jacobi         # the fourth solve is AMG's: fewer iterations
    else:                                       # the first solve is above 2 x 5
        assert amg == [True] * 4 and sys_.iters[1] < n_jacobi
    x = sp.linalg.spsolve(A.tocsc(), b)
    for y in xs:
        assert np.linalg.norm(y - x) <= 1e-7 * np.linalg.norm(x)


def test_a_slow_refresh_solve_among_fast_ones_does_not_switch():
    """The n = 0.75 pattern of 0.7.0's runs: every 20th solve (a refresh step, no extrapolated
    guess) takes 121–123 iterations, the others about 30; the window's mean stays below 120."""
    _, sys_ = _poisson_system()
    counts = ([123] + [30] * 19) * 3
    for k, c in enumerate(counts):
        sys_.iters.append(c)
        assert not sys_._jacobi_too_slow(c), k
    sys_.iters[:] = [130] * 19
    sys_.iters.append(130)
    assert sys_._jacobi_too_slow(130)          # slow on average: switch
    sys_.iters[:] = [1]
    assert sys_._jacobi_too_slow(481)           # one solve above 4 x 120: switch at once


def test_elimination_product_is_the_full_product_bit_for_bit():
    """_System.fixed_product (the Dirichlet columns' entries only) gives the bits of A @ x_f
    with x_f zero off the fixed dofs, and the system knows where its diagonal sits."""
    import scipy.sparse as sp
    import skfem

    from kinetic_flow.solver.p1_elements import element_pattern
    from kinetic_flow.solver.parabolic import _System
    rng = np.random.default_rng(3)
    m = skfem.MeshTri.init_sqsymmetric().refined(4)
    t = m.t
    a, b = np.meshgrid(np.arange(3), np.arange(3), indexing="ij")
    ip, ic, _, r = element_pattern(t[a.ravel()].T.ravel(), t[b.ravel()].T.ravel(), m.p.shape[1])
    fixed = np.zeros(m.p.shape[1], bool)
    fixed[m.boundary_nodes()] = True
    sys_ = _System(m.p.shape[1], ip, ic, r, fixed)
    data = rng.standard_normal(ic.size)
    A = sp.csr_matrix((data, ic, ip), shape=(sys_.n, sys_.n))
    x_full = rng.standard_normal(sys_.n)          # only its fixed entries may matter
    np.testing.assert_array_equal(sys_.fixed_product(data, x_full), A @ np.where(fixed, x_full, 0.0))
    np.testing.assert_array_equal(data[sys_.diag_idx], A.diagonal())
    with pytest.raises(ValueError, match="diagonal"):
        keep = ic != r
        _System(sys_.n, np.r_[0, np.cumsum(np.bincount(r[keep], minlength=sys_.n))], ic[keep], r[keep],
                fixed)


def test_translations_are_the_null_space_of_the_viscous_forms_and_speed_up_amg():
    """K e_x = K e_y = 0 for the viscous matrix K = S_v1 μ + S_v2 (λ − μ) with any element
    coefficients (constant fields have no gradient), and with them as AMG candidates a stiff
    velocity system (K ≫ M/Δt) needs fewer CG iterations than with the constant alone, which
    aggregation mixes over both components."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from kinetic_flow.solver.p1_elements import vector_translations
    from kinetic_flow.solver.parabolic import amg_hierarchy

    ops = build_operators(box_mesh(48))
    n = ops.n_nodes
    P = Parabolic(ops.basis, ideal_thermo(2.0), ops.lumped_mass, constant())
    B = P.sys_v.near_null
    np.testing.assert_array_equal(B, vector_translations(n))
    rng = np.random.default_rng(4)
    ne = P.tpl.t.shape[1]
    mu, lam = rng.uniform(0.5, 2.0, ne), rng.uniform(0.0, 50.0, ne)   # bulk ≫ shear: the hard case
    K = P.sys_v.matrix(P.S_v1 @ mu + P.S_v2 @ (lam - mu), np.zeros(2 * n))
    scale = np.abs(K).sum(1).max()
    assert np.abs(K @ B).max() <= 1e-12 * scale
    A = (K + sp.diags(np.full(2 * n, 1e-4 * scale / n))).tocsr()
    b = rng.standard_normal(2 * n)
    iters = {}
    for name, cand in (("constant", None), ("translations", B)):
        count = []
        x, info = spla.cg(A, b, rtol=1e-9, atol=0.0, M=amg_hierarchy(A, cand).aspreconditioner(),
                          callback=count.append, maxiter=500)
        assert info == 0
        iters[name] = len(count)
    assert iters["translations"] < 0.75 * iters["constant"], iters
    # and the system's own AMG solve builds its hierarchy on them
    sys_v = P.sys_v
    sys_v.use_amg = True
    sys_v.solve(A.copy(), b, np.zeros(2 * n), np.zeros(2 * n))
    assert sys_v.ml.levels[0].B.shape == (2 * n, 2)


def test_matrix_is_a_new_object_with_the_given_values_and_the_constructors_bits():
    """_System.matrix hands out a new CSR matrix each call (a hierarchy built from one keeps its
    values), holding the caller's array plus the diagonal, equal to SciPy's constructor's
    matrix; the pattern arrays are shared and never modified."""
    import scipy.sparse as sp
    A0, sys_ = _poisson_system()
    rng = np.random.default_rng(11)
    indices = sys_.indices.copy()
    mats = []
    for _ in range(3):
        data, diag = rng.standard_normal(sys_.indices.size), rng.random(sys_.n)
        ref = sp.csr_matrix((data + 0.0, sys_.indices, sys_.indptr), shape=(sys_.n, sys_.n))
        ref.data[sys_.diag_idx] += diag
        A = sys_.matrix(data, diag)
        assert A.data is data and A.shape == (sys_.n, sys_.n) and A.has_canonical_format
        np.testing.assert_array_equal(A.toarray(), ref.toarray())
        x = rng.standard_normal(sys_.n)
        np.testing.assert_array_equal(A @ x, ref @ x)
        mats.append((A, data.copy()))
    assert len({id(A) for A, _ in mats}) == 3
    for A, d in mats:                      # earlier matrices keep their own values
        np.testing.assert_array_equal(A.data, d)
    np.testing.assert_array_equal(sys_.indices, indices)
