r"""Vector extrapolation of the pseudo-time iterates of a steady run (``numerics.acceleration``).

A steady run iterates a fixed-point map U ↦ Φ(U) (one split step).  Late in
its transient the iterates approach the fixed point along a few slowly decaying
modes (on the default scene the residual falls by about 18 % per flow time,
some 135 steps).  Reduced-rank extrapolation (RRE) [1]_ [2]_ takes k + 2 samples
x_0 … x_{k+1}, ``every`` steps apart, and replaces the state by the combination
of them that minimises the combined difference:

.. math:: \min_\gamma \Big\| \sum_{j=0}^{k} \gamma_j\,W(x_{j+1} - x_j) \Big\|_2
          \quad\text{subject to}\quad \sum_j \gamma_j = 1, \qquad
          U \leftarrow \sum_{j=0}^{k} \gamma_j\, x_{j+1},

with W the weights of the steady residual (√m_i per node, 1/Σ_i m_i|x_{0,i,c}|
per component), so the norm is that in which the run is judged.  For iterates
e_j = A^j e_0 of a linear map with at most k modes (eigenvalues ≠ 1) the result is
the fixed point: a polynomial of degree k with p(1) = 1 annihilates e_0.

Rules (:class:`RRE`):

- Only where the convergence is slow and geometric: the residuals at the k + 2
  samples must fall strictly, by a mean factor ≥ ``slow`` (0.8) per sample.  A
  transport transient (a front moving through the mesh, the free-fall strip
  started from a uniform stream: a residual that stalls and rises as the front
  arrives, then falls fast as it leaves) fails it.  On that strip RRE without
  any rule jumped 56 times and was not steady after 8000 steps, against 738
  plain; with the mean factor alone (first jump at step 140, on residuals
  13.2 … 7.35, 7.99) and the revert rule below, 20 jumps and not steady either.
- Only in the transient (``numerics.acceleration = "rre"``): samples are taken while the last
  monitored residual is above ``numerics.steady_tol``; once it is below, the buffer is dropped
  and nothing more is done unless the residual rises again.  Every sample taken
  just before an extrapolation has a residual above the tolerance, so a window
  the stopping rule accepts (all its residuals below the tolerance) never
  contains an extrapolation: the steady state is judged on plain pseudo-time
  iterates, and it is a fixed point of Φ whatever the path to it.
- An extrapolated state that leaves the invariant domain (ρ ≤ 0, θ ≤ 0, ν ≥
  ν_max; :meth:`Hyperbolic.primitive_checked`) is not used; the run goes on
  from its last iterate (counted in ``rejected``).
- A jump is judged at the next monitor sample: if the residual is then larger
  than just before the jump, the state before it is restored and RRE pauses
  for four buffers' worth of samples (``reverted``; on the default scene's
  cold coarse stage the jumps during the fill were undone, on the default mesh
  none).
- *Drift mode* (``numerics.acceleration = "rre_drift"``, the default since 0.11.0;
  ``RRE(drift=True)``).  Below the tolerance a steady run still waits for the pile: on the
  default mesh the residual is below 10⁻³ from step ~800 of 2130, and the pile mass relaxes
  with a time constant of about ten flow times until it drifts by less than 1 % per window
  (reports, *Version 0.10.2*); a coarse stage waits so for most of its steps.  In drift mode the
  samples go on below the tolerance while the pile mass, over the buffer's span, approaches
  its limit geometrically so slowly that a window starting now would still see it drift by
  more than the rule's bound (:func:`geometric_drift`,
  :func:`~kinetic_flow.solver.steady._pile_drifting`): only then can a jump, which restarts
  the window, let the run stop sooner.  The stopping rule's window then
  restarts: it must begin after the last jump or undoing (``changed_at``;
  :func:`~kinetic_flow.solver.steady.is_steady`), so a window the rule accepts still holds plain
  pseudo-time iterates only; and RRE takes no samples for one window after a jump made below
  the tolerance (``hold_until``), so that window can pass.  Such a jump is undone if the next
  residual is above the tolerance.
- *Patched nodes* (``patch_share``; 10⁻³ in drift mode): where the extrapolation leaves the
  invariant domain at a few near-vacuum nodes (on the default scene: on and just below the
  intruder's bottom, in its shadow, where ν ≈ 2·10⁻⁹, the lowest densities −5·10⁻⁵ and
  −1·10⁻⁵ kg/m³), those nodes keep their last iterate if they hold at most this share of the
  mass (measured 2·10⁻¹¹–2·10⁻⁹); otherwise the jump is not used.
- Samples are taken at steps that are multiples of ``every`` (a multiple of
  the monitor and parabolic refresh strides), and the buffer, the state before a
  jump not yet judged and the counters are part of the checkpoint, so a
  resumed run repeats the uninterrupted one bit for bit.

References
----------
.. [1] A. Sidi, *Vector Extrapolation Methods with Applications*, SIAM (2017),
   Ch. 1 (RRE: the constrained least-squares form used here).
.. [2] D. A. Smith, W. F. Ford and A. Sidi, "Extrapolation methods for vector
   sequences", SIAM Review 29 (1987) 199–233.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from .hyperbolic import OutsideDomain

__all__ = ["ACCELERATIONS", "RRE", "rre_combination", "geometric_tail", "geometric_drift"]

log = logging.getLogger(__name__)

#: singular values of the difference matrix below this fraction of the largest are dropped
RCOND = 1e-10


def rre_combination(X, node_weights, comp_weights):
    r"""The RRE coefficients γ (k + 1,) of samples ``X`` (k + 2, N, C), in the weighted norm.

    Returns γ with Σ γ = 1; the extrapolated state is ``np.tensordot(γ, X[1:], axes=1)``.

    Notes
    -----
    With D_j = W(x_{j+1} − x_j) and γ_k = 1 − Σ_{j<k} γ_j the constrained problem is the
    unconstrained least-squares problem

    .. math:: \min_{\gamma_0..\gamma_{k-1}} \Big\| D_k + \sum_{j<k}\gamma_j (D_j - D_k) \Big\|_2,

    solved by SVD (minimum-norm solution, singular values below ``RCOND`` = 10⁻¹⁰ of the
    largest dropped), so samples that already span the error exactly (a rank-deficient D)
    give a combination of moderate size rather than an ill-conditioned normal-equation solve.
    """
    X = np.asarray(X, float)
    if X.ndim != 3 or X.shape[0] < 3:
        raise ValueError(f"need at least 3 samples of shape (N, C), got {X.shape}")
    W = np.sqrt(np.asarray(node_weights, float))[:, None] * np.asarray(comp_weights, float)[None, :]
    D = (np.diff(X, axis=0) * W[None]).reshape(X.shape[0] - 1, -1)
    M = (D[:-1] - D[-1]).T
    y = np.linalg.lstsq(M, -D[-1], rcond=RCOND)[0]
    return np.r_[y, 1.0 - y.sum()]


def geometric_tail(t, y) -> float:
    r"""The change still to come of a series settling geometrically, relative to its limit.

    Parameters
    ----------
    t, y : array_like
        Sample times and values (e.g. the pile mass over the stopping rule's window).

    Returns
    -------
    float
        (y₂ − y∞) / abs(y∞) (Notes): how far the last value still is from where the series is
        heading; 0 for a constant series, NaN when the samples are not a geometric approach (q
        outside (0, 1): an oscillation, a stall or a growing change) or fewer than three.

    Notes
    -----
    From the first, the middle (the sample nearest the middle time) and the last sample y₀, y₁,
    y₂, Aitken's Δ² limit [3]_ is

    .. math:: q = \frac{y_2 - y_1}{y_1 - y_0}, \qquad
              y_\infty = y_2 + (y_2 - y_1)\,\frac{q}{1 - q},

    exact for y_k = y∞ + A q^k sampled at equal steps.  On the default scene, over the
    stopping rule's window, it puts the dense-zone area's remaining change at 0.60 % against the
    0.56 % measured by running on to the fixed point (reports, *Version 0.9.2*).

    References
    ----------
    .. [3] A. C. Aitken, "On Bernoulli's numerical solution of algebraic equations",
       Proc. R. Soc. Edinburgh 46 (1926) 289–305.
    """
    return _aitken(t, y)[0]


def geometric_drift(t, y, horizon: float) -> float:
    r"""The change to come over the next ``horizon`` (s) of a series settling geometrically,
    relative to its limit: what a window of that length starting now would see.

    Returns
    -------
    float
        abs(y₂ − y∞)/abs(y∞) · (1 − q^(horizon/h)), with y∞ and q of :func:`geometric_tail` and h
        the time from its middle sample to its last; NaN where that is NaN; 0 for a constant
        series.

    Notes
    -----
    For :math:`y = y_\infty + A e^{-t/\tau}` sampled at equal steps, :math:`q = e^{-h/\tau}` and the
    change over the next H is :math:`|A| e^{-t/\tau}(1 - e^{-H/\tau})`; with H the stopping rule's window it is that window's
    peak-to-peak drift if the run goes on plainly, so drift mode extrapolates only while that
    would still exceed the rule's bound (:func:`~kinetic_flow.solver.steady._pile_drifting`).
    """
    tail, q, h = _aitken(t, y)
    if not np.isfinite(tail) or tail == 0.0:
        return tail
    return float(abs(tail) * (1.0 - q ** (horizon / h)))


def _aitken(t, y):
    """(tail, q, h) of :func:`geometric_tail` (its Notes): the relative change still to come, the
    ratio q and the time h from the middle sample to the last; (0, NaN, NaN) for a constant series,
    a NaN tail where the samples are not a geometric approach."""
    nan = float("nan")
    t, y = np.asarray(t, float), np.asarray(y, float)
    if t.size < 3 or not np.all(np.isfinite(y)):
        return nan, nan, nan
    i = int(np.argmin(np.abs(t - 0.5 * (t[0] + t[-1]))))
    y0, y1, y2 = y[0], y[i], y[-1]
    if y2 == y1 == y0:
        return 0.0, nan, nan
    if y1 == y0 or i in (0, t.size - 1):
        return nan, nan, nan
    q = (y2 - y1) / (y1 - y0)
    if not 0.0 < q < 1.0:
        return nan, nan, nan
    limit = y2 + (y2 - y1) * q / (1.0 - q)
    return (float((y2 - limit) / abs(limit)) if limit else nan), float(q), float(t[-1] - t[i])


@dataclass
class RRE:
    """RRE every ``every`` steps on ``depth`` + 2 samples (module Notes).

    Parameters
    ----------
    every : int
        Steps between samples: a multiple of the monitor stride (the residual is
        fresh at every sample) and of ``Simulation.refresh_every`` (checkpoints).
    depth : int
        k: the number of differences is k + 1.
    slow : float
        Extrapolate only if the residuals at the samples fell strictly, by a mean factor of
        at least ``slow`` per sample: slow geometric convergence, where it pays.

    drift : bool
        Drift mode (``numerics.acceleration = "rre_drift"``): also extrapolate below the
        tolerance while the pile still drifts (module Notes).
    patch_share : float
        Nodes whose extrapolated state is outside the invariant domain keep their last iterate
        if together they hold at most this share of the mass (0: the whole jump is refused).

    Attributes
    ----------
    jumps, skipped, rejected, reverted : int
        Extrapolations used; not tried (the residuals were not a slow decrease); not used
        (outside the domain); undone (the next residual was larger than the one before the
        jump, or above the tolerance for a jump made below it: then RRE pauses for
        ``pause_cycles`` buffers' worth of samples).
    patched : int
        Nodes that kept their last iterate in jumps that were used (``patch_share``).
    changed_at, hold_until : float
        Time (s) of the last jump or undoing (the stopping rule's window must begin after it);
        drift mode: no samples before ``hold_until``, one window after a jump below the tolerance.
    """
    every: int = 20
    depth: int = 5
    slow: float = 0.8
    samples: list = field(default_factory=list)
    residuals: list = field(default_factory=list)
    jumps: int = 0
    skipped: int = 0
    rejected: int = 0
    reverted: int = 0
    pause_cycles: int = 4
    paused: int = 0                # samples still to skip after an undone jump
    pending: tuple | None = None   # (state before the last jump, its residual) until judged
    drift: bool = False            # also below the tolerance, while the run is not steady
    patch_share: float = 0.0       # nodes outside the domain of a mass share up to this keep their last iterate
    patched: int = 0
    changed_at: float = -np.inf    # time of the last jump or undo: the stopping rule's window starts after it
    hold_until: float = -np.inf    # drift mode: no samples before this time (one window after a jump below tol)

    def __post_init__(self):
        if self.every < 1 or self.depth < 1 or self.pause_cycles < 0 or not 0 < self.slow <= 1:
            raise ValueError(f"RRE needs every >= 1, depth >= 1, pause_cycles >= 0 and 0 < slow <= 1; got "
                             f"every={self.every}, depth={self.depth}, pause_cycles={self.pause_cycles}, "
                             f"slow={self.slow}")

    def observe(self, sim, lumped_mass, residual: float, tol: float, window: float = 0.0,
                drifting: bool = True) -> str | None:
        """Called after each monitor sample of a run not yet steady, with its steady ``residual``,
        the tolerance, the stopping rule's ``window`` (s) and whether the pile still has more than
        the rule's drift bound to go (drift mode jumps below the tolerance only then).

        Returns ``"jump"`` when ``sim.U`` was replaced by an extrapolation, ``"revert"``
        when the last one was undone, else None.
        """
        if self.pending is not None:          # the first sample after a jump judges it
            U_prev, r_prev = self.pending
            self.pending = None
            # a jump made below the tolerance (drift mode) only has to keep the residual below it
            if not residual <= max(r_prev, tol):
                sim.U = U_prev
                self.changed_at = sim.t
                self.hold_until = -np.inf
                self.reverted += 1
                self.paused = self.pause_cycles * (self.depth + 2)
                self._drop()
                log.debug("RRE at step %d: residual %.3g after the jump against %.3g before; undone, "
                          "pausing for %d samples", sim.steps, residual, r_prev, self.paused)
                return "revert"
        if not (residual > tol or (self.drift and drifting)):
            self._drop()
            return None
        if sim.t < self.hold_until:
            self._drop()
            return None
        if sim.steps % self.every:
            return None
        if self.paused:
            self.paused -= 1
            return None
        self.samples.append(sim.U.copy())
        self.residuals.append(float(residual))
        if len(self.samples) < self.depth + 2:
            return None
        X, r = np.array(self.samples), np.array(self.residuals)
        self._drop()
        factor = (r[-1] / r[0]) ** (1.0 / (len(r) - 1))
        if not (np.all(np.diff(r) < 0) and factor >= self.slow):
            self.skipped += 1
            log.debug("RRE at step %d: residuals %s not a slow geometric decrease; no jump",
                      sim.steps, np.array2string(r, precision=3))
            return None
        comp = 1.0 / ((lumped_mass[:, None] * np.abs(X[0])).sum(0) + 1e-300)
        with np.errstate(all="ignore"):
            g = rre_combination(X, lumped_mass, comp)
            U = np.tensordot(g, X[1:], axes=1)
        if not np.all(np.isfinite(U)):
            self.rejected += 1
            log.debug("RRE at step %d: not finite, not used", sim.steps)
            return None
        sim.boundaries.apply(U, sim.t)
        if self.patch_share > 0:   # nodes outside the domain keep their last iterate, if they weigh little
            bad = ~sim.hyperbolic.admissible(U)
            if bad.any():
                share = (lumped_mass[bad] * X[-1][bad, 0]).sum() / (lumped_mass * X[-1][:, 0]).sum()
                if share <= self.patch_share:
                    U[bad] = X[-1][bad]
                    self.patched += int(bad.sum())
                    log.debug("RRE at step %d: %d nodes (mass share %.2g) outside the domain keep their "
                              "last iterate", sim.steps, int(bad.sum()), share)
        try:
            sim.hyperbolic.primitive_checked(U)
        except OutsideDomain as exc:
            self.rejected += 1
            log.debug("RRE at step %d left the invariant domain (%s), not used", sim.steps, exc)
            return None
        self.pending = (X[-1], float(residual))
        self.changed_at = sim.t
        if not residual > tol:   # drift mode: let one whole window of plain iterates follow
            self.hold_until = sim.t + window
        # the parabolic CG start's history (the last step's changes, Parabolic._start) is kept: it
        # only sets the iteration count
        sim.U = U
        self.jumps += 1
        log.debug("RRE at step %d: gamma %s", sim.steps, np.array2string(g, precision=2))
        return "jump"

    def _drop(self):
        """Forget the samples taken so far."""
        self.samples.clear()
        self.residuals.clear()

    # -- checkpoints -------------------------------------------------------
    def state(self) -> dict:
        """Arrays for a checkpoint (``rre_*``)."""
        pend = self.pending
        return dict(rre_samples=np.array(self.samples) if self.samples else np.empty((0,)),
                    rre_pending=pend[0] if pend is not None else np.empty((0,)),
                    rre_residuals=np.array(self.residuals, float),
                    rre_meta=np.array([self.jumps, self.rejected, self.reverted, self.paused,
                                       pend[1] if pend is not None else np.nan, self.skipped,
                                       self.changed_at, self.hold_until, self.patched]))

    def restore(self, arrays) -> None:
        """Undo :meth:`state` (``arrays``: a mapping with its keys)."""
        s = arrays["rre_samples"]
        self.samples = [x.copy() for x in s] if s.ndim == 3 else []
        self.residuals = [float(x) for x in arrays["rre_residuals"]]
        m = arrays["rre_meta"]
        self.jumps, self.rejected, self.reverted, self.paused = int(m[0]), int(m[1]), int(m[2]), int(m[3])
        self.skipped = int(m[5])
        if m.size > 6:      # checkpoints before 0.11.0 have no drift-mode times
            self.changed_at, self.hold_until, self.patched = float(m[6]), float(m[7]), int(m[8])
        p = arrays["rre_pending"]
        self.pending = (p.copy(), float(m[4])) if p.ndim == 2 else None


#: ``numerics.acceleration`` -> factory of the accelerator (None: plain pseudo-time iteration)
ACCELERATIONS = {
    "none": lambda: None,
    "rre": RRE,
    "rre_drift": lambda: RRE(drift=True, patch_share=1e-3),
}
