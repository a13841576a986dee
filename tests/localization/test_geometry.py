"""The one polar geometry, with pan and tilt, against the world's own vision."""

import math

import numpy as np
import pytest
from conftest import make_game

from localization.geometry import polar_to_team, team_to_polar, wrap
from localization.landmarks import average_position, positions_from_landmarks
from soccer.agent.landmarks import landmark_map
from soccer.protocol.constants import Noise


def test_polar_and_team_frame_are_inverse():
    rng = np.random.default_rng(0)
    rel = rng.uniform(-50, 50, (1000, 3))
    pan, tilt = rng.uniform(-math.pi, math.pi, 1000), rng.uniform(-0.17, 0.17, 1000)
    polar = team_to_polar(rel, pan, tilt)
    assert np.all(np.abs(polar[:, 1]) <= math.pi)
    assert polar_to_team(polar, pan, tilt) == pytest.approx(rel, abs=1e-9)
    assert wrap(np.array([math.pi, -math.pi, 3 * math.pi + 0.1])) == pytest.approx([math.pi, math.pi, -math.pi + 0.1])


@pytest.mark.parametrize("side", [0, 1])
@pytest.mark.parametrize("pan_deg, tilt_deg", [(0.0, 0.0), (35.0, 10.0), (-120.0, -7.0)])
def test_landmarks_seen_with_pan_and_tilt_give_the_true_position(side, pan_deg, tilt_deg):
    game = make_game(left=1, right=1, noise=Noise.off(), refereed=False)
    first = game.reset()
    agent = side
    w = game.world
    w.teleport([0, 1], [[-20.0, 6.0], [15.0, -9.0]], "test")
    pan_tilt = np.radians([pan_deg, tilt_deg])
    w.pan_tilt[agent] = pan_tilt
    p = game.perception.sense(
        0.0, "PlayOn", 1, w.player_pos, w.ball_pos, w.pan_tilt, w.battery, np.zeros(game.n_agents, dtype=bool)
    )
    names, maps = landmark_map(first.info)
    k = [p.objects.index(n) for n in names]
    seen = p.seen[agent, k]
    assert seen.sum() >= 2
    implied = positions_from_landmarks(p.vision[agent, k], seen, maps[agent], *pan_tilt)
    truth = w.player_pos[agent, :2] * w.team_sign[agent]
    # percepts carry 6 significant digits (the server's text): d, theta and phi each within 5e-6 of
    # themselves, which moves a fix by at most d 5e-6 (1 + |theta| + |phi|)
    d, theta, phi = p.vision[agent, k][seen].T
    tol = 5e-6 * d * (1 + np.abs(theta) + np.abs(phi)) + 1e-9
    assert np.all(np.linalg.norm(implied[seen] - truth, axis=1) <= tol)
    assert average_position(p.vision[agent, k], seen, maps[agent], *pan_tilt) == pytest.approx(truth, abs=tol.max())
    if tilt_deg:
        # ignoring the tilt (d cos(phi)) misplaces the agent by d |cos(phi) - cos(phi + tilt)|: 0.8 m
        # for a landmark 50 m away at 10 degrees
        flat = positions_from_landmarks(p.vision[agent, k], seen, maps[agent], pan_tilt[0], 0.0)
        d, phi = p.vision[agent, k][seen, 0], p.vision[agent, k][seen, 2]
        error = np.linalg.norm(flat[seen] - truth, axis=1)
        assert error == pytest.approx(d * np.abs(np.cos(phi) - np.cos(phi + pan_tilt[1])), abs=tol.max())
        assert error.max() > 0.2
