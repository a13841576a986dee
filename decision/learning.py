"""Beyond the paper: fuzzy sets learned from data instead of set by hand (numpy only)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from statistics import NormalDist

import numpy as np

from .fuzzy import Partition
from .naive_bayes import FuzzyNaiveBayes


def learn_partitions(
    X: np.ndarray,
    y: np.ndarray,
    start: Sequence[Partition],
    rng: np.random.Generator,
    folds: int = 5,
    passes: int = 2,
    alpha: float = 0.05,
) -> tuple:
    """The four breakpoints of every variable's three fuzzy sets (starting from `start`, one
    three-set partition per column of X, whose names and labels are kept), chosen among quantiles of
    the data by coordinate ascent on the cross-validated log-likelihood of the labels y of a Fuzzy
    Naive Bayes; `rng` draws the folds. A variable's best candidate replaces its sets only if it
    beats them significantly: the paired per-example gain in log-likelihood is above zero by a
    one-sided z-test at `alpha`, Bonferroni-corrected for the candidates tried (with 210 of them,
    z > 3.5), so that the search does not keep breakpoints that only fit the noise of the folds.
    Returns the partitions, their cross-validated log-likelihood and the search's record: per
    variable and pass, the best candidate's gain (nats), its z and whether it was taken."""
    levels = np.linspace(0.05, 0.95, 10)
    fold = rng.permutation(len(X)) % folds

    _, codes = np.unique(y, return_inverse=True)  # integer labels: the same model, counted faster
    splits = [(fold != k, fold == k) for k in range(folds)]
    memberships: dict = {}  # (column, partition) -> per fold, the memberships of its training and test rows

    def sets(i: int, part: Partition) -> list[tuple[np.ndarray, np.ndarray]]:
        if (i, part) not in memberships:
            mu = part.memberships(X[:, i])
            memberships[(i, part)] = [(mu[train], mu[test]) for train, test in splits]
        return memberships[(i, part)]

    def score(candidate) -> np.ndarray:
        """The held-out log-likelihood of every example's label (n,)."""
        out = np.empty(len(X))
        mus = [sets(i, p) for i, p in enumerate(candidate)]
        for k, (train, test) in enumerate(splits):
            m = FuzzyNaiveBayes(candidate).fit_sets([mu[k][0] for mu in mus], codes[train])
            lp = m.predict_log_proba_sets([mu[k][1] for mu in mus])
            out[test] = lp[np.arange(len(lp)), np.searchsorted(m.classes_, codes[test])]
        return out

    parts = list(start)
    current = score(parts)
    record = []
    trials = [(a, b, c, d) for a in range(10) for b in range(a + 1, 10) for c in range(b, 10) for d in range(c + 1, 10)]
    threshold = NormalDist().inv_cdf(1 - alpha / len(trials))
    for _ in range(passes):
        changed = False
        for i, part in enumerate(start):
            q = np.quantile(X[:, i], levels)
            best, best_gain = None, None
            for a, b, c, d in trials:
                trial = parts.copy()
                trial[i] = Partition.three(part.name, part.labels, (q[a], q[b], q[c], q[d]))
                gain = score(trial) - current
                if best_gain is None or gain.sum() > best_gain.sum():
                    best, best_gain = trial, gain
            z = best_gain.mean() / max(best_gain.std(ddof=1) / math.sqrt(len(X)), 1e-300)
            taken = bool(z > threshold)
            record.append({"variable": part.name, "gain": float(best_gain.sum()), "z": float(z), "taken": taken})
            if taken:
                parts, current, changed = best, current + best_gain, True
        if not changed:
            break
    return tuple(parts), float(current.sum()), record
