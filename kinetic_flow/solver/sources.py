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

Inside the stages (``numerics.source_split = "stage"``, :mod:`~.simulation`) each source has a
second form ``(W, dt, ctx, prim) -> W`` that acts on a forward-Euler stage's result W with its
coefficients frozen at the stage's input state (``prim`` = (ν, u, θ, p) there), composed by
:func:`stage_step` so that the stage leaves a steady state of the summed rates unchanged whatever
Δt.

References
----------
.. [1] P. K. Haff, J. Fluid Mech. 134 (1983) 401–430 (homogeneous cooling).
.. [2] Plate friction: a depth-averaged Coulomb law, as in depth-averaged
   granular flow models (e.g. S. B. Savage and K. Hutter, J. Fluid Mech. 199
   (1989) 177–215); the constants here are model parameters.
"""
from __future__ import annotations

import numpy as np

__all__ = ["gravity", "cooling", "plate_friction", "SOURCES", "gravity_stage", "cooling_stage",
           "plate_friction_stage", "MOMENTUM_FORMS", "ENERGY_FORMS", "stage_step"]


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


def _deceleration(ctx, nu, p, rho):
    """The plate friction's deceleration a = 2 μ_w p/(ρ D), p the frictional pressure only with
    ``ctx.plate_pressure = "frictional"`` (enduring contacts)."""
    if ctx.plate_pressure == "frictional":
        p = ctx.thermo.pf(nu)
    return 2.0 * ctx.plate_mu * p / (rho * ctx.depth)


def _coulomb(U, speed, a, dt):
    """|u| ← max(|u| − a Δt, 0) at fixed ρ and direction (never reversed), the internal energy kept
    (the kinetic energy removed goes to the plates)."""
    rho = U[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(speed > 0, np.maximum(speed - a * dt, 0.0) / speed, 0.0)
    ke_old = 0.5 * rho * speed ** 2
    U[:, 1] *= factor
    U[:, 2] *= factor
    U[:, 3] += 0.5 * rho * (speed * factor) ** 2 - ke_old
    return U


def plate_friction(U, dt, ctx):
    """Exact Coulomb friction against the plates (ctx.plate_mu, ctx.depth)."""
    nu, u, _, p = ctx.thermo.primitive(U)
    a = _deceleration(ctx, nu, p, U[:, 0])
    return _coulomb(U, np.hypot(u[:, 0], u[:, 1]), a, dt)


SOURCES = {"gravity": gravity, "cooling": cooling, "plate_friction": plate_friction}


# -- forms applied inside each forward-Euler stage (numerics.source_split = "stage") ---------------

def gravity_stage(W, dt, ctx, prim):
    """:func:`gravity` on a stage's result (momentum only; :func:`stage_step` books its work)."""
    return gravity(W, dt, ctx)


def plate_friction_stage(W, dt, ctx, prim):
    r"""Exact Coulomb plate friction on a stage's result, the deceleration a frozen at the stage's
    input state (momentum only; :func:`stage_step` books its work).

    Notes
    -----
    :math:`|\mathbf u| \leftarrow \max(|\mathbf u(W)| - a_0\Delta t, 0)`,
    :math:`a_0 = 2\mu_w p_0/(\rho_0 D)` (the implicit, backward-Euler Coulomb step: the
    projection of the velocity that the other rates produce). Applied after gravity within the
    same stage it holds a node at rest exactly where the summed other accelerations f satisfy
    |f| ≤ a₀, and lets a steady sliding node keep f = a₀ û, for every Δt. As two Strang halves
    around the stages (:func:`plate_friction`) a resting node holds only |f| ≤ a/2 and one
    with a/2 < |f| < a creeps at (|f| − a/2)Δt (reports, *Version 0.9.5*).
    """
    nu0, _, _, p0 = prim
    a = _deceleration(ctx, nu0, p0, ctx.thermo.rho_p * nu0)
    rho = W[:, 0]
    return _coulomb(W, np.hypot(W[:, 1] / rho, W[:, 2] / rho), a, dt)


def cooling_stage(W, dt, ctx, prim):
    r"""Haff cooling of a stage's result W, the rate frozen at the stage's input state.

    Notes
    -----
    .. math:: \theta^{new} = \frac{\theta(W)}{1 + \zeta(\nu_0, \theta_0)\,\Delta t},

    ν₀, θ₀ the stage's input state (``prim``): a state whose hyperbolic (and other) heating
    balances ζ(ν₀, θ₀) θ₀ is left unchanged for every Δt, where the exact flow of
    :func:`cooling` over Δt, θ/(1 + ζΔt/2)², would not. First order in time (a transient wants
    :func:`cooling`, Strang split); positive for every Δt.
    """
    th = ctx.thermo
    nu0, _, theta0, _ = prim
    zeta = ctx.cooling_rate(nu0, theta0)
    _, _, theta = th.state(W)
    W[:, 3] += W[:, 0] * th.cv * (theta / (1.0 + zeta * dt) - theta)
    return W


#: Stage forms of the sources that change the momentum (internal energy kept) and of those that
#: change the internal energy only (numerics.source_split = "stage"; :func:`stage_step`).
MOMENTUM_FORMS = {gravity: gravity_stage, plate_friction: plate_friction_stage}
ENERGY_FORMS = {cooling: cooling_stage}


def stage_step(sources):
    r"""The sources' step inside each forward-Euler stage: a callable
    ``(W, dt, ctx, prim, constrain=None) -> W``.

    Parameters
    ----------
    sources : sequence of callables
        Strang sources (:data:`SOURCES`), each with a stage form in :data:`MOMENTUM_FORMS` or
        :data:`ENERGY_FORMS`.

    Notes
    -----
    On a stage's result W = U + Δt R(U) (R the hyperbolic and explicit parabolic rates, ``prim``
    the primitives of U) it applies the momentum forms (gravity, then the plate friction: the
    Coulomb projection of the velocity they leave), then adds

    .. math:: \Delta e = \frac{|\mathbf m^{new} - \mathbf m(W)|^2}{2\rho} \ge 0

    to the internal energy (the sources' work is then :math:`\mathbf u^{new}\cdot\delta\mathbf m`,
    backward-Euler), then the energy forms (cooling). The forward-Euler stage alone takes
    :math:`\Delta t^2 |R_m|^2/(2\rho)` from the internal energy of a node whose momentum rate
    R_m is not zero; at a steady state R_m is what the momentum sources take back, δm = −Δt R_m,
    and Δe returns exactly that, so a state U* with R(U*) + Q(U*) = 0 (Q the sources' rates,
    the friction a set-valued law) is a fixed point of the stage for every Δt. ``constrain``
    (the boundary post-processing, called after the momentum forms) counts as one of them: a
    wall's reaction, which takes the normal momentum a stage pushes into the wall, is booked
    the same way. Δe ≥ 0 keeps the
    stage in the invariant domain. Without Δe the fixed point's energy balance carries
    −Δt|R_m|²/(2ρ), which in the default scene's free-fall stream is about 9 times the cooling
    (reports, *Version 0.9.6*).
    """
    unknown = [getattr(f, "__name__", repr(f)) for f in sources if f not in MOMENTUM_FORMS and f not in ENERGY_FORMS]
    if unknown:
        raise ValueError(f"numerics.source_split: 'stage' needs a stage form of every source; none for {unknown}")
    momentum = tuple(MOMENTUM_FORMS[f] for f in sources if f in MOMENTUM_FORMS)
    energy = tuple(ENERGY_FORMS[f] for f in sources if f in ENERGY_FORMS)

    def step(W, dt, ctx, prim, constrain=None):
        m0x, m0y = W[:, 1].copy(), W[:, 2].copy()
        for f in momentum:
            W = f(W, dt, ctx, prim)
        if constrain is not None:
            constrain(W)
        if momentum or constrain is not None:
            dmx, dmy = W[:, 1] - m0x, W[:, 2] - m0y
            W[:, 3] += (dmx * dmx + dmy * dmy) / (2.0 * W[:, 0])
        for f in energy:
            W = f(W, dt, ctx, prim)
        return W
    return step
