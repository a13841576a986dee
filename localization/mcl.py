"""Monte Carlo localization (paper Algorithm 2) and Augmented MCL (Algorithm 3) from landmark vision,
for a batch of agents at once (Probabilistic Robotics, Tables 8.2 and 8.3).

Particles are arrays (A, N, 6): agents x particles x state, the state being x, y (m) and vx, vy (m/s)
in the agent's team frame, and the camera's pan and tilt (rad): the paper's pose [x, y, pan, tilt]
plus the velocity its motion model needs. The filter stores them state-major, `state` (6, A, N), of
which `particles` is a view, and the models take that layout; in float32 (micrometres at field
scale and 1e-7 rad, far below the noise). Log-weights are (A, N). Numpy only: the agent's motion
model (eqs. 7-11) is handed in by the caller, as an object with `agent_position(t, p0, v0, force)`,
`agent_velocity(t, v0, force)` and `cycle` (soccer.agent.motion.MotionModel is one).

SampleLandmarkModel, the source of AMCL's injected particles (section 4.4), is one of: "random" (the
position one randomly chosen seen landmark implies), "closest" (the closest seen landmark's),
"average" (the mean of all the seen landmarks'), "kfsf" (all seen landmarks fused by the Kalman
measurement update, eq. 45). Injected particles are drawn from the strategy's Gaussian ("random"
chooses its landmark once per agent and update).

Edges: an agent that sees no landmark is only predicted (its cloud spreads); non-finite or all-zero
weights are recovered from by injecting every particle from the landmarks; a teleport flagged in the
percept re-initialises the cloud around the landmark estimate (or over the whole field if no
landmark is in sight), at rest.

Deliberate difference from Algorithm 3, by default: w_avg averages the vision likelihood per seen
landmark (its geometric mean, AgentState's term left out), so that a change in how many landmarks are
in view, or an AgentState percept, is not taken for a kidnap (`w_avg="raw"` is Algorithm 3 as written;
docs/localization.md compares the two on E2).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
from dataclasses import dataclass

import numpy as np

from .kalman import fuse_pairs
from .landmarks import landmark_fixes, sighting
from .resampling import RESAMPLERS, effective_sample_size

X, Y, VX, VY, PAN, TILT = range(6)
TWO_PI = 2 * math.pi
STATE = 6
STRATEGIES = ("random", "closest", "average", "kfsf")
BACKENDS = ("auto", "numba", "numpy")
_LOG_2PI = math.log(2 * math.pi)
_EYE = np.eye(2)


@dataclass(frozen=True)
class FilterParams:
    """Settings of the filter (plain numbers, the server's values by default; angles in radians)."""

    particles: int = 100
    resampler: str = "systematic"  # "systematic" (Table 4.4), "stratified", "multinomial", "residual"
    ess_threshold: float | None = None  # None: resample every update; else only when ESS < threshold N
    strategy: str | None = "kfsf"  # None: plain MCL (Algorithm 2); else AMCL with this SampleLandmarkModel
    alpha_slow: float = 0.1
    alpha_fast: float = 0.99
    w_avg: str = "per_landmark"  # "raw": Algorithm 3 as written; "per_landmark": see the module's docstring
    vision_sigma: tuple[float, float, float] = (0.000965, math.radians(0.1225), math.radians(0.1480))
    drive_noise: float = 0.005  # relative, per component, of the commanded drive force
    pantilt_noise: float = math.radians(0.25)  # added to every pantilt command
    pantilt_step: tuple[float, float] = (math.radians(90.0), math.radians(10.0))  # per-command clamp
    pantilt_limit: tuple[float, float] = (math.pi, math.radians(10.0))  # |pan|, |tilt| at most
    rounding: float = math.radians(0.5)  # AgentState's pan/tilt are within this of the truth (0: exact)
    impulse_noise: float = 0.04  # m/s of unmodelled change of velocity (contacts) at the start of each cycle
    height: float = 0.22  # of the agent's centre (its camera) above the landmarks' plane, m
    # "numba": `update` by the compiled kernel (localization.kernel); "numpy": by this module, the
    # reference; "auto": the kernel where numba is installed and the resampler is systematic (its only one)
    backend: str = "auto"

    def __post_init__(self) -> None:
        if isinstance(self.particles, bool) or not isinstance(self.particles, (int, np.integer)) or self.particles < 1:
            raise ValueError(f"particles must be a positive integer, got {self.particles!r}")
        if self.resampler not in RESAMPLERS:
            raise ValueError(f"unknown resampler {self.resampler!r}; the resamplers are {', '.join(RESAMPLERS)}")
        if self.strategy is not None and self.strategy not in STRATEGIES:
            raise ValueError(
                f"unknown strategy {self.strategy!r}; the strategies are {', '.join(STRATEGIES)} "
                "(or None for plain MCL)"
            )
        if self.ess_threshold is not None and not 0 < self.ess_threshold <= 1:
            raise ValueError(f"ess_threshold must be in (0, 1] or None, got {self.ess_threshold}")
        if self.backend not in BACKENDS:
            raise ValueError(f"unknown backend {self.backend!r}; the backends are {', '.join(BACKENDS)}")
        if self.backend == "numba" and self.resampler != "systematic":
            raise ValueError(f"the numba backend resamples systematically only, not {self.resampler!r}")
        if self.w_avg not in ("raw", "per_landmark"):
            raise ValueError(f"w_avg must be 'raw' or 'per_landmark', got {self.w_avg!r}")
        for name in ("alpha_slow", "alpha_fast"):
            if not 0 < getattr(self, name) <= 1:
                raise ValueError(f"{name} must be in (0, 1], got {getattr(self, name)}")
        numbers = (
            *self.vision_sigma,
            *self.pantilt_step,
            *self.pantilt_limit,
            self.drive_noise,
            self.pantilt_noise,
            self.rounding,
            self.impulse_noise,
            self.height,
        )
        if not all(math.isfinite(v) and v >= 0 for v in numbers):
            raise ValueError(f"noise levels, limits and the height must be finite and non-negative, got {numbers}")


@dataclass(frozen=True)
class Estimate:
    """The filter's estimate for every agent: the weighted mean state (A, 6) (pan: circular mean),
    the covariance of x, y (A, 2, 2), the circular standard deviation of pan and that of tilt (A,)."""

    mean: np.ndarray
    cov: np.ndarray
    pan_std: np.ndarray
    tilt_std: np.ndarray


# ---------------------------------------------------------------------- the models
# The models take the particles state-major, (6, A, N): every array operation then runs along the
# particles (with the state last, numpy's inner loops run over 2 or 6 components, several times slower).
def gaussian(rng, shape) -> np.ndarray:
    """Standard normal draws (float32) by the Box-Muller transform of float32 uniforms: over twice as fast
    as numpy's own normals here, exact to float32 (the tails are cut at 5.8 sigma, a chance of 1e-8)."""
    size = math.prod(shape)
    half = (size + 1) // 2
    u = rng.random((2, half), dtype=np.float32)
    r, angle = u  # in place: r = sqrt(-2 log(1 - u0)), angle = 2 pi u1
    np.sqrt(np.multiply(np.log1p(np.negative(r, out=r), out=r), np.float32(-2.0), out=r), out=r)  # 1 - u is in (0, 1]
    angle *= np.float32(TWO_PI)
    out = np.empty(2 * half, np.float32)
    np.multiply(np.cos(angle, out=out[:half]), r, out=out[:half])
    np.multiply(np.sin(angle, out=out[half:]), r, out=out[half:])
    return out[:size].reshape(shape)


def sample_motion_model(state, force, pantilt, pantilt_mask, motion, params: FilterParams, rng):
    """The state (6, A, N) one cycle later: positions and velocities by the agent's motion model (eqs.
    10-11) under the commanded drive force (A, 2) N with its multiplicative noise drawn per particle,
    from a velocity given an unmodelled impulse; pan and tilt by the commanded (A, 2) rad, clamped as
    the effector clamps them, plus its noise, for the agents of `pantilt_mask` (A,).

    Eqs. (10)-(11) are linear in the start position, the start velocity and the force: the model is
    evaluated once for the four coefficients of a cycle, which then move every particle (float32)."""
    _, a, n = state.shape
    on = np.flatnonzero(pantilt_mask)
    z = gaussian(rng, (6 if len(on) else 4, a, n))  # drive, impulse (and pantilt) noise
    f32 = np.float32
    by_v, by_f, keep_v, add_f = (f32(c) for c in _coefficients(motion))
    # in place in the draws: f = F (1 + drive_noise z), vel = v + impulse_noise z'
    f = z[0:2]
    f *= f32(params.drive_noise)
    f += f32(1.0)
    f *= np.asarray(force, f32).T[:, :, None]
    vel = z[2:4]
    vel *= f32(params.impulse_noise)
    vel += state[VX : VY + 1]
    new = np.empty_like(state)
    pos = np.multiply(vel, by_v, out=new[X : Y + 1])
    pos += state[X : Y + 1]
    pos += by_f * f  # x + by_v vel + by_f f
    v = np.multiply(vel, keep_v, out=new[VX : VY + 1])
    v += np.multiply(f, add_f, out=f)  # keep_v vel + add_f f
    new[PAN : TILT + 1] = state[PAN : TILT + 1]  # agents that sent no pantilt keep their angles
    if len(on):
        limit = np.array(params.pantilt_step, f32)[:, None]
        step = np.clip(np.asarray(pantilt, f32)[on].T, -limit, limit)[:, :, None]
        lim = np.array(params.pantilt_limit, f32)[:, None, None]
        moved = state[PAN : TILT + 1, on] + step + f32(params.pantilt_noise) * z[4:6, on]
        new[PAN : TILT + 1, on] = np.minimum(np.maximum(moved, -lim), lim)
    return new


_BATCH = 1 << 15  # particles: a larger update runs over slices of agents (see ParticleFilter.update)


def measurement_model(polar, seen, state, landmarks, params: FilterParams):
    """Log-likelihood (A, N) of the vision of the seen landmarks (polar (A, K, 3), seen (A, K)) at every
    particle of the state (6, A, N): the sum over seen landmarks of the Table 1 Gaussian log-densities of
    the distance (sigma 0.000965 d), theta and phi (theta's error wrapped to [-pi, pi]); and the number
    seen (A,)."""
    count = seen.sum(axis=-1)
    a = state.shape[1]
    m = max(int(count.max()), 1)
    s_d, s_t, s_p = params.vision_sigma
    # the seen landmarks of every agent first (stable), then only as many columns as the most seen
    order = np.argsort(~seen, axis=1, kind="stable")[:, :m]
    rows = np.arange(a)[:, None]
    mask = seen[rows, order]  # (A, M)
    # float32, as the state: the sums are float64. Arrays (A, M, N): landmarks x particles.
    f32 = np.float32
    lm = landmarks[rows, order].astype(f32)[..., None]  # (A, M, 3, 1)
    obs = np.where(mask[..., None], polar[rows, order], 0.0).astype(f32)[..., None]  # (A, M, 3, 1)
    q = state[[X, Y, PAN, TILT]][:, :, None, :]  # (4, A, 1, N)
    # the landmarks as the particles would see them (the geometry of localization.geometry), in few
    # arrays, overwritten in place (the same operations as the formulas in the comments)
    dx = lm[:, :, 0] - q[0]
    dy = lm[:, :, 1] - q[1]
    dz = lm[:, :, 2] - f32(params.height)
    r_t = np.arctan2(dy, dx)
    d = np.add(np.multiply(dx, dx, out=dx), np.multiply(dy, dy, out=dy), out=dx)  # h2
    np.sqrt(np.add(d, dz * dz, out=d), out=d)  # d = sqrt(h2 + dz^2)
    r_d = np.divide(obs[:, :, 0], d, out=dy)
    r_d -= f32(1.0)
    r_d *= f32(1.0 / s_d)  # (observed - d) / (s_d d)
    np.subtract(obs[:, :, 1] + q[2], r_t, out=r_t)  # e_t = observed theta + pan - bearing
    turns = r_t * f32(1.0 / TWO_PI)
    r_t -= np.multiply(f32(TWO_PI), np.rint(turns, out=turns), out=turns)
    r_t *= f32(1.0 / s_t)  # e_t wrapped to [-pi, pi], over s_t
    r_p = np.arcsin(dz / d)
    np.subtract(obs[:, :, 2] + q[3], r_p, out=r_p)
    r_p *= f32(1.0 / s_p)  # (observed phi + tilt - the elevation atan2(dz, h)) / s_p
    log_p = np.multiply(r_d, r_d, out=r_d)
    log_p += np.multiply(r_t, r_t, out=r_t)
    log_p += np.multiply(r_p, r_p, out=r_p)
    log_p *= f32(-0.5)
    log_p -= np.log(d, out=d)  # -0.5 (r_d^2 + r_t^2 + r_p^2) - log d
    constant = -(math.log(s_d * s_t * s_p) + 1.5 * _LOG_2PI) * count
    # the sum over seen landmarks as a product: (A, 1, M) @ (A, M, N)
    return np.matmul(mask.astype(f32)[:, None, :], log_p)[:, 0].astype(np.float64) + constant[:, None], count


def agent_state_model(pan_tilt, state, params: FilterParams):
    """Log-likelihood (A, N) of AgentState's pan and tilt (A, 2), rounded to integer degrees (NaN where
    not reported), at the particles of the state (6, A, N): each uniform within `rounding` of the
    particle's angle. Particles outside get a steep, finite penalty (a Gaussian edge of 0.05 degrees),
    so that no agent is left without weight."""
    reported = np.isfinite(pan_tilt)
    if params.rounding == 0 or not reported.any():
        return np.zeros(state.shape[1:])
    rep = np.asarray(pan_tilt, float).T[:, :, None]  # (2, A, 1)
    e = state[PAN : TILT + 1] - rep
    err = np.abs(e - TWO_PI * np.rint(e / TWO_PI))
    out = np.maximum(err - params.rounding, 0.0) / math.radians(0.05)
    return np.where(reported.T[:, :, None], -0.5 * out * out, 0.0).sum(axis=0)


def sample_landmark_model(strategy, polar, seen, landmarks, pan, tilt, angle_sigma, draws, params, rng):
    """Positions (2, D), state-major like the models', drawn for the agents `draws` (D,) (one index
    per draw) from the landmarks each agent sees, with the given strategy, the camera at pan, tilt (A,)
    known to angle_sigma (A, 2); NaN for agents that see none. Also returns the strategy's mean (A, 2)
    and covariance (A, 2, 2)."""
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}; the strategies are {', '.join(STRATEGIES)}")
    a = len(seen)
    rows = np.arange(a)
    if strategy == "kfsf":  # the fixes of the seen landmarks only, as pairs, fused
        pr, pk = np.nonzero(seen)
        rel, cov = sighting(
            polar[pr, pk], pan[pr], tilt[pr], params.vision_sigma, (angle_sigma[pr, 0], angle_sigma[pr, 1])
        )
        mean, P = fuse_pairs(landmarks[pr, pk, :2] - rel[:, :2], cov, pr, a)
    else:
        pos, cov = landmark_fixes(polar, seen, landmarks, pan, tilt, params.vision_sigma, tuple(angle_sigma.T))
        if strategy == "average":
            count = seen.sum(axis=1)
            mean = np.nansum(np.where(seen[..., None], pos, 0.0), axis=1) / np.maximum(count, 1)[:, None]
            P = np.nansum(np.where(seen[..., None, None], cov, 0.0), axis=1) / np.maximum(count, 1)[:, None, None] ** 2
        else:
            if strategy == "closest":
                j = np.argmin(np.where(seen, polar[..., 0], np.inf), axis=1)
            else:  # "random": one randomly chosen seen landmark per agent and update
                u = rng.random(a)
                j = np.argmax(np.cumsum(seen, axis=1) > (u * seen.sum(axis=1))[:, None], axis=1)
            mean, P = pos[rows, j], cov[rows, j]
    l11, l21, l22 = (c[draws] for c in _cholesky2(np.where(seen.any(axis=1)[:, None, None], P, _EYE)))
    z = gaussian(rng, (2, len(draws)))
    m = mean[draws]  # NaN for the agents that see none
    xy = np.empty((2, len(draws)))
    xy[0], xy[1] = m[:, 0] + l11 * z[0], m[:, 1] + l21 * z[0] + l22 * z[1]
    return xy, mean, P


# ---------------------------------------------------------------------- the filter
class ParticleFilter:
    """MCL / AMCL for A agents. `landmarks` (A, K, 3) are the landmarks' positions in each agent's team
    frame; `motion` the agent's motion model; `rng` the filter's random stream, or a sequence of A streams,
    one per agent.

    With one stream per agent, an agent's cloud depends on its own stream and inputs only, not on the
    other agents of the batch, with the compiled backend (the default): a filter of one agent and the
    same agent in a filter of 22 give the same cloud, bit for bit. (Its set-up, re-initialisation and the
    compiled update draw from the agent's stream; the numpy reference draws a batch's numbers from the
    first agent's stream.)"""

    def __init__(self, landmarks, params: FilterParams, motion, rng) -> None:
        self.landmarks = np.ascontiguousarray(landmarks, float)
        if self.landmarks.ndim != 3 or self.landmarks.shape[-1] != 3:
            raise ValueError(f"landmarks must have shape (A, K, 3), got {self.landmarks.shape}")
        a = self.landmarks.shape[0]
        streams = [rng] * a if isinstance(rng, np.random.Generator) else list(rng)
        if len(streams) != a or not all(isinstance(g, np.random.Generator) for g in streams):
            raise ValueError(f"rng must be a numpy Generator or a sequence of {a} of them (one per agent), got {rng!r}")
        self.params, self.motion, self.streams, self.rng = params, motion, streams, streams[0]
        # the compiled update's random numbers: counter-based under a key per agent and update
        self._keys = np.array([g.integers(1 << 63) for g in streams], dtype=np.uint64)
        self._updates = 0
        self.state = np.zeros((STATE, a, params.particles), np.float32)  # state-major: see the models
        self.log_w = np.zeros((a, params.particles))
        self._averages = np.full((2, a), np.nan)  # Algorithm 3's long- and short-term likelihood averages
        self.log_w_slow, self.log_w_fast = self._averages  # (views, updated in place)
        lo = self.landmarks[..., :2].min(axis=1)
        hi = self.landmarks[..., :2].max(axis=1)
        self._box = (lo, hi)  # where an agent may be when nothing else is known: the landmarks' rectangle
        self.injected = np.zeros(a, dtype=np.int64)  # particles injected by the last update, per agent
        self._estimate: Estimate | None = None  # of the current particles and weights
        self._weights: np.ndarray | None = None  # the normalised weights of log_w, once computed
        self.backend = resolve_backend(params)
        if self.backend == "numba":
            self._kernel = _compiled()
            self._numbers = np.array(
                [
                    *params.vision_sigma,
                    params.drive_noise,
                    params.impulse_noise,
                    params.pantilt_noise,
                    *params.pantilt_step,
                    *params.pantilt_limit,
                    params.rounding,
                    params.height,
                    params.alpha_slow,
                    params.alpha_fast,
                ]
            )
            self._coefficients = np.array(_coefficients(motion), np.float32)

    @property
    def particles(self) -> np.ndarray:
        """The particles (A, N, 6): agents x particles x state (a view of `state`)."""
        return np.moveaxis(self.state, 0, -1)

    @property
    def n_agents(self) -> int:
        return self.landmarks.shape[0]

    # ------------------------------------------------------------------ set-up
    def initialise(self, agents, position, spread, velocity=None, pan_tilt=None) -> None:
        """Put the clouds of `agents` (mask or indices) around positions (M, 2), Gaussian with
        standard deviation `spread` (m), at the given velocities (M, 2) and camera angles (M, 2)."""
        idx = np.arange(self.n_agents)[agents]
        m, n = len(idx), self.params.particles
        p = np.zeros((STATE, m, n), np.float32)
        z = np.stack([self.streams[j].standard_normal((2, n)) for j in idx], axis=1) if m else np.zeros((2, 0, n))
        p[X : Y + 1] = np.asarray(position, float).T[:, :, None] + spread * z
        if velocity is not None:
            p[VX : VY + 1] = np.asarray(velocity, float).T[:, :, None]
        if pan_tilt is not None:
            p[PAN : TILT + 1] = np.asarray(pan_tilt, float).T[:, :, None]
        self.state[:, idx] = p
        self.log_w[idx] = 0.0
        self.log_w_slow[idx] = self.log_w_fast[idx] = np.nan
        self._estimate = self._weights = None

    def initialise_uniform(self, agents, pan_tilt=None) -> None:
        """Spread the clouds of `agents` uniformly over the landmarks' rectangle (global localization)."""
        idx = np.arange(self.n_agents)[agents]
        lo, hi = self._box[0][idx], self._box[1][idx]
        n = self.params.particles
        u = np.stack([self.streams[j].random((2, n)) for j in idx], axis=1) if len(idx) else np.zeros((2, 0, n))
        xy = lo.T[:, :, None] + (hi - lo).T[:, :, None] * u
        self.initialise(idx, np.zeros((len(idx), 2)), 0.0, pan_tilt=pan_tilt)
        self.state[X : Y + 1, idx] = xy
        self._estimate = None

    # ------------------------------------------------------------------ one cycle
    def predict(self, force, pantilt=None, pantilt_mask=None) -> None:
        """Algorithm 3, line 5: move every particle by the commands of the cycle (force (A, 2) N,
        pantilt (A, 2) rad for the agents of pantilt_mask (A,))."""
        force, pantilt, mask = self._commands(force, pantilt, pantilt_mask)
        self.state = sample_motion_model(self.state, force, pantilt, mask, self.motion, self.params, self.rng)
        self._estimate = None

    def correct(self, polar, seen, pan_tilt=None, teleported=None) -> None:
        """Algorithm 3, lines 6-24 (Algorithm 2 for plain MCL): weight the particles by the vision of
        the landmarks (polar (A, K, 3), seen (A, K)) and AgentState's angles (pan_tilt (A, 2), NaN when
        not reported), update w_slow and w_fast, and resample with injection. Teleported agents (A,)
        are re-initialised around their landmark estimate."""
        a = self.n_agents
        polar, seen, pan_tilt, teleported = self._percept(polar, seen, pan_tilt, teleported)
        p = self.params

        # lines 6-9: the importance weights (in log space), and w_avg
        vision, count = measurement_model(polar, seen, self.state, self.landmarks, p)
        log_lik = vision + agent_state_model(pan_tilt, self.state, p)
        looks = count > 0
        log_w = self.log_w + log_lik
        degenerate = looks & ~np.isfinite(log_w).any(axis=1)
        log_w = np.where(np.isfinite(log_w), log_w, -np.inf)
        per_landmark = vision / np.maximum(count, 1)[:, None] if p.w_avg == "per_landmark" else log_lik
        log_w_avg = logsumexp(np.where(np.isfinite(per_landmark), per_landmark, -np.inf), axis=1) - math.log(
            p.particles
        )
        # lines 11-12: the short- and long-term averages (started at the first measurement)
        fresh = looks & ~np.isfinite(self.log_w_slow) & np.isfinite(log_w_avg)
        self.log_w_slow[fresh] = self.log_w_fast[fresh] = log_w_avg[fresh]
        upd = looks & ~fresh & np.isfinite(log_w_avg)
        self.log_w_slow[upd] = _average(self.log_w_slow[upd], log_w_avg[upd], p.alpha_slow)
        self.log_w_fast[upd] = _average(self.log_w_fast[upd], log_w_avg[upd], p.alpha_fast)
        # lines 13-15: normalise
        normalised, weights = normalise(np.where(degenerate[:, None], 0.0, log_w))  # degenerate: 1 / N

        # lines 16-24: resample, injecting with probability max(0, 1 - w_fast / w_slow)
        if p.strategy is None:
            inject_p = np.zeros(a)
        else:
            inject_p = np.where(upd, np.maximum(0.0, 1.0 - np.exp(self.log_w_fast - self.log_w_slow)), 0.0)
        inject_p = np.where(degenerate, 1.0, inject_p)
        if p.ess_threshold is None:
            resample = looks
        else:
            resample = looks & ((effective_sample_size(weights) < p.ess_threshold * p.particles) | (inject_p > 0))
        drawn = np.flatnonzero(resample)
        if len(drawn):
            idx = RESAMPLERS[p.resampler](weights[drawn], self.rng)
            flat = (idx + (drawn * p.particles)[:, None]).ravel()  # into the flattened particles
            taken = np.take(self.state.reshape(STATE, -1), flat, axis=1).reshape(STATE, len(drawn), -1)
            if len(drawn) == a:
                new = taken
            else:
                new = self.state.copy()
                new[:, drawn] = taken
        else:
            new = self.state.copy()
        # which particles are injected: drawn for the agents that may inject only
        may = np.flatnonzero(resample & (inject_p > 0))
        inject = self.rng.random((len(may), p.particles)) < inject_p[may, None]
        self.injected = np.zeros(a, dtype=np.int64)
        self.injected[may] = inject.sum(axis=1)
        # the landmarks are seen through the posterior's camera angles, of the agents concerned only
        some = self.injected[may] > 0
        if some.any():
            strategy = p.strategy or "kfsf"  # plain MCL injects only to recover from degenerate weights
            rows = may[some]
            self._inject(new, rows, inject[some], strategy, polar, seen, *_camera(self.state[:, rows], weights[rows]))
        kidnapped = np.flatnonzero(teleported)
        if len(kidnapped):
            camera = _camera(self.state[:, kidnapped], weights[kidnapped])
        fresh_w = resample[:, None] | degenerate[:, None]
        self.log_w = np.where(fresh_w, 0.0, normalised)
        self.state = new
        self._estimate, self._weights = None, np.where(fresh_w, 1.0 / p.particles, weights)
        if len(kidnapped):
            self._kidnapped(kidnapped, polar, seen, *camera)

    def update(self, force, polar, seen, pantilt=None, pantilt_mask=None, pan_tilt=None, teleported=None) -> None:
        """One step of Algorithm 3 (2): predict with the cycle's commands, then correct with its percept.
        With the numba backend, by the compiled kernel; with numpy's, a batch of more than _BATCH particles
        is updated in slices of agents of at most that many, whose arrays stay in the cache (the same
        filter, another order of random draws)."""
        if self.backend == "numba":
            self._update_compiled(force, polar, seen, pantilt, pantilt_mask, pan_tilt, teleported)
            return
        a, n = self.n_agents, self.params.particles
        step = max(1, _BATCH // n)
        if a <= step:
            self.predict(force, pantilt, pantilt_mask)
            self.correct(polar, seen, pan_tilt, teleported)
            return
        inputs = [force, polar, seen, pantilt, pantilt_mask, pan_tilt, teleported]
        shapes = [(a, 2), (a, *self.landmarks.shape[1:2], 3), self.landmarks.shape[:2], (a, 2), (a,), (a, 2), (a,)]
        for name, value, shape in zip(
            ("force", "polar", "seen", "pantilt", "pantilt_mask", "pan_tilt", "teleported"), inputs, shapes
        ):
            if value is not None and np.shape(value) != shape:
                raise ValueError(f"{name} must have shape {shape}, got {np.shape(value)}")
        for lo in range(0, a, step):
            rows = slice(lo, lo + step)
            part = self._rows(rows)
            part.update(*(None if v is None else np.asarray(v)[rows] for v in inputs))
            self.state[:, rows], self.log_w[rows], self.injected[rows] = part.state, part.log_w, part.injected
            self.log_w_slow[rows], self.log_w_fast[rows] = part.log_w_slow, part.log_w_fast
        self._estimate = self._weights = None

    def _update_compiled(self, force, polar, seen, pantilt, pantilt_mask, pan_tilt, teleported) -> None:
        """`update` by localization.kernel: the same checks of the inputs, one call for every agent, and
        the teleported agents re-initialised here."""
        a, n = self.n_agents, self.params.particles
        force, pantilt, mask = self._commands(force, pantilt, pantilt_mask)
        polar, seen, pan_tilt, teleported = self._percept(polar, seen, pan_tilt, teleported)
        p = self.params
        c = np.ascontiguousarray  # one compiled signature: C-ordered float64 and bool arrays
        force, pantilt, mask, polar, seen, pan_tilt, teleported = (
            c(force),
            c(pantilt),
            c(mask),
            c(polar),
            c(seen),
            c(pan_tilt),
            c(teleported),
        )
        weights, cameras = np.empty((a, n)), np.empty((a, 4))
        e = Estimate(np.empty((a, STATE)), np.empty((a, 2, 2)), np.empty(a), np.empty(a))
        self._kernel.update(
            self.state,
            self.log_w,
            self._averages,
            force,
            pantilt,
            mask,
            polar,
            seen,
            pan_tilt,
            teleported,
            self.landmarks,
            self._coefficients,
            self._numbers,
            -1 if p.strategy is None else self._kernel.STRATEGY[p.strategy],
            p.w_avg == "per_landmark",
            0.0 if p.ess_threshold is None else float(p.ess_threshold),
            self._keys,
            np.uint64(self._updates),
            self._kernel.QUANTILE,
            weights,
            self.injected,
            cameras,
            e.mean,
            e.cov,
            e.pan_std,
            e.tilt_std,
        )
        self._updates += 1
        self._weights, self._estimate = weights, e
        kidnapped = np.flatnonzero(teleported)
        if len(kidnapped):
            self._kidnapped(kidnapped, polar, seen, cameras[kidnapped, :2], cameras[kidnapped, 2:])

    def _commands(self, force, pantilt, pantilt_mask):
        """A cycle's commands checked (force (A, 2), pantilt (A, 2), its mask (A,)), the missing ones none."""
        a = self.n_agents
        force = _checked("force", force, (a, 2))
        pantilt = np.zeros((a, 2)) if pantilt is None else _checked("pantilt", pantilt, (a, 2))
        mask = np.zeros(a, bool) if pantilt_mask is None else _checked_mask("pantilt_mask", pantilt_mask, a)
        return force, pantilt, mask

    def _percept(self, polar, seen, pan_tilt, teleported):
        """A percept's inputs checked (polar (A, K, 3), seen (A, K), pan_tilt (A, 2) NaN where not
        reported, teleported (A,)), the missing ones none reported."""
        a, k = self.landmarks.shape[:2]
        seen = _checked_mask("seen", seen, (a, k))
        polar = np.asarray(polar, float)
        if polar.shape != (a, k, 3):
            raise ValueError(f"polar must have shape ({a}, {k}, 3), got {polar.shape}")
        if not np.isfinite(polar[seen]).all():
            raise ValueError("the vision of every seen landmark must be finite")
        pan_tilt = np.full((a, 2), np.nan) if pan_tilt is None else _checked("pan_tilt", pan_tilt, (a, 2), nan=True)
        teleported = np.zeros(a, bool) if teleported is None else _checked_mask("teleported", teleported, a)
        return polar, seen, pan_tilt, teleported

    def _rows(self, rows: slice) -> ParticleFilter:
        """A filter of the agents `rows` on copies of their arrays, with this filter's random stream."""
        part = ParticleFilter.__new__(ParticleFilter)
        part.landmarks, part.params, part.motion, part.rng = self.landmarks[rows], self.params, self.motion, self.rng
        part.streams = self.streams[rows]
        part.backend = "numpy"
        part.state, part.log_w = self.state[:, rows].copy(), self.log_w[rows].copy()
        part.log_w_slow, part.log_w_fast = self.log_w_slow[rows].copy(), self.log_w_fast[rows].copy()
        part._box = (self._box[0][rows], self._box[1][rows])
        part.injected, part._estimate, part._weights = self.injected[rows].copy(), None, None
        return part

    def _inject(self, new, rows, inject, strategy, polar, seen, angle, spread) -> None:
        """Move the particles `inject` (R, N) of agents `rows` (R,) in `new` to positions drawn from the
        landmarks, seen by cameras at `angle` (R, 2) known to `spread` (R, 2) (the posterior's). They keep
        the velocity and the angles of the particles they replace: draws from the posterior."""
        r, i = np.nonzero(inject)
        xy, _, _ = sample_landmark_model(
            strategy,
            polar[rows],
            seen[rows],
            self.landmarks[rows],
            angle[:, 0],
            angle[:, 1],
            spread,
            r,
            self.params,
            self.rng,
        )  # finite: the agents that inject see landmarks
        flat = new.reshape(STATE, -1)  # a view: `new` is a fresh array
        flat[X : Y + 1, rows[r] * self.params.particles + i] = xy

    def relocate(self, agents, polar, seen) -> None:
        """Start the clouds of `agents` (mask or indices) again from one percept's landmarks (polar (A, K, 3),
        seen (A, K)), as after a teleport: at rest, around where the landmarks say they are (or anywhere),
        seen through each cloud's camera; each drawn from its agent's stream."""
        rows = np.arange(self.n_agents)[agents]
        polar, seen, _, _ = self._percept(polar, seen, None, None)
        angle, spread = _camera(self.state[:, rows], self.weights[rows])
        self._kidnapped(rows, polar, seen, angle, spread)

    def _kidnapped(self, rows, polar, seen, angle, spread) -> None:
        """Teleported agents `rows` (R,), their cameras at `angle` (R, 2) known to `spread` (R, 2): at
        rest, around where the landmarks say they are (or anywhere); each drawn from its own stream."""
        n = self.params.particles
        xy, mean = np.empty((2, len(rows), n)), np.empty((len(rows), 2))
        for k, j in enumerate(rows):
            xy[:, k], mean[k], _ = sample_landmark_model(
                "kfsf",
                polar[j : j + 1],
                seen[j : j + 1],
                self.landmarks[j : j + 1],
                angle[k : k + 1, 0],
                angle[k : k + 1, 1],
                spread[k : k + 1],
                np.zeros(n, dtype=np.int64),
                self.params,
                self.streams[j],
            )
        found = np.isfinite(mean).all(axis=1)
        if found.any():
            self.state[X : Y + 1, rows[found]] = xy[:, found]
            self.state[VX : VY + 1, rows[found]] = 0.0
            self.log_w[rows[found]] = 0.0
            self._estimate = self._weights = None
        if not found.all():
            self.initialise_uniform(rows[~found], pan_tilt=angle[~found])

    # ------------------------------------------------------------------ output
    @property
    def weights(self) -> np.ndarray:
        """Normalised weights (A, N) (computed once per update). Do not modify them."""
        if self._weights is None:
            self._weights = normalise(self.log_w)[1]
        return self._weights

    def estimate(self) -> Estimate:
        """The estimate of the current particles (computed once per update). Do not modify it."""
        if self._estimate is None:
            if self.backend == "numba":
                a = self.n_agents
                e = Estimate(np.empty((a, STATE)), np.empty((a, 2, 2)), np.empty(a), np.empty(a))
                self._kernel.estimate(self.state, self.weights, e.mean, e.cov, e.pan_std, e.tilt_std)
                self._estimate = e
            else:
                self._estimate = _estimate(self.state, self.weights)
        return self._estimate


UNDERFLOW = -100.0  # log-weights (relative to the heaviest) below this count as zero weight


def resolve_backend(params: FilterParams) -> str:
    """The backend the filter of `params` updates with. "auto" is the environment's
    SOCCER3D_LOCALIZATION ("numpy" or "numba") if set, else "numba" where numba is installed and the
    resampler is the systematic one (the kernel's only), else "numpy"."""
    if params.backend != "auto":
        return params.backend
    chosen = os.environ.get("SOCCER3D_LOCALIZATION", "")
    if chosen:
        if chosen not in ("numpy", "numba"):
            raise ValueError(f"SOCCER3D_LOCALIZATION must be 'numpy' or 'numba', got {chosen!r}")
        return resolve_backend(dataclasses.replace(params, backend=chosen))
    if params.resampler != "systematic":
        return "numpy"
    try:
        _compiled()
    except ImportError:
        return "numpy"
    return "numba"


def load_kernel() -> str:
    """The backend of the default parameters; where it is numba, with the kernel loaded now (numba's
    import and its cached machine code take 2-3 s) rather than in a filter's first update. A driver calls
    it where a Ctrl-C can wait: numba loads the code through ctypes callbacks, which print and drop an
    exception raised in them."""
    return resolve_backend(FilterParams())


@functools.cache
def _compiled():
    """localization.kernel, imported and warmed (`kernel.warm`) on first use, once per process."""
    from . import kernel

    kernel.warm()
    return kernel


def _coefficients(motion) -> tuple[float, float, float, float]:
    """Eqs. (10)-(11) over one cycle, linear in the start velocity and the force: the position per
    start velocity and per force, the velocity kept and that per force."""
    t = motion.cycle
    by_v, by_f = (motion.agent_position(t, 0.0, v, f) for v, f in ((1.0, 0.0), (0.0, 1.0)))
    keep_v, add_f = (motion.agent_velocity(t, v, f) for v, f in ((1.0, 0.0), (0.0, 1.0)))
    return tuple(float(np.ravel(c)[0]) for c in (by_v, by_f, keep_v, add_f))


def weight_exp(x: np.ndarray) -> np.ndarray:
    """exp(x) of log-weights at most 0, exactly 0 below UNDERFLOW: together such weights are below
    1e-39 of the heaviest's (for up to 1e4 particles), and exp's underflow to subnormal numbers, and
    arithmetic on them, run ten times slower than on normal ones."""
    out = np.fmax(x, UNDERFLOW)  # NaN too: then 0
    np.exp(out, out=out)
    out *= x > UNDERFLOW  # twice as fast as np.exp(..., where=x > UNDERFLOW), whose loop is not vectorised
    return out


def normalise(log_w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Log-weights (A, N) normalised per agent, and the weights: exp(log_w - m) / sum, m the agent's
    largest (terms below e^UNDERFLOW of it are 0: see weight_exp), with one exp per particle. An
    agent whose log-weights are all -inf gets NaN."""
    m = np.max(log_w, axis=1, keepdims=True)
    shifted = log_w - np.where(np.isfinite(m), m, 0.0)
    w = weight_exp(shifted)
    total = w.sum(axis=1, keepdims=True)
    w /= total
    shifted -= np.log(total)
    return shifted, w


def logsumexp(x: np.ndarray, axis: int = -1, keepdims: bool = False) -> np.ndarray:
    """log(sum(exp(x))) along an axis without overflow (terms below e^UNDERFLOW of the largest left
    out: see weight_exp); -inf where every entry is -inf."""
    m = np.max(x, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    total = np.sum(weight_exp(x - m), axis=axis, keepdims=True)  # at least 1 unless every entry is -inf
    out = m + np.log(total, out=np.full_like(total, -np.inf), where=total > 0)
    return out if keepdims else np.squeeze(out, axis=axis)


def _average(log_a, log_b, alpha):
    """log((1 - alpha) a + alpha b) from log a and log b: Algorithm 3's running averages."""
    if alpha >= 1:
        return log_b
    return np.logaddexp(math.log1p(-alpha) + log_a, math.log(alpha) + log_b)


def _cholesky2(m: np.ndarray):
    """The lower Cholesky factors of symmetric positive 2 x 2 matrices (..., 2, 2), as their entries
    l11, l21, l22 (...)."""
    l11 = np.sqrt(m[..., 0, 0])
    l21 = m[..., 1, 0] / l11
    return l11, l21, np.sqrt(np.maximum(m[..., 1, 1] - l21 * l21, 0.0))


def _camera(state, w):
    """The cameras of the particles of the state (6, A, N) with weights w (A, N): the weighted mean angles
    (A, 2), pan's circular, and their spread (A, 2), pan's the circular standard deviation.

    Pan's mean is taken about the heaviest particle's pan and kept within the camera's range [-pi, pi]:
    a camera turned to its limit of +180 degrees is there, not at -180 (the same direction, but the
    other end of its travel)."""
    pan, tilt = state[PAN], state[TILT]
    ref = pan[np.arange(len(w)), np.argmax(w, axis=1)][:, None]  # (A, 1)
    d = pan - ref
    d -= TWO_PI * np.rint(d * (1.0 / TWO_PI))  # float32, as the state
    c, s, t = np.einsum("kan,an->ka", np.stack([np.cos(d), np.sin(d), tilt]), w)
    dt = tilt - t[:, None]
    angle, spread = np.empty((len(w), 2)), np.empty((len(w), 2))
    angle[:, 0] = np.clip(ref[:, 0] + np.arctan2(s, c), -math.pi, math.pi)
    angle[:, 1] = t
    spread[:, 0] = np.sqrt(-2.0 * np.log(np.clip(np.sqrt(c * c + s * s), 1e-300, 1.0)))
    spread[:, 1] = np.sqrt(np.einsum("an,an->a", w * dt, dt))
    return angle, spread


def _estimate(state, w) -> Estimate:
    """Weighted mean (pan: circular), covariance of x, y and the angles' spread of the particles of the
    state (6, A, N) with weights w (A, N)."""
    angle, spread = _camera(state, w)
    mean = np.empty((len(w), STATE))
    mean[:, :PAN] = np.einsum("san,an->as", state[:PAN], w)
    mean[:, PAN:] = angle
    dx, dy = state[X] - mean[:, X, None], state[Y] - mean[:, Y, None]
    wx = w * dx
    cov = np.empty((len(w), 2, 2))
    cov[:, 0, 0] = np.einsum("an,an->a", wx, dx)
    cov[:, 0, 1] = cov[:, 1, 0] = np.einsum("an,an->a", wx, dy)
    cov[:, 1, 1] = np.einsum("an,an->a", w * dy, dy)
    return Estimate(mean, cov, spread[:, 0], spread[:, 1])


def _checked(name, value, shape, nan=False):
    v = np.asarray(value, float)
    if v.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {v.shape}")
    if not (np.isfinite(v) | (np.isnan(v) if nan else False)).all():
        raise ValueError(f"{name} must be finite{' (or NaN where not reported)' if nan else ''}, got {v.tolist()}")
    return v


def _checked_mask(name, value, shape):
    shape = (shape,) if isinstance(shape, int) else shape
    v = np.asarray(value)
    if v.shape != shape or v.dtype != np.bool_:
        raise ValueError(f"{name} must be a boolean array of shape {shape}, got {v.dtype} {v.shape}")
    return v
