"""The precision of the server's text: numbers with 6 significant digits (C's %g), angles in degrees.

What crosses between an agent and the game carries it both ways, in the process as over the wire:
perception rounds the percepts (`soccer.sim.perception`), the game rounds the commands it is given
(`Actions.at_wire_precision`, applied by `Game.step`), and the text (`soccer.protocol.sexp`) prints and
reads these numbers exactly, so that an agent over TCP and one in the process play the same game.
"""

from __future__ import annotations

import numpy as np

from ..compiled import arg, kernels


def _g(x: float) -> str:
    return f"{x:.6g}"


_POW10 = np.array([10.0**k for k in range(23)])  # exact in float64


def wire_round(x) -> np.ndarray:
    """`x` (any shape) rounded to 6 significant digits: for every finite value the float64 nearest to a
    decimal of at most 6 significant digits, so that printing it with %.6g and reading it back gives it
    again, bit for bit. NaN, infinities and zeros stay. (n / 10^k of an integer n and an exact power of
    ten is correctly rounded; values below 1e-16 or from 1e17 in magnitude go through the text itself.)"""
    shape = np.shape(x)
    x = arg(x).reshape(-1)
    compiled = kernels()
    if compiled is not None:  # the same numbers in one pass (soccer.kernels)
        out = np.empty_like(x)
        rare = compiled.wire_round(x, out)
    else:
        out, rare = _wire_round(x), True
    if rare:
        mag = np.abs(x)
        rest = np.flatnonzero(((mag < 1e-16) | (mag >= 1e17)) & np.isfinite(x) & (x != 0))
        out[rest] = [float(_g(v)) for v in x[rest]]
    return out.reshape(shape)


def _wire_round(x: np.ndarray) -> np.ndarray:
    """`wire_round` of a flat array, but for the values the text rounds (the numpy reference)."""
    mag = np.abs(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = (5.0 - np.floor(np.log10(mag))).astype(np.int64)  # the decimals kept (garbage for 0, NaN, inf)
    k = np.clip(k, -22, 22)
    up, down = _POW10[np.maximum(k, 0)], _POW10[np.maximum(-k, 0)]  # one of them is 1
    # rint(x 10^k) / 10^k, or rint(x / 10^-k) 10^-k: multiplying and dividing by 1 is exact
    return np.rint(x * up / down) * down / up


def wire_many(*parts: tuple) -> list[np.ndarray]:
    """Several arrays at the text's precision in one pass: each part (array, is_angle), angles (rad) rounded
    in degrees (`np.radians(wire_round(np.degrees(a)))`); the same numbers as one call per part, in one."""
    flat = [(np.degrees(a) if angle else np.asarray(a, dtype=np.float64)).ravel() for a, angle in parts]
    rounded = wire_round(np.concatenate(flat))
    out, i = [], 0
    for (a, angle), f in zip(parts, flat):
        v = rounded[i : i + f.size].reshape(np.shape(a))
        i += f.size
        out.append(np.radians(v) if angle else v)
    return out
