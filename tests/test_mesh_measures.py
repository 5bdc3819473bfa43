"""kinetic_flow.mesh.measures: the exact superlevel area of a P1 field."""
import math

import numpy as np
import pytest
import skfem

from kinetic_flow.mesh.measures import superlevel_area, triangle_areas


def _square(refine):
    m = skfem.MeshTri.init_sqsymmetric().refined(refine)
    return m.p.T, m.t.T


def _perturbed_square(refine, seed=0):
    """The unit square with its interior nodes moved at random (fixed seed): no mesh line
    is parallel to the level lines below."""
    pts, tri = _square(refine)
    rng = np.random.default_rng(seed)
    h = 1.0 / 2 ** (refine + 1)
    inner = np.all((pts > 1e-12) & (pts < 1 - 1e-12), axis=1)
    pts = pts.copy()
    pts[inner] += rng.uniform(-0.2 * h, 0.2 * h, size=(inner.sum(), 2))
    return pts, tri


def test_triangle_areas_sum_to_the_square():
    pts, tri = _perturbed_square(3)
    assert triangle_areas(pts, tri).sum() == pytest.approx(1.0, rel=1e-14)


@pytest.mark.parametrize("level", [-0.5, 0.0, 0.137, 0.5, 0.9, 1.0, 1.7])
def test_linear_field_is_exact(level):
    # f = x + y/2 is linear, so its P1 interpolant is f itself and the area is the
    # exact area of {x + y/2 >= L} in the unit square (a trapezoid or triangle)
    pts, tri = _perturbed_square(2)
    f = pts[:, 0] + 0.5 * pts[:, 1]
    ys = np.linspace(0.0, 1.0, 200001)
    # the width of {x >= L - y/2} at height y, integrated by the trapezoid rule (exact for a
    # piecewise-linear width up to the two kinks, far below the tolerance)
    width = np.clip(1.0 - (level - 0.5 * ys), 0.0, 1.0)
    exact = float(np.sum(0.5 * (width[1:] + width[:-1]) * np.diff(ys)))
    assert superlevel_area(pts, tri, f, level) == pytest.approx(exact, abs=1e-9)


def test_levels_outside_the_range_and_at_vertices():
    pts, tri = _square(2)
    f = pts[:, 0]
    assert superlevel_area(pts, tri, f, -1.0) == pytest.approx(1.0, rel=1e-14)
    assert superlevel_area(pts, tri, f, 1.0) == 0.0      # only the edge x = 1 reaches it
    assert superlevel_area(pts, tri, f, 2.0) == 0.0
    # a level through mesh nodes (x = 0.25 is a mesh line): the exact 0.75
    assert superlevel_area(pts, tri, f, 0.25) == pytest.approx(0.75, rel=1e-14)
    # constant field at the level: every triangle counts whole (>=)
    assert superlevel_area(pts, tri, np.full(len(f), 0.3), 0.3) == pytest.approx(1.0, rel=1e-14)


def test_per_triangle_sums_to_total():
    pts, tri = _perturbed_square(3)
    f = np.sin(3 * pts[:, 0]) * np.cos(2 * pts[:, 1])
    per = superlevel_area(pts, tri, f, 0.2, per_triangle=True)
    assert per.shape == (len(tri),)
    assert np.all(per >= 0) and np.all(per <= triangle_areas(pts, tri) * (1 + 1e-14))
    assert per.sum() == pytest.approx(superlevel_area(pts, tri, f, 0.2), rel=1e-14)


def test_second_order_for_a_disc():
    # {1 - r^2/0.16 >= 0} is the disc of radius 0.4 about the centre: area 0.16 pi;
    # the interpolation error of a smooth field is O(h^2), so is the area's
    errors = []
    for k in (3, 4, 5, 6):
        pts, tri = _perturbed_square(k, seed=k)
        r2 = ((pts - 0.5) ** 2).sum(1)
        errors.append(abs(superlevel_area(pts, tri, 1.0 - r2 / 0.16, 0.0) - 0.16 * math.pi))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.8), orders


def test_node_count_is_coarser_than_the_measure():
    # the lumped-mass count of nodes at or above the level, the solver's former dense-zone
    # area, against the exact measure on the same disc: the count's error jumps as nodes
    # cross the level (measured: 5.3e-3, 6.0e-4, 6.0e-4 on these meshes), the measure's
    # falls 4x per halving of h (1.1e-3, 2.6e-4, 6.3e-5)
    count_err, exact_err = [], []
    for k in (4, 5, 6):
        m = skfem.MeshTri.init_sqsymmetric().refined(k)
        pts, tri = m.p.T, m.t.T
        r2 = ((pts - 0.5) ** 2).sum(1)
        f = 1.0 - r2 / 0.16
        lumped = np.bincount(tri.ravel(), weights=np.repeat(triangle_areas(pts, tri) / 3.0, 3),
                             minlength=len(pts))
        count_err.append(abs(lumped[f >= 0.0].sum() - 0.16 * math.pi))
        exact_err.append(abs(superlevel_area(pts, tri, f, 0.0) - 0.16 * math.pi))
    assert all(e < c for e, c in zip(exact_err, count_err))
    assert exact_err[-1] < 0.2 * count_err[-1]


@pytest.mark.parametrize("kwargs, match", [
    (dict(values=np.zeros(3)), "values: expected shape"),
    (dict(values=None), "values: must be finite"),
    (dict(level=math.nan), "level: must be finite"),
])
def test_bad_input(kwargs, match):
    pts, tri = _square(1)
    args = dict(values=np.zeros(len(pts)), level=0.0)
    args.update(kwargs)
    if args["values"] is None:
        args["values"] = np.full(len(pts), np.nan)
    with pytest.raises(ValueError, match=match):
        superlevel_area(pts, tri, args["values"], args["level"])


def test_bad_mesh():
    pts, tri = _square(1)
    with pytest.raises(ValueError, match="points must have shape"):
        superlevel_area(pts.T, tri, np.zeros(len(pts)), 0.0)
    with pytest.raises(ValueError, match="indices out of range"):
        superlevel_area(pts, tri + len(pts), np.zeros(len(pts)), 0.0)


def test_given_areas_are_used_and_checked():
    # the monitor passes the mesh's triangle areas once computed: the same bits as without
    # them, doubled areas double the result (so they are read), a wrong shape names the argument
    pts, tri = _perturbed_square(3)
    f = np.sin(3 * pts[:, 0]) + pts[:, 1]
    areas = triangle_areas(pts, tri)
    assert superlevel_area(pts, tri, f, 0.8, areas=areas) == superlevel_area(pts, tri, f, 0.8)
    assert superlevel_area(pts, tri, f, 0.8, areas=2 * areas) == pytest.approx(
        2 * superlevel_area(pts, tri, f, 0.8), rel=1e-14)
    with pytest.raises(ValueError, match="areas"):
        superlevel_area(pts, tri, f, 0.8, areas=areas[:-1])


def test_neighbour_min_is_the_minimum_over_edge_neighbours():
    # against the mesh's edge list (scikit-fem's facets): min over the node and the far ends of its edges
    m = skfem.MeshTri.init_sqsymmetric().refined(3)
    rng = np.random.default_rng(5)
    f = rng.standard_normal(m.p.shape[1])
    from kinetic_flow.mesh.measures import neighbour_min
    got = neighbour_min(m.t.T, f)
    want = f.copy()
    i, j = m.facets
    np.minimum.at(want, i, f[j])
    np.minimum.at(want, j, f[i])
    np.testing.assert_array_equal(got, want)
    assert np.any(got < f)       # the field is rough: most nodes have a lower neighbour
    with pytest.raises(ValueError, match="values"):
        neighbour_min(m.t.T, f[:-1])       # fewer values than nodes


@pytest.mark.parametrize("level", [-0.5, 0.0, 0.137, 0.5, 0.9, 1.7])
def test_integral_of_a_linear_field_is_exact(level):
    # f = x + y/2 on the unit square: ∫ f over {f >= L}, by a fine midpoint rule in y of the
    # exact integral in x over [max(0, L - y/2), 1] (the x-integral is (x^2/2 + xy/2) there)
    from kinetic_flow.mesh.measures import superlevel_integral
    pts, tri = _perturbed_square(2)
    f = pts[:, 0] + 0.5 * pts[:, 1]
    ys = (np.arange(400000) + 0.5) / 400000
    x0 = np.clip(level - 0.5 * ys, 0.0, 1.0)
    inner = (0.5 * (1 - x0 ** 2) + 0.5 * ys * (1 - x0))
    exact = float(inner.mean())
    assert superlevel_integral(pts, tri, f, level) == pytest.approx(exact, abs=1e-9)


def test_integral_is_continuous_where_the_node_count_jumps():
    # one node's value swept through the level: the lumped count jumps by the node's share,
    # the integral moves by O(change); at the level exactly it equals both one-sided limits
    from kinetic_flow.mesh.measures import superlevel_integral
    pts, tri = _perturbed_square(3)
    f = 0.3 + 0.4 * pts[:, 1]
    k = int(np.argmin(np.abs(pts[:, 1] - 0.5) + np.abs(pts[:, 0] - 0.5)))
    vals = []
    for v in (0.5 - 1e-9, 0.5, 0.5 + 1e-9):
        g = f.copy()
        g[k] = v
        vals.append(superlevel_integral(pts, tri, g, 0.5))
    assert abs(vals[2] - vals[0]) < 1e-8 and abs(vals[1] - vals[0]) < 1e-8
    # a constant field at the level: the whole square, value L
    assert superlevel_integral(pts, tri, np.full(len(f), 0.5), 0.5) == pytest.approx(0.5, rel=1e-14)
    # the integral of f over its set exceeds L times the set's area (f >= L there)
    assert superlevel_integral(pts, tri, f, 0.5) > 0.5 * superlevel_area(pts, tri, f, 0.5)
