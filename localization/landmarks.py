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


def sighting(polar, pan, tilt, sigma, angle_sigma=(0.0, 0.0)):
    """An object seen at `polar` (..., 3) by a camera at pan, tilt: the team-frame vector (..., 3) from
    the agent to it, and the covariance (..., 2, 2) of its ground-plane part, linearised from the
    vision noise. sigma: (relative distance, theta, phi) standard deviations of vision (Table 1);
    angle_sigma: those of the camera's own pan and tilt. Angles broadcast against polar[..., 0]."""
    rel = polar_to_team(polar, pan, tilt)
    s_d, s_theta, s_phi = sigma
    s_pan, s_tilt = (np.asarray(s, float) for s in angle_sigma)
    # along the line of sight u (from the distance and the elevation) and across it (from the
    # bearing): cov = radial u u^T + across (I - u u^T), with u = rel[:2] / h, h the horizontal distance
    rx, ry = rel[..., 0], rel[..., 1]
    h2 = np.maximum(rx * rx + ry * ry, 1e-12)
    s_across = s_theta**2 + s_pan**2
    across = h2 * s_across
    k = s_d**2 + rel[..., 2] ** 2 / h2 * (s_phi**2 + s_tilt**2) - s_across  # (radial - across) / h2
    cov = np.empty((*rx.shape, 2, 2))
    np.add(across, k * rx * rx, out=cov[..., 0, 0])
    np.multiply(k * rx, ry, out=cov[..., 0, 1])
    cov[..., 1, 0] = cov[..., 0, 1]
    np.add(across, k * ry * ry, out=cov[..., 1, 1])
    return rel, cov


def landmark_fixes(polar, seen, landmarks, pan, tilt, sigma, angle_sigma=(0.0, 0.0)):
    """The position each seen landmark implies and its covariance (the sighting's): positions
    (..., K, 2), covariances (..., K, 2, 2), NaN for unseen landmarks. pan, tilt and angle_sigma are
    per agent (...,): the camera's angles rotate and tilt every implied position alike."""
    rel, cov = sighting(
        polar,
        np.asarray(pan, float)[..., None],
        np.asarray(tilt, float)[..., None],
        sigma,
        tuple(np.asarray(s, float)[..., None] for s in angle_sigma),
    )
    seen = np.asarray(seen, bool)
    pos = np.where(seen[..., None], np.asarray(landmarks, float)[..., :2] - rel[..., :2], np.nan)
    return pos, np.where(seen[..., None, None], cov, np.nan)
