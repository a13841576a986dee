"""The field's geometry (m): size, goals, penalty areas, landmarks. Shared by the simulator (which
builds and referees it) and agents (which build it from GameInfo); one penalty-area test for both."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .constants import positive

LANDMARK_NAMES = ("F1L", "F2L", "F1R", "F2R", "G1L", "G2L", "G1R", "G2R")


@dataclass(frozen=True)
class Field:
    """Field geometry (m). The game draws length and width per game unless fixed."""

    length: float = 105.0
    width: float = 68.0
    goal_width: float = 7.32
    goal_depth: float = 2.0
    goal_height: float = 2.0  # the paper's; the 2006 server used 1.6
    line_width: float = 0.08  # posts and crossbar are boxes of this width
    border: float = 5.0  # walls stand this far beyond every line
    wall_height: float = 40.0
    penalty_depth: float = 16.5
    penalty_half_width: float = 16.5 + 7.32 / 2
    goal_area_depth: float = 5.5
    centre_radius: float = 9.15

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, positive(f"field {f.name}", getattr(self, f.name)))

    @property
    def half_length(self) -> float:
        return self.length / 2

    @property
    def half_width(self) -> float:
        return self.width / 2

    def landmarks(self) -> tuple[tuple[str, ...], np.ndarray]:
        """Names and global positions (8, 3) of the corner flags and goal posts.

        Flag 1 is at +y, flag 2 at -y; `L` is the negative-x end (names stay global for both teams).
        """
        hl, hw, gw = self.half_length, self.half_width, self.goal_width / 2
        pos = np.array(
            [[-hl, hw, 0.0], [-hl, -hw, 0.0], [hl, hw, 0.0], [hl, -hw, 0.0],
             [-hl, gw, 0.0], [-hl, -gw, 0.0], [hl, gw, 0.0], [hl, -gw, 0.0]]
        )
        return LANDMARK_NAMES, pos

    def in_own_penalty_area(self, team_xy) -> np.ndarray:
        """Whether points (..., 2) given in a team's frame lie in that team's own penalty area: from
        its goal line (x = -L/2) 16.5 m into the field, |y| <= 16.5 + 3.66. Behind the goal line is
        not in the area."""
        p = np.asarray(team_xy, float)
        x, y = p[..., 0], p[..., 1]
        return (x >= -self.half_length) & (x <= -self.half_length + self.penalty_depth) & (
            np.abs(y) <= self.penalty_half_width)

    def inside(self, xy) -> np.ndarray:
        """Points (..., 2) clipped into the field's lines."""
        return np.clip(np.asarray(xy, float), [-self.half_length, -self.half_width],
                       [self.half_length, self.half_width])
