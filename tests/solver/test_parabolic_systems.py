"""The parabolic step's linear systems: AMG reproducibility, the Jacobi-to-AMG switch, the
Dirichlet elimination, the near-null space and the matrix objects."""
import numpy as np
import pytest

from kinetic_flow.solver import kernels
from kinetic_flow.solver.operators import build_operators
from kinetic_flow.solver.parabolic import Parabolic
from kinetic_flow.solver.parabolic_systems import _System, amg_hierarchy
from kinetic_flow.verification.problems import box_mesh

from .helpers import ideal_thermo


def constant(mu=0.1, lam=0.05, kappa=0.2):
    def coefficients(nu, theta, grad_u):
        n = len(nu)
        return np.full(n, mu), np.full(n, lam), np.full(n, kappa)
    return coefficients


def test_amg_preconditioned_solve_is_reproducible_bit_for_bit():
    """Two hierarchies of one matrix, built with different global random states, precondition
    CG identically (pyamg's default Jacobi weighting draws a random vector; see amg_hierarchy)."""
    import pyamg
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla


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


@pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")
def test_velocity_hierarchy_in_blocks():
    """The velocity system hands pyamg its matrix in 2 × 2 blocks (a cheaper set-up; node-wise
    aggregates).  On this structured box the aggregates differ from the CSR matrix's (coarse level
    578 against 818 unknowns); the CG, with a Dirichlet row eliminated (explicit zeros kept),
    converges in no more iterations, and the system's solve builds its hierarchy so."""
    import scipy.sparse as sp

    from kinetic_flow.solver.kernels_amg import amg_pcg, compile_hierarchy

    ops = build_operators(box_mesh(48))
    n = ops.n_nodes
    P = Parabolic(ops.basis, ideal_thermo(2.0), ops.lumped_mass, constant())
    rng = np.random.default_rng(8)
    ne = P.tpl.t.shape[1]
    K = P.sys_v.matrix(P.S_v1 @ rng.uniform(0.5, 2.0, ne) + P.S_v2 @ rng.uniform(-0.4, 0.0, ne), np.zeros(2 * n))
    A = (K + sp.diags(rng.uniform(1.0, 2.0, 2 * n) * 1e-3 * np.abs(K).sum(1).max())).tocsr()
    rows = np.repeat(np.arange(2 * n), np.diff(A.indptr))
    A.data[(rows == 7) | (A.indices == 7)] = 0.0   # a fixed dof's row and column, zeros kept
    A.data[(rows == 7) & (A.indices == 7)] = 1.0
    B = P.sys_v.near_null
    csr, blocks = amg_hierarchy(A, B), amg_hierarchy(A, B, blocksize=2)
    assert blocks.levels[0].A.format == "bsr"
    assert [lv.A.shape[0] for lv in csr.levels][:2] == [2 * n, 818]
    assert [lv.A.shape[0] for lv in blocks.levels][:2] == [2 * n, 578]
    b = rng.standard_normal(2 * n)
    its = []
    for ml in (csr, blocks):
        x, it, info = amg_pcg(A, b, np.zeros(2 * n), compile_hierarchy(ml, finest=A), rtol=1e-9)
        assert info == 0 and np.linalg.norm(A @ x - b) < 1e-9 * np.linalg.norm(b)
        its.append(it)
    assert its[1] <= its[0], its
    sys_v = P.sys_v
    assert sys_v.blocksize == 2
    sys_v.use_amg = True
    sys_v.solve(A.copy(), b, np.zeros(2 * n), np.zeros(2 * n))
    assert sys_v.ml.levels[0].A.format == "bsr" and sys_v.hier is not None
    # pyamg's own cycle (without numba) keeps the CSR hierarchy: its block sweeps are slower
    with kernels.use_numba(False):
        x = sys_v.solve(A.copy(), b, np.zeros(2 * n), np.zeros(2 * n), refresh=False)
    assert sys_v.ml.levels[0].A.format == "csr" and sys_v.hier is None
    assert np.linalg.norm(A @ x - b) < 1e-9 * np.linalg.norm(b)
