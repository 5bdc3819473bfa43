"""Numerical stress tests: many scenes far from the default, each run past steady state and checked.

The grid
--------
One factor at a time around a base scene (the full window of the default
scene of versions < 0.8, ``above = 4 R``, ``below = 1 R``, narrowed to ``half_width = 0.16 m``,
with coarse sizes): Mach number M = 70.7, e = 0.9, free-fall fraction ≈ 0.028
at the window top, n = 2, ``numerics.resolution = "coarse"``, CFL 0.5,
order 2, one global (time-accurate) step from free fall with the time-accurate
scheme (Lie split, Strang sources, κ = 0), not the default scene's local time
stepping, mesh sequencing and Δt-free steady scheme.  The full grid (``quick=False``, what ``kinetic-flow stress`` runs)
varies

============  ========================================================================
axis          values (names)
============  ========================================================================
Mach          5, 10, 20, 50, 100, 200 (``mach5`` …): ``inflow.temperature_ratio`` =
              1/(γ_Z M²), γ_Z = 2 for the dilute disk gas (a² = 2θ)
restitution   0.5, 0.7, 0.99, 1.0 (``e0.5`` …; 0.9 is the base)
fraction      1e-4, 0.03, 0.3 at the window top (``phi0.0001`` …, through the number flux)
shape         n = 0, 0.75, 1, ∞ (``n0`` …; 2 is the base) and a random-feature intruder
resolution    xcoarse, default, fine (``res-xcoarse`` …; coarse is the base)
CFL           0.9 and 1.0 = the admissible bound (``cfl0.9``, ``cfl1``; 0.5 is the base)
scheme        order 1 (``order1``); the default scene's Δt-free steady scheme (``dtfree``:
              δ split, sources inside the stages, κ = CFL = 0.9)
============  ========================================================================

``quick=True`` keeps nine of them (``base``, ``mach5``, ``mach200``,
``e0.5``, ``e1``, ``phi0.3``, ``n0``, ``random``, ``cfl1``, ``dtfree``) on the ``xcoarse``
base (≈ 240 nodes) with a 4 s cap (n0 fills its corner by t_s = 2.5 s there).

Checks
------
Each scene is checked at every stage (``Simulation.stage_hook``) and step:

- ν > 0 and θ > 0 at every node and stage, all values finite;
- mass conserved per step to round-off (the mass audit of
  :class:`~kinetic_flow.solver.simulation.Simulation`, ≤ 1e-12 relative);
- no collapse of the time step (``min dt / median dt`` ≥ 0.05, the last step,
  cut to the end time, excluded);
- no step abandoned (:class:`~kinetic_flow.solver.simulation.StepRejected`).

Past steady state
-----------------
The scene runs until the stopping rule of the steady driver holds
(:func:`~kinetic_flow.solver.steady.is_steady`, with
:class:`~kinetic_flow.solver.steady.SteadyControl` and
``numerics.steady_tol``, sampled every ``monitor_every`` steps as in
:func:`~kinetic_flow.solver.steady.solve`) at the time t_s, and then
continues to ``factor`` × t_s (10 by default).  A scene that is not steady by
the cap (``numerics.t_end`` of the scene unless ``t_cap`` is given) stops
there and is reported as *not steady* — it does not pass, whatever its
stability checks say.

After t_s the residual samples r_j (t_j > t_s) must satisfy both
(:func:`post_steady_check`):

1. ``max r_j ≤ steady_tol`` — the run never leaves the set of states the
   driver calls converged;
2. no rise of the envelope: with W_k the largest residual in the k-th block of
   ``control.window`` flow times after t_s, ``max_k W_k ≤ 2 max(W_0, 1e-3
   steady_tol)``.  A decaying residual gives ratio 1 exactly, a plateau
   (limit cycle of constant amplitude) about 1; a factor 2 is the smallest
   rise not explained by where in a cycle the every-``monitor_every``-steps
   samples fall, while a growing mode grows without bound over the ≥ 9 t_s
   ≥ 180 flow times of the continuation.  Blocks below 1e-3 steady_tol are
   converged three digits beyond the stopping rule and count as flat, so
   that a run already at its noise floor when declared steady is not failed
   for the jitter of that floor (the quick grid decays from ≈ 2e-4 at t_s to its
   floor, where block maxima jitter by tens of per cent: 1e-14, round-off, until
   version 0.2.0; ≈ 3e-8 since 0.3.0, where the parabolic CG starts from the last
   step's correction and so stops at a different point inside its 1e-9 tolerance
   every step).

With ``t_run`` (fixed-time mode) the scene runs for ``t_run`` seconds and
only the stability checks are made (steady: "not checked").
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from .scene import Scene

__all__ = ["stress_scenes", "run_stress", "stress_one", "post_steady_check", "StressRow",
           "RISE_TOL", "FLOOR_FRACTION"]

log = logging.getLogger(__name__)

BASE = {
    "window.above": 4.0, "window.below": 1.0, "window.half_width": 0.16,
    "mesh.size_intruder": 0.06, "mesh.size_far": 0.25, "mesh.band": 1.0, "mesh.grading": 0.5,
    "numerics.resolution": "coarse", "numerics.t_end": 10.0,   # cap: n0 fills its corner by t_s = 3.02 s
    # the time-accurate global step from free fall: the per-step mass audit and the run past
    # steady state test that scheme (local time stepping is not conservative in pseudo-time)
    "numerics.local_time_stepping": False, "numerics.coarse_levels": 0,
    # ... with the time-accurate scheme (the sources second order in time), not the default's
    # Δt-free steady one (the variant dtfree)
    "numerics.split": "lie", "numerics.source_split": "strang", "numerics.limiter_cfl": 0.0, "numerics.cfl": 0.5,
}
QUICK_BASE = {"numerics.resolution": "xcoarse", "numerics.t_end": 4.0}   # n0: t_s = 2.53 s
QUICK = ("base", "mach5", "mach200", "e0.5", "e1", "phi0.3", "n0", "random", "cfl1", "dtfree")
RISE_TOL = 2.0          # allowed rise of the block-maximum envelope after t_s (module Notes)
FLOOR_FRACTION = 1e-3   # residuals below this fraction of steady_tol count as flat
MASS_TOL = 1e-12        # per-step mass audit, relative
DT_RATIO_MIN = 0.05     # min dt / median dt


def _mach(m: float) -> dict:
    return {"inflow.temperature_ratio": 1.0 / (2.0 * m * m)}


def _fraction(phi: float, base: Scene) -> dict:
    """Number flux giving free-fall fraction ``phi`` at the window top."""
    y_top = base.window_box[3]
    v = float(base.free_fall_speed(y_top))
    return {"inflow.number_flux": phi * v / (math.pi * base.grains.diameter ** 3 / 6)}


def _variants(base: Scene) -> dict[str, dict]:
    """The full one-factor grid as overrides of ``base`` (module table)."""
    v: dict[str, dict] = {"base": {}}
    for m in (5, 10, 20, 50, 100, 200):
        v[f"mach{m}"] = _mach(m)
    for e in (0.5, 0.7, 0.99, 1.0):
        v[f"e{e:g}"] = {"grains.restitution": e}
    for phi in (1e-4, 0.03, 0.3):
        v[f"phi{phi:g}"] = _fraction(phi, base)
    for n in (0.0, 0.75, 1.0, math.inf):
        v[f"n{n:g}"] = {"intruder.n": n}
    v["random"] = {"intruder.shape": "random", "intruder.seed": 3}
    for res in ("xcoarse", "default", "fine"):
        v[f"res-{res}"] = {"numerics.resolution": res}
    for cfl in (0.9, 1.0):
        v[f"cfl{cfl:g}"] = {"numerics.cfl": cfl}
    v["order1"] = {"numerics.order": 1}
    v["dtfree"] = {"numerics.split": "delta", "numerics.source_split": "stage", "numerics.limiter_cfl": 0.9,
                   "numerics.cfl": 0.9}
    return v


def stress_scenes(quick: bool = False) -> dict[str, Scene]:
    """Named scenes of the stress grid (module Notes); ``quick`` gives the small subset."""
    base = Scene(name="stress").with_(**BASE)
    if quick:
        base = base.with_(**QUICK_BASE)
    variants = _variants(base)
    if quick:
        variants = {k: variants[k] for k in QUICK}
    return {k: base.with_(**o) for k, o in variants.items()}


@dataclass
class StressRow:
    """One scene's outcome; ``verdict`` is ``pass``, ``FAIL: …`` or ``NOT STEADY …``."""
    scene: str
    steps: int
    t_end: float                # simulated time reached (s)
    t_steady: float             # when the steady criterion first held (NaN: never / not checked)
    min_nu: float
    min_theta: float
    mass_error: float
    dt_ratio: float
    final_residual: float
    max_residual_after: float   # max residual after t_steady
    residual_rise: float        # max_k W_k / max(W_0, floor) (module Notes)
    steady: str                 # "yes", "never" or "not checked"
    finite: bool                # all values finite at every stage
    stable: bool                # the stability checks alone
    passed: bool
    verdict: str
    wall_s: float
    error: str = ""
    steady_tol: float = math.nan
    t_cap: float = math.nan
    residual_blocks: list = field(default_factory=list)  # W_k, one per block of control.window flow times
    block_s: float = math.nan   # block length (s)

    def as_dict(self) -> dict:
        """Plain dict, non-finite numbers as ``None`` (strict JSON)."""
        def clean(x):
            if isinstance(x, float) and not math.isfinite(x):
                return None
            if isinstance(x, list):
                return [clean(y) for y in x]
            return x
        return {k: clean(v) for k, v in asdict(self).items()}


def post_steady_check(t, r, t_steady: float, block: float, tol: float, *,
                      rise_tol: float = RISE_TOL, floor_fraction: float = FLOOR_FRACTION) -> dict:
    """The residual criterion after convergence (module Notes).

    Parameters
    ----------
    t, r : array_like
        Sample times and steady residuals of the whole run.
    t_steady : float
        When the steady criterion first held.
    block : float
        Block length (s) of the envelope, ``control.window`` flow times.
    tol : float
        ``numerics.steady_tol``.

    Returns
    -------
    dict
        ``max_after`` (largest r after ``t_steady``), ``blocks`` (W_k),
        ``rise`` (max W_k / max(W_0, floor_fraction·tol)), ``ok`` and
        ``reason`` (empty when ok).
    """
    t, r = np.asarray(t, float), np.asarray(r, float)
    after = t > t_steady
    if not after.any():
        return dict(max_after=math.nan, blocks=[], rise=math.nan, ok=False, reason="no samples after steady")
    ta, ra = t[after], r[after]
    k = np.floor((ta - t_steady) / block).astype(int)
    blocks = [float(ra[k == j].max()) for j in np.unique(k)]
    max_after = float(ra.max()) if np.all(np.isfinite(ra)) else math.inf
    rise = max(blocks) / max(blocks[0], floor_fraction * tol)
    reason = ""
    if not max_after <= tol:
        reason = f"residual {max_after:.3g} after steady exceeds steady_tol {tol:g}"
    elif not rise <= rise_tol:
        reason = f"residual envelope rose {rise:.3g}x after steady (allowed {rise_tol:g}x)"
    return dict(max_after=max_after, blocks=blocks, rise=float(rise), ok=not reason, reason=reason)


class _StageTracker:
    """``stage_hook``: minima of ν and θ and finiteness over every accepted stage."""

    def __init__(self, thermo, density):
        self.thermo, self.density = thermo, density
        self.min_nu = self.min_theta = math.inf
        self.finite = True

    def __call__(self, U):
        theta = self.thermo.primitive(U)[2]
        self.min_nu = min(self.min_nu, float(np.min(U[:, 0])) / self.density)
        self.min_theta = min(self.min_theta, float(np.min(theta)))
        self.finite &= bool(np.all(np.isfinite(U)))


def _stability(track, mass, ratio, err) -> str:
    """Empty when every stability check holds, else the first failure."""
    if err:
        return err
    for bad, why in ((not track.finite, "non-finite values"), (not track.min_nu > 0, "nu <= 0"),
                     (not track.min_theta > 0, "theta <= 0"),
                     (not mass <= MASS_TOL, f"mass audit {mass:.2g} > {MASS_TOL:g}"),
                     (not ratio >= DT_RATIO_MIN, f"dt ratio {ratio:.3g} < {DT_RATIO_MIN:g}")):
        if bad:
            return why
    return ""


def stress_one(name: str, scene: Scene, *, factor: float = 10.0, t_cap: float | None = None,
               t_run: float | None = None, control=None) -> StressRow:
    """Run one scene to steady state and on to ``factor`` × t_s (module Notes) and check it.

    Parameters
    ----------
    factor : float
        Continue to ``factor`` times the time at which the scene became steady.
    t_cap : float, optional
        Give up reaching steady state here (default ``scene.numerics.t_end``).
    t_run : float, optional
        Fixed-time mode: run ``t_run`` seconds, stability checks only.
    control : SteadyControl, optional
        The steady criterion's parameters (default: those of :func:`~kinetic_flow.solver.steady.solve`).
    """
    from threadpoolctl import threadpool_limits

    from .solver.diagnostics import Monitors
    from .solver.setup import build_problem
    from .solver.simulation import StepRejected
    from .solver.steady import SteadyControl, is_steady, record_sample

    if not factor >= 1:
        raise ValueError(f"stress: factor must be >= 1, got {factor!r}")
    control = control or SteadyControl()
    wall0 = time.perf_counter()
    pb = build_problem(scene)
    sim = pb.sim
    track = _StageTracker(pb.thermo, scene.grains.density)
    sim.stage_hook = track
    flow_time = scene.intruder.R / scene.v0
    tol = scene.numerics.steady_tol
    cap = scene.numerics.t_end if t_cap is None else float(t_cap)
    t_stop = cap if t_run is None else float(t_run)
    mon = Monitors()
    t_steady = math.nan
    dts, audit, err = [], [], ""
    with threadpool_limits(limits=1, user_api="blas"):  # as in solve(): one BLAS thread
        try:
            while sim.t < t_stop:
                U_old = sim.U
                dt = sim.step(dt_max=t_stop - sim.t)
                dts.append(dt)
                audit.append(sim.last_mass_error)
                # sampled as solve() does, except the last step, which is cut to t_stop: a step's change
                # has a part that does not shrink with its length (measured ~3e-9 relative at dt = 3e-10 s,
                # the order of the parabolic CG tolerance 1e-9), so r = change / dt of a cut step is not
                # comparable (it gave r = 5e-3 and 9e-3 after runs at 1e-14)
                if sim.steps % control.monitor_every == 0 and sim.t < t_stop:
                    record_sample(pb, mon, U_old, dt)
                    if t_run is None and math.isnan(t_steady) and is_steady(mon, control, flow_time, tol):
                        t_steady = sim.t
                        t_stop = factor * t_steady
        except (StepRejected, FloatingPointError, ValueError) as exc:
            err = f"{type(exc).__name__}: {exc}"
    dts_a = np.asarray(dts[:-1] if len(dts) > 1 else dts)  # the last step is cut to t_stop
    ratio = float(dts_a.min() / np.median(dts_a)) if dts_a.size else math.nan
    mass = float(max(audit)) if audit else math.nan
    series = mon.array()
    final = float(series["residual"][-1]) if len(series["t"]) else math.nan
    unstable = _stability(track, mass, ratio, err)
    block = control.window * flow_time
    post = dict(max_after=math.nan, blocks=[], rise=math.nan, ok=False, reason="")
    if t_run is not None:
        steady, verdict = "not checked", ("FAIL: " + unstable if unstable else "pass")
    elif math.isnan(t_steady):
        steady = "never"
        verdict = ("FAIL: " + unstable) if unstable else f"NOT STEADY by the cap t = {cap:g} s"
    else:
        steady = "yes"
        post = post_steady_check(series["t"], series["residual"], t_steady, block, tol)
        verdict = ("FAIL: " + unstable) if unstable else ("pass" if post["ok"] else "FAIL: " + post["reason"])
    return StressRow(
        scene=name, steps=sim.steps, t_end=sim.t, t_steady=t_steady, min_nu=track.min_nu,
        min_theta=track.min_theta, mass_error=mass, dt_ratio=ratio, final_residual=final,
        max_residual_after=post["max_after"], residual_rise=post["rise"], steady=steady,
        finite=track.finite, stable=not unstable, passed=verdict == "pass", verdict=verdict,
        wall_s=time.perf_counter() - wall0, error=err, steady_tol=tol, t_cap=cap, residual_blocks=post["blocks"], block_s=block)


def run_stress(quick: bool = False, names=None, *, factor: float = 10.0, t_cap: float | None = None,
               t_run: float | None = None, control=None, progress=None) -> list[StressRow]:
    """Run the stress grid (or the named subset of it); one :class:`StressRow` per scene.

    ``progress(done, total, row)`` is called after each scene.
    """
    scenes = stress_scenes(quick)
    if names:
        unknown = sorted(set(names) - set(scenes))
        if unknown:
            raise ValueError(f"stress: unknown scene(s) {unknown} (known: {sorted(scenes)})")
        scenes = {k: scenes[k] for k in names}
    rows = []
    for k, (name, sc) in enumerate(scenes.items()):
        rows.append(stress_one(name, sc, factor=factor, t_cap=t_cap, t_run=t_run, control=control))
        log.info("stress %s: %s", name, rows[-1].verdict)
        if progress is not None:
            progress(k + 1, len(scenes), rows[-1])
    return rows
