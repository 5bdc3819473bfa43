"""A quick subset of the stress grid, and the impulsive Mach 4 start past a cylinder."""
from __future__ import annotations

import math

import numpy as np
import pytest

from kinetic_flow.cli import main
from kinetic_flow.scene import RESOLUTIONS, Scene
from kinetic_flow.solver.setup import build_problem
from kinetic_flow.solver.steady import SteadyControl
from kinetic_flow.stress import FLOOR_FRACTION, RISE_TOL, post_steady_check, run_stress, stress_one, stress_scenes


@pytest.fixture(autouse=True)
def _mesh_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("KINETIC_FLOW_MESH_DIR", str(tmp_path))


@pytest.mark.parametrize("name", ["mach200", "e0.5", "phi0.3", "n0", "dtfree"])
def test_stress_scene_stays_admissible(name):
    row, = run_stress(quick=True, names=[name], t_run=0.01)
    assert not row.error, row.error
    assert row.finite and row.min_nu > 0 and row.min_theta > 0
    assert row.mass_error <= 1e-12  # round-off: the audit is exact algebra on ~1e2-1e3 nodes
    assert row.dt_ratio >= 0.05
    assert row.passed and row.steady == "not checked" and row.verdict == "pass"


def test_stress_grid_names_and_unknown():
    quick = stress_scenes(quick=True)
    assert {"base", "mach5", "mach200", "random"} <= set(quick)
    assert len(stress_scenes(quick=False)) > len(quick)
    with pytest.raises(ValueError, match="nonsense"):
        run_stress(quick=True, names=["nonsense"])


def test_full_grid_covers_every_axis_of_the_issue():
    """Mach 5-200, e, free-fall fraction, n + random, coarse to fine, CFL up to the bound, as scene values."""
    grid = list(stress_scenes(quick=False).values())
    mach = {round(1 / math.sqrt(2 * s.inflow.temperature_ratio), 6) for s in grid}
    assert {5, 10, 20, 50, 100, 200} <= mach and min(mach) == 5 and max(mach) == 200
    assert {s.grains.restitution for s in grid} == {0.5, 0.7, 0.9, 0.99, 1.0}
    phi = {round(float(s.free_fall_fraction(s.window_box[3])), 12) for s in grid}
    assert {1e-4, 0.03, 0.3} <= phi
    assert {s.intruder.n for s in grid if s.intruder.shape == "superdisk"} == {0.0, 0.75, 1.0, 2.0, math.inf}
    assert any(s.intruder.shape == "random" for s in grid)
    assert {s.numerics.resolution for s in grid} == set(RESOLUTIONS)
    assert max(s.numerics.cfl for s in grid) == 1.0  # Numerics.cfl: fraction of the admissible step, <= 1
    assert {s.numerics.order for s in grid} == {1, 2}
    assert {s.numerics.source_split for s in grid} == {"strang", "stage"}   # time-accurate and Δt-free schemes
    base = stress_scenes(quick=False)["base"]
    for s in grid:  # one factor at a time: at most two sections differ from the base (flux sets one key)
        diff = [k for k, v in s.to_dict().items() if v != base.to_dict()[k]]
        assert len(diff) <= 1, diff


def test_stress_cli_json(capsys):
    assert main(["stress", "--quick", "--t-run", "0.003", "--json", "base"]) == 0
    assert '"passed": true' in capsys.readouterr().out


# -- past steady state --------------------------------------------------------------------------------

def test_post_steady_check_definition():
    t = np.linspace(0, 10, 1001)
    tol, ts, block = 1e-3, 2.0, 1.0
    decay = 1e-2 * np.exp(-(t - 1.0))                     # below tol from t = 3.3; steady declared at 4
    ok = post_steady_check(t, decay, 4.0, block, tol)
    assert ok["ok"] and ok["rise"] == 1.0 and len(ok["blocks"]) == 7   # t in (4, 10]: blocks 0 ... 6
    assert ok["max_after"] == pytest.approx(decay[t > 4.0].max(), rel=0)
    plateau = 5e-4 * (1 + 0.2 * np.sin(40 * t))           # a limit cycle below tol: flat envelope, passes
    assert post_steady_check(t, plateau, ts, block, tol)["ok"]
    growth = 1e-5 * np.exp(0.5 * (t - ts))                # grows 55x but stays below tol: fails on the rise
    res = post_steady_check(t, growth, ts, block, tol)
    assert not res["ok"] and res["rise"] > RISE_TOL and "rose" in res["reason"]
    burst = decay.copy()
    burst[900] = 2 * tol                                  # one sample above tol: fails on the max
    res = post_steady_check(t, burst, 4.0, block, tol)
    assert not res["ok"] and "exceeds steady_tol" in res["reason"]
    noise = FLOOR_FRACTION * tol * np.where(np.arange(t.size) % 7, 0.01, 0.9)  # jitter below the floor
    noise[t > 8] *= 1.1
    assert post_steady_check(t, noise, ts, block, tol)["ok"]
    assert not post_steady_check(t, decay, 20.0, block, tol)["ok"]   # nothing after t_steady


def test_not_steady_by_the_cap_is_flagged_not_passed(capsys):
    row = stress_one("base", stress_scenes(quick=True)["base"], t_cap=0.01)
    assert row.stable and row.steady == "never" and not row.passed
    assert row.verdict == "NOT STEADY by the cap t = 0.01 s" and row.t_end == pytest.approx(0.01, rel=1e-12)
    assert main(["stress", "--quick", "--t-cap", "0.005", "base"]) == 1
    assert "NOT STEADY by the cap t = 0.005 s" in capsys.readouterr().out


def test_runs_on_to_factor_times_the_steady_time(tmp_path, capsys):
    """A loose tolerance and short windows make the base steady within ~3 flow times; then 2x that."""
    scene = stress_scenes(quick=True)["base"].with_(**{"numerics.steady_tol": 0.3})
    control = SteadyControl(min_time=2.0, window=1.0, drift_tol=1.0)
    row = stress_one("base", scene, factor=2.0, control=control)
    flow_time = scene.intruder.R / scene.v0
    assert 2 * flow_time <= row.t_steady < 5 * flow_time
    assert row.t_end == pytest.approx(2 * row.t_steady, rel=1e-12)   # the last step is cut to the end time
    assert row.steady == "yes" and row.passed, row.verdict
    assert row.max_residual_after <= 0.3 and row.final_residual <= row.max_residual_after
    n_blocks = row.t_steady / row.block_s                          # (t_end - t_s) / block
    assert math.floor(n_blocks) <= len(row.residual_blocks) <= math.ceil(n_blocks)
    assert row.block_s == pytest.approx(flow_time)
    d = row.as_dict()
    assert d["residual_blocks"] == row.residual_blocks and d["verdict"] == "pass"


@pytest.mark.slow
def test_quick_base_past_steady_state_with_the_default_criterion():
    """The quick base under the driver's own rule (tol 1e-3, 20 + 10 flow times), continued to 10 t_s."""
    row, = run_stress(quick=True, names=["base"])
    assert row.steady == "yes", row.verdict
    assert row.t_end == pytest.approx(10 * row.t_steady, rel=1e-12)
    assert row.passed, row.verdict


def test_impulsive_mach4_cylinder_without_ramp(tmp_path):
    """A Mach 4 ideal-gas stream switched on at full speed past a cylinder stays positive.

    The stream starts everywhere at full speed (no velocity ramp, no limiter
    tuning); the bow shock forms from the first step.  The IDP property
    (guaranteed wave-speed bound, CFL restarts) must keep density and
    internal energy positive at every stage.
    """
    k = np.arange(96)
    circle = np.column_stack([0.5 + 0.5 * np.cos(2 * np.pi * k / 96), 0.5 + 0.5 * np.sin(2 * np.pi * k / 96)])
    outline = tmp_path / "cylinder.csv"
    np.savetxt(outline, circle, delimiter=",", header="x,y", comments="")
    gamma, mach = 1.4, 4.0
    scene = Scene(name="cylinder").with_(**{
        "intruder.shape": "polygon", "intruder.outline_file": str(outline),
        "model.closure": "ideal_gas", "model.gamma": gamma, "model.gravity": False,
        "model.frictional": "none", "model.plate_friction": 0.0, "model.plate_restitution": 1.0,
        "model.intruder_bc": "slip",
        # ideal gas with e = θ: a² = γ(γ−1)θ, so θ/v² = 1/(γ(γ−1)M²)
        "inflow.temperature_ratio": 1.0 / (gamma * (gamma - 1) * mach ** 2),
        "window.above": 1.5, "window.below": 1.0, "window.half_width": 0.2,
        "mesh.size_intruder": 0.05, "mesh.size_far": 0.2, "mesh.band": 1.0, "mesh.grading": 0.5,
        "numerics.resolution": "coarse", "numerics.cfl": 0.9})
    pb = build_problem(scene)
    sim = pb.sim
    mins = []
    sim.stage_hook = lambda U: mins.append((U[:, 0].min(), pb.thermo.primitive(U)[2].min()))
    v = scene.free_fall_speed(scene.window_box[3])
    t_end = 2 * scene.intruder.R / float(v)  # two flow-through times of the cylinder
    sim.run_until(t_end)
    m = np.array(mins)
    assert np.all(m[:, 0] > 0) and np.all(m[:, 1] > 0)
    assert np.all(np.isfinite(sim.U))
    # a bow shock stands: the stagnation region is compressed well above the free stream
    rho_inf = pb.free_fall_state(np.array([[0.0, scene.window_box[3]]]))[0, 0]
    assert sim.U[:, 0].max() > 3 * rho_inf
    assert math.isfinite(sim.t) and sim.t >= t_end * (1 - 1e-12)
