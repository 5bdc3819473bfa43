"""How the implicit parabolic step and the local sources join the Runge–Kutta stages.

The two registries of :class:`~.simulation.Simulation`'s splitting choices (module Notes of
:mod:`~.simulation`): ``numerics.split`` (:data:`SPLITS`: Lie or the δ-form of the parabolic step)
and ``numerics.source_split`` (:data:`SOURCE_SPLITS`: Strang halves around the stages or the stage
forms of :func:`~.sources.stage_step` inside them), and the δ-form's per-node admissible fraction
(:func:`admissible_fraction`).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .sources import stage_step

__all__ = ["SPLITS", "SOURCE_SPLITS", "admissible_fraction"]


def _no_rate(sim, U):
    """Lie: no frozen rate."""
    return None, None


def _parabolic_rate(sim, U):
    """δ-form: the parabolic rate at U (:meth:`~.parabolic.Parabolic.explicit_rate`)."""
    if sim.parabolic is None:
        return None, None
    return sim.parabolic.explicit_rate(U)


def _strang(sources):
    """Strang: S(Δt/2) before and after the stages, none inside."""
    return tuple(sources), ()


def _in_stages(sources):
    """The sources' stage step after each forward-Euler stage (:func:`~.sources.stage_step`)."""
    return (), (stage_step(sources),)


#: How the local sources join the stages (``numerics.source_split``; module Notes):
#: ``sources -> (around, inside)``, those applied as Strang halves around the stages and the
#: steps ``(W, dt, ctx, prim, constrain) -> W`` applied inside every stage (``constrain``: the boundary
#: post-processing, :meth:`~.simulation.Simulation._constrain`).
SOURCE_SPLITS: dict[str, Callable] = {"strang": _strang, "stage": _in_stages}


#: How the implicit parabolic step P joins the explicit part (``numerics.split``; module Notes):
#: ``(sim, U^n) -> (rate, explicit)``, the parabolic rate added to every Runge–Kutta stage and
#: what P needs for its δ-form, or ``(None, None)`` (Lie: P after S H S).
SPLITS: dict[str, Callable] = {"lie": _no_rate, "delta": _parabolic_rate}


def admissible_fraction(thermo, U, dU, keep=0.5):
    """Per node, the largest s ≤ 1 with θ(U + s dU) ≥ ``keep`` θ(U), for a change dU of momentum
    and energy only (dU[:, 0] = 0: ν and so ψ(ν) fixed).

    Notes
    -----
    With c_0 = ρ c_v θ(U), q = dE − m·dm/ρ and a = ‖dm‖²/(2ρ), ρ c_v θ(U + s dU) = c_0 + q s − a s²,
    so the bound is the positive root of a s² − q s − C = 0, C = (1 − keep) c_0, written as
    :math:`s^* = 2C / (\\sqrt{q^2 + 4 a C} - q)` (no cancellation as a → 0; s* = ∞ where
    a = 0 and q ≥ 0).
    """
    rho = U[:, 0]
    _, _, theta = thermo.state(U)
    c0 = (1.0 - keep) * rho * thermo.cv * theta
    dm = dU[:, 1:3]
    q = dU[:, 3] - (U[:, 1] * dm[:, 0] + U[:, 2] * dm[:, 1]) / rho
    a = (dm[:, 0] * dm[:, 0] + dm[:, 1] * dm[:, 1]) / (2.0 * rho)
    den = np.sqrt(q * q + 4.0 * a * c0) - q
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(den > 0, 2.0 * c0 / den, np.inf)
    return np.minimum(s, 1.0)
