"""The dm_env environment: time steps, specs, seeding, play modes, latencies, bad input."""

import dataclasses
import math

import dm_env
import numpy as np
import pytest

from soccer.config import GameConfig, Noise, Timing
from soccer.env import Action, SoccerEnv
from soccer.perception import Percept, Percepts
from soccer.roster import Roster

from conftest import make_env


def random_actions(rng, n):
    drive = rng.uniform(-100, 100, (n, 3))
    pan = rng.uniform(-1, 1, (n, 2))
    return [Action(drive=tuple(drive[i]), kick=(float(rng.uniform(0, 0.9)), 100.0), pantilt=tuple(pan[i]),
                   say="hi" if rng.random() < 0.1 else None, catch=bool(rng.random() < 0.1)) for i in range(n)]


def play(seed, cycles=60, action_seed=0):
    env = SoccerEnv(GameConfig.draw(seed))
    rng = np.random.default_rng(action_seed)
    env.reset()
    env.kick_off()
    balls, obs = [], []
    for _ in range(cycles):
        ts = env.step(random_actions(rng, env.n_agents))
        balls.append(env.world.ball_pos)
        obs.append(ts.observation.vision)
    return np.array(balls), env.world.player_pos, np.array(obs)


def test_time_steps_and_percept_per_agent():
    env = make_env(left=2, right=2)
    ts = env.reset()
    assert ts.step_type == dm_env.StepType.FIRST and ts.reward is None
    obs = ts.observation
    assert isinstance(obs, Percepts) and len(obs) == 4
    assert all(isinstance(p, Percept) for p in obs)
    assert obs.vision.shape == (4, len(obs.objects), 3)
    assert obs.objects[:9] == ("F1L", "F2L", "F1R", "F2R", "G1L", "G2L", "G1R", "G2R", "ball")
    ts = env.step([None] * 4)
    assert ts.step_type == dm_env.StepType.MID and ts.reward.shape == (4,) and ts.discount == 1.0
    assert env.world.time == pytest.approx(0.2)


def test_observations_conform_to_the_specs():
    env = make_env(left=2, right=1)
    ts = env.reset()
    spec = env.observation_spec()
    o = ts.observation
    for name, s in spec.items():
        s.validate(np.asarray(getattr(o, name)))
    env.reward_spec().validate(env.step([None] * 3).reward)
    acts = env.action_spec()
    assert len(acts) == 3 and acts[0]["kick"].maximum[0] == pytest.approx(math.radians(50))


def test_no_ground_truth_in_observations():
    env = make_env(left=1, right=1, noise=Noise())
    ts = env.reset()
    fields = {f.name for f in dataclasses.fields(Percept)}
    assert fields == {"time", "playmode", "objects", "vision", "seen", "agent_state", "pan_tilt", "battery",
                      "temperature", "hear", "info", "teleported"}
    # with noise on, what an agent sees of the ball is not the truth
    p = ts.observation[0]
    rel = env.world.ball_pos - env.world.player_pos[0]
    assert p.polar("ball") is not None  # left_1 starts on its goal line facing the ball
    assert p.polar("ball")[0] != pytest.approx(np.linalg.norm(rel), abs=1e-9)


def test_the_same_seed_gives_the_same_trajectory():
    a = play(7)
    b = play(7)
    for x, y in zip(a, b):
        assert np.array_equal(x, y, equal_nan=True)
    c = play(8)
    assert not np.allclose(a[1], c[1])


def test_random_play_stays_finite_and_in_the_box():
    balls, players, obs = play(3, cycles=300)  # a simulated minute, all 22 agents, all noise
    assert np.isfinite(balls).all() and np.isfinite(players).all()
    cfg = GameConfig.draw(3)
    hl, hw = cfg.field.half_length + cfg.field.border, cfg.field.half_width + cfg.field.border
    assert np.all(np.abs(balls[:, 0]) < hl) and np.all(np.abs(balls[:, 1]) < hw)
    assert np.all(np.abs(players[:, 0]) < hl) and np.all(np.abs(players[:, 1]) < hw)


def test_before_kick_off_holds_the_ball_and_stops_time_then_kick_off_and_game_over():
    cfg = GameConfig.draw(1, timing=Timing(kickoff_wait_s=1.0, half_time_s=2.0, halves=1))
    env = SoccerEnv(cfg, Roster.full(1, 1))
    ts = env.reset()
    assert ts.observation.playmode == "BeforeKickOff"
    env.world.set_ball((3.0, 1.0, 0.111), (5.0, 0.0, 0.0))
    env.world.teleport([1], [[-5.0, 0.0]], "test")  # a right player in the left half
    ts = env.step([Action(drive=(100.0, 0, 0)), None])
    assert env.world.ball_pos[:2] == pytest.approx([0.0, 0.0])
    assert env.world.player_pos[1, 0] > 0  # back in its own half
    assert env.game_time == 0.0
    modes = [env.step([None, None]).observation.playmode for _ in range(4)]
    assert modes[-1] in ("KickOff_Left", "KickOff_Right")  # nobody touches the ball: the clock runs
    steps = 0
    while not ts.last():
        ts = env.step([None, None])
        steps += 1
    assert ts.observation.playmode == "GameOver" and env.game_time == pytest.approx(2.0)
    assert steps == 10
    assert env.step([None, None]).first()  # the next step starts a new game


def test_sense_latency_delivers_the_percept_of_0_1_s_before():
    base = GameConfig.draw(1, noise=Noise.off(), rules=False)
    cfg = dataclasses.replace(base, timing=Timing(sense_latency_steps=10))
    assert Timing.server_2006().sense_latency_steps == Timing.server_2006().action_latency_steps == 10
    env = SoccerEnv(cfg, Roster.full(1, 0))
    env.reset()
    w = env.world
    w.teleport([0], [[0.0, 0.0]], "test")
    w.set_ball((20.0, 0.0, 0.111))
    env.step([Action(drive=(100.0, 0.0, 0.0))])
    xs = []
    env.recorder = lambda t, p, v: xs.append(p[1, 0])
    ts = env.step([None])  # steps 21-40; delivers the percept taken at step 30
    d = ts.observation[0].polar("ball")[0]
    assert d == pytest.approx(math.hypot(20.0 - xs[9], 0.22 - 0.111))


def test_action_latency_delays_the_drive_by_0_1_s():
    base = GameConfig.draw(1, noise=Noise.off(), rules=False)
    cfg = dataclasses.replace(base, timing=Timing(action_latency_steps=10))
    env = SoccerEnv(cfg, Roster.full(1, 0))
    env.reset()
    xs = []
    env.recorder = lambda t, p, v: xs.append(p[1, 0])
    start = env.world.player_pos[0, 0]
    env.step([Action(drive=(100.0, 0.0, 0.0))])
    assert xs[9] == start and xs[10] > start  # the force acts from step 10


def test_bad_actions_raise_before_anything_changes():
    env = make_env(left=2, right=0)
    env.reset()
    state = env.world.data.qpos.copy()
    with pytest.raises(ValueError, match="drive must be finite"):
        Action(drive=(np.nan, 0.0, 0.0))
    with pytest.raises(ValueError, match="one action per agent"):
        env.step([None])
    with pytest.raises(ValueError, match="must be an Action"):
        env.step([None, {"drive": (1, 0, 0)}])
    with pytest.raises(ValueError, match="kick must have 2 numbers"):
        Action(kick=(0.0,))
    with pytest.raises(ValueError, match="say must be a string"):
        Action(say=7)
    assert np.array_equal(state, env.world.data.qpos) and env.world.step_index == 0


def test_roster_refuses_a_third_team_and_bad_unums():
    r = Roster()
    assert r.init("RoboLog", 7).name == "left_7"
    assert r.init("Other").name == "right_1"  # unum 0: the next free number
    assert r.init("RoboLog").unum == 1
    with pytest.raises(ValueError, match="third team"):
        r.init("Third", 1)
    with pytest.raises(ValueError, match="already taken"):
        r.init("RoboLog", 7)
    with pytest.raises(ValueError, match="unum must be in 1..11"):
        r.init("RoboLog", 12)
    with pytest.raises(ValueError, match="unum must be in 1..11"):
        r.init("RoboLog", -1)
    with pytest.raises(ValueError, match="team name"):
        r.init("two words", 1)
    assert [s.name for s in r.slots()] == ["left_1", "left_7", "right_1"]
    with pytest.raises(ValueError, match="empty"):
        SoccerEnv(GameConfig.draw(0), Roster())


def test_config_draws_and_bad_config():
    for seed in range(20):
        c = GameConfig.draw(seed)
        assert 100.0 <= c.field.length <= 110.9 and 64.0 <= c.field.width <= 75.9 and 0.41 <= c.ball_mass <= 0.45
    assert GameConfig.draw(3) == GameConfig.draw(3) and GameConfig.draw(3) != GameConfig.draw(4)
    c = GameConfig.draw(3, field_size=(105, 68), ball_mass=0.42)
    assert (c.field.length, c.field.width, c.ball_mass) == (105.0, 68.0, 0.42)
    with pytest.raises(ValueError, match="ball mass must be finite"):
        GameConfig.draw(0, ball_mass=float("nan"))
    with pytest.raises(ValueError, match="LENGTHxWIDTH"):
        from soccer.config import parse_field
        parse_field("105-68")
