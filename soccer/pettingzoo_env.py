"""A PettingZoo `ParallelEnv` over the game engine: one agent per player (`left_1` ... `right_11`),
each with its own percept as observation and its own commands as action (install the `rl` extra).

Observations are the dm_env observation's arrays for one agent, made RL-ready: values a percept does
not report (NaN there) are 0 here, with the flags that say what is reported (`seen`, `agent_state`,
an empty `hear_message`, `info` only in the first percept); booleans are 0/1. Actions are the dm_env
action's rows for one agent, with 0/1 masks. Rewards as in `soccer.env`; every agent terminates at
GameOver, and with `max_cycles` is truncated after that many steps (PettingZoo's convention).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from . import numeric
from .episode import Episode
from .protocol import actions as action_layout
from .protocol import percepts as percept_layout
from .protocol.actions import Actions
from .protocol.constants import MAX_MESSAGE
from .protocol.percepts import Percepts
from .rewards import check_reward
from .sim.config import GameConfig
from .sim.game import Game
from .sim.roster import Roster

MESSAGE_CHARS = "".join(chr(c) for c in range(33, 127) if chr(c) not in "()")


def _space(shape, dtype, lo, hi):
    """The gymnasium space of one agent's row of a layout entry."""
    if dtype is str:
        text = spaces.Text(MAX_MESSAGE, min_length=0, charset=MESSAGE_CHARS)
        return text if shape == () else spaces.Tuple([text] * int(np.prod(shape)))
    if dtype is np.bool_:
        return spaces.Discrete(2) if shape == () else spaces.MultiBinary(shape)
    if dtype is np.int64:
        return spaces.Discrete(hi - lo + 1, start=lo)
    lo = -np.inf if lo is None else lo
    hi = np.inf if hi is None else hi
    return spaces.Box(
        np.broadcast_to(np.asarray(lo, float), shape).copy(),
        np.broadcast_to(np.asarray(hi, float), shape).copy(),
        shape,
        np.float64,
    )


class SoccerParallelEnv(ParallelEnv):
    """All agents of one game acting together, one percept cycle (0.2 s) per step; with `max_cycles`,
    an episode is truncated after that many steps unless GameOver ends it first. `reward` chooses the
    reward (`soccer.rewards.REWARDS`; default the goal reward)."""

    metadata = {"name": "soccer3d_v0", "render_modes": []}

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
        self.possible_agents = list(self.game.names)
        self.agents: list[str] = []
        self._index = {name: i for i, name in enumerate(self.possible_agents)}
        n, k = self.game.n_agents, len(self.game.objects)
        obs = percept_layout.layout(n, k)
        # one agent's slice: drop the leading agent axis of per-agent arrays
        self._per_agent = {name for name, (shape, *_) in obs.items() if shape[:1] == (n,)}
        self._obs_layout = {
            name: (shape[1:] if name in self._per_agent else shape, *rest) for name, (shape, *rest) in obs.items()
        }
        f = self.game.config.field
        acts = action_layout.layout(n, f.half_length, f.half_width, f.wall_height)
        self._act_layout = {name: (shape[1:], *rest) for name, (shape, *rest) in acts.items()}
        # one space object per agent, built once (seeding a space must stick)
        self._observation_spaces = {
            a: spaces.Dict({name: _space(*e) for name, e in self._obs_layout.items()}) for a in self.possible_agents
        }
        self._action_spaces = {
            a: spaces.Dict({name: _space(*e) for name, e in self._act_layout.items()}) for a in self.possible_agents
        }

    def observation_space(self, agent: str) -> spaces.Dict:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Dict:
        return self._action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict | None = None):
        percepts = self.game.reset(seed=seed)
        self.episode.start()
        self.cycle = None
        self.agents = list(self.possible_agents)
        return self._observations(percepts), {a: {} for a in self.agents}

    def step(self, actions: dict):
        """Step with a dict agent -> action (an agent left out does nothing)."""
        unknown = set(actions) - set(self.agents)
        if unknown:
            raise ValueError(f"actions for agents not in play: {sorted(unknown)}")
        cycle, every, limit = self.episode.step(self._actions(actions))
        self.cycle = cycle
        obs = self._observations(cycle.percepts)
        rewards = {a: float(every[self.reward][self._index[a]]) for a in self.agents}
        done = cycle.playmode == "GameOver"
        cut = not done and limit
        terminations = {a: done for a in self.agents}
        truncations = {a: cut for a in self.agents}
        infos = {a: {} for a in self.agents}
        if done or cut:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def _observations(self, percepts: Percepts) -> dict:
        """Each agent's row of the observation, NaN as 0, booleans as 0/1, texts as tuples."""
        full = percepts.observation()
        out = {}
        for agent in self.agents:
            i = self._index[agent]
            row = {}
            for name, value in full.items():
                shape, dtype, *_ = self._obs_layout[name]
                v = value[i] if name in self._per_agent else value
                if dtype is str:
                    v = tuple(v)
                elif dtype is np.float64:
                    v = np.asarray(np.nan_to_num(v, nan=0.0))
                elif shape == ():
                    v = int(v)
                else:
                    v = np.asarray(v, np.int8)
                row[name] = v
            out[agent] = row
        return out

    def _actions(self, actions: dict) -> Actions:
        n = self.game.n_agents
        out = {name: np.array(value) for name, value in Actions.none(n).as_dict().items()}
        for agent, action in actions.items():
            i = self._index[agent]
            for name, value in action.items():
                if name not in out:
                    raise ValueError(f"unknown action key {name!r} for {agent}; the keys are {', '.join(out)}")
                out[name][i] = bool(value) if out[name].dtype == np.bool_ else value
        return Actions(**out)


class NumericParallelEnv(SoccerParallelEnv):
    """`SoccerParallelEnv` with the numeric forms of `soccer.numeric`: each agent observes a float32
    `Box` vector (`observation_names(env.game.objects)` names its entries) and acts with a `Box` action
    vector (`ACTION_NAMES`); an agent left out of a step does nothing."""

    def __init__(
        self,
        config: GameConfig | None = None,
        roster: Roster | None = None,
        max_cycles: int | None = None,
        reward: str = "goal",
    ) -> None:
        super().__init__(config, roster, max_cycles, reward)
        size = len(numeric.observation_names(self.game.objects))
        f = self.game.config.field
        lo, hi = numeric.action_bounds(f.half_length, f.half_width, f.wall_height)
        self._observation_spaces = {a: spaces.Box(-np.inf, np.inf, (size,), np.float32) for a in self.possible_agents}
        self._action_spaces = {a: spaces.Box(lo, hi, dtype=np.float32) for a in self.possible_agents}

    def _observations(self, percepts: Percepts) -> dict:
        vectors = numeric.observation_vectors(percepts.observation())
        return {a: vectors[self._index[a]] for a in self.agents}

    def _actions(self, actions: dict) -> Actions:
        rows = np.zeros((self.game.n_agents, len(numeric.ACTION_NAMES)))
        for agent, action in actions.items():
            rows[self._index[agent]] = np.asarray(action, float).reshape(len(numeric.ACTION_NAMES))
        return numeric.actions_from_vectors(rows)
