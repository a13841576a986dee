"""The referee on the real world: every situation of docs/protocol.md sections 6-7 (kick-ins, goal kicks,
corners and goals on both physics modes)."""

import contextlib
import dataclasses
import math
import re

import numpy as np
import pytest

from soccer.agent.chaser import Chasers
from soccer.agent.teams import TwoTeams
from soccer.protocol.actions import Action, Actions
from soccer.protocol.constants import Noise
from soccer.protocol.playmodes import PLAY_MODES
from soccer.seeding import stream
from soccer.sim.config import GameConfig, Rules, Timing
from soccer.sim.game import Game
from soccer.sim.roster import Roster

L, W = 105.0, 68.0
HL, HW = L / 2, W / 2
R_A, R_B = 0.22, 0.111
REACH = math.sqrt(0.37**2 - (R_A - R_B) ** 2)  # horizontal offset of a ball 0.37 m from a kicker


def game(left=2, right=2, seed=0, rules=None, timing=None, physics="event"):
    cfg = GameConfig.draw(
        seed,
        field_size=(L, W),
        ball_mass=0.43,
        noise=Noise.off(),
        referee=rules or Rules(first_kickoff="left"),
        timing=timing or Timing(),
        physics=physics,
    )
    env = Game(cfg, Roster.full(left, right))
    env.reset()
    return env


def play_on(env, positions, ball=(0.0, 0.0)):
    """Straight into PlayOn with players (global x, y) and the ball placed by the trainer."""
    w = env.world
    w.teleport(list(range(len(positions))), positions, "test")
    w.set_ball((ball[0], ball[1], R_B))
    env.referee.set_mode("PlayOn")


def idle(n=1):
    return Actions.none(n)


def kick_along(env, i, direction, power, elevation=0.0):
    """Put the ball just in front of player i along `direction` and kick it."""
    w = env.world
    p = w.player_pos[i, :2]
    u = np.asarray(direction, float) / np.linalg.norm(direction)
    w.set_ball((*(p + u * REACH), R_B))
    actions = [None] * env.n_agents
    actions[i] = Action(kick=(elevation, power))
    return env.step(Actions.of(actions)).percepts


def run_until(env, modes, cycles=100):
    for _ in range(cycles):
        ts = env.step(idle(env.n_agents)).percepts
        if env.playmode in modes:
            return ts
    raise AssertionError(f"never reached {modes}; play mode {env.playmode}")


def test_ball_over_each_touch_line_gives_a_kick_in_to_the_other_team(physics):
    env = game(physics=physics)
    play_on(env, [[10.0, 33.0], [-30, 0], [40, 0], [30, -20]])
    kick_along(env, 0, (0.2, 1.0), 30.0)  # left_1 kicks it over the +y touch line
    run_until(env, {"KickIn_Right"})
    assert env.playmode == "KickIn_Right"
    bx, by, _ = env.world.ball_pos
    assert by == pytest.approx(HW) and 10.0 < bx < 11.0  # on the line where it crossed
    env2 = game(physics=physics)
    play_on(env2, [[-30, 0], [-20, 10], [0.0, -33.0], [30, -20]])
    kick_along(env2, 2, (0.0, -1.0), 30.0)  # right_1 over the -y line
    run_until(env2, {"KickIn_Left"})
    assert env2.world.ball_pos[:2] == pytest.approx([0.0, -HW], abs=0.05)


def test_goal_line_out_gives_goal_kick_or_corner_by_who_touched_last(physics):
    env = game(physics=physics)
    play_on(env, [[50.0, 10.0], [-30, 0], [0, 20], [30, -20]])
    kick_along(env, 0, (1.0, 0.0), 30.0)  # attacker (left) over the right goal line, beside the goal
    run_until(env, {"goal_kick_right"})
    assert env.world.ball_pos[:2] == pytest.approx([HL - 5.0, 0.0])
    env = game(physics=physics)
    play_on(env, [[-30, 0], [-20, 10], [50.0, -10.0], [30, -20]])
    kick_along(env, 2, (1.0, -0.1), 30.0)  # defender (right) over its own goal line: corner for left
    run_until(env, {"corner_kick_left"})
    assert env.world.ball_pos[:2] == pytest.approx([HL, -HW])


@pytest.mark.parametrize(
    "kicker, goal_x, mode, score",
    [(0, 1, "Goal_Left", [1, 0]), (2, -1, "Goal_Right", [0, 1]), (0, -1, "Goal_Right", [0, 1])],
)
def test_goal_in_each_goal_then_the_conceding_team_kicks_off(kicker, goal_x, mode, score, physics):
    env = game(physics=physics)
    pos = [[-30, 0], [-20, 10], [30, 0], [20, -10]]
    pos[kicker] = [goal_x * (HL - 5.0), 0.5]
    play_on(env, pos)
    kick_along(env, kicker, (goal_x, 0.0), 60.0)
    while env.playmode != mode:
        env.step(idle(4))
    assert env.referee.score == score
    own = " (own goal)" if (kicker < 2) != (mode == "Goal_Left") else ""
    scored = [e.detail for e in env.referee.events if e.kind == "goal"]
    assert scored == [f"{mode[5:]} {score[0]}:{score[1]}, last touched by {env.world.names[kicker]}{own}"]
    ts = run_until(env, {"KickOff_Left", "KickOff_Right"}, cycles=20)
    assert env.playmode == ("KickOff_Right" if mode == "Goal_Left" else "KickOff_Left")
    assert env.referee.events[-1].time - next(e.time for e in env.referee.events if e.detail == mode) == pytest.approx(
        3.0
    )
    assert env.world.ball_pos[:2] == pytest.approx([0.0, 0.0])
    team_x = env.world.player_pos[:, 0] * env.world.team_sign
    assert np.all(team_x <= 0)  # everybody in their own half
    assert ts.teleported.any() == (not own)  # the scorer, in the opponent half, was moved back and noticed it


def test_a_goal_that_enters_and_leaves_within_one_cycle_counts():
    env = game(left=1, right=1)
    keeper = [HL + 1.0, 0.0]  # stands in its goal and sends the ball straight back out
    play_on(env, [[0.0, 20.0], keeper], ball=(HL - 1.0, 0.0))
    env.world.set_ball((HL - 1.0, 0.0, R_B), (20.0, 0.0, 0.0))
    path = []
    env.recorder = lambda t, p, v: path.extend(p[:, 0])
    env.step(idle(2))
    path = np.array(path)
    assert path[:, 0].max() > HL + R_B  # it was in
    assert path[-1, 0] < HL  # and out again by the end of the cycle
    assert env.playmode == "Goal_Left" and env.referee.score == [1, 0]


def test_opponents_within_9_15_m_of_a_set_piece_are_moved_15_to_17_m_away():
    env = game()
    play_on(env, [[10.0, 33.0], [12.0, 30.0], [13.0, 31.0], [5.0, 28.0]])
    kick_along(env, 0, (0.0, 1.0), 20.0)
    run_until(env, {"KickIn_Right"})
    spot = env.world.ball_pos[:2].copy()
    for _ in range(6):  # the 1 s pause, then the clearance
        env.step(idle(4))
    d = np.linalg.norm(env.world.player_pos[:, :2] - spot, axis=1)
    # right_1, right_2 take the kick-in and may stay; left_1, left_2 (opponents, 3 m away) are moved
    assert np.all(d[:2] >= 15.15 - 1e-9)
    assert np.all(d[2:] < 9.15)
    assert env.world.ball_pos[:2] == pytest.approx(spot)  # held on its spot
    cleared = [
        re.fullmatch(r"(\S+) to \((\S+), (\S+)\): cleared", e.detail)
        for e in env.referee.events
        if e.kind == "teleport"
    ]
    cleared = [m for m in cleared if m]
    assert {m[1] for m in cleared} == {"left_1", "left_2"}
    for m in cleared:
        # 15.15-17.15 m, or the nearest free spot to it (players keep 0.5 m from each other)
        assert 15.15 - 0.01 <= math.hypot(float(m[2]) - spot[0], float(m[3]) - spot[1]) <= 17.15 + 0.5


def test_first_touch_after_the_pause_gives_play_on():
    env = game()
    play_on(env, [[10.0, 33.0], [-30, 0], [40, 0], [30, -20]])
    kick_along(env, 0, (0.2, 1.0), 30.0)
    run_until(env, {"KickIn_Right"})
    for _ in range(6):
        env.step(idle(4))
    spot = env.world.ball_pos[:2]
    env.world.teleport([2], [spot + [0.0, REACH]], "test")  # right_1 outside the line, kicks it in
    acts = [None] * 4
    acts[2] = Action(kick=(0.0, 20.0))
    env.step(Actions.of(acts))
    assert env.playmode == "PlayOn"


def offside_setup(receiver_x, offside=True):
    env = game(left=2, right=2, rules=Rules(first_kickoff="left", offside=offside))
    # left_1 passes from (10, 0) to left_2; right_1 (keeper) at 50, right_2 the second-last defender at 20
    play_on(env, [[10.0, 0.0], [receiver_x, 0.0], [50.0, 0.0], [20.0, -8.0]])
    kick_along(env, 0, (1.0, 0.0), 80.0)  # rolls 21 m: it reaches the receiver
    for _ in range(60):
        env.step(idle(4))
        if env.playmode != "PlayOn":
            break
    return env


def test_offside_on_a_pass_to_a_team_mate_beyond_the_second_last_defender():
    env = offside_setup(receiver_x=25.0)
    assert env.playmode == "offside_right"  # the right team takes the free kick
    assert any(e.kind == "offside" for e in env.referee.events)
    assert env.world.ball_pos[0] == pytest.approx(25.0 - REACH - R_A, abs=0.6)


def test_no_offside_behind_the_second_last_defender_or_when_switched_off():
    for env in (offside_setup(receiver_x=15.0), offside_setup(receiver_x=25.0, offside=False)):
        assert not any(e.kind == "offside" for e in env.referee.events)
        assert any(e.kind == "touch" and e.detail == "left_2" for e in env.referee.events)  # it got the pass


def test_goal_kick_opponents_leave_the_penalty_area_and_play_on_when_the_ball_leaves_it():
    env = game()
    play_on(env, [[50.0, 10.0], [45.0, -5.0], [40, 30], [30, -20]])
    kick_along(env, 0, (1.0, 0.0), 30.0)
    run_until(env, {"goal_kick_right"})
    for _ in range(6):
        env.step(idle(4))
    pos = env.world.player_pos
    for i in (0, 1):  # the left attackers are out of the right penalty area
        assert not (pos[i, 0] >= HL - 16.5 and abs(pos[i, 1]) <= 20.16)
    spot = env.world.ball_pos[:2]
    env.world.teleport([2], [spot + [REACH, 0.0]], "test")  # right_1 behind the ball, kicks towards -x
    acts = [None] * 4
    acts[2] = Action(kick=(0.0, 60.0))  # rolls 16 m
    env.step(Actions.of(acts))
    assert env.playmode == "goal_kick_right"  # still inside the area
    run_until(env, {"PlayOn"}, cycles=20)
    assert env.world.ball_pos[0] < HL - 16.5


def test_a_set_piece_nobody_touches_for_30_s_becomes_a_drop_ball():
    env = game()
    play_on(env, [[10.0, 33.0], [-30, 0], [40, 0], [30, -20]])
    kick_along(env, 0, (0.2, 1.0), 30.0)
    run_until(env, {"KickIn_Right"})
    start = env.game_time
    run_until(env, {"PlayOn"}, cycles=200)
    assert env.game_time - start == pytest.approx(30.0, abs=0.21)
    assert any(e.kind == "drop_ball" for e in env.referee.events)


def test_kick_off_clears_the_circle_and_halves_and_game_over():
    timing = Timing(half_time_s=4.0, halves=2, kickoff_wait_s=0.4)
    env = game(rules=Rules(first_kickoff="right"), timing=timing)
    acts = [None, None, Action(beam=(-1.0, 0.0, 0.0)), None]  # right_1 beams into the centre circle
    env.step(Actions.of(acts))
    run_until(env, {"KickOff_Right"})
    env.step(idle(4))
    # the right team kicks off: its own player may stay; the left players are outside 9.15 m
    d = np.linalg.norm(env.world.player_pos[:, :2], axis=1)
    assert np.all(d[:2] >= 9.15)
    run_until(env, {"BeforeKickOff"}, cycles=40)
    assert env.game_time == pytest.approx(4.0) and env.referee.half == 2
    run_until(env, {"KickOff_Left"}, cycles=20)  # the other team kicks off the second half
    for _ in range(40):
        env.step(idle(4))
        if env.game_over:
            break
    assert env.game_over and env.playmode == "GameOver" and env.game_time == pytest.approx(8.0)


@pytest.mark.parametrize("physics", ["event", "mujoco"])
def test_a_crowd_beamed_into_the_opponent_half_ends_in_its_own_half_at_the_kick_off(physics):
    """All 22 beam to team-frame (30, 0): the referee moves them back into their own halves, 22
    players onto one spot of the halfway line. Found by fuzzing: the free spot nearest that line was
    sometimes across it (right_8 at team-frame x = +0.23 at KickOff_Right)."""
    for seed in range(4):
        env = game(11, 11, seed=seed, rules=Rules(), physics=physics)
        env.step(Actions.of([Action(beam=(30.0, 0.0, 0.0))] * 22))
        for _ in range(6):
            env.step(idle(22))
            w = env.world
            team_x = w.player_pos[:, 0] * w.team_sign
            assert team_x.max() <= 0, (seed, env.playmode, w.names[int(team_x.argmax())], team_x.max())
        assert env.playmode.startswith("KickOff")


def test_coin_toss_is_seeded():
    first = {game(seed=s, rules=Rules()).referee.first_kicker for s in range(12)}
    assert first == {0, 1}
    assert game(seed=3, rules=Rules()).referee.first_kicker == game(seed=3, rules=Rules()).referee.first_kicker


SHOT_EVERY = 60.0  # s of game time between the trainer's balls in random play


@pytest.mark.slow
def test_random_play_ends_in_game_over_with_a_consistent_log():
    """20 seeded minutes of play (four games of two 150 s halves, 4 v 2 with partly random commands,
    and a trainer who sends the ball at a goal or over a touch line, in turn, every SHOT_EVERY s of
    play): no error, GameOver, the score equals the goals in the log, and the referee never leaves
    the ball outside the field box or a player inside another. (Without the trainer, 4 v 2 chasers
    score some 0.15 goals a game (7 in 48 games here), and 7 of 24 games have no kick-in: too
    few for the goals' part of the log and the kick-in check.)"""
    cfg_timing = Timing(half_time_s=150.0, halves=2)
    total_goals = 0
    seen_modes = set()
    for seed in range(4):
        env = game(left=4, right=2, seed=seed, rules=Rules(), timing=cfg_timing)
        env = Game(dataclasses.replace(env.config, noise=Noise()), Roster.full(4, 2))
        teams = TwoTeams(Chasers(stream(seed, "team", 0)), Chasers(stream(seed, "team", 1)))
        rng = np.random.default_rng(seed)
        percepts = env.reset()
        f = env.config.field
        box = np.array([f.half_length + f.border, f.half_width + f.border])
        next_shot, shots = SHOT_EVERY, 0
        while not env.game_over:
            if env.playmode == "PlayOn" and env.game_time >= next_shot:
                end = rng.choice([-1.0, 1.0])
                if shots % 2 == 0:  # at a goal
                    ball = (end * (f.half_length - 4.0), rng.uniform(-0.4, 0.4) * f.goal_width, R_B)
                    vel = (end * 8.0, 0.0, 0.0)
                else:  # over a touch line
                    ball, vel = (rng.uniform(-30.0, 30.0), end * (f.half_width - 3.0), R_B), (0.0, end * 6.0, 0.0)
                with contextlib.suppress(ValueError):  # a player where the ball would go: the next cycle
                    env.world.set_ball(ball, vel)
                    next_shot, shots = env.game_time + SHOT_EVERY, shots + 1
            acts = teams.act(percepts)
            wild = rng.random(env.n_agents) < 0.3
            n = env.n_agents
            noise = Actions(
                drive=rng.uniform(-100, 100, (n, 3)),
                drive_mask=wild,
                kick=np.stack([rng.uniform(0, 0.8, n), rng.uniform(20, 100, n)], axis=1),
                kick_mask=wild,
                beam=np.zeros((n, 3)),
                beam_mask=np.zeros(n, bool),
                pantilt=np.zeros((n, 2)),
                pantilt_mask=np.zeros(n, bool),
                catch=np.zeros(n, bool),
                say=np.full(n, "", dtype=object),
            )
            percepts = env.step(Actions.where(wild, noise, acts)).percepts
            seen_modes.add(env.playmode)
            w = env.world
            assert np.all(np.abs(w.ball_pos[:2]) < box)
            p = w.player_pos[:, :2]
            gaps = np.linalg.norm(p[:, None] - p[None], axis=2) + np.eye(len(p)) * 9
            assert gaps.min() > 0.3, "a player inside another"
        assert env.playmode == "GameOver" and env.game_time == pytest.approx(300.0)
        goals = [e for e in env.referee.events if e.kind == "goal"]
        assert len(goals) == sum(env.referee.score)
        times = [e.time for e in env.referee.events]
        assert times == sorted(times)
        assert all(e.detail in PLAY_MODES for e in env.referee.events if e.kind == "playmode")
        total_goals += len(goals)
    assert total_goals >= 4  # one a game at least
    assert {"PlayOn", "GameOver", "BeforeKickOff"} <= seen_modes
    assert any(m.startswith("KickIn") for m in seen_modes)


def test_no_offside_straight_from_a_kick_in():
    env = game(left=2, right=2)
    play_on(env, [[-10.0, 30.0], [20.0, 25.0], [50.0, 0.0], [0.0, 33.0]])
    kick_along(env, 3, (0.0, 1.0), 30.0)  # right_2 puts the ball over the touch line
    run_until(env, {"KickIn_Left"})
    for _ in range(6):
        env.step(idle(4))
    # left_2 beyond the second-last defender (right_2, now at x = 10) when left_1 takes the kick-in
    env.world.teleport([2, 3], [[50.0, 0.0], [10.0, 0.0]], "test")
    spot = env.world.ball_pos[:2]
    target = env.world.player_pos[1, :2]
    u = (target - spot) / np.linalg.norm(target - spot)
    env.world.teleport([0], [spot - u * REACH], "test")
    acts = [None] * 4
    acts[0] = Action(kick=(0.0, 100.0))
    env.step(Actions.of(acts))
    for _ in range(30):
        env.step(idle(4))
        if any(e.kind == "touch" and e.detail == "left_2" for e in env.referee.events):
            break
    assert any(e.kind == "touch" and e.detail == "left_2" for e in env.referee.events)
    assert not any(e.kind == "offside" for e in env.referee.events)


def test_a_player_cleared_from_a_corner_towards_the_outside_finds_a_spot_in_the_field():
    """Clearing a player who stands off the field beyond a corner's spot points outside the walls: it
    goes to the nearest free spot inside them, out of the clear radius, even in a crowd."""
    env = game(2, 11)
    w = env.world
    spot = np.array([-L / 2, -W / 2])
    crowd = spot + np.array([[3.0 + 0.6 * (k % 4), 3.0 + 0.6 * (k // 4)] for k in range(11)])  # right's heap
    w.teleport(list(range(2, 13)), crowd, "test")
    w.teleport([0, 1], [spot + [-1.5, -1.5], spot + [-2.0, -0.8]], "test")  # left's, off the field
    for i, target in ((0, spot + [-12.0, -13.0]), (1, spot + [-15.0, -8.0])):
        w.place(i, target, "cleared", keep_from=[(spot, 9.15)])
        p = w.player_pos[i, :2]
        assert np.linalg.norm(p - spot) >= 9.15
        assert np.all(np.abs(p) <= [L / 2 + env.config.field.border, W / 2 + env.config.field.border])


def test_the_event_log_is_in_the_order_of_time_and_step():
    """A trainer's teleports made between cycles are logged before the play-mode changes of the cycle
    that follows them: the whole log is in the order of (time, step), as its readers assume."""
    env = game(left=3, right=3, seed=2, rules=Rules())
    teams = TwoTeams(Chasers(stream(2, "team", 0)), Chasers(stream(2, "team", 1)))
    rng = np.random.default_rng(2)
    percepts = env.reset()
    for k in range(400):
        if k % 7 == 0:  # the trainer moves a player to a free spot before this cycle
            i = int(rng.integers(env.n_agents))
            spot = rng.uniform([-40, -25], [40, 25])
            if (
                np.min(np.linalg.norm(env.world.player_pos[:, :2] - spot, axis=1)) > 1.0
                and np.linalg.norm(env.world.ball_pos[:2] - spot) > 1.0
            ):
                env.world.teleport([i], [spot], "trainer")
        percepts = env.step(teams.act(percepts)).percepts
    events = env.referee.events
    kinds = {e.kind for e in events}
    assert {"teleport", "playmode"} <= kinds
    keys = [(e.time, e.step) for e in events]
    assert keys == sorted(keys), next((a, b) for a, b in zip(keys, keys[1:]) if b < a)
