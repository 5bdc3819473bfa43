"""Atomic file writes and provenance shared by every result writer.

A result file is written to a temporary name in its destination folder and
renamed into place (``os.replace`` is atomic on POSIX), so a crash never
leaves a half-written file under the final name.
"""
from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
import tempfile
from contextlib import contextmanager
from datetime import datetime, timezone
from functools import lru_cache
from pathlib import Path

__all__ = ["read_text", "read_json", "atomic_path", "write_text_atomic", "write_json_atomic", "file_hash", "provenance",
           "source_revision"]


def read_text(path: str | Path, what: str) -> str:
    """The text of ``path``; a :class:`ValueError` naming the file and ``what`` it is if unreadable."""
    path = Path(path)
    try:
        return path.read_text()
    except OSError as exc:
        raise ValueError(f"{path}: cannot read {what}: {exc.strerror}") from None


def read_json(path: str | Path, what: str):
    """The parsed JSON of ``path``; a :class:`ValueError` naming the file and ``what`` it is if it
    cannot be read (:func:`read_text`) or is not JSON."""
    text = read_text(path, what)
    try:
        return json.loads(text)
    except ValueError as exc:
        raise ValueError(f"{path}: {what} is not JSON ({exc})") from None


@contextmanager
def atomic_path(path: str | Path, suffix: str | None = None):
    """Yield a temporary path next to ``path``; rename it to ``path`` on success.

    ``suffix`` (default: ``path``'s own) is kept so that writers which choose a
    format by extension still work.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    sfx = suffix if suffix is not None else path.suffix
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.tmp.", suffix=sfx, dir=path.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; results should be readable like any file
    tmp = Path(tmp)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text_atomic(path: str | Path, text: str) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_json_atomic(path: str | Path, data) -> Path:
    return write_text_atomic(path, json.dumps(data, indent=2, sort_keys=False, default=_json_default) + "\n")


def _json_default(obj):
    import numpy as np
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def file_hash(path: str | Path, n: int = 16) -> str:
    """Leading ``n`` hex digits of the SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()[:n]


@lru_cache(maxsize=1)
def source_revision() -> str | None:
    """The git commit of the checkout the package runs from (``+dirty`` with uncommitted changes).

    Only when the package folder sits at the top of a git work tree (an editable install of a
    clone); None for an installed copy, or without git.  A version number alone does not say
    which commit of a development version made a result.
    """
    pkg = Path(__file__).resolve().parent

    def git(*args):
        return subprocess.run(["git", "-C", str(pkg), *args], capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
    try:
        if Path(git("rev-parse", "--show-toplevel")).resolve() != pkg.parent:
            return None
        rev = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no", "--", str(pkg))
    except (OSError, subprocess.SubprocessError):
        return None
    return rev + ("+dirty" if dirty else "")


#: the distributions whose versions a result records (the numbers depend on them)
LIBRARIES = ("numpy", "scipy", "scikit-fem", "gmsh", "meshio", "pyamg", "numba")


def library_versions() -> dict:
    """Installed version of each of :data:`LIBRARIES` (None if it is not installed)."""
    from importlib import metadata
    out = {}
    for name in LIBRARIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def cpu_summary() -> dict:
    """CPU model and the instruction-set flags that select libm's code paths (Linux; else empty).

    gmsh's meshes depend on them: with gmsh 4.15.2 the default scene of versions < 0.8 (window
    4 R above the corner) has 12,761 nodes on an AMD EPYC machine and 12,764 there with glibc's FMA
    variants switched off (``GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA``); the runs of versions
    0.5-0.7.1 had 12,722, made on another machine.  So a result records the CPU next to the mesh hash.
    """
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return {}
    model = next((line.split(":", 1)[1].strip() for line in text.splitlines() if line.startswith("model name")), None)
    flags = next((line.split(":", 1)[1].split() for line in text.splitlines() if line.startswith("flags")), [])
    return {"model": model, "flags": [f for f in ("fma", "avx2", "avx512f") if f in flags]}


def provenance(scene=None, mesh_path=None, **extra) -> dict:
    """Package version (and git commit of a checkout), time, platform, scene TOML, calibration
    version and mesh hash, for every result."""
    from . import __version__
    out = {
        "package": "kinetic_flow",
        "version": __version__,
        "source_revision": source_revision(),
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "libraries": library_versions(),
        "cpu": cpu_summary(),
    }
    if scene is not None:
        from .calibration import calibration_provenance
        from .scene import dump_scene
        out["scene_toml"] = dump_scene(scene)
        out["calibration"] = calibration_provenance(scene)
    if mesh_path is not None:
        out["mesh_file"] = str(mesh_path)
        out["mesh_sha256"] = file_hash(mesh_path)
    out.update(extra)
    return out
