"""Play modes: the exact strings of the 2006 server (docs/protocol.md section 6). `X_Left` means the left
team takes the set piece; `Goal_Left` means the left team scored."""

from __future__ import annotations

from .side import Side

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
SET_PIECES = ("KickIn", "corner_kick", "goal_kick", "offside", "free_kick")


def mode_name(kind: str, side: Side | int) -> str:
    """The protocol's string for a mode of a side: ("KickIn", LEFT) -> "KickIn_Left"."""
    side = Side(side)
    return f"{kind}_{side.title if kind[0].isupper() else side.lower}"


def mode_kind(mode: str) -> tuple[str, Side | None]:
    """("KickIn", LEFT) for "KickIn_Left"; (mode, None) for modes without a side."""
    head, _, tail = mode.rpartition("_")
    if tail.lower() in ("left", "right") and head:
        return head, Side.LEFT if tail.lower() == "left" else Side.RIGHT
    return mode, None


def mode_index(mode: str) -> int:
    """The position of a play mode in PLAY_MODES (the dm_env observation carries this index)."""
    try:
        return PLAY_MODES.index(mode)
    except ValueError:
        raise ValueError(f"unknown play mode {mode!r}; play modes are {', '.join(PLAY_MODES)}") from None
