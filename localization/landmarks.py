"""Agent positions from landmark observations: the basis of SampleLandmarkModel (paper section 4.4).

Plain arrays in, plain arrays out; no knowledge of the simulator. Frames: the agent's team frame.
Shapes: any leading batch (...) of agents, K landmarks.
"""

from __future__ import annotations

import numpy as np

from .geometry import polar_to_team


def positions_from_landmarks(polar, seen, landmarks, pan, tilt=0.0) -> np.ndarray:
    """The agent position each seen landmark implies: (..., K, 2), NaN for unseen ones.

    polar (..., K, 3): vision of each landmark; seen (..., K); landmarks (K, 3) or (..., K, 3): their
    positions in the agent's team frame; pan, tilt (...,): the camera angles (rad).
    """
    pan = np.asarray(pan, float)[..., None]
    tilt = np.asarray(tilt, float)[..., None]
    rel = polar_to_team(polar, pan, tilt)
    out = np.asarray(landmarks, float)[..., :2] - rel[..., :2]
    return np.where(np.asarray(seen, bool)[..., None], out, np.nan)


def average_position(polar, seen, landmarks, pan, tilt=0.0) -> np.ndarray:
    """The mean (..., 2) of the positions every seen landmark implies (the paper's "Average"
    strategy). Raises ValueError when an agent sees no landmark."""
    seen = np.asarray(seen, bool)
    if not seen.any(axis=-1).all():
        raise ValueError("no landmark seen: the position cannot be computed from this observation")
    return np.nanmean(positions_from_landmarks(polar, seen, landmarks, pan, tilt), axis=-2)
