"""Headless matches. Until the agent stack lands, teams of scripted players: the two players of each
team nearest the ball (as each sees it) run at it, get behind it and kick it towards the opponent
goal; the others hold their formation places. They act on percepts only."""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

from .config import GameConfig
from .env import Action, SoccerEnv
from .perception import Percepts
from .roster import Roster
from .trajectory import TrajectoryWriter

# team-frame formation places by unum (x as a fraction of the half length, y of the half width)
FORMATION = np.array(
    [[-0.95, 0.0], [-0.7, -0.6], [-0.7, -0.2], [-0.7, 0.2], [-0.7, 0.6], [-0.4, -0.5],
     [-0.4, -0.15], [-0.4, 0.15], [-0.4, 0.5], [-0.15, -0.2], [-0.15, 0.2]]
)
CHASERS = 2


class ScriptedTeams:
    """Percept-driven scripted players for all agents at once."""

    def __init__(self, env: SoccerEnv) -> None:
        w = env.world
        self.n = w.n_players
        self.objects = env.perception.objects
        self.ball = self.objects.index("ball")
        self.players = np.array([self.objects.index(nm) for nm in w.names])
        self.side = w.side
        self.unum = w.unum
        f = env.config.field
        self.places = FORMATION[self.unum - 1] * [f.half_length, f.half_width]
        self.kick_reach = env.config.bodies.kick_reach
        self.pan = np.zeros(self.n)  # what each agent believes its pan is (from its commands)

    def act(self, percepts: Percepts) -> list[Action]:
        """One Action per agent from this cycle's percepts."""
        if percepts.playmode == "BeforeKickOff":
            self.pan[:] = 0.0
            return [Action(beam=(x, y, 0.0)) for x, y in self.places]
        if percepts.agent_state:
            self.pan = np.where(np.isfinite(percepts.pan_tilt[:, 0]), percepts.pan_tilt[:, 0], self.pan)
        ball = _team_vectors(percepts.vision[:, self.ball], self.pan)  # (A, 2), NaN if unseen
        seen = percepts.seen[:, self.ball]
        mates = _team_vectors(percepts.vision[:, self.players], self.pan[:, None])  # (A, A, 2)
        same = self.side[:, None] == self.side[None, :]
        mate_to_ball = np.linalg.norm(mates - ball[:, None, :], axis=2)
        my_dist = np.linalg.norm(ball, axis=1)
        closer = (same & percepts.seen[:, self.players] & (mate_to_ball < my_dist[:, None])).sum(axis=1)
        chase = seen & (closer < CHASERS)
        actions = []
        for i in range(self.n):
            if not seen[i]:
                self.pan[i] = _clip_pan(self.pan[i] + math.radians(90))
                actions.append(Action(drive=(0.0, 0.0, 0.0), pantilt=(math.radians(90), 0.0)))
                continue
            turn = float(np.clip(percepts.vision[i, self.ball, 1], -math.radians(90), math.radians(90)))
            self.pan[i] = _clip_pan(self.pan[i] + turn)
            b = ball[i]
            if not chase[i]:
                actions.append(Action(drive=(0.0, 0.0, 0.0), pantilt=(turn, 0.0)))
                continue
            if my_dist[i] <= self.kick_reach and b[0] > 0.1 * my_dist[i] + 0.05:
                actions.append(Action(kick=(0.0, 100.0), pantilt=(turn, 0.0)))
                continue
            target = b + np.array([-0.3, 0.0])
            if b[0] < 0.1:  # ball beside or behind: go round it
                target = b + np.array([-0.5, -0.6 * math.copysign(1.0, b[1])])
            dist = float(np.hypot(*target))
            d = 100.0 * target / dist if dist > 0.05 else np.zeros(2)
            actions.append(Action(drive=(float(d[0]), float(d[1]), 0.0), pantilt=(turn, 0.0)))
        return actions


def _clip_pan(p: float) -> float:
    return float(np.clip(p, -math.pi, math.pi))


def _team_vectors(polar: np.ndarray, pan: np.ndarray) -> np.ndarray:
    """Horizontal team-frame vectors (..., 2) from polar vision (..., 3) and the agent's pan."""
    d, theta, phi = polar[..., 0], polar[..., 1] + pan, polar[..., 2]
    h = d * np.cos(phi)
    return np.stack([h * np.cos(theta), h * np.sin(theta)], axis=-1)


def match_config(seconds: float, base: GameConfig) -> GameConfig:
    """A one-half game of `seconds` game seconds."""
    if not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"match length must be a positive number of seconds, got {seconds}")
    timing = dataclasses.replace(base.timing, half_time_s=float(seconds), halves=1)
    return dataclasses.replace(base, timing=timing)


def run_match(config: GameConfig, out: str | Path | None = None, progress: bool = True) -> dict:
    """Play a scripted 11 v 11 game to GameOver; log every step to `out` if given. Returns a summary."""
    env = SoccerEnv(config, Roster.full())
    teams = ScriptedTeams(env)
    start = time.perf_counter()
    log = TrajectoryWriter(out, env.world.body_names, config.constants()) if out is not None else None
    env.recorder = log
    complete = False
    try:
        ts = env.reset()
        next_report = 10.0
        while not ts.last():
            ts = env.step(teams.act(ts.observation))
            if progress and env.game_time >= next_report:
                print(f"  game time {env.game_time:5.0f} s / {env.referee.duration:.0f} s", file=sys.stderr)
                next_report += 10.0
        complete = True
    except KeyboardInterrupt:
        print("interrupted: the log keeps what was played", file=sys.stderr)
    except BaseException:
        if log is not None:
            log.abort()
        raise
    finally:
        env.recorder = None
    if log is not None:
        log.close(complete=complete, events=[e.as_dict() for e in env.referee.events])
    wall = time.perf_counter() - start
    w = env.world
    return {
        "complete": complete,
        "game_time": env.game_time,
        "sim_time": w.time,
        "wall_seconds": wall,
        "ball_final": w.ball_pos.tolist(),
        "log": None if out is None else str(out),
        "log_rows": 0 if log is None else log.rows,
        "score": list(env.referee.score),
        "playmode": env.playmode,
        "events": len(env.referee.events),
        "seed": config.seed,
        "field": [config.field.length, config.field.width],
        "ball_mass": config.ball_mass,
    }

