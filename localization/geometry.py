"""The one geometry of polar vision: (distance, theta, phi) <-> team-frame vectors, with pan and tilt.

A vision percept gives each object's distance d between centres, theta = its horizontal angle in the
agent's team frame minus the camera pan (normalised to (-pi, pi]), and phi = its elevation angle minus
the camera tilt (docs/protocol.md section 5). The simulator computes vision with `team_to_polar`; agents
and the localizer invert it with `polar_to_team`. Numpy only, any leading shape; radians and metres.
"""

from __future__ import annotations

import numpy as np


def dot(u, v) -> np.ndarray:
    """Dot products over the last axis of vectors (..., 2 or 3), the products' components added in
    order: the same numbers as np.sum(u * v, axis=-1), whose reduction over so short an axis is several
    times slower."""
    p = np.multiply(u, v, dtype=float)
    out = p[..., 0]
    for k in range(1, p.shape[-1]):
        out = out + p[..., k]
    return out


def norm(v) -> np.ndarray:
    """Euclidean lengths over the last axis (the same numbers as np.linalg.norm(v, axis=-1))."""
    return np.sqrt(dot(v, v))


def unit(v) -> np.ndarray:
    """Unit vectors along v (..., 2 or 3); zero for (near) zero vectors."""
    v = np.asarray(v, float)
    n = norm(v)[..., None]
    return np.where(n > 1e-12, v / np.maximum(n, 1e-300), 0.0)


def nan_to_zero(x) -> np.ndarray:
    """x with NaN (unknown) entries as 0: np.nan_to_num for arrays without infinities, ten times faster
    on the small arrays of a cycle."""
    x = np.asarray(x, float)
    return np.where(np.isnan(x), 0.0, x)


def wrap(a):
    """Angles to (-pi, pi] (those already there unchanged, bit for bit)."""
    a = np.asarray(a, float)
    return a - (2 * np.pi) * np.ceil((a - np.pi) * (1 / (2 * np.pi)))


def team_to_polar(rel, pan=0.0, tilt=0.0) -> np.ndarray:
    """(..., 3) polar (d, theta, phi) of team-frame vectors `rel` (..., 3) from the agent's centre to
    objects, seen by a camera at `pan`, `tilt` (broadcast against rel[..., 0])."""
    rel = np.asarray(rel, float)
    x, y, z = rel[..., 0], rel[..., 1], rel[..., 2]
    h2 = x * x + y * y  # np.hypot is several times slower, and field distances cannot overflow
    out = np.empty((*np.broadcast(x, pan, tilt).shape, 3))
    np.sqrt(h2 + z * z, out=out[..., 0])
    out[..., 1] = wrap(np.arctan2(y, x) - pan)
    np.subtract(np.arctan2(z, np.sqrt(h2)), tilt, out=out[..., 2])
    return out


def polar_to_team(polar, pan=0.0, tilt=0.0) -> np.ndarray:
    """(..., 3) team-frame vectors from the agent's centre to objects seen at `polar` (..., 3) by a
    camera at `pan`, `tilt`: the inverse of `team_to_polar`."""
    polar = np.asarray(polar, float)
    d = polar[..., 0]
    azimuth = polar[..., 1] + pan
    elevation = polar[..., 2] + tilt
    out = np.empty((*np.broadcast(d, azimuth, elevation).shape, 3))
    h = d * np.cos(elevation)
    np.multiply(h, np.cos(azimuth), out=out[..., 0])
    np.multiply(h, np.sin(azimuth), out=out[..., 1])
    np.multiply(d, np.sin(elevation), out=out[..., 2])
    return out
