"""Measuring for the ``peer_openfoam`` benchmark: stand-off, samples, steady criterion, errors.

Code-independent: both kinetic_flow's and OpenFOAM's runs are reduced here the same way
(definitions in :mod:`peer_openfoam`).
"""
from __future__ import annotations

import math

import numpy as np

#: steady criterion: stand-off change over one flow-through, relative; fore-body density residual
STANDOFF_TOL, RESIDUAL_TOL = 0.005, 0.02


def standoff(y, rho, rho_in, y_top) -> float:
    """Stand-off of the first crossing of (ρ_in + max ρ)/2 coming down the line ``y`` (descending)."""
    level = 0.5 * (rho_in + np.nanmax(rho))
    k = int(np.argmax(rho >= level))
    if k == 0 or not rho[k] >= level:
        return math.nan
    f = (level - rho[k - 1]) / (rho[k] - rho[k - 1])
    return float(y[k - 1] + f * (y[k] - y[k - 1]) - y_top)


def line_points(facts, n=1500):
    y = np.linspace(facts["y_inlet"] - 1e-9, facts["y_top"] + 1e-9, n)
    return np.full(n, facts["x_line"]), y


class Series:
    """Samples of one run: time, wall, CPU, stand-off, fore-body density residual."""

    def __init__(self, facts, weights, fore, dt_sample):
        self.facts, self.w, self.fore, self.ds = facts, weights, fore, dt_sample
        self.rows, self._prev = [], None

    def add(self, t, wall, cpu, rho, line_rho):
        f = self.facts
        d = standoff(line_points(f)[1], line_rho, f["rho_in"], f["y_top"]) / f["R"]
        r = math.nan
        if self._prev is not None:
            w = self.w[self.fore]
            num = (w * np.abs(rho[self.fore] - self._prev[self.fore])).sum()
            r = float(num / (w * self._prev[self.fore]).sum() * f["tau"] / self.ds)
        self._prev = rho.copy()
        self.rows.append((t, wall, cpu, d, r))

    def array(self):
        return np.array(self.rows, float).reshape(-1, 5)


def steady_index(a, tau, standoff_tol=STANDOFF_TOL, residual_tol=RESIDUAL_TOL):
    """First sample meeting the steady criterion (module docstring), or None."""
    t, d, r = a[:, 0], a[:, 3], a[:, 4]
    for k in range(len(t)):
        if t[k] < tau * (1 - 1e-9) or not np.isfinite(d[k]):
            continue
        win = (t >= t[k] - tau * (1 + 1e-9)) & (t <= t[k])
        if np.ptp(d[win]) <= standoff_tol * abs(d[k]) and np.nanmax(r[win]) <= residual_tol:
            return k
    return None


def summarize(a, facts, extra, steps_at_samples=None, cpu_offsets=None):
    """Scalars of one run from its samples ``a``; ``steps_at_samples``: steps taken by each sample;
    ``cpu_offsets``: CPU seconds per sample not to count (OpenFOAM's writes, cumulative)."""
    k = steady_index(a, facts["tau"])
    out = dict(extra, standoff_final_R=float(a[-1, 3]), t_run=float(a[-1, 0]), steady=k is not None)
    off = np.zeros(len(a)) if cpu_offsets is None else np.asarray(cpu_offsets, float)
    if k is not None and steps_at_samples is not None:
        out["steps_to_steady"] = int(steps_at_samples[k])
    # how the time to steady depends on the stand-off tolerance (runs stop at the default one,
    # so stricter tolerances are often not reached: None)
    out["standoff_tol_sensitivity"] = []
    for tol in (0.02, 0.01, STANDOFF_TOL):
        j = steady_index(a, facts["tau"], standoff_tol=tol)
        out["standoff_tol_sensitivity"].append(dict(
            standoff_tol=tol, t_steady=float(a[j, 0]) if j is not None else None,
            cpu_to_steady_s=float(a[j, 2] - off[j]) if j is not None else None,
            standoff_R=float(a[j, 3]) if j is not None else None))
    if k is not None:
        out.update(t_steady=float(a[k, 0]), wall_to_steady_s=float(a[k, 1] - off[k]), cpu_to_steady_s=float(a[k, 2] - off[k]),
                   standoff_R=float(a[k, 3]), flow_throughs_to_steady=float(a[k, 0] / facts["tau"]))
    else:
        out.update(t_steady=math.nan, wall_to_steady_s=math.nan, cpu_to_steady_s=math.nan,
                   standoff_R=float(a[-1, 3]), flow_throughs_to_steady=math.nan)
    out["series"] = dict(t=a[:, 0].tolist(), wall=(a[:, 1] - off).tolist(), cpu=(a[:, 2] - off).tolist(),
                         standoff_R=a[:, 3].tolist(),
                         residual=a[:, 4].tolist())
    return out


# -- kinetic_flow ------------------------------------------------------------
def richardson(h, d):
    """Limit and observed order from the three finest levels (sizes ``h`` descending), or None.

    Solves (d1 - d2)/(d2 - d3) = (h1^p - h2^p)/(h2^p - h3^p) for p in [0.3, 4]; None when the
    differences do not shrink monotonically (no asymptotic range).
    """
    from scipy.optimize import brentq
    h, d = np.asarray(h[-3:], float), np.asarray(d[-3:], float)
    if len(h) < 3 or not np.all(np.isfinite(d)):
        return None
    q = (d[0] - d[1]) / (d[1] - d[2]) if d[1] != d[2] else math.inf

    def f(p):
        return (h[0] ** p - h[1] ** p) / (h[1] ** p - h[2] ** p) - q
    if not np.isfinite(q) or q <= 0 or f(0.3) * f(4.0) > 0:
        return None
    p = brentq(f, 0.3, 4.0)
    c = (d[1] - d[2]) / (h[1] ** p - h[2] ** p)
    return dict(limit_R=float(d[2] - c * h[2] ** p), order=float(p))


def equal_error(rows, ref):
    """Errors of the stand-off against ``ref`` and, per OpenFOAM run, the cheapest kinetic_flow
    run whose error is not larger (and the reverse)."""
    for r in rows:
        r["standoff_error"] = abs(r["standoff_R"] - ref) / abs(ref) if np.isfinite(r["standoff_R"]) else math.nan
    kf = [r for r in rows if r["code"] == "kinetic_flow" and r["start"] == "shadow" and r["steady"]]
    of = [r for r in rows if r["code"] == "openfoam" and r["steady"]]
    pairs = []
    for a, b in ((of, kf), (kf, of)):
        for r in a:
            ok = [s for s in b if s["standoff_error"] <= r["standoff_error"] * (1 + 1e-9)]
            if not ok:
                continue
            best = min(ok, key=lambda s: s["cpu_to_steady_s"])
            pairs.append(dict(code=r["code"], resolution=r["resolution"], error=r["standoff_error"],
                              wall_to_steady_s=r["wall_to_steady_s"], cpu_to_steady_s=r["cpu_to_steady_s"],
                              peer=best["code"], peer_resolution=best["resolution"], peer_error=best["standoff_error"],
                              peer_wall_to_steady_s=best["wall_to_steady_s"],
                              peer_cpu_to_steady_s=best["cpu_to_steady_s"]))
    return pairs


def equal_error_interpolated(rows):
    """Per OpenFOAM run, kinetic_flow's CPU time to steady at exactly that run's stand-off error:
    log–log interpolation between the two kinetic_flow runs (consecutive in mesh size) whose errors
    bracket it; None where no pair brackets it (no extrapolation).

    Notes
    -----
    With (e_c, t_c) and (e_f, t_f) the coarser and finer bracketing runs and e the OpenFOAM error,

    .. math:: \\ln t = \\ln t_c + \\frac{\\ln e - \\ln e_c}{\\ln e_f - \\ln e_c}\\,(\\ln t_f - \\ln t_c),

    the straight line of a work–precision diagram between two measured points.  The reference run
    (error 0) takes no part.
    """
    kf = sorted((r for r in rows if r["code"] == "kinetic_flow" and r["start"] == "shadow" and r["steady"]
                 and r["standoff_error"] > 0 and math.isfinite(r["cpu_to_steady_s"])), key=lambda r: r["dofs"])
    out = []
    for r in (r for r in rows if r["code"] == "openfoam" and r["steady"]):
        e = r["standoff_error"]
        row = dict(resolution=r["resolution"], error=e, cpu_to_steady_s=r["cpu_to_steady_s"],
                   kinetic_flow_between=None, kinetic_flow_cpu_s=None, ratio_kinetic_flow_over_openfoam=None)
        for c, f in zip(kf, kf[1:]):
            if c["standoff_error"] >= e >= f["standoff_error"] and c["standoff_error"] > f["standoff_error"]:
                s = math.log(e / c["standoff_error"]) / math.log(f["standoff_error"] / c["standoff_error"])
                t = math.exp(math.log(c["cpu_to_steady_s"]) + s * math.log(f["cpu_to_steady_s"] / c["cpu_to_steady_s"]))
                row.update(kinetic_flow_between=[c["resolution"], f["resolution"]], kinetic_flow_cpu_s=t,
                           ratio_kinetic_flow_over_openfoam=t / r["cpu_to_steady_s"])
                break
        out.append(row)
    return out


def finite(obj):
    """NaN/inf → None for strict JSON."""
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def barycentric(dela, pts):
    """Vertices (M, 3) and barycentric weights (M, 3) of ``pts`` in a Delaunay triangulation
    (NaN weights outside it), so that the linear interpolant is ``(values[verts] * bary).sum(1)``."""
    simplex = dela.find_simplex(pts)
    T = dela.transform[simplex]
    b = np.einsum("mij,mj->mi", T[:, :2], pts - T[:, 2])
    bary = np.column_stack([b, 1.0 - b.sum(1)])
    bary[simplex < 0] = np.nan
    return dela.simplices[simplex], bary
