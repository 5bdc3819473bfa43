"""Mesh convergence of a scene: quantities, observed orders, Richardson extrapolation.

The scene is run on meshes whose sizes (``mesh.size_intruder``,
``mesh.size_far``) shrink by ``ratio`` (default √2) per level.  For each
reported quantity q with values q_k on the last three levels,

.. math:: p = \\frac{\\ln\\big((q_{k-2} - q_{k-1})/(q_{k-1} - q_k)\\big)}{\\ln r}, \\qquad
          q_\\infty = q_k + \\frac{q_k - q_{k-1}}{r^p - 1},

and each level's error is :math:`|q_k - q_\\infty|` [1]_.  Where the differences do not shrink
monotonically the order is reported as NaN (not converging, or converged to
round-off) and q_∞ as the finest value.  The table follows deal.II's
ConvergenceTable layout.

Some quantities carry a standard error of their own at every level (:data:`UNCERTAINTIES`:
the catenary fit's parameter errors, the peak's from the fit's covariance, the direct
lift's standard deviation over the steady window).  When the two last changes are both
within :data:`NOISE_SIGMAS` times the larger of the two finest levels' errors, the
differences are noise and no order can be read from them; such a quantity is reported as
``within_uncertainty`` rather than ``not_converging`` (``status``; ``converging`` when an
order ≥ :data:`MIN_ORDER` was observed).

A mesh of one resolution is one sample of many: a 0.1 % change of one mesh size makes gmsh
triangulate differently and moves the answers (the default scene's w by up to 0.02 R, more than
a level-to-level change).  With ``replicas`` K > 1 every level is run on K meshes whose far-field
size is :math:`h_{far}(1 + \\delta s_j)`, :math:`s = 0, 1, -1, 2, -2, \\dots`,
:math:`\\delta` = ``jitter`` (default 1e-3): the level's value is the replicas' mean and its
standard error :math:`\\sigma_k = s_k/\\sqrt{K}` (:math:`s_k` the replicas' sample standard
deviation) replaces the fit's.  With at least four levels the model
:math:`q_k = q_\\infty + C\\,r^{-p k}` is also fitted to all levels by weighted least squares
(weights :math:`1/\\sigma_k^2`, :func:`scipy.optimize.curve_fit` with ``absolute_sigma``),
giving the order and the extrapolated value with standard errors (``order_fit``,
``order_fit_err``, ``extrapolated_fit``, ``extrapolated_fit_err``) and the fit's reduced
:math:`\\chi^2` and its upper-tail probability.  ``fit_status`` reads it: ``poor_fit`` when
that probability is below :data:`FIT_P_MIN` (0.05: the power law does not describe the levels
within their errors), else ``converging`` when the order lies two standard errors above
:data:`MIN_ORDER`, else ``unresolved``.  With few replicas the standard errors are themselves
uncertain (with K = 3 a sample s.d. is within a factor 2 of the true one only about three times in
four), so the χ² probability is a rough guide, and a level whose replicas happen to agree
closely weighs heavily in the fit.

References
----------
.. [1] P. J. Roache, "Quantification of uncertainty in computational fluid
   dynamics", Annu. Rev. Fluid Mech. 29 (1997) 123–160 (observed order and
   Richardson extrapolation, Eqs. (4)–(6)).
"""
from __future__ import annotations

import dataclasses
import logging
import math
from pathlib import Path

import numpy as np

from .scene import Scene

__all__ = ["MIN_ORDER", "NOISE_SIGMAS", "QUANTITIES", "UNCERTAINTIES", "level_scenes", "observed_order",
           "convergence_status", "fit_order", "fit_status", "replica_scenes", "run_convergence", "tabulate",
           "format_table"]

log = logging.getLogger(__name__)

#: name -> function(summary) -> float (NaN when missing)
QUANTITIES = {
    "w": lambda s: _get(s, "catenary", "w"),
    "c": lambda s: _get(s, "catenary", "c"),
    "p": lambda s: _get(s, "catenary", "p"),
    "front_height": lambda s: _get(s, "catenary", "w") + _get(s, "catenary", "p"),
    "dense_zone_area": lambda s: _get(s, "solver", "dense_zone_area"),
    "lift_direct": lambda s: _get(s, "solver", "lift_direct"),
    "lift_model": lambda s: _get(s, "lift", "F_model"),
}


#: name -> function(summary) -> the quantity's standard error at that level (NaN when it has none)
UNCERTAINTIES = {
    "w": lambda s: _get(s, "catenary", "w_err"),
    "c": lambda s: _get(s, "catenary", "c_err"),
    "p": lambda s: _get(s, "catenary", "p_err"),
    "front_height": lambda s: _get(s, "catenary", "peak_err"),
    "lift_direct": lambda s: _get(s, "solver", "window_lift_std"),
}

#: changes within this many standard errors count as noise (module Notes)
NOISE_SIGMAS = 2.0


def _get(summary, *keys) -> float:
    d = summary
    for k in keys:
        if not isinstance(d, dict) or d.get(k) is None:
            return math.nan
        d = d[k]
    return float(d)


def level_scenes(scene: Scene, levels: int, ratio: float = math.sqrt(2.0)) -> list[Scene]:
    """The scene with mesh sizes divided by ratio**k, k = 0..levels-1."""
    if levels < 1:
        raise ValueError(f"converge: --levels must be >= 1, got {levels!r}")
    if not ratio > 1:
        raise ValueError(f"converge: ratio must be > 1, got {ratio!r}")
    out = []
    for k in range(levels):
        f = ratio ** (-k)
        mesh = dataclasses.replace(scene.mesh, size_intruder=scene.mesh.size_intruder * f,
                                   size_far=scene.mesh.size_far * f)
        out.append(dataclasses.replace(scene, mesh=mesh, name=f"{scene.name}-L{k}"))
    return out


MIN_ORDER = 0.5   # below this observed order no Richardson extrapolation (module Notes)


def replica_scenes(scene: Scene, replicas: int, jitter: float = 1e-3) -> list[Scene]:
    """``replicas`` meshes of one resolution: ``mesh.size_far`` × (1 + jitter·s_j), s = 0, 1, −1, 2, …"""
    if not isinstance(replicas, int) or replicas < 1:
        raise ValueError(f"converge: --replicas must be an integer >= 1, got {replicas!r}")
    if not 0 < jitter < 0.1:
        raise ValueError(f"converge: --jitter must be in (0, 0.1), got {jitter!r}")
    out = []
    for j in range(replicas):
        s = (j + 1) // 2 * (1 if j % 2 else -1)
        mesh = dataclasses.replace(scene.mesh, size_far=scene.mesh.size_far * (1.0 + jitter * s))
        out.append(scene if j == 0 else dataclasses.replace(scene, mesh=mesh, name=f"{scene.name}r{j}"))
    return out


def fit_order(q, sigma, ratio: float) -> dict:
    """Weighted least-squares fit of q_k = q_∞ + C r^(−p k) to all levels (module Notes).

    Returns ``order_fit``, ``order_fit_err``, ``extrapolated_fit``, ``extrapolated_fit_err``,
    ``chi2_dof`` and ``chi2_p`` (the χ² upper-tail probability); NaN without at least four
    finite levels with positive errors, or when the fit fails.
    """
    nan = dict(order_fit=math.nan, order_fit_err=math.nan, extrapolated_fit=math.nan,
               extrapolated_fit_err=math.nan, chi2_dof=math.nan, chi2_p=math.nan)
    q, sigma = np.asarray(q, float), np.asarray(sigma, float)
    k = np.arange(q.size, dtype=float)
    ok = np.isfinite(q) & np.isfinite(sigma) & (sigma > 0)
    if ok.sum() < 4:
        return nan
    k, q, sigma = k[ok], q[ok], sigma[ok]
    from scipy.optimize import curve_fit

    def model(kk, q_inf, amp, p):
        return q_inf + amp * ratio ** (-p * kk)

    p0, _ = observed_order(q, ratio)
    p0 = p0 if math.isfinite(p0) and 0.1 < p0 < 8 else 1.0
    guess = (q[-1], q[0] - q[-1], p0)
    try:
        popt, pcov = curve_fit(model, k, q, p0=guess, sigma=sigma, absolute_sigma=True,
                               bounds=([-np.inf, -np.inf, 0.0], [np.inf, np.inf, 20.0]), max_nfev=2000)
    except (RuntimeError, ValueError):
        return nan
    err = np.sqrt(np.clip(np.diag(pcov), 0.0, np.inf))
    chi2 = float(np.sum(((q - model(k, *popt)) / sigma) ** 2))
    dof = q.size - 3
    from scipy.stats import chi2 as chi2_dist
    return dict(order_fit=float(popt[2]), order_fit_err=float(err[2]), extrapolated_fit=float(popt[0]),
                extrapolated_fit_err=float(err[0]), chi2_dof=chi2 / dof if dof else math.nan,
                chi2_p=float(chi2_dist.sf(chi2, dof)) if dof else math.nan)


def observed_order(q, ratio: float):
    """(order, extrapolated value) from the last three values of q (see module Notes)."""
    q = np.asarray(q, float)
    if q.size < 3 or not np.all(np.isfinite(q[-3:])):
        return math.nan, (float(q[-1]) if q.size else math.nan)
    d1, d2 = q[-3] - q[-2], q[-2] - q[-1]
    if d1 == 0 or d2 == 0 or np.sign(d1) != np.sign(d2) or abs(d2) >= abs(d1):
        return math.nan, float(q[-1])
    p = math.log(d1 / d2) / math.log(ratio)
    if p < MIN_ORDER:
        return p, float(q[-1])
    return p, float(q[-1] + (q[-1] - q[-2]) / (ratio ** p - 1.0))


def convergence_status(q, sigma, order) -> str:
    """``converging``, ``within_uncertainty`` or ``not_converging`` (module Notes) for the values
    ``q`` of the levels, their standard errors ``sigma`` (NaN: none) and the observed ``order``."""
    if math.isfinite(order) and order >= MIN_ORDER:
        return "converging"
    q, sigma = np.asarray(q, float), np.asarray(sigma, float)
    if q.size >= 3 and np.all(np.isfinite(q[-3:])) and np.all(np.isfinite(sigma[-2:])):
        if np.abs(np.diff(q[-3:])).max() <= NOISE_SIGMAS * sigma[-2:].max():
            return "within_uncertainty"
    return "not_converging"


def run_convergence(scene: Scene, out_dir: str | Path, levels: int = 3, ratio: float = math.sqrt(2.0),
                    runner=None, warm: bool = False, replicas: int = 1, jitter: float = 1e-3) -> dict:
    """Run every level (``runner(scene, folder) -> summary``, default the pipeline) and tabulate.

    With ``warm``, level k > 0 starts from level k − 1's final state
    (``folder/result.npz``) interpolated to its mesh, passed to the runner as
    ``initial_state`` (nested iteration, :mod:`kinetic_flow.solver.sequencing`);
    each row's ``wall_time_s`` is then that level's own time, and
    ``cumulative_wall_time_s`` what the study has paid up to it.

    With ``replicas`` K > 1 each level runs on K meshes of its resolution
    (:func:`replica_scenes`; replica j in ``level{k}/replica{j}``, replica 0 in ``level{k}``;
    warm replica j starts from replica j of the level before).  A level's row then holds the
    replicas' means (wall times too: what one run of the level costs), ``{q}_sd`` and
    ``{q}_sem``, and the replicas' own rows under ``replicas``; ``study_wall_time_s`` is the
    sum over every run.
    """
    if runner is None:
        from .pipeline import run_scene as runner
    out = Path(out_dir)
    level_list = level_scenes(scene, levels, ratio)
    chains = [replica_scenes(sc, replicas, jitter) for sc in level_list]
    rows = []
    totals = np.zeros(replicas)
    prev = [None] * replicas
    for k, reps in enumerate(chains):
        runs = []
        for j, sc in enumerate(reps):
            folder = out / f"level{k}" / ("" if j == 0 else f"replica{j}")
            if warm and prev[j] is not None:
                summary = runner(sc, folder, initial_state=_warm_state(prev[j], sc))
            else:
                summary = runner(sc, folder)
            prev[j] = (folder, sc)
            s = summary.get("solver", {})
            totals[j] += s.get("wall_time_total_s") or s.get("wall_time_s") or 0.0
            run = {"replica": j, "size_far": sc.mesh.size_far, "nodes": s.get("nodes"),
                   "wall_time_s": s.get("wall_time_s"), "cumulative_wall_time_s": float(totals[j])}
            run.update({name: f(summary) for name, f in QUANTITIES.items()})
            run.update({f"{name}_err": f(summary) for name, f in UNCERTAINTIES.items()})
            runs.append(run)
        row = _level_row(k, runs, warm)
        rows.append(row)
        log.info("converge level %d: %s", k, {key: v for key, v in row.items() if key != "replicas"})
    return tabulate(rows, ratio, replicas=replicas, jitter=jitter, study_wall_time_s=float(totals.sum()))


def tabulate(rows: list[dict], ratio: float, *, replicas: int = 1, jitter: float | None = None,
             study_wall_time_s: float | None = None) -> dict:
    """The convergence table of level ``rows`` (as :func:`run_convergence` makes them): per
    quantity the Richardson order and value, errors, status, and the least-squares fit."""
    table = {"ratio": ratio, "replicas": replicas, "jitter": jitter if replicas > 1 else None,
             "study_wall_time_s": study_wall_time_s, "levels": rows, "quantities": {}}
    for name in QUANTITIES:
        vals = [r[name] for r in rows]
        sig = [r.get(f"{name}_sem" if replicas > 1 else f"{name}_err", math.nan) for r in rows]
        p, q_inf = observed_order(vals, ratio)
        entry = {"order": p, "extrapolated": q_inf,
                 "errors": [abs(v - q_inf) if math.isfinite(v) else math.nan for v in vals],
                 "uncertainty": sig[-1] if sig else math.nan,
                 "status": convergence_status(vals, sig, p)}
        entry.update(fit_order(vals, sig, ratio))
        entry["fit_status"] = fit_status(entry)
        table["quantities"][name] = entry
    return table


#: a fit whose χ² has a smaller upper-tail probability than this does not describe the levels
FIT_P_MIN = 0.05


def fit_status(fit: dict) -> str:
    """``converging`` (χ² acceptable, order − 2 s.e. ≥ :data:`MIN_ORDER`), ``unresolved`` (χ²
    acceptable, order not that far above MIN_ORDER), ``poor_fit`` (χ² tail probability below
    :data:`FIT_P_MIN`: the power law does not describe the levels within their errors) or
    ``no_fit``."""
    p, e, pv = fit.get("order_fit", math.nan), fit.get("order_fit_err", math.nan), fit.get("chi2_p", math.nan)
    if not (math.isfinite(p) and math.isfinite(e)):
        return "no_fit"
    if math.isfinite(pv) and pv < FIT_P_MIN:
        return "poor_fit"
    return "converging" if p - 2.0 * e >= MIN_ORDER else "unresolved"


def _level_row(k: int, runs: list[dict], warm: bool) -> dict:
    """One level's row: the replicas' means, and with K > 1 their spread (module Notes)."""
    def mean(key):
        v = [r[key] for r in runs if r.get(key) is not None]
        return float(np.mean(v)) if v else None

    nodes = mean("nodes")
    row = {"level": k, "nodes": runs[0]["nodes"] if len(runs) == 1 else
           (None if nodes is None else int(round(nodes))),
           "wall_time_s": mean("wall_time_s"), "cumulative_wall_time_s": mean("cumulative_wall_time_s"),
           "warm_from": k - 1 if warm and k else None}
    spread = {}
    for name in QUANTITIES:
        v = np.array([r[name] for r in runs], float)
        row[name] = float(v.mean())
        if v.size > 1:
            sd = float(v.std(ddof=1))
            spread[f"{name}_sd"], spread[f"{name}_sem"] = sd, sd / math.sqrt(v.size)
    for name in UNCERTAINTIES:
        row[f"{name}_err"] = float(np.mean([r[f"{name}_err"] for r in runs]))
    if len(runs) > 1:
        row.update(spread)
        row["replicas"] = runs
    return row


def _warm_state(prev, scene):
    """Level k − 1's final state (``result.npz`` in its folder) interpolated to ``scene``'s mesh."""
    from .mesh import build_mesh, load_mesh
    from .solver.results import load_result
    from .solver.transfer import transfer_state

    folder, prev_scene = prev
    res = load_result(Path(folder) / "result.npz")
    nodes = load_mesh(build_mesh(scene)).p.T
    return transfer_state(res.points, res.triangles, res.state, prev_scene, nodes, scene)[0]


def format_table(table: dict) -> str:
    """deal.II-style text table: one row per level, value and error per quantity, then orders.

    With replicas each level's value is the replicas' mean ± its standard error."""
    names = list(QUANTITIES)
    head = f"{'level':>5s} {'nodes':>7s} {'wall s':>8s} " + " ".join(f"{n:>14s}" for n in names)
    lines = [head]
    for r in table["levels"]:
        lines.append(f"{r['level']:5d} {r['nodes'] or 0:7d} {r['wall_time_s'] or 0:8.1f} "
                     + " ".join(f"{r[n]:14.5g}" if f"{n}_sem" not in r else
                                f"{_pm(r[n], r[f'{n}_sem'], '.5g'):>14s}" for n in names))
    q = table["quantities"]
    lines.append(f"{'order':>22s} " + " ".join(f"{q[n]['order']:14.3g}" for n in names))
    lines.append(f"{'extrapolated':>22s} " + " ".join(f"{q[n]['extrapolated']:14.5g}" for n in names))
    fitted = any(math.isfinite(q[n].get("order_fit", math.nan)) for n in names)
    if fitted:
        lines.append(f"{'fitted order':>22s} " + " ".join(
            f"{_pm(q[n].get('order_fit'), q[n].get('order_fit_err'), '.2f'):>14s}" for n in names))
        lines.append(f"{'fitted q_inf':>22s} " + " ".join(
            f"{_pm(q[n].get('extrapolated_fit'), q[n].get('extrapolated_fit_err'), '.4g'):>14s}" for n in names))
    lines.append(f"{'std. error (finest)':>22s} "
                 + " ".join(f"{q[n].get('uncertainty', math.nan):14.2g}" for n in names))
    short = {"converging": "converging", "within_uncertainty": "within 2 s.e.", "not_converging": "not conv."}
    lines.append(f"{'status':>22s} " + " ".join(f"{short.get(q[n].get('status'), '?'):>14s}" for n in names))
    if fitted:
        lines.append(f"{'fit status':>22s} " + " ".join(f"{q[n].get('fit_status', '?'):>14s}" for n in names))
    return "\n".join(lines)


def _pm(v, e, fmt) -> str:
    if v is None or not math.isfinite(v):
        return "–"
    return f"{v:{fmt}}±{e:.1g}" if e is not None and math.isfinite(e) else f"{v:{fmt}}"
