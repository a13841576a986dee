"""Named random streams. Every subsystem and every agent draws from its own child of
`numpy.random.SeedSequence(seed)`, keyed by name (and index), so that switching one noise source off,
or adding a stream, leaves every other draw unchanged: experiments compare variants with common
random numbers, and the same seed still gives the same game.

Streams of the simulator: "drive", "kick", "pantilt", "catch", "vision", "referee"; agents: "agent"
with the agent's index. (The per-game draws of field size and ball mass have a stream of their own,
`GameConfig.draw`.)
"""

from __future__ import annotations

import zlib

import numpy as np


def check_seed(seed) -> int:
    """`seed` if it is a non-negative integer (bools and floats are refused), else ValueError."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return int(seed)


def stream(seed: int, name: str, *index: int) -> np.random.Generator:
    """The generator of stream `name` (and `index`) of a seed."""
    key = (zlib.crc32(name.encode()),) + tuple(int(i) for i in index)
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(check_seed(seed), spawn_key=key)))
