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
    sequential eq. (45) updates. Returns (x (A, 2), P (A, 2, 2)), NaN for agents that saw none."""
    rows, cols = np.nonzero(seen)
    return fuse_pairs(z[rows, cols], R[rows, cols], rows, len(seen))


def fuse_pairs(z: np.ndarray, R: np.ndarray, rows: np.ndarray, agents: int):
    """`fuse` of measurements listed as pairs: z (S, 2) and R (S, 2, 2) of the agents `rows` (S,),
    in ascending order, of `agents`. Written out over the 2 x 2 entries (R symmetric)."""
    a, b, d = R[:, 0, 0], R[:, 0, 1], R[:, 1, 1]
    w = 1.0 / (a * d - b * b)
    terms = np.empty((len(rows), 5))  # R_k^-1 = [[d, -b], [-b, a]] / det, and R_k^-1 z_k
    np.multiply(d, w, out=terms[:, 0])
    np.multiply(-b, w, out=terms[:, 1])
    np.multiply(a, w, out=terms[:, 2])
    terms[:, 3] = terms[:, 0] * z[:, 0] + terms[:, 1] * z[:, 1]
    terms[:, 4] = terms[:, 1] * z[:, 0] + terms[:, 2] * z[:, 1]
    sums = np.full((agents, 5), np.nan)  # NaN for agents without a measurement
    if len(rows):
        starts = np.flatnonzero(np.diff(rows, prepend=-1))
        sums[rows[starts]] = np.add.reduceat(terms, starts, axis=0)
    ia, ib, id_, ux, uy = sums.T
    det = ia * id_ - ib * ib
    P = np.empty((agents, 2, 2))
    P[:, 0, 0], P[:, 1, 1] = id_ / det, ia / det
    P[:, 0, 1] = P[:, 1, 0] = -ib / det
    x = np.empty((agents, 2))
    x[:, 0], x[:, 1] = P[:, 0, 0] * ux + P[:, 0, 1] * uy, P[:, 1, 0] * ux + P[:, 1, 1] * uy
    return x, P
