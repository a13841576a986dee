"""The dm_env environment: one game, all agents stepping together one percept cycle (0.2 s) at a time.

`step(actions)` takes one `Action` (or None) per agent, in world order (`env.names`); every
`TimeStep.observation` is the `Percepts` of all agents (`observation[i]` is agent i's percept);
the reward is +1 for every agent of a team that scored in the cycle and -1 for the other team's.
Ground truth is on `env.world` and `env.ground_truth()`, never in an observation.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Sequence

import dm_env
import numpy as np
from dm_env import specs

from .config import GameConfig
from .perception import Perception, Percepts
from .referee import Referee
from .roster import Roster
from .world import Recorder, World


def _vector(name: str, value, size: int) -> tuple[float, ...] | None:
    if value is None:
        return None
    try:
        v = tuple(float(x) for x in value)
    except TypeError:
        raise ValueError(f"{name} must be a sequence of {size} numbers, got {value!r}") from None
    if len(v) != size:
        raise ValueError(f"{name} must have {size} numbers, got {len(v)}: {value!r}")
    if not all(math.isfinite(x) for x in v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


@dataclass(frozen=True)
class Action:
    """One agent's effector commands for one cycle; None leaves an effector alone.

    drive: (x, y, z) percent of F_dmax in the team frame (persistent until changed);
    kick: (elevation rad, power percent); beam: (x, y, z) m in the team frame (BeforeKickOff only);
    pantilt: (dpan, dtilt) rad, relative; say: message text; catch: the keeper's catch.
    """

    drive: tuple[float, float, float] | None = None
    kick: tuple[float, float] | None = None
    beam: tuple[float, float, float] | None = None
    pantilt: tuple[float, float] | None = None
    say: str | None = None
    catch: bool = False

    def __post_init__(self) -> None:
        for name, size in (("drive", 3), ("kick", 2), ("beam", 3), ("pantilt", 2)):
            object.__setattr__(self, name, _vector(name, getattr(self, name), size))
        if self.say is not None and not isinstance(self.say, str):
            raise ValueError(f"say must be a string, got {self.say!r}")
        if not isinstance(self.catch, (bool, np.bool_)):
            raise ValueError(f"catch must be True or False, got {self.catch!r}")


@dataclass
class _Batch:
    """The actions of all agents as arrays, with masks of who used which effector."""

    drive_mask: np.ndarray
    drive: np.ndarray
    kick_mask: np.ndarray
    kick: np.ndarray
    beam_mask: np.ndarray
    beam: np.ndarray
    pantilt_mask: np.ndarray
    pantilt: np.ndarray
    catch_mask: np.ndarray
    say: list[tuple[int, str]]

    @classmethod
    def of(cls, actions: Sequence[Action | None], n: int) -> "_Batch":
        if len(actions) != n:
            raise ValueError(f"expected one action per agent ({n}), got {len(actions)}")
        arrays = {}
        for name, size in (("drive", 3), ("kick", 2), ("beam", 3), ("pantilt", 2)):
            mask = np.zeros(n, dtype=bool)
            vals = np.zeros((n, size))
            for i, a in enumerate(actions):
                if a is not None and not isinstance(a, Action):
                    raise ValueError(f"action {i} must be an Action or None, got {type(a).__name__}")
                v = None if a is None else getattr(a, name)
                if v is not None:
                    mask[i], vals[i] = True, v
            arrays[name + "_mask"], arrays[name] = mask, vals
        catch = np.array([a is not None and bool(a.catch) for a in actions])
        say = [(i, a.say) for i, a in enumerate(actions) if a is not None and a.say is not None]
        return cls(catch_mask=catch, say=say, **arrays)


class SoccerEnv(dm_env.Environment):
    """A headless game. `config` fixes field, ball mass, noise, timing and seed; `roster` who plays
    (default: 11 v 11). The same config and actions give the same trajectory."""

    def __init__(self, config: GameConfig | None = None, roster: Roster | None = None) -> None:
        self.config = config if config is not None else GameConfig.draw(0)
        self.roster = roster if roster is not None else Roster.full()
        self.rng = np.random.default_rng(self.config.seed)
        self.world = World(self.config, self.roster, self.rng)
        w = self.world
        self.perception = Perception(self.config, w.names, w.side, w.unum, w.scene.landmark_names,
                                     w.scene.landmarks, self.rng)
        self.referee = Referee(self.config, self.rng)
        self.recorder: Recorder | None = None
        self._needs_reset = True

    # ------------------------------------------------------------------ properties
    @property
    def names(self) -> tuple[str, ...]:
        return self.world.names

    @property
    def n_agents(self) -> int:
        return self.world.n_players

    @property
    def playmode(self) -> str:
        return self.referee.playmode

    @property
    def game_time(self) -> float:
        return self.referee.game_time

    def ground_truth(self) -> dict[str, np.ndarray]:
        """Positions and velocities of the ball and every player (global frame): for logs and scoring."""
        w = self.world
        return {"ball_pos": w.ball_pos, "ball_vel": w.ball_vel, "player_pos": w.player_pos, "player_vel": w.player_vel}

    def kick_off(self) -> None:
        """Start the game now instead of after the BeforeKickOff wait."""
        self.referee.kick_off()

    # ------------------------------------------------------------------ dm_env
    def reset(self) -> dm_env.TimeStep:
        self.world.reset()
        self.perception.reset()
        self.referee.reset(self.world)
        self._pending: deque[tuple[int, _Batch]] = deque()
        self._said: list[tuple[int, str, float]] = []
        self._captured: deque[tuple[int, Percepts]] = deque()
        self._n_percepts = 0
        self._seen_teleports = 0
        self._needs_reset = False
        self._last = self._capture()
        if self.recorder is not None:
            self.recorder(self.world.time, *self.world.body_states())
        return dm_env.restart(self._last)

    def step(self, actions: Sequence[Action | None]) -> dm_env.TimeStep:
        """Run one percept cycle with these commands (they take effect after the action latency)."""
        if self._needs_reset:
            return self.reset()
        batch = _Batch.of(actions, self.n_agents)  # raises before anything changes
        w, timing = self.world, self.config.timing
        score = list(self.referee.score)
        w.begin_cycle()
        self.referee.begin_cycle()
        self._pending.append((w.step_index + timing.action_latency_steps, batch))
        end = w.step_index + timing.steps_per_percept
        sense = timing.sense_latency_steps
        while w.step_index < end:
            while self._pending and self._pending[0][0] <= w.step_index:
                self._apply(self._pending.popleft()[1])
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
            self._last = self._captured.popleft()[1]
        # +1 to every agent of a team that scored in this cycle, -1 to the other team's
        scored = np.subtract(self.referee.score, score)
        reward = (scored[w.side] - scored[1 - w.side]).astype(float)
        if self.referee.game_over:
            self._needs_reset = True
            return dm_env.termination(reward, self._last)
        return dm_env.transition(reward, self._last)

    def _apply(self, b: _Batch) -> None:
        w, ref = self.world, self.referee
        if b.beam_mask.any() and ref.beam_allowed:
            w.beam(b.beam_mask, b.beam)
        w.drive(b.drive_mask, b.drive)
        if not ref.ball_held:
            for i in np.flatnonzero(w.kick(b.kick_mask, b.kick[:, 0], b.kick[:, 1])):
                ref.touch(int(i), w.step_index)
        if ref.catch_allowed:
            for i in np.flatnonzero(w.catch(b.catch_mask)):
                ref.touch(int(i), w.step_index)
        w.pantilt(b.pantilt_mask, b.pantilt)
        self._said.extend((i, text, ref.game_time) for i, text in b.say)

    def _capture(self) -> Percepts:
        w = self.world
        pos = w.player_pos
        heard = self.perception.hear(self._said, pos)
        self._said = []
        teleported = np.zeros(self.n_agents, dtype=bool)
        teleported[[t.player for t in w.teleports[self._seen_teleports:]]] = True
        self._seen_teleports = len(w.teleports)
        p = self.perception.sense(self.referee.game_time, self.referee.playmode, self._n_percepts, pos, w.ball_pos,
                                  w.pan_tilt, w.battery, heard, teleported)
        self._n_percepts += 1
        return p

    # ------------------------------------------------------------------ specs
    def observation_spec(self):
        a, k = self.n_agents, len(self.perception.objects)
        return {
            "time": specs.Array((), float, "time"),
            "playmode": specs.StringArray((), name="playmode"),
            "vision": specs.Array((a, k, 3), float, "vision"),
            "seen": specs.Array((a, k), bool, "seen"),
            "pan_tilt": specs.Array((a, 2), float, "pan_tilt"),
            "battery": specs.Array((a,), float, "battery"),
            "teleported": specs.Array((a,), bool, "teleported"),
        }

    def action_spec(self):
        deg = math.radians
        one = {
            "drive": specs.BoundedArray((3,), float, -100.0, 100.0, "drive"),
            "kick": specs.BoundedArray((2,), float, [0.0, 1.0], [deg(50.0), 100.0], "kick"),
            "beam": specs.Array((3,), float, "beam"),
            "pantilt": specs.BoundedArray((2,), float, [-deg(90), -deg(10)], [deg(90), deg(10)], "pantilt"),
            "say": specs.StringArray((), name="say"),
            "catch": specs.Array((), bool, "catch"),
        }
        return tuple(dict(one) for _ in range(self.n_agents))

    def reward_spec(self):
        return specs.Array((self.n_agents,), float, "reward")

    def discount_spec(self):
        return specs.BoundedArray((), float, 0.0, 1.0, "discount")
