"""Catenary law: recovery, model comparison (parabola, arc), master-curve collapse."""
import numpy as np
import pytest

from kinetic_flow.analysis.fits import (best_model, catenary, collapse, collapse_spread, fit_arc, fit_catenary,
                                        fit_front_models)

W, C, P = -0.8, 0.45, 2.2          # the paper's inverted catenary: w ~ -0.8
X = np.linspace(-0.25, 1.25, 301)  # a front sampled across 1.5 R, 200 columns per R
NOISE = 0.005                      # 0.5 % of R


def noisy(y, seed):
    return y + np.random.default_rng(seed).normal(0.0, NOISE, y.shape)


def test_inverted_catenary_parameters_recovered_within_one_percent():
    fit = fit_catenary(X, noisy(catenary(X, W, C, P), seed=2))
    # Monte Carlo over 300 seeds (during development): relative std of w, c, p = 0.23 %, 0.11 %, 0.07 %,
    # worst case 0.7 %; so 1 % is > 4 sigma for each parameter
    for name, true in zip("wcp", (W, C, P)):
        assert fit.params[name] == pytest.approx(true, rel=0.01), name
        # and the reported standard errors describe the actual error
        assert abs(fit.params[name] - true) < 4 * fit.errors[name], name
    assert fit.params["w"] < 0
    assert fit(C) == pytest.approx(W + P, abs=3 * NOISE / np.sqrt(30))    # peak y(c) = w + p
    assert fit.rmse == pytest.approx(NOISE, rel=0.15)                      # 301 residuals: ~4 % scatter
    assert 0.99 < fit.r2 <= 1


def test_parabola_shaped_front_is_better_fit_by_the_parabola():
    y = noisy(1.4 - 0.625 * (X - 0.45) ** 2, seed=4)                # curvature of the paper's fronts
    fits = fit_front_models(X, y)
    assert best_model(fits, "rmse") == "parabola"
    assert best_model(fits, "aic") == "parabola"
    # over 300 seeds the catenary's AIC was always >= 12.8 worse: decisive, not a coin toss
    assert fits["catenary"].aic - fits["parabola"].aic > 6


def test_catenary_front_is_better_fit_by_the_catenary():
    fits = fit_front_models(X, noisy(catenary(X, W, C, P), seed=6))
    assert best_model(fits, "rmse") == "catenary" and best_model(fits, "aic") == "catenary"
    assert fits["parabola"].aic - fits["catenary"].aic > 6           # >= 16.8 over 300 seeds


def test_arc_shaped_front_is_better_fit_by_the_arc():
    xc, yc, r = 0.5, 0.3, 0.9
    y = noisy(yc + np.sqrt(r**2 - (X - xc) ** 2), seed=8)
    fits = fit_front_models(X, y)
    assert best_model(fits, "aic") == "arc"
    arc = fits["arc"]
    assert arc.sign == 1
    assert arc.params["r"] == pytest.approx(r, rel=0.02)
    assert fit_arc(X, -y).sign == -1                                  # a valley picks the other branch


def test_a_failing_alternative_does_not_stop_the_catenary(monkeypatch):
    import kinetic_flow.analysis.fits as fits_mod

    def broken(x, y):
        raise ValueError("arc fit did not converge: test")

    monkeypatch.setattr(fits_mod, "fit_arc", broken)
    fits = fits_mod.fit_front_models(X, noisy(catenary(X, W, C, P), seed=1))
    assert np.isnan(fits["arc"].params["r"]) and fits["arc"].aic == np.inf
    assert best_model(fits, "aic") == "catenary" and best_model(fits, "rmse") == "catenary"


def test_fit_needs_enough_points():
    with pytest.raises(ValueError, match="at least 4"):
        fit_catenary([0.0, 0.5, 1.0, np.nan], [1.0, 1.2, 1.0, 1.0])
    with pytest.raises(ValueError, match="equal length"):
        fit_catenary([0.0, 1.0], [1.0])


def test_master_curve_collapse_and_its_spread():
    params = [(-0.8, 0.30, 2.00), (-0.75, 0.45, 2.10), (-0.85, 0.50, 2.30), (-0.8, 0.60, 1.95)]
    fronts = []
    for i, (w, c, p) in enumerate(params):
        y = noisy(catenary(X, w, c, p), seed=20 + i)
        fronts.append((X, y, fit_catenary(X, y)))
    Xc, Yc = collapse(*fronts[0])
    np.testing.assert_allclose(Yc, np.cosh(Xc), atol=5 * NOISE / 0.8)
    good = collapse_spread(fronts)
    assert good["n_fronts"] == 4
    # collapsed noise is NOISE/|w| ~ 0.006; the fitted curve removes a little of it
    assert good["rms_to_master"] < 1.2 * NOISE / 0.75
    assert good["rms_between"] < 1.2 * NOISE / 0.75
    # a front of another shape, scaled with its own (wrong-law) catenary fit, spreads the collapse
    y_bad = 1.3 - 2.0 * np.abs(X - 0.5) ** 1.5
    bad = collapse_spread(fronts + [(X, y_bad, fit_catenary(X, y_bad))])
    assert bad["rms_to_master"] > 2 * good["rms_to_master"]
    assert bad["rms_between"] > 2 * good["rms_between"]


def test_peak_error_from_the_covariance_matches_the_scatter_of_w_plus_p():
    # Monte Carlo over fixed seeds: the standard deviation of the fitted w + p over noise
    # realisations against the error the covariance predicts.  200 fits: the sample std has a
    # relative sampling error of 1/sqrt(2 * 200) = 5 %, so 20 % is 4 sigma
    X2 = np.linspace(0.0, 1.0, 50)      # the solver's front: 50 columns over the intruder's width
    peaks, predicted, naive = [], [], []
    for seed in range(200):
        fit = fit_catenary(X2, noisy(catenary(X2, W, C, P), seed=1000 + seed))
        peaks.append(fit.params["w"] + fit.params["p"])
        predicted.append(fit.combination_error({"w": 1.0, "p": 1.0}))
        naive.append(fit.errors["w"] + fit.errors["p"])
    scatter = np.std(peaks, ddof=1)
    assert np.median(predicted) == pytest.approx(scatter, rel=0.2)
    # w and p are anti-correlated: the sum of their errors overstates the peak's many times
    assert np.median(naive) > 5 * scatter
    # a single parameter's weight gives its own standard error
    assert fit.combination_error({"c": 1.0}) == pytest.approx(fit.errors["c"], rel=1e-12)


def test_combination_error_names_and_rebuilt_fits():
    fit = fit_catenary(X, noisy(catenary(X, W, C, P), seed=5))
    with pytest.raises(ValueError, match="no parameter 'k'"):
        fit.combination_error({"k": 1.0})
    rebuilt = type(fit).from_dict("catenary", fit.to_dict())
    assert np.isnan(rebuilt.combination_error({"w": 1.0, "p": 1.0}))   # no covariance stored
