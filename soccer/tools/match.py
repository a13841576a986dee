"""Headless matches. Until the agent stack lands, both teams are scripted chasers
(`soccer.agent.chaser`), acting on percepts only through their localization; the game engine steps
all agents at once. A match can log its trajectories (Parquet) and record its particle clouds (rerun)."""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..agent.chaser import Chasers
from ..agent.teams import TwoTeams
from ..seeding import stream
from ..sim.config import GameConfig
from ..sim.game import Game
from ..sim.roster import Roster
from ..sim.world import PhysicsError
from .recording import Recording
from .trajectory import TrajectoryWriter


def match_config(seconds: float, base: GameConfig) -> GameConfig:
    """A one-half game of `seconds` game seconds."""
    if not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"match length must be a positive number of seconds, got {seconds}")
    timing = dataclasses.replace(base.timing, half_time_s=float(seconds), halves=1)
    return dataclasses.replace(base, timing=timing)


def run_match(config: GameConfig, out: str | Path | None = None, progress: bool = True,
              rrd: str | Path | None = None) -> dict:
    """Play a scripted 11 v 11 game to GameOver; log every step to `out` and record the game and every
    agent's particle cloud to `rrd`, if given. Returns a summary."""
    teams = TwoTeams(Chasers(stream(config.seed, "team", 0)), Chasers(stream(config.seed, "team", 1)))
    return play(Game(config, Roster.full()), teams, out, progress, rrd)


def _record(recording: Recording, game: Game, teams) -> None:
    """One frame of the recording: the truth, and the clouds of the policies that localize."""
    w = game.world
    t = w.time
    recording.game(t, w.player_pos, w.side, w.ball_pos, game.playmode, game.score)
    clouds = []
    for idx, policy in zip(teams.members, teams.policies):
        loc = getattr(policy, "localizer", None)
        if loc is not None and len(idx):
            e = loc.estimate()
            clouds.append((loc.filter.particles, loc.filter.weights, e.mean[:, :2], e.cov, idx))
    if clouds:
        idx = np.concatenate([c[4] for c in clouds])
        sign = w.team_sign[idx]
        truth = w.player_pos[idx, :2] * sign[:, None]
        recording.localization(t, "agents", *(np.concatenate([c[k] for c in clouds]) for k in range(4)), truth, sign)


def localization_errors(game: Game, teams) -> np.ndarray:
    """The distance (A,) between every localizing agent's estimate and where it is (NaN for the others)."""
    w = game.world
    out = np.full(game.n_agents, np.nan)
    for idx, policy in zip(teams.members, teams.policies):
        loc = getattr(policy, "localizer", None)
        if loc is not None and len(idx):
            truth = w.player_pos[idx, :2] * w.team_sign[idx, None]
            out[idx] = np.linalg.norm(loc.position - truth, axis=1)
    return out


def play(game: Game, teams: TwoTeams, out: str | Path | None = None, progress: bool = True,
         rrd: str | Path | None = None) -> dict:
    """Play `game` to GameOver with two team policies (`TwoTeams`). Ctrl-C, SIGTERM or a failure of the
    physics stops it with the log and the recording valid and marked incomplete (`stopped` says
    why); any other error too, and is raised on."""
    config = game.config
    start = time.perf_counter()
    log = TrajectoryWriter(out, game.world.body_names, config.constants()) if out is not None else None
    recording = None
    if rrd is not None:
        try:
            recording = Recording(rrd, config.field, *config.field.landmarks())
        except BaseException:
            if log is not None:
                log.abort()
            raise
    game.recorder = log
    complete, stopped = False, None
    errors = []
    try:
        percepts = game.reset()
        next_report = 10.0
        while not game.game_over:
            percepts = game.step(teams.act(percepts))
            errors.append(localization_errors(game, teams))
            if recording is not None:
                _record(recording, game, teams)
            if progress and game.game_time >= next_report:
                print(f"  game time {game.game_time:5.0f} s / {game.referee.duration:.0f} s", file=sys.stderr)
                next_report += 10.0
        complete = True
    except KeyboardInterrupt as e:
        stopped = str(e) or "interrupted"
    except PhysicsError as e:
        stopped = str(e)
    except BaseException as e:
        # an error midway: the log and the recording keep what was played, then the error goes on
        if log is not None:
            log.close(complete=False, events=[ev.as_dict() for ev in game.referee.events], error=repr(e))
        if recording is not None:
            recording.close()
        raise
    finally:
        game.recorder = None
    if log is not None:
        log.close(complete=complete, events=[e.as_dict() for e in game.referee.events], error=stopped)
    if recording is not None:
        recording.close()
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
        "recording": None if recording is None else str(recording.path),
        "localization_error_median": float(np.nanmedian(errors)) if errors and np.isfinite(errors).any() else None,
        "score": list(game.score),
        "playmode": game.playmode,
        "events": len(game.referee.events),
        "seed": config.seed,
        "field": [config.field.length, config.field.width],
        "ball_mass": config.ball_mass,
    }

