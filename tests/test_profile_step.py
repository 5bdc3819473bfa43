"""docs/profile_step.py: per-step cost of a finished run's parts, on the tiny scene."""
from __future__ import annotations

from pathlib import Path

import pytest

from docs_scripts import load_docs_script

from kinetic_flow.pipeline import run_scene
from kinetic_flow.scene import load_scene

TINY = Path(__file__).parent / "data" / "tiny.toml"


@pytest.fixture(scope="module")
def tiny_result(tmp_path_factory):
    d = tmp_path_factory.mktemp("profile")
    mp = pytest.MonkeyPatch()
    mp.setenv("KINETIC_FLOW_MESH_DIR", str(d / "meshes"))
    run_scene(load_scene(TINY), d / "run")
    yield d / "run" / "result.npz"
    mp.undo()


def test_profile_restarts_the_run_and_times_its_parts(tiny_result):
    prof = load_docs_script("profile_step")
    out = prof.profile(str(tiny_result), steps=3, warmup=1, jacobi_limit=0)
    assert out["steps"] == 3 and out["nodes"] > 0
    parts = out["parts_ms_per_step"]
    assert {"stages: prepare", "stages: update (limiter)", "parabolic step"} <= set(parts)
    assert all(v > 0 for v in parts.values())
    # the CG solves run inside the parabolic step
    assert parts["parabolic: velocity CG"] < parts["parabolic step"]
    # a Jacobi limit of 0 hands every solve after the first over to AMG
    assert out["velocity_cg"]["preconditioner"] == "amg" and out["velocity_cg"]["jacobi_limit"] == 0


def test_bad_step_count_is_refused(tiny_result):
    prof = load_docs_script("profile_step")
    with pytest.raises(SystemExit):
        prof.main([str(tiny_result), "--steps", "0"])
