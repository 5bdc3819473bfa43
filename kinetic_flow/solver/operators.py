"""Mesh operators of the continuous-P1 scheme, assembled once with scikit-fem.

All operators live on one CSR sparsity pattern (every pair of nodes sharing
a triangle, diagonal included) so that the time loop works on flat arrays of
length ``nnz`` with no Python loops: ``rows[k], cols[k]`` are the pair,
``cx[k], cy[k]`` the entries of

.. math:: \\mathbf c_{ij} = \\int_\\Omega \\varphi_i \\nabla\\varphi_j\\,dx,

``transpose[k]`` the index of the pair ``(j, i)``, and ``lumped_mass[i] = m_i =
∫φ_i``.  Boundary nodal normals are ``n_i ∝ ∫_{∂Ω} φ_i n ds`` per physical group.

References
----------
.. [1] J.-L. Guermond and B. Popov, "Invariant domains and first-order
   continuous finite element approximation for hyperbolic systems",
   SIAM J. Numer. Anal. 54 (2016), Eqs. (3.1)–(3.5).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from skfem import Basis, BilinearForm, ElementTriP1, FacetBasis, LinearForm, asm
from skfem.helpers import dot, grad

__all__ = ["Operators", "build_operators", "consistent_mass_pairs", "stiffness_pairs"]


@BilinearForm
def _mass(u, v, w):
    return u * v


@BilinearForm
def _cx(u, v, w):  # row = test v = φ_i, column = trial u = φ_j
    return u.grad[0] * v


@BilinearForm
def _cy(u, v, w):
    return u.grad[1] * v


@LinearForm
def _nx(v, w):
    return w.n[0] * v


@LinearForm
def _ny(v, w):
    return w.n[1] * v


@LinearForm
def _one(v, w):
    return v


@dataclass
class Operators:
    """Flat-array operators on the node-pair pattern (see module docstring)."""

    mesh: object
    basis: Basis
    indptr: np.ndarray
    rows: np.ndarray
    cols: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    transpose: np.ndarray
    offdiag: np.ndarray
    diag: np.ndarray
    lumped_mass: np.ndarray
    boundary_nodes: dict = field(default_factory=dict)
    boundary_normals: dict = field(default_factory=dict)
    boundary_weights: dict = field(default_factory=dict)
    boundary_nvec: dict = field(default_factory=dict)

    @property
    def n_nodes(self) -> int:
        return len(self.lumped_mass)

    @property
    def nnz(self) -> int:
        return len(self.rows)

    @cached_property
    def max_row(self) -> int:
        """The longest CSR row of the pattern (pairs per node, diagonal included; the pattern is fixed)."""
        return int(np.max(np.diff(self.indptr))) if self.indptr.size > 1 else 0

    @property
    def cnorm(self) -> np.ndarray:
        return np.hypot(self.cx, self.cy)

    def matrix(self, values: np.ndarray) -> sp.csr_matrix:
        """A CSR matrix with ``values`` on the pattern."""
        n = self.n_nodes
        return sp.csr_matrix((values, self.cols, self.indptr), shape=(n, n))

    def row_sum(self, values: np.ndarray) -> np.ndarray:
        """Σ_j values_ij for each row i (values on the pattern, any trailing shape)."""
        return np.add.reduceat(values, self.indptr[:-1], axis=0)

    def min_local_mass_ratio(self) -> float:
        """min_i m_i / Σ_{j≠i} |c_ij| (a length; the CFL bound is dt ≤ this / (2 λ_max))."""
        s = np.zeros(self.n_nodes)
        np.add.at(s, self.rows[self.offdiag], self.cnorm[self.offdiag])
        return float(np.min(self.lumped_mass / s))


def _pattern_data(coo, key_index, nnz):
    return np.bincount(key_index, weights=coo.data, minlength=nnz)


def build_operators(mesh) -> Operators:
    """Assemble c_ij, lumped masses, transpose map and boundary normals for a MeshTri."""
    basis = Basis(mesh, ElementTriP1())
    n = basis.N
    mass = _mass.coo_data(basis)
    r, c = mass.indices
    keys = r.astype(np.int64) * n + c
    ukeys, inv = np.unique(keys, return_inverse=True)
    rows = (ukeys // n).astype(np.int64)
    cols = (ukeys % n).astype(np.int64)
    nnz = len(ukeys)
    # all forms on one basis share the COO (row, col) layout
    cx_coo, cy_coo = _cx.coo_data(basis), _cy.coo_data(basis)
    for other in (cx_coo, cy_coo):
        if not (np.array_equal(other.indices[0], r) and np.array_equal(other.indices[1], c)):
            raise RuntimeError("scikit-fem COO layouts differ between forms; cannot share a pattern")
    cx = _pattern_data(cx_coo, inv, nnz)
    cy = _pattern_data(cy_coo, inv, nnz)
    m_lumped = _pattern_data(mass, inv, nnz)
    lumped = np.bincount(rows, weights=m_lumped, minlength=n)
    indptr = np.r_[0, np.cumsum(np.bincount(rows, minlength=n))].astype(np.int64)
    tkeys = cols * n + rows
    transpose = np.searchsorted(ukeys, tkeys)
    offdiag = np.flatnonzero(rows != cols)
    diag = np.flatnonzero(rows == cols)
    ops = Operators(mesh, basis, indptr, rows, cols, cx, cy, transpose, offdiag, diag, lumped)
    for name, facets in (getattr(mesh, "boundaries", None) or {}).items():
        fb = FacetBasis(mesh, ElementTriP1(), facets=facets)
        nx, ny, w = _nx.assemble(fb), _ny.assemble(fb), _one.assemble(fb)
        nodes = np.unique(mesh.facets[:, facets])
        nn = np.column_stack([nx[nodes], ny[nodes]])
        ops.boundary_nvec[name] = nn.copy()  # ∮ φ_i n ds over this group
        nn /= np.linalg.norm(nn, axis=1, keepdims=True)
        ops.boundary_nodes[name] = nodes
        ops.boundary_normals[name] = nn
        ops.boundary_weights[name] = w[nodes]
    return ops


@BilinearForm
def _stiffness(u, v, w):
    return dot(grad(u), grad(v))


def _on_pairs(form, ops, rows, cols):
    """Entries of an assembled bilinear form at the given (row, col) pairs."""
    A = asm(form, ops.basis).tocsr()
    return np.asarray(A[rows, cols]).ravel()


def stiffness_pairs(ops, rows, cols):
    """β_ij = ∫∇φ_i·∇φ_j at the pairs (rows[k], cols[k]) (the P1 stiffness matrix)."""
    return _on_pairs(_stiffness, ops, rows, cols)


def consistent_mass_pairs(ops, rows, cols):
    """m_ij = ∫φ_i φ_j at the pairs (rows[k], cols[k]) (the consistent mass matrix)."""
    return _on_pairs(_mass, ops, rows, cols)
