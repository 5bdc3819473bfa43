"""Observed order and Richardson extrapolation; the level sequence; the table."""
import math

import numpy as np
import pytest

from kinetic_flow.converge import QUANTITIES, format_table, level_scenes, observed_order, run_convergence
from kinetic_flow.scene import Scene


def test_observed_order_recovers_a_known_rate():
    r = math.sqrt(2.0)
    h = r ** -np.arange(4)
    q = 3.0 + 0.7 * h ** 2  # q(h) = q_inf + C h^2
    p, q_inf = observed_order(q, r)
    assert p == pytest.approx(2.0, abs=1e-10)
    assert q_inf == pytest.approx(3.0, abs=1e-12)


def test_non_monotone_differences_give_nan_order():
    p, q_inf = observed_order([1.0, 1.2, 1.1], math.sqrt(2))
    assert math.isnan(p) and q_inf == 1.1


def test_slowly_shrinking_differences_are_not_extrapolated():
    """Differences shrinking by 1 % per level (order 0.03, the catenary's w on the default scene)
    would put Richardson's value ~100 differences away; below order 0.5 the finest value stands."""
    r = math.sqrt(2.0)
    q = [-1.0094, -1.0605, -1.1110]
    p, q_inf = observed_order(q, r)
    assert 0.0 < p < 0.5 and q_inf == -1.1110
    # just above the threshold Richardson applies: q(h) = 1 + h^0.6
    h = r ** -np.arange(3)
    p, q_inf = observed_order(1.0 + h ** 0.6, r)
    assert p == pytest.approx(0.6, abs=1e-10) and q_inf == pytest.approx(1.0, abs=1e-10)


def test_level_scenes_shrink_sizes():
    s = Scene()
    lv = level_scenes(s, 3)
    assert [x.mesh.size_intruder for x in lv] == pytest.approx([0.03, 0.03 / math.sqrt(2), 0.015])
    with pytest.raises(ValueError, match="levels"):
        level_scenes(s, 0)


def test_run_convergence_with_a_synthetic_runner(tmp_path):
    """The bookkeeping, with a runner whose answers converge at second order."""
    def runner(scene, folder):
        h = scene.mesh.size_intruder
        return {"catenary": {"w": -0.8 + 5 * h ** 2, "c": 0.42 + h, "p": 2.0},
                "solver": {"nodes": int(1 / h ** 2), "wall_time_s": 1.0, "dense_zone_area": 0.5,
                           "lift_direct": 0.1},
                "lift": {"F_model": 0.05}}
    table = run_convergence(Scene(), tmp_path, levels=3, runner=runner)
    assert table["quantities"]["w"]["order"] == pytest.approx(2.0, rel=1e-9)
    assert table["quantities"]["w"]["extrapolated"] == pytest.approx(-0.8, abs=1e-9)
    assert table["quantities"]["c"]["order"] == pytest.approx(1.0, rel=1e-9)
    assert math.isnan(table["quantities"]["p"]["order"])  # constant: no order to observe
    assert table["quantities"]["w"]["status"] == "converging"
    assert table["quantities"]["p"]["status"] == "not_converging"   # no standard errors given
    text = format_table(table)
    assert text.count("\n") == 3 + 4 and all(q in text for q in QUANTITIES)


def test_status_separates_noise_from_divergence():
    from kinetic_flow.converge import convergence_status
    # changes of 0.005 with fit errors of 0.007: noise, no order to read
    q = [0.2735, 0.2686, 0.2712]
    p, _ = observed_order(q, math.sqrt(2))
    assert math.isnan(p)
    assert convergence_status(q, [0.008, 0.007, 0.0066], p) == "within_uncertainty"
    # the same changes with errors ten times smaller: not converging
    assert convergence_status(q, [0.0008, 0.0007, 0.00066], p) == "not_converging"
    # no errors known: not converging
    assert convergence_status(q, [math.nan] * 3, p) == "not_converging"
    # an observed order wins, whatever the errors
    assert convergence_status([1.0, 0.5, 0.25], [1.0] * 3, 1.0) == "converging"
    # an order below MIN_ORDER is not convergence
    assert convergence_status([1.0, 0.9, 0.82], [1e-3] * 3, 0.3) == "not_converging"


def test_run_convergence_carries_the_standard_errors(tmp_path):
    def runner(scene, folder):
        h = scene.mesh.size_intruder
        wobble = 0.004 * (-1) ** round(math.log(0.03 / h, math.sqrt(2)))   # +-: no order
        return {"catenary": {"w": -0.8 + 5 * h ** 2, "c": 0.42 + wobble, "p": 2.0, "w_err": 0.01,
                             "c_err": 0.005, "p_err": 0.01, "peak_err": 0.002},
                "solver": {"nodes": int(1 / h ** 2), "wall_time_s": 1.0}}
    table = run_convergence(Scene(), tmp_path, levels=3, runner=runner)
    c = table["quantities"]["c"]
    assert math.isnan(c["order"]) and c["uncertainty"] == 0.005 and c["status"] == "within_uncertainty"
    assert table["levels"][0]["c_err"] == 0.005
    assert "within 2 s.e." in format_table(table)


def test_warm_levels_start_from_the_previous_level(tmp_path, monkeypatch):
    """``warm=True``: level 1 gets level 0's final state, interpolated to its mesh, as its start."""
    from pathlib import Path

    from kinetic_flow.mesh import build_mesh, load_mesh
    from kinetic_flow.pipeline import run_scene
    from kinetic_flow.scene import load_scene
    from kinetic_flow.solver.results import load_result
    from kinetic_flow.solver.transfer import transfer_state

    monkeypatch.setenv("KINETIC_FLOW_MESH_DIR", str(tmp_path / "meshes"))
    tiny = load_scene(Path(__file__).parent / "data" / "tiny.toml").with_(**{"numerics.t_end": 0.01})
    starts = []

    def runner(scene, folder, initial_state=None):
        starts.append(initial_state)
        return run_scene(scene, folder, initial_state=initial_state)

    table = run_convergence(tiny, tmp_path, levels=2, runner=runner, warm=True)
    assert starts[0] is None and starts[1] is not None
    assert [r["warm_from"] for r in table["levels"]] == [None, 0]
    lv = level_scenes(tiny, 2)
    res0 = load_result(tmp_path / "level0" / "result.npz")
    expect, _ = transfer_state(res0.points, res0.triangles, res0.state, lv[0],
                               load_mesh(build_mesh(lv[1])).p.T, lv[1])
    np.testing.assert_array_equal(starts[1], expect)
    rows = table["levels"]
    assert rows[1]["cumulative_wall_time_s"] > rows[0]["cumulative_wall_time_s"] > 0
