"""Kalman-filter sensor fusion (KFSF, paper section 4.4): several position measurements of one agent
fused by the Kalman filter's measurement update (eq. 45) with H = I, batched over agents.

Sequential updates K = P (P + R_k)^-1, x = x + K (z_k - x), P = (I - K) P, started from the first
measurement, end in the information-weighted mean: P^-1 = sum_k R_k^-1, x = P sum_k R_k^-1 z_k. That
closed form is what is computed here (2-D, with 2 x 2 inverses written out), over all agents and
landmarks at once; the tests check it against filterpy's sequential Kalman filter.
"""

from __future__ import annotations

import numpy as np

def inv2(m: np.ndarray) -> np.ndarray:
    """Inverses of 2 x 2 matrices (..., 2, 2)."""
    a, b, c, d = m[..., 0, 0], m[..., 0, 1], m[..., 1, 0], m[..., 1, 1]
    out = np.empty_like(m)
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = d, -b, -c, a
    return out / (a * d - b * c)[..., None, None]


def fuse(z: np.ndarray, R: np.ndarray, seen: np.ndarray):
    """Fuse the seen 2-D measurements z (A, K, 2) with covariances R (A, K, 2, 2): the result of
    sequential eq. (45) updates. Returns (x (A, 2), P (A, 2, 2)), NaN for agents that saw none.
    Written out over the 2 x 2 entries (R symmetric)."""
    a, b, d = (np.where(seen, R[..., i, j], v) for i, j, v in ((0, 0, 1.0), (0, 1, 0.0), (1, 1, 1.0)))  # unseen: I
    w = seen / (a * d - b * b)  # R_k^-1 = [[d, -b], [-b, a]] / det, nothing from unseen ones
    zx, zy = (np.where(seen, z[..., i], 0.0) for i in (0, 1))
    ia, ib, id_ = (d * w).sum(axis=1), (-b * w).sum(axis=1), (a * w).sum(axis=1)  # sum R_k^-1
    ux, uy = (w * (d * zx - b * zy)).sum(axis=1), (w * (a * zy - b * zx)).sum(axis=1)  # sum R_k^-1 z_k
    any_seen = seen.any(axis=1)
    det = np.where(any_seen, ia * id_ - ib * ib, np.nan)
    P = np.empty((len(det), 2, 2))
    P[:, 0, 0], P[:, 1, 1] = id_ / det, ia / det
    P[:, 0, 1] = P[:, 1, 0] = -ib / det
    x = np.empty((len(det), 2))
    x[:, 0], x[:, 1] = P[:, 0, 0] * ux + P[:, 0, 1] * uy, P[:, 1, 0] * ux + P[:, 1, 1] * uy
    return x, P
