"""Pass evaluation on the agent side (paper section 5): the five attributes of a pass, for every
team-mate x opponent pair at once, and the receiver choice of eq. (56). The classifiers are in
`decision/`; this module only computes what they are given, from what the passer sees.

Attributes (m, rad), all from the passer's relative view in its team frame:
- d_AB: passer to ball; d_AT: passer to team-mate; d_AO: passer to opponent;
- theta: the alignment angle, between the passer's line to the ball and the ball's line to the
  team-mate (0: the ball already lies on the line of the pass; a kick goes from agent to ball);
- alpha: the angle at the ball between the team-mate and the opponent.
"""

from __future__ import annotations

import numpy as np

from decision.fuzzy import Partition
from localization.geometry import dot, norm

FEATURES = ("d_AB", "d_AT", "d_AO", "theta", "alpha")
LANE_FEATURES = ("corridor", "lane_gap")  # beyond the paper: of the lane of the pass (`pass_lanes`)
CORRIDOR = 2.0  # m either side of a pass's segment in which an opponent stands in its lane
LANE_CAP = 20.0  # m: a lane_gap beyond this (or no opponent in sight) counts as this
DISTANCE = ("short", "medium", "long")
ANGLE = ("closed", "medium", "wide")

# The hand-set fuzzy sets (the paper's Figure 7 is not in its text; these follow the scenario's
# ranges: d_AB in [0.4, 2] m, d_AT and d_AO up to about 20 m, alpha in [0, 30] degrees in training).
HAND_PARTITIONS = (
    Partition.three("d_AB", DISTANCE, (0.6, 0.9, 1.4, 1.8)),
    Partition.three("d_AT", DISTANCE, (4.0, 8.0, 12.0, 18.0)),
    Partition.three("d_AO", DISTANCE, (4.0, 8.0, 12.0, 18.0)),
    Partition.three("theta", ANGLE, np.radians([20.0, 45.0, 90.0, 135.0])),
    Partition.three("alpha", ANGLE, np.radians([5.0, 10.0, 15.0, 25.0])),
)
# the lane attributes' hand-set sets: no opponent, one or several in the corridor; the nearest one at the
# lane's edge (a player's reach), within a few metres, or far
LANE_PARTITIONS = (
    Partition.three("corridor", ("none", "one", "several"), (0.0, 1.0, 1.0, 2.0)),
    Partition.three("lane_gap", DISTANCE, (1.0, 2.0, 4.0, 8.0)),
)


def _angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The angle in [0, pi] between vectors u and v (..., 2)."""
    cross = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    return np.abs(np.arctan2(cross, dot(u, v)))


def pass_features(ball, mates, opponents) -> np.ndarray:
    """The attributes (A, T, O, 5) of passing to each team-mate against each opponent, for A passers:
    ball (A, 2), mates (A, T, 2) and opponents (A, O, 2) relative to each passer (NaN if unseen)."""
    ball = np.asarray(ball, float)[:, None, None, :]  # (A, 1, 1, 2)
    t = np.asarray(mates, float)[:, :, None, :]  # (A, T, 1, 2)
    o = np.asarray(opponents, float)[:, None, :, :]  # (A, 1, O, 2)
    shape = np.broadcast_shapes(ball.shape[:-1], t.shape[:-1], o.shape[:-1])
    d_ab = np.broadcast_to(norm(ball), shape)
    d_at = np.broadcast_to(norm(t), shape)
    d_ao = np.broadcast_to(norm(o), shape)
    theta = np.broadcast_to(_angle(ball, t - ball), shape)
    alpha = _angle(t - ball, o - ball)
    return np.stack([d_ab, d_at, d_ao, theta, alpha], axis=-1)


def pass_lanes(ball, mates, opponents) -> np.ndarray:
    """Attributes of each pass's lane beyond the paper's five (A, T, 2), for A passers: the number of
    opponents within CORRIDOR of the segment from the ball to the team-mate ("corridor"), and the least
    distance of an opponent from that segment, at most LANE_CAP ("lane_gap"). Positions as for
    `pass_features` (NaN: unseen; an unseen opponent does not count)."""
    ball = np.asarray(ball, float)[:, None, None, :]  # (A, 1, 1, 2)
    t = np.asarray(mates, float)[:, :, None, :] - ball  # (A, T, 1, 2) the pass
    o = np.asarray(opponents, float)[:, None, :, :] - ball  # (A, 1, O, 2)
    along = np.clip(dot(o, t) / np.maximum(dot(t, t), 1e-12), 0.0, 1.0)
    gap = norm(o - along[..., None] * t)  # (A, T, O), NaN for unseen opponents
    gap = np.where(np.isfinite(gap), gap, np.inf)  # an unseen opponent: in no lane
    corridor = (gap <= CORRIDOR).sum(axis=-1)
    lane_gap = np.minimum(gap.min(axis=-1, initial=np.inf), LANE_CAP)
    return np.stack([corridor.astype(float), lane_gap], axis=-1)


def choose_receiver(p_success, mate_ok=None, opponent_ok=None) -> np.ndarray:
    """Eq. (56): argmax over team-mates of the min over opponents of P(SUCCESS) (A, T, O); unusable
    team-mates (mate_ok (A, T) false) are never chosen, unseen opponents (opponent_ok (A, O) false)
    do not count. -1 for a passer with no usable team-mate."""
    p = np.asarray(p_success, float)
    if opponent_ok is not None:
        p = np.where(np.asarray(opponent_ok, bool)[:, None, :], p, np.inf)
    worst = p.min(axis=2)  # (A, T); inf where no opponent counts: any pass is safe
    worst = np.where(np.isinf(worst), 1.0, worst)
    if mate_ok is not None:
        worst = np.where(np.asarray(mate_ok, bool), worst, -np.inf)
    best = np.argmax(worst, axis=1)
    return np.where(np.isfinite(worst).any(axis=1) & (worst.max(axis=1) > -np.inf), best, -1)
