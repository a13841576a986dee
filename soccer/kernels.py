"""Compiled loops of soccer's hot paths (numba, the `fast` extra), each giving the numbers of its numpy
reference bit for bit in the portable mode (the same operations in the same order on the same libm), so
that a game plays the same with either; `soccer.compiled` picks them. Natively, numpy's SIMD exp and
log10 may differ from libm's in the last bit.

- `wire_round`: `soccer.protocol.precision.wire_round`'s rounding to 6 significant digits, in one pass
  (the reference makes some twenty passes over the array, and a cycle rounds about 2,500 numbers);
- `vision`: `soccer.sim.perception.Perception.vision` and the rounding of its numbers, in one pass over
  agents x objects;
- `hear`: which message each listener hears from each team (`soccer.sim.perception.Perception._hear`);
- `ball_predict`, `ball_sighting`, `ball_observe`: `soccer.agent.ball.BallTracker`'s Kalman filter of
  every agent's ball, its prediction, its sightings and its update, one agent at a time;
- `support`: the part of `soccer.agent.paper_team.PaperTeam._decide` before anyone decides on the ball:
  who has a team-mate sooner at the ball, and every agent's drive to its place and to the ball;
- `kick_to`: `soccer.agent.skills.kick_to_commands`'s drives and kicks;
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
    """np.maximum of two floats (NaN if either is)."""
    return a if (a >= b or a != a) else b


@nb.njit(inline="always", error_model="numpy")
def _minimum(a, b):
    """np.minimum of two floats (NaN if either is)."""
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


@nb.njit(inline="always", error_model="numpy")
def _reaches(px, py, vx, vy, tx, ty, t, decay, tau_A, v_AT):
    """`MotionModel.can_reach` of one agent at (px, py) moving at (vx, vy): at (tx, ty) by time t, decay
    being 1 - exp(-t / tau_A)."""
    dx, dy = tx - px, ty - py
    dist = math.sqrt(dx * dx + dy * dy)
    v = _minimum((vx * dx + vy * dy) / _maximum(dist, 1e-12), v_AT)
    return v_AT * t + tau_A * (v - v_AT) * decay >= dist


@nb.njit(cache=True, error_model="numpy")
def intercept(pos, vel, ball, ball_vel, times, tau_A, v_AT, tau_B, point, when):
    """`skills.intercept` for A agents: pos, vel, ball, ball_vel (A, 2), the path's times (T,); writes
    the points (A, 2) and the times (A,)."""
    for i in range(pos.shape[0]):
        px, py, vx, vy = pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1]
        bx, by = ball[i, 0], ball[i, 1]
        sx, sy = tau_B * ball_vel[i, 0], tau_B * ball_vel[i, 1]
        found = False
        for j in range(times.size):
            t = times[j]
            roll = 1 - math.exp(-t / tau_B)
            qx, qy = bx + sx * roll, by + sy * roll
            if _reaches(px, py, vx, vy, qx, qy, t, 1 - math.exp(-t / tau_A), tau_A, v_AT):
                point[i, 0], point[i, 1], when[i] = qx, qy, t
                found = True
                break
        if not found:
            rx, ry = bx + sx, by + sy
            point[i, 0], point[i, 1] = rx, ry
            when[i] = _time_to_reach(px, py, vx, vy, rx, ry, tau_A, v_AT)


@nb.njit(cache=True, error_model="numpy")
def hear(speakers, t_sim, side, last_heard, player_pos, team_sign, hear_range, interval, first, direction):
    """`Perception._hear`'s choice for A listeners of the M messages said (speakers (M,), their sim
    times t_sim (M,)): per listener and speaker team, the first message within `hear_range` whose time is
    `interval` or more after the last one it took from that team (last_heard (A, 2), updated). Writes
    first (A, 2), the message's index per hear slot (own team's, opponents'; -1 for none), and its
    direction (A, 2) in the listener's team frame (NaN for its own message)."""
    for team in range(2):
        for i in range(side.shape[0]):
            for m in range(speakers.shape[0]):
                s = speakers[m]
                if side[s] != team:
                    continue
                r0, r1 = player_pos[s, 0] - player_pos[i, 0], player_pos[s, 1] - player_pos[i, 1]
                if math.sqrt(r0 * r0 + r1 * r1) <= hear_range and t_sim[m] - last_heard[i, team] >= interval:
                    slot = 0 if side[i] == team else 1
                    first[i, slot] = m
                    direction[i, slot] = np.nan if s == i else math.atan2(r1 * team_sign[i], r0 * team_sign[i])
                    last_heard[i, team] = t_sim[m]
                    break


@nb.njit(cache=True, error_model="numpy")
def ball_predict(x, P, s, e, Q, x_out, P_out):
    """`BallTracker.predict` for A agents: x (A, 4), P (A, 4, 4) through F = [[I, s I], [0, e I]] and the
    process noise Q (4, 4), into x_out, P_out: x F^T and F P F^T + Q term by term (each sum has two terms
    that are not zero: the reference's matrix products give the same numbers)."""
    for a in range(x.shape[0]):
        x_out[a, 0] = x[a, 0] + x[a, 2] * s
        x_out[a, 1] = x[a, 1] + x[a, 3] * s
        x_out[a, 2] = x[a, 2] * e
        x_out[a, 3] = x[a, 3] * e
        m = np.empty((4, 4))  # F P
        for j in range(4):
            m[0, j] = P[a, 0, j] + s * P[a, 2, j]
            m[1, j] = P[a, 1, j] + s * P[a, 3, j]
            m[2, j] = e * P[a, 2, j]
            m[3, j] = e * P[a, 3, j]
        for i in range(4):  # (F P) F^T + Q
            P_out[a, i, 0] = (m[i, 0] + m[i, 2] * s) + Q[i, 0]
            P_out[a, i, 1] = (m[i, 1] + m[i, 3] * s) + Q[i, 1]
            P_out[a, i, 2] = m[i, 2] * e + Q[i, 2]
            P_out[a, i, 3] = m[i, 3] * e + Q[i, 3]


@nb.njit(cache=True, error_model="numpy")
def ball_sighting(polar, seen, own, pan, tilt, own_cov, s_pan, s_tilt, sigma2, z, R, rel):
    """`BallTracker.observe`'s sightings for A agents: the ball seen at polar (A, 3) (zeros where not
    seen) by agents at `own` (A, 2) with their camera at pan, tilt (A,); `landmarks.sighting`'s
    linearised covariance (vision's variances sigma2 (3,), the camera's sigmas s_pan, s_tilt (A,))
    plus own_cov (A, 2, 2) and 1e-6 I. Writes the ball's position z (A, 2), its covariance R (A, 2, 2)
    and the relative vector rel (A, 2)."""
    s_d2, s_theta2, s_phi2 = sigma2[0], sigma2[1], sigma2[2]
    for a in range(polar.shape[0]):
        d, th, ph = (polar[a, 0], polar[a, 1], polar[a, 2]) if seen[a] else (0.0, 0.0, 0.0)
        azimuth, elevation = th + pan[a], ph + tilt[a]  # geometry.polar_to_team
        h = d * math.cos(elevation)
        rx, ry, rz = h * math.cos(azimuth), h * math.sin(azimuth), d * math.sin(elevation)
        h2 = _maximum(rx * rx + ry * ry, 1e-12)
        s_across = s_theta2 + s_pan[a] * s_pan[a]
        across = h2 * s_across
        k = s_d2 + rz * rz / h2 * (s_phi2 + s_tilt[a] * s_tilt[a]) - s_across
        c01 = k * rx * ry
        R[a, 0, 0] = ((across + k * rx * rx) + own_cov[a, 0, 0]) + 1e-6
        R[a, 0, 1] = (c01 + own_cov[a, 0, 1]) + 0.0
        R[a, 1, 0] = (c01 + own_cov[a, 1, 0]) + 0.0
        R[a, 1, 1] = ((across + k * ry * ry) + own_cov[a, 1, 1]) + 1e-6
        z[a, 0], z[a, 1] = own[a, 0] + rx, own[a, 1] + ry
        rel[a, 0], rel[a, 1] = rx, ry


@nb.njit(cache=True, error_model="numpy")
def ball_observe(x, P, age, z, mask, R, chi2_limit, velocity_prior2):
    """`BallTracker.observe_position` for A agents, in place: the ball at z (A, 2) with covariance R
    (A, 2, 2) for the agents of `mask`; a fresh or a surprising sighting (chi-square above chi2_limit)
    restarts the filter there (velocity variance velocity_prior2)."""
    for a in range(x.shape[0]):
        if not mask[a]:
            continue
        i0, i1 = z[a, 0] - x[a, 0], z[a, 1] - x[a, 1]
        s00, s01, s10, s11 = (
            P[a, 0, 0] + R[a, 0, 0],
            P[a, 0, 1] + R[a, 0, 1],
            P[a, 1, 0] + R[a, 1, 0],
            P[a, 1, 1] + R[a, 1, 1],
        )
        det = s00 * s11 - s01 * s10  # kalman.inv2
        n00, n01, n10, n11 = s11 / det, -s01 / det, -s10 / det, s00 / det
        v0, v1 = (0.0 if i0 != i0 else i0), (0.0 if i1 != i1 else i1)
        chi2 = v0 * (n00 * v0 + n01 * v1) + v1 * (n10 * v0 + n11 * v1)
        age[a] = 0.0
        if x[a, 0] != x[a, 0] or math.isinf(x[a, 0]) or chi2 > chi2_limit:  # unknown, or a kick: restart
            x[a, 0], x[a, 1], x[a, 2], x[a, 3] = z[a, 0], z[a, 1], 0.0, 0.0
            for i in range(4):
                for j in range(4):
                    P[a, i, j] = 0.0
            P[a, 0, 0], P[a, 0, 1], P[a, 1, 0], P[a, 1, 1] = R[a, 0, 0], R[a, 0, 1], R[a, 1, 0], R[a, 1, 1]
            P[a, 2, 2] = P[a, 3, 3] = velocity_prior2
            continue
        K = np.empty((4, 2))
        for i in range(4):
            K[i, 0] = P[a, i, 0] * n00 + P[a, i, 1] * n10
            K[i, 1] = P[a, i, 0] * n01 + P[a, i, 1] * n11
        top = P[a, :2, :].copy()
        for i in range(4):
            x[a, i] += K[i, 0] * i0 + K[i, 1] * i1
            for j in range(4):
                P[a, i, j] = P[a, i, j] - (K[i, 0] * top[0, j] + K[i, 1] * top[1, j])


@nb.njit(inline="always", error_model="numpy")
def _goto(px, py, vx, vy, tx, ty, tau_A, xi_A, F_dmax, cycle, out, a):
    """`skills.goto_drive` of one agent into out[a] (percent; the z component 0)."""
    fx = xi_A * (tx - (px + tau_A * vx)) / cycle
    fy = xi_A * (ty - (py + tau_A * vy)) / cycle
    scale = _minimum(1.0, F_dmax / _maximum(math.sqrt(fx * fx + fy * fy), 1e-300))
    out[a, 0] = fx * scale / F_dmax * 100.0
    out[a, 1] = fy * scale / F_dmax * 100.0
    out[a, 2] = 0.0


@nb.njit(inline="always", error_model="numpy")
def _unit(x, y):
    """`geometry.unit` of one vector."""
    n = math.sqrt(x * x + y * y)
    if n > 1e-12:
        m = _maximum(n, 1e-300)
        return x / m, y / m
    return 0.0, 0.0


@nb.njit(inline="always", error_model="numpy")
def _clip(x, lo, hi):
    """np.clip of one float."""
    return _minimum(_maximum(x, lo), hi)


@nb.njit(cache=True, error_model="numpy")
def support(
    pos,
    vel,
    ball,
    known,
    unum,
    places,
    mates_rel,
    mates_seen,
    opps_rel,
    opps_seen,
    point,
    when,
    shape,
    field,
    motion,
    place_drive,
    point_drive,
    sooner,
):
    """What `PaperTeam._decide` makes of the team's beliefs for A agents before anyone decides on the
    ball: whether a team-mate each agent sees reaches the ball's interception point (point (A, 2) at
    when (A,)) at least field[3] s sooner from rest (`MotionModel.can_reach`), into sooner (A,); the
    drive to its place in the team's shape (by unum: `shape` (10, 2) around the ball, defenders marking
    the nearest opponent they see goal side, the keeper guarding its goal; `places` where the ball is
    unknown) into place_drive (A, 3), and to `point` into point_drive (A, 3), both `skills.goto_drive`.
    field: half length, half width, goal width, first margin, mark gap, the forwards' onside gap and final
    width (`paper_team.ONSIDE`, `FINAL_WIDTH`); motion: tau_A, v_AT, xi_A, F_dmax, the cycle."""
    hl, hw, gw, margin, gap = field[0], field[1], field[2], field[3], field[4]
    onside, width = field[5], field[6]
    tau_A, v_AT, xi_A, F_dmax, cycle = motion[0], motion[1], motion[2], motion[3], motion[4]
    for a in range(pos.shape[0]):
        px, py, vx, vy = pos[a, 0], pos[a, 1], vel[a, 0], vel[a, 1]
        # a team-mate sooner at the point (can_reach from rest, by when - margin)
        t = when[a] - margin
        decay = 1 - math.exp(-t / tau_A)
        found = False
        for j in range(mates_rel.shape[1]):
            if mates_seen[a, j]:
                mx, my = px + mates_rel[a, j, 0], py + mates_rel[a, j, 1]
            else:
                mx, my = px + 1e6, py + 1e6
            found |= _reaches(mx, my, 0.0, 0.0, point[a, 0], point[a, 1], t, decay, tau_A, v_AT)
        sooner[a] = found
        # the place in the shape
        u = unum[a]
        defender, forward = u >= 2 and u <= 5, u >= 9
        s = min(max(u - 2, 0), 9)
        bx, by = ball[a, 0], ball[a, 1]
        first, second = -math.inf, -math.inf  # the two furthest opponents it sees, by x
        for j in range(opps_rel.shape[1]):
            if opps_seen[a, j]:
                ox = px + opps_rel[a, j, 0]
                ox = 0.0 if ox != ox else ox
                if ox > first:
                    first, second = ox, first
                elif ox > second:
                    second = ox
        line = _maximum(second if second > -math.inf else bx, bx)  # the offside line
        tx = bx + shape[s, 0]
        if forward:
            tx = _minimum(tx, line - onside)
        ty = shape[s, 1]
        if forward and bx > 0.4 * hl:
            ty = (0.0 if ty == 0 else (1.0 if ty > 0 else -1.0)) * width
        low = -hl + 2.0 if defender else (-0.4 * hl if forward else -0.6 * hl)
        high = 0.0 if defender else (_maximum(line - onside, 0.0) if forward else 0.6 * hl)
        tx = _clip(tx, low, _maximum(high, low))
        if not known[a]:
            tx, ty = places[a, 0], places[a, 1]
        if defender and known[a] and bx < 0:  # mark the nearest opponent it sees, goal side
            best, k = math.inf, 0
            for j in range(opps_rel.shape[1]):
                if opps_seen[a, j]:
                    ox, oy = px + opps_rel[a, j, 0], py + opps_rel[a, j, 1]
                    ox, oy = (0.0 if ox != ox else ox) - places[a, 0], (0.0 if oy != oy else oy) - places[a, 1]
                    near = math.sqrt(ox * ox + oy * oy)
                    if near < best:
                        best, k = near, j
            if best < 15.0:
                mx, my = px + opps_rel[a, k, 0], py + opps_rel[a, k, 1]
                ux, uy = _unit(-hl - mx, 0.0 - my)
                tx, ty = mx + gap * ux, my + gap * uy
        if u == 1:  # the keeper between the ball and the middle of its goal
            ux, uy = _unit((0.0 if bx != bx else bx) - -hl, (0.0 if by != by else by) - 0.0)
            tx, ty = -hl + 1.0 * ux, _clip(0.0 + 1.0 * uy, -gw / 2, gw / 2)
        tx, ty = _clip(tx, -hl + 0.5, hl - 0.5), _clip(ty, -hw + 0.5, hw - 0.5)
        _goto(px, py, vx, vy, tx, ty, tau_A, xi_A, F_dmax, cycle, place_drive, a)
        _goto(px, py, vx, vy, point[a, 0], point[a, 1], tau_A, xi_A, F_dmax, cycle, point_drive, a)


@nb.njit(cache=True, error_model="numpy")
def kick_to(pos, vel, ball, ball_vel, rolling, target, cos_tolerance, radii, motion, drive, kick):
    """`skills.kick_to_commands`'s drives (A, 3) and kick mask (A,) for A agents at pos, moving at vel,
    kicking the ball at `ball` towards `target` (A, 2): kick when in reach and aligned within the
    tolerance (its cosine), else run behind the ball (round it when in front); with `rolling`, behind
    where the ball (moving at ball_vel) will be one cycle on, met there from within radii[3]. radii: the
    agent's radius minus the ball's, the kick reach, the spot's distance behind the ball, the meeting
    distance; motion: tau_A, v_AT (unused), xi_A, F_dmax, the cycle, tau_B."""
    tau_A, xi_A, F_dmax, cycle, tau_B = motion[0], motion[2], motion[3], motion[4], motion[5]
    ahead = 1 - math.exp(-cycle / tau_B)  # of the ball's rest displacement covered in a cycle (eq. 29)
    decay = 1 - math.exp(-cycle / tau_A)
    span = cycle - tau_A * decay  # meet_drive's: the displacement per unit terminal velocity in a cycle
    for a in range(pos.shape[0]):
        px, py, bx, by = pos[a, 0], pos[a, 1], ball[a, 0], ball[a, 1]
        ux, uy = _unit(target[a, 0] - bx, target[a, 1] - by)
        tx, ty = bx - px, by - py
        dist = math.sqrt(tx * tx + ty * ty)
        wx, wy = _unit(tx, ty)
        k = math.hypot(dist, radii[0]) <= radii[1] and wx * ux + wy * uy >= cos_tolerance
        kick[a] = k
        if k:
            drive[a, 0] = drive[a, 1] = drive[a, 2] = 0.0
            continue
        qx, qy = px - bx, py - by
        if qx * ux + qy * uy > -0.1:  # in front of the ball: round it, on the side it stands
            sx, sy = -uy, ux
            if not qx * sx + qy * sy >= 0:
                sx, sy = -sx, -sy
            gx, gy = bx + sx * 0.6 - ux * 0.3, by + sy * 0.6 - uy * 0.3
            _goto(px, py, vel[a, 0], vel[a, 1], gx, gy, tau_A, xi_A, F_dmax, cycle, drive, a)
            continue
        gx, gy = bx - ux * radii[2], by - uy * radii[2]  # behind_ball
        if rolling:
            gx, gy = gx + tau_B * ball_vel[a, 0] * ahead, gy + tau_B * ball_vel[a, 1] * ahead
            ex, ey = gx - px, gy - py
            if math.sqrt(ex * ex + ey * ey) <= radii[3]:  # skills.meet_drive
                cx, cy = px + tau_A * vel[a, 0] * decay, py + tau_A * vel[a, 1] * decay
                fx = xi_A * (gx - cx) / span
                fy = xi_A * (gy - cy) / span
                scale = _minimum(1.0, F_dmax / _maximum(math.sqrt(fx * fx + fy * fy), 1e-300))
                drive[a, 0], drive[a, 1], drive[a, 2] = fx * scale / F_dmax * 100.0, fy * scale / F_dmax * 100.0, 0.0
                continue
        _goto(px, py, vel[a, 0], vel[a, 1], gx, gy, tau_A, xi_A, F_dmax, cycle, drive, a)


def warm() -> None:
    """Compile (or load from the cache) every kernel, on one agent of the types a game gives it
    (`soccer.compiled.arg`: C-contiguous, writable; float64, int64 and bool)."""
    f1, f2, f3, yes, i1 = np.zeros(1), np.zeros((1, 2)), np.zeros((1, 3)), np.ones(1, bool), np.ones(1, np.int64)
    rel, cov, x, P = np.zeros((1, 1, 2)), np.tile(np.eye(2), (1, 1, 1)), np.zeros((1, 4)), np.tile(np.eye(4), (1, 1, 1))
    wire_round(np.ones(2), np.empty(2))
    vision(
        f3,
        f3,
        f1,
        f1,
        i1 - 1,
        np.zeros((3, 1, 1)),
        np.zeros(3),
        np.ones(3),
        np.empty((1, 1, 3)),
        np.empty((1, 1), bool),
    )
    hear(i1 - 1, f1, i1 - 1, np.zeros((1, 2)), f3, f1 + 1, 50.0, 0.4, np.empty((1, 2), np.int64), np.empty((1, 2)))
    ball_predict(x, P, 0.1, 0.9, np.eye(4), np.empty((1, 4)), np.empty((1, 4, 4)))
    ball_sighting(np.ones((1, 3)), yes, f2, f1, f1, cov, f1, f1, np.ones(3), np.empty((1, 2)), cov.copy(), f2.copy())
    ball_observe(x, P, f1.copy(), f2, yes, cov, 11.8, 25.0)
    intercept(f2, f2, f2, f2, np.zeros(2), 0.4, 1.6, 3.0, np.empty((1, 2)), np.empty(1))
    kick_to(f2, f2, f2, f2, True, f2, 0.9, np.ones(4), np.ones(6), np.empty((1, 3)), yes.copy())
    beliefs = (rel, yes[:, None], rel, yes[:, None])
    support(
        f2,
        f2,
        f2,
        yes,
        i1,
        f2,
        *beliefs,
        f2,
        f1,
        np.zeros((10, 2)),
        np.ones(9),
        np.ones(6),
        f3.copy(),
        f3.copy(),
        yes.copy(),
    )
