"""Import a script of ``docs/`` (not a package) as a module, for the tests of those scripts."""
from __future__ import annotations

import importlib.util
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"


def load_docs_script(name: str):
    """The module ``docs/<name>.py``, executed once per call."""
    spec = importlib.util.spec_from_file_location(name, DOCS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
