"""Self-tracking from commands: camera angles and velocity against the world."""

import math

import numpy as np
import pytest
from conftest import make_game

from soccer.agent.motion import MotionModel
from soccer.agent.tracking import SelfTracker
from soccer.protocol.actions import Action, Actions
from soccer.protocol.constants import Noise


def test_pan_tilt_and_velocity_follow_the_commands_and_reset_on_agent_state_and_teleport():
    game = make_game(left=2, right=0, noise=Noise(), seed=3, refereed=False)
    first = game.reset()
    tracker = SelfTracker(2, MotionModel.from_info(first.info[0]))
    tracker.observe(first)
    w = game.world
    commands = [
        Action(drive=(100.0, 0.0, 0.0), pantilt=(math.radians(120.0), math.radians(4.0))),
        Action(drive=(0.0, -60.0, 0.0), pantilt=(math.radians(-30.0), math.radians(-25.0))),
    ]
    for k in range(12):
        acts = Actions.of(commands if k < 3 else [None, None])
        percepts = game.step(acts).percepts
        tracker.commanded(acts)
        tracker.observe(percepts)
        # the clamped commands, within the pantilt noise (0.25 degrees per command, 3 commands); AgentState
        # (the 10th percept) resets to the reported, rounded angles
        tol = math.radians(0.5) if percepts.agent_state else 3 * math.radians(0.25) * 3
        assert np.abs(tracker.pan_tilt - w.pan_tilt).max() < tol
        # eq. (10) under the drive, which persists; drive noise is 0.5 %
        assert tracker.vel == pytest.approx(w.player_vel[:, :2], rel=0.02, abs=1e-6)
    assert np.degrees(tracker.pan_tilt[0]) == pytest.approx([180.0, 10.0], abs=0.6)  # clamped to the limits
    w.teleport([0], [[5.0, 5.0]], "test")
    tracker.observe(game.step(Actions.none(2)).percepts)
    assert np.all(tracker.vel[0] == 0) and np.any(tracker.vel[1] != 0)
