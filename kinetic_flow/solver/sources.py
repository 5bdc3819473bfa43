"""Local source terms integrated exactly over a split step.

Each source is a pure function ``(U, dt, ctx) -> U`` acting node by node
(vectorised), exact for frozen density so that positivity needs no time-step
restriction:

- gravity: :math:`\\mathbf m \\leftarrow \\mathbf m + \\rho\\mathbf g\\,\\Delta t`,
  internal energy unchanged (E changes by the kinetic energy);
- collisional cooling with rate :math:`\\zeta = A\\sqrt\\theta` (Haff's law; the
  quasi-2D plates' collisional cooling has the same form and is added to A):
  :math:`\\theta(\\Delta t) = \\theta_0/(1 + \\zeta_0\\Delta t/2)^2`;
- Coulomb friction against the front/back plates, deceleration
  :math:`a = 2\\mu_w p/(\\rho D)` opposing u, with p the total pressure
  (``model.plate_pressure = "total"``, default: collisional and enduring
  contacts with the plates both transmit the normal stress) or the
  frictional pressure only (``"frictional"``):
  :math:`|\\mathbf u| \\leftarrow \\max(|\\mathbf u| - a\\,\\Delta t, 0)` (grains stop,
  never reverse); the kinetic energy removed goes to the plates.

References
----------
.. [1] P. K. Haff, J. Fluid Mech. 134 (1983) 401–430 (homogeneous cooling).
.. [2] Plate friction: a depth-averaged Coulomb law, as in depth-averaged
   granular flow models (e.g. S. B. Savage and K. Hutter, J. Fluid Mech. 199
   (1989) 177–215); the constants here are model parameters.
"""
from __future__ import annotations

import numpy as np

__all__ = ["gravity", "cooling", "plate_friction", "SOURCES"]


def gravity(U, dt, ctx):
    """Exact gravity update (ctx.g = (gx, gy))."""
    gx, gy = ctx.g
    rho = U[:, 0]
    mx0, my0 = U[:, 1].copy(), U[:, 2].copy()
    U[:, 1] += dt * rho * gx
    U[:, 2] += dt * rho * gy
    U[:, 3] += 0.5 * ((U[:, 1] ** 2 + U[:, 2] ** 2) - (mx0 ** 2 + my0 ** 2)) / rho
    return U


def cooling(U, dt, ctx):
    """Exact Haff cooling of θ at frozen ν and u (ctx.cooling_rate(nu, theta) -> ζ, 1/s)."""
    th = ctx.thermo
    nu, _, theta = th.state(U)
    zeta = ctx.cooling_rate(nu, theta)
    theta_new = theta / (1.0 + 0.5 * zeta * dt) ** 2
    rho = U[:, 0]
    U[:, 3] += rho * th.cv * (theta_new - theta)
    return U


def plate_friction(U, dt, ctx):
    """Exact Coulomb friction against the plates (ctx.plate_mu, ctx.depth)."""
    th = ctx.thermo
    rho = U[:, 0]
    nu, u, theta, p = th.primitive(U)
    if ctx.plate_pressure == "frictional":  # enduring contacts only
        p = th.pf(nu)
    a = 2.0 * ctx.plate_mu * p / (rho * ctx.depth)
    speed = np.hypot(u[:, 0], u[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(speed > 0, np.maximum(speed - a * dt, 0.0) / speed, 0.0)
    ke_old = 0.5 * rho * speed ** 2
    U[:, 1] *= factor
    U[:, 2] *= factor
    U[:, 3] += 0.5 * rho * (speed * factor) ** 2 - ke_old
    return U


SOURCES = {"gravity": gravity, "cooling": cooling, "plate_friction": plate_friction}
