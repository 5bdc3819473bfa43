"""Derived fields, integral monitors and the direct force on the intruder.

Nodal gradients are the documented projection of the element-constant P1
gradients: the area-weighted average over the triangles around each node,

.. math:: (\\nabla u)_i = \\frac{\\sum_{K \\ni i} |K| (\\nabla u)_K}{\\sum_{K \\ni i} |K|},

from which ``|∇·u|``, γ̇ = (d₁ − d₂)/2 and d₁, d₂ follow pointwise
(:func:`kinetic_flow.kinematics.nodal_gradients`, shared with the analysis).

The direct force on the intruder per unit depth is the traction integral

.. math:: \\mathbf F = \\oint_{\\text{intruder}} (p\\,\\mathbf n - \\boldsymbol\\tau\\,\\mathbf n)\\,ds,

with n the domain's outward normal (pointing into the intruder), p the total
(kinetic + frictional) pressure and τ the viscous stress of the parabolic
step (kinetic shear and bulk viscosity plus Schaeffer's frictional viscosity).  Lift is F_x (positive towards +x, the curved side of the superdisk),
drag is −F_y (positive along the falling stream).  Multiply by the cell depth
for newtons.
"""
from __future__ import annotations

import numpy as np
from skfem import ElementTriP1, FacetBasis, Functional

from ..kinematics import divergence, nodal_gradients, shear_rate, strain_eigenvalues

__all__ = ["derived_fields", "intruder_force", "intruder_traction", "facet_basis", "Monitors", "boundary_mass_flux",
           "DENSE_FRACTION"]

#: the dense zone of the monitors and results: ν ≥ DENSE_FRACTION (issue #3's dense pile, ν ≥ 0.5)
DENSE_FRACTION = 0.5


def derived_fields(mesh, thermo, U) -> dict:
    """Per-node ν, u, θ, p, ∇·u, ``|∇·u|``, γ̇, d₁, d₂ (SI)."""
    nu, u, theta, p = thermo.primitive(U)
    g = nodal_gradients(mesh.p.T, mesh.t.T, u)  # (N, 2 components, 2 directions)
    gu, gv = g[:, 0], g[:, 1]
    d1, d2 = strain_eigenvalues(gu[:, 0], gu[:, 1], gv[:, 0], gv[:, 1])
    return {
        "nu": nu, "ux": u[:, 0], "uy": u[:, 1], "theta": theta, "p": p,
        "div": gu[:, 0] + gv[:, 1], "abs_div": divergence(gu[:, 0], gv[:, 1]),
        "shear": shear_rate(gu[:, 0], gu[:, 1], gv[:, 0], gv[:, 1]), "d1": d1, "d2": d2,
    }


@Functional
def _fx(w):
    tn = _traction_visc(w)
    return w["p"] * w.n[0] - tn[0]


@Functional
def _fy(w):
    tn = _traction_visc(w)
    return w["p"] * w.n[1] - tn[1]


def _traction_visc(w):
    ux, uy = w["ux"].grad, w["uy"].grad
    mu, lam = w["mu"], w["lam"]
    div = ux[0] + uy[1]
    txx = mu * (2 * ux[0] - div) + lam * div
    tyy = mu * (2 * uy[1] - div) + lam * div
    txy = mu * (ux[1] + uy[0])
    return (txx * w.n[0] + txy * w.n[1], txy * w.n[0] + tyy * w.n[1])


def facet_basis(mesh, group: str = "intruder"):
    """The P1 FacetBasis of ``group`` for :func:`intruder_force`, to build once and pass again.

    skfem's ``interpolate`` recomputes the basis's ``split_indices`` (an ``np.unique`` of
    its dofs) at every call; for a scalar element they never change, so this basis returns
    the first result.  That was 72 % of a call (2.4 ms of 3.4 per field, default mesh); the
    interpolated values are the same bits.  :meth:`~kinetic_flow.solver.setup.Problem.intruder_force`
    keeps one per problem (the monitor asks every 10 steps).
    """
    fb = FacetBasis(mesh, ElementTriP1(), facets=mesh.boundaries[group])
    indices = fb.split_indices()
    fb.split_indices = lambda: indices
    return fb


def _traction_fields(thermo, closure, U, fb):
    """The interpolated fields of the traction integrand on the facet basis ``fb``."""
    nu, u, theta, p = thermo.primitive(U)
    nq, tq = fb.interpolate(nu), fb.interpolate(np.maximum(theta, 0.0))
    mu = closure.kinetic.shear_viscosity(np.asarray(nq), np.asarray(tq))
    lam = closure.kinetic.bulk_viscosity(np.asarray(nq), np.asarray(tq))
    ux, uy = fb.interpolate(u[:, 0]), fb.interpolate(u[:, 1])
    if closure.frictional is not None:  # Schaeffer viscosity of the dense pile, as in the parabolic step
        gx, gy = ux.grad, uy.grad
        i2 = 0.25 * (gx[0] - gy[1]) ** 2 + (0.5 * (gx[1] + gy[0])) ** 2
        pf = closure.frictional.pressure(np.asarray(nq))
        mu = mu + np.where(pf > 0, closure.frictional.viscosity(pf, i2), 0.0)
    return dict(p=fb.interpolate(p), ux=ux, uy=uy, mu=mu, lam=lam)


def intruder_force(mesh, thermo, closure, U, group: str = "intruder", basis=None) -> tuple[float, float]:
    """(lift, drag) per unit depth (N/m) from the traction integral (module Notes).

    ``basis``: :func:`facet_basis` of ``mesh`` and ``group``, kept by a caller that asks
    again (built here otherwise).
    """
    fb = facet_basis(mesh, group) if basis is None else basis
    kw = _traction_fields(thermo, closure, U, fb)
    fx = float(_fx.assemble(fb, **kw))
    fy = float(_fy.assemble(fb, **kw))
    return fx, -fy


@Functional
def _px(w):
    return w["p"] * w.n[0]


def intruder_traction(mesh, thermo, closure, U, group: str = "intruder") -> dict:
    """The traction integral of :func:`intruder_force` facet by facet (N/m per facet).

    Returns ``facets`` (F,; mesh facet indices), ``midpoints`` (F, 2; m), ``length`` (F,; m),
    ``lift`` and ``drag`` (F,; their sums are :func:`intruder_force`'s) and ``lift_pressure``
    (F,; the p n_x part of the lift), all in the facet basis's order.  Where along the
    intruder the lift comes from.
    """
    fb = facet_basis(mesh, group)
    kw = _traction_fields(thermo, closure, U, fb)
    facets = np.asarray(fb.find)
    ends = mesh.p[:, mesh.facets[:, facets]]          # (2 coords, 2 ends, F)
    return dict(facets=facets, midpoints=0.5 * (ends[:, 0] + ends[:, 1]).T,
                length=np.hypot(*(ends[:, 1] - ends[:, 0])),
                lift=_fx.elemental(fb, **kw), drag=-_fy.elemental(fb, **kw),
                lift_pressure=_px.elemental(fb, p=kw["p"]))


def boundary_mass_flux(ops, U, group: str) -> float:
    """Outward mass flux ∮ m_h·n ds through a group (kg/(m s)), from the nodal normals and weights."""
    nodes = ops.boundary_nodes[group]
    mn = (U[nodes, 1:3] * ops.boundary_normals[group]).sum(1)
    return float((mn * ops.boundary_weights[group]).sum())


class Monitors:
    """Integral quantities recorded along a run (pile mass, dense area, lift, drag, residual)."""

    keys = ("t", "pile_mass", "dense_area", "lift", "drag", "residual", "inflow", "outflow", "dt")

    def __init__(self, dense_threshold: float = DENSE_FRACTION):
        self.dense_threshold = dense_threshold
        self.rows: list[tuple] = []

    def record(self, **vals):
        self.rows.append(tuple(float(vals[k]) for k in self.keys))

    def array(self) -> dict:
        a = np.array(self.rows, dtype=float).reshape(-1, len(self.keys))
        return {k: a[:, i] for i, k in enumerate(self.keys)}
