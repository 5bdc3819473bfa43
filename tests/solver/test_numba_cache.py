"""The kernels' numba cache lives in a folder named by a hash of all kernel sources."""
import importlib
import shutil

import pytest

from kinetic_flow.solver import kernels, numba_cache

pytestmark = pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")

def test_fingerprint_follows_every_source(tmp_path):
    """An edit to any one of the sources (a helper's file alone) changes the folder's name."""
    for name in numba_cache.SOURCES:
        shutil.copy(numba_cache._HERE / name, tmp_path / name)
    base = numba_cache.fingerprint(tmp_path)
    assert base == numba_cache.fingerprint()            # the copies hash as the package does
    seen = {base}
    for name in numba_cache.SOURCES:
        text = (tmp_path / name).read_bytes()
        (tmp_path / name).write_bytes(text + b"\n# edited\n")
        seen.add(numba_cache.fingerprint(tmp_path))
        (tmp_path / name).write_bytes(text)
    assert len(seen) == len(numba_cache.SOURCES) + 1
    assert numba_cache.fingerprint(tmp_path) == base      # switched back: the old folder again


def test_every_kernel_caches_in_the_fingerprinted_folder():
    """Every compiled function of the solver package caches there, and its module is a source."""
    import pkgutil

    import numba

    import kinetic_flow.solver as solver
    folder = str(numba_cache.cache_dir())
    assert numba_cache._FINGERPRINT in folder
    n = 0
    for info in pkgutil.iter_modules(solver.__path__):
        mod = importlib.import_module(f"kinetic_flow.solver.{info.name}")
        for obj in vars(mod).values():
            if isinstance(obj, numba.core.registry.CPUDispatcher):
                assert obj._cache._cache_path.startswith(folder), (info.name, obj.py_func.__qualname__)
                assert obj.py_func.__module__.rsplit(".", 1)[1] + ".py" in numba_cache.SOURCES
                n += 1
    assert n > 30


def test_cached_njit_leaves_numba_config_alone():
    import numba

    before = numba.config.CACHE_DIR

    def f(x):
        return x + 1
    g = numba_cache.cached_njit()(f)      # not called: nothing is compiled or written
    assert numba.config.CACHE_DIR == before
    assert g._cache._cache_path.startswith(str(numba_cache.cache_dir()))
