"""Which compiled loops a process uses, and loading them where a Ctrl-C can wait.

Soccer's kernels (`soccer.kernels`: perception and hearing, the ball's filter, the team's positioning,
the intercept and kick skills, the text's rounding) run where numba is installed (the `fast` extra),
unless SOCCER3D_KERNELS is "numpy", which keeps their numpy references;
the localization's kernel has its own switch (SOCCER3D_LOCALIZATION, `localization.mcl`). Either way a
game in the portable mode plays the same.
"""

from __future__ import annotations

import functools
import os

import numpy as np

BACKENDS = ("numba", "numpy")


def backend() -> str:
    """The backend of soccer's kernels: SOCCER3D_KERNELS if set ("numba" or "numpy"), else "numba" where
    numba is installed, else "numpy"."""
    chosen = os.environ.get("SOCCER3D_KERNELS", "")
    if chosen and chosen not in BACKENDS:
        raise ValueError(f"SOCCER3D_KERNELS must be 'numpy' or 'numba', got {chosen!r}")
    if chosen == "numpy":
        return "numpy"
    if _loaded() is None:
        if chosen == "numba":
            raise ImportError("SOCCER3D_KERNELS is 'numba', but numba is not installed (the fast extra)")
        return "numpy"
    return "numba"


def arg(a, dtype=float) -> np.ndarray:
    """`a` as a kernel takes it: C-contiguous and writable, of `dtype` (a copy only where needed), so that a
    kernel is compiled once, for the types `soccer.kernels.warm` gives it."""
    return np.require(a, dtype, ("C", "W"))


def kernels():
    """`soccer.kernels`, compiled or loaded from numba's cache, or None where the numpy references run."""
    return _loaded() if backend() == "numba" else None


@functools.cache
def _loaded():
    """`soccer.kernels`, warmed, once per process; None where numba is not installed (asked once)."""
    try:
        from . import kernels as module
    except ImportError:
        return None
    module.warm()
    return module


def load() -> str:
    """Load every compiled kernel a game uses now (the localization's and soccer's: numba's import and
    its cached machine code), rather than in a game's first cycle: numba loads the code through ctypes
    callbacks, which print and drop an exception raised in them, so a driver calls this where a Ctrl-C
    can wait. The localization's backend."""
    from localization.mcl import load_kernel

    backend()
    return load_kernel()
