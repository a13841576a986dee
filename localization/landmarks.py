"""Poses from single landmark observations: the basis of SampleLandmarkModel (paper section 4.4).

Plain arrays in, plain arrays out; no knowledge of the simulator. Frames: the agent's team frame.
"""

from __future__ import annotations

import numpy as np


def positions_from_landmarks(polar: np.ndarray, seen: np.ndarray, landmarks: np.ndarray, pan: float) -> np.ndarray:
    """The agent position each seen landmark implies: (K, 2), NaN for unseen ones.

    polar (K, 3): distance (m), theta (rad, minus pan) and phi (rad) of each landmark;
    landmarks (K, 2): their positions in the agent's team frame; pan: the camera pan (rad).
    """
    polar = np.asarray(polar, float)
    horiz = polar[:, 0] * np.cos(polar[:, 2])
    bearing = polar[:, 1] + pan
    rel = np.stack([horiz * np.cos(bearing), horiz * np.sin(bearing)], axis=1)
    out = np.asarray(landmarks, float)[:, :2] - rel
    out[~np.asarray(seen, bool)] = np.nan
    return out


def average_position(polar: np.ndarray, seen: np.ndarray, landmarks: np.ndarray, pan: float) -> np.ndarray:
    """The mean of the positions every seen landmark implies (the paper's "Average" strategy).
    Raises ValueError when no landmark is seen."""
    if not np.any(seen):
        raise ValueError("no landmark seen: the position cannot be computed from this observation")
    return np.nanmean(positions_from_landmarks(polar, seen, landmarks, pan), axis=0)
