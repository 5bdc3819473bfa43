"""The whole measurement: fields -> indicators -> fronts -> fits -> lift.

:func:`run_analysis` takes a :class:`~kinetic_flow.analysis.grid.VelocitySeries`
(PIV) or :class:`~kinetic_flow.analysis.grid.MeanFields` (PIV averages or a
continuum solution), the intruder geometry and the scales, and returns an
:class:`Analysis` holding every intermediate result; :func:`analyze` returns
just its JSON-ready summary.  Nothing here depends on the solver.

Summary keys
------------
``catenary`` {w, c, p, w_err, c_err, p_err, rmse, r2, aic, n, peak, peak_err}
(units of R; ``peak = w + p``, ``peak_err`` its standard error with the w–p covariance), ``alternatives`` {parabola, arc},
``model_selection``, ``front`` (the combined front's points),
``front_agreement``, ``linear_relations`` (scaled indicators),
``lift`` {F_S, F_C, F_flow, F_model, phi_d, phi_d_source} (N, positive
towards +x, the curved side), ``exit`` {l_left, l_right (units of R),
vx_left, vx_right (m/s)}, ``intruder`` {n, R, area, x_m}, ``scales``,
``input`` and ``conventions``.  NaN is written as null.

References
----------
.. [1] M. Y. Karim and E. I. Corwin, "Universality in quasi-2D granular shock
   fronts above an intruder", Eqs. (2)-(7), Figs. 2-4 and Supplement
   Eqs. (S1)-(S3).
"""
from __future__ import annotations

import json
import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io import write_text_atomic
from .fits import FitResult, best_model, collapse_spread, fit_front_models
from .front import Front, combine_fronts, front_agreement, locate_front
from .grid import MeanFields, VelocitySeries, to_intruder_frame
from .indicators import INDICATORS, Indicators, compute_indicators, time_average
from .intruder import intruder_info
from .lift import G_GRAV, PHI, RHO_G, W_CELL, lift_model
from .mesh_fields import mesh_to_grid, read_mesh_npz
from .readers import infer_format, read_piv
from .relations import band_mask, linear_relations

__all__ = ["Analysis", "run_analysis", "analyze", "load_input", "write_summary", "to_jsonable", "collapse_runs"]

logger = logging.getLogger(__name__)

CONVENTIONS = {
    "lengths": "units of R; origin at the intruder's corner, x towards the curved side, y up",
    "forces": "N on the intruder, positive towards +x (the curved side)",
    "temperature": "T = <v.v> - <v>.<v> (PIV); T = 2 theta for continuum fields",
    "scaled": "T/v0^2, (d/v0)|div v|, (d/v0) shear rate",
}


@dataclass(frozen=True)
class Analysis:
    """Every intermediate result of :func:`run_analysis` (for plots and checks)."""

    fields: MeanFields
    indicators: Indicators
    scaled: Indicators
    fronts: dict
    band: np.ndarray
    relations: dict
    fits: dict
    lift: dict
    shape: object
    summary: dict

    @property
    def front(self) -> Front:
        """The combined front (the one that is fitted)."""
        return self.fronts["combined"]

    @property
    def catenary(self) -> FitResult:
        return self.fits["catenary"]


def run_analysis(data, shape, R: float, v0: float, *, d: float = 3e-3, band: float = 0.1,
                 x_range=(0.0, 1.0), y_max: float | None = None, gap: float = 0.0, rel_threshold: float = 0.05,
                 contrast: float = 5.0, w_cell: float = W_CELL, phi: float = PHI, rho_g: float = RHO_G,
                 g_grav: float = G_GRAV, phi_d: float | None = None, incident_offset: float = 0.1,
                 min_valid: int = 2) -> Analysis:
    """Run the full analysis on a series or on mean fields.

    Parameters
    ----------
    data : VelocitySeries or MeanFields
        In intruder coordinates (units of R, y up; velocities m/s).
    shape : Superdisk or PolygonShape
        Intruder geometry from :mod:`kinetic_flow.geometry`.
    R : float
        Intruder size, m.
    v0 : float
        Free-fall speed at the intruder's centre of mass, m/s (scaling).
    d : float
        Bead diameter, m (scaling).
    band : float
        Half-width of the shock band for the linear relations, units of R.
    x_range, y_max, gap, rel_threshold, contrast
        Front search, see :func:`~kinetic_flow.analysis.front.locate_front`.
    w_cell, phi, rho_g, g_grav, phi_d, incident_offset
        Lift model, see :func:`~kinetic_flow.analysis.lift.lift_model`.
    min_valid : int
        Minimum valid frames per point for the time averages.

    Returns
    -------
    Analysis

    Notes
    -----
    Steps: time average (Eq. (2)) -> gradients and indicators (Eqs. (3)-(4))
    -> scaled indicators -> three fronts and their median -> catenary,
    parabola and arc fits (Eq. (7)) -> band relations -> lift
    :math:`F_L = F_S + F_C + F_{flow}` (Eqs. (S1)-(S3)).

    References
    ----------
    .. [1] Karim & Corwin, Eqs. (2)-(7), Figs. 2-4, Supplement Eqs. (S1)-(S3).
    """
    if not (R > 0 and v0 > 0 and d > 0):
        raise ValueError(f"R, v0 and d must be positive, got R={R!r}, v0={v0!r}, d={d!r}")
    fields = time_average(data, min_valid=min_valid) if isinstance(data, VelocitySeries) else data
    if not isinstance(fields, MeanFields):
        raise ValueError(f"run_analysis: expected VelocitySeries or MeanFields, got {type(data).__name__}")
    ind = compute_indicators(fields, R)
    scaled = ind.to_scaled(v0, d)
    kw = dict(x_range=x_range, y_max=y_max, gap=gap, rel_threshold=rel_threshold, contrast=contrast)
    fronts = {name: locate_front(fields.grid, scaled[name], shape, name=name, **kw) for name in INDICATORS}
    fronts["combined"] = combine_fronts([fronts[n] for n in INDICATORS])
    fx, fy = fronts["combined"].points()
    if fx.size < 4:
        raise ValueError(f"{fields.source or 'data'}: no shock front found above the intruder "
                         f"({fx.size} columns with a front)")
    fits = fit_front_models(fx, fy)
    mask = band_mask(fields.grid, fronts["combined"], band)
    relations = linear_relations(scaled, mask)
    lift = lift_model(shape, fits["catenary"], fields, R, w_cell=w_cell, phi=phi, rho_g=rho_g, g_grav=g_grav,
                      phi_d=phi_d, incident_offset=incident_offset)
    summary = _summary(fields, fronts, fits, relations, lift, shape, R, v0, d, w_cell)
    return Analysis(fields, ind, scaled, fronts, mask, relations, fits, lift, shape, summary)


def _summary(fields, fronts, fits, relations, lift, shape, R, v0, d, w_cell) -> dict:
    cat = fits["catenary"].to_dict()
    cat["peak"] = cat["w"] + cat["p"]
    cat["peak_err"] = fits["catenary"].combination_error({"w": 1.0, "p": 1.0})
    aics = {k: f.aic for k, f in fits.items()}
    lo = min(aics.values())
    fx, fy = fronts["combined"].x, fronts["combined"].y
    g = fields.grid
    return to_jsonable({
        "catenary": cat,
        "alternatives": {k: fits[k].to_dict() for k in ("parabola", "arc")},
        "model_selection": {"best_by_rmse": best_model(fits, "rmse"), "best_by_aic": best_model(fits, "aic"),
                            "delta_aic": {k: a - lo for k, a in aics.items()}},
        "front": {"x": fx, "y": fy},
        "front_agreement": front_agreement([fronts[n] for n in INDICATORS]),
        "linear_relations": {k: {kk: vv for kk, vv in r.items() if kk != "points"} for k, r in relations.items()},
        "lift": {k: lift[k] for k in ("F_S", "F_C", "F_flow", "F_model", "phi_d", "phi_d_source")}
        | {"w_cell": w_cell},
        "exit": {k: lift[k] for k in ("l_left", "l_right", "vx_left", "vx_right")},
        "intruder": intruder_info(shape, R),
        "scales": {"R": R, "v0": v0, "d": d},
        "input": {"source": fields.source, "nx": g.x.size, "ny": g.y.size,
                  "x_extent": [g.x[0], g.x[-1]], "y_extent": [g.y[0], g.y[-1]]},
        "conventions": CONVENTIONS,
    })


def analyze(data, shape, R: float, v0: float, **kwargs) -> dict:
    """JSON-ready summary of :func:`run_analysis` (same arguments)."""
    return run_analysis(data, shape, R, v0, **kwargs).summary


def to_jsonable(obj):
    """Convert numpy values and arrays to JSON types; NaN and inf become None."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [to_jsonable(v) for v in (obj.tolist() if isinstance(obj, np.ndarray) else obj)]
    if isinstance(obj, (np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    return obj


def write_summary(summary: dict, out_dir) -> Path:
    """Write ``out_dir/summary.json`` atomically (temporary file in ``out_dir``, then ``os.replace``).

    Uses :func:`kinetic_flow.io.write_text_atomic`; NaN and inf are written as
    null, so the file is strict JSON.
    """
    text = json.dumps(to_jsonable(summary), indent=2, allow_nan=False) + "\n"
    return write_text_atomic(Path(out_dir) / "summary.json", text)


def load_input(path, fmt: str | None, R: float, *, origin=(0.0, 0.0), y_down: bool = False,
               spacing: float = 0.02, **reader_kwargs):
    """Read a PIV file set or mesh fields into intruder coordinates.

    Returns a :class:`VelocitySeries` for PIV formats, :class:`MeanFields`
    for ``"mesh-npz"`` (see :func:`~kinetic_flow.analysis.mesh_fields.read_mesh_npz`;
    ``y_down`` is not allowed there: solver coordinates point up).
    """
    fmt = fmt or infer_format(path)
    if fmt == "mesh-npz":
        if y_down:
            raise ValueError(f"{path}: y_down does not apply to solver fields (their y axis points up)")
        m = read_mesh_npz(path)
        return mesh_to_grid(m["points"], m["triangles"], m["velocity"], m["theta"], R, origin=origin,
                            spacing=spacing, nu=m.get("nu"), source=str(path))
    return to_intruder_frame(read_piv(path, fmt, **reader_kwargs), R, origin=origin, y_down=y_down)


def collapse_runs(summaries) -> dict:
    """Master-curve spread of the fronts of many runs.

    Parameters
    ----------
    summaries : iterable of dict or path-like
        Summary dicts (from :func:`analyze`) or ``summary.json`` files; each
        contributes its combined ``front`` and its ``catenary`` fit.

    Returns
    -------
    dict
        :func:`~kinetic_flow.analysis.fits.collapse_spread` of all fronts.

    References
    ----------
    .. [1] Karim & Corwin, Fig. 3b.
    """
    items = []
    for s in summaries:
        where = str(s) if isinstance(s, (str, os.PathLike)) else "summary"
        if isinstance(s, (str, os.PathLike)):
            try:
                s = json.loads(Path(s).read_text())
            except (OSError, json.JSONDecodeError) as exc:
                raise ValueError(f"{where}: not a readable summary.json ({exc})") from exc
        try:
            x = np.array(s["front"]["x"], dtype=float)
            y = np.array(s["front"]["y"], dtype=float)        # null (no front) reads as NaN
            fit = FitResult.from_dict("catenary", s["catenary"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{where}: summary lacks a front or catenary fit ({exc})") from exc
        items.append((x, y, fit))
    return collapse_spread(items)
