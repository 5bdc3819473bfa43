"""Mesh sequencing (numerics.coarse_levels): stage scenes, the warm stopping rule, the hand-over."""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.pipeline import run_scene
from kinetic_flow.scene import load_scene
from kinetic_flow.solver.diagnostics import Monitors
from kinetic_flow.solver.sequencing import COARSE_TOL_FACTOR, RATIO, coarse_scenes, coarse_start, warm_control
from kinetic_flow.solver.steady import SteadyControl, is_steady
from kinetic_flow.solver.transfer import transfer_state

TINY = Path(__file__).parents[1] / "data" / "tiny.toml"


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    os.environ.setdefault("KINETIC_FLOW_MESH_DIR", str(tmp_path_factory.mktemp("meshes")))
    return load_scene(TINY).with_(**{"numerics.coarse_levels": 1, "numerics.t_end": 0.02})


def test_stage_scenes_scale_both_sizes_by_powers_of_two(tiny):
    sc = tiny.with_(**{"numerics.coarse_levels": 2})
    stages = coarse_scenes(sc)
    assert [s.name for s in stages] == ["tiny-coarse2", "tiny-coarse1"]
    for s, f in zip(stages, (RATIO ** 2, RATIO)):
        assert s.mesh.size_intruder == sc.mesh.size_intruder * f and s.mesh.size_far == sc.mesh.size_far * f
        assert s.numerics.coarse_levels == 0                      # a stage does not sequence again
        assert s.numerics.steady_tol == sc.numerics.steady_tol * COARSE_TOL_FACTOR   # a start, not a result
        assert s.numerics.resolution == sc.numerics.resolution and s.intruder == sc.intruder
    assert coarse_scenes(sc.with_(**{"numerics.coarse_levels": 0})) == []


@pytest.mark.parametrize("value", [-1, 4, 1.5, True])
def test_bad_coarse_levels_name_the_key(tiny, value):
    with pytest.raises(ValueError, match="numerics.coarse_levels"):
        tiny.with_(**{"numerics.coarse_levels": value})


def _monitors(t, residual):
    mon = Monitors()
    for ti in t:
        mon.record(t=ti, pile_mass=1.0, dense_area=0.0, lift=1.0, drag=1.0, residual=residual,
                   inflow=1.0, outflow=1.0, dt=1e-4)
    return mon


def test_warm_rule_fires_after_one_window_the_cold_rule_after_min_time():
    cold = SteadyControl()
    warm = warm_control(cold)
    assert (warm.window, warm.drift_tol, warm.monitor_every) == (cold.window, cold.drift_tol, cold.monitor_every)
    assert warm.min_time == cold.window < cold.min_time
    ft, tol = 0.03, 1e-3
    t = np.arange(0.0, 12.0 * ft, 0.1 * ft)                  # 12 flow times of quiet samples
    assert is_steady(_monitors(t, 0.5 * tol), warm, ft, tol)
    assert not is_steady(_monitors(t, 0.5 * tol), cold, ft, tol)
    assert not is_steady(_monitors(t, 2.0 * tol), warm, ft, tol)   # the tolerance still applies


def test_coarse_start_hands_over_the_interpolated_coarse_state(tiny):
    mesh = load_mesh(build_mesh(tiny))
    U, info = coarse_start(tiny, mesh.p.T)
    assert len(info) == 1 and info[0]["name"] == "tiny-coarse1"
    assert 0 < info[0]["nodes"] < mesh.p.shape[1] and info[0]["steps"] > 0
    assert info[0]["t"] == pytest.approx(tiny.numerics.t_end, rel=1e-12)   # tiny never gets steady
    assert U.shape == (mesh.p.shape[1], 4) and np.all(np.isfinite(U)) and U[:, 0].min() > 0
    # the hand-over is the interpolation of the stage's own (deterministic) final state
    from kinetic_flow.solver.steady import solve
    st = coarse_scenes(tiny)[0]
    res = solve(st, mesh=load_mesh(build_mesh(st)))
    assert res.scalars["steps"] == info[0]["steps"]
    V, _ = transfer_state(res.points, res.triangles, res.state, st, mesh.p.T, tiny)
    np.testing.assert_array_equal(U, V)
    # and it is not free fall: the coarse stage has slowed the stream above the intruder
    from kinetic_flow.solver.setup import build_problem
    cold = build_problem(tiny, mesh).sim.U
    assert np.abs(U - cold).max() > 1e-3 * np.abs(cold).max()


def test_run_scene_records_the_stages_and_starts_from_them(tiny, tmp_path):
    summary = run_scene(tiny, tmp_path)
    stages = summary["solver"]["coarse_stages"]
    assert [s["name"] for s in stages] == ["tiny-coarse1"]
    assert stages[0]["mesh_sha256"] and stages[0]["nodes"] < summary["solver"]["nodes"]
    assert summary["solver"]["wall_time_total_s"] >= summary["solver"]["wall_time_s"] + stages[0]["wall_time_s"]
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk["solver"]["coarse_stages"] == stages
    cold = run_scene(tiny.with_(**{"numerics.coarse_levels": 0}), tmp_path / "cold")
    assert cold["solver"]["coarse_stages"] is None
    assert summary["solver"]["lift_direct"] != cold["solver"]["lift_direct"]   # a different start


def test_a_signal_during_a_coarse_stage_stops_the_run_and_writes_no_summary(tiny, tmp_path):
    """A coarse stage has no checkpoint file: SIGINT there ends the run at once (not after the stage)."""
    import signal

    from kinetic_flow.solver.steady import Interrupted
    calls = []

    def interrupt_first_sample(t, t_end, residual):
        calls.append(t)
        if len(calls) == 1:
            os.kill(os.getpid(), signal.SIGINT)   # caught by the solver's handler, not by pytest

    with pytest.raises(Interrupted, match="no checkpoint"):
        run_scene(tiny, tmp_path, progress=interrupt_first_sample)
    assert len(calls) == 1                        # stopped at the next step, inside the coarse stage
    assert not (tmp_path / "summary.json").exists() and not (tmp_path / "checkpoint.npz").exists()
