"""numba's on-disk cache for the compiled kernels, in a folder named by a hash of their sources.

numba reuses a cached function as long as the function's own source file is unchanged; it does
not notice a change to a function it calls from another file and has compiled into itself
(numba's documented cache limitation [1]_).  The kernels call helpers across the
``kernels*.py`` modules (``kernels._low_order`` inlines ``kernels_riemann._side_terms``, the
limiter calls ``kernels._psi`` …), so after an edit, or a ``git pull`` into the editable install
of the README, that touches only a helper's file, their callers would run the old machine code.
:func:`cached_njit` therefore puts the cache of every kernel under a folder named by a hash of
all of :data:`SOURCES`: any edit to any of them gives a new folder and a fresh compilation, and
a checkout switched back finds its old folder again.

The folder is ``numba-<hash>`` inside ``NUMBA_CACHE_DIR`` if that is set, else inside this
package's ``__pycache__``; where it cannot be written, numba falls back to its own locations.
Folders of earlier sources are left in place (a few MB each; delete ``__pycache__/numba-*`` to
reclaim them).

References
----------
.. [1] numba documentation, *Notes on Caching*, "Cache limitations": "Cache invalidation fails
   to recognize changes in symbols defined in a different file."
"""
from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = ["SOURCES", "fingerprint", "cache_dir", "cached_njit"]

_HERE = Path(__file__).resolve().parent

#: Every module of the package that defines a compiled function (they call each other), and the
#: one whose constants they read (tests/solver/test_numba_cache.py checks the list).
SOURCES = ("boundary.py", "high_order.py", "kernels.py", "kernels_amg.py", "kernels_cg.py", "kernels_eos.py",
           "kernels_frictional.py", "kernels_limiter.py", "kernels_passes.py", "kernels_riemann.py", "kernels_state.py",
           "riemann.py")


def fingerprint(folder: Path = _HERE, names=SOURCES) -> str:
    """The first 16 hex digits of SHA-256 over the names and contents of ``names`` in ``folder``."""
    h = hashlib.sha256()
    for name in names:
        h.update(name.encode())
        h.update((Path(folder) / name).read_bytes())
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    """The folder of the kernels' cache: ``numba-<fingerprint>`` in ``NUMBA_CACHE_DIR`` or ``__pycache__``."""
    import numba
    base = Path(numba.config.CACHE_DIR) if numba.config.CACHE_DIR else _HERE / "__pycache__"
    return base / f"numba-{_FINGERPRINT}"


_FINGERPRINT = fingerprint()


def cached_njit(**options):
    """``numba.njit(cache=True, **options)``, its cache in :func:`cache_dir`.

    numba chooses a function's cache location when the decorator is applied, from
    ``numba.config.CACHE_DIR``; that setting is changed only for the decoration and restored
    after it, so other code in the process keeps its own.
    """
    import numba

    def decorate(fn):
        old = numba.config.CACHE_DIR
        numba.config.CACHE_DIR = str(cache_dir())
        try:
            return numba.njit(cache=True, **options)(fn)
        finally:
            numba.config.CACHE_DIR = old
    return decorate
