"""Resampling of particle sets, for a batch of agents at once: each function takes normalised weights
(A, N) and a generator and returns the indices (A, N) of the particles drawn (Probabilistic Robotics,
section 4.3). `low_variance_sampler` is the book's Table 4.4 (systematic resampling)."""

from __future__ import annotations

import numpy as np


def _draw(weights: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Indices of the particles whose cumulative weight first reaches each position (A, M) in [0, 1)."""
    a, n = weights.shape
    cum = np.cumsum(weights, axis=1)
    cum[:, -1] = 1.0  # no index past the end through rounding
    offset = np.arange(a)[:, None]
    idx = np.searchsorted((cum + offset).ravel(), (positions + offset).ravel(), side="right")
    return np.minimum(idx.reshape(positions.shape) - offset * n, n - 1)


def low_variance_sampler(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Systematic resampling: one uniform r in [0, 1/N) per agent, then N equally spaced positions.
    Particle i is drawn floor(N w_i) or ceil(N w_i) times. Table 4.4's walk, counted in closed form:
    of the positions r + k/N, ceil(N c_i - N r) lie below the cumulative weight c_i."""
    a, n = weights.shape
    c = np.cumsum(weights, axis=1)
    c *= n
    c -= rng.random((a, 1))
    below = np.ceil(c, out=c).astype(np.int64)
    np.minimum(np.maximum(below, 0, out=below), n, out=below)
    below[:, -1] = n  # no draw past the end through rounding
    counts = np.empty_like(below)
    counts[:, 0] = below[:, 0]
    np.subtract(below[:, 1:], below[:, :-1], out=counts[:, 1:])
    flat = np.repeat(np.arange(a * n), counts.ravel())  # each agent's counts add up to N
    return flat.reshape(a, n) - (np.arange(a) * n)[:, None]


def stratified(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One uniform draw in each of the N strata [k/N, (k+1)/N)."""
    a, n = weights.shape
    return _draw(weights, (rng.random((a, n)) + np.arange(n)) / n)


def multinomial(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """N independent draws with probabilities `weights`."""
    return _draw(weights, rng.random(weights.shape))


def residual(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """floor(N w_i) copies of each particle, the remaining draws multinomially from the residuals."""
    a, n = weights.shape
    copies = np.floor(n * weights).astype(np.int64)
    fixed = copies.sum(axis=1)  # (A,) deterministic draws of each agent
    rest = n * weights - copies
    total = rest.sum(axis=1, keepdims=True)
    rest = np.where(total > 0, rest / np.where(total > 0, total, 1.0), 1.0 / n)
    extra = _draw(rest, rng.random((a, n)))  # N draws each; agent i takes the first N - fixed[i]
    col = np.arange(n)
    out = np.take_along_axis(extra, np.clip(col - fixed[:, None], 0, n - 1), axis=1)
    # the deterministic copies first: row i, positions 0 .. fixed[i] - 1
    rows = np.repeat(np.arange(a), fixed)
    pos = np.arange(len(rows)) - np.repeat(np.cumsum(fixed) - fixed, fixed)
    out[rows, pos] = np.repeat(np.tile(col, a), copies.ravel())
    return out


RESAMPLERS = {
    "systematic": low_variance_sampler,
    "stratified": stratified,
    "multinomial": multinomial,
    "residual": residual,
}


def effective_sample_size(weights: np.ndarray) -> np.ndarray:
    """1 / sum w^2 of normalised weights (A, N): N for equal weights, 1 for a single one."""
    return 1.0 / np.sum(weights * weights, axis=1)
