"""The whole AMCL + KFSF update of all agents (`mcl.ParticleFilter.update`) as one compiled kernel.

numba compiles it on first use and caches the machine code on disk (`cache=True`: once per machine and
version). One pass per agent over its particles does what the numpy reference (`localization.mcl`, the
same equations, kept as the reference) does in some forty array operations: the motion model's
prediction (eqs. 10-11) with its noise, the measurement model (Table 1's Gaussians), AgentState's
angles, w_avg and Algorithm 3's averages, normalisation, systematic resampling (Table 4.4), injection
from the SampleLandmarkModel (KFSF: eq. 45's fused fixes; or "random", "closest", "average") and the
estimate. Re-initialising a teleported agent stays with the reference (`ParticleFilter._kidnapped`).

What differs from the reference, on purpose (the tests hold both to each other):

- Random numbers: a counter-based generator (splitmix64 under a key per agent and update, mixed from
  the agent's key, drawn once from its numpy stream, and the filter's count of updates; then a counter
  per use and particle), so that each draw costs a few instructions, only the draws used are made, and
  an agent's numbers do not depend on the other agents of the batch. Normals by inverse transform: the half-normal's
  quantile function tabulated at 2 x 4097 points (the last 1/4096 of the tail on a finer table) and
  interpolated linearly; the tail is cut at 5.5 sigma (a chance of 3e-8; the reference's Box-Muller
  cuts at 5.8).
- arctan2, sin and cos as polynomials (fitted by iterated least squares to their minimax; within
  2 float32 ulps), so that the loops over particles run in SIMD registers; libm's arctan2f alone
  costs 54 ns a call here. The elevation is atan2(dz, h), the reference's arcsin(dz / d).
- Sums over the seen landmarks in the order they are listed, the log of the distances as the log
  of their product: the same numbers to float32 rounding.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from scipy.special import erfinv

F = np.float32
TWO_PI = 2 * math.pi
PI32, TWO_PI32, INV_TWO_PI32, HALF_PI32 = F(math.pi), F(TWO_PI), F(1 / TWO_PI), F(math.pi / 2)
ONE, HALF, ZERO = F(1.0), F(0.5), F(0.0)
UNDERFLOW = -100.0  # as localization.mcl.UNDERFLOW: log-weights below this (relative) count as zero
STRATEGY = {"kfsf": 0, "random": 1, "closest": 2, "average": 3}
# the counter's uses of random numbers (under an agent's key of the update)
_MOTION, _PANTILT, _INJECT, _INJECT_XY, _RESAMPLE, _CHOICE = 0, 4, 6, 7, 9, 10

# atan(a) = a P(a^2) on [0, 1]; sin(x) = x S(x^2), cos(x) = C(x^2) on [-pi, pi] (coefficients from the
# constant term up; iterated reweighted least squares on 4,000-6,000 Chebyshev nodes, float64)
ATAN = tuple(
    F(c)
    for c in (
        0.99999989,
        -0.33332597,
        0.19985907,
        -0.14161229,
        0.10498945,
        -0.07234855,
        0.0397812,
        -0.01440134,
        0.00245672,
    )
)
SIN = (
    0.9999999945684475,
    -0.16666664583739735,
    0.008333310396794698,
    -0.00019840155404814424,
    2.752945443537377e-06,
    -2.4676967906446686e-08,
    1.3451460422980908e-10,
)
COS = (
    1.0000000003363572,
    -0.49999999656314437,
    0.041666660154305486,
    -0.0013888842678087866,
    2.4799971037747146e-05,
    -2.7526316838524477e-07,
    2.0542496413728295e-09,
    -9.549801863804083e-12,
)

_LEVEL = 4096  # buckets of each level of the half-normal's quantile table


def _quantile_table() -> np.ndarray:
    """(8192,) float32: the half-normal quantile Q(t) = sqrt(2) erfinv(t) at t = k / 4096 (k < 4096),
    then within the last of those buckets at t = (4095 + k / 4096) / 4096 (k = 1 .. 4096; the last node
    at t = 1 - 2^-25 instead of 1)."""
    k = np.arange(1, _LEVEL + 1, dtype=np.float64)
    t = np.concatenate([np.arange(_LEVEL) / _LEVEL, (_LEVEL - 1 + k / _LEVEL) / _LEVEL])
    t[-1] = 1.0 - 2.0**-25
    return (math.sqrt(2.0) * erfinv(t)).astype(F)


QUANTILE = _quantile_table()
# exp(x) = 2^k 2^f, k = rint(x / ln 2), |f| <= 1/2: 2^f by its Taylor series to the 12th power (the rest
# below 2e-16 of it), 2^k from a table (k >= -145 above UNDERFLOW)
EXP2 = tuple(math.log(2.0) ** j / math.factorial(j) for j in range(13))
POW2 = np.array([2.0**k for k in range(-150, 2)])


# ---------------------------------------------------------------------- scalar pieces
@nb.njit(inline="always", error_model="numpy")
def _mix(key, counter):
    """splitmix64 of the counter under the key: 64 random bits."""
    z = key + counter * np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@nb.njit(inline="always", error_model="numpy")
def _counter(use, i):
    return np.uint64((use << 32) + i)


@nb.njit(inline="always", error_model="numpy")
def uniform(key, use, i):
    """A uniform draw in [0, 1) (float64, 53 bits)."""
    return float(_mix(key, _counter(use, i)) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@nb.njit(inline="always", error_model="numpy")
def normal(key, use, i, table):
    """A standard normal draw (float32) by the tabulated inverse transform of 64 random bits: the sign,
    12 bits of the bucket, 12 of the sub-bucket and 24 of the fraction."""
    h = _mix(key, _counter(use, i))
    b = np.int64((h >> np.uint64(51)) & np.uint64(4095))
    s = np.int64((h >> np.uint64(39)) & np.uint64(4095))
    f = F(np.int64((h >> np.uint64(15)) & np.uint64(0xFFFFFF))) * F(2.0**-24)
    tail = b == _LEVEL - 1
    lo = b + s if tail else b
    t = f if tail else (F(s) + f) * F(2.0**-12)
    x = table[lo] + (table[lo + 1] - table[lo]) * t
    return -x if (h >> np.uint64(63)) else x


@nb.njit(inline="always", error_model="numpy")
def exp_neg(x):
    """exp(x) (float64) for x in (UNDERFLOW, 0]; 0 elsewhere and for NaN (mcl.weight_exp's cut), branch-free."""
    ok = x > UNDERFLOW and x <= 0.0
    y = x * (1.0 / math.log(2.0)) if ok else 0.0
    k = np.rint(y)
    r = y - k
    p = EXP2[12]
    for j in range(11, -1, -1):
        p = p * r + EXP2[j]
    return POW2[np.int64(k) + 150] * p if ok else 0.0


@nb.njit(inline="always", error_model="numpy")
def atan2(y, x):
    """arctan2 (float32) by a polynomial on [0, 1] and the octant's symmetries, branch-free."""
    ax, ay = abs(x), abs(y)
    big = max(ax, ay)
    a = min(ax, ay) / (big if big > ZERO else ONE)
    s = a * a
    p = ATAN[8]
    p = p * s + ATAN[7]
    p = p * s + ATAN[6]
    p = p * s + ATAN[5]
    p = p * s + ATAN[4]
    p = p * s + ATAN[3]
    p = p * s + ATAN[2]
    p = p * s + ATAN[1]
    p = p * s + ATAN[0]
    r = p * a
    r = HALF_PI32 - r if ay > ax else r
    r = PI32 - r if x < ZERO else r
    return -r if y < ZERO else r


@nb.njit(inline="always", error_model="numpy")
def sin_cos(x):
    """sin and cos (float64) of x in [-pi, pi] by polynomials."""
    s = x * x
    sp = SIN[6]
    sp = sp * s + SIN[5]
    sp = sp * s + SIN[4]
    sp = sp * s + SIN[3]
    sp = sp * s + SIN[2]
    sp = sp * s + SIN[1]
    sp = sp * s + SIN[0]
    cp = COS[7]
    cp = cp * s + COS[6]
    cp = cp * s + COS[5]
    cp = cp * s + COS[4]
    cp = cp * s + COS[3]
    cp = cp * s + COS[2]
    cp = cp * s + COS[1]
    cp = cp * s + COS[0]
    return sp * x, cp


@nb.njit(inline="always", error_model="numpy")
def _wrap32(e):
    """An angle difference in (-3 pi, 3 pi) to [-pi, pi] (float32)."""
    e = e - TWO_PI32 if e > PI32 else e
    e = e + TWO_PI32 if e < -PI32 else e
    e = e - TWO_PI32 if e > PI32 else e
    return e + TWO_PI32 if e < -PI32 else e


@nb.njit(inline="always", error_model="numpy")
def _log_add(log_a, log_b):
    """log(exp(log_a) + exp(log_b))."""
    m = max(log_a, log_b)
    if m == -np.inf:
        return -np.inf
    return m + math.log(math.exp(log_a - m) + math.exp(log_b - m))


# ---------------------------------------------------------------------- per-agent pieces
@nb.njit(inline="always", error_model="numpy")
def _dot(u, v):
    """sum u v in eight partial sums, added in a fixed order: four times faster than one running sum,
    and the same numbers on every CPU."""
    n = u.size
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = 0.0
    n8 = n - n % 8
    for i in range(0, n8, 8):
        a0 += u[i] * v[i]
        a1 += u[i + 1] * v[i + 1]
        a2 += u[i + 2] * v[i + 2]
        a3 += u[i + 3] * v[i + 3]
        a4 += u[i + 4] * v[i + 4]
        a5 += u[i + 5] * v[i + 5]
        a6 += u[i + 6] * v[i + 6]
        a7 += u[i + 7] * v[i + 7]
    for i in range(n8, n):
        a0 += u[i] * v[i]
    return ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7))


@nb.njit(inline="always", error_model="numpy")
def _sum(u):
    """sum u, in `_dot`'s order."""
    n = u.size
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = 0.0
    n8 = n - n % 8
    for i in range(0, n8, 8):
        a0 += u[i]
        a1 += u[i + 1]
        a2 += u[i + 2]
        a3 += u[i + 3]
        a4 += u[i + 4]
        a5 += u[i + 5]
        a6 += u[i + 6]
        a7 += u[i + 7]
    for i in range(n8, n):
        a0 += u[i]
    return ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7))


@nb.njit(inline="always", error_model="numpy")
def _max(u):
    """The largest of u (-inf for none)."""
    m = -np.inf
    for i in range(u.size):
        m = u[i] if u[i] > m else m
    return m


@nb.njit(cache=True, error_model="numpy")
def camera(state, w, a, out, scratch):
    """The camera of agent a's particles with weights w (N,): out = [pan, tilt, pan spread, tilt spread],
    pan's mean circular about the heaviest particle and within [-pi, pi] (mcl._camera). scratch: (2, N)."""
    n = state.shape[2]
    heaviest = 0
    for i in range(1, n):
        if w[i] > w[heaviest]:
            heaviest = i
    pan, tilt = state[4, a], state[5, a]
    ref = pan[heaviest]
    si, co = scratch[0], scratch[1]
    for i in range(n):
        si[i], co[i] = sin_cos(float(_wrap32(pan[i] - ref)))
    c, s, t = _dot(w, co), _dot(w, si), _dot(w, tilt)
    for i in range(n):
        co[i] = tilt[i] - t
    out[0] = min(max(ref + math.atan2(s, c), -math.pi), math.pi)
    out[1] = t
    out[2] = math.sqrt(-2.0 * math.log(min(max(math.sqrt(c * c + s * s), 1e-300), 1.0)))
    for i in range(n):
        si[i] = w[i] * co[i]
    out[3] = math.sqrt(_dot(si, co))


@nb.njit(cache=True, error_model="numpy")
def estimate(state, weights, mean, cov, pan_std, tilt_std):
    """The estimate of every agent (mcl._estimate): the weighted mean state (A, 6) (pan circular), the
    covariance of x, y (A, 2, 2) and the cameras' spread (A,)."""
    a_n, n = weights.shape
    cam = np.empty(4)
    scratch = np.empty((3, n))
    for a in range(a_n):
        w = weights[a]
        camera(state, w, a, cam, scratch)
        for k in range(4):
            mean[a, k] = _dot(w, state[k, a])
        mean[a, 4], mean[a, 5] = cam[0], cam[1]
        x, y, mx, my = state[0, a], state[1, a], mean[a, 0], mean[a, 1]
        dx, dy, wdx = scratch[0], scratch[1], scratch[2]
        for i in range(n):
            dx[i] = x[i] - mx
            dy[i] = y[i] - my
            wdx[i] = w[i] * dx[i]
        sxy = _dot(wdx, dy)
        cov[a, 0, 0], cov[a, 0, 1], cov[a, 1, 0] = _dot(wdx, dx), sxy, sxy
        for i in range(n):
            wdx[i] = w[i] * dy[i]
        cov[a, 1, 1] = _dot(wdx, dy)
        pan_std[a], tilt_std[a] = cam[2], cam[3]


@nb.njit(cache=True, error_model="numpy")
def vision_log_likelihood(state, a, polar, seen, landmarks, sigma, height, out):
    """The log-likelihood (N,) of agent a's vision of its seen landmarks at each particle
    (mcl.measurement_model, float32 like the state, the sum in float64); returns the number seen."""
    n = state.shape[2]
    inv_d, inv_t, inv_p = F(1.0 / sigma[0]), F(1.0 / sigma[1]), F(1.0 / sigma[2])
    acc = np.zeros(n, F)
    dist = np.empty(n, F)
    prod = np.ones(n)
    x, y, pan, tilt = state[0, a], state[1, a], state[4, a], state[5, a]
    count = 0
    for k in range(seen.shape[1]):
        if not seen[a, k]:
            continue
        count += 1
        lx, ly = F(landmarks[a, k, 0]), F(landmarks[a, k, 1])
        dz = F(landmarks[a, k, 2]) - F(height)
        od, ot, op = F(polar[a, k, 0]), F(polar[a, k, 1]), F(polar[a, k, 2])
        for i in range(n):
            dx = lx - x[i]
            dy = ly - y[i]
            h2 = dx * dx + dy * dy
            d = math.sqrt(h2 + dz * dz)
            r_d = (od / d - ONE) * inv_d
            r_t = _wrap32(ot + pan[i] - atan2(dy, dx)) * inv_t
            r_p = (op + tilt[i] - atan2(dz, math.sqrt(h2))) * inv_p
            acc[i] += F(-0.5) * (r_d * r_d + r_t * r_t + r_p * r_p)
            dist[i] = d
        for i in range(n):  # apart: with the float64 product in it, the loop above does not vectorise
            prod[i] *= float(dist[i])
    constant = -(math.log(sigma[0] * sigma[1] * sigma[2]) + 1.5 * math.log(TWO_PI)) * count
    for i in range(n):
        out[i] = float(acc[i]) - math.log(prod[i]) + constant
    return count


@nb.njit(cache=True, error_model="numpy")
def landmark_source(a, polar, seen, landmarks, angle, spread, sigma, strategy, u, out):
    """The Gaussian agent a's injected particles are drawn from (mcl.sample_landmark_model): out =
    [mean x, mean y, P00, P01, P11], from the fixes of its seen landmarks seen by a camera at angle
    (pan, tilt) known to spread; u chooses the landmark of "random". False if it sees none."""
    k_n = seen.shape[1]
    s_across = sigma[1] ** 2 + spread[0] ** 2
    s_elev = sigma[2] ** 2 + spread[1] ** 2
    count = 0
    for k in range(k_n):
        count += seen[a, k]
    if count == 0:
        return False
    pick = -1
    if strategy == 1:  # random: the first seen landmark whose running count exceeds u * count
        target, run = u * count, 0
        for k in range(k_n):
            run += seen[a, k]
            if seen[a, k] and run > target:
                pick = k
                break
    elif strategy == 2:  # closest
        best = np.inf
        for k in range(k_n):
            if seen[a, k] and polar[a, k, 0] < best:
                best, pick = polar[a, k, 0], k
    ia = ib = id_ = ux = uy = 0.0  # kfsf: information sums
    mx = my = c00 = c01 = c11 = 0.0  # average: sums of the fixes and of their covariances
    for k in range(k_n):
        if not seen[a, k] or (pick >= 0 and k != pick):
            continue
        d, azimuth, elevation = polar[a, k, 0], polar[a, k, 1] + angle[0], polar[a, k, 2] + angle[1]
        h = d * math.cos(elevation)
        rx, ry, rz = h * math.cos(azimuth), h * math.sin(azimuth), d * math.sin(elevation)
        h2 = max(rx * rx + ry * ry, 1e-12)
        across = h2 * s_across
        kk = sigma[0] ** 2 + rz * rz / h2 * s_elev - s_across
        r00, r01, r11 = across + kk * rx * rx, kk * rx * ry, across + kk * ry * ry
        zx, zy = landmarks[a, k, 0] - rx, landmarks[a, k, 1] - ry
        if strategy == 0:
            w = 1.0 / (r00 * r11 - r01 * r01)
            i00, i01, i11 = r11 * w, -r01 * w, r00 * w
            ia += i00
            ib += i01
            id_ += i11
            ux += i00 * zx + i01 * zy
            uy += i01 * zx + i11 * zy
        else:
            mx += zx
            my += zy
            c00 += r00
            c01 += r01
            c11 += r11
    if strategy == 0:
        det = ia * id_ - ib * ib
        p00, p01, p11 = id_ / det, -ib / det, ia / det
        out[0], out[1] = p00 * ux + p01 * uy, p01 * ux + p11 * uy
        out[2], out[3], out[4] = p00, p01, p11
    else:
        m = 1 if pick >= 0 else count
        out[0], out[1] = mx / m, my / m
        out[2], out[3], out[4] = c00 / (m * m), c01 / (m * m), c11 / (m * m)
    return True


# ---------------------------------------------------------------------- the update
@nb.njit(cache=True, nogil=True, error_model="numpy")
def update(
    state,  # (6, A, N) float32, in place
    log_w,  # (A, N) float64, in place
    averages,  # (2, A): log w_slow, log w_fast, in place
    force,  # (A, 2) N
    pantilt,  # (A, 2) rad
    pantilt_mask,  # (A,)
    polar,  # (A, K, 3)
    seen,  # (A, K)
    pan_tilt,  # (A, 2) AgentState's, NaN where not reported
    teleported,  # (A,)
    landmarks,  # (A, K, 3)
    coefficients,  # (4,) float32: position per velocity, position per force, velocity kept, per force
    numbers,  # (14,) the settings (see mcl.ParticleFilter._numbers)
    strategy,  # -1: plain MCL (inject only when degenerate); else STRATEGY's code
    per_landmark,  # w_avg "per_landmark" (else "raw")
    ess_threshold,  # resample when ESS < this N (0: every update)
    keys,  # (A,) uint64: each agent's key
    updates,  # uint64: the filter's updates so far (with an agent's key, this update's random numbers)
    table,  # QUANTILE
    weights,  # out (A, N)
    injected,  # out (A,)
    cameras,  # out (A, 4): the predicted cloud's camera, of the teleported agents
    mean,  # out, as `estimate`
    cov,
    pan_std,
    tilt_std,
):
    """One step of Algorithm 3 (2) for every agent, as ParticleFilter.update with the systematic
    resampler: predict, weigh, update the averages, resample with injection, estimate."""
    sigma = numbers[0:3]
    drive_noise, impulse_noise, pantilt_noise = F(numbers[3]), F(numbers[4]), F(numbers[5])
    step_pan, step_tilt, limit_pan, limit_tilt = F(numbers[6]), F(numbers[7]), F(numbers[8]), F(numbers[9])
    rounding, height, alpha_slow, alpha_fast = numbers[10], numbers[11], numbers[12], numbers[13]
    by_v, by_f, keep_v, add_f = coefficients[0], coefficients[1], coefficients[2], coefficients[3]
    a_n, n = log_w.shape
    log_n = math.log(n)
    vision = np.empty(n)
    lw = np.empty(n)
    avg = np.empty(n)
    source = np.empty(5)
    cam = np.empty(4)
    old = np.empty((6, n), F)
    scratch = np.empty((2, n))
    edge = 1.0 / math.radians(0.05)
    for a in range(a_n):
        key = _mix(keys[a], updates)
        # Algorithm 3, line 5: the motion model (eqs. 10-11) under the noisy drive, from a velocity
        # given an unmodelled impulse
        fx, fy = F(force[a, 0]), F(force[a, 1])
        for i in range(n):
            gx = fx * (normal(key, _MOTION, i, table) * drive_noise + ONE)
            gy = fy * (normal(key, _MOTION + 1, i, table) * drive_noise + ONE)
            vx = normal(key, _MOTION + 2, i, table) * impulse_noise + state[2, a, i]
            vy = normal(key, _MOTION + 3, i, table) * impulse_noise + state[3, a, i]
            state[0, a, i] = vx * by_v + state[0, a, i] + by_f * gx
            state[1, a, i] = vy * by_v + state[1, a, i] + by_f * gy
            state[2, a, i] = vx * keep_v + gx * add_f
            state[3, a, i] = vy * keep_v + gy * add_f
        if pantilt_mask[a]:
            dp = min(max(F(pantilt[a, 0]), -step_pan), step_pan)
            dt = min(max(F(pantilt[a, 1]), -step_tilt), step_tilt)
            for i in range(n):
                pan = state[4, a, i] + dp + pantilt_noise * normal(key, _PANTILT, i, table)
                tilt = state[5, a, i] + dt + pantilt_noise * normal(key, _PANTILT + 1, i, table)
                state[4, a, i] = min(max(pan, -limit_pan), limit_pan)
                state[5, a, i] = min(max(tilt, -limit_tilt), limit_tilt)

        # lines 6-9: the importance weights (log space) and w_avg
        count = vision_log_likelihood(state, a, polar, seen, landmarks, sigma, height, vision)
        looks = count > 0
        for i in range(n):
            lw[i] = vision[i]
        if rounding > 0:
            for j in range(2):
                rep = pan_tilt[a, j]
                if rep == rep:  # reported
                    for i in range(n):
                        e = state[4 + j, a, i] - rep
                        err = abs(e - TWO_PI * np.rint(e / TWO_PI))
                        out = max(err - rounding, 0.0) * edge
                        lw[i] -= 0.5 * out * out
        inv_count = 1.0 / max(count, 1)
        for i in range(n):
            ll = lw[i]
            x = vision[i] * inv_count if per_landmark else ll
            avg[i] = x if math.isfinite(x) else -np.inf
            v = log_w[a, i] + ll
            lw[i] = v if math.isfinite(v) else -np.inf
        top = _max(lw)
        degenerate = looks and top == -np.inf
        m = _max(avg)
        log_w_avg = -np.inf
        if m > -np.inf:
            tmp = scratch[0]
            for i in range(n):
                tmp[i] = exp_neg(avg[i] - m)
            log_w_avg = m + math.log(_sum(tmp)) - log_n
        # lines 11-12: the short- and long-term averages (started at the first measurement)
        inject_p = 0.0
        if looks and math.isfinite(log_w_avg):
            if not math.isfinite(averages[0, a]):
                averages[0, a] = averages[1, a] = log_w_avg
            else:
                s = log_w_avg if alpha_slow >= 1 else math.log1p(-alpha_slow) + averages[0, a]
                f = log_w_avg if alpha_fast >= 1 else math.log1p(-alpha_fast) + averages[1, a]
                if alpha_slow < 1:
                    s = _log_add(s, math.log(alpha_slow) + log_w_avg)
                if alpha_fast < 1:
                    f = _log_add(f, math.log(alpha_fast) + log_w_avg)
                averages[0, a], averages[1, a] = s, f
                if strategy >= 0:
                    inject_p = max(0.0, 1.0 - math.exp(f - s))
        if degenerate:
            inject_p = 1.0
        # lines 13-15: normalise (degenerate: 1 / N)
        if degenerate:
            lw[:] = 0.0
            top = 0.0
        shift = top if math.isfinite(top) else 0.0
        w = weights[a]
        for i in range(n):
            x = lw[i] - shift
            lw[i] = x
            w[i] = exp_neg(x)
        total = _sum(w)
        log_total = math.log(total) if total > 0 else -np.inf
        for i in range(n):
            w[i] /= total
            lw[i] -= log_total
        # lines 16-24: resample, injecting with probability inject_p
        resample = looks
        if ess_threshold > 0 and looks:
            sq = 0.0
            for i in range(n):
                sq += weights[a, i] * weights[a, i]
            resample = (1.0 / sq < ess_threshold * n) or inject_p > 0
        if teleported[a] or (resample and inject_p > 0):
            camera(state, weights[a], a, cam, scratch)
            cameras[a] = cam
        if resample:
            for k in range(6):
                for i in range(n):
                    old[k, i] = state[k, a, i]
            r = uniform(key, _RESAMPLE, 0)
            c, j, below_prev = 0.0, 0, 0
            for i in range(n):
                c += weights[a, i]
                below = n if i == n - 1 else min(max(int(math.ceil(c * n - r)), 0), n)
                for _ in range(below - below_prev):
                    for k in range(6):
                        state[k, a, j] = old[k, i]
                    j += 1
                below_prev = max(below, below_prev)
        injected[a] = 0
        if resample and inject_p > 0:
            u = uniform(key, _CHOICE, 0)
            plain = strategy if strategy >= 0 else 0  # plain MCL injects from KFSF to recover
            if landmark_source(a, polar, seen, landmarks, cam[0:2], cam[2:4], sigma, plain, u, source):
                l11 = math.sqrt(source[2])
                l21 = source[3] / l11
                l22 = math.sqrt(max(source[4] - l21 * l21, 0.0))
                for i in range(n):
                    if uniform(key, _INJECT, i) < inject_p:
                        z0 = float(normal(key, _INJECT_XY, i, table))
                        z1 = float(normal(key, _INJECT_XY + 1, i, table))
                        state[0, a, i] = source[0] + l11 * z0
                        state[1, a, i] = source[1] + l21 * z0 + l22 * z1
                        injected[a] += 1
        if resample or degenerate:
            for i in range(n):
                log_w[a, i] = 0.0
                weights[a, i] = 1.0 / n
        else:
            for i in range(n):
                log_w[a, i] = lw[i]
    estimate(state, weights, mean, cov, pan_std, tilt_std)


def warm() -> None:
    """Compile (or load from the cache) every function the filter calls, on a small input."""
    a, n, k = 1, 2, 1
    estimate(
        np.zeros((6, a, n), F), np.full((a, n), 0.5), np.zeros((a, 6)), np.zeros((a, 2, 2)), np.zeros(a), np.zeros(a)
    )
    update(
        np.zeros((6, a, n), F),
        np.zeros((a, n)),
        np.full((2, a), np.nan),
        np.zeros((a, 2)),
        np.zeros((a, 2)),
        np.zeros(a, bool),
        np.ones((a, k, 3)),
        np.ones((a, k), bool),
        np.full((a, 2), np.nan),
        np.zeros(a, bool),
        np.ones((a, k, 3)),
        np.ones(4, F),
        np.ones(14),
        0,
        True,
        0.0,
        np.ones(a, np.uint64),
        np.uint64(0),
        QUANTILE,
        np.zeros((a, n)),
        np.zeros(a, np.int64),
        np.zeros((a, 4)),
        np.zeros((a, 6)),
        np.zeros((a, 2, 2)),
        np.zeros(a),
        np.zeros(a),
    )
