"""Compiled loops of soccer's hot paths (numba, the `fast` extra), each giving the numbers of its numpy
reference bit for bit in the portable mode (the same operations in the same order on the same libm), so
that a game plays the same with either; `soccer.compiled` picks them. Natively, numpy's SIMD exp and
log10 may differ from libm's in the last bit.

- `wire_round`: `soccer.protocol.precision.wire_round`'s rounding to 6 significant digits, in one pass
  (the reference makes some twenty passes over the array, and a cycle rounds about 2,500 numbers);
- `vision`: `soccer.sim.perception.Perception.vision` and the rounding of its numbers, in one pass over
  agents x objects;
- `intercept`: `soccer.agent.skills.intercept` for arrays of agents (A, 2): the ball's path of eq. (29),
  the first point of it an agent reaches in time by eq. (11), else the rest point and the time to it by
  Newton's method (`MotionModel.can_reach`, `time_to_reach`), stopping at the first point reached.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

POW10 = np.array([10.0**k for k in range(23)])  # exact in float64 (as precision._POW10)
TWO_PI, INV_TWO_PI = 2 * np.pi, 1 / (2 * np.pi)  # as localization.geometry.wrap's
RAD_TO_DEG, DEG_TO_RAD = 180.0 / math.pi, math.pi / 180.0  # np.degrees and np.radians multiply by these


@nb.njit(inline="always", error_model="numpy")
def _maximum(a, b):
    """np.maximum of two floats (NaN if a is NaN; b is never NaN here)."""
    return a if (a >= b or a != a) else b


@nb.njit(inline="always", error_model="numpy")
def _minimum(a, b):
    """np.minimum of two floats (NaN if a is NaN; b is never NaN here)."""
    return a if (a <= b or a != a) else b


@nb.njit(inline="always", error_model="numpy")
def _round6(v):
    """`wire_round` of one number: rint(x 10^k) / 10^k with k = 5 - floor(log10 |x|) clipped to [-22, 22],
    by an exact power of ten, as the reference computes it. Zeros, NaN and infinities are returned as they
    are; so are the finite values below 1e-16 or from 1e17 in magnitude, which `_rare` names."""
    mag = abs(v)
    if not (mag >= 1e-16 and mag < 1e17):
        return v
    k = min(max(int(5.0 - math.floor(math.log10(mag))), -22), 22)
    # the reference's rint(x up / down) down / up, one of up and down 1 (by which it multiplies and divides exactly)
    if k >= 0:
        return np.rint(v * POW10[k]) / POW10[k]
    return np.rint(v / POW10[-k]) * POW10[-k]


@nb.njit(inline="always", error_model="numpy")
def _rare(v):
    """Whether v is a finite non-zero number that the text itself rounds (`_round6` leaves it)."""
    mag = abs(v)
    return mag == mag and mag != 0.0 and mag != math.inf and not (mag >= 1e-16 and mag < 1e17)


@nb.njit(cache=True, error_model="numpy")
def wire_round(x, out):
    """`x` (N,) float64 rounded to 6 significant digits into `out` (N,) (`_round6`); the count of the
    numbers left for the text to round."""
    rest = 0
    for i in range(x.size):
        out[i] = _round6(x[i])
        rest += _rare(x[i])
    return rest


@nb.njit(inline="always", error_model="numpy")
def _wrap(a):
    """`localization.geometry.wrap`: to (-pi, pi], the same operations."""
    return a - TWO_PI * math.ceil((a - math.pi) * INV_TWO_PI)


@nb.njit(cache=True, error_model="numpy")
def vision(objects, player_pos, pan, tilt, self_row, z, sigma, limits, out, seen):
    """`Perception.vision` with the text's rounding (`wire_round`, angles in degrees) for A agents:
    `objects` (K, 3) every object's global position (agent a's own at row self_row[a]), player_pos (A, 3),
    the camera's pan (its team frame's turn added) and tilt (A,), the noise's standard normals z (3, A, K)
    and sigma (d, theta, phi), limits (the least distance, the half fields of view). Writes the polar
    vision (A, K, 3), NaN for what is not seen, and `seen` (A, K); returns the count of numbers left for
    the text to round."""
    s_d, s_theta, s_phi = sigma[0], sigma[1], sigma[2]
    noisy = s_d > 0 or s_theta > 0 or s_phi > 0
    rare = 0
    for a in range(player_pos.shape[0]):
        for k in range(objects.shape[0]):
            x = objects[k, 0] - player_pos[a, 0]
            y = objects[k, 1] - player_pos[a, 1]
            h = objects[k, 2] - player_pos[a, 2]
            h2 = x * x + y * y
            d = math.sqrt(h2 + h * h)
            theta = _wrap(math.atan2(y, x) - pan[a])
            phi = math.atan2(h, math.sqrt(h2)) - tilt[a]
            ok = d >= limits[0] and abs(theta) <= limits[1] and abs(phi) <= limits[2] and k != self_row[a]
            seen[a, k] = ok
            if not ok:
                out[a, k, 0] = out[a, k, 1] = out[a, k, 2] = np.nan
                continue
            if noisy:
                d *= 1.0 + s_d * z[0, a, k]
                theta = _wrap(theta + s_theta * z[1, a, k])
                phi += s_phi * z[2, a, k]
            theta, phi = theta * RAD_TO_DEG, phi * RAD_TO_DEG  # np.degrees, then np.radians after rounding
            rare += _rare(d) + _rare(theta) + _rare(phi)
            out[a, k, 0] = _round6(d)
            out[a, k, 1] = _round6(theta) * DEG_TO_RAD
            out[a, k, 2] = _round6(phi) * DEG_TO_RAD
    return rare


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
    one, pos = np.zeros(1), np.zeros((1, 3))
    vision(
        pos,
        pos,
        one,
        one,
        np.zeros(1, np.int64),
        np.zeros((3, 1, 1)),
        np.zeros(3),
        np.ones(3),
        np.empty((1, 1, 3)),
        np.empty((1, 1), bool),
    )
    z = np.zeros((1, 2))
    intercept(z, z, z, z, np.zeros(2), 0.4, 1.6, 3.0, np.empty((1, 2)), np.empty(1))
