"""Mesh operators: c_ij identities, lumped masses, transpose map, nodal boundary normals.

Tolerances: the identities below are exact in exact arithmetic; each entry is a sum
of a few (< 20) quadrature contributions of size O(|c|), so round-off is bounded by
~1e-13 * max|c_ij| (a few hundred ulps of the largest entry).
"""
import numpy as np
import pytest
import scipy.sparse as sp
from skfem import BilinearForm, ElementTriP1, FacetBasis

from kinetic_flow.solver import kernels

ROUND = 1e-13  # relative round-off bound of sums of O(20) terms, see module docstring


@BilinearForm
def _bnd_x(u, v, w):
    return u * v * w.n[0]


@BilinearForm
def _bnd_y(u, v, w):
    return u * v * w.n[1]


def _on_pattern(ops, matrix):
    """Values of a sparse matrix on the node-pair pattern of ``ops``."""
    return np.asarray(sp.csr_matrix(matrix)[ops.rows, ops.cols]).ravel()


@pytest.fixture(params=["box", "disc"])
def ops(request, box_ops, disc_ops):
    return {"box": box_ops, "disc": disc_ops}[request.param]


def test_rows_of_c_sum_to_zero(ops):
    # sum_j phi_j = 1  =>  sum_j c_ij = int phi_i grad(1) = 0 for every row, boundary rows too
    scale = ROUND * ops.cnorm.max()
    assert np.abs(ops.row_sum(ops.cx)).max() <= scale
    assert np.abs(ops.row_sum(ops.cy)).max() <= scale


def test_c_plus_transpose_is_the_boundary_integral(ops):
    # integration by parts: c_ij + c_ji = int grad(phi_i phi_j) = oint phi_i phi_j n ds
    mesh = ops.mesh
    fb = FacetBasis(mesh, ElementTriP1(), facets=mesh.boundary_facets())
    bx, by = _on_pattern(ops, _bnd_x.assemble(fb)), _on_pattern(ops, _bnd_y.assemble(fb))
    T = ops.transpose
    scale = ROUND * ops.cnorm.max()
    np.testing.assert_allclose(ops.cx + ops.cx[T], bx, rtol=0, atol=scale)
    np.testing.assert_allclose(ops.cy + ops.cy[T], by, rtol=0, atol=scale)
    # pairs not sharing a boundary facet (interior pairs) are exactly antisymmetric
    on_bnd = np.zeros(ops.n_nodes, bool)
    on_bnd[mesh.boundary_nodes()] = True
    interior = ~(on_bnd[ops.rows] & on_bnd[ops.cols])
    assert interior.sum() > ops.nnz // 2  # the check below is not vacuous
    assert np.abs((ops.cx + ops.cx[T])[interior]).max() <= scale
    assert np.abs((ops.cy + ops.cy[T])[interior]).max() <= scale


def _polygon_area(mesh):
    x, y = mesh.p[0][mesh.t], mesh.p[1][mesh.t]
    return 0.5 * np.abs((x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0])).sum()


def test_lumped_masses_sum_to_the_area(box_ops, disc_ops):
    # the perturbation moves interior nodes only: the box keeps its area 1 x 2 exactly
    assert box_ops.lumped_mass.sum() == pytest.approx(2.0, rel=1e-14)
    # init_circle(3) is the inscribed 32-gon: area (N/2) sin(2 pi / N) (< pi by 0.6 %)
    n_rim = len(disc_ops.boundary_nodes["rim"])
    assert n_rim == 32
    assert disc_ops.lumped_mass.sum() == pytest.approx(0.5 * n_rim * np.sin(2 * np.pi / n_rim), rel=1e-14)
    assert disc_ops.lumped_mass.sum() == pytest.approx(_polygon_area(disc_ops.mesh), rel=1e-14)
    for o in (box_ops, disc_ops):
        assert np.all(o.lumped_mass > 0)


def test_transpose_is_an_involution_swapping_pairs(ops):
    T = ops.transpose
    np.testing.assert_array_equal(T[T], np.arange(ops.nnz))
    np.testing.assert_array_equal(ops.rows[T], ops.cols)
    np.testing.assert_array_equal(ops.cols[T], ops.rows)
    # diagonal entries are fixed points, and only they
    np.testing.assert_array_equal(np.flatnonzero(T == np.arange(ops.nnz)), ops.diag)


def test_gradient_of_an_affine_field_is_exact(ops):
    # sum_j c_ij f_j = int phi_i grad f = m_i grad f for affine f, at every node (grad f is
    # constant, so boundary nodes are exact too)
    a, b = np.array([0.7, -1.3]), 0.4
    f = a @ ops.mesh.p + b
    gx = ops.matrix(ops.cx) @ f / ops.lumped_mass
    gy = ops.matrix(ops.cy) @ f / ops.lumped_mass
    # round-off: terms c_ij f_j ~ h |f| cancel down to m_i |a| ~ h^2 |a|, so the error of the
    # quotient is ~ ROUND |f| / h, with h ~ sqrt(min m_i)
    tol = ROUND * np.abs(f).max() / np.sqrt(ops.lumped_mass.min())
    np.testing.assert_allclose(gx, a[0], rtol=0, atol=tol)
    np.testing.assert_allclose(gy, a[1], rtol=0, atol=tol)


def test_nodal_normals_on_the_square_sides(box_ops):
    # each side is its own group, so even its corner nodes carry that side's normal
    expected = {"left": (-1, 0), "right": (1, 0), "bottom": (0, -1), "top": (0, 1)}
    for name, n in expected.items():
        normals = box_ops.boundary_normals[name]
        np.testing.assert_allclose(normals, np.broadcast_to(n, normals.shape), atol=1e-15)
        # weights are int phi_i ds: they add up to the side length
        length = 1.0 if name in ("bottom", "top") else 2.0
        assert box_ops.boundary_weights[name].sum() == pytest.approx(length, rel=1e-14)


def test_nodal_normals_of_one_group_around_the_square(walls_ops):
    nodes, normals = walls_ops.boundary_nodes["walls"], walls_ops.boundary_normals["walls"]
    x, y = walls_ops.mesh.p[:, nodes]
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, rtol=1e-15)
    # analytic outward normal away from the corners
    analytic = np.zeros_like(normals)
    analytic[np.isclose(x, 0), 0], analytic[np.isclose(x, 1), 0] = -1, 1
    analytic[np.isclose(y, 0), 1], analytic[np.isclose(y, 1), 1] = -1, 1
    corner = np.abs(analytic).sum(1) == 2
    assert corner.sum() == 4
    np.testing.assert_allclose(normals[~corner], analytic[~corner], atol=1e-15)
    # at a corner, int phi_i n ds over two equal half-edges is along the outward bisector
    np.testing.assert_allclose(normals[corner], analytic[corner] / np.sqrt(2), atol=1e-15)


def test_nodal_normals_on_the_disc_are_radial(disc_ops):
    nodes, normals = disc_ops.boundary_nodes["rim"], disc_ops.boundary_normals["rim"]
    xy = disc_ops.mesh.p[:, nodes].T
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, rtol=1e-15)
    # rim nodes are equally spaced on the unit circle, so the two facets at a node are
    # mirror images about its radius: the nodal normal is exactly radial (and outward)
    radial = xy / np.linalg.norm(xy, axis=1, keepdims=True)
    np.testing.assert_allclose(normals, radial, atol=1e-14)
    assert np.all((normals * xy).sum(1) > 0.99)
    # total weight = perimeter of the inscribed 32-gon
    n = len(nodes)
    assert disc_ops.boundary_weights["rim"].sum() == pytest.approx(2 * n * np.sin(np.pi / n), rel=1e-14)


def test_boundary_vectors_close_the_boundary(box_ops, disc_ops):
    # N_i = oint phi_i n ds per group: its direction is the nodal normal, on straight sides
    # its length is the weight int phi_i ds, and sum_i N_i = oint n ds = 0 (closed curve)
    for ops in (box_ops, disc_ops):
        total = np.zeros(2)
        for g, nvec in ops.boundary_nvec.items():
            length = np.linalg.norm(nvec, axis=1)
            np.testing.assert_allclose(nvec / length[:, None], ops.boundary_normals[g], atol=1e-15)
            if ops is box_ops:
                np.testing.assert_allclose(length, ops.boundary_weights[g], rtol=1e-14)
            else:  # two facets meet at an angle 2 pi / 32: |N_i| = w_i cos(pi / 32)
                np.testing.assert_allclose(length, ops.boundary_weights[g] * np.cos(np.pi / 32), rtol=1e-14)
            total += nvec.sum(0)
        np.testing.assert_allclose(total, 0.0, atol=1e-14)


def test_max_row_is_the_longest_pattern_row(box_ops, disc_ops):
    """Operators.max_row (cached; the compiled kernels' row-length check) counts the diagonal."""
    for ops in (box_ops, disc_ops):
        lengths = np.diff(ops.indptr)
        assert ops.max_row == lengths.max() == np.bincount(ops.rows).max()
        assert kernels.rows_supported(ops.indptr) == (ops.max_row <= kernels.MAX_ROW)
