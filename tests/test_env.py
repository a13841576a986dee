"""The dm_env environment: dm_env's own conformance suite, observations against the specs, actions in
every form, rewards, bad input."""

import math
import unittest

import dm_env
import numpy as np
import pytest
import tree
from dm_env import test_utils

from soccer.env import NumericSoccerEnv, SoccerEnv
from soccer.numeric import ACTION_NAMES, observation_names
from soccer.protocol.actions import Action, Actions
from soccer.protocol.constants import Noise
from soccer.protocol.percepts import Percepts
from soccer.protocol.playmodes import PLAY_MODES
from soccer.sim.config import GameConfig, Rules, Timing
from soccer.sim.roster import Roster

SHORT = Timing(half_time_s=3.0, halves=1, kickoff_wait_s=0.4)  # an episode ends within the suite's 20 steps


class ElevenAside(test_utils.EnvironmentTestMixin, unittest.TestCase):
    def make_object_under_test(self):
        return SoccerEnv(GameConfig.draw(1, timing=SHORT), Roster.full(11, 11))


class OneAside(test_utils.EnvironmentTestMixin, unittest.TestCase):
    def make_object_under_test(self):
        return SoccerEnv(GameConfig.draw(2, timing=SHORT), Roster.full(1, 1))


class TruncatedFullGame(test_utils.EnvironmentTestMixin, unittest.TestCase):
    """A whole 2 x 300 s game cut into episodes of 7 cycles: dm_env's suite sees them end by truncation."""

    def make_object_under_test(self):
        return SoccerEnv(GameConfig.draw(3), Roster.full(2, 2), max_cycles=7)


def test_max_cycles_truncates_with_discount_one_and_the_next_step_restarts():
    env = SoccerEnv(GameConfig.draw(4), Roster.full(1, 1), max_cycles=5)
    steps = [env.reset()] + [env.step({}) for _ in range(6)]
    kinds = [t.step_type for t in steps]
    assert kinds == [dm_env.StepType.FIRST] + [dm_env.StepType.MID] * 4 + [dm_env.StepType.LAST, dm_env.StepType.FIRST]
    assert steps[5].discount == 1.0  # a time limit, not the end of the game
    assert env.game.playmode != "GameOver"


def test_a_game_that_ends_before_max_cycles_terminates():
    env = SoccerEnv(GameConfig.draw(2, timing=SHORT), Roster.full(1, 1), max_cycles=10_000)
    t = env.reset()
    while not t.last():
        t = env.step({})
    assert t.discount == 0.0 and env.game.playmode == "GameOver"


@pytest.mark.parametrize("bad", [0, -3, 2.5, True, "10"])
def test_a_bad_max_cycles_is_refused_naming_it(bad):
    with pytest.raises(ValueError, match="max_cycles must be None or a whole number of steps >= 1"):
        SoccerEnv(GameConfig.draw(2), Roster.full(1, 1), max_cycles=bad)


def validate(value, spec):
    tree.assert_same_structure(value, spec)
    tree.map_structure(lambda s, v: s.validate(v), spec, value)


def random_spec_value(spec, rng):
    """A random value inside a spec (what an RL library would sample)."""
    if isinstance(spec, dm_env.specs.StringArray):
        words = np.array(["", "pass", "ball_3", "x" * 20], dtype=object)
        return rng.choice(words, spec.shape)
    if spec.dtype == np.bool_:
        return rng.random(spec.shape) < 0.5
    lo, hi = np.broadcast_to(spec.minimum, spec.shape), np.broadcast_to(spec.maximum, spec.shape)
    return rng.uniform(lo, hi).astype(spec.dtype)


@pytest.mark.parametrize("left, right", [(11, 11), (1, 1)])
def test_spec_generated_actions_for_100_cycles_give_observations_that_conform(left, right):
    env = SoccerEnv(GameConfig.draw(3, timing=Timing(kickoff_wait_s=0.4)), Roster.full(left, right))
    rng = np.random.default_rng(0)
    ts = env.reset()
    validate(ts.observation, env.observation_spec())
    spec = env.action_spec()
    modes = set()
    for k in range(100):
        action = (
            tree.map_structure(lambda s: s.generate_value(), spec)
            if k % 2
            else tree.map_structure(lambda s: random_spec_value(s, rng), spec)
        )
        ts = env.step(action)
        validate(ts.observation, env.observation_spec())
        validate(ts.reward, env.reward_spec())
        validate(ts.discount, env.discount_spec())
        modes.add(PLAY_MODES[int(ts.observation["playmode"])])
        assert np.isfinite(env.game.world.ball_pos).all()
    assert "PlayOn" in modes or any(m.startswith("KickOff") for m in modes)


def test_the_observation_is_the_percepts_arrays():
    env = SoccerEnv(GameConfig.draw(4), Roster.full(2, 1))
    ts = env.reset()
    p = env.percepts
    assert isinstance(p, Percepts) and p.vision is ts.observation["vision"]
    back = Percepts.from_observation(ts.observation, env.objects)
    assert back.playmode == p.playmode == "BeforeKickOff" and back.info == p.info and back.info is not None
    assert np.array_equal(back.vision, p.vision, equal_nan=True) and np.array_equal(back.seen, p.seen)
    ts = env.step(Actions.none(3))
    assert np.isnan(ts.observation["info"]).all()  # GameInfo comes in the first percept only
    assert Percepts.from_observation(ts.observation, env.objects).info is None


def test_actions_as_dicts_lists_and_batches_act_the_same():
    def run(make):
        env = SoccerEnv(GameConfig.draw(5, noise=Noise.off(), refereed=False), Roster.full(2, 0))
        env.reset()
        for _ in range(5):
            env.step(make())
        return env.game.world.player_pos

    listed = [Action(drive=(100.0, 0.0, 0.0)), Action(drive=(0.0, 50.0, 0.0), pantilt=(0.1, 0.0))]
    as_list = run(lambda: listed)
    as_batch = run(lambda: Actions.of(listed))
    as_dict = run(
        lambda: {
            "drive": np.array([[100.0, 0, 0], [0, 50.0, 0]]),
            "drive_mask": np.array([True, True]),
            "pantilt": np.array([[0, 0], [0.1, 0]]),
            "pantilt_mask": np.array([False, True]),
        }
    )
    assert np.array_equal(as_list, as_batch) and np.array_equal(as_list, as_dict)
    assert as_list[0, 0] > -52.5 + 1.0  # it moved


def test_no_ground_truth_in_observations():
    env = SoccerEnv(GameConfig.draw(1, noise=Noise()), Roster.full(1, 1))
    ts = env.reset()
    assert set(ts.observation) == set(env.observation_spec())
    p = env.percepts[0]
    w = env.game.world
    rel = w.ball_pos - w.player_pos[0]
    assert p.polar("ball") is not None  # left_1 starts on its goal line facing the ball
    assert p.polar("ball")[0] != pytest.approx(np.linalg.norm(rel), abs=1e-9)  # noisy, not the truth


def test_reward_is_plus_one_for_the_scorers_and_minus_one_for_the_others():
    cfg = GameConfig.draw(0, field_size=(105, 68), noise=Noise.off(), referee=Rules(first_kickoff="left"))
    env = SoccerEnv(cfg, Roster.full(2, 2))
    env.reset()
    w = env.game.world
    w.teleport([0, 1, 2, 3], [[47.0, 0.5], [-20, 10], [30, 0], [20, -10]], "test")
    w.set_ball((47.0 + math.sqrt(0.37**2 - 0.109**2), 0.5, 0.111))
    env.game.referee.set_mode("PlayOn")
    rewards = [env.step([Action(kick=(0.0, 60.0)), None, None, None]).reward]
    while env.game.playmode != "Goal_Left":
        rewards.append(env.step([None] * 4).reward)
    assert np.array_equal(rewards[-1], [1.0, 1.0, -1.0, -1.0])
    assert all(np.all(r == 0) for r in rewards[:-1])


def test_the_progress_and_possession_rewards_are_each_teams_own():
    """A left player kicks the ball towards the right goal: every left agent's progress reward is the
    ball's gain along x and every right agent's its negative; possession is the kicker's team's from the
    touch on; the goal reward stays 0."""
    cfg = GameConfig.draw(0, field_size=(105, 68), noise=Noise.off(), referee=Rules(first_kickoff="left"))
    runs = {}
    for reward in ("goal", "progress", "possession"):
        env = SoccerEnv(cfg, Roster.full(2, 2), reward=reward)
        env.reset()
        w = env.game.world
        w.teleport([0, 1, 2, 3], [[-0.37, 0.0], [-20, 10], [30, 20], [20, -10]], "test")
        w.set_ball((0.0, 0.0, 0.111))
        env.game.referee.set_mode("PlayOn")
        start = float(w.ball_pos[0])
        steps = [env.step([Action(kick=(0.0, 100.0)), None, None, None])] + [env.step([None] * 4) for _ in range(8)]
        runs[reward] = (np.array([s.reward for s in steps]), float(w.ball_pos[0]) - start)
    goal, _ = runs["goal"]
    progress, gain = runs["progress"]
    possession, _ = runs["possession"]
    assert gain > 5.0 and np.all(goal == 0.0)
    assert progress[:, 0].sum() == pytest.approx(gain) and np.array_equal(progress[:, :2], progress[:, [1, 0]])
    assert np.array_equal(progress[:, 2:], -progress[:, :2])
    touched = int(np.argmax(possession[:, 0] == 1.0))
    assert touched <= 2 and np.all(possession[touched:, :2] == 1.0) and np.all(possession[:, 2:] == 0.0)


def test_an_unknown_reward_is_refused_naming_the_options():
    with pytest.raises(ValueError, match="goal, progress, possession"):
        SoccerEnv(GameConfig.draw(0), Roster.full(1, 1), reward="score")


def test_an_episode_ends_with_last_and_the_next_step_starts_a_new_one():
    env = SoccerEnv(GameConfig.draw(1, timing=Timing(half_time_s=1.0, halves=1, kickoff_wait_s=0.2)), Roster.full(1, 1))
    ts = env.step(Actions.none(2))  # a fresh environment resets
    assert ts.first() and ts.reward is None and ts.discount is None
    steps = 0
    while not ts.last():
        ts = env.step(Actions.none(2))
        steps += 1
    assert ts.discount == 0.0 and steps == 6  # 0.2 s before kick-off, then 1 s of play
    assert env.step(Actions.none(2)).first()


def test_bad_actions_raise_before_anything_changes():
    env = SoccerEnv(GameConfig.draw(0), Roster.full(2, 0))
    env.reset()
    state = env.game.world.data.qpos.copy()
    with pytest.raises(ValueError, match="one action per agent"):
        env.step([None])
    with pytest.raises(ValueError, match="must be an Action"):
        env.step([None, {"drive": (1, 0, 0)}])
    with pytest.raises(ValueError, match="drive of agent 1 must be finite"):
        env.step({"drive": np.array([[0, 0, 0], [np.nan, 0, 0]]), "drive_mask": np.array([True, True])})
    with pytest.raises(ValueError, match="unknown action keys"):
        env.step({"drive": np.zeros((2, 3)), "jump": np.zeros(2)})
    with pytest.raises(ValueError, match="drive_mask must be a boolean array"):
        env.step({"drive_mask": np.array([1, 0])})
    with pytest.raises(ValueError, match="say message"):
        env.step({"say": np.array(["ok", "two words"], dtype=object)})
    assert np.array_equal(state, env.game.world.data.qpos) and env.game.world.step_index == 0


class NumericElevenAside(test_utils.EnvironmentTestMixin, unittest.TestCase):
    def make_object_under_test(self):
        return NumericSoccerEnv(GameConfig.draw(1, timing=SHORT), Roster.full(11, 11))


class NumericTruncated(test_utils.EnvironmentTestMixin, unittest.TestCase):
    def make_object_under_test(self):
        return NumericSoccerEnv(GameConfig.draw(3), Roster.full(2, 2), max_cycles=7)


def test_the_numeric_observation_is_the_named_entries_of_the_percept():
    env = NumericSoccerEnv(GameConfig.draw(6), Roster.full(2, 2))
    vectors = env.reset().observation
    p = env.percepts
    names = observation_names(env.objects)
    assert vectors.shape == (4, len(names)) and vectors.dtype == np.float32 and np.isfinite(vectors).all()
    col = {n: j for j, n in enumerate(names)}
    for i in range(4):
        for k, obj in enumerate(env.objects):
            assert vectors[i, col[f"{obj}.seen"]] == float(p.seen[i, k])
            want = p.vision[i, k] if p.seen[i, k] else np.zeros(3)
            assert vectors[i, [col[f"{obj}.{c}"] for c in ("d", "theta", "phi")]] == pytest.approx(want, abs=1e-5)
        assert vectors[i, col[f"playmode={p.playmode}"]] == 1.0
        assert vectors[i, [col[f"playmode={m}"] for m in PLAY_MODES]].sum() == 1.0
        assert vectors[i, col["agent_state"]] == float(p.agent_state)
    assert (vectors[:, col["time"]] == np.float32(p.time)).all()


def test_a_numeric_action_drives_only_where_its_flag_is_on():
    env = NumericSoccerEnv(GameConfig.draw(6, noise=Noise.off()), Roster.full(2, 0))
    env.reset()
    lo, hi = env.action_spec().minimum, env.action_spec().maximum
    assert lo.shape == hi.shape == (2, len(ACTION_NAMES)) and (lo <= hi).all()
    start = env.game.world.player_pos[:, :2].copy()
    action = np.zeros((2, len(ACTION_NAMES)), np.float32)
    action[:, ACTION_NAMES.index("drive.x")] = 100.0
    action[0, ACTION_NAMES.index("drive.on")] = 1.0  # agent 0 drives; agent 1's drive is off
    for _ in range(10):
        env.step(action)
    moved = np.linalg.norm(env.game.world.player_pos[:, :2] - start, axis=1)
    assert moved[0] > 1.0 and moved[1] < 0.05
    with pytest.raises(ValueError, match="action vectors must have shape"):
        env.step(np.zeros((2, 3)))
