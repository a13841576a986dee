"""Numeric forms of an agent's observation and action, for RL libraries that take only boxes.

Observation of one agent: a flat float32 vector; `observation_names(objects)` names its entries, in order:
- for every vision row (the game's `objects`): `<object>.d`, `.theta`, `.phi` (0 where not seen) and
  `.seen` (0/1);
- `pan`, `tilt`, `battery` (0 where not reported) and `agent_state` (1 in the cycles that report them);
- for each hear slot (`own`, `opponents`): `hear_<slot>.heard` (0/1), `.self` (0/1: its own message),
  `.direction` (rad, 0 when not heard or its own) and `.time` (the game time it was said, 0 when none);
  the message's text is left out;
- `teleported` (0/1), `time` (s) and `playmode=<mode>` for every play mode (one of them 1).
The GameInfo constants are left out (they do not change within a game; the dict forms carry them in the
first percept).

Action of one agent: a vector of ACTION_NAMES within `action_bounds`: an effector's values followed by its
`.on` entry (drive x, y, z; kick elevation, power; beam x, y, z; pantilt pan, tilt), then
`catch.on`. An `.on` entry above one half sends that command; otherwise its values are ignored. Nobody
says anything.
"""

from __future__ import annotations

import numpy as np

from .protocol import actions as action_layout
from .protocol.actions import VECTORS, Actions
from .protocol.percepts import PLAY_MODES

_PARTS = {"drive": ("x", "y", "z"), "kick": ("elevation", "power"), "beam": ("x", "y", "z"), "pantilt": ("pan", "tilt")}
ACTION_NAMES = (*(f"{name}.{part}" for name, _ in VECTORS for part in (*_PARTS[name], "on")), "catch.on")
SLOTS = ("own", "opponents")


def observation_names(objects) -> list[str]:
    """The name of every entry of an agent's observation vector, for the vision rows `objects`."""
    names = [f"{o}.{part}" for o in objects for part in ("d", "theta", "phi", "seen")]
    names += ["pan", "tilt", "battery", "agent_state"]
    names += [f"hear_{s}.{part}" for s in SLOTS for part in ("heard", "self", "direction", "time")]
    return names + ["teleported", "time"] + [f"playmode={m}" for m in PLAY_MODES]


def observation_vectors(obs: dict) -> np.ndarray:
    """Every agent's observation vector (A, D) float32, from a dm_env observation (`Percepts.observation`)."""
    vision, seen = obs["vision"], obs["seen"]
    a = seen.shape[0]
    rows = np.concatenate([np.nan_to_num(vision, nan=0.0), seen[..., None]], axis=-1).reshape(a, -1)
    reported = np.isfinite(obs["battery"])
    own = np.column_stack([np.nan_to_num(obs["pan_tilt"], nan=0.0), np.nan_to_num(obs["battery"], nan=0.0), reported])
    heard = obs["hear_message"] != ""
    hear = np.stack(
        [
            heard,
            obs["hear_self"],
            np.nan_to_num(obs["hear_direction"], nan=0.0),
            np.nan_to_num(obs["hear_time"], nan=0.0),
        ],
        axis=-1,
    ).reshape(a, -1)
    mode = np.zeros((a, len(PLAY_MODES)))
    mode[:, int(obs["playmode"])] = 1.0
    game = np.column_stack([obs["teleported"], np.full(a, float(obs["time"])), mode])
    return np.concatenate([rows, own, hear, game], axis=1).astype(np.float32)


def action_bounds(half_length: float, half_width: float, height: float) -> tuple[np.ndarray, np.ndarray]:
    """The lowest and highest value (ACTION_NAMES,) of each entry of an action vector on a field of this size."""
    layout = action_layout.layout(1, half_length, half_width, height)
    lo, hi = [], []
    for name, size in VECTORS:
        _, _, low, high = layout[name]
        lo += [*np.broadcast_to(low, (size,)), 0.0]
        hi += [*np.broadcast_to(high, (size,)), 1.0]
    return np.array([*lo, 0.0], np.float32), np.array([*hi, 1.0], np.float32)


def actions_from_vectors(vectors) -> Actions:
    """The commands of action vectors (A, len(ACTION_NAMES)); ValueError for another shape or a value
    that is not finite (the server clamps the values to `action_bounds`)."""
    v = np.asarray(vectors, float)
    if v.ndim != 2 or v.shape[1] != len(ACTION_NAMES):
        raise ValueError(f"action vectors must have shape (A, {len(ACTION_NAMES)}), got {v.shape}")
    if not np.isfinite(v).all():
        raise ValueError("action vectors must be finite")
    fields, at = {}, 0
    for name, size in VECTORS:
        fields[name], fields[name + "_mask"] = v[:, at : at + size], v[:, at + size] > 0.5
        at += size + 1
    return Actions(catch=v[:, at] > 0.5, say=np.full(len(v), "", dtype=object), **fields)
