"""Continuum (P1 mesh) fields onto an analysis grid.

The input is plain arrays, so this does not depend on the solver: node
coordinates ``points (N, 2)`` in metres, triangles ``(M, 3)`` (node
indices), nodal ``velocity (N, 2)`` in m/s, nodal ``theta (N,)`` in m²/s²
(temperature per unit mass per degree of freedom) and optionally the solid
fraction ``nu (N,)``.

Projection
----------
* Values: the P1 field is *evaluated* at each grid point (linear
  interpolation inside the containing triangle), which is exact for the
  finite-element function.  Grid points outside every triangle (inside the
  intruder, outside the domain) are NaN.  ``T = 2 theta``.
* Gradients, two documented options:

  - ``"grid"`` (default): the grid scheme of
    :mod:`~kinetic_flow.analysis.gradients` applied to the interpolated
    velocity -- the same scheme as for PIV data;
  - ``"recovered"``: the constant per-triangle gradients of the P1 field
    are area-averaged to the nodes, :math:`(\\nabla u)_i = \\sum_{K\\ni i}
    |K| (\\nabla u)_K / \\sum_{K\\ni i} |K|` (exact for linear fields), and
    those nodal gradients are interpolated to the grid like the values.

Point location uses the ``k`` triangles with the nearest centroids
(:class:`scipy.spatial.cKDTree`) and barycentric coordinates; for shape-regular
meshes the containing triangle is always among them.

References
----------
.. [1] O. C. Zienkiewicz and J. Z. Zhu, "The superconvergent patch recovery
   and a posteriori error estimates", Int. J. Numer. Meth. Eng. 33, 1331
   (1992) (gradient recovery by nodal averaging).
.. [2] M. Y. Karim and E. I. Corwin, "Universality in quasi-2D granular shock
   fronts above an intruder", Eqs. (2)-(4).
"""
from __future__ import annotations

import logging

import numpy as np
from scipy.spatial import cKDTree

from ..kinematics import nodal_gradients as _nodal_gradients
from ..mesh.measures import check_triangle_mesh

from .grid import Grid, MeanFields
from .indicators import temperature_from_theta

__all__ = ["locate", "interpolate_p1", "nodal_gradients", "mesh_to_grid", "read_mesh_npz"]

logger = logging.getLogger(__name__)


def _nodal(a, n, name, width=None):
    a = np.asarray(a, dtype=float)
    want = (n,) if width is None else (n, width)
    if a.shape != want:
        raise ValueError(f"mesh: {name} must have shape {want}, got {a.shape}")
    return a


def locate(points, triangles, q, k: int = 12, tol: float = 1e-10):
    """Containing triangle and barycentric coordinates of query points.

    Returns
    -------
    tri : ndarray of int
        ``(Q,)`` triangle index, -1 where no triangle contains the point.
    bary : ndarray
        ``(Q, 3)`` barycentric coordinates (NaN where ``tri == -1``).
    """
    p, t = check_triangle_mesh(points, triangles)
    q = np.asarray(q, dtype=float).reshape(-1, 2)
    k = min(k, len(t))
    _, cand = cKDTree(p[t].mean(axis=1)).query(q, k=k)
    cand = cand.reshape(len(q), k)
    a, b, c = (p[t[cand, i]] for i in range(3))                  # (Q, k, 2)
    v0, v1, v2 = b - a, c - a, q[:, None, :] - a
    det = v0[..., 0] * v1[..., 1] - v0[..., 1] * v1[..., 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        l1 = (v2[..., 0] * v1[..., 1] - v2[..., 1] * v1[..., 0]) / det
        l2 = (v0[..., 0] * v2[..., 1] - v0[..., 1] * v2[..., 0]) / det
    lam = np.stack([1 - l1 - l2, l1, l2], axis=-1)               # (Q, k, 3)
    inside = np.all(lam >= -tol, axis=-1) & np.isfinite(det) & (det != 0)
    first = np.argmax(inside, axis=1)
    found = inside[np.arange(len(q)), first]
    tri = np.where(found, cand[np.arange(len(q)), first], -1)
    bary = np.where(found[:, None], lam[np.arange(len(q)), first], np.nan)
    return tri, bary


def interpolate_p1(triangles, values, tri, bary) -> np.ndarray:
    """Evaluate nodal P1 ``values`` ``(N, ...)`` at located points (NaN outside)."""
    t = np.asarray(triangles)
    vals = np.asarray(values, dtype=float)
    safe = np.where(tri >= 0, tri, 0)
    nodes = vals[t[safe]]                                      # (Q, 3, ...)
    w = bary.reshape(bary.shape + (1,) * (vals.ndim - 1))
    out = (nodes * w).sum(axis=1)
    out[tri < 0] = np.nan
    return out


def nodal_gradients(points, triangles, values) -> np.ndarray:
    """Area-averaged nodal gradients of a P1 field.

    Parameters
    ----------
    values : array_like
        ``(N,)`` or ``(N, m)`` nodal values.

    Returns
    -------
    ndarray
        ``(N, 2)`` or ``(N, m, 2)``: ``[..., 0]`` is d/dx, ``[..., 1]`` d/dy,
        in the units of ``values`` per unit of ``points``.

    Notes
    -----
    On triangle :math:`K` the P1 gradient is constant,
    :math:`\\nabla u_K = \\sum_i u_i \\nabla\\lambda_i`; nodal values are
    :math:`\\sum_{K\\ni i}|K|\\nabla u_K / \\sum_{K\\ni i}|K|` [1]_.

    References
    ----------
    .. [1] Zienkiewicz & Zhu (1992).
    """
    p, t = check_triangle_mesh(points, triangles)
    return _nodal_gradients(p, t, values)  # shared with the solver's output fields


def mesh_to_grid(points, triangles, velocity, theta, R: float, *, origin=(0.0, 0.0), spacing: float = 0.02,
                 bounds=None, nu=None, gradients: str = "grid", source: str = "mesh") -> MeanFields:
    """Project P1 mesh fields onto a uniform grid in intruder coordinates.

    Parameters
    ----------
    points : (N, 2) array
        Node coordinates, metres, y up.
    triangles : (M, 3) int array
    velocity : (N, 2) array
        Nodal velocity, m/s.
    theta : (N,) array
        Nodal temperature per unit mass per degree of freedom, m²/s².
    R : float
        Intruder size, m.
    origin : (float, float)
        Position of the intruder's corner in the mesh coordinates, m.
    spacing : float
        Grid spacing, units of R.
    bounds : (xmin, xmax, ymin, ymax), optional
        Grid extent in units of R; default the mesh's bounding box.
    nu : (N,) array, optional
        Solid fraction (becomes ``MeanFields.phi``).
    gradients : {"grid", "recovered"}
        Gradient projection (see the module notes).
    source : str
        Name stored on the result, for messages.

    Returns
    -------
    MeanFields
        With ``T = 2 theta`` and, for ``"recovered"``, ``gradients`` set.

    Notes
    -----
    At a grid point :math:`\\mathbf x` in triangle :math:`K` with barycentric
    coordinates :math:`\\lambda_i`: :math:`\\mathbf v(\\mathbf x) = \\sum_i
    \\lambda_i \\mathbf v_i`, :math:`T = 2\\sum_i\\lambda_i\\theta_i`.

    References
    ----------
    .. [1] Zienkiewicz & Zhu (1992) (``"recovered"`` gradients).
    .. [2] Karim & Corwin, Eq. (2) (:math:`T`).
    """
    p, t = check_triangle_mesh(points, triangles)
    n = len(p)
    vel = _nodal(velocity, n, "velocity", 2)
    th = _nodal(theta, n, "theta")
    if not (R > 0):
        raise ValueError(f"mesh_to_grid: R must be positive, got {R!r}")
    if gradients not in ("grid", "recovered"):
        raise ValueError(f"mesh_to_grid: gradients must be 'grid' or 'recovered', got {gradients!r}")
    pr = (p - np.asarray(origin, float)) / R
    if bounds is None:
        bounds = (pr[:, 0].min(), pr[:, 0].max(), pr[:, 1].min(), pr[:, 1].max())
    x0, x1, y0, y1 = bounds
    grid = Grid(np.arange(x0, x1 + 0.5 * spacing, spacing), np.arange(y0, y1 + 0.5 * spacing, spacing))
    X, Y = grid.mesh()
    tri, bary = locate(pr, t, np.column_stack([X.ravel(), Y.ravel()]))
    shape = grid.shape
    cols = [vel, temperature_from_theta(th)[:, None]]
    if nu is not None:
        cols.append(_nodal(nu, n, "nu")[:, None])
    grads = None
    if gradients == "recovered":
        gn = nodal_gradients(p, t, vel)                          # (N, 2, 2) per metre
        cols.append(gn.reshape(n, 4))
    vals = interpolate_p1(t, np.hstack(cols), tri, bary)
    u, v, T = (vals[:, i].reshape(shape) for i in range(3))
    phi = vals[:, 3].reshape(shape) if nu is not None else None
    if gradients == "recovered":
        g = vals[:, -4:]
        grads = {name: g[:, i].reshape(shape) for i, name in enumerate(("dudx", "dudy", "dvdx", "dvdy"))}
    logger.debug("mesh_to_grid: %d nodes -> grid %s, %d points inside", n, shape, int((tri >= 0).sum()))
    return MeanFields(grid, u, v, T, phi=phi, gradients=grads, source=source)


def read_mesh_npz(path) -> dict:
    """Read P1 mesh fields from an ``.npz`` file (solver output), by file layout only.

    Two layouts are accepted:

    * the solver's public result format (``result.npz``): ``points (N, 2)``
      m, ``triangles (M, 3)``, nodal ``field_ux``, ``field_uy`` (m/s),
      ``field_theta`` (m²/s²) and optionally ``field_nu``;
    * plain arrays: ``points``, ``triangles``, ``velocity (N, 2)`` m/s,
      ``theta (N,)`` m²/s², optional ``nu (N,)``.

    Returns
    -------
    dict
        ``points, triangles, velocity, theta`` and ``nu`` (or None), shapes
        checked, ready for :func:`mesh_to_grid`.
    """
    where = str(path)
    try:
        z = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{where}: not a readable .npz file ({exc})") from exc
    with z:
        keys = set(z.files)
        if "field_ux" in keys or "field_theta" in keys:
            need = {"points": "points", "triangles": "triangles", "ux": "field_ux", "uy": "field_uy",
                    "theta": "field_theta"}
            nu_key = "field_nu"
        else:
            need = {"points": "points", "triangles": "triangles", "velocity": "velocity", "theta": "theta"}
            nu_key = "nu"
        missing = [v for v in need.values() if v not in keys]
        if missing:
            raise ValueError(f"{where}: key(s) {', '.join(map(repr, missing))} missing from mesh fields")
        out = {k: np.asarray(z[v]) for k, v in need.items()}
        out["nu"] = np.asarray(z[nu_key]) if nu_key in keys else None
    if "ux" in out:
        ux, uy = out.pop("ux"), out.pop("uy")
        if ux.shape != uy.shape:
            raise ValueError(f"{where}: field_ux and field_uy shapes differ: {ux.shape} vs {uy.shape}")
        out["velocity"] = np.stack([ux, uy], axis=-1)
    try:
        p, _ = check_triangle_mesh(out["points"], out["triangles"])
        _nodal(out["velocity"], len(p), "velocity", 2)
        _nodal(out["theta"], len(p), "theta")
        if out["nu"] is not None:
            _nodal(out["nu"], len(p), "nu")
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    return out
