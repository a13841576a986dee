"""Noise-free scenarios of the paper's section 3.7, written as trajectory logs.

sprint: an agent at the centre runs along +x at full drive from rest.
kick: the ball at the centre is kicked along +x by an agent just behind it, then followed until it
rests or for 10 s.
Both run the real environment in the rule-free mode, with every noise source off.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..protocol.actions import Action, Actions
from ..protocol.constants import DT, Noise
from ..sim.config import GameConfig
from ..sim.game import Game
from ..sim.roster import Roster
from .trajectory import TrajectoryWriter

KICK_GAP = 0.01  # the kicker stands this far from touching the ball
REST_SPEED = 0.005  # m/s: below this, on the ground, the ball is at rest


def scenario_game(config: GameConfig) -> Game:
    """One left agent, rule-free, noise off: the set-up of the paper's motion experiments."""
    cfg = dataclasses.replace(config, noise=Noise.off(), refereed=False)
    return Game(cfg, Roster.full(1, 0))


def sprint(out: str | Path, config: GameConfig | None = None, seconds: float = 5.0) -> Path:
    """Log an agent running along +x at D = 100 from rest at the centre, for `seconds`."""
    if not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"sprint duration must be a positive number of seconds, got {seconds}")
    game = scenario_game(config or GameConfig.draw(0))
    end = round(seconds / DT)
    return _record(
        game, Path(out), (0.0, 0.0), (0.0, -10.0), Action(drive=(100.0, 0.0, 0.0)), lambda g: g.world.step_index >= end
    )


def kick(
    out: str | Path,
    config: GameConfig | None = None,
    power: float = 100.0,
    elevation_deg: float = 0.0,
    seconds: float = 10.0,
) -> Path:
    """Log the ball at the centre kicked along +x with `power` and `elevation_deg`, until it rests or
    `seconds` have passed."""
    for name, v in (("kick power", power), ("kick elevation", elevation_deg), ("duration", seconds)):
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {v}")
    if seconds <= 0:
        raise ValueError(f"duration must be positive, got {seconds}")
    game = scenario_game(config or GameConfig.draw(0))
    b = game.config.bodies
    end = round(seconds / DT)

    def at_rest(g: Game) -> bool:
        w = g.world
        grounded = w.ball_pos[2] <= b.ball_radius + 1e-3
        return w.step_index >= end or (w.step_index > 20 and grounded and np.linalg.norm(w.ball_vel) < REST_SPEED)

    action = Action(kick=(math.radians(elevation_deg), power))
    behind = (-(b.agent_radius + b.ball_radius + KICK_GAP), 0.0)
    return _record(game, Path(out), behind, (0.0, 0.0), action, at_rest)


def _record(game: Game, out: Path, agent: tuple[float, float], ball: tuple[float, float], first: Action, until) -> Path:
    """Place agent and ball (global x, y), then log every step from the first action until `until`."""
    with TrajectoryWriter(out, game.world.body_names, game.config.constants()) as log:
        game.reset()
        w = game.world
        w.set_ball((ball[0], ball[1], game.config.bodies.ball_radius))
        w.teleport([0], [agent], "scenario")
        w.record(log)
        game.recorder = log
        try:
            game.step(Actions.of([first]))
            while not until(game):
                game.step(Actions.none(1))
        finally:
            game.recorder = None
    return out
