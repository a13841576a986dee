"""The agent side of passing: the five attributes, the receiver choice of eq. (56), the ball tracker."""

import math

import numpy as np
import pytest

from localization.geometry import team_to_polar
from soccer.agent.ball import BallTracker
from soccer.agent.motion import MotionModel
from soccer.agent.passing import LANE_CAP, choose_receiver, pass_features, pass_lanes
from soccer.protocol.constants import Noise


def test_pass_features_by_hand_for_every_pair_at_once():
    ball = np.array([[1.0, 0.0]])
    mates = np.array([[[5.0, 0.0], [1.0, 4.0]]])  # on the line of the pass; square to it
    opponents = np.array([[[5.0, 3.0], [-3.0, 0.0], [np.nan, np.nan]]])
    f = pass_features(ball, mates, opponents)
    assert f.shape == (1, 2, 3, 5)
    d_ab, d_at, d_ao, theta, alpha = np.moveaxis(f, -1, 0)
    assert d_ab[0, 0, 0] == 1.0 and d_at[0, :, 0] == pytest.approx([5.0, math.hypot(1, 4)])
    assert d_ao[0, 0, :2] == pytest.approx([math.hypot(5, 3), 3.0])
    assert theta[0, :, 0] == pytest.approx([0.0, math.pi / 2])  # the ball on the line; a square pass
    assert alpha[0, 0, 0] == pytest.approx(math.atan2(3, 4))  # at the ball: (4, 0) against (4, 3)
    assert alpha[0, 0, 1] == pytest.approx(math.pi)  # the opponent behind the ball
    assert alpha[0, 1, 0] == pytest.approx(math.pi / 2 - math.atan2(3, 4))  # (0, 4) against (4, 3)
    assert np.isnan(f[0, :, 2][:, [2, 4]]).all()  # an unseen opponent: NaN where it counts
    assert np.isfinite(f[0, :, 2][:, [0, 1, 3]]).all()


def test_the_lane_attributes_by_hand():
    """A pass from the ball at (0.5, 0) to a team-mate at (10, 0) and another to one at (0, 10), three
    opponents: at (5, 1) (1 m from the first lane), unseen, and at (9, -3) (3 m from it)."""
    ball = np.array([[0.5, 0.0]])
    mates = np.array([[[10.0, 0.0], [0.0, 10.0]]])
    opponents = np.array([[[5.0, 1.0], [np.nan, np.nan], [9.0, -3.0]]])
    lanes = pass_lanes(ball, mates, opponents)[0]
    assert lanes[0].tolist() == [1.0, 1.0]  # one within 2 m, the nearest 1 m off
    # the second lane: from (0.5, 0) to (0, 10); (5, 1) is nearest, off the segment's side
    u = np.array([-0.5, 10.0]) / np.linalg.norm([-0.5, 10.0])
    off = np.array([4.5, 1.0])
    assert lanes[1, 0] == 0.0 and lanes[1, 1] == pytest.approx(np.linalg.norm(off - (off @ u) * u))
    assert pass_lanes(ball, mates, np.full((1, 0, 2), np.nan))[0].tolist() == [[0.0, LANE_CAP]] * 2  # none seen


def test_the_receiver_is_the_best_worst_case_of_eq_56():
    p = np.array(
        [
            [
                [0.9, 0.2, 0.8],  # a good pass but one opponent is close: worst 0.2
                [0.6, 0.7, 0.65],  # worst 0.6: the choice
                [0.95, 0.5, 0.9],
            ]
        ]
    )
    assert choose_receiver(p).tolist() == [1]
    assert choose_receiver(p, opponent_ok=np.array([[True, False, True]])).tolist() == [2]  # 0.9 then
    assert choose_receiver(p, mate_ok=np.array([[True, False, False]])).tolist() == [0]
    assert choose_receiver(p, mate_ok=np.zeros((1, 3), bool)).tolist() == [-1]
    # with no opponent in sight every pass is safe: the first usable team-mate
    assert choose_receiver(p, np.array([[False, True, True]]), np.zeros((1, 3), bool)).tolist() == [1]
    batch = np.stack([p[0], p[0][::-1]])
    assert choose_receiver(batch).tolist() == [1, 1]


def _sightings(rng, truth, observer, noise):
    """Vision's polar readings of the ball (the server's noise: relative distance, two angles)."""
    polar = team_to_polar(np.column_stack([truth - observer, np.full(len(truth), -0.4)]))
    s_d, s_t, s_p = noise.vision_sigma
    return polar * np.column_stack(
        [1 + s_d * rng.standard_normal(len(truth)), np.ones(len(truth)), np.ones(len(truth))]
    ) + np.column_stack(
        [np.zeros(len(truth)), s_t * rng.standard_normal(len(truth)), s_p * rng.standard_normal(len(truth))]
    )


def test_the_ball_tracker_is_consistent_on_a_rolling_ball():
    """Many agents watch a ball rolling under drag (eq. 29); the normalised error of position and
    velocity (NEES, 4 degrees of freedom) averaged over them stays within what its covariance claims:
    mean NEES <= 4 + 3 sd, sd = sqrt(2 * 4 / N). The filter's process noise makes it conservative."""
    rng = np.random.default_rng(3)
    model, noise, n = MotionModel(ball_mass=0.43), Noise(), 400
    observer = rng.uniform(-5, 5, (n, 2))
    pos, vel = np.zeros((n, 2)), np.column_stack([rng.uniform(2, 6, n), rng.uniform(-2, 2, n)])
    tracker = BallTracker(n, model, noise)
    dt, e = model.cycle, math.exp(-model.cycle / model.tau_B)
    nees = []
    for k in range(100):
        seen = np.ones(n, bool)
        tracker.observe(_sightings(rng, pos, observer, noise), seen, observer, np.zeros(n), np.zeros(n))
        if k == 0:
            assert tracker.known.all() and (tracker.velocity == 0).all()  # a first sighting: speed unknown
        err = np.column_stack([tracker.position - pos, tracker.velocity - vel])
        if k >= 20:
            nees.append(np.einsum("ai,aij,aj->a", err, np.linalg.inv(tracker.P), err).mean())
        tracker.predict(dt)
        pos, vel = pos + model.tau_B * (1 - e) * vel, vel * e
    assert np.mean(nees) <= 4 + 3 * math.sqrt(8 / n)
    assert np.abs(tracker.velocity - vel).max() < 0.5


def test_a_kick_restarts_the_tracker_and_it_follows():
    rng = np.random.default_rng(4)
    model, noise, n = MotionModel(ball_mass=0.43), Noise(), 50
    observer = np.zeros((n, 2))
    tracker = BallTracker(n, model, noise)
    pos = np.tile([3.0, 0.0], (n, 1))
    for _ in range(20):  # the ball lies still
        tracker.observe(_sightings(rng, pos, observer, noise), np.ones(n, bool), observer, np.zeros(n), np.zeros(n))
        tracker.predict(model.cycle)
    assert np.abs(tracker.velocity).max() < 0.3
    vel = np.tile([0.0, 8.0], (n, 1))  # kicked sideways
    e = math.exp(-model.cycle / model.tau_B)
    for _ in range(6):
        pos, vel = pos + model.tau_B * (1 - e) * vel, vel * e
        tracker.observe(_sightings(rng, pos, observer, noise), np.ones(n, bool), observer, np.zeros(n), np.zeros(n))
        tracker.predict(model.cycle)
    assert np.median(np.abs(tracker.velocity[:, 1] - vel[:, 1])) < 1.0
    unseen = BallTracker(2, model, noise)
    unseen.observe(np.zeros((2, 3)), np.zeros(2, bool), np.zeros((2, 2)), np.zeros(2), np.zeros(2))
    assert not unseen.known.any()
