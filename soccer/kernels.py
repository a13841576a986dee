"""Compiled loops of soccer's hot paths (numba, the `fast` extra), each giving the numbers of its numpy
reference bit for bit in the portable mode (the same operations in the same order on the same libm), so
that a game plays the same with either; `soccer.compiled` picks them. Natively, numpy's SIMD exp and
log10 may differ from libm's in the last bit.

- `wire_round`: `soccer.protocol.precision.wire_round`'s rounding to 6 significant digits, in one pass
  (the reference makes some twenty passes over the array, and a cycle rounds about 2,500 numbers);
- `intercept`: `soccer.agent.skills.intercept` for arrays of agents (A, 2): the ball's path of eq. (29),
  the first point of it an agent reaches in time by eq. (11), else the rest point and the time to it by
  Newton's method (`MotionModel.can_reach`, `time_to_reach`), stopping at the first point reached.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

POW10 = np.array([10.0**k for k in range(23)])  # exact in float64 (as precision._POW10)


@nb.njit(inline="always", error_model="numpy")
def _maximum(a, b):
    """np.maximum of two floats (NaN if a is NaN; b is never NaN here)."""
    return a if (a >= b or a != a) else b


@nb.njit(inline="always", error_model="numpy")
def _minimum(a, b):
    """np.minimum of two floats (NaN if a is NaN; b is never NaN here)."""
    return a if (a <= b or a != a) else b


@nb.njit(cache=True, error_model="numpy")
def wire_round(x, out):
    """`x` (N,) float64 rounded to 6 significant digits into `out` (N,), as the reference does it:
    rint(x 10^k) / 10^k with k = 5 - floor(log10 |x|) clipped to [-22, 22], by an exact power of ten.
    Zeros, NaN and infinities are copied; so are the finite values below 1e-16 or from 1e17 in magnitude,
    which the caller rounds through the text: their count is returned."""
    rest = 0
    for i in range(x.size):
        v = x[i]
        mag = abs(v)
        if not (mag >= 1e-16 and mag < 1e17):
            out[i] = v
            if mag == mag and mag != 0.0 and mag != math.inf:
                rest += 1
            continue
        k = int(5.0 - math.floor(math.log10(mag)))
        k = min(max(k, -22), 22)
        # the reference's rint(x up / down) down / up, one of up and down 1 (by which it multiplies and divides exactly)
        if k >= 0:
            out[i] = np.rint(v * POW10[k]) / POW10[k]
        else:
            out[i] = np.rint(v / POW10[-k]) * POW10[-k]
    return rest


@nb.njit(inline="always", error_model="numpy")
def _time_to_reach(px, py, vx, vy, tx, ty, tau_A, v_AT):
    """`MotionModel.time_to_reach` of one agent at (px, py) moving at (vx, vy) to (tx, ty)."""
    dx, dy = tx - px, ty - py
    dist = math.sqrt(dx * dx + dy * dy)
    m = _maximum(dist, 1e-12)
    ux, uy = dx / m, dy / m
    v = _minimum(vx * ux + vy * uy, v_AT)
    a, tau = v_AT, tau_A
    t = (dist + tau * (a - v)) / a
    slow = v - a
    lag = tau * slow
    for _ in range(8):
        e = math.exp(-t / tau)
        t = t - (a * t + lag * (1 - e) - dist) / _maximum(a + slow * e, 1e-12)
    return _maximum(t, 0.0)


@nb.njit(cache=True, error_model="numpy")
def intercept(pos, vel, ball, ball_vel, times, tau_A, v_AT, tau_B, point, when):
    """`skills.intercept` for A agents: pos, vel, ball, ball_vel (A, 2), the path's times (T,); writes
    the points (A, 2) and the times (A,)."""
    a_, tau = v_AT, tau_A
    for i in range(pos.shape[0]):
        px, py, vx, vy = pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1]
        bx, by = ball[i, 0], ball[i, 1]
        sx, sy = tau_B * ball_vel[i, 0], tau_B * ball_vel[i, 1]
        found = False
        for j in range(times.size):
            t = times[j]
            roll = 1 - math.exp(-t / tau_B)
            qx, qy = bx + sx * roll, by + sy * roll
            dx, dy = qx - px, qy - py
            dist = math.sqrt(dx * dx + dy * dy)
            v = _minimum((vx * dx + vy * dy) / _maximum(dist, 1e-12), v_AT)
            if a_ * t + tau * (v - a_) * (1 - math.exp(-t / tau)) >= dist:
                point[i, 0], point[i, 1], when[i] = qx, qy, t
                found = True
                break
        if not found:
            rx, ry = bx + sx, by + sy
            point[i, 0], point[i, 1] = rx, ry
            when[i] = _time_to_reach(px, py, vx, vy, rx, ry, tau_A, v_AT)


def warm() -> None:
    """Compile (or load from the cache) every kernel, on a small input."""
    wire_round(np.ones(2), np.empty(2))
    z = np.zeros((1, 2))
    intercept(z, z, z, z, np.zeros(2), 0.4, 1.6, 3.0, np.empty((1, 2)), np.empty(1))
