"""The formation the chasers and the paper's team beam to before kick-off: a team-frame place per shirt
number, scaled to the field GameInfo describes."""

from __future__ import annotations

import numpy as np

from ..protocol.percepts import Percepts

# team-frame formation places by unum (x as a fraction of the half length, y of the half width)
FORMATION = np.array(
    [
        [-0.95, 0.0],
        [-0.7, -0.6],
        [-0.7, -0.2],
        [-0.7, 0.2],
        [-0.7, 0.6],
        [-0.4, -0.5],
        [-0.4, -0.15],
        [-0.4, 0.15],
        [-0.4, 0.5],
        [-0.15, -0.2],
        [-0.15, 0.2],
    ]
)


def formation_places(percepts: Percepts) -> np.ndarray:
    """Team-frame formation places (A, 2) of the agents, from their GameInfo (unum, field size)."""
    info = percepts.info
    unum = np.array([g.unum for g in info])
    size = np.array([[g.field_length / 2, g.field_width / 2] for g in info])
    return FORMATION[unum - 1] * size
