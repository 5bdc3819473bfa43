"""docs/compare_warm_cold.py on hand-made summaries: differences against the level-0 mesh error."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from docs_scripts import load_docs_script



@pytest.fixture(scope="module")
def cmp():
    return load_docs_script("compare_warm_cold")


def _run(folder: Path, w, lift):
    folder.mkdir()
    (folder / "summary.json").write_text(json.dumps({
        "catenary": {"w": w, "c": 0.3, "p": 2.0, "peak": 2.0 + w},
        "solver": {"lift_direct": lift, "steps": 10, "t": 1.0, "converged": True}}))
    return folder


def test_within_and_beyond_the_mesh_error(cmp, tmp_path, capsys):
    conv = tmp_path / "conv.json"
    conv.write_text(json.dumps({"quantities": {k: {"errors": [0.01, 0.005, 0.0]}
                                               for k in ("w", "c", "p", "front_height", "lift_direct")}}))
    a, b = _run(tmp_path / "a", -1.0, -0.1), _run(tmp_path / "b", -1.005, -0.1)   # Δw = 0.005 < 0.01
    c = _run(tmp_path / "c", -1.02, -0.1)                                         # Δw = 0.02 > 0.01
    out = tmp_path / "rows.json"
    assert cmp.main([str(a), str(b), "--converge", str(conv), "--json", str(out)]) == 0
    row = json.loads(out.read_text())[0]
    assert row["abs_difference"]["w"] == pytest.approx(0.005) and row["abs_difference"]["c"] == 0.0
    assert row["within_mesh_error"] is True
    assert cmp.main([str(a), str(c), "--converge", str(conv)]) == 1
    with pytest.raises(SystemExit):
        cmp.main([str(a), "--converge", str(conv)])      # an unpaired directory
    assert "pairs" in capsys.readouterr().err
