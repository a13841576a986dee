"""The PettingZoo adapter, checked by PettingZoo's own API and seeding tests."""

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

from soccer.pettingzoo_env import NumericParallelEnv, SoccerParallelEnv  # noqa: E402
from soccer.protocol.actions import Actions  # noqa: E402
from soccer.sim.config import GameConfig, Timing  # noqa: E402
from soccer.sim.roster import Roster  # noqa: E402

SHORT = Timing(half_time_s=4.0, halves=1, kickoff_wait_s=0.4)


@pytest.mark.parametrize("left, right", [(11, 11), (1, 1)])
def test_parallel_api(left, right):
    parallel_api_test(SoccerParallelEnv(GameConfig.draw(1, timing=SHORT), Roster.full(left, right)), num_cycles=40)


@pytest.mark.parametrize("reward", ["progress", "possession"])
def test_parallel_api_with_every_reward(reward):
    env = NumericParallelEnv(GameConfig.draw(1, timing=SHORT), Roster.full(2, 2), max_cycles=15, reward=reward)
    parallel_api_test(env, num_cycles=40)


def test_the_parallel_rewards_are_those_of_the_dm_env_form():
    """Both forms share soccer.rewards: the same play (left_1 kicks the ball in play, then everybody drives
    at random) gives every agent the same progress rewards in each, and they add up to the ball's gain."""
    from soccer.env import SoccerEnv

    cfg = GameConfig.draw(3)
    par = SoccerParallelEnv(cfg, Roster.full(2, 2), reward="progress")
    dm = SoccerEnv(cfg, Roster.full(2, 2), reward="progress")
    par.reset()
    dm.reset()
    for game in (par.game, dm.game):
        game.world.teleport([0, 1, 2, 3], [[-0.37, 0.0], [-20, 10], [30, 20], [20, -10]], "test")
        game.world.set_ball((0.0, 0.0, 0.111))
        game.referee.set_mode("PlayOn")
    rng = np.random.default_rng(0)
    kick = Actions.none(4).as_dict()
    kick["kick"][0], kick["kick_mask"][0] = (0.0, 100.0), True
    total = np.zeros(4)
    for k in range(30):
        step = kick if k == 0 else {**Actions.none(4).as_dict(), "drive": rng.uniform(-100, 100, (4, 3))}
        if k:
            step["drive_mask"] = np.ones(4, bool)
        actions = {a: {name: v[i] for name, v in step.items()} for i, a in enumerate(par.possible_agents)}
        _, rewards, *_ = par.step(actions)
        r = dm.step(Actions(**step)).reward
        assert [rewards[a] for a in par.possible_agents] == list(r)
        total += r
    assert total[0] == pytest.approx(float(dm.game.world.ball_pos[0])) and total[0] > 5.0


def test_parallel_seeding():
    parallel_seed_test(lambda: SoccerParallelEnv(GameConfig.draw(2, timing=SHORT), Roster.full(2, 2)), num_cycles=30)


def test_observations_and_sampled_actions_lie_in_their_spaces():
    env = SoccerParallelEnv(GameConfig.draw(3, timing=SHORT), Roster.full(3, 2))
    obs, _ = env.reset(seed=7)
    assert env.agents == ["left_1", "left_2", "left_3", "right_1", "right_2"]
    for agent in env.agents:
        env.action_space(agent).seed(1)
    steps = 0
    while env.agents:
        for agent, o in obs.items():
            assert env.observation_space(agent).contains(o), agent
        actions = {agent: env.action_space(agent).sample() for agent in env.agents}
        obs, rewards, terms, truncs, _ = env.step(actions)
        assert set(rewards) == set(terms) == set(truncs)
        steps += 1
    assert steps == 22 and all(terms.values())  # 0.4 s before kick-off, then 4 s
    assert np.isfinite(env.game.world.ball_pos).all()


def test_parallel_api_with_max_cycles():
    parallel_api_test(SoccerParallelEnv(GameConfig.draw(1), Roster.full(2, 2), max_cycles=25), num_cycles=60)


def test_max_cycles_truncates_every_agent_and_reset_starts_again():
    env = SoccerParallelEnv(GameConfig.draw(5), Roster.full(2, 1), max_cycles=8)
    env.reset(seed=3)
    for step in range(8):
        _, _, terms, truncs, _ = env.step({})
        assert not any(terms.values())
        assert all(truncs.values()) == (step == 7) and len(set(truncs.values())) == 1
    assert env.agents == [] and env.game.playmode != "GameOver"
    env.reset(seed=3)
    assert env.agents == env.possible_agents and env.episode.steps == 0


@pytest.mark.parametrize("max_cycles", [None, 12])
def test_parallel_api_of_the_numeric_form(max_cycles):
    env = NumericParallelEnv(GameConfig.draw(1, timing=SHORT), Roster.full(3, 3), max_cycles=max_cycles)
    parallel_api_test(env, num_cycles=40)


def test_numeric_observations_and_sampled_actions_lie_in_their_boxes():
    env = NumericParallelEnv(GameConfig.draw(3, timing=SHORT), Roster.full(2, 2))
    obs, _ = env.reset(seed=7)
    for agent in env.agents:
        env.action_space(agent).seed(1)
    while env.agents:
        for agent, o in obs.items():
            assert env.observation_space(agent).contains(o), agent
        obs, *_ = env.step({agent: env.action_space(agent).sample() for agent in env.agents})
    assert np.isfinite(env.game.world.ball_pos).all()
