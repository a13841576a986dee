"""The landmark map an agent builds from the first percept's GameInfo: 4 corner flags and 4 goal
posts, in the agent's team frame."""

from __future__ import annotations

import numpy as np

from ..protocol.percepts import GameInfo


def landmark_map(infos: tuple[GameInfo, ...]) -> tuple[tuple[str, ...], np.ndarray]:
    """Names (8,) and team-frame positions (A, 8, 3) of the landmarks, for each agent's GameInfo."""
    names, pos = infos[0].field().landmarks()
    maps = np.empty((len(infos), len(names), 3))
    for a, info in enumerate(infos):
        n, p = info.field().landmarks()
        if n != names:
            raise ValueError(f"agents disagree on the landmark names: {n} and {names}")
        maps[a] = p
        maps[a, :, :2] *= info.side.sign
    return names, maps
