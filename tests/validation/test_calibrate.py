"""Calibration: the objective, the search on a model runner, the cache, the scene guard, the record."""
import math

import pytest

from kinetic_flow.calibration import Calibration, load_calibration, parse_calibration, write_calibration
from kinetic_flow.geometry import superdisk_centroid
from kinetic_flow.scene import default_scene
from kinetic_flow.validation.calibrate import (FAILED_OBJECTIVE, SIGMAS, TARGETS, Evaluator, calibrate,
                                               calibration_record, calibration_scene, measured_from_summary,
                                               objective, objective_error)


def test_targets_are_the_papers_numbers():
    assert TARGETS == {"peak": 1.2, "w_abs": 0.8, "c": pytest.approx(4 / (3 * math.pi), rel=1e-12)}


def test_objective_weights():
    exact = dict(TARGETS)
    assert objective(exact) == 0.0
    one_sigma = dict(exact, peak=TARGETS["peak"] + SIGMAS["peak"])
    assert objective(one_sigma) == pytest.approx(1.0, rel=1e-12)
    both = dict(exact, w_abs=TARGETS["w_abs"] - 2 * SIGMAS["w_abs"], c=TARGETS["c"] + SIGMAS["c"])
    assert objective(both) == pytest.approx(4.0 + 1.0, rel=1e-12)
    assert objective(None) == FAILED_OBJECTIVE
    assert objective(dict(exact, c=math.nan)) == FAILED_OBJECTIVE
    with pytest.raises(ValueError, match="lacks"):
        objective({"peak": 1.2})
    with pytest.raises(ValueError, match="sigma"):
        objective(exact, sigmas=dict(SIGMAS, c=0.0))


def test_measured_from_summary_and_objective_error():
    m = measured_from_summary({"catenary": {"w": -0.9, "c": 0.4, "p": 2.1, "w_err": 0.05, "c_err": 0.01}})
    assert m == {"peak": pytest.approx(1.2), "w": -0.9, "w_abs": 0.9, "c": 0.4, "w_err": 0.05, "c_err": 0.01}
    assert measured_from_summary({"analysis_error": "no front"}) is None
    # dJ/d|w| = 2 (0.9 - 0.8)/0.15^2, dJ/dc = 2 (0.4 - c_t)/0.05^2, times the standard errors, in quadrature
    dw = 2 * 0.1 / SIGMAS["w_abs"] ** 2 * 0.05
    dc = 2 * (0.4 - TARGETS["c"]) / SIGMAS["c"] ** 2 * 0.01
    assert objective_error(m) == pytest.approx(math.hypot(dw, dc), rel=1e-12)
    assert objective_error(dict(m, w_abs=0.8, c=TARGETS["c"])) == 0.0   # on target: J is stationary
    assert math.isnan(objective_error(None))


class ModelRunner:
    """A stand-in for the pipeline: peak = 1 + 4 mu (optimum mu = 0.05), |w| and c on target."""

    def __init__(self):
        self.calls = []

    def __call__(self, scene, folder, initial_state=None):
        mu = scene.model.plate_friction
        self.calls.append((mu, scene.numerics.t_end, initial_state))
        drift = 0.0 if initial_state is None else 0.001   # the continuation moves the peak a little
        return {"catenary": {"w": -0.8, "c": superdisk_centroid(2.0), "p": 1.8 + 4 * mu + drift},
                "solver": {"converged": False, "wall_time_s": 1.0, "nodes": 10}}


def _evaluator(tmp_path, runner, **kw):
    return Evaluator(calibration_scene("xcoarse", 1.5), "model.plate_friction", tmp_path, runner=runner,
                     state_of=lambda folder: "STATE", **kw)


def test_calibrate_finds_the_optimum_and_resumes(tmp_path):
    runner = ModelRunner()
    res = calibrate(_evaluator(tmp_path, runner, max_evals=8), (0.0, 0.25), xatol=0.002)
    assert res["value"] == pytest.approx(0.05 - 0.001 / 4, abs=0.002)
    assert len(res["evaluations"]) <= 8
    # each evaluation: a run to t_end, then a continuation of check_time from its state
    assert runner.calls[0][1:] == (1.5, None) and runner.calls[1][1:] == (0.25, "STATE")
    assert res["best"]["drift"]["peak"] == pytest.approx(0.001)
    n = len(runner.calls)
    again = calibrate(_evaluator(tmp_path, runner, max_evals=8), (0.0, 0.25), xatol=0.002)
    assert len(runner.calls) == n                       # every evaluation came from the cache
    assert [r["value"] for r in again["evaluations"]] == [r["value"] for r in res["evaluations"]]
    assert all(r["cached"] for r in again["evaluations"])


def test_budget_and_rounding(tmp_path):
    runner = ModelRunner()
    res = calibrate(_evaluator(tmp_path, runner, max_evals=3), (0.0, 0.25))
    assert len(res["evaluations"]) == 3 and len(runner.calls) == 6
    assert all(r["value"] == round(r["value"], 4) for r in res["evaluations"])


def test_guard_and_bad_input(tmp_path):
    with pytest.raises(ValueError, match="only the n = 2"):
        calibration_scene(base=default_scene().with_(**{"intruder.n": 1.0}))
    with pytest.raises(ValueError, match="only the n = 2"):
        calibration_scene(base=default_scene().with_(**{"intruder.h": 0.46}))
    sc = calibration_scene()
    with pytest.raises(ValueError, match="'hopper.nope' is not a scene key"):
        Evaluator(sc, "hopper.nope", tmp_path)
    with pytest.raises(ValueError, match="not a number"):
        Evaluator(sc, "model.wall_bc", tmp_path)
    with pytest.raises(ValueError, match="'intruder.R' is not an uncertain model constant"):
        Evaluator(sc, "intruder.R", tmp_path)   # the geometry is the experiment's, not a fit parameter
    Evaluator(sc, "inflow.temperature_ratio", tmp_path)
    with pytest.raises(ValueError, match="max-evals"):
        Evaluator(sc, "model.plate_friction", tmp_path, max_evals=0)
    with pytest.raises(ValueError, match="bounds"):
        calibrate(_evaluator(tmp_path, ModelRunner()), (0.2, 0.1))
    with pytest.raises(ValueError, match="model.plate_friction"):   # the scene refuses a negative friction
        calibrate(_evaluator(tmp_path, ModelRunner()), (-0.1, 0.1))


def test_record_bumps_version_and_keeps_the_runs(tmp_path):
    res = calibrate(_evaluator(tmp_path, ModelRunner(), max_evals=4), (0.0, 0.25))
    prev = Calibration(version=3, date="2000-01-01", values={"model.plate_restitution": 0.7})
    cal = calibration_record(res, prev, "2026-12-14")
    assert cal.version == 4
    assert cal.values == {"model.plate_restitution": 0.7, "model.plate_friction": res["value"]}
    assert [r["value"] for r in cal.runs] == [r["value"] for r in res["evaluations"]]
    assert cal.objective["targets"]["peak"] == 1.2 and cal.method["key"] == "model.plate_friction"
    # the record names the closure and the steady scheme its runs used (the default scene's: spheres
    # since 0.5.0, the Δt-free scheme since 0.10.0)
    assert cal.scene == ("n = 2, R = 4 in, h = 57 cm (the default scene; closure sphere, grains.friction 0.1; "
                         "numerics split delta, source_split stage, limiter_cfl 0.9, cfl 0.9)")
    path = write_calibration(cal, tmp_path / "calibration.toml")
    back = load_calibration(path)
    assert back.values == cal.values and back.runs == cal.runs and back.version == 4
    assert parse_calibration(path.read_text()).method["bounds"] == [0.0, 0.25]
