"""What an agent perceives (PROTOCOL.md section 5): Vision, GameState, AgentState and hear.

One representation: `Percepts` holds the arrays of a batch of agents (leading axis A); `Percepts[i]`
is agent i's `Percept`; `Percepts.observation()` is the dm_env observation, a dict of the same
arrays, and `Percepts.from_observation` reads one back. Vision is polar, (distance m, theta rad,
phi rad): theta is the object's horizontal angle in the agent's team frame minus pan, normalised to
(-pi, pi]; phi its elevation minus tilt. Objects are the 8 landmarks, the ball, then every player
(an agent never sees itself). Rows of unseen objects, and values a percept does not report, are NaN.

Heard messages are arrays with two slots per agent: slot 0 the agent's own team (its own message
included, flagged `hear_self`), slot 1 the opponents; the server delivers at most one message per
speaker team every 0.4 s, so a 0.2 s percept never holds more. An empty text means no message.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .constants import CATCH_MARGIN, DT, KICK_MARGIN, STEPS_PER_PERCEPT, TEMPERATURE
from .field import Field
from .playmodes import PLAY_MODES, mode_index
from .side import Side

OWN, OPPONENTS = 0, 1  # the two hear slots


@dataclass(frozen=True)
class GameInfo:
    """The constants the first GameState carries (m, kg), and who the agent is. The last four are
    not in the 2006 GameState (the server's fixed values are their defaults): the physics step, the
    percept interval and the kick and catch reach beyond contact."""

    unum: int
    side: Side
    field_length: float
    field_width: float
    field_height: float
    goal_width: float
    goal_depth: float
    goal_height: float
    border_size: float
    agent_mass: float
    agent_radius: float
    agent_max_speed: float
    ball_radius: float
    ball_mass: float
    step: float = DT
    percept_interval: float = DT * STEPS_PER_PERCEPT
    kick_margin: float = KICK_MARGIN
    catch_margin: float = CATCH_MARGIN

    def __post_init__(self) -> None:
        object.__setattr__(self, "side", Side.parse(self.side))

    @property
    def kick_reach(self) -> float:
        """Centre-to-centre distance (m) within which a kick takes effect."""
        return self.agent_radius + self.ball_radius + self.kick_margin

    @property
    def catch_reach(self) -> float:
        return self.agent_radius + self.ball_radius + self.catch_margin

    def field(self) -> Field:
        """The field this GameState describes (FIFA's penalty and centre dimensions)."""
        return Field(length=self.field_length, width=self.field_width, goal_width=self.goal_width,
                     goal_depth=self.goal_depth, goal_height=self.goal_height, border=self.border_size / 2,
                     wall_height=self.field_height)

    def as_array(self) -> np.ndarray:
        """The fields as numbers, in declaration order (side as 0/1)."""
        return np.array([float(getattr(self, f.name)) for f in dataclasses.fields(self)])

    @classmethod
    def from_array(cls, row) -> "GameInfo":
        values = dict(zip(INFO_FIELDS, (float(x) for x in row)))
        values["unum"], values["side"] = int(values["unum"]), Side(int(values["side"]))
        return cls(**values)


INFO_FIELDS = tuple(f.name for f in dataclasses.fields(GameInfo))


@dataclass(frozen=True)
class Heard:
    """A heard message: game time it was said, direction of the speaker in the listener's team frame
    (rad; None for the agent's own message) and the text."""

    time: float
    direction: float | None
    message: str


@dataclass(frozen=True, eq=False)
class Percept:
    """One agent's percept. `vision` (K, 3) and `seen` (K,) follow `objects` (K names)."""

    time: float
    playmode: str
    objects: tuple[str, ...]
    vision: np.ndarray
    seen: np.ndarray
    agent_state: bool  # pan_tilt, battery and temperature are reported in this percept
    pan_tilt: np.ndarray  # (2,) rad; integer degrees when rounding is on; NaN when not reported
    battery: float
    temperature: float
    hear: tuple[Heard, ...] = ()
    info: GameInfo | None = None
    teleported: bool = False  # moved by the rules since the last percept (not in the 2006 protocol)

    def polar(self, name: str) -> np.ndarray | None:
        """(d, theta, phi) of a named object, or None if it was not seen."""
        k = self.objects.index(name)
        return self.vision[k] if self.seen[k] else None


@dataclass(frozen=True, eq=False)
class Percepts:
    """The percepts of A agents of one cycle. Arrays have a leading agent axis."""

    time: float
    playmode: str
    objects: tuple[str, ...]
    vision: np.ndarray  # (A, K, 3)
    seen: np.ndarray  # (A, K)
    agent_state: bool
    pan_tilt: np.ndarray  # (A, 2)
    battery: np.ndarray  # (A,)
    hear_time: np.ndarray  # (A, 2) game time said; NaN: no message in the slot
    hear_direction: np.ndarray  # (A, 2) rad, listener's team frame; NaN for its own message
    hear_self: np.ndarray  # (A, 2) bool
    hear_message: np.ndarray  # (A, 2) str, "" when none
    info: tuple[GameInfo, ...] | None  # in the first percept after init only
    teleported: np.ndarray  # (A,) moved by the rules since the last percept

    def __len__(self) -> int:
        return self.vision.shape[0]

    def __getitem__(self, i: int) -> Percept:
        heard = sorted((float(self.hear_time[i, s]), s) for s in (OWN, OPPONENTS) if self.hear_message[i, s])
        hear = tuple(Heard(t, None if self.hear_self[i, s] else float(self.hear_direction[i, s]),
                           str(self.hear_message[i, s])) for t, s in heard)
        return Percept(
            time=self.time,
            playmode=self.playmode,
            objects=self.objects,
            vision=self.vision[i],
            seen=self.seen[i],
            agent_state=self.agent_state,
            pan_tilt=self.pan_tilt[i],
            battery=float(self.battery[i]),
            temperature=TEMPERATURE if self.agent_state else math.nan,
            hear=hear,
            info=None if self.info is None else self.info[i],
            teleported=bool(self.teleported[i]),
        )

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def take(self, agents) -> "Percepts":
        """The percepts of some of the agents (an index array or mask), e.g. one team's."""
        idx = np.arange(len(self))[agents]
        arrays = {f: getattr(self, f)[idx] for f in _PER_AGENT}
        info = None if self.info is None else tuple(self.info[i] for i in idx)
        return dataclasses.replace(self, info=info, **arrays)

    # ------------------------------------------------------------------ dm_env observation
    def observation(self) -> dict[str, np.ndarray]:
        """The dm_env observation: a dict of arrays that conforms to `layout(A, K)`."""
        n = len(self)
        info = np.full((n, len(INFO_FIELDS)), np.nan)
        if self.info is not None:
            info[:] = [g.as_array() for g in self.info]
        obs = {f: getattr(self, f) for f in _PER_AGENT}
        obs.update(time=np.float64(self.time), playmode=np.int64(mode_index(self.playmode)),
                   agent_state=np.bool_(self.agent_state), info=info)
        return obs

    @classmethod
    def from_observation(cls, obs: dict, objects: tuple[str, ...]) -> "Percepts":
        """Percepts from a dm_env observation (`objects` names the rows of vision)."""
        info = obs["info"]
        present = np.isfinite(info).all(axis=1)
        return cls(time=float(obs["time"]), playmode=PLAY_MODES[int(obs["playmode"])], objects=tuple(objects),
                   agent_state=bool(obs["agent_state"]),
                   info=tuple(GameInfo.from_array(row) for row in info) if present.all() else None,
                   **{f: np.asarray(obs[f]) for f in _PER_AGENT})


_PER_AGENT = ("vision", "seen", "pan_tilt", "battery", "hear_time", "hear_direction", "hear_self", "hear_message",
              "teleported")


def layout(n_agents: int, n_objects: int) -> dict[str, tuple[tuple[int, ...], type, object, object]]:
    """(shape, dtype, minimum, maximum) of every observation array; bounds None where unbounded.
    Floats may be NaN where a value is not reported."""
    a, k = n_agents, n_objects
    return {
        "time": ((), np.float64, 0.0, None),
        "playmode": ((), np.int64, 0, len(PLAY_MODES) - 1),
        "vision": ((a, k, 3), np.float64, None, None),
        "seen": ((a, k), np.bool_, None, None),
        "agent_state": ((), np.bool_, None, None),
        "pan_tilt": ((a, 2), np.float64, None, None),
        "battery": ((a,), np.float64, None, None),
        "hear_time": ((a, 2), np.float64, None, None),
        "hear_direction": ((a, 2), np.float64, None, None),
        "hear_self": ((a, 2), np.bool_, None, None),
        "hear_message": ((a, 2), str, None, None),
        "info": ((a, len(INFO_FIELDS)), np.float64, None, None),
        "teleported": ((a,), np.bool_, None, None),
    }
