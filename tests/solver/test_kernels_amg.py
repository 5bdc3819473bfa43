"""The compiled AMG-PCG (kernels_amg) runs pyamg's V-cycle of the solver's hierarchy under SciPy's
``cg`` iteration: the same preconditioned vector to round-off, the same iteration count, the same
solution to the tolerance; on scalar (CSR) and interleaved 2-vector (BSR coarse levels) systems."""
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from kinetic_flow.solver import kernels
from kinetic_flow.solver.kernels_amg import amg_pcg, compile_hierarchy, vcycle
from kinetic_flow.solver.p1_elements import vector_translations
from kinetic_flow.solver.parabolic_systems import amg_hierarchy

pytestmark = pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")


def scalar_system(n_side=60, seed=3):
    """A stiff 2D Poisson matrix plus a varying lumped mass (3600 unknowns, four AMG levels)."""
    import pyamg
    rng = np.random.default_rng(seed)
    n = n_side * n_side
    A = (pyamg.gallery.poisson((n_side, n_side), format="csr") * 200.0 + sp.diags(rng.uniform(1.0, 3.0, n))).tocsr()
    return A, rng.standard_normal(n), rng.standard_normal(n) * 0.1, None


def vector_system(n_side=70, seed=5):
    """Linear elasticity (pyamg's gallery, Q1 on a square, 2 unknowns per node, λ/μ small) plus a
    lumped mass: the velocity system's structure; its hierarchy with the two translations as
    candidates stores the coarse levels as 2 × 2 blocks."""
    import pyamg
    rng = np.random.default_rng(seed)
    A, _ = pyamg.gallery.linear_elasticity((n_side, n_side), E=1e3, nu=0.01, format="csr")
    n = A.shape[0]
    A = (A + sp.diags(np.repeat(rng.uniform(0.5, 2.0, n // 2), 2))).tocsr()
    return A, rng.standard_normal(n), rng.standard_normal(n) * 0.1, vector_translations(n // 2)


def scipy_amg_cg(A, b, x0, ml, rtol):
    count = [0]
    x, info = spla.cg(A, b, x0=x0, rtol=rtol, atol=0.0, M=ml.aspreconditioner(), maxiter=1000,
                      callback=lambda _: count.__setitem__(0, count[0] + 1))
    return x, count[0], info


@pytest.mark.parametrize("make", [scalar_system, vector_system], ids=["scalar", "vector"])
def test_vcycle_is_pyamgs(make):
    A, b, _, B = make()
    ml = amg_hierarchy(A, B)
    assert len(ml.levels) >= 3
    if B is not None:
        assert any(level.A.format == "bsr" for level in ml.levels[1:])
    ref = ml.aspreconditioner() @ b
    # the same operations, some sums in another order and a multiplication by the inverse
    # diagonal for a division: round-off of the cycle's O(1) amplification
    z = vcycle(compile_hierarchy(ml), b)
    np.testing.assert_allclose(z, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    # P and Pᵀ rounded to single precision (an option): the coarse correction moves by about
    # the rounding, 6e-8 relative, times the cycle's amplification
    z32 = vcycle(compile_hierarchy(ml, transfer=np.float32), b)
    err = np.abs(z32 - ref).max() / np.abs(ref).max()
    assert 1e-10 < err < 1e-6, err
    # symmetric in either precision: the backward sweep is the forward sweep's adjoint and the
    # restriction the transpose of the (rounded) prolongation; CG needs an SPD M
    y = np.random.default_rng(0).standard_normal(b.size)
    for transfer in (np.float64, np.float32):
        H = compile_hierarchy(ml, transfer=transfer)
        assert abs(y @ vcycle(H, b) - b @ vcycle(H, y)) < 1e-10 * abs(y @ z)


@pytest.mark.parametrize("make", [scalar_system, vector_system], ids=["scalar", "vector"])
@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
def test_same_iterations_and_solution_as_scipy_with_pyamg(make, rtol):
    A, b, x0, B = make()
    ml = amg_hierarchy(A, B)
    x, it, info = amg_pcg(A, b, x0, compile_hierarchy(ml), rtol=rtol)
    y, it_ref, info_ref = scipy_amg_cg(A, b, x0, ml, rtol)
    assert info == info_ref == 0
    assert abs(it - it_ref) <= 1 and it >= 5
    assert np.linalg.norm(b - A @ x) < rtol * np.linalg.norm(b)
    np.testing.assert_allclose(x, y, rtol=0, atol=10 * rtol * np.abs(y).max())


def test_zero_rhs_cap_and_mismatch():
    A, b, x0, _ = scalar_system(30)
    H = compile_hierarchy(amg_hierarchy(A))
    x, it, info = amg_pcg(A, np.zeros_like(b), x0, H, rtol=1e-9)
    assert it == info == 0 and not x.any()
    x, it, info = amg_pcg(A, b, x0, H, rtol=1e-15, maxiter=2)
    assert it == info == 2                      # SciPy's convention: info = maxiter
    A2, b2, x2, _ = scalar_system(20)
    with pytest.raises(ValueError, match="hierarchy has 900 unknowns, the system 400"):
        amg_pcg(A2, b2, x2, H, rtol=1e-9)


def test_one_level_and_missing_diagonal_are_refused():
    A, *_ = scalar_system(10)                   # 100 unknowns ≤ max_coarse: one level
    with pytest.raises(ValueError, match="one level"):
        compile_hierarchy(amg_hierarchy(A))
    A, *_ = scalar_system(30)
    ml = amg_hierarchy(A)
    M = ml.levels[0].A.tolil()
    M[5, 5] = 0.0
    ml.levels[0].A = M.tocsr()
    ml.levels[0].A.eliminate_zeros()
    with pytest.raises(ValueError, match="level 0's matrix lacks 1 diagonal entries"):
        compile_hierarchy(ml)


def test_unsorted_rows_are_sorted_not_misread():
    """The forward sweep from zero reads a row only up to its diagonal: a level whose indices are
    not sorted is sorted (in a copy: the caller's matrix keeps its order)."""
    A, b, _, _ = scalar_system(30)
    ml = amg_hierarchy(A)
    ref = ml.aspreconditioner() @ b
    M = ml.levels[0].A
    perm = np.concatenate([np.arange(M.indptr[i], M.indptr[i + 1])[::-1] for i in range(M.shape[0])])
    U = sp.csr_matrix((M.data[perm], M.indices[perm], M.indptr), shape=M.shape)
    U.has_sorted_indices = False
    ml.levels[0].A = U
    z = vcycle(compile_hierarchy(ml), b)
    np.testing.assert_allclose(z, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    assert not U.has_sorted_indices and U.indices[0] > U.indices[1]
