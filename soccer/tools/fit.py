"""Refit F_dmax, xi_A, F_kmax and xi_B from trajectory logs (the paper's section 3.5).

The fit finds its own segments, so it works on a scenario log as on a whole match:
- agent segments: runs of steps under one constant drive force (eq. 11 holds, m a + xi v constant);
- ball kick segments: 10 steps of constant kick force on a ball that stays on the ground, then free;
- free ball segments: the ball with no force but drag (eq. 29), e.g. after a bounce off a player.
Collisions, set pieces and teleports break segments; what is too short is dropped.

For a given drag coefficient every segment's model is linear in its force and initial velocity
(the positions are fitted, as the paper did, with p0 the segment's first logged position), so the
drag is found by minimising the profiled residual sum of squares (variable projection) and each
segment's force and start velocity by linear least squares. F_dmax is the mean force of the
full-power drives (the densest 2 % window of drive forces), F_kmax that of the full-power ground
kicks: a log without full-power drives or kicks gives less, said in `notes`.

Uncertainty. Each coefficient comes with a 95 % interval (`*_ci`) made of two parts, both reported:
- statistical (`*_se`): the least-squares standard error. The drag's is, from CLUSTERS segments on,
  the sandwich estimate clustered by segment (what a segment shares, its command's noise or a light
  contact, does not average out over its steps), at least the independent-residuals one from the
  profile's curvature (measured on 30 s chaser matches: 13 to 37 times that one).
  The force's adds the linear fits' errors and the effectors' noise the log's metadata states (each
  drive or kick command is drawn once with it), or the spread of the full-power forces when that is
  larger (then with Student's t for their number), to the drag's error, which every segment shares;
- systematic (`*_systematic`): the world integrates the paper's models with semi-implicit Euler steps
  of h = dt / substeps, whose decay per step 1 / (1 + h / tau) differs from the model's
  exp(-h / tau) by a time constant of h / 2 too long; fitting the continuous model to it can be off by
  up to h / (2 tau) relative (measured on noise-free scenario logs: 0.06 % of 0.25 % for the agent,
  0.02 % of 0.05 % for the ball). Logs that do not say how they were integrated get none.
The interval is the estimate +- (the quantile times the standard error + the systematic half-width).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pyarrow as pa
from scipy.optimize import minimize_scalar
from scipy.stats import t as student_t

from ..protocol.constants import KICK_MARGIN, KICK_STEPS, Coefficients, Noise, in_range, range_of
from ..protocol.percepts import GameInfo
from ..provenance import differences
from ..sim.config import Bodies
from .trajectory import COLUMNS, body_track, read_log

MIN_AGENT_STEPS = 10
MIN_FREE_STEPS = 20
FULL_POWER_WINDOW = 0.01  # full-power forces agree within +-1 % (the noise is 0.4-0.5 %)
OUTLIER_RMS = 0.005  # m: a segment fitting worse than this had a contact in it
CLUSTERS = 20  # segments from which the drag's standard error is clustered by segment
KICK_DIRECTION_TOLERANCE = 0.1  # rad between a kick's force and its kicker's line to the ball
MIN_ROWS = 3 * MIN_AGENT_STEPS


@dataclass
class _Segments:
    """Concatenated segments of one kind: rows of every segment, with their segment id."""

    seg: np.ndarray  # (N,) segment id of each row
    s: np.ndarray  # (N,) time since the segment's start
    y: np.ndarray  # (N, 2) position minus the segment's first position
    v0: np.ndarray  # (S, 2) logged velocity at each segment's start
    mass: np.ndarray  # (S,) mass of the body of each segment
    kicked: np.ndarray  # (S,) whether a 10-step force acts at the start (ball) / throughout (agent)

    @property
    def n(self) -> int:
        return len(self.mass)


def _concat(pieces, masses, kicked) -> _Segments:
    seg = np.concatenate([np.full(len(s), k) for k, (s, _, _) in enumerate(pieces)])
    return _Segments(
        seg,
        np.concatenate([s for s, _, _ in pieces]),
        np.concatenate([y for _, y, _ in pieces]),
        np.array([v for _, _, v in pieces]),
        np.asarray(masses, float),
        np.asarray(kicked, bool),
    )


def _piece(track, rows: slice):
    """(time since start, position minus start position, start velocity) of some rows of a track."""
    x = np.stack([track["x"][rows], track["y"][rows]], axis=1)
    v0 = np.array([track["vx"][rows][0], track["vy"][rows][0]])
    return track["t"][rows] - track["t"][rows][0], x - x[0], v0


def _runs(flag: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) of the runs of True in a boolean array."""
    d = np.diff(np.concatenate([[0], flag.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def _velocity_and_acceleration(track, dt: float):
    """Mean acceleration and velocity over every interval (n-1, 2) of `dt`, and whether the
    interval's displacement agrees with its velocities (a teleport does not)."""
    v = np.stack([track["vx"], track["vy"]], axis=1)
    x = np.stack([track["x"], track["y"]], axis=1)
    a = np.diff(v, axis=0) / dt
    v_mid = 0.5 * (v[1:] + v[:-1])
    dx = np.diff(x, axis=0)
    moved = np.linalg.norm(dx - dt * v_mid, axis=1) <= 1e-3 + 0.05 * np.linalg.norm(dx, axis=1)
    return a, v_mid, moved


def _drag_guess_agent(a, v_mid, mass) -> float:
    """xi/m from consecutive intervals under the same force: a_{k+1} - a_k = -(xi/m)(v_{k+1} - v_k)."""
    da, dv = np.diff(a, axis=0), np.diff(v_mid, axis=0)
    n2 = np.sum(dv * dv, axis=1)
    ok = n2 > 1e-10
    if not ok.any():
        return math.nan
    return float(mass * np.median(-np.sum(da[ok] * dv[ok], axis=1) / n2[ok]))


def _agent_segments(track, mass, xi0, dt):
    """Runs of intervals whose implied force m a + xi v stays constant, with the body moving."""
    a, v_mid, moved = _velocity_and_acceleration(track, dt)
    f = mass * a + xi0 * v_mid
    jump = np.linalg.norm(np.diff(f, axis=0), axis=1)
    scale = np.linalg.norm(f[1:], axis=1)
    # same[k]: intervals k and k+1 share a force, and neither is a teleport
    same = (jump <= np.maximum(1.0, 0.01 * scale)) & moved[1:] & moved[:-1]
    out = []
    for i, j in _runs(same):  # same[i:j] all True: intervals i .. j share one force, rows i .. j + 1
        if j + 1 - i < MIN_AGENT_STEPS:
            continue
        piece = _piece(track, slice(i, j + 2))
        if np.linalg.norm(piece[1][-1]) < 0.01:
            continue  # at rest: says nothing about the drive
        out.append(piece)
    return out


def _one_kicker(track, players: np.ndarray, row: int, force: np.ndarray, reach: float) -> bool:
    """Whether the force starting at `row` is one player's kick: exactly one player (players (P, T, 3))
    within kick reach of the ball, and the force along that player's line to the ball (a kick's
    direction is agent to ball, plus 0.02 rad of noise; 0.1 rad allowed). Two players kicking in the
    same step add their forces, which is no kick of a known strength."""
    ball = np.array([track["x"][row], track["y"][row], track["z"][row]])
    d = np.linalg.norm(players[:, row] - ball, axis=1)
    near = np.flatnonzero(d <= reach + 1e-3)
    if len(near) != 1:
        return False
    line = ball[:2] - players[near[0], row, :2]
    cos = np.dot(line, force[:2]) / max(np.linalg.norm(line) * np.linalg.norm(force[:2]), 1e-300)
    return bool(cos >= math.cos(KICK_DIRECTION_TOLERANCE))


def _ball_segments(track, mass, xi0, players: np.ndarray, reach: float, dt: float):
    """Ground kicks (10 intervals of one force, ball on the ground, one kicker) followed by free
    rolling, and free stretches that follow anything else."""
    a, v_mid, moved = _velocity_and_acceleration(track, dt)
    f = mass * a + xi0 * v_mid
    fn = np.linalg.norm(f, axis=1)
    # free rolling leaves m a + xi v at zero but for the error of the drag guess (5 % allowed)
    forced = (fn > 0.05 + 0.05 * xi0 * np.linalg.norm(v_mid, axis=1)) | ~moved
    kicks, frees = [], []
    n = len(f)
    runs = _runs(forced)
    for idx, (i, j) in enumerate(runs):  # forced intervals i .. j-1, then free ones j .. end-1
        end = runs[idx + 1][0] if idx + 1 < len(runs) else n
        seg_f = f[i:j]
        steady = np.all(np.linalg.norm(seg_f - seg_f.mean(axis=0), axis=1) <= 0.02 * fn[i:j].mean())
        grounded = np.all(track["z"][i : j + 1] <= track["z"][i] + 0.01)
        if end - j < MIN_FREE_STEPS:
            continue
        if j - i == KICK_STEPS and steady and grounded and _one_kicker(track, players, i, seg_f.mean(axis=0), reach):
            kicks.append((i, end))
        else:
            frees.append((j, end))
    if runs and runs[0][0] >= MIN_FREE_STEPS:
        frees.append((0, runs[0][0]))
    if not runs and n >= MIN_FREE_STEPS:
        frees.append((0, n))

    moving = [p for p in (_piece(track, slice(i, j + 1)) for i, j in frees) if np.linalg.norm(p[1][-1]) > 0.05]
    return [_piece(track, slice(i, j + 1)) for i, j in kicks], moving


def _basis(s, tau, xi, kick_time):
    """Regressors of the start velocity (h) and the force (g) in position(s) = h v0 + g F for a
    force acting for `kick_time` (inf: throughout) then drag only (eqs. 11, 18, 27, 29)."""
    t1 = np.minimum(s, kick_time)
    e1 = np.exp(-t1 / tau)
    rest = np.exp(-np.maximum(s - kick_time, 0.0) / tau)
    h = tau * (1 - e1) + tau * e1 * (1 - rest)
    g = (t1 - tau * (1 - e1) + tau * (1 - e1) * (1 - rest)) / xi
    return h, g


def _solve(segs: _Segments, xi: float, kick_time: float):
    """Per-segment linear least squares for the force at a given drag, the start velocity being the
    logged one. Returns forces (S, 2), residual sum of squares, the per-segment force variance
    factor 1 / sum g^2, and the residuals."""
    S = segs.n
    tau = segs.mass[segs.seg] / xi
    h, g = _basis(segs.s, tau, xi, kick_time)
    g = np.where(segs.kicked[segs.seg], g, 0.0)
    y = segs.y - h[:, None] * segs.v0[segs.seg]
    gg = np.bincount(segs.seg, weights=g * g, minlength=S)
    gy = np.stack([np.bincount(segs.seg, weights=g * y[:, c], minlength=S) for c in (0, 1)], axis=1)
    solvable = segs.kicked & (gg > 0)
    F = np.where(solvable[:, None], gy / np.where(solvable, gg, 1.0)[:, None], 0.0)
    res = y - g[:, None] * F[segs.seg]
    f_var = np.where(solvable, 1.0 / np.where(solvable, gg, 1.0), np.nan)
    return F, float(np.sum(res * res)), f_var, res


def _subset(segs: _Segments, keep: np.ndarray) -> _Segments:
    rows = keep[segs.seg]
    renumber = np.cumsum(keep) - 1
    return _Segments(
        renumber[segs.seg[rows]], segs.s[rows], segs.y[rows], segs.v0[keep], segs.mass[keep], segs.kicked[keep]
    )


def _profile(segs: _Segments, kick_time: float, xi0: float):
    """Minimise the profiled RSS over the drag; returns xi, its SE and the solution at xi."""
    lo, hi = xi0 / 3, xi0 * 3
    r = minimize_scalar(
        lambda x: _solve(segs, x, kick_time)[1], bounds=(lo, hi), method="bounded", options={"xatol": 1e-10 * xi0}
    )
    xi = float(r.x)
    F, rss, f_var, res = _solve(segs, xi, kick_time)
    # drop segments that fit far worse than the rest (a contact the segmentation let through), once
    seg_rms = np.sqrt(
        np.bincount(segs.seg, weights=np.sum(res * res, axis=1), minlength=segs.n)
        / np.bincount(segs.seg, minlength=segs.n)
    )
    bad = seg_rms > max(OUTLIER_RMS, 5 * float(np.median(seg_rms)))
    if bad.any() and not bad.all():
        return _profile(_subset(segs, ~bad), kick_time, xi)
    n_obs = res.size
    n_par = 1 + 2 * int(segs.kicked.sum())  # the drag and the forces
    dof = max(n_obs - n_par, 1)
    sigma2 = rss / dof
    step = 1e-4 * xi
    F_plus, rss_plus, _, res_plus = _solve(segs, xi + step, kick_time)
    F_minus, rss_minus, _, res_minus = _solve(segs, xi - step, kick_time)
    curv = (rss_plus - 2 * rss + rss_minus) / step**2
    xi_var = 2 * sigma2 / curv if curv > 0 else math.nan  # independent residuals
    if segs.n >= CLUSTERS and curv > 0:
        # the sandwich variance clustered by segment, robust to what a segment's steps share (its
        # command's force noise, a light contact): the per-segment slopes of the RSS (centred: they
        # add up to zero at the optimum but for its tolerance), squared and summed, over the
        # curvature squared; never below the independent-residuals variance
        def seg_rss(r):
            return np.bincount(segs.seg, weights=np.sum(r * r, axis=1), minlength=segs.n)

        slope = (seg_rss(res_plus) - seg_rss(res_minus)) / (2 * step)
        slope -= slope.mean()
        xi_var = max(xi_var, float(np.sum(slope * slope)) * segs.n / (segs.n - 1) / curv**2)
    xi_se = math.sqrt(xi_var)
    dF = (F_plus - F_minus) / (2 * step)
    return xi, xi_se, F, f_var, sigma2, dF, res, segs


def _full_power(F, f_var, sigma2, dF, xi_se, usable, noise: float):
    """Mean force magnitude of the full-power segments, its standard error and the degrees of
    freedom of its quantile, and their number. Full power is taken to be the densest 2 % window of
    force magnitudes (ties: the stronger): drives and kicks at full power share one magnitude, while
    partial ones spread out and contacts give outliers. `noise` is the relative standard deviation
    of one command's force (the effector's noise)."""
    mag = np.linalg.norm(F, axis=1)
    idx = np.flatnonzero(usable)
    m = mag[idx]
    counts = np.array([np.sum(np.abs(m - c) <= FULL_POWER_WINDOW * c) for c in m])
    best = np.flatnonzero(counts == counts.max())
    centre = m[best[np.argmax(m[best])]]
    top = idx[np.abs(m - centre) <= FULL_POWER_WINDOW * centre]
    u = F[top] / mag[top, None]
    d_mag = np.sum(u * dF[top], axis=1)  # d|F| / dxi
    n = len(top)
    # each segment's own error (its fit and its command's noise), and the drag's, which all share
    own, dof = math.sqrt(np.sum(sigma2 * f_var[top] + (noise * mag[top]) ** 2)) / n, math.inf
    if n > 1 and float(mag[top].std(ddof=1)) / math.sqrt(n) > own:
        own, dof = float(mag[top].std(ddof=1)) / math.sqrt(n), n - 1
    return float(mag[top].mean()), math.hypot(own, float(np.mean(d_mag)) * xi_se), dof, n


def _interval(value: float, se: float, dof: float, systematic: float) -> list[float]:
    """The 95 % interval: value +- (quantile * se + systematic)."""
    q = 1.959963984540054 if math.isinf(dof) else float(student_t.ppf(0.975, dof))
    half = q * se + systematic
    return [value - half, value + half]


# the metadata a fit reads: (the values the world itself accepts, whether a log must have it)
METADATA = {
    "agent_mass": (range_of(Bodies, "agent_mass"), True),
    "ball_mass": (range_of(GameInfo, "ball_mass"), True),
    "dt": (range_of(GameInfo, "step"), True),
    "substeps": ((1, 1000, "", True), False),
    "agent_radius": (range_of(Bodies, "agent_radius"), False),
    "ball_radius": (range_of(Bodies, "ball_radius"), False),
    "kick_margin": (range_of(Bodies, "kick_margin"), False),
    "noise_drive": (range_of(Noise, "drive"), False),
    "noise_kick_power": (range_of(Noise, "kick_power"), False),
}


# what a log that does not say is taken for the kick's reach: the world's defaults
KICK_REACH_DEFAULTS = {
    "agent_radius": Bodies().agent_radius,
    "ball_radius": Bodies().ball_radius,
    "kick_margin": KICK_MARGIN,
}


def _checked_log(path) -> tuple:
    """The log at `path` with its constants, checked as a fit needs it: its columns' types, the
    metadata's values (within the ranges the world accepts) and its rows (finite; every body's time
    increasing by the metadata's dt). ValueError naming the file and the field otherwise."""
    table, consts = read_log(path)
    if table.num_rows < MIN_ROWS:
        raise ValueError(f"{path} has {table.num_rows} rows; a fit needs at least {MIN_ROWS}")
    t_type = table.schema.field("object").type
    if not (
        pa.types.is_string(t_type)
        or pa.types.is_large_string(t_type)
        or (pa.types.is_dictionary(t_type) and pa.types.is_string(t_type.value_type))
    ):
        raise ValueError(f"{path}: column 'object' must hold body names (strings), got {t_type}")
    for c in COLUMNS:
        if c != "object" and not pa.types.is_floating(table.schema.field(c).type):
            raise ValueError(f"{path}: column {c!r} must hold numbers (float64), got {table.schema.field(c).type}")
    for key, ((lo, hi, unit, integer), required) in METADATA.items():
        if key not in consts and required:
            raise ValueError(f"{path}: the metadata lacks {key!r}")
        if consts.get(key) is None and not required:
            continue
        consts[key] = in_range(f"{path}: metadata {key}", consts[key], lo, hi, unit, integer=integer)
    for c in COLUMNS:
        if c == "object":
            continue
        values = table.column(c).to_numpy(zero_copy_only=False)
        bad = ~np.isfinite(values)
        if bad.any():
            raise ValueError(
                f"{path}: column {c!r} has a value that is not finite ({values[bad][0]}) in row "
                f"{int(np.flatnonzero(bad)[0])}"
            )
    dt = consts["dt"]
    for name in sorted(set(table.column("object").to_pylist())):
        t = body_track(table, name)["t"]
        step = np.diff(t)
        if len(step) and not math.isclose(float(np.median(step)), dt, rel_tol=1e-6):
            raise ValueError(
                f"{path}: the metadata's dt {dt:g} s disagrees with the time column's step {float(np.median(step)):g} s"
            )
        off = np.flatnonzero(np.abs(step - dt) > 1e-6 * dt + 1e-12)
        if len(off):
            k = int(off[0])
            raise ValueError(
                f"{path}: the times of {name} must increase by the metadata's dt {dt:g} s, but go from "
                f"{t[k]:g} to {t[k + 1]:g} s"
            )
    return table, consts


def fit_logs(paths) -> dict:
    """Fit the four coefficients from one or more trajectory logs. Raises ValueError for a log that
    is not a trajectory log, has too few rows, or when no log has a usable segment."""
    paths = list(paths)
    if not paths:
        raise ValueError("give at least one trajectory log")
    agent_pieces, agent_mass = [], []
    kick_pieces, kick_mass, free_pieces, free_mass = [], [], [], []
    guesses_a, guesses_b = [], []
    steps, substeps, drive_noise, kick_noise = set(), set(), set(), set()
    made, notes = [], []
    for path in paths:
        table, consts = _checked_log(path)
        made.append(consts["versions"])
        changed = differences(consts["versions"])
        if changed:
            notes.append(f"{path} was made with " + ", ".join(changed))
        dt = consts["dt"]
        steps.add(dt)
        substeps.add(consts.get("substeps"))
        drive_noise.add(consts.get("noise_drive") or 0.0)
        kick_noise.add((consts.get("noise_kick_power") or 0.0) / 100.0)  # power units: percent of F_kmax
        names = sorted(set(table.column("object").to_pylist()))
        tracks = {name: body_track(table, name) for name in names}
        rows = len(tracks["ball"]["t"]) if "ball" in tracks else 0
        # the players beside the ball, row for row (a log without the ball's rows fits its players only)
        players = (
            np.array(
                [
                    np.stack([tr["x"], tr["y"], tr["z"]], axis=1)
                    for name, tr in tracks.items()
                    if name != "ball" and len(tr["t"]) == rows
                ]
            ).reshape(-1, rows, 3)
            if rows
            else None
        )
        reach = sum(KICK_REACH_DEFAULTS[k] if consts.get(k) is None else consts[k] for k in KICK_REACH_DEFAULTS)
        for name, track in tracks.items():
            if len(track["t"]) < MIN_ROWS:
                continue
            if name == "ball":
                m = consts["ball_mass"]
                a, v_mid, _ = _velocity_and_acceleration(track, dt)
                speed2 = np.sum(v_mid * v_mid, axis=1)
                ok = speed2 > 0.09
                if ok.any():
                    guesses_b.append(m * float(np.median(-np.sum(a[ok] * v_mid[ok], axis=1) / speed2[ok])))
                xi0 = guesses_b[-1] if guesses_b else Coefficients().xi_B
                kicks, frees = _ball_segments(track, m, xi0, players, reach, dt)
                kick_pieces += kicks
                kick_mass += [m] * len(kicks)
                free_pieces += frees
                free_mass += [m] * len(frees)
            else:
                m = consts["agent_mass"]
                a, v_mid, _ = _velocity_and_acceleration(track, dt)
                g = _drag_guess_agent(a, v_mid, m)
                xi0 = g if math.isfinite(g) and g > 0 else Coefficients().xi_A
                guesses_a.append(xi0)
                pieces = _agent_segments(track, m, xi0, dt)
                agent_pieces += pieces
                agent_mass += [m] * len(pieces)
    if len(steps) > 1:
        raise ValueError(f"the logs have different steps dt {sorted(steps)}: fit them separately")
    dt = steps.pop()
    if not agent_pieces and not kick_pieces and not free_pieces:
        raise ValueError(
            f"no usable segment in {', '.join(map(str, paths))}: no agent under a constant drive "
            "and no free ball after a kick"
        )
    # the integration step of the world that wrote the logs, for the model-mismatch term
    h = dt / substeps.pop() if len(substeps) == 1 and None not in substeps else 0.0
    if h == 0.0:
        notes.append("the logs do not say how they were integrated: no model-mismatch term in the intervals")
    result: dict = {}
    for name in ("F_dmax", "xi_A", "F_kmax", "xi_B"):
        result.update({name: None, name + "_se": None, name + "_systematic": None, name + "_ci": None})

    def report(name, value, se, dof, tau):
        sys_half = abs(value) * h / (2 * tau)
        result.update(
            {
                name: value,
                name + "_se": se,
                name + "_systematic": sys_half,
                name + "_ci": _interval(value, se, dof, sys_half),
            }
        )

    segments = {"agent": len(agent_pieces), "ball_kick": len(kick_pieces), "ball_free": len(free_pieces)}
    residuals = {}
    if agent_pieces:
        segs = _concat(agent_pieces, agent_mass, [True] * len(agent_pieces))
        xi0 = float(np.median([g for g in guesses_a if math.isfinite(g)])) if guesses_a else Coefficients().xi_A
        xi, xi_se, F, f_var, s2, dF, res, segs = _profile(segs, math.inf, xi0)
        F_max, F_se, dof, n_top = _full_power(F, f_var, s2, dF, xi_se, np.ones(segs.n, bool), max(drive_noise))
        tau = float(np.mean(segs.mass)) / xi
        report("F_dmax", F_max, F_se, dof, tau)
        report("xi_A", xi, xi_se, math.inf, tau)
        segments["agent_used"] = segs.n
        residuals["agent"] = _residual_summary(res)
        segments["agent_full_drive"] = n_top
    else:
        notes.append("no agent segment: F_dmax and xi_A not fitted")
    if kick_pieces or free_pieces:
        segs = _concat(
            kick_pieces + free_pieces, kick_mass + free_mass, [True] * len(kick_pieces) + [False] * len(free_pieces)
        )
        xi0 = float(np.median(guesses_b)) if guesses_b else Coefficients().xi_B
        xi, xi_se, F, f_var, s2, dF, res, segs = _profile(segs, KICK_STEPS * dt, xi0)
        tau = float(np.min(segs.mass)) / xi
        report("xi_B", xi, xi_se, math.inf, tau)
        segments["ball_used"] = segs.n
        residuals["ball"] = _residual_summary(res)
        if segs.kicked.any():  # the fit may have dropped every kick segment as an outlier
            F_max, F_se, dof, n_top = _full_power(F, f_var, s2, dF, xi_se, segs.kicked, max(kick_noise))
            report("F_kmax", F_max, F_se, dof, tau)
            segments["ball_full_kick"] = n_top
        else:
            notes.append("no usable ground kick: F_kmax not fitted")
    else:
        notes.append("no free ball segment: F_kmax and xi_B not fitted")
    paper = Coefficients()
    result["paper"] = {"F_dmax": paper.F_dmax, "xi_A": paper.xi_A, "F_kmax": paper.F_kmax, "xi_B": paper.xi_B}
    result["dt"] = dt
    result["logs"] = [str(p) for p in paths]
    result["log_versions"] = made
    result["segments"] = segments
    result["residuals"] = residuals
    result["notes"] = notes + [
        "F_dmax and F_kmax are the mean forces of the most common drive and ground-kick strength (densest 2 % "
        "window): full power if the log's agents mostly used it",
        "*_ci: 95 % interval = estimate +- (quantile x statistical standard error *_se, with the effectors' noise "
        "from the log's metadata, + systematic half-width *_systematic, the Euler integration's h / 2 tau)",
    ]
    return result


def _residual_summary(res: np.ndarray) -> dict:
    r = np.linalg.norm(res, axis=1)
    return {"rms": float(np.sqrt(np.mean(r**2))), "max": float(r.max()), "rows": int(len(r))}
