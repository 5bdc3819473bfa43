"""Test-suite configuration: one BLAS thread (as the solver uses), fixed hypothesis profile, a
temporary mesh cache."""
import pytest
from threadpoolctl import threadpool_limits

try:
    from hypothesis import settings

    settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True)
    settings.load_profile("ci")
except ImportError:  # pragma: no cover
    pass

_limits = threadpool_limits(limits=1, user_api="blas")


@pytest.fixture(scope="session", autouse=True)
def _session_mesh_cache(tmp_path_factory):
    """Meshes the tests build go to a temporary cache, never into the checkout's ``meshes/``
    (which holds the shipped meshes; a test module or test may still set its own)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("KINETIC_FLOW_MESH_DIR", str(tmp_path_factory.mktemp("mesh-cache")))
        yield
