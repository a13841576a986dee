"""Shots: how likely a full-power flat kick at a point of the goal mouth scores, from what the kicker
sees, by the paper's motion models. Beyond the paper (its agents shoot when no opponent stands within
1 m of the line to the goal's centre, which the keeper always does).

A shot scores when the kick's direction noise (Table 1) keeps it between the posts and no opponent
reaches its path before the ball does:

- the ball, kicked flat at full power, rolls by eq. (29): it covers s metres in
  t(s) = -tau_B ln(1 - s / D), D the distance at which it comes to rest (eqs. 18, 27); a point beyond D
  is never reached;
- an opponent reaches a point of the path, within its reach of the ball (the keeper's catch reach, a
  field player's kick reach), driving at full force from rest (eq. 11, `MotionModel.time_to_reach`);
- the two times are known to about one percept cycle (`TIME_SIGMA`: what an agent knows of the
  others is that old, and they react a cycle late at best), so an opponent fails to cut the shot with
  probability Phi(margin / TIME_SIGMA), its margin being the smallest lead of the ball over it along
  the path; opponents are taken as independent;
- the kick leaves in a direction with Gaussian noise of `direction_sigma` rad, so it stays between the
  posts with the probability of a normal across the goal line.

Only the opponents the kicker sees count: one it does not see is not in its chance.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ndtr

from localization.geometry import norm

from .motion import MotionModel

TIME_SIGMA = 0.2  # s: the uncertainty of the ball's lead over an opponent (one percept cycle)
PATH_POINTS = 24  # points of the shot's path at which the opponents' times are compared
AIMS = 9  # points across the goal mouth a shot may aim at


def aim_points(goal: np.ndarray, post: float, ball_radius: float, count: int = AIMS) -> np.ndarray:
    """Points (count, 2) on the goal line, from one post to the other a ball's radius inside each,
    relative to whatever `goal` (the goal's centre, (2,)) is relative to."""
    y = np.linspace(-(post - ball_radius), post - ball_radius, count)
    return goal + np.column_stack([np.zeros(count), y])


def shot_chances(
    model: MotionModel,
    ball: np.ndarray,
    aims: np.ndarray,
    goal: np.ndarray,
    post: float,
    opponents: np.ndarray,
    reach: np.ndarray,
    direction_sigma: float,
) -> np.ndarray:
    """P(goal) (M,) of a full-power flat kick of the ball at `ball` (2,) towards each of `aims`
    (M, 2), on the goal line through `goal` (its centre, (2,); the line runs along y) whose posts
    stand `post` from the centre; against the opponents at `opponents` (K, 2), each reaching the ball
    within `reach` (K,) m. All positions in one frame, the team frame's axes."""
    ball, aims, goal = (np.asarray(a, float) for a in (ball, aims, goal))
    opponents, reach = np.asarray(opponents, float).reshape(-1, 2), np.asarray(reach, float).reshape(-1)
    rest = model.kick_distance(100.0)
    line = aims - ball
    length = norm(line)  # (M,)
    # on target: the kick's direction noise, across the goal line
    cos = np.abs(line[:, 0]) / np.maximum(length, 1e-9)  # of the angle between the shot and the line's normal
    spread = np.maximum(length * direction_sigma / np.maximum(cos, 0.1), 1e-9)
    inside = post - model.ball_radius
    offset = aims[:, 1] - goal[1]
    on_target = ndtr((inside - offset) / spread) - ndtr((-inside - offset) / spread)
    arrives = length < rest
    if not len(opponents):
        return np.where(arrives, on_target, 0.0)
    # the ball's time to each point of its path (M, J), and the opponents' (K, M, J)
    s = length[:, None] * np.linspace(0.0, 1.0, PATH_POINTS)[None]
    t_ball = -model.tau_B * np.log1p(-np.minimum(s / rest, 1.0 - 1e-12))
    points = ball + (line / np.maximum(length, 1e-9)[:, None])[:, None] * s[..., None]  # (M, J, 2)
    gap = points[None] - opponents[:, None, None]  # (K, M, J, 2)
    dist = norm(gap)
    short = np.maximum(dist - reach[:, None, None], 0.0) / np.maximum(dist, 1e-9)
    target = opponents[:, None, None] + gap * short[..., None]  # where each must be to touch the ball
    t_opp = model.time_to_reach(np.broadcast_to(opponents[:, None, None], target.shape), np.zeros_like(target), target)
    margin = (t_opp - t_ball[None]).min(axis=2)  # (K, M): the ball's smallest lead over each
    passes = ndtr(margin / TIME_SIGMA).prod(axis=0)
    return np.where(arrives, on_target * passes, 0.0)
