"""The shot model (soccer.agent.shooting): its chances against the cases whose answers are known, and
its ball against the world."""

import math

import numpy as np
import pytest
from conftest import make_world
from scipy.special import ndtr

from soccer.agent.shooting import TIME_SIGMA, aim_points, shot_chances
from soccer.protocol.constants import DT, Noise
from soccer.tools.motion_experiment import model_of

GOAL = np.array([20.0, 0.0])
POST = 3.66
SIGMA = Noise().kick_direction_rad


def chances(model, ball, opponents=np.zeros((0, 2)), reach=()):
    aims = aim_points(GOAL, POST, model.ball_radius)
    return aims, shot_chances(model, np.asarray(ball, float), aims, GOAL, POST, opponents, np.asarray(reach), SIGMA)


@pytest.fixture(scope="module")
def model():
    return model_of(make_world(noise=Noise.off(), seed=2).config)


def test_an_open_goal_is_the_kicks_direction_noise_alone(model):
    """No opponent: the chance is the normal probability that the kick's direction keeps it between
    the posts, 1 for the middle from 10 m and one half for an aim a ball's radius inside a post."""
    aims, p = chances(model, GOAL - [10.0, 0.0])
    inside = POST - model.ball_radius
    along = aims[:, 0] - (GOAL[0] - 10.0)
    spread = np.hypot(along, aims[:, 1]) ** 2 * SIGMA / along  # the angle's noise, across the line at a slant
    assert p == pytest.approx(ndtr((inside - aims[:, 1]) / spread) - ndtr((-inside - aims[:, 1]) / spread), abs=1e-12)
    assert p[len(p) // 2] > 0.999 and p[0] == pytest.approx(0.5, abs=0.01)


def test_a_keeper_in_the_middle_stops_a_shot_at_it_and_the_corners_beat_it_from_close(model):
    keeper = np.array([[GOAL[0] - 1.0, 0.0]])
    _, near = chances(model, GOAL - [8.0, 0.0], keeper, [1.131])
    assert near[len(near) // 2] < 0.01 and max(near[0], near[-1]) > 0.3
    # from further the keeper has time to reach the corners as well
    best = [chances(model, GOAL - [d, 0.0], keeper, [1.131])[1].max() for d in (6.0, 10.0, 14.0, 18.0, 22.0)]
    assert best == sorted(best, reverse=True) and best[-1] < 0.05


def test_a_goal_beyond_a_full_kicks_roll_has_no_chance(model):
    d = model.kick_distance(100.0)
    assert chances(model, GOAL - [d + 0.5, 0.0])[1].max() == 0.0
    assert chances(model, GOAL - [d - 3.0, 0.0])[1].max() > 0.9  # open goal, the ball still rolling


def test_an_opponent_far_from_the_path_does_not_count_and_one_on_it_does(model):
    ball = GOAL - [10.0, 0.0]
    _, alone = chances(model, ball)
    _, far = chances(model, ball, np.array([[GOAL[0] - 5.0, 25.0]]), [0.4])
    _, on = chances(model, ball, np.array([[GOAL[0] - 5.0, 0.0]]), [0.4])
    assert far == pytest.approx(alone, abs=1e-9)
    # it touches the ball by 4.6 m of its path at once: the ball's lead is at most minus its time there
    lead = model.tau_B * math.log1p(-4.6 / model.kick_distance(100.0))
    assert on[len(on) // 2] <= ndtr(lead / TIME_SIGMA)


@pytest.mark.parametrize("distance", [8.0, 15.0])
def test_the_shots_ball_reaches_the_line_when_the_world_says(model, distance):
    """A full-power flat kick in the world crosses a line `distance` ahead within the kick phase
    (0.1 s, which eq. 29 from the kick's start leaves out) of the model's time."""
    w = make_world(noise=Noise.off(), seed=2)
    w.teleport([0], [[-math.sqrt(0.37**2 - 0.109**2), 0.0]], "test")
    w.set_ball((0.0, 0.0, 0.111))
    assert w.kick(np.array([True]), 0.0, 100.0)[0]
    x = [w.ball_pos[0]]
    w.step(300, recorder=lambda t, p, v: x.extend(p[:, 0, 0]))
    crossed = np.argmax(np.array(x) >= distance) * DT
    rest = model.kick_distance(100.0)
    assert -model.tau_B * math.log1p(-distance / rest) == pytest.approx(crossed, abs=model.kick_time)
