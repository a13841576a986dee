"""Effector commands (docs/protocol.md section 4). `Actions` holds the commands of a batch of agents as
arrays, with a mask per effector saying who used it: it is what the game engine takes and what the
dm_env action is (a dict of the same arrays). `Action` is one agent's commands, a convenience that
converts to it.

Units: drive (x, y, z) percent of F_dmax in the team frame (persistent until changed; z ignored);
kick (elevation rad, power percent); beam (x, y, z) m in the team frame (BeforeKickOff only);
pantilt (dpan, dtilt) rad, relative; say: one message; catch: the keeper's catch. Out-of-range
values are clamped by the server as docs/protocol.md says; values that are not finite numbers, and
illegal messages, are refused here with a ValueError naming them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from dataclasses import replace as dataclasses_replace
from numbers import Real

import numpy as np

from .constants import (
    DRIVE_MAX,
    KICK_ELEVATION_MAX,
    KICK_POWER_MAX,
    KICK_POWER_MIN,
    MAX_MESSAGE,
    PAN_STEP_MAX,
    TILT_STEP_MAX,
)
from .precision import wire_many

VECTORS = (("drive", 3), ("kick", 2), ("beam", 3), ("pantilt", 2))


def legal_message(message) -> bool:
    """A `say` message: one token of printable ASCII without space or parentheses, 1-20 characters."""
    return (
        isinstance(message, str)
        and 0 < len(message) <= MAX_MESSAGE
        and message.isascii()
        and message.isprintable()
        and " " not in message
        and "(" not in message
        and ")" not in message
    )


def check_message(message) -> str:
    """`message` if it is legal, else ValueError saying why."""
    if not legal_message(message):
        shown = message if not isinstance(message, str) or len(message) <= 40 else message[:40] + "..."
        raise ValueError(
            f"say message must be 1-{MAX_MESSAGE} printable ASCII characters without spaces or "
            f"parentheses, got {shown!r}"
        )
    return message


def clip_drive(v: np.ndarray) -> np.ndarray:
    """Drive commands (..., 3) with the length of each clipped to 100, as the 2006 server did: the
    whole (x, y, z) vector counts, so (100, 0, 100) drives at 70.7 % along x (z itself cannot lift a
    sphere). Computed without overflow for any finite command."""
    v = np.asarray(v, float)
    if np.abs(v).max(initial=0.0) < 1e150:  # squares cannot overflow
        length = np.sqrt(np.einsum("...i,...i->...", v, v))[..., None]
    else:
        scale = np.abs(v).max(axis=-1, keepdims=True)
        length = scale * np.linalg.norm(v / np.where(scale > 0, scale, 1.0), axis=-1, keepdims=True)
    over = length > DRIVE_MAX
    if not over.any():
        return v.copy()
    return np.where(over, v / np.where(length > 0, length, 1.0) * DRIVE_MAX, v)


def persistent_drive(drive: np.ndarray, actions: Actions) -> np.ndarray:
    """The drives (A, 2) in force after `actions`: a drive command (clipped as the server clips it,
    z dropped) replaces the last one, which persists until then."""
    m = actions.drive_mask
    if not m.any():
        return drive
    out = drive.copy()
    out[m] = clip_drive(actions.drive[m])[:, :2]
    return out


def _vector(name: str, value, size: int) -> tuple[float, ...] | None:
    """A command's numbers as a tuple of `size` finite floats; None stays None."""
    if value is None:
        return None
    if isinstance(value, (str, bytes, bytearray, set, frozenset, dict)) or not hasattr(value, "__len__"):
        raise ValueError(f"{name} must be a sequence of {size} numbers, got {value!r}")
    items = list(value)
    if len(items) != size:
        raise ValueError(f"{name} must have {size} numbers, got {len(items)}: {value!r}")
    if not all(isinstance(x, (Real, np.floating, np.integer)) and not isinstance(x, (bool, np.bool_)) for x in items):
        raise ValueError(f"{name} must be a sequence of {size} numbers, got {value!r}")
    v = tuple(float(x) for x in items)
    if not all(math.isfinite(x) for x in v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


@dataclass(frozen=True)
class Action:
    """One agent's effector commands for one cycle; None leaves an effector alone."""

    drive: tuple[float, float, float] | None = None
    kick: tuple[float, float] | None = None
    beam: tuple[float, float, float] | None = None
    pantilt: tuple[float, float] | None = None
    say: str | None = None
    catch: bool = False

    def __post_init__(self) -> None:
        for name, size in VECTORS:
            object.__setattr__(self, name, _vector(name, getattr(self, name), size))
        if self.say is not None:
            check_message(self.say)
        if not isinstance(self.catch, (bool, np.bool_)):
            raise ValueError(f"catch must be True or False, got {self.catch!r}")
        object.__setattr__(self, "catch", bool(self.catch))


@dataclass(frozen=True, eq=False)
class Actions:
    """The commands of A agents: an array and a mask per effector, `catch` (A,) and `say` (A,) texts
    ("" says nothing). Values in unmasked rows are ignored."""

    drive: np.ndarray  # (A, 3)
    drive_mask: np.ndarray  # (A,)
    kick: np.ndarray  # (A, 2)
    kick_mask: np.ndarray
    beam: np.ndarray  # (A, 3)
    beam_mask: np.ndarray
    pantilt: np.ndarray  # (A, 2)
    pantilt_mask: np.ndarray
    catch: np.ndarray  # (A,) bool
    say: np.ndarray  # (A,) str

    def __post_init__(self) -> None:
        n = np.shape(self.drive_mask)[0] if np.ndim(self.drive_mask) == 1 else -1
        if n < 0:
            raise ValueError(f"drive_mask must have shape (A,), got {np.shape(self.drive_mask)}")
        for name, size in VECTORS:
            mask, values = command_rows(name, getattr(self, name + "_mask"), getattr(self, name), n, size)
            object.__setattr__(self, name, values)
            object.__setattr__(self, name + "_mask", mask)
        object.__setattr__(self, "catch", check_mask("catch", self.catch, n))
        say = np.asarray(self.say, dtype=object)
        if say.shape != (n,):
            raise ValueError(f"say must have shape ({n},), got {say.shape}")
        for text in say[say != ""]:
            check_message(text)
        object.__setattr__(self, "say", say)

    def __len__(self) -> int:
        return len(self.drive_mask)

    @classmethod
    def none(cls, n: int) -> Actions:
        """No command for any of `n` agents."""
        z = np.zeros(n, dtype=bool)
        return cls(
            np.zeros((n, 3)),
            z,
            np.zeros((n, 2)),
            z,
            np.zeros((n, 3)),
            z,
            np.zeros((n, 2)),
            z,
            z,
            np.full(n, "", dtype=object),
        )

    @classmethod
    def of(cls, actions: Sequence[Action | None]) -> Actions:
        """From one `Action` (or None) per agent."""
        n = len(actions)
        for i, a in enumerate(actions):
            if a is not None and not isinstance(a, Action):
                raise ValueError(f"action {i} must be an Action or None, got {type(a).__name__}")
        fields = {}
        for name, size in VECTORS:
            mask = np.array([a is not None and getattr(a, name) is not None for a in actions], dtype=bool)
            values = np.zeros((n, size))
            for i in np.flatnonzero(mask):
                values[i] = getattr(actions[i], name)
            fields[name], fields[name + "_mask"] = values, mask
        catch = np.array([a is not None and a.catch for a in actions], dtype=bool)
        say = np.array([a.say if a is not None and a.say is not None else "" for a in actions], dtype=object)
        return cls(catch=catch, say=say, **fields)

    @classmethod
    def from_dict(cls, d: dict, n: int) -> Actions:
        """From a dict of arrays such as `action_spec()` describes (a missing key: nobody uses it)."""
        unknown = set(d) - set(FIELDS)
        if unknown:
            raise ValueError(f"unknown action keys {sorted(unknown)}; the keys are {', '.join(FIELDS)}")
        base = cls.none(n)
        return cls(**{f: d.get(f, getattr(base, f)) for f in FIELDS})

    @classmethod
    def coerce(cls, value, n: int) -> Actions:
        """Actions from an `Actions`, a dict of arrays or a sequence of `Action`/None; checks the count."""
        if isinstance(value, Actions):
            acts = value
        elif isinstance(value, dict):
            acts = cls.from_dict(value, n)
        elif isinstance(value, (list, tuple)):
            acts = cls.of(value)
        else:
            raise ValueError(
                f"actions must be Actions, a dict of arrays or a list of Action, got {type(value).__name__}"
            )
        if len(acts) != n:
            raise ValueError(f"expected one action per agent ({n}), got {len(acts)}")
        return acts

    @classmethod
    def combine(cls, n: int, parts: Sequence[tuple[np.ndarray, Actions]]) -> Actions:
        """Actions of `n` agents from parts, each (agent indices, their Actions), e.g. the two teams'."""
        base = cls.none(n)
        out = {f: np.array(getattr(base, f)) for f in FIELDS}
        for idx, acts in parts:
            idx = np.asarray(idx)
            if len(idx) != len(acts):
                raise ValueError(f"{len(idx)} agent indices for {len(acts)} actions")
            for f in FIELDS:
                out[f][idx] = getattr(acts, f)
        return cls(**out)

    @classmethod
    def where(cls, mask, a: Actions, b: Actions) -> Actions:
        """Per agent, all of a's commands where `mask` (A,) is true, else all of b's."""
        m = np.asarray(mask, bool)
        return cls(
            **{
                f: np.where(m.reshape((-1,) + (1,) * (getattr(a, f).ndim - 1)), getattr(a, f), getattr(b, f))
                for f in FIELDS
            }
        )

    def merge(self, other: Actions) -> Actions:
        """These commands with `other`'s on top, effector by effector: where `other` uses an effector
        for an agent, its command replaces this one's (e.g. a look-around pantilt over a run)."""
        out = {}
        for name, _ in VECTORS:
            m = getattr(other, name + "_mask")
            out[name] = np.where(m[:, None], getattr(other, name), getattr(self, name))
            out[name + "_mask"] = m | getattr(self, name + "_mask")
        out["catch"] = other.catch | self.catch
        out["say"] = np.where(other.say != "", other.say, self.say)
        return Actions(**out)

    def at_wire_precision(self) -> Actions:
        """The same commands with the precision of the server's text (`precision`): every number to 6
        significant digits, the angles (kick elevation, pantilt) in degrees. What `Game.step` carries out,
        and what the server reads from an agent's text; rounding twice changes nothing. (Rounded checked
        values are valid ones: the copy is not checked again.)"""
        drive, beam, elevation, power, pantilt = wire_many(
            (self.drive, False),
            (self.beam, False),
            (self.kick[:, 0], True),
            (self.kick[:, 1], False),
            (self.pantilt, True),
        )
        rounded = {"drive": drive, "beam": beam, "kick": np.stack([elevation, power], axis=1), "pantilt": pantilt}
        out = object.__new__(Actions)
        for f in FIELDS:
            object.__setattr__(out, f, rounded.get(f, getattr(self, f)))
        return out

    def as_dict(self) -> dict[str, np.ndarray]:
        return {f: getattr(self, f) for f in FIELDS}

    def take(self, agents) -> Actions:
        """The commands of some of the agents (an index array or mask)."""
        idx = np.arange(len(self))[agents]
        return Actions(**{f: getattr(self, f)[idx] for f in FIELDS})

    @classmethod
    def drives(cls, drive) -> Actions:
        """Everybody drives with these commands (A, 3)."""
        drive = np.asarray(drive)  # checked as every Actions' arrays are: real numbers only
        return dataclasses_replace(cls.none(len(drive)), drive=drive, drive_mask=np.ones(len(drive), bool))

    def __getitem__(self, i: int) -> Action:
        v = {name: tuple(getattr(self, name)[i]) if getattr(self, name + "_mask")[i] else None for name, _ in VECTORS}
        return Action(say=self.say[i] or None, catch=bool(self.catch[i]), **v)


FIELDS = ("drive", "drive_mask", "kick", "kick_mask", "beam", "beam_mask", "pantilt", "pantilt_mask", "catch", "say")


def layout(n_agents: int, half_length: float, half_width: float, height: float):
    """(shape, dtype, minimum, maximum) of every action array: the ranges the server clamps to
    (beam: the own half of a field of this size)."""
    a = n_agents
    flag = ((a,), np.bool_, None, None)
    return {
        "drive": ((a, 3), np.float64, -DRIVE_MAX, DRIVE_MAX),
        "drive_mask": flag,
        "kick": ((a, 2), np.float64, [0.0, KICK_POWER_MIN], [KICK_ELEVATION_MAX, KICK_POWER_MAX]),
        "kick_mask": flag,
        "beam": ((a, 3), np.float64, [-half_length, -half_width, 0.0], [0.0, half_width, height]),
        "beam_mask": flag,
        "pantilt": ((a, 2), np.float64, [-PAN_STEP_MAX, -TILT_STEP_MAX], [PAN_STEP_MAX, TILT_STEP_MAX]),
        "pantilt_mask": flag,
        "catch": flag,
        "say": ((a,), str, None, None),
    }


def command_rows(
    name: str, mask, values, n: int, size: int, names: Sequence[str] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """An effector's (mask (n,), values (n, size)) checked as every command is: a boolean mask, real
    numbers of that shape, finite in the rows the mask selects (ValueError naming the first agent
    that breaks it, by `names` if given)."""
    mask = check_mask(f"{name}_mask", mask, n)
    values = _array(name, values, (n, size))
    if mask.any() and not np.isfinite(values[mask]).all():
        i = int(np.flatnonzero(mask & ~np.isfinite(values).all(axis=1))[0])
        who = f"agent {i}" if names is None else names[i]
        raise ValueError(f"{name} of {who} must be finite, got {values[i].tolist()}")
    return mask, values


def check_mask(name: str, value, n: int) -> np.ndarray:
    """`value` if it is a boolean array of shape (n,), else ValueError naming it."""
    m = np.asarray(value)
    if m.shape != (n,) or m.dtype != np.bool_:
        raise ValueError(f"{name} must be a boolean array of shape ({n},), got {m.dtype} {m.shape}")
    return m


def _array(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    raw = np.asarray(value)
    if raw.dtype.kind not in "biuf":  # strings, complex numbers and objects are not commands
        raise ValueError(f"{name} must be an array of real numbers of shape {shape}, got {raw.dtype}")
    try:
        v = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers of shape {shape}, got {value!r}") from None
    if v.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {v.shape}")
    return v
