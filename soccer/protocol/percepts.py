"""What an agent perceives (docs/protocol.md section 5): Vision, GameState, AgentState and hear.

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
import functools
import math
from dataclasses import MISSING, dataclass

import numpy as np

from .actions import check_message
from .constants import (
    CATCH_MARGIN,
    DT,
    KICK_MARGIN,
    MAX_TEAM_SIZE,
    PAN_LIMIT,
    STEPS_PER_PERCEPT,
    TEMPERATURE,
    TILT_LIMIT,
    check_ranges,
    range_of,
    ranged,
    reach,
)
from .field import Field
from .playmodes import PLAY_MODES, mode_index
from .side import Side

OWN, OPPONENTS = 0, 1  # the two hear slots


def _scaled(rule: tuple, k: float) -> tuple:
    lo, hi, unit, integer = rule
    return lo * k, hi * k, unit, integer


@dataclass(frozen=True)
class GameInfo:
    """The constants the first GameState carries (m, kg), and who the agent is. The last four are
    not in the 2006 GameState (the server's fixed values are their defaults): the physics step, the
    percept interval and the kick and catch reach beyond contact. Every value must lie in the range
    the world accepts for it (the field's ranges are `Field`'s; the bodies' ranges are stated here
    and used by the world's configuration); ValueError naming the value and the range otherwise."""

    unum: int = ranged(MISSING, 1, MAX_TEAM_SIZE, integer=True)
    side: Side
    field_length: float = ranged(MISSING, *range_of(Field, "length"))
    field_width: float = ranged(MISSING, *range_of(Field, "width"))
    field_height: float = ranged(MISSING, *range_of(Field, "wall_height"))
    goal_width: float = ranged(MISSING, *range_of(Field, "goal_width"))
    goal_depth: float = ranged(MISSING, *range_of(Field, "goal_depth"))
    goal_height: float = ranged(MISSING, *range_of(Field, "goal_height"))
    border_size: float = ranged(MISSING, *_scaled(range_of(Field, "border"), 2.0))  # walls to walls minus lines
    agent_mass: float = ranged(MISSING, 20.0, 300.0, "kg")
    agent_radius: float = ranged(MISSING, 0.1, 0.5, "m")
    agent_max_speed: float = ranged(MISSING, 1.0, 20.0, "m/s")
    ball_radius: float = ranged(MISSING, 0.05, 0.3, "m")
    # within a factor of about two of a football: below 0.2 kg a full kick exceeds the 30 m/s up to
    # which the contacts are tested not to let the ball through posts and nets
    ball_mass: float = ranged(MISSING, 0.2, 2.0, "kg")
    step: float = ranged(DT, 1e-4, 1.0, "s")
    percept_interval: float = ranged(DT * STEPS_PER_PERCEPT, DT, 100 * DT, "s")
    kick_margin: float = ranged(KICK_MARGIN, 0.0, 0.5, "m")
    catch_margin: float = ranged(CATCH_MARGIN, 0.0, 2.0, "m")

    def __post_init__(self) -> None:
        check_ranges(self, "GameInfo")
        object.__setattr__(self, "side", Side.parse(self.side))

    @property
    def kick_reach(self) -> float:
        """Centre-to-centre distance (m) within which a kick takes effect."""
        return reach(self.agent_radius, self.ball_radius, self.kick_margin)

    @property
    def catch_reach(self) -> float:
        return reach(self.agent_radius, self.ball_radius, self.catch_margin)

    def field(self) -> Field:
        """The field this GameState describes (FIFA's penalty and centre dimensions)."""
        return Field(
            length=self.field_length,
            width=self.field_width,
            goal_width=self.goal_width,
            goal_depth=self.goal_depth,
            goal_height=self.goal_height,
            border=self.border_size / 2,
            wall_height=self.field_height,
        )

    def as_array(self) -> np.ndarray:
        """The fields as numbers, in declaration order (side as 0/1)."""
        return np.array([float(getattr(self, f.name)) for f in dataclasses.fields(self)])

    @classmethod
    def from_array(cls, row) -> GameInfo:
        values = dict(zip(INFO_FIELDS, (float(x) for x in row)))
        values["unum"], values["side"] = int(values["unum"]), Side(int(values["side"]))
        return cls(**values)


INFO_FIELDS = tuple(f.name for f in dataclasses.fields(GameInfo))


@functools.lru_cache(maxsize=64)
def _object_sides(objects: tuple[str, ...]) -> np.ndarray:
    out = np.array([0 if n.startswith("left_") else 1 if n.startswith("right_") else -1 for n in objects])
    out.setflags(write=False)
    return out


def object_sides(objects: tuple[str, ...]) -> np.ndarray:
    """(K,) the side of every vision row: 0 a left player, 1 a right player, -1 a landmark or the ball."""
    return _object_sides(tuple(objects))


@dataclass(frozen=True)
class Heard:
    """A heard message: game time it was said, direction of the speaker in the listener's team frame
    (rad; None for the agent's own message), the text, and whether a team-mate said it (`own`; the
    agent's own message is its team's)."""

    time: float
    direction: float | None
    message: str
    own: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "time", _number("hear time", self.time, 0.0, math.inf))
        if self.direction is not None:
            object.__setattr__(self, "direction", _number("hear direction", self.direction, -math.pi, math.pi))
        check_message(self.message)
        _check_bool("own", self.own, ())
        if self.direction is None and not self.own:
            raise ValueError("the agent's own message (direction None) is its own team's: own must be True")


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

    def __post_init__(self) -> None:
        _check_common(self, ())
        if self.agent_state:
            object.__setattr__(self, "temperature", _number("temperature", self.temperature, -math.inf, math.inf))
        elif not math.isnan(self.temperature):
            raise ValueError(f"temperature must be NaN in a percept without AgentState, got {self.temperature!r}")
        if not isinstance(self.hear, tuple) or not all(isinstance(h, Heard) for h in self.hear):
            raise ValueError(f"hear must be a tuple of Heard, got {self.hear!r}")
        if len(self.hear) > 2 or sum(h.own for h in self.hear) > 1 or sum(not h.own for h in self.hear) > 1:
            raise ValueError(
                f"a percept holds at most two heard messages, one per team (the agent's own is its team's), "
                f"got {[(h.message, h.own) for h in self.hear]}"
            )
        # in the order of a batch's slots: by the time said, the agent's own team first
        object.__setattr__(self, "hear", tuple(sorted(self.hear, key=lambda h: (h.time, not h.own))))
        if self.info is not None and not isinstance(self.info, GameInfo):
            raise ValueError(f"info must be a GameInfo or None, got {self.info!r}")
        _check_bool("teleported", self.teleported, ())

    @property
    def object_sides(self) -> np.ndarray:
        """(K,) the side of every vision row (`object_sides`)."""
        return object_sides(self.objects)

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

    def __post_init__(self) -> None:
        a = np.shape(self.vision)[0] if np.ndim(self.vision) == 3 else -1
        if a < 0:
            raise ValueError(f"vision must have shape (A, K, 3), got {np.shape(self.vision)}")
        _check_common(self, (a,))
        _check_hear(self, a)
        if self.info is not None and (
            not isinstance(self.info, tuple)
            or len(self.info) != a
            or not all(isinstance(g, GameInfo) for g in self.info)
        ):
            raise ValueError(f"info must be None or a tuple of {a} GameInfo, got {self.info!r}")
        _check_bool("teleported", self.teleported, (a,))

    def __len__(self) -> int:
        return self.vision.shape[0]

    @property
    def object_sides(self) -> np.ndarray:
        """(K,) the side of every vision row (`object_sides`)."""
        return object_sides(self.objects)

    def __getitem__(self, i: int) -> Percept:
        heard = sorted((float(self.hear_time[i, s]), s) for s in (OWN, OPPONENTS) if self.hear_message[i, s])
        hear = tuple(
            Heard(
                t,
                None if self.hear_self[i, s] else float(self.hear_direction[i, s]),
                str(self.hear_message[i, s]),
                own=s == OWN,
            )
            for t, s in heard
        )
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

    @classmethod
    def of(cls, percepts) -> Percepts:
        """The batch of some agents' `Percept`s of one cycle (same time, play mode, objects and AgentState
        reporting; the first percepts' info with all or none): `Percepts.of(list(p)) == p`. (A batch holds no
        temperature: the server's is a constant.)"""
        ps = list(percepts)
        if not ps or not all(isinstance(p, Percept) for p in ps):
            raise ValueError(f"Percepts.of takes one or more Percept, got {percepts!r}")
        first = ps[0]
        for p in ps[1:]:
            if (p.time, p.playmode, p.objects, p.agent_state) != (
                first.time,
                first.playmode,
                first.objects,
                first.agent_state,
            ):
                raise ValueError("the percepts of a batch share time, play mode, objects and AgentState reporting")
        if len({p.info is None for p in ps}) > 1:
            raise ValueError("either every percept of a batch carries GameInfo or none does")
        n = len(ps)
        h_time, h_dir = np.full((n, 2), np.nan), np.full((n, 2), np.nan)
        h_self, h_msg = np.zeros((n, 2), dtype=bool), np.full((n, 2), "", dtype=object)
        for i, p in enumerate(ps):
            for h in p.hear:
                s = OWN if h.own else OPPONENTS
                h_time[i, s], h_msg[i, s], h_self[i, s] = h.time, h.message, h.direction is None
                h_dir[i, s] = np.nan if h.direction is None else h.direction
        return cls(
            time=first.time,
            playmode=first.playmode,
            objects=first.objects,
            vision=np.stack([p.vision for p in ps]),
            seen=np.stack([p.seen for p in ps]),
            agent_state=first.agent_state,
            pan_tilt=np.stack([p.pan_tilt for p in ps]),
            battery=np.array([p.battery for p in ps]),
            hear_time=h_time,
            hear_direction=h_dir,
            hear_self=h_self,
            hear_message=h_msg,
            info=None if first.info is None else tuple(p.info for p in ps),
            teleported=np.array([p.teleported for p in ps]),
        )

    def take(self, agents) -> Percepts:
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
        obs.update(
            time=np.float64(self.time),
            playmode=np.int64(mode_index(self.playmode)),
            agent_state=np.bool_(self.agent_state),
            info=info,
        )
        return obs

    @classmethod
    def from_observation(cls, obs: dict, objects: tuple[str, ...]) -> Percepts:
        """Percepts from a dm_env observation (`objects` names the rows of vision)."""
        info = obs["info"]
        present = np.isfinite(info).all(axis=1)
        mode = int(obs["playmode"])
        if not 0 <= mode < len(PLAY_MODES):
            raise ValueError(f"playmode must be one of the server's play modes (0-{len(PLAY_MODES) - 1}), got {mode}")
        return cls(
            time=float(obs["time"]),
            playmode=PLAY_MODES[mode],
            objects=tuple(objects),
            agent_state=bool(obs["agent_state"]),
            info=tuple(GameInfo.from_array(row) for row in info) if present.all() else None,
            **{f: np.asarray(obs[f]) for f in _PER_AGENT},
        )


# ---------------------------------------------------------------------- the rules of a percept
def _number(name: str, value, lo: float, hi: float) -> float:
    """`value` as a float if it is a real number in [lo, hi], else ValueError naming it and the rule."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and lo <= v <= hi):
        rule = "" if (lo, hi) == (-math.inf, math.inf) else f" in [{lo:g}, {hi:g}]"
        raise ValueError(f"{name} must be a finite number{rule}, got {v!r}")
    return v


def _array(name: str, value, shape: tuple, kind: str) -> np.ndarray:
    """`value` as an array of `shape` whose dtype is of `kind` ("f" float, "b" bool), else ValueError."""
    v = np.asarray(value)
    ok = v.dtype.kind == "b" if kind == "b" else v.dtype.kind in "fiu"
    if v.shape != shape or not ok:
        what = "booleans" if kind == "b" else "real numbers"
        raise ValueError(f"{name} must be an array of {what} of shape {shape}, got {v.dtype} of shape {v.shape}")
    return v


def _check_bool(name: str, value, shape: tuple) -> None:
    if shape == ():
        if not isinstance(value, (bool, np.bool_)):
            raise ValueError(f"{name} must be True or False, got {value!r}")
    else:
        _array(name, value, shape, "b")


def _within(name: str, values: np.ndarray, lo: float, hi: float) -> None:
    """ValueError unless every value is finite and in [lo, hi]."""
    bad = ~(np.isfinite(values) & (values >= lo) & (values <= hi))
    if bad.any():
        raise ValueError(f"{name} must be finite and in [{lo:g}, {hi:g}], got {values[bad].flat[0]!r}")


@functools.lru_cache(maxsize=64)
def _vision_bounds(k: int) -> tuple[np.ndarray, np.ndarray]:
    """The bounds of a seen row's (d, theta, phi), repeated for k objects (the largest float excludes inf)."""
    return np.tile([0.0, -math.pi, -math.pi], k), np.tile([np.finfo(float).max, math.pi, math.pi], k)


_PAN_TILT_LIMIT = np.array([PAN_LIMIT, TILT_LIMIT])


def _check_common(p, lead: tuple) -> None:
    """The rules a `Percept` (lead ()) and a `Percepts` (lead (A,)) share: time, play mode, objects,
    vision (seen rows finite, d >= 0 m, angles in [-pi, pi]; unseen rows NaN) and AgentState
    (reported: pan and tilt within their limits, battery 0-100 %; not reported: NaN)."""
    _number("time", p.time, 0.0, math.inf)
    if p.playmode not in PLAY_MODES:
        raise ValueError(f"playmode must be one of the server's play modes, got {p.playmode!r}")
    k = _check_objects(p.objects)
    vision = _array("vision", p.vision, (*lead, k, 3), "f")
    seen = _array("seen", p.seen, (*lead, k), "b")
    lo, hi = _vision_bounds(k)
    flat = vision.reshape(*lead, 3 * k)  # (A, 3K): numpy's loops are slow along an axis of 3
    if not np.where(np.repeat(seen, 3, axis=-1), (flat >= lo) & (flat <= hi), np.isnan(flat)).all():
        # the common case passes in that one test; this finds the rule that failed
        rows = vision[seen]
        _within("a seen object's distance", rows[:, 0], 0.0, math.inf)
        _within("a seen object's angles", rows[:, 1:], -math.pi, math.pi)
        raise ValueError("vision must be NaN in the rows of objects not seen")
    _check_bool("agent_state", p.agent_state, ())
    pan_tilt = _array("pan_tilt", p.pan_tilt, (*lead, 2), "f")
    battery = _array("battery", p.battery, lead, "f")
    if p.agent_state:
        if (np.abs(pan_tilt) <= _PAN_TILT_LIMIT).all() and ((battery >= 0) & (battery <= 100)).all():
            return
        _within("pan", pan_tilt[..., 0], -PAN_LIMIT, PAN_LIMIT)
        _within("tilt", pan_tilt[..., 1], -TILT_LIMIT, TILT_LIMIT)
        _within("battery", battery, 0.0, 100.0)
    elif not (np.isnan(pan_tilt).all() and np.isnan(battery).all()):
        raise ValueError("pan_tilt and battery must be NaN in a percept without AgentState")


def _check_hear(p: Percepts, a: int) -> None:
    """The heard-message slots: an empty slot is ("", NaN time and direction, not self); a message
    is legal, with a finite time >= 0 and a direction in [-pi, pi] (NaN when the agent's own)."""
    message = _array_of_text("hear_message", p.hear_message, (a, 2))
    time = _array("hear_time", p.hear_time, (a, 2), "f")
    direction = _array("hear_direction", p.hear_direction, (a, 2), "f")
    me = _array("hear_self", p.hear_self, (a, 2), "b")
    full = message != ""
    if not full.any() and np.isnan(time).all() and np.isnan(direction).all() and not me.any():
        return  # no message: the common case
    if not (np.isnan(time[~full]).all() and np.isnan(direction[~full]).all() and not me[~full].any()):
        raise ValueError("an empty hear slot must have NaN time and direction and hear_self False")
    for text in message[full]:
        check_message(text)
    _within("hear time", time[full], 0.0, math.inf)
    _within("hear direction", direction[full & ~me], -math.pi, math.pi)
    if not np.isnan(direction[full & me]).all():
        raise ValueError("hear_direction must be NaN for the agent's own message")


@functools.lru_cache(maxsize=64)
def _distinct_names(objects: tuple) -> bool:
    return all(isinstance(n, str) for n in objects) and len(set(objects)) == len(objects)


def _check_objects(objects) -> int:
    """The number of objects, if they are a tuple of distinct names (a game's few tuples, checked once)."""
    if not isinstance(objects, tuple) or not _distinct_names(objects):
        raise ValueError(f"objects must be a tuple of distinct names, got {objects!r}")
    return len(objects)


def _array_of_text(name: str, value, shape: tuple) -> np.ndarray:
    """An array of texts (its non-empty ones are checked as messages, which refuses what is not text)."""
    v = np.asarray(value)
    if v.shape != shape or v.dtype.kind not in "UO":
        raise ValueError(f"{name} must be an array of texts of shape {shape}, got {v.dtype} of shape {v.shape}")
    return v


_PER_AGENT = (
    "vision",
    "seen",
    "pan_tilt",
    "battery",
    "hear_time",
    "hear_direction",
    "hear_self",
    "hear_message",
    "teleported",
)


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
