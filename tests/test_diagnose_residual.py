"""docs/diagnose_residual.py: the residual map of a checkpoint, on the tiny scene."""
from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from docs_scripts import load_docs_script

from kinetic_flow.scene import load_scene
from kinetic_flow.solver.steady import solve

TINY = Path(__file__).parent / "data" / "tiny.toml"


@pytest.fixture(scope="module")
def diag():
    return load_docs_script("diagnose_residual")


def test_regions_partition_the_nodes_and_shares_sum_to_one(diag, tmp_path, monkeypatch):
    monkeypatch.setenv("KINETIC_FLOW_MESH_DIR", str(tmp_path / "meshes"))
    ckpt = tmp_path / "checkpoint.npz"
    solve(load_scene(TINY), checkpoint=ckpt)
    assert ckpt.exists()
    before = hashlib.sha256(ckpt.read_bytes()).hexdigest()
    data, fields = diag.diagnose(str(ckpt), 5)
    assert sum(data["region_nodes"].values()) == data["nodes"] == fields["nu"].size
    assert sum(data["region_share"].values()) == pytest.approx(1.0, rel=1e-12)
    assert 0 <= data["free_stream_share"] <= 1 + 1e-12 and 0 < data["free_stream_nodes"] < data["nodes"]
    assert data["t1"] > data["t0"] and 0 <= data["net_fraction"] <= 1 + 1e-12
    assert hashlib.sha256(ckpt.read_bytes()).hexdigest() == before     # the checkpoint is only read
    diag.figure(fields, tmp_path / "map.png")
    assert (tmp_path / "map.png").stat().st_size > 0
