"""The two teams. The left team's frame is the global frame; the right team's is rotated by 180
degrees (x and y negated), so that every agent sees x pointing at the opponent goal (docs/protocol.md
section 3). `Side.sign` is the one place that flip is written."""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class Side(IntEnum):
    LEFT = 0
    RIGHT = 1

    @property
    def sign(self) -> float:
        """Team-frame x, y = sign * global x, y."""
        return 1.0 if self is Side.LEFT else -1.0

    @property
    def other(self) -> Side:
        return Side(1 - self)

    @property
    def lower(self) -> str:
        """ "left" / "right": GameState's team, agent names."""
        return "left" if self is Side.LEFT else "right"

    @property
    def title(self) -> str:
        """ "Left" / "Right": play modes such as KickOff_Left."""
        return "Left" if self is Side.LEFT else "Right"

    @property
    def letter(self) -> str:
        """ "l" / "r": landmark names such as 1_l."""
        return "l" if self is Side.LEFT else "r"

    @classmethod
    def parse(cls, value) -> Side:
        """A side from 0/1, a Side, or any of its names ("left", "Left", "l", ...)."""
        if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and int(value) in (0, 1):
            return cls(int(value))
        if isinstance(value, str):
            for side in cls:
                if value in (side.lower, side.title, side.letter, side.lower.upper()):
                    return side
        raise ValueError(f"a side is 0, 1, 'left', 'right', 'Left', 'Right', 'l' or 'r', got {value!r}")


def signs(sides) -> np.ndarray:
    """`Side.sign` of an array of sides (0 left, 1 right): 1.0 or -1.0 each."""
    return 1.0 - 2.0 * np.asarray(sides, dtype=float)
