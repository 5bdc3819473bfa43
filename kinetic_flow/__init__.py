"""kinetic_flow: continuum granular hydrodynamics around intruders, and shock-front analysis."""
from importlib.metadata import PackageNotFoundError, version as _version
from pathlib import Path as _Path


def _source_tree_version(path=None):
    """``project.version`` of the pyproject.toml next to this package (a source checkout), else None.

    The code on the import path decides the version: a checkout imported through
    ``PYTHONPATH`` (say, a git worktree of another revision) beside an installed
    kinetic_flow would otherwise report the installed distribution's version.
    """
    path = _Path(__file__).resolve().parents[1] / "pyproject.toml" if path is None else _Path(path)
    try:
        import tomllib
        project = tomllib.loads(path.read_text()).get("project", {})
    except (OSError, ValueError):
        return None
    return project.get("version") if project.get("name", "").replace("-", "_") == "kinetic_flow" else None


__version__ = _source_tree_version()
if __version__ is None:
    try:
        __version__ = _version("kinetic_flow")
    except PackageNotFoundError:  # neither a checkout nor installed
        __version__ = "0.11.1"

__all__ = ["__version__"]
