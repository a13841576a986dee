"""Vision, GameState, AgentState and hear (docs/protocol.md section 5) from the real world."""

import math

import numpy as np
import pytest
from conftest import make_game, std_within, step

from soccer.protocol.actions import Action, legal_message
from soccer.protocol.constants import Noise

R_A, R_B = 0.22, 0.111


def env_at(left=1, right=0, noise=None, seed=0, **kw):
    game = make_game(
        left=left, right=right, noise=Noise.off() if noise is None else noise, seed=seed, refereed=False, **kw
    )
    game.reset()
    return game


def sense(game):
    """The percepts of the world as it is now (not the first percept: no GameInfo)."""
    w = game.world
    return game.perception.sense(
        game.game_time,
        game.playmode,
        1,
        w.player_pos,
        w.ball_pos,
        w.pan_tilt,
        w.battery,
        np.zeros(game.n_agents, dtype=bool),
    )


def test_noise_free_vision_is_the_geometry():
    env = env_at()
    w = env.world
    w.teleport([0], [[-10.0, 5.0]], "test")
    w.set_ball((-7.0, 9.0, R_B))
    p = sense(env)[0]
    d, theta, phi = p.polar("ball")
    digits = 5e-6  # percepts carry the text's 6 significant digits
    assert d == pytest.approx(math.sqrt(3**2 + 4**2 + (R_A - R_B) ** 2), rel=digits)
    assert theta == pytest.approx(math.atan2(4, 3), rel=digits)
    assert phi == pytest.approx(math.atan2(R_B - R_A, 5.0), rel=digits)
    d, theta, _ = p.polar("G1R")  # (52.5, 3.66, 0): in front
    assert theta == pytest.approx(math.atan2(3.66 - 5.0, 62.5), rel=digits)
    assert p.polar("F1L") is None and p.polar("G2L") is None  # behind: outside 180 degrees


def test_field_of_view_is_180_by_90_degrees_around_pan_and_tilt():
    env = env_at(left=2)
    w = env.world
    w.set_ball((0.0, -20.0, R_B))
    w.teleport([0], [[0.0, 0.0]], "test")
    for angle_deg, seen in ((89.0, True), (91.0, False), (-89.0, True), (-91.0, False)):
        a = math.radians(angle_deg)
        w.teleport([1], [[5 * math.cos(a), 5 * math.sin(a)]], "test")
        assert bool(sense(env)[0].seen[env.perception.objects.index("left_2")]) is seen, angle_deg
    # pan turns the field of view: at pan -90 degrees the camera looks along -y, at the ball
    w.pan_tilt[0] = (math.radians(-90), 0.0)
    p = sense(env)[0]
    assert p.polar("ball") is not None
    assert p.polar("ball")[1] == pytest.approx(0.0, abs=1e-9)  # straight ahead of the camera
    # latitude: the ball 1 m away and 2 m up is 63 degrees up, outside +-45
    w.pan_tilt[0] = 0.0
    w.set_ball((1.0, 0.0, R_A + 2.0))
    assert sense(env)[0].polar("ball") is None
    w.set_ball((1.0, 0.0, R_A + 0.9))  # 42 degrees up
    assert sense(env)[0].polar("ball") is not None


def test_objects_under_0_1_m_and_the_agent_itself_are_not_seen():
    env = env_at()
    w = env.world
    w.set_ball((0.0, -10.0, R_B))
    w.teleport([0], [[0.0, 0.0]], "test")
    # vision is geometry: an object 5 cm from the agent's centre (the world refuses to put it there)
    vision, seen = env.perception.vision(w.player_pos, np.array([0.05, 0.0, R_A]), w.pan_tilt)
    assert not seen[0, env.objects.index("ball")] and np.isnan(vision[0, env.objects.index("ball")]).all()
    assert sense(env)[0].polar("left_1") is None


def test_right_team_sees_in_its_rotated_frame():
    env = env_at(left=1, right=1)
    w = env.world
    w.teleport([0, 1], [[-20.0, 7.0], [20.0, -7.0]], "test")  # mirror images
    w.set_ball((0.0, 0.0, R_B))
    left, right = sense(env)
    assert left.polar("ball") == pytest.approx(right.polar("ball"))
    # global names stay: the left player's F1R is the right player's F2L (rotated by 180 degrees)
    assert left.polar("F1R") == pytest.approx(right.polar("F2L"))
    assert left.polar("G2R") == pytest.approx(right.polar("G1L"))
    assert left.polar("right_1") == pytest.approx(right.polar("left_1"))


def test_vision_noise_of_table_1():
    env = env_at(noise=Noise(), seed=21)
    w = env.world
    w.teleport([0], [[-30.0, 0.0]], "test")
    w.set_ball((0.0, 10.0, R_B))
    truth = env_at().perception.vision(w.player_pos, w.ball_pos, np.zeros((1, 2)))[0][0]
    k = env.perception.objects.index("G1R")
    samples = np.array([env.perception.vision(w.player_pos, w.ball_pos, w.pan_tilt)[0][0, k] for _ in range(2000)])
    err = samples - truth[k]
    for col, sigma, what in (
        (0, 0.000965 * truth[k, 0], "distance"),
        (1, math.radians(0.1225), "theta"),
        (2, math.radians(0.1480), "phi"),
    ):
        ok, s, se = std_within(err[:, col], sigma)
        assert ok, f"vision {what} noise sd {s} vs {sigma} (se {se})"
        assert abs(err[:, col].mean()) < 3 * sigma / math.sqrt(len(err))


def test_game_state_agent_state_and_rounding():
    env = make_game(left=1, right=1, noise=Noise(), seed=5)
    first = env.reset()[1]
    assert first.info is not None and first.info.unum == 1 and first.info.side.lower == "right"
    assert first.info.field_length == 105.0 and first.info.ball_mass == 0.43 and first.info.goal_height == 2.0
    assert first.agent_state and first.battery == 100.0 and first.temperature == 23.0
    with_state = []
    for _ in range(20):
        obs = step(env, [Action(pantilt=(math.radians(7.3), math.radians(1.7))), None])
        assert obs.info is None
        with_state.append(obs.agent_state)
        if obs.agent_state:
            deg = np.degrees(obs[0].pan_tilt)
            assert deg == pytest.approx(np.round(deg), abs=1e-9)  # integers
            assert np.abs(deg - np.degrees(env.world.pan_tilt[0])).max() <= 0.5 + 1e-9
        else:
            assert np.isnan(obs[0].pan_tilt).all()
    assert [k for k, s in enumerate(with_state, 1) if s] == [10, 20]  # every 10th percept


def test_hear_range_rate_and_self():
    env = env_at(left=3, right=1)
    w = env.world
    w.set_ball((0.0, 20.0, R_B))
    w.teleport([0, 1, 2, 3], [[0.0, 0.0], [30.0, 0.0], [-49.0, -15.0], [10.0, 10.0]], "test")
    obs = step(env, [Action(say="Pass_7"), Action(say="second"), None, Action(say="right_says")])
    hear = [p.hear for p in obs]
    # per speaker team, the first message wins: left_2's "second" is not heard
    assert [h.message for h in hear[0]] == ["Pass_7", "right_says"] and hear[0][0].direction is None  # self
    assert [h.message for h in hear[1]] == ["Pass_7", "right_says"]
    assert hear[1][0].direction == pytest.approx(math.pi)  # the speaker is behind it (-x)
    assert hear[2] == ()  # 51.2 m and 64 m away
    # slot 0 holds the listener's own team, slot 1 the opponents'
    assert obs.hear_message[0].tolist() == ["Pass_7", "right_says"]
    assert obs.hear_message[3].tolist() == ["right_says", "Pass_7"] and obs.hear_self[3].tolist() == [True, False]
    assert hear[3][1].direction == pytest.approx(math.atan2(10.0, 10.0))  # right team's frame: (-10,-10) -> (10, 10)
    obs = step(env, [None, Action(say="again"), None, None])  # 0.2 s later: not yet
    assert all(p.hear == () for p in list(obs)[:3])
    obs = step(env, [None, Action(say="later"), None, None])  # 0.4 s later
    assert [h.message for h in obs[0].hear] == ["later"]


def test_legal_messages():
    assert legal_message("Pass_7") and legal_message("a" * 20)
    assert not legal_message("a" * 21) and not legal_message("two words") and not legal_message("(x)")
    assert not legal_message("") and not legal_message("tab\t") and not legal_message("caf\u00e9")
    with pytest.raises(ValueError, match="say message must be"):
        Action(say="x" * 21)
