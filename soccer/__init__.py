"""soccer3d: probabilistic agents in simulated 3D robot soccer."""

from importlib import metadata

try:
    __version__ = metadata.version("soccer3d")
except metadata.PackageNotFoundError:  # run from a source tree that was never installed
    __version__ = "unknown"
