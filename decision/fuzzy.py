"""Fuzzy linguistic variables (paper section 5.1): a variable's fuzzy sets, whose membership degrees
sum to 1 everywhere, as eq. (47) requires.

A set's membership function is piecewise linear: a left shoulder (1 up to a, falling to 0 at b), a
triangle (rising from a to a peak at b, falling to 0 at c), a trapezoid (a, b, c, d) or a right
shoulder (0 up to a, rising to 1 at b). A `Partition` is validated when built: the sum of piecewise-
linear functions is piecewise linear with kinks only at their breakpoints, so checking it at every
breakpoint and beyond both ends checks it everywhere, exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

KINDS = {"left": 2, "triangle": 3, "trapezoid": 4, "right": 2}


@dataclass(frozen=True)
class FuzzySet:
    """One linguistic value: a name, a kind ("left", "triangle", "trapezoid", "right") and its
    breakpoints, in increasing order."""

    name: str
    kind: str
    points: tuple[float, ...]

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"fuzzy set {self.name!r}: kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        pts = tuple(float(p) for p in self.points)
        if len(pts) != KINDS[self.kind]:
            raise ValueError(
                f"fuzzy set {self.name!r}: a {self.kind} has {KINDS[self.kind]} breakpoints, got {len(pts)}"
            )
        if not all(math.isfinite(p) for p in pts) or any(b < a for a, b in zip(pts, pts[1:])):
            raise ValueError(f"fuzzy set {self.name!r}: breakpoints must be finite and increasing, got {pts}")
        object.__setattr__(self, "points", pts)

    def __call__(self, x) -> np.ndarray:
        """Membership degrees of values x (any shape), in [0, 1]."""
        x = np.asarray(x, float)
        p = self.points
        if self.kind == "left":
            return 1.0 - _rise(x, p[0], p[1])
        if self.kind == "right":
            return _rise(x, p[0], p[1])
        if self.kind == "triangle":
            return np.minimum(_rise(x, p[0], p[1]), 1.0 - _rise(x, p[1], p[2]))
        return np.minimum(_rise(x, p[0], p[1]), 1.0 - _rise(x, p[2], p[3]))


def _rise(x, a, b):
    """0 up to a, 1 from b, linear between (a step at a when a == b). Falling edges are 1 - rise, so
    that neighbouring sets sum to 1 exactly."""
    if a == b:
        return (x >= a).astype(float)
    return np.minimum(np.maximum((x - a) / (b - a), 0.0), 1.0)  # np.clip, without its overhead on small arrays


class Edges(NamedTuple):
    """The sets of one or more partitions as the rising edges of their membership functions (a set is
    the lesser of its rising edge and one minus its falling one, a missing edge counting as 1 and 0):
    for each of the 2 S edges (the S rising ones, then the S falling ones) the variable it reads (its
    column), its start a, its width b - a (0: a step at a), and whether the set has it."""

    column: np.ndarray
    a: np.ndarray
    width: np.ndarray
    step: np.ndarray
    present: np.ndarray


def edges(partitions) -> Edges:
    """The `Edges` of the sets of `partitions`, in order; partition k reads column k."""
    rising, falling = [], []
    for k, p in enumerate(partitions):
        for s in p.sets:
            q = s.points
            rising.append((k, None if s.kind == "left" else q[:2]))
            falling.append((k, None if s.kind == "right" else q[-2:] if s.kind != "left" else q))
    rows = [(k, *(e if e is not None else (0.0, 1.0)), e is not None) for k, e in rising + falling]
    column, a, b, present = (np.array(c) for c in zip(*rows))
    width = b - a
    return Edges(column.astype(int), a.astype(float), width, width == 0, present.astype(bool))


def degrees(x: np.ndarray, e: Edges) -> np.ndarray:
    """Membership degrees (n..., S) of the values x (n..., V) in the sets of `e`: each set's `FuzzySet`
    degrees, the same numbers, for all its sets at once."""
    v = x[..., e.column]
    with np.errstate(divide="ignore", invalid="ignore"):
        rise = np.minimum(np.maximum((v - e.a) / e.width, 0.0), 1.0)  # _rise
    rise = np.where(e.step, v >= e.a, rise)
    half = len(e.column) // 2
    up = np.where(e.present[:half], rise[..., :half], 1.0)
    down = np.where(e.present[half:], rise[..., half:], 0.0)
    return np.ascontiguousarray(np.minimum(up, 1.0 - down))  # C order: sums over its rows as before


@dataclass(frozen=True)
class Partition:
    """A fuzzy variable: its fuzzy sets, whose degrees sum to 1 for every value."""

    name: str
    sets: tuple[FuzzySet, ...]

    def __post_init__(self) -> None:
        sets = tuple(self.sets)
        if len(sets) < 2:
            raise ValueError(f"variable {self.name!r} needs at least two fuzzy sets, got {len(sets)}")
        object.__setattr__(self, "sets", sets)
        pts = np.unique(np.concatenate([s.points for s in sets]))
        probe = np.concatenate([pts, [pts[0] - 1.0, pts[-1] + 1.0], (pts[1:] + pts[:-1]) / 2])
        total = self.memberships(probe).sum(axis=-1)
        bad = np.abs(total - 1.0) > 1e-9
        if bad.any():
            x = float(probe[np.argmax(bad)])
            raise ValueError(
                f"the fuzzy sets of {self.name!r} must sum to 1 everywhere (eq. 47); at {x:g} they sum "
                f"to {float(total[np.argmax(bad)]):g}"
            )

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.sets)

    def memberships(self, x) -> np.ndarray:
        """Degrees (..., S) of values x (...) in each set."""
        return degrees(np.asarray(x, float)[..., None], edges([self]))

    @classmethod
    def three(cls, name: str, labels: tuple[str, str, str], breakpoints) -> Partition:
        """Three sets over four breakpoints b0 <= b1 <= b2 <= b3: a left shoulder (b0, b1), a trapezoid
        (b0, b1, b2, b3) and a right shoulder (b2, b3). The partition of every pass feature."""
        b0, b1, b2, b3 = (float(b) for b in breakpoints)
        return cls(
            name,
            (
                FuzzySet(labels[0], "left", (b0, b1)),
                FuzzySet(labels[1], "trapezoid", (b0, b1, b2, b3)),
                FuzzySet(labels[2], "right", (b2, b3)),
            ),
        )

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "sets": [{"name": s.name, "kind": s.kind, "points": list(s.points)} for s in self.sets],
        }

    @classmethod
    def from_dict(cls, d: dict) -> Partition:
        return cls(d["name"], tuple(FuzzySet(s["name"], s["kind"], tuple(s["points"])) for s in d["sets"]))
