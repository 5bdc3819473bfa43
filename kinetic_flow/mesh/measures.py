"""Measures of piecewise-linear (P1) fields on a triangle mesh.

:func:`superlevel_area` is the area of the set where the P1 interpolant of nodal
values reaches a level, computed exactly triangle by triangle.  It is the solver's
dense-zone area (ν ≥ 0.5): counting the lumped mass of the nodes at or above the
level instead changes by a node's whole share of area whenever one node crosses
the level, so under mesh refinement that count jumps by O(h) steps and does not
show a convergence order; the exact measure of the interpolant's set moves
continuously with the nodal values.

Notes
-----
On a triangle of area A with vertex values sorted :math:`a \\le b \\le c`, the
linear interpolant f reaches L on

.. math:: |\\{f \\ge L\\}| = \\begin{cases}
          A, & L \\le a,\\\\
          A\\left(1 - \\dfrac{(L-a)^2}{(b-a)(c-a)}\\right), & a < L \\le b,\\\\
          A\\,\\dfrac{(c-L)^2}{(c-a)(c-b)}, & b < L < c,\\\\
          0, & L \\ge c,
          \\end{cases}

since the level line cuts off, at the vertex a (or c), a triangle similar to the
one spanned by the edges from that vertex, with sides shortened by the factors
(L − a)/(b − a) and (L − a)/(c − a) (or (c − L)/(c − a) and (c − L)/(c − b)).

The integral of f itself over the set (:func:`superlevel_integral`; with f = ν it is
the solver's pile mass per ρ_p) follows from the same cut: a triangle's integral is
its area times the mean of its vertex values, and the cut-off triangle at a (or c) has
the values a, L, L (or c, L, L), so

.. math:: \\int_{\\{f \\ge L\\}} f = \\begin{cases}
          A\\,\\bar f, & L \\le a,\\\\
          A\\,\\bar f - A_a\\,\\dfrac{a + 2L}{3}, & a < L \\le b,\\\\
          A_c\\,\\dfrac{c + 2L}{3}, & b < L < c,\\\\
          0, & L \\ge c,
          \\end{cases}

with :math:`\\bar f = (a + b + c)/3` and :math:`A_a`, :math:`A_c` the cut-off areas above.
Both pieces agree at L = b, so the integral, like the area, is continuous in the nodal
values.

References
----------
Elementary geometry of linear interpolation on a simplex; no source to cite.
"""
from __future__ import annotations

import numpy as np

__all__ = ["check_triangle_mesh", "triangle_areas", "superlevel_area", "superlevel_integral", "superlevel_measures",
           "neighbour_min"]


def check_triangle_mesh(points, triangles):
    """``(points, triangles)`` as float (N, 2) and integer (M, 3) arrays, or ValueError naming
    what is wrong (shape, dtype, indices out of range)."""
    pts = np.asarray(points, dtype=float)
    tri = np.asarray(triangles)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"mesh: points must have shape (N, 2), got {pts.shape}")
    if tri.ndim != 2 or tri.shape[1] != 3 or not np.issubdtype(tri.dtype, np.integer):
        raise ValueError(f"mesh: triangles must be an integer array of shape (M, 3), got {tri.shape} {tri.dtype}")
    if tri.size and (tri.min() < 0 or tri.max() >= pts.shape[0]):
        raise ValueError(f"mesh: triangle indices out of range 0..{pts.shape[0] - 1} "
                         f"(got {tri.min()}..{tri.max()})")
    return pts, tri


def triangle_areas(points, triangles) -> np.ndarray:
    """Unsigned area of each triangle, shape (M,)."""
    pts, tri = check_triangle_mesh(points, triangles)
    p0, p1, p2 = pts[tri[:, 0]], pts[tri[:, 1]], pts[tri[:, 2]]
    e1, e2 = p1 - p0, p2 - p0
    return 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])


def superlevel_area(points, triangles, values, level: float, *, per_triangle: bool = False,
                    areas=None):
    """Area of {x : f_h(x) ≥ level} for the P1 interpolant f_h of nodal ``values``.

    Parameters
    ----------
    points : array_like, shape (N, 2)
        Node coordinates.
    triangles : array_like of int, shape (M, 3)
        Vertex indices per triangle.
    values : array_like, shape (N,)
        Nodal values (finite).
    level : float
        The level L.
    per_triangle : bool, optional
        Return the area inside each triangle (shape (M,)) instead of the total.
    areas : array_like, shape (M,), optional
        The triangles' areas, :func:`triangle_areas` of the same mesh, for callers
        that measure many fields on one mesh (the solver's monitor); computed if omitted.

    Returns
    -------
    float or numpy.ndarray
        The area (the units of ``points`` squared).

    Notes
    -----
    The closed form per triangle is in the module Notes; it is exact for the
    interpolant, so for a field that is linear on the whole mesh it is the exact
    area of the field's superlevel set, and for a smooth field it converges at
    second order in the mesh size (tests/mesh/test_measures.py).
    """
    area, frac, _ = _cut(points, triangles, values, level, areas)
    out = area * frac
    return out if per_triangle else float(out.sum())


def superlevel_integral(points, triangles, values, level: float, *, per_triangle: bool = False,
                        areas=None):
    """Integral of the P1 interpolant f_h of nodal ``values`` over {x : f_h(x) ≥ level}.

    Parameters and returns as :func:`superlevel_area` (the result in the units of
    ``values`` times those of ``points`` squared).

    Notes
    -----
    The closed form per triangle is in the module Notes: exact for the interpolant,
    and continuous in the nodal values, where the sum of the lumped masses of the
    nodes at or above the level jumps whenever a node crosses it.
    """
    area, _, integral = _cut(points, triangles, values, level, areas)
    out = area * integral
    return out if per_triangle else float(out.sum())


def superlevel_measures(points, triangles, values, level: float, *, areas=None) -> tuple[float, float]:
    """``(superlevel_area, superlevel_integral)`` of the same field and level, from one cut."""
    area, frac, integral = _cut(points, triangles, values, level, areas)
    return float((area * frac).sum()), float((area * integral).sum())


def _cut(points, triangles, values, level, areas):
    """Per triangle: area, the fraction of it where f_h ≥ level, and ∫ f_h over that part / area."""
    pts, tri = check_triangle_mesh(points, triangles)
    f = np.asarray(values, dtype=float)
    if f.shape != (pts.shape[0],):
        raise ValueError(f"values: expected shape ({pts.shape[0]},), got {f.shape}")
    if not np.all(np.isfinite(f)):
        raise ValueError("values: must be finite")
    level = float(level)
    if not np.isfinite(level):
        raise ValueError(f"level: must be finite, got {level!r}")
    if areas is None:
        area = triangle_areas(pts, tri)
    else:
        area = np.asarray(areas, dtype=float)
        if area.shape != (tri.shape[0],):
            raise ValueError(f"areas: expected shape ({tri.shape[0]},), got {area.shape}")
    a, b, c = np.sort(f[tri], axis=1).T
    whole = level <= a
    frac = np.where(whole, 1.0, 0.0)
    mean = (a + b + c) / 3.0
    integral = np.where(whole, mean, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        low = (a < level) & (level <= b)          # b > a and c > a here
        cut_a = (level - a) ** 2 / ((b - a) * (c - a))
        frac = np.where(low, 1.0 - cut_a, frac)
        integral = np.where(low, mean - cut_a * (a + 2.0 * level) / 3.0, integral)
        high = (b < level) & (level < c)          # c > b and c > a here
        cut_c = (c - level) ** 2 / ((c - a) * (c - b))
        frac = np.where(high, cut_c, frac)
        integral = np.where(high, cut_c * (c + 2.0 * level) / 3.0, integral)
    return area, frac, integral


def neighbour_min(triangles, values) -> np.ndarray:
    """Per node, the smallest of ``values`` over the node and its mesh neighbours.

    The neighbours of a node are the vertices of the triangles that hold it.  A node
    of the set {f ≥ L} with ``neighbour_min < L`` is on the set's boundary (some
    edge from it leaves the set); the others are interior nodes.  Nodes in no
    triangle get their own value.

    Parameters
    ----------
    triangles : array_like of int, shape (M, 3)
        Vertex indices per triangle, each below N.
    values : array_like, shape (N,)
        Nodal values.

    Returns
    -------
    numpy.ndarray
        Shape (N,).
    """
    f = np.asarray(values, dtype=float)
    tri = np.asarray(triangles)
    if f.ndim != 1:
        raise ValueError(f"values: expected shape (N,), got {f.shape}")
    if tri.size and tri.max() >= f.size:
        raise ValueError(f"values: {f.size} values, but the triangles refer to node {int(tri.max())}")
    out = f.copy()
    tri_min = f[tri].min(axis=1) if tri.size else np.empty(0)
    for a in range(3):
        np.minimum.at(out, tri[:, a], tri_min)
    return out
