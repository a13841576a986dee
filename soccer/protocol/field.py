"""The field's geometry (m): size, goals, penalty areas, landmarks. Shared by the simulator (which
builds and referees it) and agents (which build it from GameInfo); one penalty-area test for both."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .constants import check_ranges, ranged

LANDMARK_NAMES = ("F1L", "F2L", "F1R", "F2R", "G1L", "G2L", "G1R", "G2R")


@dataclass(frozen=True)
class Field:
    """Field geometry (m). The game draws length and width per game unless fixed."""

    length: float = ranged(105.0, 90.0, 120.0, "m")  # FIFA's range
    width: float = ranged(68.0, 45.0, 90.0, "m")
    goal_width: float = ranged(7.32, 1.0, 12.0, "m")
    goal_depth: float = ranged(2.0, 0.5, 5.0, "m")
    goal_height: float = ranged(2.0, 0.5, 5.0, "m")  # the paper's; the 2006 server used 1.6
    line_width: float = ranged(0.08, 0.02, 0.5, "m")  # posts and crossbar are boxes of this width
    border: float = ranged(5.0, 1.0, 20.0, "m")  # walls stand this far beyond every line
    wall_height: float = ranged(40.0, 6.0, 100.0, "m")
    penalty_depth: float = ranged(16.5, 5.0, 25.0, "m")
    penalty_half_width: float = ranged(16.5 + 7.32 / 2, 5.0, 40.0, "m")
    goal_area_depth: float = ranged(5.5, 1.0, 10.0, "m")
    centre_radius: float = ranged(9.15, 1.0, 15.0, "m")

    def __post_init__(self) -> None:
        check_ranges(self, "field")
        # what must fit beyond the ranges (which already keep the penalty areas and the centre circle
        # apart along the field, and the goal below the walls): the penalty area across the field, the
        # goal area inside the penalty area
        fits = (
            (
                2 * self.penalty_half_width <= self.width,
                f"the penalty area ({2 * self.penalty_half_width:g} m wide) needs a field width of at least that, "
                f"got {self.width:g}",
            ),
            (
                self.goal_width / 2 + self.goal_area_depth <= self.penalty_half_width
                and self.goal_area_depth <= self.penalty_depth,
                "the goal area must lie inside the penalty area",
            ),
        )
        for ok, message in fits:
            if not ok:
                raise ValueError(message)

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
            [
                [-hl, hw, 0.0],
                [-hl, -hw, 0.0],
                [hl, hw, 0.0],
                [hl, -hw, 0.0],
                [-hl, gw, 0.0],
                [-hl, -gw, 0.0],
                [hl, gw, 0.0],
                [hl, -gw, 0.0],
            ]
        )
        return LANDMARK_NAMES, pos

    def walls_limit(self, radius: float, margin: float = 0.0) -> np.ndarray:
        """(x, y): the largest |x| and |y| of the centre of a sphere of `radius` inside the walls,
        kept `margin` from them."""
        hl, hw, border = self.half_length, self.half_width, self.border
        return np.array([hl + border - radius - margin, hw + border - radius - margin])

    def in_own_penalty_area(self, team_xy) -> np.ndarray:
        """Whether points (..., 2) given in a team's frame lie in that team's own penalty area: from
        its goal line (x = -L/2) 16.5 m into the field, |y| <= 16.5 + 3.66. Behind the goal line is
        not in the area."""
        p = np.asarray(team_xy, float)
        x, y = p[..., 0], p[..., 1]
        return (
            (x >= -self.half_length)
            & (x <= -self.half_length + self.penalty_depth)
            & (np.abs(y) <= self.penalty_half_width)
        )

    def inside(self, xy) -> np.ndarray:
        """Points (..., 2) clipped into the field's lines."""
        return np.clip(
            np.asarray(xy, float), [-self.half_length, -self.half_width], [self.half_length, self.half_width]
        )
