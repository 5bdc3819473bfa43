"""Atomic writes and provenance (kinetic_flow.io)."""
import importlib.util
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


def test_a_copy_outside_a_checkout_has_no_revision(tmp_path):
    """An installed copy (here: io.py loaded from a folder that is no git work tree) records None,
    not the commit of whatever repository happens to contain it."""
    (tmp_path / "pkg").mkdir()
    shutil.copy(PKG / "io.py", tmp_path / "pkg" / "io.py")
    spec = importlib.util.spec_from_file_location("copied_io", tmp_path / "pkg" / "io.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.source_revision() is None
