"""Atomic writes and provenance (kinetic_flow.io)."""
import importlib.util
import json
import shutil
import subprocess
from pathlib import Path

import pytest

import kinetic_flow
from kinetic_flow.io import atomic_path, provenance, source_revision, write_text_atomic

PKG = Path(kinetic_flow.__file__).resolve().parent


def test_atomic_write_leaves_no_file_when_the_writer_fails(tmp_path):
    target = tmp_path / "result.json"
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            Path(tmp).write_text("half")
            raise RuntimeError("crash while writing")
    assert not target.exists() and list(tmp_path.iterdir()) == []
    write_text_atomic(target, "whole")
    assert target.read_text() == "whole"


def _git_head():
    try:
        top = subprocess.run(["git", "-C", str(PKG), "rev-parse", "--show-toplevel"], capture_output=True,
                             text=True, check=True).stdout.strip()
        head = subprocess.run(["git", "-C", str(PKG), "rev-parse", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return head if Path(top).resolve() == PKG.parent else None


def test_provenance_names_the_commit_of_a_checkout():
    head = _git_head()
    if head is None:
        pytest.skip("the package does not run from the top of a git checkout")
    rev = provenance()["source_revision"]
    assert rev == source_revision()
    assert rev in (head, head + "+dirty")


def test_provenance_records_the_library_versions_and_the_cpu():
    from importlib import metadata

    import numpy
    prov = provenance()
    libs = prov["libraries"]
    assert set(libs) >= {"numpy", "scipy", "scikit-fem", "gmsh", "pyamg"}
    assert libs["numpy"] == numpy.__version__ and libs["gmsh"] == metadata.version("gmsh")
    cpu = prov["cpu"]
    if Path("/proc/cpuinfo").exists():
        assert cpu["model"] and set(cpu["flags"]) <= {"fma", "avx2", "avx512f"}
    json.dumps(prov)   # stored in every result: must serialise


def _load_copy(folder: Path):
    """kinetic_flow/io.py copied into ``folder`` and imported from there."""
    folder.mkdir(parents=True)
    shutil.copy(PKG / "io.py", folder / "io.py")
    spec = importlib.util.spec_from_file_location(f"copied_io_{folder.name}_{abs(hash(folder))}", folder / "io.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_a_copy_outside_a_checkout_has_no_revision(tmp_path):
    """An installed copy (here: io.py loaded from a folder that is no git work tree) records None."""
    assert _load_copy(tmp_path / "pkg").source_revision() is None


def test_only_a_package_at_the_top_of_a_work_tree_names_its_commit(tmp_path):
    """Inside a repository but below its top (a virtualenv in a clone, say) the copy is an
    installed one and records None, not the commit of the repository around it; at the top it
    records that commit (no ``+dirty``: only tracked changes in the package folder count)."""
    repo = tmp_path / "repo"
    repo.mkdir()

    def git(*args):
        return subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=True,
                              check=True).stdout.strip()
    try:
        git("init", "-q")
        (repo / "README").write_text("x")
        git("add", "README")
        git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "init")
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("git is not usable here")
    head = git("rev-parse", "HEAD")
    assert _load_copy(repo / ".venv" / "lib" / "kinetic_flow").source_revision() is None
    assert _load_copy(repo / "kinetic_flow").source_revision() == head


def test_version_is_that_of_the_code_on_the_path(tmp_path):
    """In a checkout the version is pyproject.toml's, not the installed distribution's (a worktree
    on PYTHONPATH beside an installed kinetic_flow reported the installed version)."""
    import tomllib

    import kinetic_flow
    from kinetic_flow import _source_tree_version
    here = Path(kinetic_flow.__file__).resolve().parents[1] / "pyproject.toml"
    if here.exists():
        assert kinetic_flow.__version__ == tomllib.loads(here.read_text())["project"]["version"]
    other = tmp_path / "pyproject.toml"
    other.write_text('[project]\nname = "kinetic-flow"\nversion = "9.8.7"\n')
    assert _source_tree_version(other) == "9.8.7"
    other.write_text('[project]\nname = "someone-else"\nversion = "1.0"\n')
    assert _source_tree_version(other) is None
    other.write_text("not toml [")
    assert _source_tree_version(other) is None
    assert _source_tree_version(tmp_path / "missing.toml") is None
