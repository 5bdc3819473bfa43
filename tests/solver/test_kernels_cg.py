"""The compiled Jacobi-PCG (kernels_cg) runs SciPy's ``cg`` iteration: the same iteration
count and the same solution to round-off, and the same bits on any number of threads."""
import numpy as np
import pytest

from kinetic_flow.solver import kernels
from kinetic_flow.solver.kernels_cg import BLOCK, jacobi_pcg

pytestmark = pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")


def system(n_side=70, seed=4):
    """A scaled 2D Poisson matrix plus a varying lumped-mass diagonal: SPD, badly scaled rows
    (what Jacobi is for), n = 4900 > 2 BLOCK so the blocked sums have several blocks."""
    import pyamg
    import scipy.sparse as sp
    rng = np.random.default_rng(seed)
    n = n_side * n_side
    A = (pyamg.gallery.poisson((n_side, n_side), format="csr") * 50.0
         + sp.diags(rng.uniform(1.0, 30.0, n))).tocsr()
    s = sp.diags(np.exp(rng.uniform(-2, 2, n)))
    return (s @ A @ s).tocsr(), rng.standard_normal(n), rng.standard_normal(n) * 0.1


def scipy_jacobi_cg(A, b, x0, rtol):
    import scipy.sparse.linalg as spla
    dinv = 1.0 / A.diagonal()
    count = [0]
    M = spla.LinearOperator(A.shape, matvec=lambda r: dinv * r, dtype=float)
    x, info = spla.cg(A, b, x0=x0, rtol=rtol, atol=0.0, M=M, maxiter=1000,
                      callback=lambda _: count.__setitem__(0, count[0] + 1))
    return x, count[0], info


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
def test_same_iterations_and_solution_as_scipy(rtol):
    A, b, x0 = system()
    assert A.shape[0] > 2 * BLOCK
    x, it, info = jacobi_pcg(A, b, x0, rtol=rtol)
    y, it_ref, info_ref = scipy_jacobi_cg(A, b, x0, rtol)
    assert info == info_ref == 0
    # the inner products are summed in another order: the iterates differ by round-off, and
    # an iteration whose residual lands within round-off of the threshold may be counted apart
    assert abs(it - it_ref) <= 1 and it > 20
    assert np.linalg.norm(b - A @ x) < rtol * np.linalg.norm(b)
    np.testing.assert_allclose(x, y, rtol=0, atol=10 * rtol * np.abs(y).max())


def test_zero_rhs_and_iteration_cap():
    A, b, x0 = system(30)
    x, it, info = jacobi_pcg(A, np.zeros_like(b), x0, rtol=1e-9)
    assert it == info == 0 and not x.any()
    x, it, info = jacobi_pcg(A, b, x0, rtol=1e-14, maxiter=3)
    assert it == info == 3                       # SciPy's convention: info = maxiter


def test_bitwise_serial_and_on_one_and_two_threads(monkeypatch):
    """The serial kernel (small systems) and the threaded one on 1 and 2 threads: the same bits."""
    import numba

    from kinetic_flow.solver import kernels_cg
    A, b, x0 = system()
    out = []
    monkeypatch.setattr(kernels_cg, "_threaded", lambda n: False)
    out.append(jacobi_pcg(A, b, x0, rtol=1e-9))
    monkeypatch.setattr(kernels_cg, "_threaded", lambda n: True)   # also on one thread
    for nt in (1, 2)[:numba.config.NUMBA_NUM_THREADS]:
        with kernels.threads(nt):
            out.append(jacobi_pcg(A, b, x0, rtol=1e-9))
    assert len(out) >= 2
    for x, it, _ in out[1:]:
        np.testing.assert_array_equal(x, out[0][0])
        assert it == out[0][1]


def test_threads_rejects_a_bad_count():
    import numba
    with pytest.raises(ValueError, match="threads"):
        with kernels.threads(numba.config.NUMBA_NUM_THREADS + 1):
            pass
    with pytest.raises(ValueError, match="threads: 0"):
        with kernels.threads(0):
            pass


def test_csr_product_is_scipys_product_bit_for_bit(monkeypatch):
    """csr_product sums each row from zero in CSR order, as SciPy's csr_matvec: equal bits,
    serial and threaded, also on short irregular rows (the parabolic step's scatter maps)."""
    import numba
    import scipy.sparse as sp

    from kinetic_flow.solver import kernels_cg
    from kinetic_flow.solver.kernels_cg import csr_product, unsigned_pattern
    rng = np.random.default_rng(7)
    S = sp.random(30_000, 9_000, density=4e-4, random_state=rng, format="csr")
    S.data = rng.standard_normal(S.nnz) * np.exp(rng.uniform(-20, 20, S.nnz))   # wide magnitudes
    x = rng.standard_normal(9_000)
    ref = S @ x
    assert np.diff(S.indptr).min() == 0    # empty rows among them
    pattern = unsigned_pattern(S)
    monkeypatch.setattr(kernels_cg, "_threaded", lambda n: False)
    np.testing.assert_array_equal(csr_product(pattern, S.data, x), ref)
    monkeypatch.setattr(kernels_cg, "_threaded", lambda n: True)
    for nt in (1, 2)[:numba.config.NUMBA_NUM_THREADS]:
        with kernels.threads(nt):
            np.testing.assert_array_equal(csr_product(pattern, S.data, x), ref)


def test_given_diagonal_is_the_preconditioner():
    """``diagonal`` replaces A.diagonal() as the preconditioner: the true diagonal gives the
    default's bits, a unit one plain CG, which on these badly scaled rows needs many more
    iterations than Jacobi.  Its count is SciPy's unpreconditioned one within 2 %: over the
    ~930 iterations the blocked inner products' round-off shifts the stopping iteration (926
    against 932 measured), where the ±1 of the Jacobi tests holds for tens of iterations."""
    import scipy.sparse.linalg as spla
    A, b, x0 = system(30)
    x, it, _ = jacobi_pcg(A, b, x0, rtol=1e-9)
    y, it2, _ = jacobi_pcg(A, b, x0, rtol=1e-9, diagonal=A.diagonal().copy())
    np.testing.assert_array_equal(x, y)
    assert it == it2
    z, it_plain, info = jacobi_pcg(A, b, x0, rtol=1e-9, diagonal=np.ones(A.shape[0]))
    count = [0]
    _, info_ref = spla.cg(A, b, x0=x0, rtol=1e-9, atol=0.0, maxiter=1000,
                          callback=lambda _: count.__setitem__(0, count[0] + 1))
    assert info == info_ref == 0 and abs(it_plain - count[0]) <= 0.02 * count[0]
    assert it_plain > 2 * it
    assert np.linalg.norm(b - A @ z) < 1e-9 * np.linalg.norm(b)


def test_threaded_kernels_only_with_threads_and_two_blocks(monkeypatch):
    """The threaded CG and product are taken from two blocks of unknowns and more than one thread."""
    import numba

    from kinetic_flow.solver import kernels_cg
    big = kernels_cg.BLOCK + 1
    assert kernels_cg.PARALLEL_MIN == big
    with kernels.threads(1):
        assert not kernels_cg._threaded(10 * big)
    if numba.config.NUMBA_NUM_THREADS >= 2:
        with kernels.threads(2):
            assert kernels_cg._threaded(big) and not kernels_cg._threaded(big - 1)
