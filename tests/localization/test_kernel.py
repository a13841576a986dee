"""The compiled update (localization.kernel) against the numpy reference (localization.mcl): its
functions within bounds derived from float32 and float64 rounding, its random numbers against their
distributions, the whole update against the reference's prediction and estimate on fixed input."""

import math

import numpy as np
import pytest
from scipy.stats import kstest, norm

nb = pytest.importorskip("numba")

from localization import kernel  # noqa: E402
from localization.geometry import team_to_polar  # noqa: E402
from localization.mcl import (  # noqa: E402
    STATE,
    FilterParams,
    ParticleFilter,
    _estimate,
    measurement_model,
    sample_landmark_model,
    sample_motion_model,
)
from soccer.agent.motion import MotionModel  # noqa: E402

F = np.float32
EPS32 = float(np.finfo(F).eps)


@nb.njit
def _atan2_all(y, x, out):
    for i in range(y.size):
        out[i] = kernel.atan2(y[i], x[i])


@nb.njit
def _sin_cos_all(x, s, c):
    for i in range(x.size):
        s[i], c[i] = kernel.sin_cos(x[i])


@nb.njit
def _exp_all(x, out):
    for i in range(x.size):
        out[i] = kernel.exp_neg(x[i])


@nb.njit
def _draws(key, uses, n, table, normals, uniforms):
    for u in range(uses):
        for i in range(n):
            normals[u, i] = kernel.normal(key, u, i, table)
            uniforms[u, i] = kernel.uniform(key, uses + u, i)  # one counter gives one draw


@nb.njit
def _vision_all(state, polar, seen, landmarks, sigma, height, out):
    count = np.zeros(state.shape[1], np.int64)
    for a in range(state.shape[1]):
        count[a] = kernel.vision_log_likelihood(state, a, polar, seen, landmarks, sigma, height, out[a])
    return count


def test_atan2_is_within_two_float32_ulps_of_pi_everywhere():
    """Every octant, the axes and tiny and huge arguments: the polynomial's error (1.0e-7 on [0, 1]) and
    the octant's reflection (rounded near pi) stay within 2 float32 ulps of pi of the exact angle."""
    rng = np.random.default_rng(0)
    angle = np.concatenate([rng.uniform(-math.pi, math.pi, 200_000), np.arange(-8, 9) * math.pi / 4])
    r = np.concatenate([10.0 ** rng.uniform(-3, 3, 200_000), np.ones(17)])
    y, x = (r * np.sin(angle)).astype(F), (r * np.cos(angle)).astype(F)
    out = np.empty_like(y)
    _atan2_all(y, x, out)
    exact = np.arctan2(y.astype(float), x.astype(float))
    assert np.max(np.abs(out - exact)) <= 2 * np.spacing(F(math.pi))
    z = np.zeros(1, F)
    _atan2_all(z, z, out[:1])
    assert out[0] == 0.0  # atan2(0, 0), as libm's


def test_sin_cos_are_within_their_fit_on_minus_pi_to_pi():
    x = np.linspace(-math.pi, math.pi, 100_001)
    s, c = np.empty_like(x), np.empty_like(x)
    _sin_cos_all(x, s, c)
    # the fits' maximum errors are 1.2e-9 (sin) and 0.93e-9 (cos); float64 evaluation adds ~1e-16
    assert np.max(np.abs(s - np.sin(x))) < 1.3e-9 and np.max(np.abs(c - np.cos(x))) < 1e-9


def test_exp_is_exact_to_float64_rounding_and_cut_where_the_reference_cuts():
    x = np.concatenate([-np.geomspace(1e-12, 99.999, 100_000), [0.0, -100.0, -100.5, -np.inf, np.nan, 1.0]])
    out = np.empty_like(x)
    _exp_all(x, out)
    body = (x > kernel.UNDERFLOW) & (x <= 0)
    # x / ln 2 is rounded to |x| / ln 2 * eps64 <= 144 eps64, which exp turns into that relative error
    assert np.max(np.abs(out[body] / np.exp(x[body]) - 1)) <= 200 * np.finfo(float).eps
    assert (out[~body] == 0).all()  # -100 and below, -inf, NaN and (outside its domain) positive


def test_the_normals_and_uniforms_have_their_distributions():
    n, uses = 200_000, 3
    normals, uniforms = np.empty((uses, n), F), np.empty((uses, n))
    _draws(np.uint64(12345), uses, n, kernel.QUANTILE, normals, uniforms)
    z = normals.astype(float)
    se = 1 / math.sqrt(n)
    for u in range(uses):
        assert abs(z[u].mean()) < 4 * se and abs(z[u].var() - 1) < 4 * math.sqrt(2 / n)
        for t in (2.0, 3.0):  # the tails, within 4 binomial standard errors
            p = 2 * norm.sf(t)
            assert abs(np.mean(np.abs(z[u]) > t) - p) < 4 * math.sqrt(p * (1 - p) / n)
        assert kstest(z[u], "norm").pvalue > 1e-3
        assert kstest(uniforms[u], "uniform").pvalue > 1e-3
    assert np.abs(z).max() < 5.6  # the cut at Q(1 - 2^-25) = 5.54
    for u, v in ((0, 1), (1, 2)):  # the uses are independent streams
        assert abs(np.corrcoef(z[u], z[v])[0, 1]) < 4 * se
    assert abs(np.corrcoef(z[0], uniforms[0])[0, 1]) < 4 * se


LANDMARKS = np.array(
    [[-52.5, 34, 0], [-52.5, -34, 0], [52.5, 34, 0], [52.5, -34, 0], [52.5, 0.0, 0.8], [-52.5, 3.66, 0.8]]
)


def scene(a=4, n=200, seed=1):
    """A cloud of n particles around each of a agents (0.5 m, 0.05 rad), and each agent's noisy vision."""
    rng = np.random.default_rng(seed)
    params = FilterParams()
    true = rng.uniform([-40, -25], [40, 25], (a, 2))
    pan = rng.uniform(-math.pi, math.pi, a)
    state = np.zeros((STATE, a, n), F)
    state[:2] = (true.T[:, :, None] + rng.normal(0, 0.5, (2, a, n))).astype(F)
    state[2:4] = rng.normal(0, 0.3, (2, a, n))
    state[4] = pan[:, None] + rng.normal(0, 0.05, (a, n))
    state[5] = rng.normal(0, 0.02, (a, n))
    landmarks = np.tile(LANDMARKS, (a, 1, 1))
    rel = landmarks - np.concatenate([true, np.full((a, 1), params.height)], axis=1)[:, None]
    polar = team_to_polar(rel, pan[:, None], 0.0) + rng.normal(0, 1, (a, len(LANDMARKS), 3)) * [0.01, 1e-3, 1e-3]
    seen = rng.random((a, len(LANDMARKS))) < 0.7
    seen[0] = True
    seen[1] = False  # one agent sees nothing
    return params, state, np.where(seen[..., None], polar, np.nan), seen, landmarks


def test_the_vision_likelihood_is_the_references_to_float32_rounding():
    """The bound: each residual r = e / sigma of the two sides differs by their angles' rounding (2 ulps of
    pi each, the elevation's of pi / 2) and the distance ratio's (4 eps32); the float32 sum of K terms
    adds K eps32 of their absolute sum; the logs of the distances 4 eps32 each."""
    params, state, polar, seen, landmarks = scene()
    want, count = measurement_model(polar, seen, state, landmarks, params)
    got = np.empty(want.shape)
    sigma = np.array(params.vision_sigma)
    assert (_vision_all(state, polar, seen, landmarks, sigma, params.height, got) == count).all()
    # the residuals in float64 at the same particles
    s_d, s_t, s_p = params.vision_sigma
    bound = np.zeros(want.shape)
    for a in range(state.shape[1]):
        for k in np.flatnonzero(seen[a]):
            rel = np.stack([landmarks[a, k, 0] - state[0, a], landmarks[a, k, 1] - state[1, a]]).astype(float)
            d, th, ph = team_to_polar(
                np.stack([*rel, np.full(rel.shape[1], landmarks[a, k, 2] - params.height)], -1),
                state[4, a].astype(float),
                state[5, a].astype(float),
            ).T
            e_t = (polar[a, k, 1] - th + math.pi) % (2 * math.pi) - math.pi
            r = np.abs([(polar[a, k, 0] / d - 1) / s_d, e_t / s_t, (polar[a, k, 2] - ph) / s_p])
            dr = np.stack(
                np.broadcast_arrays(
                    4 * EPS32 * polar[a, k, 0] / d / s_d, 4 * np.spacing(F(math.pi)) / s_t, 4 * np.spacing(F(1.0)) / s_p
                )
            )
            bound[a] += (r * dr + dr * dr).sum(0) + len(seen[a]) * EPS32 * 0.5 * (r * r).sum(0) + 4 * EPS32 * np.log(d)
    assert (np.abs(got - want) <= bound + 1e-9).all()
    assert np.median(np.abs(want[0])) > 100 * np.median(bound[0])  # the bound is tight enough to mean something


def test_the_estimate_is_the_references():
    params, state, *_ = scene(seed=2)
    w = np.random.default_rng(3).random(state.shape[1:]) ** 4
    w /= w.sum(axis=1, keepdims=True)
    a = state.shape[1]
    got = [np.empty((a, 6)), np.empty((a, 2, 2)), np.empty(a), np.empty(a)]
    kernel.estimate(state, w, *got)
    want = _estimate(state, w)
    # sums of the same products in another order (float64): 1e-13 relative; pan by the polynomials against
    # numpy's float32 cos and sin (half an ulp each): 4 float32 ulps of 1 rad
    np.testing.assert_allclose(got[0][:, :4], want.mean[:, :4], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(got[0][:, 4:], want.mean[:, 4:], rtol=0, atol=4 * np.spacing(F(1.0)))
    np.testing.assert_allclose(got[1], want.cov, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(got[2], want.pan_std, rtol=1e-5)
    np.testing.assert_allclose(got[3], want.tilt_std, rtol=1e-9)


@pytest.mark.parametrize("strategy", ["kfsf", "average", "closest", "random"])
def test_the_injection_source_is_the_references(strategy):
    params, state, polar, seen, landmarks = scene(seed=4)
    angle = np.array([0.3, 0.01])
    spread = np.array([0.02, 0.004])
    a = state.shape[1]
    sigma = np.array(params.vision_sigma)
    for agent in range(a):
        u = 0.37
        out = np.empty(5)
        found = kernel.landmark_source(
            agent, polar, seen, landmarks, angle, spread, sigma, kernel.STRATEGY[strategy], u, out
        )
        assert found == seen[agent].any()
        if not found:
            continue

        class Fixed:  # the reference's generator, giving the same u to "random"
            def random(self, size=None, dtype=float):
                return np.full(size, u, dtype)

            def standard_normal(self, size):
                return np.zeros(size)

        _, mean, P = sample_landmark_model(
            strategy,
            polar[[agent]],
            seen[[agent]],
            landmarks[[agent]],
            angle[[0]],
            angle[[1]],
            spread[None],
            np.zeros(0, int),
            params,
            Fixed(),
        )
        np.testing.assert_allclose(out[:2], mean[0], rtol=1e-12)
        np.testing.assert_allclose(out[[2, 3, 4]], P[0].ravel()[[0, 1, 3]], rtol=1e-10)


def test_with_the_noise_off_the_prediction_is_the_references_bit_for_bit():
    """No landmark in sight: the update only predicts (eqs. 10-11 and the pantilt), which with the noise
    levels at zero is the same float32 arithmetic in the same order as the reference's."""
    quiet = FilterParams(drive_noise=0.0, impulse_noise=0.0, pantilt_noise=0.0, rounding=0.0)
    params, state, polar, seen, landmarks = scene(n=quiet.particles, seed=5)
    motion = MotionModel(ball_mass=0.43)
    a = state.shape[1]
    force = np.random.default_rng(6).uniform(-10, 10, (a, 2))
    pantilt = np.array([[2.0, 0.1], [-0.3, -0.5], [0.0, 0.0], [0.1, 0.0]])
    mask = np.array([True, True, False, True])
    pf = ParticleFilter(
        landmarks, FilterParams(**{**quiet.__dict__, "backend": "numba"}), motion, np.random.default_rng(0)
    )
    pf.state[:] = state
    pf.update(force, np.full_like(polar, np.nan), np.zeros_like(seen), pantilt, mask)
    want = sample_motion_model(state, force, pantilt, mask, motion, quiet, np.random.default_rng(0))
    assert np.array_equal(pf.state, want)
    assert pf.injected.sum() == 0


def test_the_two_backends_localize_alike():
    """One agent standing among the landmarks, 40 noise-free percepts: both backends keep it within 5 cm
    (E2's KFSF mean error is 3 cm with every noise on). A smoke test of the whole update on each backend;
    their statistics are compared on E2 (docs/localization.md)."""
    motion = MotionModel(ball_mass=0.43)
    errors = {}
    for backend in ("numpy", "numba"):
        params = FilterParams(backend=backend)
        pf = ParticleFilter(LANDMARKS[None], params, motion, np.random.default_rng(8))
        assert pf.backend == backend
        pf.initialise([0], np.array([[-30.0, 5.0]]), 0.05, pan_tilt=[[0.0, 0.0]])
        where, out = np.array([-30.0, 5.0]), []
        for _ in range(40):
            rel = LANDMARKS - [*where, params.height]
            polar = team_to_polar(rel, 0.0, 0.0)[None]
            seen = np.abs(polar[..., 1]) <= math.pi / 2
            pf.update(np.zeros((1, 2)), np.where(seen[..., None], polar, np.nan), seen)
            out.append(np.linalg.norm(pf.estimate().mean[0, :2] - where))
        errors[backend] = np.array(out[10:])
    for backend, e in errors.items():
        assert np.median(e) < 0.05, (backend, np.median(e))


def test_the_numba_backend_refuses_other_resamplers_and_auto_falls_back():
    with pytest.raises(ValueError, match="resamples systematically only"):
        FilterParams(backend="numba", resampler="residual")
    motion = MotionModel(ball_mass=0.43)
    pf = ParticleFilter(LANDMARKS[None], FilterParams(resampler="residual"), motion, np.random.default_rng(0))
    assert pf.backend == "numpy"


def test_the_environment_chooses_the_backend_of_auto(monkeypatch):
    motion = MotionModel(ball_mass=0.43)
    for name in ("numpy", "numba"):
        monkeypatch.setenv("SOCCER3D_LOCALIZATION", name)
        assert ParticleFilter(LANDMARKS[None], FilterParams(), motion, np.random.default_rng(0)).backend == name
    monkeypatch.setenv("SOCCER3D_LOCALIZATION", "fortran")
    with pytest.raises(ValueError, match="SOCCER3D_LOCALIZATION must be 'numpy' or 'numba', got 'fortran'"):
        ParticleFilter(LANDMARKS[None], FilterParams(), motion, np.random.default_rng(0))
