"""The precision of the server's text: numbers with 6 significant digits (C's %g), angles in degrees.

What crosses between an agent and the game carries it both ways, in the process as over the wire:
perception rounds the percepts (`soccer.sim.perception`), the game rounds the commands it is given
(`Actions.at_wire_precision`, applied by `Game.step`), and the text (`soccer.protocol.sexp`) prints and
reads these numbers exactly, so that an agent over TCP and one in the process play the same game.
"""

from __future__ import annotations

import numpy as np


def _g(x: float) -> str:
    return f"{x:.6g}"


_POW10 = np.array([10.0**k for k in range(23)])  # exact in float64


def wire_round(x) -> np.ndarray:
    """`x` (any shape) rounded to 6 significant digits: for every finite value the float64 nearest to a
    decimal of at most 6 significant digits, so that printing it with %.6g and reading it back gives it
    again, bit for bit. NaN, infinities and zeros stay. (n / 10^k of an integer n and an exact power of
    ten is correctly rounded; values below 1e-16 or from 1e17 in magnitude go through the text itself.)"""
    x = np.asarray(x, dtype=np.float64)
    out = x.copy()
    mag = np.abs(x)
    fast = (mag >= 1e-16) & (mag < 1e17)
    k = 5 - np.floor(np.log10(np.where(fast, mag, 1.0))).astype(np.int64)  # decimals kept, -11 .. 21
    up = fast & (k >= 0)
    ku = np.minimum(np.maximum(k, 0), 22)
    kd = np.minimum(np.maximum(-k, 0), 22)
    np.copyto(out, np.rint(x * _POW10[ku]) / _POW10[ku], where=up)
    np.copyto(out, np.rint(x / _POW10[kd]) * _POW10[kd], where=fast & (k < 0))
    rest = np.flatnonzero(~fast & np.isfinite(x) & (x != 0))
    if len(rest):
        flat = out.reshape(-1)
        flat[rest] = [float(_g(v)) for v in x.reshape(-1)[rest]]
    return out


def wire_angle(x) -> np.ndarray:
    """Angles (rad) as the text carries them: in degrees to 6 significant digits (`wire_round`)."""
    return np.radians(wire_round(np.degrees(x)))
