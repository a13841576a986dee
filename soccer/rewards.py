"""Reward options of the environments, every agent's in every cycle (`soccer.env`, `soccer.pettingzoo_env`,
`soccer.gym_env` choose one with `reward=`; the default stays the goal reward):

- "goal": the game's reward, +1 for every agent of a team that scored in the cycle, -1 for the others';
- "progress": the metres the ball moved towards the opponent goal of the agent's team in a cycle that
  began in play (negative away from it); the referee's placements of the ball (a jump no ball makes in a
  cycle) do not count;
- "possession": 1 for every agent of the team whose player touched the ball last (the last touch stays
  its until another player touches the ball), 0 for the others.
"""

from __future__ import annotations

import numpy as np

REWARDS = ("goal", "progress", "possession")
MAX_PROGRESS = 6.0  # m: a ball at 30 m/s (above any kick's speed) covers this in a cycle


def check_reward(reward: str, options: tuple[str, ...] = REWARDS) -> str:
    """`reward` if it names one of `options`, else ValueError naming them."""
    if reward not in options:
        raise ValueError(f"reward must be one of {', '.join(options)}, got {reward!r}")
    return reward


class Rewards:
    """Every reward option of every agent, cycle by cycle, from the game (`soccer.sim.game.Game`):
    `start` at an episode's first observation, then `step` with each cycle and whether it began in play
    (the game's play mode before it)."""

    def __init__(self, game) -> None:
        self.game = game
        self.sign = np.where(game.sides == 0, 1.0, -1.0)  # the left team attacks +x
        self.start()

    def start(self) -> None:
        """A new episode begins from the game as it stands."""
        self.ball_x = float(self.game.world.ball_pos[0])
        self.last_touch: int | None = None

    def step(self, cycle, began_in_play: bool) -> dict[str, np.ndarray]:
        """The rewards (A,) of every option for `cycle`, the game's last."""
        ball_x = float(self.game.world.ball_pos[0])
        moved = ball_x - self.ball_x
        if cycle.touches:
            self.last_touch = cycle.touches[-1][1]
        holder = -1 if self.last_touch is None else self.game.sides[self.last_touch]
        out = {
            "goal": np.asarray(cycle.reward, float),
            "progress": self.sign * (moved if began_in_play and abs(moved) <= MAX_PROGRESS else 0.0),
            "possession": (self.game.sides == holder).astype(float),
        }
        self.ball_x = ball_x
        return out
