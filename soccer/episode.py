"""One episode of a game as every environment steps it (`soccer.env`, `soccer.pettingzoo_env`,
`soccer.gym_env`): its cycles counted against `max_cycles` (an episode is truncated when they reach it), and
every agent's reward under every option of `soccer.rewards`."""

from __future__ import annotations

import numpy as np

from .rewards import Rewards


def check_max_cycles(value) -> int | None:
    """`value` if it is None or a whole number of steps >= 1, else ValueError naming it."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"max_cycles must be None or a whole number of steps >= 1, got {value!r}")
    return int(value)


class Episode:
    """The episode of `game` under way: `start` it once the game stands where the episode begins, then
    `step` it cycle by cycle. `steps` counts the cycles stepped; `began_in_play` says whether the last one
    began in PlayOn."""

    def __init__(self, game, max_cycles: int | None = None) -> None:
        self.game = game
        self.max_cycles = check_max_cycles(max_cycles)
        self.rewards = Rewards(game)
        self.steps = 0
        self.began_in_play = False

    def start(self) -> None:
        self.rewards.start()
        self.steps = 0

    def step(self, actions):
        """One cycle of the game with `actions`: its `Cycle`, every reward option's rewards (A,) and whether
        the episode has reached `max_cycles`."""
        self.began_in_play = self.game.playmode == "PlayOn"
        cycle = self.game.step(actions)
        self.steps += 1
        limit = self.max_cycles is not None and self.steps >= self.max_cycles
        return cycle, self.rewards.step(cycle, self.began_in_play), limit
