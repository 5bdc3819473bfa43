"""kinetic_flow: continuum granular hydrodynamics around intruders, and shock-front analysis."""
from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("kinetic_flow")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0.7.0"

__all__ = ["__version__"]
