"""The localization layer: resamplers against their theory, the Kalman fusion against filterpy, the
measurement model against Table 1's densities, and every edge of the filter."""

import math

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter
from scipy.stats import kstest, norm

from localization.geometry import team_to_polar
from localization.kalman import fuse, inv2
from localization.landmarks import landmark_fixes
from localization.mcl import STATE, FilterParams, ParticleFilter, gaussian, measurement_model
from localization.resampling import RESAMPLERS, effective_sample_size, low_variance_sampler, residual
from soccer.agent.motion import MotionModel

LANDMARKS = np.array(
    [
        [-52.5, 34, 0],
        [-52.5, -34, 0],
        [52.5, 34, 0],
        [52.5, -34, 0],
        [-52.5, 3.66, 0],
        [-52.5, -3.66, 0],
        [52.5, 3.66, 0],
        [52.5, -3.66, 0],
    ]
)
PARAMS = FilterParams()


@pytest.fixture(autouse=True, params=["numpy", "numba"])
def backend(request, monkeypatch):
    """Every test of the filter runs on the numpy reference and on the compiled kernel (the backend of
    FilterParams(backend="auto"))."""
    if request.param == "numba":
        pytest.importorskip("numba")
    monkeypatch.setenv("SOCCER3D_LOCALIZATION", request.param)
    return request.param


def counts(idx, n):
    return np.stack([np.bincount(r, minlength=n) for r in idx])


# ---------------------------------------------------------------- resampling
def test_systematic_draws_every_particle_floor_or_ceil_of_n_w_times():
    rng = np.random.default_rng(0)
    w = rng.dirichlet(np.full(50, 0.3), size=200)  # 200 agents, uneven weights
    c = counts(low_variance_sampler(w, rng), 50)
    assert np.all((c == np.floor(50 * w)) | (c == np.ceil(50 * w)))
    assert np.all(c.sum(axis=1) == 50)


def test_systematic_resampling_is_table_4_4s_walk():
    """The closed-form counts draw what the book's loop draws, position by position, from the same r."""
    rng = np.random.default_rng(3)
    w = rng.dirichlet(np.full(30, 0.2), size=100)
    w[:, 5] = 0.0  # particles of no weight are never drawn
    w /= w.sum(axis=1, keepdims=True)
    drawn = low_variance_sampler(w, np.random.default_rng(4))
    r = np.random.default_rng(4).random((100, 1))[:, 0] / 30  # the same r in [0, 1/N)
    for a in range(100):
        i, c, walk = 0, w[a, 0], []
        for m in range(30):  # Table 4.4: U = r + (m - 1) / M; while U > c: i = i + 1, c = c + w_i
            u = r[a] + m / 30
            while u > c:
                i += 1
                c += w[a, i]
            walk.append(i)
        assert drawn[a].tolist() == walk


def test_residual_keeps_the_deterministic_copies_and_stratified_stays_within_one_stratum():
    rng = np.random.default_rng(1)
    w = rng.dirichlet(np.full(40, 0.5), size=300)
    assert np.all(counts(residual(w, rng), 40) >= np.floor(40 * w))
    c = counts(RESAMPLERS["stratified"](w, rng), 40)
    assert np.all((c >= np.floor(40 * w) - 1) & (c <= np.ceil(40 * w) + 1))


@pytest.mark.parametrize("name", sorted(RESAMPLERS))
def test_every_resampler_is_unbiased(name):
    """Mean counts over R draws equal N w within 4 standard errors; the multinomial's standard
    error sqrt(N w (1 - w) / R) bounds all four (the others vary less)."""
    rng = np.random.default_rng(2)
    n, r = 20, 4000
    w = rng.dirichlet(np.ones(n))
    c = counts(RESAMPLERS[name](np.tile(w, (r, 1)), rng), n)
    se = np.sqrt(n * w * (1 - w) / r)
    assert np.all(np.abs(c.mean(axis=0) - n * w) <= 4 * se + 1e-12)


def test_effective_sample_size():
    assert effective_sample_size(np.full((1, 10), 0.1)) == pytest.approx([10.0])
    assert effective_sample_size(np.eye(10)[:1]) == pytest.approx([1.0])


# ---------------------------------------------------------------- Kalman fusion (eq. 45)
def test_fusion_equals_a_sequential_kalman_filter():
    rng = np.random.default_rng(3)
    a, k = 5, 4
    z = rng.normal(0, 1, (a, k, 2))
    root = rng.normal(0, 1, (a, k, 2, 2))
    R = root @ np.swapaxes(root, -1, -2) + 0.1 * np.eye(2)
    seen = rng.random((a, k)) < 0.7
    seen[:, 0] = True
    x, P = fuse(z, R, seen)
    for i in range(a):
        js = np.flatnonzero(seen[i])
        kf = KalmanFilter(dim_x=2, dim_z=2)
        kf.x, kf.P, kf.H = z[i, js[0]].copy(), R[i, js[0]].copy(), np.eye(2)
        for j in js[1:]:
            kf.update(z[i, j], R=R[i, j])
        assert x[i] == pytest.approx(kf.x, abs=1e-12) and P[i] == pytest.approx(kf.P, abs=1e-12)
    assert inv2(R) == pytest.approx(np.linalg.inv(R), rel=1e-12)
    none = fuse(z, R, np.zeros((a, k), bool))
    assert np.isnan(none[0]).all() and np.isnan(none[1]).all()


def test_landmark_fixes_have_the_spread_of_their_covariance():
    """Positions implied by noisy vision scatter as the linearised covariance says (chi-square of
    2 degrees of freedom: mean 2, within 4 standard errors)."""
    rng = np.random.default_rng(4)
    true = np.array([10.0, -5.0])
    rel = LANDMARKS - np.array([*true, 0.22])
    clean = team_to_polar(rel, 0.3, 0.02)
    s = PARAMS.vision_sigma
    m = 4000
    noisy = np.broadcast_to(clean, (m, 8, 3)).copy()
    z = rng.standard_normal((m, 8, 3))
    noisy[..., 0] *= 1 + s[0] * z[..., 0]
    noisy[..., 1] += s[1] * z[..., 1]
    noisy[..., 2] += s[2] * z[..., 2]
    seen = np.ones((m, 8), bool)
    pos, cov = landmark_fixes(noisy, seen, LANDMARKS, np.full(m, 0.3), np.full(m, 0.02), s)
    dev = pos - true
    chi2 = np.einsum("mki,mkij,mkj->mk", dev, np.linalg.inv(cov), dev)
    assert np.all(np.abs(chi2.mean(axis=0) - 2.0) < 4 * 2.0 / math.sqrt(m))


# ---------------------------------------------------------------- noise
def test_the_box_muller_draws_are_standard_normal_and_independent_in_pairs():
    """Kolmogorov-Smirnov against N(0, 1) at the 0.1 % critical value 1.95 / sqrt(n); the two draws
    of each Box-Muller pair uncorrelated within 4 standard errors (1 / sqrt(pairs))."""
    z = gaussian(np.random.default_rng(9), (3, 40_001))  # an odd count: one draw of the last pair unused
    assert z.shape == (3, 40_001) and z.dtype == np.float32
    flat = z.ravel().astype(float)
    assert kstest(flat, "norm").statistic < 1.95 / math.sqrt(flat.size)
    half = (flat.size + 1) // 2
    first, second = flat[: flat.size - half], flat[half:]
    assert abs(np.corrcoef(first, second)[0, 1]) < 4 / math.sqrt(len(first))


# ---------------------------------------------------------------- measurement model
def test_the_measurement_model_is_the_table_1_gaussian_densities():
    rng = np.random.default_rng(5)
    particles = np.zeros((2, 3, STATE))
    particles[..., :2] = rng.uniform(-20, 20, (2, 3, 2))
    particles[..., 4] = rng.uniform(-1, 1, (2, 3))
    particles[..., 5] = rng.uniform(-0.1, 0.1, (2, 3))
    seen = np.array([[True, False, True, True, False, False, True, True], [False] * 7 + [True]])
    polar = np.where(seen[..., None], rng.normal(0, 1, (2, 8, 3)) + [30.0, 0.0, 0.0], np.nan)
    polar[..., 1] = np.where(seen, np.array([3.1, -3.1])[:, None], np.nan)  # bearings near +-pi: wrapped errors
    lik, count = measurement_model(polar, seen, np.moveaxis(particles, -1, 0), np.tile(LANDMARKS, (2, 1, 1)), PARAMS)
    s_d, s_t, s_p = PARAMS.vision_sigma
    assert count.tolist() == [5, 1]
    for a in range(2):
        for n in range(3):
            x, y, _, _, pan, tilt = particles[a, n]
            want = 0.0
            for k in np.flatnonzero(seen[a]):
                d, th, ph = team_to_polar(LANDMARKS[k] - [x, y, PARAMS.height], pan, tilt)
                e_t = (polar[a, k, 1] - th + math.pi) % (2 * math.pi) - math.pi
                want += (
                    norm.logpdf(polar[a, k, 0], d, s_d * d)
                    + norm.logpdf(e_t, 0, s_t)
                    + norm.logpdf(polar[a, k, 2], ph, s_p)
                )
            assert lik[a, n] == pytest.approx(want, rel=1e-6, abs=1e-3)


def test_a_large_batch_is_updated_in_slices_each_as_its_own_filter(monkeypatch, backend):
    """Beyond _BATCH particles the update runs over slices of agents (to stay in the cache): each slice
    ends exactly as a filter of only its agents would, drawing from the same stream in turn."""
    import localization.mcl as mcl

    if backend == "numba":
        pytest.skip("the numpy reference's slicing (the kernel runs agent by agent anyway)")
    a, n, cycles = 7, PARAMS.particles, 6
    monkeypatch.setattr(mcl, "_BATCH", 2 * n)  # two agents at a time: slices 0-1, 2-3, 4-5, 6
    rng = np.random.default_rng(8)
    start = np.zeros((STATE, a, n))
    start[:2] = rng.uniform(-20, 20, (2, a, n))
    inputs = []
    for _ in range(cycles):
        seen = rng.random((a, 8)) < 0.6
        polar = np.where(seen[..., None], rng.normal(0, 1, (a, 8, 3)) + [30.0, 0.0, 0.0], np.nan)
        inputs.append(
            (
                rng.uniform(-300, 300, (a, 2)),
                polar,
                seen,
                rng.uniform(-0.5, 0.5, (a, 2)),
                rng.random(a) < 0.5,
                np.where(rng.random((a, 2)) < 0.3, 0.0, np.nan),
                rng.random(a) < 0.1,
            )
        )
    motion = MotionModel(ball_mass=0.43)
    whole = ParticleFilter(np.tile(LANDMARKS, (a, 1, 1)), PARAMS, motion, np.random.default_rng(9))
    whole.state[:] = start
    parts, shared = [], np.random.default_rng(9)
    for lo in range(0, a, 2):
        f = ParticleFilter(np.tile(LANDMARKS, (len(range(lo, min(lo + 2, a))), 1, 1)), PARAMS, motion, shared)
        f.state[:] = start[:, lo : lo + 2]
        parts.append(f)
    for x in inputs:
        whole.update(*x)
        for k, f in enumerate(parts):
            f.update(*(v[2 * k : 2 * k + 2] for v in x))
    for name in ("state", "log_w", "log_w_slow", "log_w_fast", "injected"):
        together = np.concatenate([getattr(f, name) for f in parts], axis=1 if name == "state" else 0)
        assert np.array_equal(getattr(whole, name), together, equal_nan=True), name
    assert whole.injected.sum() > 0  # the slices inject too


# ---------------------------------------------------------------- the filter's edges
def filter_at(true, pan=0.0, params=PARAMS, seed=6):
    """A filter for one agent at `true` (2,), started there, and a noise-free percept function."""
    pf = ParticleFilter(LANDMARKS[None], params, MotionModel(ball_mass=0.43), np.random.default_rng(seed))
    pf.initialise([0], np.array([true]), 0.05, pan_tilt=[[pan, 0.0]])

    def percept(where, pan_true=pan):
        polar = team_to_polar(LANDMARKS - [*where, params.height], pan_true, 0.0)[None]
        seen = np.abs(polar[..., 1]) <= math.pi / 2
        return np.where(seen[..., None], polar, np.nan), seen

    return pf, percept


def test_no_landmark_in_sight_only_predicts_and_the_cloud_spreads():
    """Ten predictions add to the trace of the covariance at least 10 x 2 x (tau (1 - exp(-t / tau))
    impulse_noise)^2, the positions' spread from the impulses alone; half of that is over 3 standard
    errors of a 100-particle variance."""
    pf, _ = filter_at([0.0, 0.0])
    before = np.trace(pf.estimate().cov[0])
    for _ in range(10):
        pf.update(np.zeros((1, 2)), np.full((1, 8, 3), np.nan), np.zeros((1, 8), bool))
    after = pf.estimate()
    m = MotionModel(ball_mass=0.43)
    step = m.tau_A * (1 - math.exp(-m.cycle / m.tau_A)) * PARAMS.impulse_noise
    assert np.trace(after.cov[0]) - before > 0.5 * 10 * 2 * step**2
    assert np.isfinite(after.mean).all() and pf.injected[0] == 0


def test_weights_that_vanish_or_are_not_finite_are_recovered_from_by_injection():
    pf, percept = filter_at([20.0, 5.0])
    pf.log_w[:] = -np.inf  # every particle impossible
    polar, seen = percept([20.0, 5.0])
    pf.correct(polar, seen)
    est = pf.estimate()
    assert np.isfinite(pf.log_w).all() and np.isfinite(est.mean).all()
    assert pf.injected[0] == PARAMS.particles
    assert np.linalg.norm(est.mean[0, :2] - [20.0, 5.0]) < 0.2
    pf.particles[0, :, 0] = np.nan  # a corrupted cloud too
    pf.correct(polar, seen)
    assert np.isfinite(pf.estimate().mean).all()


def test_a_flagged_teleport_reinitialises_around_the_landmarks_estimate():
    pf, percept = filter_at([-30.0, 0.0])
    polar, seen = percept([10.0, 12.0])  # kidnapped 43 m away
    pf.update(np.zeros((1, 2)), polar, seen, teleported=np.array([True]))
    est = pf.estimate()
    assert np.linalg.norm(est.mean[0, :2] - [10.0, 12.0]) < 0.2 and np.all(est.mean[0, 2:4] == 0)
    pf2, percept2 = filter_at([-30.0, 0.0], pan=math.pi)  # looking back: nothing in sight after the jump
    polar, seen = np.full((1, 8, 3), np.nan), np.zeros((1, 8), bool)
    pf2.update(np.zeros((1, 2)), polar, seen, teleported=np.array([True]))
    xy = pf2.particles[0, :, :2]
    assert xy[:, 0].min() < -40 and xy[:, 0].max() > 40  # anywhere on the field


def test_an_unflagged_kidnap_is_recovered_from_by_augmented_mcl_but_not_by_plain_mcl():
    for strategy, recovers in (("kfsf", True), (None, False)):
        pf, percept = filter_at([-30.0, 0.0], params=FilterParams(strategy=strategy))
        for _ in range(10):
            pf.update(np.zeros((1, 2)), *percept([-30.0, 0.0]))
        for _ in range(5):
            pf.update(np.zeros((1, 2)), *percept([-15.0, 8.0]))
        error = np.linalg.norm(pf.estimate().mean[0, :2] - [-15.0, 8.0])
        assert bool(error < 0.1) is recovers, (strategy, error)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: FilterParams(strategy="best"), "unknown strategy 'best'"),
        (lambda: FilterParams(resampler="lucky"), "unknown resampler 'lucky'"),
        (lambda: FilterParams(particles=0), "particles must be a positive integer"),
        (lambda: FilterParams(alpha_fast=1.5), "alpha_fast must be in"),
        (lambda: FilterParams(ess_threshold=0.0), "ess_threshold must be in"),
        (lambda: FilterParams(vision_sigma=(0.001, float("nan"), 0.002)), "must be finite"),
    ],
)
def test_bad_settings_are_refused(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_bad_inputs_are_refused():
    pf, percept = filter_at([0.0, 0.0])
    polar, seen = percept([0.0, 0.0])
    bad = polar.copy()
    bad[seen] = np.nan
    with pytest.raises(ValueError, match="seen landmark must be finite"):
        pf.correct(bad, seen)
    with pytest.raises(ValueError, match="polar must have shape"):
        pf.correct(polar[:, :4], seen)
    with pytest.raises(ValueError, match="seen must be a boolean array"):
        pf.correct(polar, seen.astype(int))
    with pytest.raises(ValueError, match="force must be finite"):
        pf.predict(np.array([[np.inf, 0.0]]))
    with pytest.raises(ValueError, match="landmarks must have shape"):
        ParticleFilter(LANDMARKS, PARAMS, MotionModel(ball_mass=0.43), np.random.default_rng(0))


def test_the_estimate_of_pan_is_a_circular_mean():
    pf, _ = filter_at([0.0, 0.0])
    pf.particles[0, :, 4] = np.where(np.arange(100) % 2, math.pi - 0.01, -math.pi + 0.01)
    assert abs(abs(pf.estimate().mean[0, 4]) - math.pi) < 1e-9  # not 0, the linear mean


@pytest.mark.parametrize("limit", [math.pi, -math.pi])
@pytest.mark.parametrize("off", [0.0, 0.002])
def test_a_camera_at_its_limit_is_estimated_at_that_limit(limit, off):
    """+180 and -180 degrees are one direction but the two ends of the camera's travel: a cloud at one
    end must not be estimated at the other (a sweep would then turn the wrong way, into the stop)."""
    pf, _ = filter_at([0.0, 0.0])
    pan = limit - np.sign(limit) * np.where(np.arange(100) % 3, 0.0, off)  # at the stop, or just off it
    pf.particles[0, :, 4] = pan
    assert pf.estimate().mean[0, 4] == pytest.approx(pan.mean(), abs=1e-6)
