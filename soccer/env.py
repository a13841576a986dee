"""The dm_env environment: one game, all agents stepping together one percept cycle (0.2 s) at a time.

The observation is a dict of arrays over agents that conforms to `observation_spec()`: the arrays of
`soccer.protocol.Percepts` (`env.percepts` is the same object; `Percepts.from_observation(obs,
env.objects)` rebuilds it from the dict). Vision rows follow `env.objects`; values a percept does not
report are NaN. The action is a dict of arrays as `action_spec()` describes (masks say who uses which
effector), an `Actions`, or a list of one `Action` (or None) per agent in `env.names` order. The
reward (A,) is by default +1 for every agent of a team that scored in the cycle and -1 for the other
team's; `reward="progress"` or `"possession"` chooses another of `soccer.rewards`. Ground truth is in
`env.game` (for trainers, logs and scoring), never in an observation.
"""

from __future__ import annotations

import dm_env
import numpy as np
from dm_env import specs

from . import numeric
from .episode import Episode
from .protocol import actions as action_layout
from .protocol import percepts as percept_layout
from .protocol.actions import Actions
from .protocol.percepts import Percepts
from .rewards import check_reward
from .sim.config import GameConfig
from .sim.game import Game
from .sim.roster import Roster


def to_specs(layout: dict) -> dict:
    """dm_env specs of a layout {name: (shape, dtype, minimum, maximum)}."""
    out = {}
    for name, (shape, dtype, lo, hi) in layout.items():
        if dtype is str:
            out[name] = specs.StringArray(shape, name=name)
        elif lo is None or hi is None:
            out[name] = specs.Array(shape, dtype, name=name)
        else:
            out[name] = specs.BoundedArray(shape, dtype, lo, hi, name=name)
    return out


class SoccerEnv(dm_env.Environment):
    """A headless game. `config` fixes field, ball mass, noise, timing and seed; `roster` who plays
    (default: 11 v 11). The same config and actions give the same trajectory. An episode ends at
    GameOver (a termination, discount 0) or, with `max_cycles`, after that many steps (a truncation,
    discount 1, as dm_env's time limits are). `reward` chooses the reward (`soccer.rewards.REWARDS`)."""

    def __init__(
        self,
        config: GameConfig | None = None,
        roster: Roster | None = None,
        max_cycles: int | None = None,
        reward: str = "goal",
    ) -> None:
        self.reward = check_reward(reward)
        self.game = Game(config, roster)
        self.episode = Episode(self.game, max_cycles)
        self.cycle = None  # the last step's `soccer.sim.game.Cycle`: what happened (kicks, touches, events, ...)
        self._needs_reset = True

    @property
    def names(self) -> tuple[str, ...]:
        return self.game.names

    @property
    def n_agents(self) -> int:
        return self.game.n_agents

    @property
    def objects(self) -> tuple[str, ...]:
        """The rows of every agent's vision."""
        return self.game.objects

    @property
    def percepts(self) -> Percepts | None:
        """The last observation as `Percepts` (what agent code consumes)."""
        return self.game.percepts

    # ------------------------------------------------------------------ dm_env
    def reset(self) -> dm_env.TimeStep:
        percepts = self.game.reset()
        self.episode.start()
        self.cycle = None
        self._needs_reset = False
        return dm_env.restart(percepts.observation())

    def step(self, action) -> dm_env.TimeStep:
        """Run one percept cycle with these commands (they take effect after the action latency)."""
        if self._needs_reset:
            return self.reset()
        actions = Actions.coerce(action, self.n_agents)  # raises before anything changes
        cycle, rewards, limit = self.episode.step(actions)
        self.cycle, reward = cycle, rewards[self.reward]
        observation = cycle.percepts.observation()
        if cycle.playmode == "GameOver":
            self._needs_reset = True
            return dm_env.termination(reward, observation)
        if limit:
            self._needs_reset = True
            return dm_env.truncation(reward, observation)
        return dm_env.transition(reward, observation)

    def observation_spec(self) -> dict:
        return to_specs(percept_layout.layout(self.n_agents, len(self.objects)))

    def action_spec(self) -> dict:
        f = self.game.config.field
        return to_specs(action_layout.layout(self.n_agents, f.half_length, f.half_width, f.wall_height))

    def reward_spec(self) -> specs.Array:
        return specs.Array((self.n_agents,), np.float64, "reward")

    def discount_spec(self) -> specs.BoundedArray:
        return specs.BoundedArray((), np.float64, 0.0, 1.0, "discount")


class NumericSoccerEnv(SoccerEnv):
    """`SoccerEnv` with the numeric forms of `soccer.numeric`: the observation is every agent's vector
    (A, D) float32 (`observation_names(env.objects)` names its columns), the action every agent's
    action vector (A, len(ACTION_NAMES))."""

    def reset(self) -> dm_env.TimeStep:
        return self._numeric(super().reset())

    def step(self, action) -> dm_env.TimeStep:
        if self._needs_reset:
            return self.reset()
        return self._numeric(super().step(numeric.actions_from_vectors(action)))

    @staticmethod
    def _numeric(step: dm_env.TimeStep) -> dm_env.TimeStep:
        return step._replace(observation=numeric.observation_vectors(step.observation))

    def observation_spec(self) -> specs.Array:
        return specs.Array((self.n_agents, len(numeric.observation_names(self.objects))), np.float32, "observation")

    def action_spec(self) -> specs.BoundedArray:
        f = self.game.config.field
        lo, hi = numeric.action_bounds(f.half_length, f.half_width, f.wall_height)
        n = self.n_agents
        return specs.BoundedArray((n, len(lo)), np.float32, np.tile(lo, (n, 1)), np.tile(hi, (n, 1)), "action")
