"""docs/gen_sweep_data.py: the notebooks' export of a sweep folder, on a hand-made sweep folder."""
from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from docs_scripts import load_docs_script



@pytest.fixture(scope="module")
def gen():
    return load_docs_script("gen_sweep_data")


def _entry(label, key, valid=True, n=2.0):
    return {"label": label, "key": key, "group": label.split("/")[0], "groups": [label.split("/")[0]],
            "aliases": [], "valid": valid, "error": None if valid else "bad", "overrides": {"intruder.n": n},
            "dir": f"scenes/{key}" if valid else None}


def _scene(folder: Path, n: str, summary: dict | None):
    folder.mkdir(parents=True)
    (folder / "scene.toml").write_text(f'[intruder]\nshape = "superdisk"\nn = {n}\nR = 0.1016\nh = 0.57\n'
                                       '[numerics]\nresolution = "xcoarse"\nt_end = 1.5\n[window]\nabove = 4.0\n')
    (folder / "result.npz").write_bytes(b"\0" * 1000)        # never exported
    if summary is not None:
        (folder / "summary.json").write_text(json.dumps(summary))


@pytest.fixture
def sweep(tmp_path):
    root = tmp_path / "sweep"
    entries = [_entry("n/n=inf", "k1", n="inf"), _entry("n/n=2", "k2"), _entry("R-h/R9in", "invalid-x", False),
               _entry("random/seed0", "k3")]
    root.mkdir()
    (root / "sweep.json").write_text(json.dumps({"name": "paper", "description": "d", "source": "s",
                                                 "version": "0.1.0", "created": "2026-01-01T00:00:00+00:00",
                                                 "entries": entries}))
    summ = {"catenary": {"w": -0.8, "c": 0.5, "p": 2.0, "peak": 1.2}, "front": {"x": [0.0, 1.0], "y": [1.2, 1.1]},
            "lift": {"F_S": 0.0, "F_C": math.nan}, "solver": {"lift_direct": 1e-3}, "analysis_error": None,
            "provenance": {"created": "2026-01-01T01:00:00+00:00"}}
    _scene(root / "scenes" / "k1", "inf", summ)
    _scene(root / "scenes" / "k2", "2.0", {"catenary": None, "front": None, "analysis_error": "no front",
                                           "provenance": {"created": "2026-01-01T02:00:00+00:00"}})
    _scene(root / "scenes" / "k3", "2.0", None)               # not finished
    return root


def test_safe_name(gen):
    assert gen.safe_name("n/n=0.75") == "n_n_0.75"
    assert gen.safe_name("R-h/R4in-h57cm") == "R-h_R4in-h57cm"
    with pytest.raises(ValueError, match="'//'"):
        gen.safe_name("//")


def test_export_check_and_rerun(gen, sweep, tmp_path, capsys):
    out = tmp_path / "export"
    assert gen.main([str(sweep), "--out", str(out), "--command", "kinetic-flow sweep X"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["index.json", "n_n_2.json", "n_n_inf.json"]
    index = json.loads((out / "index.json").read_text())
    assert index["command"] == "kinetic-flow sweep X" and index["complete"] is False and index["table"] is None
    assert index["counts"] == {"entries": 4, "valid": 3, "finished": 2, "with_front": 1}
    assert index["last_scene_finished"] == "2026-01-01T02:00:00+00:00"
    inf = json.loads((out / "n_n_inf.json").read_text())        # strict JSON: inf as "inf", NaN as null
    assert inf["scene"]["n"] == "inf" and inf["lift"]["F_C"] is None and inf["label"] == "n/n=inf"
    assert inf["scene"]["resolution"] == "xcoarse" and inf["catenary"]["w"] == -0.8
    # up to date, whatever the export date; a changed summary makes it stale
    assert gen.main([str(sweep), "--out", str(out), "--command", "kinetic-flow sweep X", "--check"]) == 0
    s = json.loads((sweep / "scenes" / "k1" / "summary.json").read_text())
    s["catenary"]["w"] = -0.9
    (sweep / "scenes" / "k1" / "summary.json").write_text(json.dumps(s))
    capsys.readouterr()
    assert gen.main([str(sweep), "--out", str(out), "--command", "kinetic-flow sweep X", "--check"]) == 1
    assert f"stale: {out / 'n_n_inf.json'}" in capsys.readouterr().out
    # the sweep finishes: table copied, complete; a scene no longer exported is removed
    (sweep / "scenes" / "k2" / "summary.json").unlink()
    (sweep / "scenes" / "k3" / "summary.json").write_text(json.dumps({"provenance": {}}))
    (sweep / "table.csv").write_text("label,key\n")
    assert gen.main([str(sweep), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["index.json", "n_n_inf.json", "random_seed0.json", "table.csv"]
    assert json.loads((out / "index.json").read_text())["table"] == "table.csv"


def test_not_a_sweep_folder(gen, tmp_path, capsys):
    assert gen.main([str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert "sweep.json: cannot read the sweep manifest" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
