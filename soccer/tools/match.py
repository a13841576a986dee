"""Headless matches. Until the agent stack lands, both teams are scripted chasers
(`soccer.agent.chaser`), acting on percepts only; the game engine steps them all at once."""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path

from ..agent.chaser import Chasers
from ..sim.config import GameConfig
from ..sim.game import Game
from ..sim.roster import Roster
from ..sim.world import PhysicsError
from .trajectory import TrajectoryWriter


def match_config(seconds: float, base: GameConfig) -> GameConfig:
    """A one-half game of `seconds` game seconds."""
    if not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"match length must be a positive number of seconds, got {seconds}")
    timing = dataclasses.replace(base.timing, half_time_s=float(seconds), halves=1)
    return dataclasses.replace(base, timing=timing)


def run_match(config: GameConfig, out: str | Path | None = None, progress: bool = True) -> dict:
    """Play a scripted 11 v 11 game to GameOver; log every step to `out` if given. Returns a summary."""
    return play(Game(config, Roster.full()), Chasers(), out, progress)


def play(game: Game, teams, out: str | Path | None = None, progress: bool = True) -> dict:
    """Play `game` to GameOver with a policy for all its agents (`teams.act(percepts) -> Actions`).
    Ctrl-C, SIGTERM or a failure of the physics stops it with the log valid and marked incomplete
    (`stopped` says why); any other error too, and is raised on."""
    config = game.config
    start = time.perf_counter()
    log = TrajectoryWriter(out, game.world.body_names, config.constants()) if out is not None else None
    game.recorder = log
    complete, stopped = False, None
    try:
        percepts = game.reset()
        next_report = 10.0
        while not game.game_over:
            percepts = game.step(teams.act(percepts))
            if progress and game.game_time >= next_report:
                print(f"  game time {game.game_time:5.0f} s / {game.referee.duration:.0f} s", file=sys.stderr)
                next_report += 10.0
        complete = True
    except KeyboardInterrupt as e:
        stopped = str(e) or "interrupted"
    except PhysicsError as e:
        stopped = str(e)
    except BaseException as e:
        # an error midway: the log keeps what was played, then the error goes on
        if log is not None:
            log.close(complete=False, events=[ev.as_dict() for ev in game.referee.events], error=repr(e))
        raise
    finally:
        game.recorder = None
    if log is not None:
        log.close(complete=complete, events=[e.as_dict() for e in game.referee.events], error=stopped)
    if stopped is not None and progress:
        print(f"stopped: {stopped}; the log keeps what was played", file=sys.stderr)
    wall = time.perf_counter() - start
    w = game.world
    return {
        "complete": complete,
        "stopped": stopped,
        "game_time": game.game_time,
        "sim_time": w.time,
        "wall_seconds": wall,
        "ball_final": w.ball_pos.tolist(),
        "log": None if out is None else str(out),
        "log_rows": 0 if log is None else log.rows,
        "score": list(game.score),
        "playmode": game.playmode,
        "events": len(game.referee.events),
        "seed": config.seed,
        "field": [config.field.length, config.field.width],
        "ball_mass": config.ball_mass,
    }

