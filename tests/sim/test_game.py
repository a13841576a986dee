"""The cycle engine: play modes over time, latencies, seeding, independent random streams, the
roster and the configuration."""

import dataclasses
import math

import numpy as np
import pytest
from conftest import step

from soccer.protocol.actions import Action, Actions
from soccer.protocol.constants import Noise
from soccer.sim.config import GameConfig, Timing, parse_field
from soccer.sim.game import Game
from soccer.sim.roster import Roster


def random_actions(rng, n):
    return Actions(
        drive=rng.uniform(-100, 100, (n, 3)),
        drive_mask=np.ones(n, bool),
        kick=np.stack([rng.uniform(0, 0.9, n), np.full(n, 100.0)], axis=1),
        kick_mask=np.ones(n, bool),
        beam=np.zeros((n, 3)),
        beam_mask=np.zeros(n, bool),
        pantilt=rng.uniform(-1, 1, (n, 2)),
        pantilt_mask=np.ones(n, bool),
        catch=rng.random(n) < 0.1,
        say=np.where(rng.random(n) < 0.1, "hi", ""),
    )


def play(config, cycles=60, action_seed=0):
    game = Game(config)
    rng = np.random.default_rng(action_seed)
    game.reset()
    game.kick_off()
    balls, obs = [], []
    for _ in range(cycles):
        p = game.step(random_actions(rng, game.n_agents)).percepts
        balls.append(game.world.ball_pos)
        obs.append(p.vision)
    return np.array(balls), game.world.player_pos, np.array(obs)


def test_the_same_seed_gives_the_same_game():
    a = play(GameConfig.draw(7))
    b = play(GameConfig.draw(7))
    for x, y in zip(a, b):
        assert np.array_equal(x, y, equal_nan=True)
    c = play(GameConfig.draw(8))
    assert not np.allclose(a[1], c[1])


def test_random_play_stays_finite_and_in_the_box():
    cfg = GameConfig.draw(3)
    balls, players, _ = play(cfg, cycles=300)  # a simulated minute, all 22 agents, all noise
    assert np.isfinite(balls).all() and np.isfinite(players).all()
    hl, hw = cfg.field.half_length + cfg.field.border, cfg.field.half_width + cfg.field.border
    assert np.all(np.abs(balls[:, 0]) < hl) and np.all(np.abs(balls[:, 1]) < hw)
    assert np.all(np.abs(players[:, 0]) < hl) and np.all(np.abs(players[:, 1]) < hw)


def draws(noise: Noise, cycles=20):
    """What every noise source drew, cycle by cycle, from the same state each cycle (players placed,
    cameras level, the ball at a kicker's feet) and the same commands: the drive forces, the kick
    forces, the camera angles and vision's normalised errors (observed / true - 1 over sigma for the
    distance of every object seen)."""
    game = Game(GameConfig.draw(11, noise=noise, refereed=False), Roster.full(3, 3))
    rng = np.random.default_rng(5)
    game.reset()
    w = game.world
    layout = np.array([[-10.0, 0.0], [-5.0, 8.0], [-3.0, -6.0], [10.0, 0.0], [6.0, 7.0], [4.0, -5.0]])
    out = {"drive": [], "kick": [], "pantilt": [], "vision": [], "coin": game.referee.first_kicker}
    sigma = Noise().vision_distance
    for k in range(cycles):
        w.set_ball((0.0, 30.0, 0.111))  # out of the way
        w.teleport(np.arange(6), layout, "test")
        w.pan_tilt[:] = 0.0
        w.set_ball((*layout[k % 6] + [0.34, 0.0], 0.111))
        p = game.step(random_actions(rng, game.n_agents)).percepts
        out["drive"].append(w.drive_force.copy())
        out["kick"].append(w.kick_force.copy())
        out["pantilt"].append(w.pan_tilt.copy())
        obj = np.concatenate([w.scene.landmarks, w.ball_pos[None], w.player_pos])
        true = np.linalg.norm(obj[None] - w.player_pos[:, None], axis=2)
        out["vision"].append(np.where(p.seen, p.vision[..., 0] / true - 1, np.nan) / sigma)
    return out


def test_switching_one_noise_source_off_leaves_every_other_draw_unchanged():
    """Common random numbers: each source draws from its own stream of the seed."""
    base = draws(Noise())
    assert np.abs(np.array(base["kick"])).sum() > 0  # kicks were drawn
    for off, changes in (
        ("vision_theta_deg", None),
        ("vision_distance", "vision"),
        ("drive", "drive"),
        ("kick_power", "kick"),
        ("pantilt_deg", "pantilt"),
    ):
        other = draws(dataclasses.replace(Noise(), **{off: 0.0}))
        assert other["coin"] == base["coin"]
        for source in ("drive", "kick", "pantilt", "vision"):
            if source == "vision":  # compare where both runs saw the object
                both = [np.isfinite(a) & np.isfinite(b) for a, b in zip(base[source], other[source])]
                assert all(m.sum() > 10 for m in both)
                # a distance carries 6 significant digits (within 5e-6 of itself): the normalised error of
                # the same draw at another true distance moves by up to 2 5e-6 (1 + sigma |z|) / sigma
                sigma = Noise().vision_distance
                atol = 2 * 5e-6 * 1.01 / sigma
                same = all(
                    np.allclose(a[m], b[m], rtol=0, atol=atol) for a, b, m in zip(base[source], other[source], both)
                )
            else:
                same = all(np.array_equal(a, b) for a, b in zip(base[source], other[source]))
            assert same == (source != changes), f"switching {off} off: {source} draws the same is {same}"


def test_reset_with_a_seed_restarts_every_stream():
    game = Game(GameConfig.draw(1))
    first = game.reset(seed=42).vision.copy()
    again = game.reset(seed=42).vision.copy()
    other = game.reset(seed=43).vision.copy()
    assert np.array_equal(first, again, equal_nan=True) and not np.array_equal(first, other, equal_nan=True)
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        game.reset(seed=1.5)


def test_before_kick_off_holds_the_ball_and_stops_time_then_kick_off_and_game_over():
    cfg = GameConfig.draw(1, timing=Timing(kickoff_wait_s=1.0, half_time_s=2.0, halves=1))
    game = Game(cfg, Roster.full(1, 1))
    p = game.reset()
    assert p.playmode == "BeforeKickOff"
    game.world.set_ball((3.0, 1.0, 0.111), (5.0, 0.0, 0.0))
    game.world.teleport([1], [[-5.0, 0.0]], "test")  # a right player in the left half
    step(game, [Action(drive=(100.0, 0, 0)), None])
    assert game.world.ball_pos[:2] == pytest.approx([0.0, 0.0])
    assert game.world.player_pos[1, 0] > 0  # back in its own half
    assert game.game_time == 0.0
    modes = [game.step(Actions.none(2)).playmode for _ in range(4)]
    assert modes[-1] in ("KickOff_Left", "KickOff_Right")  # nobody touches the ball: the clock runs
    steps = 0
    while not game.game_over:
        p = game.step(Actions.none(2)).percepts
        steps += 1
    assert p.playmode == "GameOver" and game.game_time == pytest.approx(2.0)
    assert steps == 10


def test_sense_latency_delivers_the_percept_of_0_1_s_before():
    base = GameConfig.draw(1, noise=Noise.off(), refereed=False)
    cfg = dataclasses.replace(base, timing=Timing(sense_latency_steps=10))
    assert Timing.server_2006().sense_latency_steps == Timing.server_2006().action_latency_steps == 10
    game = Game(cfg, Roster.full(1, 0))
    game.reset()
    w = game.world
    w.set_ball((20.0, 0.0, 0.111))
    w.teleport([0], [[0.0, 0.0]], "test")
    step(game, [Action(drive=(100.0, 0.0, 0.0))])
    xs = []
    game.recorder = lambda t, p, v: xs.extend(p[:, 1, 0])
    p = game.step(Actions.none(1)).percepts  # steps 21-40; delivers the percept taken at step 30
    assert p[0].polar("ball")[0] == pytest.approx(math.hypot(20.0 - xs[9], 0.22 - 0.111))


def test_action_latency_delays_the_drive_by_0_1_s():
    base = GameConfig.draw(1, noise=Noise.off(), refereed=False)
    cfg = dataclasses.replace(base, timing=Timing(action_latency_steps=10))
    game = Game(cfg, Roster.full(1, 0))
    game.reset()
    xs = []
    game.recorder = lambda t, p, v: xs.extend(p[:, 1, 0])
    start = game.world.player_pos[0, 0]
    step(game, [Action(drive=(100.0, 0.0, 0.0))])
    assert xs[9] == start and xs[10] > start  # the force acts from step 10


def test_the_engine_takes_actions_of_all_agents_only():
    game = Game(GameConfig.draw(0), Roster.full(2, 0))
    game.reset()
    with pytest.raises(ValueError, match="Actions of all 2 agents"):
        game.step(Actions.none(3))
    with pytest.raises(ValueError, match="Actions of all 2 agents"):
        game.step([None, None])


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
        Game(GameConfig.draw(0), Roster())


def test_config_draws_and_bad_config():
    for seed in range(20):
        c = GameConfig.draw(seed)
        assert 100.0 <= c.field.length <= 110.9 and 64.0 <= c.field.width <= 75.9 and 0.41 <= c.ball_mass <= 0.45
    assert GameConfig.draw(3) == GameConfig.draw(3) and GameConfig.draw(3) != GameConfig.draw(4)
    c = GameConfig.draw(3, field_size=(105, 68), ball_mass=0.42)
    assert (c.field.length, c.field.width, c.ball_mass) == (105.0, 68.0, 0.42)
    with pytest.raises(ValueError, match="ball_mass must be finite"):
        GameConfig.draw(0, ball_mass=float("nan"))
    with pytest.raises(ValueError, match="LENGTHxWIDTH"):
        parse_field("105-68")
