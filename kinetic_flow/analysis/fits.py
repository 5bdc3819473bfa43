"""Fits of a shock front: the catenary law and the alternatives that test it.

All lengths are in units of R.  Every model has three parameters and is
fitted by least squares on *vertical* residuals ``y_i - y(x_i)``, so their
RMSE and AIC are directly comparable:

* ``catenary``: ``y = w cosh((x - c)/w) + p`` (the paper's Eq. (7); an
  inverted catenary has ``w < 0`` and its peak is ``y(c) = w + p``);
* ``parabola``: ``y = a (x - h)^2 + k``;
* ``arc``: ``y = yc + s sqrt(r^2 - (x - xc)^2)`` with ``s = +1`` for an arch
  (concave down) and ``-1`` for a valley, fixed from the data's curvature.

Parameter standard errors are ``sqrt(diag(pcov))`` from
:func:`scipy.optimize.curve_fit`, scaled by the residual variance.

References
----------
.. [1] M. Y. Karim and E. I. Corwin, "Universality in quasi-2D granular shock
   fronts above an intruder", Eqs. (5)-(7) and Fig. 3b (master curve).
.. [2] H. Akaike, "A new look at the statistical model identification",
   IEEE Trans. Autom. Control 19, 716 (1974).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from scipy.optimize import curve_fit

__all__ = ["FitResult", "MODELS", "catenary", "fit_catenary", "fit_parabola", "fit_arc",
           "fit_front_models", "best_model", "collapse", "collapse_spread"]

logger = logging.getLogger(__name__)


def catenary(x, w, c, p):
    """The catenary law of the shock front (units of R).

    Notes
    -----
    .. math:: y = w\\cosh\\left(\\frac{x-c}{w}\\right) + p,

    the solution of :math:`y'' = (1/w)\\,ds/dx`; inverted (an arch) for
    :math:`w < 0`, with its extremum :math:`y(c) = w + p`.

    References
    ----------
    .. [1] Karim & Corwin, Eqs. (6)-(7).
    """
    z = np.clip((np.asarray(x, dtype=float) - c) / w, -700.0, 700.0)
    return w * np.cosh(z) + p


def _catenary_slope(x, w, c, p):
    return np.sinh(np.clip((np.asarray(x, dtype=float) - c) / w, -700.0, 700.0))


def _parabola(x, a, h, k):
    return a * (np.asarray(x, dtype=float) - h) ** 2 + k


def _parabola_slope(x, a, h, k):
    return 2 * a * (np.asarray(x, dtype=float) - h)


def _arc(sign):
    def f(x, xc, yc, r):
        return yc + sign * np.sqrt(np.maximum(r * r - (np.asarray(x, dtype=float) - xc) ** 2, 0.0))
    return f


def _arc_slope(sign):
    def f(x, xc, yc, r):
        dx = np.asarray(x, dtype=float) - xc
        with np.errstate(divide="ignore", invalid="ignore"):
            return -sign * dx / np.sqrt(np.maximum(r * r - dx * dx, 0.0))
    return f


#: model name -> parameter names
MODELS = {"catenary": ("w", "c", "p"), "parabola": ("a", "h", "k"), "arc": ("xc", "yc", "r")}


@dataclass(frozen=True)
class FitResult:
    """A least-squares fit of a front.

    Attributes
    ----------
    model : str
        ``"catenary"``, ``"parabola"`` or ``"arc"``.
    params, errors : dict
        Best-fit values and their standard errors.
    rmse : float
        Root-mean-square vertical residual (units of R).
    r2 : float
        Coefficient of determination.
    aic : float
        Akaike information criterion ``n ln(RSS/n) + 2k`` (k = 3).
    n : int
        Number of points fitted.
    sign : int
        For the arc, +1 (arch) or -1 (valley); 0 otherwise.
    """

    model: str
    params: dict
    errors: dict
    rmse: float
    r2: float
    aic: float
    n: int
    sign: int = 0
    covariance: tuple = ()   # rows of curve_fit's pcov in the order of MODELS[model]; () if unknown

    def combination_error(self, weights: dict) -> float:
        r"""Standard error of Σ_k a_k θ_k for ``weights`` {name: a_k}, from the fit's covariance.

        Notes
        -----
        .. math:: \sigma^2 = \mathbf a^T \mathrm{Cov}(\theta)\,\mathbf a .

        For the catenary's peak ``w + p`` the covariance matters: w and p are strongly
        anti-correlated (a wider catenary sits higher), so ``w_err + p_err`` overstates it.
        NaN when the covariance is not known (a fit rebuilt by :meth:`from_dict`).
        """
        names = MODELS[self.model]
        unknown = set(weights) - set(names)
        if unknown:
            raise ValueError(f"{self.model} fit: no parameter {sorted(unknown)[0]!r} (has {', '.join(names)})")
        if not self.covariance:
            return float("nan")
        a = np.array([float(weights.get(k, 0.0)) for k in names])
        var = float(a @ np.asarray(self.covariance, float) @ a)
        return float(np.sqrt(var)) if var >= 0 else float("nan")

    def _funcs(self):
        if self.model == "catenary":
            return catenary, _catenary_slope
        if self.model == "parabola":
            return _parabola, _parabola_slope
        return _arc(self.sign), _arc_slope(self.sign)

    def __call__(self, x):
        """The fitted curve ``y(x)``."""
        return self._funcs()[0](x, *self.params.values())

    def slope(self, x):
        """``dy/dx`` of the fitted curve."""
        return self._funcs()[1](x, *self.params.values())

    def to_dict(self) -> dict:
        """Parameters, ``<name>_err`` errors, ``rmse, r2, aic, n`` (and ``sign`` for the arc)."""
        d = {k: float(v) for k, v in self.params.items()}
        d.update({f"{k}_err": float(v) for k, v in self.errors.items()})
        d.update(rmse=float(self.rmse), r2=float(self.r2), aic=float(self.aic), n=int(self.n))
        if self.model == "arc":
            d["sign"] = int(self.sign)
        return d

    @classmethod
    def from_dict(cls, model: str, d: dict) -> "FitResult":
        """Rebuild a fit from :meth:`to_dict` output (e.g. a summary.json entry); None reads as NaN."""
        if model not in MODELS:
            raise ValueError(f"unknown model {model!r}; expected one of {sorted(MODELS)}")

        def num(v):
            return float("nan") if v is None else float(v)

        try:
            params = {k: num(d[k]) for k in MODELS[model]}
        except KeyError as exc:
            raise ValueError(f"{model} fit: parameter {exc.args[0]!r} missing") from None
        return cls(model, params, {k: num(d.get(f"{k}_err")) for k in MODELS[model]},
                   rmse=num(d.get("rmse")), r2=num(d.get("r2")), aic=num(d.get("aic")),
                   n=int(d.get("n") or 0), sign=int(d.get("sign", 0)))


def _clean(x, y):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"fit: x and y must be 1-D of equal length, got {x.shape} and {y.shape}")
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 4:
        raise ValueError(f"fit: need at least 4 finite front points, got {int(ok.sum())}")
    return x[ok], y[ok]


def _fit(model, func, x, y, p0, bounds=(-np.inf, np.inf), sign=0) -> FitResult:
    try:
        popt, pcov = curve_fit(func, x, y, p0=p0, bounds=bounds, maxfev=20000)
    except (RuntimeError, ValueError) as exc:
        raise ValueError(f"{model} fit did not converge: {exc}") from exc
    res = y - func(x, *popt)
    rss = float(res @ res)
    n = x.size
    sst = float(((y - y.mean()) ** 2).sum())
    err = np.sqrt(np.clip(np.diag(pcov), 0, np.inf))
    names = MODELS[model]
    return FitResult(
        model=model,
        params=dict(zip(names, map(float, popt))),
        errors=dict(zip(names, map(float, err))),
        rmse=float(np.sqrt(rss / n)),
        r2=float(1 - rss / sst) if sst > 0 else float("nan"),
        aic=float(n * np.log(max(rss, 1e-300) / n) + 2 * len(names)),
        n=n,
        sign=sign,
        covariance=tuple(map(tuple, np.asarray(pcov, float).tolist())),
    )


def _quadratic_guess(x, y):
    a, b, c0 = np.polyfit(x, y, 2)
    if abs(a) < 1e-9:
        a = -1e-9 if a <= 0 else 1e-9
    h = -b / (2 * a)
    return a, h, c0 - b * b / (4 * a)


def fit_parabola(x, y) -> FitResult:
    """Least-squares parabola through a front (the first alternative to Eq. (7)).

    Notes
    -----
    .. math:: y = a (x - h)^2 + k

    It equals the catenary's expansion to second order about its vertex
    (:math:`a = 1/(2w)`), so it only loses where the quartic term
    :math:`(x-c)^4/(24 w^3)` is resolved by the data.

    References
    ----------
    .. [1] Karim & Corwin, Eq. (7) (the law being tested).
    """
    x, y = _clean(x, y)
    return _fit("parabola", _parabola, x, y, p0=_quadratic_guess(x, y))


def fit_catenary(x, y) -> FitResult:
    """Least-squares catenary ``y = w cosh((x - c)/w) + p`` through a front.

    Notes
    -----
    The starting point comes from the quadratic expansion about the vertex,
    :math:`y \\approx (w + p) + (x - c)^2/(2w)`: :math:`w_0 = 1/(2a)`, with
    :math:`a` the curvature of a least-squares parabola.

    References
    ----------
    .. [1] Karim & Corwin, Eq. (7).
    """
    x, y = _clean(x, y)
    a, h, k = _quadratic_guess(x, y)
    w0 = float(np.clip(1 / (2 * a), -1e3, 1e3))
    span = x.max() - x.min()
    h = float(np.clip(h, x.min() - 2 * span, x.max() + 2 * span))
    return _fit("catenary", catenary, x, y, p0=(w0, h, k - w0))


def fit_arc(x, y) -> FitResult:
    """Least-squares circular arc through a front (vertical residuals).

    Notes
    -----
    Started from the algebraic (Kasa) circle fit of
    :math:`x^2 + y^2 + Dx + Ey + F = 0`; the branch (arch or valley) follows
    the sign of the fitted parabola's curvature.  Model:

    .. math:: y = y_c + s\\sqrt{r^2 - (x - x_c)^2}, \\qquad s = \\pm 1.

    References
    ----------
    .. [1] I. Kasa, "A circle fitting procedure and its error analysis",
       IEEE Trans. Instrum. Meas. 25, 8 (1976).
    .. [2] Karim & Corwin, Eq. (7) (the law being tested).
    """
    x, y = _clean(x, y)
    a = _quadratic_guess(x, y)[0]
    sign = 1 if a < 0 else -1
    A = np.column_stack([x, y, np.ones_like(x)])
    D, E, F = np.linalg.lstsq(A, -(x * x + y * y), rcond=None)[0]
    xc, yc = -D / 2, -E / 2
    r = np.sqrt(max(xc * xc + yc * yc - F, 0.0))
    half = 0.5 * (x.max() - x.min())
    r = max(r, np.max(np.abs(x - xc)) * 1.001, half)
    yc = float(np.median(y - sign * np.sqrt(np.maximum(r * r - (x - xc) ** 2, 0.0))))
    return _fit("arc", _arc(sign), x, y, p0=(xc, yc, r), bounds=([-np.inf, -np.inf, 1e-6], np.inf), sign=sign)


def fit_front_models(x, y) -> dict[str, FitResult]:
    """Fit the catenary, the parabola and the arc to the same front points.

    Notes
    -----
    All three have :math:`k = 3` parameters and vertical residuals, so
    :math:`\\mathrm{AIC} = n\\ln(\\mathrm{RSS}/n) + 2k` ranks them exactly as
    the RMSE does; a difference of more than about 6 is decisive [2]_.

    References
    ----------
    .. [1] Karim & Corwin, Eq. (7) and Fig. 3a.
    .. [2] K. P. Burnham and D. R. Anderson, *Model Selection and Multimodel
       Inference*, 2nd ed. (Springer, 2002), Sec. 2.6.

    A failing alternative (parabola or arc) is logged and reported with NaN
    parameters and infinite RMSE/AIC, so it never wins :func:`best_model`;
    a failing catenary fit raises.
    """
    out = {"catenary": fit_catenary(x, y)}
    for name, fit in (("parabola", fit_parabola), ("arc", fit_arc)):
        try:
            out[name] = fit(x, y)
        except ValueError as exc:
            logger.warning("%s fit failed: %s", name, exc)
            nan = {k: float("nan") for k in MODELS[name]}
            out[name] = FitResult(name, nan, dict(nan), rmse=float("inf"), r2=float("nan"), aic=float("inf"),
                                  n=out["catenary"].n, sign=1)
    return out


def best_model(fits: dict[str, FitResult], by: str = "aic") -> str:
    """Name of the best fit by ``"rmse"`` or ``"aic"`` (lower is better)."""
    if by not in ("rmse", "aic"):
        raise ValueError(f"best_model: by must be 'rmse' or 'aic', got {by!r}")
    return min(fits, key=lambda k: getattr(fits[k], by))


def collapse(x, y, fit: FitResult) -> tuple[np.ndarray, np.ndarray]:
    """Master-curve coordinates ``((x - c)/w, (y - p)/w)`` of a front.

    Notes
    -----
    A front that obeys Eq. (7) collapses onto :math:`Y = \\cosh X` whatever
    its :math:`w, c, p`.

    References
    ----------
    .. [1] Karim & Corwin, Eq. (7) and Fig. 3b.
    """
    if fit.model != "catenary":
        raise ValueError(f"collapse: needs a catenary fit, got {fit.model!r}")
    w, c, p = fit.params["w"], fit.params["c"], fit.params["p"]
    return (np.asarray(x, float) - c) / w, (np.asarray(y, float) - p) / w


def collapse_spread(fronts, n_common: int = 50) -> dict:
    """Scalar measures of how well many fronts collapse onto one master curve.

    Parameters
    ----------
    fronts : iterable of (x, y, FitResult)
        Front points and their catenary fits.
    n_common : int
        Number of abscissae in the common range used for ``rms_between``.

    Returns
    -------
    dict
        ``rms_to_master``: RMS of :math:`Y - \\cosh X` over all points;
        ``rms_between``: RMS over a common :math:`X` range of the standard
        deviation across fronts of their (interpolated) :math:`Y`, i.e. the
        spread of the collapsed fronts about each other, independent of the
        cosh form (NaN when fewer than two fronts overlap);
        ``n_fronts``.

    Notes
    -----
    .. math:: \\mathrm{rms}_{master} = \\Big[\\tfrac{1}{N}\\sum_i (Y_i - \\cosh X_i)^2\\Big]^{1/2},
              \\qquad \\mathrm{rms}_{between} = \\Big[\\langle \\mathrm{Var}_k\\, Y_k(X)
              \\rangle_X\\Big]^{1/2}

    with :math:`(X, Y) = ((x-c)/w, (y-p)/w)` and :math:`k` over fronts.

    References
    ----------
    .. [1] Karim & Corwin, Fig. 3b.
    """
    curves = []
    for x, y, fit in fronts:
        ok = np.isfinite(x) & np.isfinite(y)
        X, Y = collapse(np.asarray(x)[ok], np.asarray(y)[ok], fit)
        order = np.argsort(X)
        curves.append((X[order], Y[order]))
    if not curves:
        raise ValueError("collapse_spread: no fronts given")
    allX = np.concatenate([c[0] for c in curves])
    allY = np.concatenate([c[1] for c in curves])
    out = {"n_fronts": len(curves),
           "rms_to_master": float(np.sqrt(np.mean((allY - np.cosh(allX)) ** 2)))}
    lo = max(c[0][0] for c in curves)
    hi = min(c[0][-1] for c in curves)
    if len(curves) >= 2 and hi > lo:
        Xc = np.linspace(lo, hi, n_common)
        Ys = np.vstack([np.interp(Xc, X, Y) for X, Y in curves])
        out["rms_between"] = float(np.sqrt(np.mean(Ys.std(axis=0) ** 2)))
    else:
        out["rms_between"] = float("nan")
    return out
