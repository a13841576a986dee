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


def _child(entropy, spawn_key: tuple, name: str, index) -> np.random.Generator:
    """The generator of the child `name` (and `index`) of the seed sequence (entropy, spawn_key)."""
    key = (*spawn_key, zlib.crc32(name.encode()), *(int(i) for i in index))
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(entropy, spawn_key=key)))


def stream(seed: int, name: str, *index: int) -> np.random.Generator:
    """The generator of stream `name` (and `index`) of a seed."""
    return _child(check_seed(seed), (), name, index)


def player_streams(rng, infos, name: str) -> list[np.random.Generator]:
    """One generator per player of `infos` (each a GameInfo: side and unum), for purpose `name`: the child
    of `rng`'s seed (or, for a pair, of the player's side's) keyed by the name, the side and the unum. A
    player's stream depends on its team's seed and who it is only, not on the other agents a policy plays,
    so that one agent alone (a `soccer agent` process) draws what it draws as one of a team of 11."""
    rngs = (rng, rng) if isinstance(rng, np.random.Generator) else tuple(rng)
    out = []
    for g in infos:
        seq = rngs[int(g.side)].bit_generator.seed_seq
        if not isinstance(seq, np.random.SeedSequence):
            raise ValueError(f"a policy's random stream must be made from a seed, got {rngs[int(g.side)]!r}")
        out.append(_child(seq.entropy, seq.spawn_key, name, (g.side, g.unum)))
    return out
