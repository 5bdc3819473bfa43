"""Calibration of one model constant on the n = 2, R = 4 in, h = 57 cm scene against the paper.

The issue's protocol allows calibrating on this one scene only; every other
finding is then a prediction (:mod:`kinetic_flow.validation.findings`).

Objective
---------
A weighted squared misfit of the catenary fit of the computed front,

.. math:: J = \\sum_k \\Big(\\frac{m_k - t_k}{\\sigma_k}\\Big)^2,
          \\quad k \\in \\{\\text{peak } w + p,\\ |w|,\\ c\\},

with the targets :data:`TARGETS` and scales :data:`SIGMAS` (weights
:math:`1/\\sigma_k^2`):

* peak height ``w + p`` = 1.2 R, σ = 0.1 R.  The paper prints no number:
  1.2 R is read off its Fig. 3c (bottom panel, n = 2) and is the value
  docs/reports.md and docs/theory.md compare with; σ is the reading
  precision of that figure.
* ``|w|`` = 0.8, σ = 0.15: the text's mean width "|w̄| ≈ 0.8" (Fig. 3c,
  dashed line); σ is the band of the issue's universal-width finding.
* ``c`` = x_m(2) = 4/(3π) = 0.4244, σ = 0.05: the text says c tracks the
  centre of mass x_m(n); σ is the tolerance of the issue's centre finding.

A run whose analysis finds no front scores :data:`FAILED_OBJECTIVE`.
:func:`objective_error` propagates the fit's standard errors of w and c into
J: differences of J below it are not resolved by the front's fit.

Method
------
:func:`calibrate` minimises J over one scene key in a bounded interval with
:func:`scipy.optimize.minimize_scalar` (``method="bounded"``: Brent's
golden-section/parabolic search, at most ``max_evals`` evaluations).  Each
evaluation is a pipeline run (:func:`kinetic_flow.pipeline.run_scene`) to
``numerics.t_end`` followed by a continuation of ``check_time`` seconds from
its final state; J is taken from the continuation and the change of w, c
and the peak over it is recorded as the front's drift (is the front
stationary?); ``converged`` and ``t_stop`` say whether and when the first
run met the steady criterion.  Evaluated values are rounded to
:data:`VALUE_DIGITS` decimals.  Results are cached in
``out_dir/evals/<key>=<value>/`` (``evaluation.json``; finished runs there are
reused and interrupted ones resumed), so a rerun of the same calibration
resumes.
"""
from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..geometry import superdisk_centroid
from ..io import write_json_atomic
from ..scene import Scene, default_scene, dump_scene, parse_scene

__all__ = ["TARGETS", "SIGMAS", "FAILED_OBJECTIVE", "CALIBRATION_SCENE", "VALUE_DIGITS", "objective",
           "objective_error", "measured_from_summary", "calibration_scene", "Evaluator", "calibrate",
           "calibration_record"]

log = logging.getLogger(__name__)

#: the paper's numbers for the n = 2, R = 4 in, h = 57 cm scene (units of R), see the module docstring
TARGETS = {"peak": 1.2, "w_abs": 0.8, "c": superdisk_centroid(2.0)}
#: misfit scales (weights 1/σ²), units of R
SIGMAS = {"peak": 0.1, "w_abs": 0.15, "c": 0.05}
#: objective of a run without a front (far above any fitted front's J)
FAILED_OBJECTIVE = 1.0e3
#: the only scene calibration may use: (intruder.shape, n, R (m), h (m))
CALIBRATION_SCENE = ("superdisk", 2.0, 0.1016, 0.57)
#: keys outside [model] that may be calibrated (the geometry, the grains and the feed are the experiment's)
CALIBRATABLE = ("inflow.temperature_ratio",)
#: decimals of the evaluated values (the optimiser's x is rounded before a run)
VALUE_DIGITS = 4
_FORMAT = 3  # of evaluation.json


def measured_from_summary(summary: dict) -> dict | None:
    """``{peak, w, w_abs, c, w_err, c_err}`` of a run's catenary fit, or None without a fit.

    ``w_err``, ``c_err`` are the fit's standard errors (NaN when missing).
    """
    cat = (summary or {}).get("catenary") or {}
    w, c, p = cat.get("w"), cat.get("c"), cat.get("p")
    if w is None or c is None or p is None:
        return None
    err = {k: float(cat[k]) if cat.get(k) is not None else math.nan for k in ("w_err", "c_err")}
    return {"peak": float(w) + float(p), "w": float(w), "w_abs": abs(float(w)), "c": float(c), **err}


def objective_error(measured: dict | None, targets: dict = TARGETS, sigmas: dict = SIGMAS) -> float:
    """Standard error of J from the fit's standard errors of w and c (linear propagation).

    .. math:: \\delta J = \\Big[\\sum_{k \\in \\{|w|, c\\}}
              \\big(2 (m_k - t_k)\\,\\delta m_k / \\sigma_k^2\\big)^2\\Big]^{1/2}

    The peak's error is left out (it needs the w–p covariance, which the
    summary does not keep), so this is a lower bound: differences of J
    smaller than it are not resolved by the fit.
    """
    if measured is None:
        return math.nan
    terms = [(2 * (measured[k] - targets[k]) * measured.get(e, math.nan) / sigmas[k] ** 2) ** 2
             for k, e in (("w_abs", "w_err"), ("c", "c_err"))]
    return float(math.sqrt(sum(terms)))


def objective(measured: dict | None, targets: dict = TARGETS, sigmas: dict = SIGMAS) -> float:
    """J = Σ ((m_k − t_k)/σ_k)² over the targets' keys; :data:`FAILED_OBJECTIVE` without a measurement."""
    if measured is None:
        return FAILED_OBJECTIVE
    for k, s in sigmas.items():
        if not s > 0:
            raise ValueError(f"calibration objective: sigma of {k!r} must be > 0, got {s!r}")
    missing = set(targets) - set(measured)
    if missing:
        raise ValueError(f"calibration objective: measurement lacks {sorted(missing)}")
    terms = [((measured[k] - t) / sigmas[k]) ** 2 for k, t in targets.items()]
    return FAILED_OBJECTIVE if not all(math.isfinite(v) for v in terms) else float(sum(terms))


def calibration_scene(resolution: str = "xcoarse", t_end: float = 1.5, base: Scene | None = None) -> Scene:
    """The calibration scene: the default scene at ``resolution`` with ``numerics.t_end``.

    Raises ValueError when the base is not the n = 2, R = 4 in, h = 57 cm
    superdisk (calibrating on another scene is not allowed).
    """
    scene = (base or default_scene()).with_(**{"numerics.resolution": resolution, "numerics.t_end": t_end})
    it = scene.intruder
    got = (it.shape, it.n, it.R, it.h)
    if got[0] != CALIBRATION_SCENE[0] or any(abs(a - b) > 1e-12 for a, b in zip(got[1:], CALIBRATION_SCENE[1:])):
        raise ValueError(f"calibrate: only the n = 2, R = 4 in, h = 57 cm superdisk may be calibrated on, "
                         f"got intruder (shape, n, R, h) = {got}")
    return scene


def _check_key(scene: Scene, key: str) -> None:
    sec, _, name = key.partition(".")
    d = scene.to_dict()
    if sec not in d or not isinstance(d[sec], dict) or name not in d[sec]:
        raise ValueError(f"calibrate: --key {key!r} is not a scene key")
    if isinstance(d[sec][name], bool) or not isinstance(d[sec][name], float):
        raise ValueError(f"calibrate: --key {key!r} is not a number (value {d[sec][name]!r})")
    if sec != "model" and key not in CALIBRATABLE:
        raise ValueError(f"calibrate: --key {key!r} is not an uncertain model constant "
                         f"(allowed: model.* and {', '.join(CALIBRATABLE)})")


@dataclass
class Evaluator:
    """J(x) of ``scene`` with ``key = x``: a pipeline run, its continuation, cached under ``out_dir``.

    ``runner(scene, folder, initial_state=None) -> summary`` runs one scene
    (default :func:`kinetic_flow.pipeline.run_scene` with resume) and
    ``state_of(folder)`` returns its final conserved state.
    """

    scene: Scene
    key: str
    out_dir: Path
    check_time: float = 0.25
    max_evals: int = 6
    runner: object = None
    state_of: object = None
    on_evaluation: object = None
    records: list = field(default_factory=list)

    def __post_init__(self):
        _check_key(self.scene, self.key)
        if not self.check_time > 0:
            raise ValueError(f"calibrate: --check-time must be > 0, got {self.check_time!r}")
        if self.max_evals < 1:
            raise ValueError(f"calibrate: --max-evals must be >= 1, got {self.max_evals!r}")
        self.out_dir = Path(self.out_dir)

    def folder(self, x: float) -> Path:
        return self.out_dir / "evals" / f"{self.key}={x!r}"

    def __call__(self, x) -> float:
        x = round(float(x), VALUE_DIGITS)
        for r in self.records:  # the optimiser may ask twice for one rounded value
            if r["value"] == x:
                return r["objective"]
        if len(self.records) >= self.max_evals:
            raise _Budget()
        rec = self._cached(x) or self._evaluate(x)
        self.records.append(rec)
        if self.on_evaluation is not None:
            self.on_evaluation(len(self.records), rec)
        return rec["objective"]

    def _scene(self, x: float) -> Scene:
        return self.scene.with_(**{self.key: x})

    def _cached(self, x: float) -> dict | None:
        path = self.folder(x) / "evaluation.json"
        try:
            rec = json.loads(path.read_text())
        except (OSError, ValueError):
            return None
        if rec.get("format") != _FORMAT:
            return None  # an older record: rebuilt from the (reused) runs
        if rec.get("scene_toml") != dump_scene(self._scene(x)) or rec.get("check_time") != self.check_time:
            log.warning("%s: cached evaluation of another scene or check time; running again", path)
            return None
        rec["cached"] = True
        return rec

    def _evaluate(self, x: float) -> dict:
        runner = self.runner or _run_or_reuse
        state_of = self.state_of or _load_state
        scene = self._scene(x)
        folder = self.folder(x)
        log.info("calibrate: %s = %r, run to t = %g s", self.key, x, scene.numerics.t_end)
        first = runner(scene, folder / "run")
        cont_scene = scene.with_(**{"numerics.t_end": self.check_time})
        second = runner(cont_scene, folder / "continued", initial_state=state_of(folder / "run"))
        m1, m2 = measured_from_summary(first), measured_from_summary(second)
        drift = ({k: m2[k] - m1[k] for k in ("peak", "w", "c")} if m1 and m2 else None)
        s1, s2 = first.get("solver") or {}, second.get("solver") or {}
        rec = {"format": _FORMAT, "key": self.key, "value": x, "objective": objective(m2),
               "objective_err": objective_error(m2), "measured": m2,
               "measured_at_t_end": m1, "drift": drift,
               "analysis_error": second.get("analysis_error") or first.get("analysis_error"),
               "t_end": scene.numerics.t_end, "check_time": self.check_time, "resolution": scene.numerics.resolution,
               # the steady criterion of the first run (the continuation is shorter than its minimum time)
               "converged": s1.get("converged"), "t_stop": s1.get("t"), "steady_residual": s1.get("steady_residual"),
               "continued_steady_residual": s2.get("steady_residual"), "nodes": s2.get("nodes"),
               "wall_time_s": _sum(s1.get("wall_time_s"), s2.get("wall_time_s")),
               "scene_toml": dump_scene(scene), "cached": False}
        write_json_atomic(folder / "evaluation.json", rec)
        return rec


class _Budget(Exception):
    """The evaluation budget is spent (stops the optimiser)."""


def _sum(*vals):
    return float(sum(v for v in vals if v is not None)) if any(v is not None for v in vals) else None


def _run_or_reuse(scene: Scene, folder: Path, initial_state=None) -> dict:
    """The pipeline run of ``scene`` in ``folder``; a finished run of the same scene is reused."""
    from ..pipeline import SUMMARY, run_scene
    from ..sweep.runner import is_finished
    if is_finished(folder, scene):
        return json.loads((Path(folder) / SUMMARY).read_text())
    return run_scene(scene, folder, resume=True, initial_state=initial_state)


def _load_state(folder: Path):
    from ..pipeline import RESULT
    from ..solver.results import load_result
    return load_result(Path(folder) / RESULT).state


def calibrate(evaluator: Evaluator, bounds: tuple[float, float], xatol: float = 0.005) -> dict:
    """Minimise the evaluator's J over ``bounds`` (see the module Notes); return the result record.

    Returns
    -------
    dict
        ``key, value`` (the best evaluated value), ``objective``, ``evaluations``
        (every record in order), ``optimizer`` (scipy's message and counts),
        ``bounds``, ``targets``, ``sigmas``.
    """
    from scipy.optimize import minimize_scalar

    lo, hi = (float(b) for b in bounds)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"calibrate: --bounds must be two finite numbers LO < HI, got {bounds!r}")
    for b in (lo, hi):  # both ends must be valid values of the key (the scene validates them)
        evaluator._scene(b)
    message = "converged"
    try:
        res = minimize_scalar(evaluator, bounds=(lo, hi), method="bounded",
                              options={"maxiter": evaluator.max_evals, "xatol": xatol})
        message = f"{res.message} (success={res.success}, nfev={res.nfev})"
    except _Budget:
        message = f"stopped after the evaluation budget ({evaluator.max_evals})"
    recs = evaluator.records
    if not recs:
        raise ValueError("calibrate: no evaluation was made")
    best = min(recs, key=lambda r: r["objective"])
    return {"key": evaluator.key, "value": best["value"], "objective": best["objective"], "best": best,
            "evaluations": recs, "optimizer": message, "bounds": [lo, hi], "xatol": xatol,
            "max_evals": evaluator.max_evals, "targets": dict(TARGETS), "sigmas": dict(SIGMAS)}


def _scene_line(best: dict) -> str:
    """The record's one-line scene description, with the closure and the steady scheme the runs used.

    The scheme matters: the plate friction's effect on a resting node depends on how the sources
    join the stages (``numerics.source_split``; reports, Version 0.9.6).
    """
    line = "n = 2, R = 4 in, h = 57 cm (the default scene)"
    text = best.get("scene_toml")
    if not text:
        return line
    sc = parse_scene(text, "the best run's scene")
    nm = sc.numerics
    extra = (f"closure {sc.model.closure}" + (f", grains.friction {sc.grains.friction}"
                                              if sc.model.closure == "sphere" else "")
             + f"; numerics split {nm.split}, source_split {nm.source_split}, limiter_cfl {nm.limiter_cfl:g}, "
               f"cfl {nm.cfl:g}")
    return f"{line[:-1]}; {extra})"


def calibration_record(result: dict, previous, date: str):
    """The :class:`~kinetic_flow.calibration.Calibration` to write for ``result`` (version + 1)."""
    from ..calibration import Calibration

    best = result["best"]
    values = dict(previous.values)
    values[result["key"]] = result["value"]
    runs = []
    for r in result["evaluations"]:
        m = r.get("measured") or {}
        d = r.get("drift") or {}
        run = {"value": r["value"], "objective": r["objective"], "objective_err": r.get("objective_err"),
               "peak": m.get("peak"), "w": m.get("w"), "w_err": m.get("w_err"), "c": m.get("c"),
               "c_err": m.get("c_err"), "drift_peak": d.get("peak"), "drift_w": d.get("w"), "drift_c": d.get("c"),
               "converged": r.get("converged"), "t_stop": r.get("t_stop"), "steady_residual": r.get("steady_residual"),
               "wall_time_s": r.get("wall_time_s"), "analysis_error": r.get("analysis_error") or None}
        # TOML has no null: missing numbers (None, NaN) are left out
        runs.append({k: v for k, v in run.items() if v is not None and not (isinstance(v, float) and math.isnan(v))})
    return Calibration(
        version=previous.version + 1, date=date, scene=_scene_line(best),
        values=values,
        objective={"description": "J = sum_k ((m_k - t_k) / sigma_k)^2 over the catenary fit of the front",
                   "targets": {"peak": TARGETS["peak"], "w_abs": TARGETS["w_abs"], "c": TARGETS["c"]},
                   "sigmas": dict(SIGMAS),
                   "sources": "peak 1.2 R read off Fig. 3c (no number in the text); |w| 0.8 from the text "
                              "(mean width); c = x_m(2) = 4/(3 pi) (the text: c tracks the centre of mass)",
                   "value": best["objective"], "failed_run_objective": FAILED_OBJECTIVE},
        method={"name": "scipy.optimize.minimize_scalar, method bounded", "key": result["key"],
                "bounds": result["bounds"], "xatol": result["xatol"], "max_evals": result["max_evals"],
                "value_digits": VALUE_DIGITS, "optimizer": result["optimizer"],
                "resolution": best.get("resolution"), "t_end": best.get("t_end"),
                "check_time": best.get("check_time"), "nodes": best.get("nodes"),
                "command": (f"kinetic-flow calibrate --resolution {best.get('resolution')} --t-end "
                            f"{best.get('t_end')} --check-time {best.get('check_time')} --key {result['key']} "
                            f"--bounds {result['bounds'][0]} {result['bounds'][1]} --max-evals "
                            f"{result['max_evals']} --write")},
        runs=runs)
