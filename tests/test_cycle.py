"""One `Cycle` stream: the engine's per-cycle report is what the dm_env environment, the PettingZoo
adapter and a match each hand out, cycle by cycle (rewards, observations and the report itself)."""

import numpy as np
import pytest

from soccer.agent.chaser import Chasers
from soccer.agent.teams import TwoTeams
from soccer.env import SoccerEnv
from soccer.pettingzoo_env import SoccerParallelEnv
from soccer.protocol.percepts import Percepts
from soccer.seeding import stream
from soccer.sim.config import GameConfig, Timing
from soccer.sim.game import Game
from soccer.sim.roster import Roster
from soccer.tools.match import play

SEED = 4
CONFIG = GameConfig.draw(SEED, timing=Timing(half_time_s=40.0, halves=1))  # 3 v 3 chasers reach the ball by 25 s
ROSTER = Roster.full(3, 3)
SHOT_AFTER = 20  # the trainer rolls the ball into the right goal in the first PlayOn after: a goal and rewards


def chasers():
    return TwoTeams(Chasers(stream(SEED, "team", 0)), Chasers(stream(SEED, "team", 1)))


class Trainer:
    """The same intervention in every driver: after the first cycle from SHOT_AFTER on that ends in
    PlayOn, a fast ball towards the right goal, past its keeper."""

    def __init__(self) -> None:
        self.done = False

    def __call__(self, game: Game, k: int) -> None:
        if not self.done and k >= SHOT_AFTER and game.playmode == "PlayOn":
            half = game.config.field.half_length
            game.world.set_ball((half - 6.0, 2.5, game.config.bodies.ball_radius), (20.0, 0.0, 0.0))
            self.done = True


def report(c) -> tuple:
    """Everything a Cycle says but its percepts and actions (compared on their own), as plain values."""
    return (
        c.kicked.tolist(),
        c.kicking.tolist(),
        c.caught.tolist(),
        c.touches,
        c.teleports,
        c.events,
        c.scored,
        c.reward.tolist(),
        c.step,
        c.time,
        c.game_time,
        c.playmode,
        c.score,
    )


def same_observation(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k], equal_nan=a[k].dtype.kind == "f") for k in a)


@pytest.fixture(scope="module")
def reference():
    """The engine driven directly: its cycles."""
    game, teams, trainer = Game(CONFIG, ROSTER), chasers(), Trainer()
    percepts, cycles = game.reset(), []
    while not game.game_over:
        cycles.append(game.step(teams.act(percepts)))
        percepts = cycles[-1].percepts
        trainer(game, len(cycles))
    assert any(c.scored != (0, 0) for c in cycles) and any(c.kicked.any() for c in cycles)
    assert any(c.touches for c in cycles) and any(c.teleports for c in cycles)
    return cycles


def test_a_match_sees_the_engines_cycles(reference):
    game, seen, trainer = Game(CONFIG, ROSTER), [], Trainer()

    def on_cycle(cycle):
        seen.append(cycle)
        trainer(game, len(seen))

    result = play(game, chasers(), progress=False, on_cycle=on_cycle)
    assert result["complete"] and len(seen) == len(reference)
    for mine, ref in zip(seen, reference):
        assert report(mine) == report(ref)
        assert same_observation(mine.percepts.observation(), ref.percepts.observation())
    assert result["score"] == list(reference[-1].score)


def test_dm_env_hands_out_the_engines_cycles(reference):
    env, teams, trainer = SoccerEnv(CONFIG, ROSTER), chasers(), Trainer()
    ts = env.reset()
    for k, ref in enumerate(reference, 1):
        ts = env.step(teams.act(Percepts.from_observation(ts.observation, env.objects)))
        assert report(env.cycle) == report(ref)
        assert np.array_equal(ts.reward, ref.reward)
        assert same_observation(ts.observation, ref.percepts.observation())
        trainer(env.game, k)
    assert ts.last()


def test_pettingzoo_hands_out_the_engines_cycles(reference):
    env, teams, trainer = SoccerParallelEnv(CONFIG, ROSTER), chasers(), Trainer()
    env.reset()
    percepts = env.game.percepts
    for k, ref in enumerate(reference, 1):
        acts = teams.act(percepts).as_dict()
        per_agent = {a: {key: value[i] for key, value in acts.items()} for i, a in enumerate(env.possible_agents)}
        _, rewards, terminations, _, _ = env.step(per_agent)
        assert report(env.cycle) == report(ref)
        assert [rewards[a] for a in env.possible_agents] == ref.reward.tolist()
        assert all(terminations.values()) == (ref.playmode == "GameOver")
        percepts = env.cycle.percepts
        assert same_observation(percepts.observation(), ref.percepts.observation())
        trainer(env.game, k)
