"""The cycle engine of one game: the one loop that the dm_env environment, `soccer match` and a
network server all drive.

A cycle is one percept interval (0.2 s, 20 physics steps). `step(actions)` queues the commands to take
effect after the action latency, runs the world in stretches between events (a queued command, a
percept capture), lets the referee judge the cycle, and returns its `Cycle`: the percepts due by its
end (each captured at a step whose sense latency ends on a percept boundary) and what happened in it.
Drivers (the dm_env and PettingZoo environments, matches, experiments, benchmarks) read the `Cycle`,
never the engine's state; agents get only its `Percepts`.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from ..protocol.actions import Actions
from ..protocol.monitor import DropBall, KickOff, MonitorInfo, PlaceAgent, PlaceBall, PlayMode, TrainerCommand
from ..protocol.percepts import Percepts
from ..seeding import check_seed
from .config import GameConfig
from .perception import Perception
from .placement import Teleport
from .referee import Event, Referee
from .roster import Roster
from .world import Recorder, World


@dataclass(frozen=True, eq=False)
class Cycle:
    """What one cycle of a game did, as `Game.step` returns it. Per-agent arrays are (A,), in the
    order of `Game.names`."""

    percepts: Percepts  # delivered by the cycle's end: all that agents may see
    actions: Actions  # the commands given for this cycle (they take effect after the action latency)
    kicked: np.ndarray  # (A,) bool: a kick took effect in this cycle
    kicking: np.ndarray  # (A,) bool: a kick's force still acts at the cycle's end
    caught: np.ndarray  # (A,) bool: the keeper's catch took effect
    touches: tuple[tuple[int, int], ...]  # (physics step, player) of every touch of the ball, in order
    teleports: tuple[Teleport, ...]  # every player moved since the last cycle (beams, referee, catches, trainer)
    events: tuple[Event, ...]  # what the referee logged in this cycle (play modes, goals, outs, teleports ...)
    scored: tuple[int, int]  # goals of the left and right team in this cycle
    reward: np.ndarray  # (A,) float: +1 for every agent of a team that scored, -1 for the others
    step: int  # physics steps since reset, at the cycle's end
    time: float  # simulated seconds since reset
    game_time: float
    playmode: str  # at the cycle's end
    score: tuple[int, int]


class Game:
    """One game between the agents of a roster. The same config and actions give the same game."""

    def __init__(self, config: GameConfig | None = None, roster: Roster | None = None) -> None:
        self.config = config if config is not None else GameConfig.draw(0)
        self.roster = roster if roster is not None else Roster.full()
        self.world = World(self.config, self.roster)
        w = self.world
        self.perception = Perception(self.config, w.names, w.side, w.unum, w.scene.landmark_names, w.scene.landmarks)
        self.referee = Referee(self.config, w)
        self.recorder: Recorder | None = None  # observes every physics step from the side
        self.percepts: Percepts | None = None  # the last percepts delivered

    # ------------------------------------------------------------------ what the engine exposes
    @property
    def names(self) -> tuple[str, ...]:
        return self.world.names

    @property
    def n_agents(self) -> int:
        return self.world.n_players

    @property
    def sides(self) -> np.ndarray:
        """(A,) the side of every agent: 0 left, 1 right."""
        return self.world.side

    @property
    def objects(self) -> tuple[str, ...]:
        """The rows of every agent's vision: 8 landmarks, the ball, every player."""
        return self.perception.objects

    @property
    def playmode(self) -> str:
        return self.referee.playmode

    @property
    def game_time(self) -> float:
        return self.referee.game_time

    @property
    def score(self) -> tuple[int, int]:
        return tuple(self.referee.score)

    @property
    def game_over(self) -> bool:
        return self.referee.game_over

    def kick_off(self, side: int | None = None) -> None:
        """Start the game now instead of after the BeforeKickOff wait (the kick-off of `side`, 0 left or
        1 right, if given)."""
        self.referee.kick_off(side)

    def train(self, command: TrainerCommand) -> None:
        """Carry out a trainer's command (`soccer.protocol.monitor.parse_trainer`); ValueError, with nothing
        changed, for a kick-off outside BeforeKickOff, a player not in the game, or a place outside the walls
        or inside a body."""
        w = self.world
        if isinstance(command, KickOff):
            if self.playmode != "BeforeKickOff":
                raise ValueError(f"a kick-off is given from BeforeKickOff only, the play mode is {self.playmode}")
            self.kick_off(command.side)
        elif isinstance(command, PlayMode):
            self.referee.set_mode(command.mode)
        elif isinstance(command, PlaceAgent):
            who = np.flatnonzero((w.side == command.side) & (w.unum == command.unum))
            if not len(who):
                raise ValueError(f"no player {('left', 'right')[command.side]}_{command.unum} in this game")
            w.teleport(who, command.pos[None, :2], "trainer")
        elif isinstance(command, PlaceBall):
            w.set_ball(command.pos, command.vel)
        elif isinstance(command, DropBall):
            self.referee.drop_ball()
        else:
            raise ValueError(f"not a trainer command: {command!r}")

    # ------------------------------------------------------------------ the loop
    def reset(self, seed: int | None = None) -> Percepts:
        """Start the game again (the world at its start, the referee in BeforeKickOff) and return the
        first percepts, which carry GameInfo. With `seed`, every noise stream restarts from it (the
        field and the ball stay those of the config)."""
        if seed is not None:
            check_seed(seed)
            self.world.reseed(seed)
            self.perception.reseed(seed)
            self.referee.reseed(seed)
        self.world.reset()
        self.perception.reset()
        self.referee.reset()
        self._pending: deque[tuple[int, Actions]] = deque()
        self._captured: deque[tuple[int, Percepts]] = deque()
        self._n_percepts = 0
        self._reported = 0  # the world's teleports already reported by a percept
        self._unreported = np.zeros(self.n_agents, dtype=bool)  # told teleports of past cycles not yet reported
        self.percepts = self._capture()
        if self.recorder is not None:
            self.world.record(self.recorder)
        return self.percepts

    def step(self, actions: Actions) -> Cycle:
        """Run one percept cycle with these commands (they take effect after the action latency, with the
        precision of the server's text: `Actions.at_wire_precision`) and return what it did, with the
        percepts delivered by its end."""
        if not isinstance(actions, Actions) or len(actions) != self.n_agents:
            raise ValueError(f"step takes the Actions of all {self.n_agents} agents, got {actions!r}")
        actions = actions.at_wire_precision()
        w, timing, ref = self.world, self.config.timing, self.referee
        w.begin_cycle()
        ref.begin_cycle()
        kicked, caught = np.zeros(self.n_agents, dtype=bool), np.zeros(self.n_agents, dtype=bool)
        events, score = len(ref.events), self.score
        self._pending.append((w.step_index + timing.action_latency_steps, actions))
        end = w.step_index + timing.steps_per_percept
        sense = timing.sense_latency_steps
        while w.step_index < end:
            while self._pending and self._pending[0][0] <= w.step_index:
                k, c = self._apply(self._pending.popleft()[1])
                kicked |= k
                caught |= c
            # the next capture: a step c with (c + sense latency) a multiple of the percept interval
            cap = w.step_index + 1 + (-(w.step_index + 1 + sense)) % timing.steps_per_percept
            stop = min(end, cap, self._pending[0][0] if self._pending else end)
            n = stop - w.step_index
            w.step(n, self.recorder)
            self.referee.advance(n)
            if w.step_index == cap < end:
                self._captured.append((cap + sense, self._capture()))
        self.referee.after_cycle()  # before the cycle's last percept: it sees the referee's moves
        if (end + sense) % timing.steps_per_percept == 0:
            self._captured.append((end + sense, self._capture()))
        while self._captured and self._captured[0][0] <= w.step_index:
            self.percepts = self._captured.popleft()[1]
        teleports = w.take_teleports()
        for t in teleports[self._reported :]:  # made after the cycle's last capture: the next percept says so
            self._unreported[t.player] |= t.told
        self._reported = 0
        scored = tuple(int(x) for x in np.subtract(self.score, score))
        per_team = np.array([scored[0] - scored[1], scored[1] - scored[0]], dtype=np.float64)
        return Cycle(
            percepts=self.percepts,
            actions=actions,
            kicked=kicked,
            kicking=w.kick_until > w.step_index,
            caught=caught,
            touches=tuple(sorted(set(w.touches))),
            teleports=teleports,
            events=tuple(ref.events[events:]),
            scored=scored,
            reward=per_team[self.sides],
            step=w.step_index,
            time=w.time,
            game_time=self.game_time,
            playmode=self.playmode,
            score=self.score,
        )

    def _apply(self, a: Actions) -> tuple[np.ndarray, np.ndarray]:
        """The effectors, in the server's order, under the referee's permissions; the (A,) masks of
        the kicks and of the catch that took effect."""
        w, ref = self.world, self.referee
        if a.beam_mask.any() and ref.beam_allowed:
            w.beam(a.beam_mask, a.beam)
        w.drive(a.drive_mask, a.drive)
        none = np.zeros(self.n_agents, dtype=bool)
        kicked = none if ref.ball_held else w.kick(a.kick_mask, a.kick[:, 0], a.kick[:, 1])
        caught = w.catch(a.catch) if ref.catch_allowed else none
        w.pantilt(a.pantilt_mask, a.pantilt)
        speakers = np.flatnonzero(a.say != "")
        if len(speakers):
            self.perception.say(speakers, a.say[speakers], ref.game_time, w.time)
        return kicked, caught

    def _capture(self) -> Percepts:
        w = self.world
        moved, self._unreported = self._unreported, np.zeros(self.n_agents, dtype=bool)
        for t in w.teleports[self._reported :]:
            moved[t.player] |= t.told
        self._reported = len(w.teleports)
        p = self.perception.sense(
            self.referee.game_time,
            self.referee.playmode,
            self._n_percepts,
            w.player_pos,
            w.ball_pos,
            w.pan_tilt,
            w.battery,
            moved,
        )
        self._n_percepts += 1
        return p

    # ------------------------------------------------------------------ ground truth, for logs and scoring
    def ground_truth(self) -> dict[str, np.ndarray]:
        """Positions and velocities of the ball and every player (global frame)."""
        w = self.world
        return {"ball_pos": w.ball_pos, "ball_vel": w.ball_vel, "player_pos": w.player_pos, "player_vel": w.player_vel}

    def monitor(self) -> MonitorInfo:
        """The cycle as the monitor port shows it to viewers (`soccer.protocol.monitor`): every player with
        its side, unum and global position, the ball's, the game time, half, score and play mode."""
        w = self.world
        players = tuple((int(s), int(u), p.copy()) for s, u, p in zip(w.side, w.unum, w.player_pos))
        return MonitorInfo(self.game_time, self.referee.half, self.score, self.playmode, players, w.ball_pos.copy())

    def monitor_constants(self) -> dict[str, float]:
        """The constants of the monitor's Init message (`GameConfig.monitor_constants`)."""
        return self.config.monitor_constants()
