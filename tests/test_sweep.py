"""``kinetic-flow sweep``: spec expansion and validation, failures, skipping, dask, warm starts, the table."""
from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

import kinetic_flow
from kinetic_flow.cli import main
from kinetic_flow.scene import default_scene, dump_scene, load_scene
from kinetic_flow.sweep import default_sweep, load_sweep, parse_sweep, run_sweep, scene_key, transfer_state
from kinetic_flow.sweep.aggregate import COLUMNS, read_netcdf

TINY = Path(__file__).parent / "data" / "tiny.toml"
T_END = 0.01
N_SERIES = [0, 0.75, 0.85, 0.95, 1, 1.5, 2, 2.5, 5, 7.5, 10, math.inf]


def _tiny_sweep(extra: str = "", vary: str = '"intruder.n" = [1.0, "inf"]') -> str:
    return f"""
name = "tiny"
base = "{TINY.as_posix()}"
[set]
"numerics.t_end" = {T_END}
[[group]]
name = "n"
vary = {{ {vary} }}
{extra}"""


@pytest.fixture(scope="module")
def mesh_dir(tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:
        d = tmp_path_factory.mktemp("sweep-meshes")
        mp.setenv("KINETIC_FLOW_MESH_DIR", str(d))
        yield d


@pytest.fixture(scope="module")
def three_scene_run(tmp_path_factory, mesh_dir):
    """n = 1 and n = inf (fine), a polygon whose outline file is gone at run time (fails), one invalid entry."""
    root = tmp_path_factory.mktemp("sweep")
    outline = root / "square.csv"
    outline.write_text("x,y\n0,0\n1,0\n1,1\n0,1\n")
    extra = """
[[group]]
name = "bad"
cases = [{ label = "gone", "intruder.shape" = "polygon", "intruder.outline_file" = "square.csv" },
         { label = "above-hopper", "intruder.h" = "5 cm" }]
"""
    (root / "tiny.toml").write_text(_tiny_sweep(extra))
    spec = load_sweep(root / "tiny.toml")
    outline.unlink()  # the scene was valid when expanded; the worker cannot read its outline
    seen = []
    report = run_sweep(spec, root / "out", workers=2, on_outcome=seen.append)
    return spec, report, seen


# -- the spec ---------------------------------------------------------------
def test_default_sweep_is_the_paper_study():
    spec = default_sweep()
    entries = spec.entries
    assert [g.name for g in spec.groups] == ["n", "R-h", "random"]
    assert len(entries) == 12 + 24 + 1 - 1  # n = 2, R = 4 in, h = 57 cm is in both lists
    assert len({e.key for e in entries}) == len(entries)
    n_series = [e for e in entries if e.group == "n"]
    assert [e.scene.intruder.n for e in n_series] == N_SERIES
    assert all(e.scene.intruder.R == 0.1016 and e.scene.intruder.h == 0.57 for e in n_series)
    shared = next(e for e in n_series if e.scene.intruder.n == 2)
    assert shared.groups == ("n", "R-h") and shared.aliases == ("R-h/R4in-h57cm",)
    assert shared.key == scene_key(default_scene())  # "4 in" and "57 cm" are exactly the default
    rh = [e for e in entries if "R-h" in e.groups]
    assert len(rh) == 24
    pairs = {(round(e.merged["intruder"]["R"] / 0.0254, 9), round(e.merged["intruder"]["h"] * 100, 9)) for e in rh}
    assert pairs == {(R, h) for R in (2, 3, 4, 7) for h in (23, 34, 46, 57, 69, 84)}
    invalid = [e for e in entries if not e.valid]
    assert all("R-h" in e.groups and e.error for e in invalid)
    # the window rule of the sweep file fits all but three pairs into the 90 cm hopper
    bad = {(round(e.merged["intruder"]["R"] / 0.0254), round(e.merged["intruder"]["h"] * 100)) for e in invalid}
    assert bad == {(4, 84), (7, 84), (7, 23)}
    for e in rh:
        if e.valid:  # window.above = min(2.5, 0.8 h / R) rounded down to 0.1: inside the hopper
            top = e.scene.window_box[3]
            assert -e.scene.intruder.h < top <= -0.2 * e.scene.intruder.h
            rule = min(2.5, math.floor(round(8 * e.scene.intruder.h / e.scene.intruder.R, 9)) / 10)
            assert e.scene.window.above == rule, e.label
    (rnd,) = [e for e in entries if e.group == "random"]
    assert rnd.valid and rnd.scene.intruder.shape == "random"


def test_key_depends_on_scene_and_version(monkeypatch):
    s = load_scene(TINY)
    k = scene_key(s)
    assert k == scene_key(load_scene(TINY)) and len(k) == 16
    assert scene_key(s.with_(**{"intruder.n": 1.0})) != k
    monkeypatch.setattr(kinetic_flow, "__version__", "9.9.9")
    assert scene_key(s) != k


def test_units_nested_keys_and_resolution_override():
    a = parse_sweep(_tiny_sweep(vary='"intruder.R" = ["4 in", "3 in"], "intruder.h" = ["57 cm"]'))
    b = parse_sweep(_tiny_sweep(vary='intruder = { R = [0.1016, 0.0762], h = [0.57] }'))
    assert [e.key for e in a.entries] == [e.key for e in b.entries]
    assert a.entries[0].scene.intruder.R == 0.1016 and a.entries[1].scene.intruder.R == 0.0762  # exact, not 3 * 0.0254
    fine = a.with_set(**{"numerics.resolution": "fine"})
    assert all(e.scene.numerics.resolution == "fine" for e in fine.entries)
    assert len({e.key for e in fine.entries} & {e.key for e in a.entries}) == 0


@pytest.mark.parametrize("text, match", [
    ('[[group]]\nvary = { "intruder.nn" = [1] }', r"intruder\.nn"),
    ('[[group]]\nvary = { "intruder.n" = 1.0 }', r"vary\.intruder\.n: expected a non-empty list"),
    ('[[group]]\nvary = { "intruder.n" = [] }', r"vary\.intruder\.n: expected a non-empty list"),
    ('[[group]]\nvary = { "intruder.n" = [-1.0] }', r"intruder\.n: must be >= 0, got -1\.0"),
    ('[[group]]\nset = { "intruder.R" = "4 furlongs" }', r"intruder\.R = '4 furlongs'"),
    ('[[group]]\nset = { "model.closure" = "vdW" }', r"model\.closure: must be one of"),
    ('[[group]]\nset = { "mesh.size_far" = 0.01 }', r"mesh\.size_far"),
    ('[[group]]\nset = { "numerics.steps" = 3 }', r"numerics\.steps.*unknown key|unknown key.*numerics\.steps"),
    ('bogus = 1\n[[group]]', r"unknown top-level key 'bogus'"),
    ('[[group]]\nname = "a"\n[[group]]\nname = "a"', r"duplicate group name 'a'"),
    ('name = "x"', r"group: at least one"),
    ('[[group]]\nvary = { "intruder.n" = [1] }\ncases = [{ "intruder.n" = 2 }]', r"both in cases and in vary"),
    ('[[group]\n', r"TOML syntax error"),
])
def test_bad_sweep_files_name_the_key(text, match):
    with pytest.raises(ValueError, match=match):
        parse_sweep(text, "bad.toml")


def test_cli_exit_2_on_bad_sweep_file(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[group]]\nname = "g"\nvary = { "intruder.n" = [1.0, -2.0] }\n')
    assert main(["sweep", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "intruder.n" in err and "-2.0" in err and "bad.toml" in err
    assert not (tmp_path / "o").exists()


def test_missing_outline_at_expansion_is_an_invalid_entry(tmp_path):
    spec = parse_sweep(_tiny_sweep('[[group]]\nname = "p"\nset = { "intruder.shape" = "polygon", '
                                   '"intruder.outline_file" = "nowhere.csv" }\n'), base_dir=tmp_path)
    (e,) = [e for e in spec.entries if e.group == "p"]
    assert not e.valid and "outline_file" in e.error


# -- running ----------------------------------------------------------------
def test_failure_is_recorded_and_the_others_finish(three_scene_run):
    spec, report, seen = three_scene_run
    status = {o.label: o.status for o in report.outcomes}
    assert status == {"n/n=1": "ok", "n/n=inf": "ok", "bad/gone": "failed", "bad/above-hopper": "invalid"}
    assert sorted(o.label for o in seen) == sorted(status)  # every entry reported once
    assert report.counts == {"ran": 2, "failed": 1, "invalid": 1}
    ok = [o for o in report.outcomes if o.status == "ok"]
    for o in ok:
        d = report.scene_dir(o)
        assert (d / "summary.json").is_file() and not (d / "error.json").exists()
        prov = json.loads((d / "summary.json").read_text())["provenance"]
        assert prov["version"] == kinetic_flow.__version__ and prov["scene_toml"] == dump_scene(o.entry.scene)
    (bad,) = [o for o in report.outcomes if o.status == "failed"]
    err = json.loads((report.scene_dir(bad) / "error.json").read_text())
    assert "outline_file" in err["error"] and "Traceback" in err["traceback"]
    assert not (report.scene_dir(bad) / "summary.json").exists()
    assert not [p for p in report.out_dir.rglob("*") if ".tmp." in p.name]


def test_table_csv_and_netcdf(three_scene_run):
    _, report, _ = three_scene_run
    with open(report.table_csv) as fh:
        rows = list(csv.DictReader(fh))
    assert [r["label"] for r in rows] == [o.label for o in report.outcomes]
    assert list(rows[0]) == [c for c, *_ in COLUMNS]
    by = {r["label"]: r for r in rows}
    numeric = [c for c, k, *_ in COLUMNS if k == "f" and c not in ("n", "R", "h", "v0", "x_m", "ran")]
    for label in ("bad/gone", "bad/above-hopper"):  # failed and invalid: NaN, never 0
        assert all(math.isnan(float(by[label][c])) for c in numeric), label
    assert float(by["bad/above-hopper"]["h"]) == 0.05 and by["bad/above-hopper"]["status"] == "invalid"
    good = by["n/n=1"]
    assert float(good["steps"]) > 0 and float(good["converged"]) == 0.0 and float(good["n"]) == 1.0
    assert float(by["n/n=inf"]["n"]) == math.inf
    summ = json.loads((report.out_dir / "scenes" / good["key"] / "summary.json").read_text())
    assert float(good["F_direct"]) == summ["solver"]["lift_direct"]
    if summ.get("catenary") is None:  # the tiny run is too short for a front: NaN, not zero
        assert math.isnan(float(good["w"])) and good["analysis_error"]
    nc = read_netcdf(report.table_nc)
    assert list(nc["label"]) == [r["label"] for r in rows]
    np.testing.assert_array_equal(nc["steps"], [float(r["steps"]) for r in rows])
    assert report.netcdf_backend
    for name in ("fig3b_collapse", "fig3c_fit_parameters", "fig4a_lift", "fig4b_exit_heights",
                 "fig4c_exit_velocities"):
        assert report.figures[name].stat().st_size > 0
    meta = json.loads((report.out_dir / "sweep_summary.json").read_text())
    assert meta["counts"] == report.counts


def test_rerun_skips_finished_scenes(three_scene_run):
    spec, report, _ = three_scene_run
    ok = [o for o in report.outcomes if o.status == "ok"]
    stamps = {o.key: (report.scene_dir(o) / "summary.json").stat().st_mtime_ns for o in ok}
    again = run_sweep(spec, report.out_dir, workers=1, retry_failed=False, figures=False)
    assert again.counts == {"skipped": 2, "failed": 1, "invalid": 1}
    assert {o.key: (again.scene_dir(o) / "summary.json").stat().st_mtime_ns for o in ok} == stamps
    # a summary from another code version is not finished: that scene runs again, the other is skipped
    tampered = report.scene_dir(ok[0]) / "summary.json"
    data = json.loads(tampered.read_text())
    data["provenance"]["version"] = "0.0.0-other"
    tampered.write_text(json.dumps(data))
    third = run_sweep(spec, report.out_dir, workers=1, retry_failed=False, figures=False)
    assert third.counts == {"ran": 1, "skipped": 1, "failed": 1, "invalid": 1}
    assert {o.key for o in third.outcomes if o.ran} == {ok[0].key}
    assert json.loads(tampered.read_text())["provenance"]["version"] == kinetic_flow.__version__


def _comparable(summary: dict) -> dict:
    s = json.loads(json.dumps(summary))
    for k in ("wall_time_s", "wall_time_total_s"):
        s["solver"].pop(k)
    for stage in s["solver"].get("coarse_stages") or []:
        stage.pop("wall_time_s")
    for k in ("created", "wall_time_s", "mesh_file", "platform"):
        s["provenance"].pop(k, None)
    return s


def test_local_cluster_gives_the_same_summaries(three_scene_run, tmp_path):
    distributed = pytest.importorskip("distributed")
    spec, report, _ = three_scene_run
    good = parse_sweep(_tiny_sweep())
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        dask_report = run_sweep(good, tmp_path / "dask", scheduler=cluster.scheduler_address, figures=False)
    assert dask_report.counts == {"ran": 2}
    for o in dask_report.outcomes:
        a = json.loads((dask_report.scene_dir(o) / "summary.json").read_text())
        b = json.loads((report.out_dir / "scenes" / o.key / "summary.json").read_text())
        assert _comparable(a) == _comparable(b), o.label


def test_warm_start_and_cli(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("KINETIC_FLOW_MESH_DIR", raising=False)  # default: OUT/meshes
    f = tmp_path / "warm.toml"
    f.write_text(_tiny_sweep(vary='"intruder.h" = ["57 cm", "50 cm"]'))
    out = tmp_path / "out"
    rc = main(["sweep", str(f), "--out", str(out), "--workers", "0", "--warm", "--no-figures"])
    assert rc == 0
    text = capsys.readouterr().out.splitlines()
    assert len([ln for ln in text if ln.startswith("ok ")]) == 2
    assert text[-2].startswith(str(out / "table.csv")) and "netCDF via" in text[-1]
    with open(out / "table.csv") as fh:
        rows = {r["label"]: r for r in csv.DictReader(fh)}
    first, second = rows["n/h=50cm"], rows["n/h=57cm"]  # run in order of h: 50 cm cold, 57 cm from it
    assert first["warm_from"] == "" and second["warm_from"] == first["key"]
    info = json.loads((out / "scenes" / second["key"] / "warm_start.json").read_text())
    assert info["from"] == first["key"] and info["v0_ratio"] == pytest.approx(math.sqrt(0.57 / 0.50))
    assert any((out / "meshes").glob("*.msh"))
    # a rerun skips both
    assert main(["sweep", str(f), "--out", str(out), "--workers", "0", "--no-figures"]) == 0
    assert sum(ln.startswith("skipped ") for ln in capsys.readouterr().out.splitlines()) == 2
    # the warm start reached the solver: a cold run of the same scene ends elsewhere
    cold = run_sweep(parse_sweep(_tiny_sweep(vary='"intruder.h" = ["57 cm"]')), tmp_path / "cold", workers=0,
                     figures=False)
    a = json.loads((out / "scenes" / second["key"] / "summary.json").read_text())["solver"]
    b = json.loads((cold.scene_dir(cold.outcomes[0]) / "summary.json").read_text())["solver"]
    assert cold.outcomes[0].key == second["key"] and a["lift_direct"] != b["lift_direct"]


def test_transfer_state_is_exact_on_the_same_mesh():
    scene = load_scene(TINY)
    pts = np.array([[-0.1, -0.5], [0.1, -0.5], [0.1, -0.3], [-0.1, -0.3]])
    tri = np.array([[0, 1, 2], [0, 2, 3]])
    U = np.array([[1.0, 0.1, -2.0, 5.0], [2.0, 0.2, -3.0, 6.0], [3.0, 0.3, -4.0, 7.0], [4.0, 0.4, -5.0, 8.0]])
    V, info = transfer_state(pts, tri, U, scene, pts, scene)
    np.testing.assert_allclose(V, U, rtol=1e-12)
    assert info == {"v0_ratio": 1.0, "nearest_fraction": 0.0}
    lower = scene.with_(**{"intruder.h": 0.5})
    shift = np.array(lower.corner) - np.array(scene.corner)
    W, info = transfer_state(pts, tri, U, scene, pts + shift, lower)  # the same nodes relative to the corner
    r = lower.v0 / scene.v0
    np.testing.assert_allclose(W, U * [1, r, r, r * r], rtol=1e-12)


def test_local_cluster_with_processes(tmp_path, mesh_dir):
    distributed = pytest.importorskip("distributed")
    spec = parse_sweep(_tiny_sweep(vary='"intruder.n" = [1.0]'))
    ref = run_sweep(spec, tmp_path / "proc", workers=1, figures=False)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        rep = run_sweep(spec, tmp_path / "dask", scheduler=cluster.scheduler_address, figures=False)
    (o,) = rep.outcomes
    a = json.loads((rep.scene_dir(o) / "summary.json").read_text())
    b = json.loads((ref.scene_dir(ref.outcomes[0]) / "summary.json").read_text())
    assert _comparable(a) == _comparable(b)
    assert os.path.isfile(rep.table_csv)


def test_cli_set_overrides_every_entry(capsys):
    from kinetic_flow.cli import main
    from kinetic_flow.cli.sweep_cmd import parse_overrides
    assert parse_overrides(["numerics.t_end=2", "intruder.R=4 in", "model.wall_bc='noslip'"]) == {
        "numerics.t_end": 2, "intruder.R": "4 in", "model.wall_bc": "noslip"}
    with pytest.raises(ValueError, match="'t_end=2'"):
        parse_overrides(["t_end=2"])
    assert main(["sweep", "--list", "--set", "numerics.t_end=1.5"]) == 0
    keys_15 = capsys.readouterr().out
    assert main(["sweep", "--list"]) == 0
    keys_default = capsys.readouterr().out
    assert keys_15.splitlines()[-1] == keys_default.splitlines()[-1]  # same entries ...
    assert keys_15 != keys_default                                     # ... other content hashes
    assert main(["sweep", "--list", "--set", "numerics.tend=1"]) == 2
    assert "unknown key 'numerics.tend'" in capsys.readouterr().err
