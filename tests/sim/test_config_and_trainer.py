"""Valid ranges of the configuration, and the trainer's placements: refused outside the walls or
inside another body, with nothing changed."""

import dataclasses

import numpy as np
import pytest
from conftest import make_world

from soccer.protocol.constants import Coefficients, Noise, ranges
from soccer.protocol.field import Field
from soccer.sim.config import Bodies, Contact, GameConfig, Rules, Timing

R_A, R_B = 0.22, 0.111


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: GameConfig.draw(seed=1.5), "seed must be a non-negative integer, got 1.5"),
        (lambda: GameConfig.draw(seed="3"), "seed must be a non-negative integer, got '3'"),
        (lambda: GameConfig.draw(seed=-1), "seed must be a non-negative integer, got -1"),
        (lambda: GameConfig.draw(seed=True), "seed must be a non-negative integer, got True"),
        (lambda: GameConfig.draw(0, ball_mass=1e-3), "game ball_mass must be in \\[0.2, 2\\] kg, got 0.001"),
        (lambda: Field(length=105, width=8), "field width must be in \\[45, 90\\] m, got 8"),
        (lambda: Field(goal_area_depth=8.0, penalty_depth=6.0), "the goal area must lie inside the penalty area"),
        (lambda: Field(penalty_half_width=30.0, width=50.0), "penalty area \\(60 m wide\\) needs a field width"),
        (lambda: Field(wall_height=5.0), "field wall_height must be in \\[6, 100\\] m, got 5"),
        (lambda: Coefficients(F_kmax=-1.0), "coefficient F_kmax must be in \\[1, 500\\] N, got -1"),
        (lambda: Noise(drive=float("nan")), "noise drive must be finite, got nan"),
        (lambda: Noise(vision_theta_deg=-0.1), "noise vision_theta_deg must be in \\[0, 10\\] deg, got -0.1"),
        (lambda: Timing(steps_per_percept=2.5), "timing steps_per_percept must be an integer in \\[1, 100\\]"),
        (lambda: Timing(halves=0), "timing halves must be in \\[1, 10\\], got 0"),
        (lambda: Contact(substeps=2), "contact substeps must be in \\[5, 50\\], got 2"),
        (lambda: Rules(clear_to=(5.0, 6.0)), "rules clear_to must be in \\[9.15, 30\\] m, got 5"),
        (lambda: Bodies(ball_radius=0.0), "bodies ball_radius must be in \\[0.05, 0.3\\] m, got 0"),
        (
            lambda: GameConfig(coefficients=Coefficients(F_dmax=2000.0, xi_A=10.0)),
            "top speed .* exceeds agent_max_speed",
        ),
        (
            lambda: GameConfig(ball_mass=0.2, coefficients=Coefficients(F_kmax=100.0)),
            "a full kick would send the ball at",
        ),
        (lambda: GameConfig(noise="off"), "noise must be a Noise, got 'off'"),
    ],
)
def test_every_configuration_value_has_a_range(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_ranges_are_listed_for_every_number():
    for cls in (Field, Coefficients, Noise, Bodies, Timing, Contact, Rules):
        fields = {f.name for f in dataclasses.fields(cls) if f.type in ("float", "int")}
        listed = {name for name, default, lo, hi, unit in ranges(cls) if lo <= default <= hi}
        assert fields - listed <= {"clear_to"}, (cls.__name__, fields - listed)


@pytest.mark.parametrize(
    "pos, message",
    [
        ((0.0, 0.0, 0.0), "on or above the ground"),
        ((5.0, 5.0, -1.0), "on or above the ground"),
        ((5.0, 5.0, 45.0), "inside the walls"),
        ((80.0, 0.0, 0.111), "inside the walls"),
        ((-51.5, -15.0, 0.111), "inside another body \\(.*left_1/body"),
        ((52.54, 3.7, 1.0), "inside another body \\(.*post_1_r"),
    ],
)
def test_the_ball_cannot_be_placed_in_the_ground_over_the_walls_or_inside_a_body(pos, message):
    w = make_world(left=1, right=0, noise=Noise.off())
    before = w.data.qpos.copy(), w.data.qvel.copy()
    with pytest.raises(ValueError, match=message):
        w.set_ball(pos)
    assert np.array_equal(before[0], w.data.qpos) and np.array_equal(before[1], w.data.qvel)


@pytest.mark.parametrize(
    "positions, message",
    [
        ([[1e6, 0.0]], "inside the walls"),
        ([[0.0, 0.0]], "inside another body \\(ball/ball and left_1/body"),
        ([[-48.0, 0.0]], "inside another body \\(.*left_2/body"),
        ([[52.8, 3.7]], "inside another body \\(.*(post_1_r|side_net_1_r)"),
    ],
)
def test_players_cannot_be_teleported_outside_the_walls_or_inside_a_body(positions, message):
    w = make_world(left=2, right=0, noise=Noise.off())
    w.teleport([1], [[-48.0, 0.0]], "test")
    before = w.data.qpos.copy()
    with pytest.raises(ValueError, match=message):
        w.teleport([0], positions, "test")
    assert np.array_equal(before, w.data.qpos) and len(w.teleports) == 1
