"""End to end: ``run_scene`` / ``kinetic-flow run`` on a tiny scene, and interrupt + resume."""
from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import meshio
import numpy as np
import pytest

from kinetic_flow.cli import main
from kinetic_flow.io import file_hash
from kinetic_flow.pipeline import run_scene
from kinetic_flow.scene import load_scene
from kinetic_flow.solver.extrapolation import ACCELERATIONS, RRE
from kinetic_flow.solver.results import load_result
from kinetic_flow.solver.steady import Interrupted, solve

TINY = Path(__file__).parent / "data" / "tiny.toml"


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    os.environ.setdefault("KINETIC_FLOW_MESH_DIR", str(tmp_path_factory.mktemp("meshes")))
    scene = load_scene(TINY)
    summary = run_scene(scene, out)
    return scene, out, summary


def test_run_writes_every_file(tiny_run):
    _, out, _ = tiny_run
    for name in ("result.npz", "fields.xdmf", "fields.h5", "summary.json", "scene.toml"):
        assert (out / name).stat().st_size > 0, name
    assert not (out / "checkpoint.npz").exists()  # a finished run leaves no checkpoint behind
    assert not [p for p in out.iterdir() if ".tmp." in p.name]  # no temporary leftovers


def test_summary_matches_result_file(tiny_run):
    scene, out, summary = tiny_run
    on_disk = json.loads((out / "summary.json").read_text())
    res = load_result(out / "result.npz")
    s = on_disk["solver"]
    for key in ("lift_direct", "drag_direct", "steps", "max_nu", "dense_zone_area", "mass_balance_rel"):
        assert s[key] == pytest.approx(res.scalars[key], rel=0, abs=0), key
    assert s["max_nu"] == pytest.approx(float(res.fields["nu"].max()), rel=1e-15)
    assert s["steps"] == res.provenance["steps"] > 0
    prov = on_disk["provenance"]
    assert prov["version"] and prov["scene_toml"].startswith('name = "tiny"')
    assert prov["mesh_sha256"] == file_hash(prov["mesh_file"])
    # the closure and its resolved parameters (the tiny scene: the default frictional spheres)
    assert prov["closure"] == scene.model.closure == "sphere"
    assert prov["closure_params"]["friction"] == scene.grains.friction == 0.1
    assert prov["closure_params"]["restitution"] == scene.grains.restitution
    assert (on_disk["analysis_error"] is None) == ("catenary" in on_disk)
    # positivity of the final state (the solver refuses anything else)
    assert res.fields["nu"].min() > 0 and res.fields["theta"].min() > 0


def test_window_statistics_recomputed_from_the_series(tiny_run):
    """The summary's last-window numbers are the statistics of the stored monitor series."""
    scene, out, _ = tiny_run
    s = json.loads((out / "summary.json").read_text())["solver"]
    ser = load_result(out / "result.npz").series
    flow = scene.intruder.R / scene.v0
    t = ser["t"]
    win = t >= t[-1] - 10.0 * flow                  # SteadyControl.window = 10 flow times
    lift = ser["lift"][win] * scene.hopper.depth
    assert s["window_lift_mean"] == pytest.approx(lift.mean(), rel=1e-12)
    assert s["window_lift_std"] == pytest.approx(lift.std(), rel=1e-12, abs=1e-15)
    assert s["window_residual_max"] == pytest.approx(ser["residual"][win].max(), rel=1e-12)
    assert s["window_flow_times"] == pytest.approx((t[win][-1] - t[win][0]) / flow, rel=1e-12)
    assert 0 <= s["window_lift_ptp_rel"] and 0 <= s["window_pile_mass_ptp_rel"] <= 1
    from kinetic_flow.solver.extrapolation import geometric_tail
    for key, series in (("window_pile_mass_tail_rel", "pile_mass"), ("window_dense_area_tail_rel", "dense_area")):
        assert s[key] == pytest.approx(geometric_tail(t[win], ser[series][win]), rel=1e-12, nan_ok=True)


def test_xdmf_has_padded_vectors(tiny_run):
    _, out, _ = tiny_run
    cwd = os.getcwd()
    try:  # meshio resolves the .h5 relative to the working directory
        os.chdir(out)
        m = meshio.read("fields.xdmf")
    finally:
        os.chdir(cwd)
    assert m.point_data["velocity"].shape[1] == 3
    assert np.all(m.point_data["velocity"][:, 2] == 0)
    res = load_result(out / "result.npz")
    np.testing.assert_array_equal(m.point_data["nu"], res.fields["nu"])


def test_cli_bad_scene_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[intruder]\nn = -1\n")
    assert main(["run", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "intruder.n" in capsys.readouterr().err
    assert not (tmp_path / "o" / "summary.json").exists()


@pytest.mark.parametrize("local, acceleration", [(False, "none"), (True, "none"), (True, "rre"),
                                                 (True, "rre_drift")],
                         ids=["global-dt", "local-dt", "local-dt-rre", "local-dt-rre-drift"])
def test_interrupt_and_resume_is_bitwise(tmp_path, monkeypatch, local, acceleration):
    monkeypatch.setenv("KINETIC_FLOW_MESH_DIR", str(tmp_path / "meshes"))
    scene = load_scene(TINY).with_(**{"numerics.local_time_stepping": local,
                                      "numerics.acceleration": acceleration})
    # the tiny run is too short for the default buffer (7 samples, 20 steps apart): 3 samples
    monkeypatch.setitem(ACCELERATIONS, "rre", lambda: RRE(every=20, depth=1))
    # (the tiny run makes no drift-mode jump in its 61 steps: a resume inside a hold is
    # test_resume_inside_a_drift_mode_hold_is_bitwise, slow)
    monkeypatch.setitem(ACCELERATIONS, "rre_drift", lambda: RRE(every=20, depth=1, drift=True, patch_share=1e-3))
    full = solve(scene)
    if acceleration != "none":  # the extrapolation's buffer and judgement are in the checkpoint
        s = full.scalars
        assert s["extrapolations"] + s["extrapolations_skipped"] + s["extrapolations_rejected"] > 0
    # local time stepping: the per-node steps go into the checkpoint, so the resumed run
    # predicts the same next steps
    assert full.provenance["numerics"]["local_time_stepping"] is local
    ckpt = tmp_path / "checkpoint.npz"

    def interrupt_midway(t, t_end, residual):
        if t > 0.5 * t_end:
            os.kill(os.getpid(), signal.SIGINT)  # caught by the solver: checkpoint, then stop

    with pytest.raises(Interrupted):
        solve(scene, checkpoint=ckpt, progress=interrupt_midway)
    assert ckpt.exists()
    resumed = solve(scene, checkpoint=ckpt, resume=True)
    assert resumed.scalars["steps"] == full.scalars["steps"]
    np.testing.assert_array_equal(resumed.state, full.state)


def test_checkpoint_of_an_older_pile_mass_measure_blanks_those_samples(tmp_path, monkeypatch, caplog):
    """A checkpoint written before the pile mass became the P1 measure (no ``pile_mass`` in its
    meta) resumes with its pile-mass samples blanked (NaN), so the stopping rule judges only
    samples of one measure; the other monitors are kept."""
    import json

    from kinetic_flow.solver.diagnostics import Monitors
    from kinetic_flow.solver.setup import build_problem
    from kinetic_flow.solver.checkpoints import PILE_MASS_MEASURE, load_checkpoint
    from kinetic_flow.solver.steady import SteadyControl, is_steady
    monkeypatch.setenv("KINETIC_FLOW_MESH_DIR", str(tmp_path / "meshes"))
    scene = load_scene(TINY)
    ckpt = tmp_path / "checkpoint.npz"

    def interrupt_midway(t, t_end, residual):
        if t > 0.5 * t_end:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(Interrupted):
        solve(scene, checkpoint=ckpt, progress=interrupt_midway)
    with np.load(ckpt) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays["meta"]))
    assert meta["pile_mass"] == PILE_MASS_MEASURE
    mon = Monitors()
    load_checkpoint(ckpt, build_problem(scene), mon)
    assert np.all(np.isfinite(mon.array()["pile_mass"]))            # this version's own: kept
    del meta["pile_mass"]
    arrays["meta"] = np.array(json.dumps(meta))
    old = tmp_path / "old.npz"
    np.savez(old, **arrays)
    mon_old = Monitors()
    with caplog.at_level("WARNING", logger="kinetic_flow.solver.checkpoints"):
        load_checkpoint(old, build_problem(scene), mon_old)
    a, b = mon.array(), mon_old.array()
    assert len(a["t"]) > 2 and np.all(np.isnan(b["pile_mass"]))
    np.testing.assert_array_equal(a["lift"], b["lift"])
    assert "older measure" in caplog.text
    # a window of blanked samples is never steady, whatever the other monitors say
    assert not is_steady(mon_old, SteadyControl(min_time=0.0, window=1e9, drift_tol=1.0), 1.0, tol=1e9)
    assert is_steady(mon, SteadyControl(min_time=0.0, window=1e9, drift_tol=1.0), 1.0, tol=1e9)


def test_killed_subprocess_resumes_to_the_same_state(tmp_path):
    """SIGTERM a real ``kinetic-flow run`` mid-way; ``--resume`` ends bitwise where an uninterrupted run ends."""
    import subprocess
    import sys
    import time

    env = dict(os.environ, KINETIC_FLOW_MESH_DIR=str(tmp_path / "meshes"))
    cmd = [sys.executable, "-m", "kinetic_flow.cli", "run", str(TINY)]
    ref = subprocess.run(cmd + ["--out", str(tmp_path / "ref")], env=env, capture_output=True, timeout=300)
    assert ref.returncode == 0, ref.stderr.decode()
    out = tmp_path / "killed"
    proc = subprocess.Popen(cmd + ["--out", str(out)], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while not (out / "checkpoint.npz").exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    if proc.poll() is not None:
        pytest.skip("the run finished before it could be interrupted (machine too fast for this scene)")
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err.decode()
    assert not (out / "summary.json").exists()  # nothing that looks like a finished result
    assert (out / "checkpoint.npz").exists()
    res = subprocess.run(cmd + ["--out", str(out), "--resume"], env=env, capture_output=True, timeout=300)
    assert res.returncode == 0, res.stderr.decode()
    a, b = load_result(tmp_path / "ref" / "result.npz"), load_result(out / "result.npz")
    assert a.scalars["steps"] == b.scalars["steps"]
    np.testing.assert_array_equal(a.state, b.state)


def test_dense_zone_area_is_the_measure_of_the_p1_field(tiny_run):
    """The monitor's dense area and the result's dense_zone_area are the P1 measure of
    {ν ≥ 0.5}, not the lumped mass of the nodes at or above it.  The tiny run itself has no
    node at ν ≥ 0.5 (max ≈ 0.12), so the state here is made: ν rising linearly with height
    from 0.3 to 0.7 across the window, at rest."""
    from kinetic_flow.mesh.measures import superlevel_area
    from kinetic_flow.solver.diagnostics import Monitors
    from kinetic_flow.solver.setup import build_problem
    from kinetic_flow.solver.steady import _result, record_sample
    scene = tiny_run[0]
    pb = build_problem(scene)
    xy = pb.mesh.p.T
    y = xy[:, 1]
    nu = 0.3 + 0.4 * (y - y.min()) / (y.max() - y.min())
    pb.sim.U = pb.thermo.conserved(nu, np.zeros((len(nu), 2)), np.full(len(nu), 1e-3))
    area = superlevel_area(xy, pb.mesh.t.T, nu, 0.5)
    count = float(pb.ops.lumped_mass[nu >= 0.5].sum())
    assert area > 0 and abs(area - count) > 1e-4 * area     # they differ here (by 6e-4 relative)
    mon = Monitors(dense_threshold=0.5)
    pb.sim.last_dtv = np.full(len(nu), 1e-5)    # as after a step with local time steps
    record_sample(pb, mon, pb.sim.U.copy(), 1e-5)
    assert mon.array()["dense_area"][-1] == pytest.approx(area, rel=1e-14)
    # the pile mass is rho_p times the integral of the P1 field nu over the same set, not the
    # lumped mass of the dense nodes (which differs here by more than 1e-4 relative)
    from kinetic_flow.mesh.measures import superlevel_integral
    mass = scene.grains.density * superlevel_integral(xy, pb.mesh.t.T, nu, 0.5)
    lumped = float((pb.ops.lumped_mass * pb.sim.U[:, 0] * (nu >= 0.5)).sum())
    assert mon.array()["pile_mass"][-1] == pytest.approx(mass, rel=1e-14)
    assert abs(mass - lumped) > 1e-4 * mass
    res = _result(pb, mon, False, float("nan"), 0.0, None)
    assert res.scalars["dense_zone_area"] == pytest.approx(area / scene.intruder.R ** 2, rel=1e-14)


def test_dense_zone_rim_and_interior_speeds(tiny_run):
    """The result splits the dense zone's speeds into its boundary nodes (a mesh edge to a node
    below ν = 0.5) and its interior, and counts the nodes above 0.05 v0.  Made state: ν rising
    with height from 0.3 to 0.7, and |u| falling from 0.1 v0 at ν = 0.5 to 0 at ν = 0.7, so
    the fastest dense nodes sit on the boundary."""
    from kinetic_flow.solver.diagnostics import Monitors
    from kinetic_flow.solver.setup import build_problem
    from kinetic_flow.solver.steady import _result
    scene = tiny_run[0]
    pb = build_problem(scene)
    y = pb.mesh.p[1]
    nu = 0.3 + 0.4 * (y - y.min()) / (y.max() - y.min())
    speed = 0.1 * np.clip((0.7 - nu) / 0.2, 0.0, None)      # units of v0
    u = np.column_stack([speed * scene.v0, np.zeros_like(nu)])
    pb.sim.U = pb.thermo.conserved(nu, u, np.full(len(nu), 1e-3))
    res = _result(pb, Monitors(), False, float("nan"), 0.0, None)
    # the boundary from the edge list, independently of the triangles
    i, j = pb.mesh.facets
    low = np.zeros(len(nu), bool)
    low[i[nu[j] < 0.5]] = True
    low[j[nu[i] < 0.5]] = True
    dense = nu >= 0.5
    rim = dense & low
    s = res.scalars
    assert s["dense_zone_nodes"] == dense.sum() > 0 and s["dense_zone_rim_nodes"] == rim.sum() > 0
    assert s["dense_zone_rim_max_speed_over_v0"] == pytest.approx(speed[rim].max(), rel=1e-12)
    assert s["dense_zone_interior_max_speed_over_v0"] == pytest.approx(speed[dense & ~rim].max(), rel=1e-12)
    assert s["dense_zone_rim_max_speed_over_v0"] > s["dense_zone_interior_max_speed_over_v0"]
    assert s["dense_zone_max_speed_over_v0"] == pytest.approx(speed[dense].max(), rel=1e-12)
    assert s["dense_zone_fast_nodes"] == (dense & (speed > 0.05)).sum() > 0


@pytest.mark.parametrize("spacing", [0.0, -0.01, float("nan")])
def test_analysis_spacing_is_checked(tiny_run, spacing):
    from kinetic_flow.pipeline import analyze_result
    scene, out, _ = tiny_run
    with pytest.raises(ValueError, match="analysis spacing"):
        analyze_result(load_result(out / "result.npz"), scene, spacing=spacing)


@pytest.mark.slow
def test_resume_inside_a_drift_mode_hold_is_bitwise(tmp_path, monkeypatch):
    """The default scene's coarse stage run alone (its mesh and its tolerance 1e-2, from free fall):
    drift mode jumps below the tolerance at step 1260 (t ≈ 0.97 s) and holds one window
    (reports, Version 0.11.0).  Interrupted at t > 1.1 s, inside the hold, and resumed, the run
    ends on the uninterrupted one's state bit for bit: the jump's time, the hold and the patched
    count come back from the checkpoint."""
    from kinetic_flow.scene import default_scene
    from kinetic_flow.solver.sequencing import coarse_scenes
    monkeypatch.setenv("KINETIC_FLOW_MESH_DIR", str(tmp_path / "meshes"))
    scene, = coarse_scenes(default_scene())
    made = []

    def factory():
        made.append(RRE(drift=True, patch_share=1e-3))
        return made[-1]

    monkeypatch.setitem(ACCELERATIONS, "rre_drift", factory)
    full = solve(scene)
    jump_t = made[-1].changed_at
    assert full.scalars["converged"] and np.isfinite(made[-1].hold_until) and jump_t < 1.1 < made[-1].hold_until
    ckpt = tmp_path / "checkpoint.npz"

    def interrupt_in_hold(t, t_end, residual):
        if t > 1.1:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(Interrupted):
        solve(scene, checkpoint=ckpt, progress=interrupt_in_hold)
    resumed = solve(scene, checkpoint=ckpt, resume=True)
    assert made[-1].changed_at == jump_t
    assert resumed.scalars["steps"] == full.scalars["steps"]
    np.testing.assert_array_equal(resumed.state, full.state)
