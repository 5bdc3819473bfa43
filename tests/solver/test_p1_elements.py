"""kinetic_flow.solver.p1_elements: the element matrices against scikit-fem's assembly."""
import numpy as np
import pytest
import scipy.sparse as sp
import skfem
from skfem.helpers import ddot, div, dot, grad, sym_grad

from kinetic_flow.solver.p1_elements import (P1Templates, element_pattern, laplace_templates, scalar_dofs,
                                             vector_dofs, viscous_templates)


@pytest.fixture(scope="module")
def mesh():
    # a perturbed square (fixed seed): no two elements share their gradients by symmetry
    m = skfem.MeshTri.init_sqsymmetric().refined(3)
    rng = np.random.default_rng(7)
    p = m.p.copy()
    inner = np.all((p > 1e-12) & (p < 1 - 1e-12), axis=0)
    p[:, inner] += rng.uniform(-0.02, 0.02, size=(2, inner.sum()))
    return skfem.MeshTri(p, m.t)


def _assembled(rows, cols, tpl, n):
    """The global matrix of element matrices ``tpl`` (ne, K) on the dofs (rows, cols)."""
    ip, ic, inv, _ = element_pattern(rows, cols, n)
    data = np.bincount(inv, weights=tpl.ravel(), minlength=ic.size)
    return sp.csr_matrix((data, ic, ip), shape=(n, n))


@skfem.BilinearForm
def _laplace(u, v, w):
    return dot(grad(u), grad(v))


@skfem.BilinearForm
def _sym(u, v, w):
    # (∇u + ∇uᵀ) : ∇v = 2 sym∇u : ∇v
    return 2.0 * ddot(sym_grad(u), grad(v))


@skfem.BilinearForm
def _divdiv(u, v, w):
    return div(u) * div(v)


def test_laplace_templates_are_scikit_fem_stiffness(mesh):
    basis = skfem.Basis(mesh, skfem.ElementTriP1())
    tpl = P1Templates.from_basis(basis)
    n = mesh.p.shape[1]
    A = _assembled(*scalar_dofs(tpl.t), laplace_templates(tpl.grads, tpl.area), n)
    K = _laplace.assemble(basis)
    assert abs(A - K).max() <= 1e-12 * abs(K).max()


def test_viscous_templates_are_the_symmetric_gradient_and_divergence_forms(mesh):
    basis = skfem.Basis(mesh, skfem.ElementTriP1())
    vbasis = skfem.Basis(mesh, skfem.ElementVector(skfem.ElementTriP1()))
    tpl = P1Templates.from_basis(basis)
    n = mesh.p.shape[1]
    v1, v2 = viscous_templates(tpl.grads, tpl.area)
    rows, cols = vector_dofs(tpl.t)
    # scikit-fem's dof of (node i, component c) -> this module's 2 i + c
    perm = np.empty(2 * n, int)
    perm[vbasis.nodal_dofs[0]] = 2 * np.arange(n)
    perm[vbasis.nodal_dofs[1]] = 2 * np.arange(n) + 1
    P = sp.csr_matrix((np.ones(2 * n), (perm, np.arange(2 * n))), shape=(2 * n, 2 * n))
    for tpl_k, form in ((v1, _sym), (v2, _divdiv)):
        A = _assembled(rows, cols, tpl_k, 2 * n)
        K = P @ form.assemble(vbasis) @ P.T
        assert abs(A - K).max() <= 1e-12 * abs(K).max()
    # both are symmetric, and V1 annihilates rigid rotations u = (-y, x) (no strain)
    rot = np.zeros(2 * n)
    rot[0::2], rot[1::2] = -mesh.p[1], mesh.p[0]
    A1 = _assembled(rows, cols, v1, 2 * n)
    assert abs(A1 - A1.T).max() <= 1e-13 * abs(A1).max()
    assert np.abs(A1 @ rot).max() <= 1e-12 * abs(A1).max()


def test_element_pattern_merges_duplicates_and_holds_positions():
    rows = np.array([0, 1, 0, 2, 1, 0])
    cols = np.array([0, 1, 0, 1, 1, 2])
    ip, ic, inv, r = element_pattern(rows, cols, 3)
    np.testing.assert_array_equal(ip, [0, 2, 3, 4])
    np.testing.assert_array_equal(ic, [0, 2, 1, 1])
    np.testing.assert_array_equal(r, [0, 0, 1, 2])
    np.testing.assert_array_equal(inv, [0, 2, 0, 3, 2, 1])
