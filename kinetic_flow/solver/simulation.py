"""Time integration: SSP Runge–Kutta for the Euler part, Strang-split sources.

One step of length Δt is

.. math:: U^{n+1} = P(\\Delta t)\\,S(\\Delta t/2)\\,H(\\Delta t)\\,S(\\Delta t/2)\\,U^n ,

with H an SSP Runge–Kutta method [1]_ (Shu–Osher form, every stage a forward
Euler IDP update followed by the boundary post-processing: ``STEPPERS``), S the exact local
sources (Strang: second order with H) and P the implicit parabolic step
(optional; applied last, so the viscous/heat splitting is first order in Δt).  Δt is the CFL fraction
of the first stage's IDP bound :math:`\\min_i m_i/(2|d_{ii}|)`; a later stage
whose own bound is smaller, or any stage that leaves the invariant domain,
restarts the step with a smaller Δt [2]_ (never a silent clamp of the state).

Local time stepping (``local_dt``, pseudo-time for steady scenes): every node
takes its own Δt_i, the CFL fraction of its own IDP bound
:math:`m_i/(2|d_{ii}|)` (growth-limited per node as above), in every stage,
source and parabolic step.  Each stage is still a convex combination per node,
so the update stays in the invariant domain; it is not conservative in
pseudo-time (mass is audited only with a global step, ``last_mass_error`` is
NaN).  Its fixed points, like those of the global scheme, depend on the step:
at a steady state the hyperbolic rate balances S and P instead of vanishing, and
the implicit-Euler P follows the (nearly exact) flow S H S Lie-fashion, whose
fixed point is that of the summed operators only up to O(Δt); the limited
antidiffusive fluxes also scale with Δt (not with ``numerics.limiter_cfl`` ≥ the CFL
number: :meth:`~.limiter.ConvexLimiter.virtual_stage`).  A steady state moves by O(Δt) with the
CFL number (measured on the default scene: docs/reports.md, section
*Version 0.5.1*; the parts of it: *Version 0.9.5*).  With local steps Δt_i ∝ h, but Δt_i λ_i is the CFL number on every
mesh, and this error does not shrink with h (the lift's change from CFL 0.25 to 0.5: 1.0 %
on the coarse mesh, 0.9 % on the default mesh; *Version 0.9.4*).  The clock advances by the median Δt_i; the steady
residual uses each node's own Δt_i (:func:`~.steady.steady_residual`).

How P joins the stages (``numerics.split``, :data:`~.splits.SPLITS`).  ``lie`` is the step above.
``delta`` (a δ-form [3]_) evaluates the parabolic operator explicitly at the step's initial state,
:math:`b = B(U^n)` (its coefficients too: :meth:`~.parabolic.Parabolic.explicit_rate`),
adds it to every stage, :math:`U^{(k)} = \\alpha_k U^n + (1-\\alpha_k)(U^{(k-1)} + \\Delta t\\,
(L(U^{(k-1)}) + s\\,b))`, and lets P solve for the change from :math:`U^n`,
:math:`(I - \\Delta t B)(U^{n+1} - U^n) = U^* - U^n + (1-s)\\,\\Delta t\\,b` (in P's terms: s times
the explicit part, K u^n and K θ^n − heat, joins the right-hand sides; s = 1: the δ-form,
s = 0: Lie).  If U^n is a steady state of
L + S + B, every stage and P leave it as it is, whatever Δt: the fixed point is that of the
summed operators up to the O(Δt²) of the sources' Strang split (and the limiter's Δt-scaled
fluxes), not O(Δt) away.  s ≤ 1 per node (:func:`~.splits.admissible_fraction`; P takes the
smallest over the stages) keeps each stage's θ at ≥ half of the hyperbolic update's where
the explicit rate would overshoot (where
Δt‖B‖ ≫ 1: the most dilute nodes); a δ step that still leaves the domain, or whose frozen
rate moves a later stage's IDP bound in ``DELTA_ATTEMPTS`` attempts, is taken as a Lie step
(``split_fallbacks``).  Measured (docs/reports.md, *Version 0.9.4*): second order in Δt on
the viscous free-fall strip where Lie is first order; on the default scene's coarse mesh it
takes out about 80 % of the lift's and drag's Δt-error (not the catenary's: that is the
sources' and the limiter's) at about 10 % more per step, but on the default mesh little of it
and at 1.5–1.8× the cost (later-stage restarts); it does not make CFL 0.9 usable.  Experimental.

How the sources join the stages (``numerics.source_split``, :data:`~.splits.SOURCE_SPLITS`).
``strang`` is the step above.  ``stage`` applies them inside every forward-Euler stage instead,
after the hyperbolic update (and the δ-form's frozen rate), with their coefficients frozen at the
stage's input state: gravity, the Coulomb plate friction as the projection of the velocity the other
rates leave (held at rest where they are below its deceleration a, not a/2 as with Strang halves),
the boundary post-processing, then the sources' and the walls' work booked backward-Euler and the
cooling as θ/(1 + ζΔt) (:func:`~.sources.stage_step`).  A steady state of L + S (+ B with the
δ-form) is then a fixed point of every stage for every Δt: on the viscous free-fall strip with
the δ-form the fixed points at CFL 0.8, 0.4 and 0.2 agree to the stopping tolerance (5e-9) where
Strang leaves 1.6e-4 (tests/solver/test_simulation.py).  It is first order in time for the cooling
(a transient wants Strang) and costs one boundary pass more per stage.

A later stage's IDP bound (``numerics.stage_bound``, :data:`STAGE_BOUNDS`).  Stage k > 1 starts
from the state stage 1 made, whose bound m_i/(2 d_ii) can lie below the Δt_i in use.  ``restart``
takes the whole step again with min(Δt_i, f τ_i), f = min(cfl, 0.98), τ_i that bound [2]_; with
local time steps the first stage's data and its virtual limited update are kept for the new attempt
(same input, same bits).  ``shorten`` (local time steps only) lets that stage alone take those
lengths: every stage stays IDP (each is a forward-Euler step within its own bound and the
Runge–Kutta combination is convex), and a state whose rates balance is still left as it is by
every stage, whatever each one's length, so the steady state is that of the scheme's rates; the
pseudo-time path is a different one.  One global (time-accurate) step restarts with either.

Steppers (``numerics.stepper``): SSPRK(2,2) and SSPRK(3,3) both have SSP coefficient
1, so the same Δt per step, and their stability polynomials both agree with
e^z to O(z²), so their fixed points differ only at O(Δt²), far below the
O(Δt) the split already carries (measured on the default scene: w, c, p equal to
three digits, the lift by 0.16 %).  For a steady run SSPRK(2,2) is therefore the
cheaper choice (2 stages instead of 3; the default since 0.6.0; coarse mesh of
the default scene, run side by side: 61.2 s against 70.7 s); SSPRK(3,3) is third order in time and stable on the
imaginary axis, the choice for transients.  Forward Euler (one stage) is there
for comparison: with limited high-order fluxes its steady residual does not settle
at CFL 0.5.

References
----------
.. [1] S. Gottlieb, C.-W. Shu and E. Tadmor, SIAM Review 43 (2001) 89–112
   (SSPRK(3,3), Eq. (4.2); SSPRK(2,2), the optimal second-order two-stage method,
   is in the same paper; its equation number was not checked).
.. [2] M\\. Maier and M. Kronbichler, ACM TOPC 8 (2021), Sec. 5 (CFL restart).
.. [3] R. M. Beam and R. F. Warming, AIAA J. 16 (1978) 393–402 (the "delta form" of an
   implicit step, solving for the change; the idea behind ``split = "delta"``, not its scheme;
   volume and pages from memory, not checked at the paper).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .hyperbolic import Hyperbolic, OutsideDomain
from .splits import SOURCE_SPLITS, SPLITS, admissible_fraction  # noqa: F401 (admissible_fraction: re-export)

__all__ = ["STEPPERS", "SourceContext", "Simulation", "StepRejected"]

log = logging.getLogger(__name__)

#: Shu–Osher coefficients α_k: U^(k) = α_k U^n + (1 − α_k)(U^(k−1) + Δt L(U^(k−1)))
STEPPERS: dict[str, tuple[float, ...]] = {
    "euler": (0.0,),
    "ssprk22": (0.0, 0.5),
    "ssprk33": (0.0, 0.75, 1.0 / 3.0),
}


class StepRejected(RuntimeError):
    """A step could not be completed inside the invariant domain even at tiny Δt."""


@dataclass
class SourceContext:
    """What the local sources need (see :mod:`~kinetic_flow.solver.sources`)."""
    thermo: object
    g: tuple = (0.0, 0.0)
    cooling_rate: Callable | None = None
    plate_mu: float = 0.0
    depth: float = 1.0
    plate_pressure: str = "total"


CFL_RESTART_MAX = 0.98   # a restarted step uses at most this fraction of the violated stage bound
DELTA_ATTEMPTS = 3       # δ-form attempts restarted by a later stage's bound before a Lie step instead


@dataclass
class Simulation:
    """State, clock and the split step.  ``sources`` are callables ``(U, dt, ctx) -> U``."""

    hyperbolic: Hyperbolic
    boundaries: object
    U: np.ndarray
    sources: list = field(default_factory=list)
    ctx: SourceContext | None = None
    parabolic: object = None
    stepper: str = "ssprk33"   # the scene default is ssprk22 (numerics.stepper); see module Notes
    split: str = "lie"         # numerics.split (SPLITS; module Notes)
    source_split: str = "strang"  # numerics.source_split (SOURCE_SPLITS; module Notes)
    stage_bound: str = "restart"  # numerics.stage_bound (STAGE_BOUNDS; the scene default is shorten)
    cfl: float = 0.5
    t: float = 0.0
    steps: int = 0
    rejected: int = 0         # restarted step attempts, of which
    restarts_cfl: int = 0     #   a later stage's IDP bound was below the Δt in use
    restarts_domain: int = 0  #   a stage or the split step left the invariant domain
    split_fallbacks: int = 0  # δ-form attempts that left the domain or a later stage's bound: retried as Lie
    stages_shortened: int = 0  # later stages shortened to their bound (stage_bound = "shorten", local steps)
    last_dt: float = 0.0
    last_tau: float = 0.0
    growth: float = 1.2
    last_mass_error: float = 0.0  # |ΔM − ∫ boundary flux| / M over the last step (mass audit)
    refresh_every: int = 20  # steps between AMG hierarchy rebuilds in the parabolic step
    stage_hook: Callable | None = None  # called with each accepted stage state (stress tests)
    local_dt: bool = False    # local time stepping (module Notes)
    last_dtv: np.ndarray | None = None  # per-node Δt of the last step (local time stepping)

    def __post_init__(self):
        if self.stepper not in STEPPERS:
            raise ValueError(f"numerics.stepper: unknown {self.stepper!r} (known: {sorted(STEPPERS)})")
        if self.split not in SPLITS:
            raise ValueError(f"numerics.split: unknown {self.split!r} (known: {sorted(SPLITS)})")
        if self.source_split not in SOURCE_SPLITS:
            raise ValueError(f"numerics.source_split: unknown {self.source_split!r} "
                             f"(known: {sorted(SOURCE_SPLITS)})")
        if self.stage_bound not in STAGE_BOUNDS:
            raise ValueError(f"numerics.stage_bound: unknown {self.stage_bound!r} (known: {sorted(STAGE_BOUNDS)})")
        if not (0 < self.cfl <= 1):
            raise ValueError(f"numerics.cfl: must lie in (0, 1], got {self.cfl!r}")
        self.hyperbolic.weak_boundaries = self.boundaries.weak
        self.boundaries.apply(self.U, self.t)

    # -- pieces ------------------------------------------------------------
    def _sources(self, U, dt, sources=None):
        for src in self.sources if sources is None else sources:
            U = src(U, dt, self.ctx)
        return U

    def _rk(self, U0, dt_request, rate=None, inside=(), first=None):
        """SSPRK stages, each with the frozen ``rate`` added (δ-form); returns (U, dt, s) — s per
        node the smallest fraction of the rate a stage took, None without a rate — or raises to
        restart with a smaller Δt.  ``inside``: stage forms of the sources, applied to every
        forward-Euler stage's result with the stage input's primitives (``numerics.source_split``).
        ``first``: a dict the attempts of one step share, keeping the first stage's data while U0
        does not change (:meth:`_first_stage`)."""
        alphas = STEPPERS[self.stepper]
        hyp = self.hyperbolic
        data = self._first_stage(U0, first)
        tau = self._tau(data)
        self.last_tau = tau
        if np.any(self.cfl * tau < dt_request * (1 - 1e-12)):
            raise _Restart(np.minimum(dt_request, self.cfl * tau) if self.local_dt else self.cfl * tau)
        dt = dt_request
        U = U0
        scale = None    # δ-form: per node, the smallest fraction of the frozen rate a stage took
        flux_int = 0.0  # Shu–Osher combination of the stages' boundary mass fluxes
        for k, a in enumerate(alphas):
            h = dt   # this stage's length
            if k > 0:
                data = hyp.prepare(U)
                tau = self._tau(data)
                if np.any(dt > tau * (1 + 1e-12)):
                    h = STAGE_BOUNDS[self.stage_bound](self, dt, tau)
            Unew = hyp.update(U, h, data)
            if rate is not None:
                dU = (h[:, None] if self.local_dt else h) * rate
                s = admissible_fraction(hyp.thermo, Unew, dU)
                Unew += s[:, None] * dU
                scale = s if scale is None else np.minimum(scale, s)
            for f in inside:
                Unew = f(Unew, h, self.ctx, data.prim, self._constrain(h))
            if not self.local_dt:
                flux_int = flux_int + dt * data.mass_flux
            if a:
                Unew = a * U0 + (1.0 - a) * Unew
                flux_int = (1.0 - a) * flux_int
            self.boundaries.apply(Unew, self.t + h)
            if self.stage_hook is not None:
                self.stage_hook(Unew)
            U = Unew
        self._flux_int = flux_int
        return U, dt, scale

    def _first_stage(self, U0, first):
        """``hyperbolic.prepare(U0)``, once per step while the attempts' U0 is the same (compared by
        value): with the sources inside the stages a restart starts again from the step's input;
        with Strang halves U0 moves with Δt and is prepared again.  The stage data are a function
        of U0 alone, so the reuse changes no bit."""
        if first is not None and "U0" in first and np.array_equal(first["U0"], U0):
            return first["data"]
        data = self.hyperbolic.prepare(U0)
        if first is not None:
            first.update(U0=np.array(U0, copy=True), data=data)
        return data

    def _constrain(self, dt):
        """The boundary post-processing at the end of a stage, as a callable on a state (stage sources)."""
        return lambda W: self.boundaries.apply(W, self.t + dt)

    def _tau(self, data):
        """The IDP bound of a stage: τ_max (global) or m_i/(2 d_ii) per node (local)."""
        if not self.local_dt:
            return data.tau
        return data.bound

    def _request(self, dt_max):
        """The Δt (scalar, or per node) to try first: predicted from the last step, growth limited."""
        if self.local_dt:
            if self.last_dtv is not None:
                dt_req = np.minimum(self.growth * self.last_dtv, 0.98 * self.cfl * self.last_tau)
            else:
                dt_req = self.cfl * self._tau(self.hyperbolic.prepare(self.U))
            if not np.all(np.isfinite(dt_req)):
                raise StepRejected(f"local time step not finite at t={self.t:.6g} (a node without wave speed)")
            clock = self.clock(dt_req)
            if dt_max is not None and clock > dt_max:
                dt_req = dt_req * (dt_max / clock)
            return dt_req
        if self.last_dt:
            dt_req = min(self.growth * self.last_dt, 0.98 * self.cfl * self.last_tau)
        else:
            dt_req = self.cfl * self.hyperbolic.rate(self.U)[1]
        return dt_req if dt_max is None else min(dt_req, dt_max)

    @staticmethod
    def clock(dt) -> float:
        """How far the clock advances for a step of length ``dt`` (the median of local steps)."""
        return _median(dt) if np.ndim(dt) else float(dt)

    def step(self, dt_max: float | None = None, max_restarts: int = 12) -> float:
        """Advance one step (the clock by at most ``dt_max``); return the clock's advance."""
        # predict Δt from the last step (growth limited) so the first half source
        # step needs no extra rate evaluation; a wrong guess restarts the step
        dt_req = self._request(dt_max)
        rate, explicit = SPLITS[self.split](self, self.U)
        around, inside = SOURCE_SPLITS[self.source_split](self.sources)
        attempts = 0
        first = {}   # the first stage's data, shared by the attempts (_first_stage)
        for _ in range(max_restarts):
            U = self.U.copy()
            try:
                U = self._sources(U, 0.5 * dt_req, around)
                U, dt, scale = self._rk(U, dt_req, rate, inside, first)
                U = self._sources(U, 0.5 * dt, around)
                if self.parabolic is not None:
                    self.parabolic.refresh = self.steps % self.refresh_every == 0
                    U = self.parabolic.step(U, dt, explicit, scale)
                clock = self.clock(dt)   # a median over the nodes with local steps: once
                self.boundaries.apply(U, self.t + clock)
                self.hyperbolic.primitive_checked(U)
            except _Restart as r:
                self.rejected += 1
                self.restarts_cfl += 1
                attempts += 1
                if rate is not None and r.later and attempts >= DELTA_ATTEMPTS:
                    # δ-form: the frozen rate keeps moving a later stage's bound; a Lie step instead
                    self.split_fallbacks += 1
                    rate = explicit = None
                    continue
                dt_req = r.dt
                continue
            except OutsideDomain as exc:
                self.rejected += 1
                self.restarts_domain += 1
                if rate is not None:   # δ-form: retry the step as a Lie step first, at the same Δt
                    log.debug("δ-form step at t=%.6g retried as a Lie step: %s", self.t, exc)
                    self.split_fallbacks += 1
                    rate = explicit = None
                    continue
                log.debug("step restarted at t=%.6g: %s", self.t, exc)
                dt_req = 0.5 * (dt_req if np.any(dt_req) else self.last_dt)
                continue
            if self.local_dt:
                self.last_mass_error = float("nan")   # not conservative in pseudo-time
                self.last_dtv = dt
            else:
                m = self.hyperbolic.ops.lumped_mass
                mass_old, mass_new = float(m @ self.U[:, 0]), float(m @ U[:, 0])
                self.last_mass_error = abs(mass_new - mass_old - self._flux_int) / mass_old
            self.U = U
            self.t += clock
            self.steps += 1
            self.last_dt = clock
            return clock
        raise StepRejected(f"step at t={self.t:.6g} s left the invariant domain after "
                           f"{max_restarts} restarts (last dt {self.clock(dt_req):.3g} s)")

    def run_until(self, t_end: float, callback: Callable | None = None) -> None:
        while self.t < t_end * (1 - 1e-14):
            self.step(dt_max=t_end - self.t)
            if callback is not None and callback(self) is False:
                break


def _median(x) -> float:
    """``float(np.median(x))`` without its generic-axis machinery (10 against 30 µs a call on 1.7k
    nodes, twice per step): the same order statistics, the mean of the middle two taken as NumPy
    does ((a + b) / 2), NaN if any entry is NaN or ``x`` is empty."""
    x = np.asarray(x, dtype=float).ravel()
    n = x.size
    if n == 0 or np.isnan(x).any():
        return float(np.median(x)) if n else float("nan")
    k = n // 2
    if n % 2:
        return float(np.partition(x, k)[k])
    part = np.partition(x, [k - 1, k])
    return float((part[k - 1] + part[k]) / 2.0)


class _Restart(Exception):
    def __init__(self, dt, later=False):
        super().__init__(dt)
        self.dt, self.later = dt, later


def _restart_step(sim, dt, tau):
    """Restart the step below the later stage's bound, with a margin of at least 2 %: at CFL ≈ 1
    the bound of the new attempt's stage moves with Δt, and restarting at it exactly creeps towards
    it (the default scene at CFL 1 failed its first step after 12 restarts, until session 9)."""
    f = min(sim.cfl, CFL_RESTART_MAX)
    raise _Restart(np.minimum(dt, f * tau) if sim.local_dt else f * tau, later=True)


def _shorten_stage(sim, dt, tau):
    """Local time steps: this stage alone takes min(Δt_i, f τ_i), f = min(cfl, 0.98), at every node
    (the lengths a restart would try; module Notes); one global step restarts (:func:`_restart_step`)."""
    if not sim.local_dt:
        _restart_step(sim, dt, tau)
    sim.stages_shortened += 1
    return np.minimum(dt, min(sim.cfl, CFL_RESTART_MAX) * tau)


#: What a later Runge–Kutta stage does whose IDP bound lies below the Δt in use
#: (``numerics.stage_bound``; module Notes): ``(sim, dt, tau) -> the stage's length``, or raise
#: :class:`_Restart`.
STAGE_BOUNDS: dict[str, Callable] = {"restart": _restart_step, "shorten": _shorten_stage}
