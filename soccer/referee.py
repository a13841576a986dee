"""Play modes and rules. For now the minimal set: BeforeKickOff (ball held at the centre, players
kept in their own half, beam allowed, game time stopped), then PlayOn until the game's time is up,
then GameOver. With `rules=False` (experiments) the game is PlayOn from the start, beam is always
allowed and nothing is held or moved."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import DT, GameConfig
from .world import World

PLAY_MODES = (
    "BeforeKickOff",
    "KickOff_Left",
    "KickOff_Right",
    "PlayOn",
    "KickIn_Left",
    "KickIn_Right",
    "corner_kick_left",
    "corner_kick_right",
    "goal_kick_left",
    "goal_kick_right",
    "offside_left",
    "offside_right",
    "GameOver",
    "Goal_Left",
    "Goal_Right",
    "free_kick_left",
    "free_kick_right",
)


@dataclass(frozen=True)
class Event:
    """Something the referee decided, at a game time (s)."""

    time: float
    kind: str  # "playmode", "teleport", ...
    detail: str


class Referee:
    """Keeps the play mode and game time of one game."""

    def __init__(self, config: GameConfig) -> None:
        self.config = config
        self.reset()

    def reset(self) -> None:
        self.playmode = "BeforeKickOff" if self.config.rules else "PlayOn"
        self.game_steps = 0  # game time in physics steps: it runs only while the game is on
        self.mode_steps = 0  # simulated steps spent in the current mode
        self.score = (0, 0)
        self.events: list[Event] = [Event(0.0, "playmode", self.playmode)]

    @property
    def game_time(self) -> float:
        return self.game_steps * DT

    @property
    def clock_runs(self) -> bool:
        return self.playmode not in ("BeforeKickOff", "GameOver")

    @property
    def beam_allowed(self) -> bool:
        return self.playmode == "BeforeKickOff" or not self.config.rules

    @property
    def ball_held(self) -> bool:
        return self.config.rules and self.playmode == "BeforeKickOff"

    @property
    def game_over(self) -> bool:
        return self.playmode == "GameOver"

    @property
    def duration(self) -> float:
        t = self.config.timing
        return t.half_time_s * t.halves

    def set_mode(self, mode: str) -> None:
        if mode not in PLAY_MODES:
            raise ValueError(f"unknown play mode {mode!r}; play modes are {', '.join(PLAY_MODES)}")
        if mode != self.playmode:
            self.playmode = mode
            self.mode_steps = 0
            self.events.append(Event(self.game_time, "playmode", mode))

    def kick_off(self) -> None:
        """End BeforeKickOff now."""
        if self.playmode == "BeforeKickOff":
            self.set_mode("PlayOn")

    def advance(self, nsteps: int) -> None:
        """Count `nsteps` physics steps of the current mode."""
        self.mode_steps += nsteps
        if self.clock_runs:
            self.game_steps += nsteps

    def after_cycle(self, world: World) -> None:
        """Apply the rules of the current mode once the cycle's physics has run."""
        if not self.config.rules:
            return
        if self.playmode == "BeforeKickOff":
            self._hold(world)
            if self.mode_steps * DT >= self.config.timing.kickoff_wait_s - 1e-9:
                self.kick_off()
        if self.clock_runs and self.game_time >= self.duration - 1e-9:
            self.set_mode("GameOver")

    def _hold(self, world: World) -> None:
        """BeforeKickOff: the ball at the centre at rest, every player back in its own half."""
        r = world.config.bodies.ball_radius
        if np.any(world.ball_pos != (0.0, 0.0, r)) or np.any(world.ball_vel != 0):
            world.set_ball((0.0, 0.0, r))
        team_x = world.player_pos[:, 0] * world.team_sign
        out = np.flatnonzero(team_x > 0)
        if len(out):
            pos = world.player_pos[out, :2]
            pos[:, 0] = -world.team_sign[out] * world.config.bodies.agent_radius
            world.teleport(out, pos, "own half")
            self.events.extend(Event(self.game_time, "teleport", world.names[i]) for i in out)
