"""The meshes shipped in ``meshes/`` (MANIFEST.json): the current code still names them as the
default scene's cache files, and their bytes are the ones the documented runs used."""
import dataclasses
import hashlib
import json
from pathlib import Path

import meshio
import pytest

from kinetic_flow.mesh import cached_mesh_path
from kinetic_flow.scene import default_scene
from kinetic_flow.solver.sequencing import coarse_scenes

MESHES = Path(__file__).resolve().parents[1] / "meshes"
MANIFEST = json.loads((MESHES / "MANIFEST.json").read_text())
ENTRIES = MANIFEST["meshes"]


def _scene_files(n: float) -> dict[str, str]:
    """Cache file names of the default scene at ``n``: the default mesh and its coarse stages."""
    scene = default_scene()
    scene = dataclasses.replace(scene, intruder=dataclasses.replace(scene.intruder, n=n))
    names = {"default": cached_mesh_path(scene).name}
    for k, coarse in enumerate(coarse_scenes(scene), start=1):
        names[f"coarse stage {k}"] = cached_mesh_path(coarse).name
    return names


@pytest.mark.parametrize("entry", ENTRIES, ids=[e["file"] for e in ENTRIES])
def test_shipped_mesh_is_the_default_scenes_cache_file(entry):
    # A change to the mesh inputs (sizing, gmsh options, geometry) changes the cache key; the
    # shipped file would then be silently unused, and the documented answers no longer repeat.
    assert _scene_files(entry["n"])[entry["stage"]] == entry["file"]


@pytest.mark.parametrize("entry", ENTRIES, ids=[e["file"] for e in ENTRIES])
def test_shipped_mesh_bytes_and_nodes(entry):
    path = MESHES / entry["file"]
    assert hashlib.sha256(path.read_bytes()).hexdigest() == entry["sha256"]
    mesh = meshio.read(path)
    assert len(mesh.points) == entry["nodes"]
    assert {"inlet", "outlet", "walls", "intruder"} <= set(mesh.field_data)


def test_every_stage_of_the_two_default_shapes_is_shipped():
    shipped = {e["file"] for e in ENTRIES}
    for n in (2.0, 0.75):
        assert set(_scene_files(n).values()) <= shipped


@pytest.mark.parametrize("entry", ENTRIES, ids=[e["file"] for e in ENTRIES])
def test_shipped_mesh_is_not_git_ignored(entry):
    # meshes/*.msh is ignored (the cache); each shipped file needs its own "!" line in .gitignore,
    # or a new mesh is found locally but missing from every clean clone.
    import shutil
    import subprocess
    root = MESHES.parent
    if shutil.which("git") is None or not (root / ".git").exists():
        pytest.skip("not a git checkout")
    rc = subprocess.run(["git", "-C", str(root), "check-ignore", "-q", "--no-index", f"meshes/{entry['file']}"]).returncode
    assert rc == 1, f"meshes/{entry['file']} is git-ignored (rc {rc}); add a '!' line to .gitignore"
