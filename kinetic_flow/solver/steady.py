"""Run a scene to steady state: monitors, stopping rule, checkpoints, signals.

The steady residual is the mass-weighted relative rate of change of the
state in units of the flow time R/v0,

.. math:: r = \\frac{R}{v_0}\\,\\max_c \\frac{\\sum_i m_i |U^{n+1}_{i,c} - U^n_{i,c}|}
          {\\Delta t\\,\\sum_i m_i |U^n_{i,c}|},

and the run stops when, over the last ``window`` flow times, ``r`` stayed
below ``numerics.steady_tol`` *and* the pile mass and the lift drifted by
less than ``drift_tol`` (relative), or at ``numerics.t_end``.

With ``numerics.acceleration = "rre"`` (local time steps) the iterates are
extrapolated while the residual is above the tolerance and falls slowly
(:mod:`~kinetic_flow.solver.extrapolation`); with ``"rre_drift"`` (the default) also below it
while the pile mass still drifts.  The window the rule judges must begin after the last
jump (or its undoing), so no window the rule accepts contains one.

Checkpoints (state, clock, monitors, the extrapolation's buffer) are written atomically every
``numerics.checkpoint_every`` wall seconds and on SIGINT/SIGTERM, always at a
step that is a multiple of ``Simulation.refresh_every``, where the parabolic
preconditioner is rebuilt, so a resumed run repeats the uninterrupted one
bit for bit.
"""
from __future__ import annotations

import logging
import signal
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from ..io import provenance
from ..mesh.measures import neighbour_min
from ..scene import Scene
from .checkpoints import load_checkpoint, save_checkpoint
from .diagnostics import DENSE_FRACTION, Monitors, boundary_mass_flux, derived_fields
from .extrapolation import ACCELERATIONS, geometric_drift, geometric_tail
from .kernels import current_threads
from .results import Result
from .setup import Problem, build_problem

__all__ = ["solve", "Interrupted", "SteadyControl", "steady_residual", "residual_map", "record_sample",
           "is_steady", "window_statistics"]

log = logging.getLogger(__name__)


class Interrupted(KeyboardInterrupt):
    """The run was stopped by a signal after writing a checkpoint."""

    def __init__(self, checkpoint):
        super().__init__(f"interrupted; checkpoint written to {checkpoint}" if checkpoint else
                         "interrupted; no checkpoint (this run has no checkpoint file, e.g. a coarse "
                         "stage of mesh sequencing): a resumed run starts it again")
        self.checkpoint = checkpoint


@dataclass
class SteadyControl:
    monitor_every: int = 10      # steps between monitor samples
    window: float = 10.0         # flow times R/v0 over which steadiness is judged
    drift_tol: float = 0.01      # relative drift of pile mass and lift in the window
    min_time: float = 20.0       # flow times before steadiness may be declared


def _relative_rates(ops, U_ref, change, span, flow_time):
    """Per component, Σ_i m_i change_i / Σ_i m_i |U_ref,i| per ``span``, in units of ``flow_time``."""
    m = ops.lumped_mass[:, None]
    num = (m * change).sum(0)
    den = (m * np.abs(U_ref)).sum(0) + 1e-300
    return num / den * flow_time / span


def steady_residual(ops, U_old, U_new, dt, flow_time, components=None):
    """The steady residual r of one step (module Notes), in units of ``flow_time``.

    ``dt`` is the step, or one per node (local time stepping: then each node's
    change is divided by its own step, so r is still the rate of change of the state).
    ``components`` (indices into U's columns) restricts the maximum to those, e.g. to
    leave out a momentum component that is zero everywhere (its relative rate is 0/0).
    """
    if np.ndim(dt):
        rates = _relative_rates(ops, U_old, np.abs(U_new - U_old) / np.asarray(dt, float)[:, None], 1.0, flow_time)
    else:
        rates = _relative_rates(ops, U_old, np.abs(U_new - U_old), dt, flow_time)
    return float(np.max(rates if components is None else rates[list(components)]))


def residual_map(sim, ops, n_steps: int, flow_time: float, component: int | None = None) -> dict:
    """Advance ``sim`` by ``n_steps`` steps and say where its steady residual lives.

    Returns ``residual`` (per component: the accumulated change per unit time
    relative to the starting state, r_c below; one step gives exactly
    :func:`steady_residual`, several its Δt-weighted mean with the denominator
    frozen at the start), ``component`` (the largest one unless given),
    ``share`` (per node, s_i below, summing to 1), ``net_fraction`` (the net
    change ``sum_i m_i abs(U_end - U_start)`` over the accumulated change
    ``sum_n sum_i m_i abs(dU)`` of that component: 1 for a monotone drift, ≪ 1
    for an oscillation), and the times ``t0``, ``t1``.  With local time stepping the span
    ``t1 - t0`` is the clock's advance (the median local step per step), so ``residual`` is
    then a rate per unit of that pseudo-time, not per node's own step.

    Notes
    -----
    .. math:: r_c = \\frac{R/v_0}{t_1 - t_0}\\,
              \\frac{\\sum_n\\sum_i m_i |U^{n+1}_{i,c} - U^n_{i,c}|}{\\sum_i m_i |U^{0}_{i,c}|},
              \\qquad s_i = \\frac{m_i \\sum_n |\\Delta U^n_{i,c^*}|}
              {\\sum_k m_k \\sum_n |\\Delta U^n_{k,c^*}|}.
    """
    if n_steps < 1:
        raise ValueError(f"n_steps must be >= 1, got {n_steps}")
    m = ops.lumped_mass
    U0, t0 = sim.U.copy(), sim.t
    acc = np.zeros_like(U0)
    for _ in range(int(n_steps)):
        U_old = sim.U
        sim.step()
        acc += np.abs(sim.U - U_old)
    residual = _relative_rates(ops, U0, acc, sim.t - t0, flow_time)
    c = int(np.argmax(residual)) if component is None else int(component)
    moved = m * acc[:, c]
    total = moved.sum()
    share = moved / total if total > 0 else np.zeros_like(moved)
    net = float((m * np.abs(sim.U[:, c] - U0[:, c])).sum() / total) if total > 0 else 0.0
    return dict(t0=t0, t1=sim.t, residual=residual, component=c, share=share, net_fraction=net)


@contextmanager
def _signals(flag):
    def handler(signum, frame):
        flag["stop"] = signum
    old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        for s in old:
            signal.signal(s, handler)
    except ValueError:  # not the main thread (e.g. a dask worker): no handlers
        old = {}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def solve(scene: Scene, *, mesh=None, mesh_path=None, problem: Problem | None = None,
          control: SteadyControl | None = None, progress=None, checkpoint: str | Path | None = None,
          resume: bool = False, initial_state=None) -> Result:
    """Run ``scene`` to steady state and return a :class:`Result`.

    Parameters
    ----------
    progress : callable, optional
        Called as ``progress(t, t_end, residual)`` at every monitor sample.
    checkpoint : path, optional
        Where checkpoints go; with ``resume=True`` an existing one is continued.
    initial_state : ndarray, optional
        Conserved state to start from (warm start) instead of free fall.
    """
    wall0 = time.perf_counter()
    control = control or SteadyControl()
    pb = problem or build_problem(scene, mesh)
    sim = pb.sim
    flow_time = scene.intruder.R / scene.v0
    mon = Monitors()
    acc = ACCELERATIONS[scene.numerics.acceleration]() if sim.local_dt else None
    if acc is not None and (acc.every % control.monitor_every or acc.every % sim.refresh_every):
        raise ValueError(f"numerics.acceleration: sampling stride {acc.every} must be a multiple of the "
                         f"monitor stride {control.monitor_every} and of refresh_every {sim.refresh_every}")
    if initial_state is not None:
        sim.U = np.array(initial_state, float)
        sim.boundaries.apply(sim.U, sim.t)
    if resume and checkpoint and Path(checkpoint).exists():
        load_checkpoint(checkpoint, pb, mon, acc)
    t_end = scene.numerics.t_end
    tol = scene.numerics.steady_tol
    flag: dict = {}
    last_ckpt = time.perf_counter()
    converged = False
    residual = np.inf
    # one BLAS thread: the vectors here are short and threaded BLAS on a small
    # machine spins (measured 10x slower CG on 2 cores); the compiled kernels use
    # numba's threads instead (solver.kernels), one per worker in a sweep
    with _signals(flag), threadpool_limits(limits=1, user_api="blas"):
        while sim.t < t_end:
            if flag and not checkpoint:   # nowhere to save the state: stop at once
                raise Interrupted(None)
            at_stride = sim.steps % sim.refresh_every == 0
            if checkpoint and at_stride and (flag or time.perf_counter() - last_ckpt > scene.numerics.checkpoint_every):
                save_checkpoint(checkpoint, pb, mon, acc)
                last_ckpt = time.perf_counter()
                if flag:
                    raise Interrupted(checkpoint)
            U_old = sim.U
            dt = sim.step(dt_max=t_end - sim.t)
            if sim.steps % control.monitor_every == 0:
                residual = record_sample(pb, mon, U_old, dt)
                if progress is not None:
                    progress(sim.t, t_end, residual)
                since = acc.changed_at if acc is not None else -np.inf
                if is_steady(mon, control, flow_time, tol, since=since):
                    converged = True
                    break
                if acc is not None:   # after the sample
                    acc.observe(sim, pb.ops.lumped_mass, residual, tol, window=control.window * flow_time,
                                # (only read below the tolerance)
                                drifting=acc.drift and residual <= tol and _pile_drifting(mon, acc, control, flow_time))
    wall = time.perf_counter() - wall0
    return _result(pb, mon, converged, residual, wall, mesh_path,
                   window_statistics(mon, control, flow_time), acc)


def _pile_drifting(mon: Monitors, acc, control: SteadyControl, flow_time: float) -> bool:
    """Whether the pile mass, settling geometrically over the span of the extrapolation's buffer,
    would still drift by more than ``control.drift_tol`` over a window that starts now
    (:func:`~kinetic_flow.solver.extrapolation.geometric_drift`; False when it does not settle
    geometrically)."""
    k = acc.every * (acc.depth + 1) // control.monitor_every + 1
    a = mon.array()
    if len(a["t"]) < k:
        return False
    drift = geometric_drift(a["t"][-k:], a["pile_mass"][-k:], control.window * flow_time)
    return bool(drift > control.drift_tol)


def record_sample(pb: Problem, mon: Monitors, U_old, dt) -> float:
    """Append one monitor sample of the step ``U_old -> pb.sim.U`` to ``mon``; return its residual.

    The sample holds the steady residual (module Notes, in units of R/v0),
    the pile mass and the dense area (the mass ρ_p ∫ ν and the area of the region where the P1
    field ν reaches ``mon.dense_threshold``, :func:`~kinetic_flow.mesh.measures.superlevel_measures`:
    continuous in the nodal values, unlike the lumped mass of the nodes at or above the
    threshold, which jumps whenever one node crosses it and reset the stopping rule's window
    on slowly receding piles), lift, drag and the inlet and outlet mass fluxes at ``pb.sim.t``.
    """
    sim, ops, scene = pb.sim, pb.ops, pb.scene
    step = sim.last_dtv if sim.local_dt else dt   # local time stepping: each node's own step
    residual = steady_residual(ops, U_old, sim.U, step, scene.intruder.R / scene.v0)
    lift, drag = pb.intruder_force(sim.U)
    nu = sim.U[:, 0] / scene.grains.density
    area, nu_integral = pb.superlevel(nu, mon.dense_threshold)
    mon.record(t=sim.t, pile_mass=scene.grains.density * nu_integral, dense_area=area,
               lift=lift, drag=drag,
               residual=residual, inflow=inlet_mass_flux(pb),
               outflow=boundary_mass_flux(ops, sim.U, "outlet"), dt=dt)
    return residual


def inlet_mass_flux(pb: Problem) -> float:
    """Mass flux into the domain through ``inlet`` (kg/(m s)) as the scheme counts it.

    A weak inlet's mass enters through its numerical flux F̂·N (that of the last
    Runge–Kutta stage; equal to the flux of the current state up to the steady
    residual); the nodal estimate ∮ m_h·n ds differs from it by O(h) there,
    because the inflow nodes hold the average over their half cells, not the
    exterior state.  A strong inlet's mass flux is the nodal estimate.
    """
    weak = pb.sim.hyperbolic.weak_boundaries.get("inlet")
    if weak is not None and getattr(weak, "last_flux", None) is not None:
        return float(weak.last_flux[:, 0].sum())
    return -boundary_mass_flux(pb.ops, pb.sim.U, "inlet")


def window_statistics(mon: Monitors, control: SteadyControl, flow_time: float) -> dict | None:
    """Statistics of the monitor samples of the last ``control.window`` flow times.

    ``t`` (time of the last sample, s), ``span`` (flow times covered), ``samples``, ``residual_max``, ``lift_mean``,
    ``lift_std`` (per unit depth, N/m), ``lift_ptp_rel`` (peak-to-peak of the
    lift over ``max(abs(drag), abs(lift))`` in the window) and ``pile_mass_ptp_rel``
    (peak-to-peak of the pile mass over its largest value); None without samples.
    These are what the stopping rule (:func:`is_steady`) tests, and for a run that
    stops at its time limit they say how far from steady it is: a small
    ``lift_ptp_rel`` with a large residual is a statistically steady flow.
    ``pile_mass_tail_rel`` and ``dense_area_tail_rel``
    (:func:`~kinetic_flow.solver.extrapolation.geometric_tail` over the window)
    estimate how far the pile mass and the dense area still are from their limits, relative:
    the stopping rule's own error in them.
    """
    a = mon.array()
    t = a["t"]
    if not len(t):
        return None
    win = t >= t[-1] - control.window * flow_time
    pm, lift, drag = a["pile_mass"][win], a["lift"][win], a["drag"][win]
    return dict(t=float(t[-1]), span=float((t[win][-1] - t[win][0]) / flow_time), samples=int(win.sum()),
                residual_max=float(np.max(a["residual"][win])),
                lift_mean=float(lift.mean()), lift_std=float(lift.std()),
                lift_ptp_rel=float(np.ptp(lift) / max(np.abs(drag).max(), np.abs(lift).max(), 1e-12)),
                pile_mass_ptp_rel=float(np.ptp(pm) / max(np.abs(pm).max(), 1e-12)),
                pile_mass_tail_rel=geometric_tail(t[win], pm),
                dense_area_tail_rel=geometric_tail(t[win], a["dense_area"][win]))


def is_steady(mon: Monitors, control: SteadyControl, flow_time: float, tol: float,
              since: float = -np.inf) -> bool:
    """The stopping rule of :func:`solve` (module Notes) applied to the samples in ``mon``.

    True when at least ``control.min_time`` flow times have passed and, over the
    last ``control.window`` flow times (at least 3 samples), the residual stayed
    ≤ ``tol`` and the pile mass and the lift drifted by ≤ ``control.drift_tol``;
    the window must begin after ``since`` (s; the time the state was last replaced by an
    extrapolation or the undoing of one), so it holds plain pseudo-time iterates only.
    """
    w = window_statistics(mon, control, flow_time)
    if w is None or w["t"] < control.min_time * flow_time:
        return False
    if not w["t"] - control.window * flow_time > since:
        return False
    if w["samples"] < 3 or w["residual_max"] > tol:
        return False
    return bool(w["pile_mass_ptp_rel"] <= control.drift_tol and w["lift_ptp_rel"] <= control.drift_tol)


#: the issue's "nearly stationary" bound on the dense zone, |u| <= 0.05 v0 (counted in the result)
DENSE_SPEED_LIMIT = 0.05


def _max_or_nan(a) -> float:
    return float(a.max()) if a.size else float("nan")


def _result(pb, mon, converged, residual, wall, mesh_path, window=None, acc=None):
    scene, sim = pb.scene, pb.sim
    fields = derived_fields(pb.mesh, pb.thermo, sim.U)
    series = mon.array()
    R, depth = scene.intruder.R, scene.hopper.depth
    lift, drag = pb.intruder_force(sim.U)
    inflow = series["inflow"][-1] if len(series["t"]) else np.nan
    outflow = series["outflow"][-1] if len(series["t"]) else np.nan
    dense = fields["nu"] >= DENSE_FRACTION
    speed = np.hypot(fields["ux"], fields["uy"]) / scene.v0
    rim = dense & (neighbour_min(pb.mesh.t.T, fields["nu"]) < DENSE_FRACTION)
    scalars = dict(
        converged=converged, t=sim.t, steps=sim.steps, rejected_steps=sim.rejected,
        split_fallbacks=sim.split_fallbacks, stages_shortened=sim.stages_shortened,
        wall_time_s=wall, nodes=pb.ops.n_nodes, steady_residual=residual,
        lift_direct=lift * depth, drag_direct=drag * depth, lift_per_depth=lift, drag_per_depth=drag,
        mass_balance_rel=abs(inflow - outflow) / abs(inflow) if inflow else np.nan,
        dense_zone_area=pb.superlevel(fields["nu"], DENSE_FRACTION)[0] / R ** 2,
        dense_zone_max_speed_over_v0=_max_or_nan(speed[dense]),
        # the zone's boundary nodes (a mesh neighbour below DENSE_FRACTION) and its interior, apart:
        # the frictional stress vanishes at its onset, so with model.friction_onset at or above
        # DENSE_FRACTION the boundary is a flowing layer (reports, Version 0.9.0)
        dense_zone_rim_max_speed_over_v0=_max_or_nan(speed[rim]),
        dense_zone_interior_max_speed_over_v0=_max_or_nan(speed[dense & ~rim]),
        dense_zone_nodes=int(dense.sum()), dense_zone_rim_nodes=int(rim.sum()),
        dense_zone_fast_nodes=int((dense & (speed > DENSE_SPEED_LIMIT)).sum()),
        max_nu=float(fields["nu"].max()), min_nu=float(fields["nu"].min()),
        min_theta=float(fields["theta"].min()), v0=scene.v0,
        corner=list(scene.corner), R=R,
        extrapolations=acc.jumps if acc is not None else 0,
        extrapolations_skipped=acc.skipped if acc is not None else 0,
        extrapolations_rejected=acc.rejected if acc is not None else 0,
        extrapolations_reverted=acc.reverted if acc is not None else 0,
        extrapolations_patched_nodes=acc.patched if acc is not None else 0,
    )
    for name, attr in (("velocity", "sys_v"), ("temperature", "sys_t")):   # the implicit solves' ends
        sys_ = getattr(sim.parabolic, attr, None)
        if sys_ is not None:
            scalars[f"{name}_cg_amg"] = bool(sys_.use_amg)
            scalars[f"{name}_cg_iterations_median"] = float(np.median(sys_.iters)) if sys_.iters else np.nan
    w = window or {}
    scalars.update(window_flow_times=w.get("span", np.nan), window_residual_max=w.get("residual_max", np.nan),
                   window_lift_mean=w.get("lift_mean", np.nan) * depth, window_lift_std=w.get("lift_std", np.nan) * depth,
                   window_lift_ptp_rel=w.get("lift_ptp_rel", np.nan),
                   window_pile_mass_ptp_rel=w.get("pile_mass_ptp_rel", np.nan),
                   window_pile_mass_tail_rel=w.get("pile_mass_tail_rel", np.nan),
                   window_dense_area_tail_rel=w.get("dense_area_tail_rel", np.nan))
    prov = provenance(scene, mesh_path, closure=pb.closure.name,
                      closure_params={k: v for k, v in pb.closure.params.items()
                                      if isinstance(v, (int, float, str, bool))},
                      numerics=dict(order=scene.numerics.order, stepper=scene.numerics.stepper,
                                    split=scene.numerics.split, cfl=scene.numerics.cfl,
                                    local_time_stepping=scene.numerics.local_time_stepping,
                                    acceleration=scene.numerics.acceleration),
                      steps=sim.steps, wall_time_s=wall, kernel_threads=current_threads())
    return Result(points=pb.mesh.p.T.copy(), triangles=pb.mesh.t.T.copy(), fields=fields, state=sim.U.copy(),
                  series=series, scalars=scalars, provenance=prov)
