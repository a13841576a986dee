"""Kalman-filter sensor fusion (KFSF, paper section 4.4): several position measurements of one agent
fused by the Kalman filter's measurement update (eq. 45) with H = I, batched over agents.

Sequential updates K = P (P + R_k)^-1, x = x + K (z_k - x), P = (I - K) P, started from the first
measurement, end in the information-weighted mean: P^-1 = sum_k R_k^-1, x = P sum_k R_k^-1 z_k. That
closed form is what is computed here (2-D, with 2 x 2 inverses written out), over all agents and
landmarks at once; the tests check it against filterpy's sequential Kalman filter.
"""

from __future__ import annotations

import numpy as np

_EYE = np.eye(2)


def inv2(m: np.ndarray) -> np.ndarray:
    """Inverses of 2 x 2 matrices (..., 2, 2)."""
    a, b, c, d = m[..., 0, 0], m[..., 0, 1], m[..., 1, 0], m[..., 1, 1]
    out = np.empty_like(m)
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = d, -b, -c, a
    return out / (a * d - b * c)[..., None, None]


def fuse(z: np.ndarray, R: np.ndarray, seen: np.ndarray):
    """Fuse the seen 2-D measurements z (A, K, 2) with covariances R (A, K, 2, 2): the result of
    sequential eq. (45) updates. Returns (x (A, 2), P (A, 2, 2)), NaN for agents that saw none."""
    s = seen[..., None, None]
    info = inv2(np.where(s, R, _EYE)) * s  # R_k^-1, nothing from unseen ones
    weighted = (info @ np.where(s[..., 0], z, 0.0)[..., None]).sum(axis=1)  # (A, 2, 1): sum R_k^-1 z_k
    any_seen = seen.any(axis=1)[:, None, None]
    P = inv2(np.where(any_seen, info.sum(axis=1), _EYE))
    return np.where(any_seen[..., 0], (P @ weighted)[..., 0], np.nan), np.where(any_seen, P, np.nan)
