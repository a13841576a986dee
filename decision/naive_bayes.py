"""Naive Bayes classifiers of the paper's section 5, on one base in scikit-learn's style.

`NaiveBayes` implements `fit`, `partial_fit`, `predict`, `predict_proba` and `predict_log_proba` once,
on the `_joint_log_likelihood` each model supplies (log P(c) + log P(x | c), normalised in log space).
Training data are counts, so `partial_fit` on chunks gives what `fit` on all of them gives. Labels may
be soft: a membership matrix (n, C) whose rows sum to 1 (the paper's mu_c^e). Fitted attributes end in
`_`. Models are saved to and loaded from JSON (`to_json`, `load`).

- `FuzzyNaiveBayes`: eqs. (47)-(50): the attributes fuzzified by `decision.fuzzy.Partition`s, Laplace-
  corrected prior, set and class-conditional probabilities from membership-weighted counts.
- `GaussianNaiveBayes`: eqs. (51)-(55): per class and attribute a Gaussian of mean (53) and variance
  (54), priors (55) by relative frequency; the variance is floored at var_smoothing times the largest
  variance of an attribute over all the data (scikit-learn's rule), so that a class seen once still
  gives finite densities.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence

import numpy as np

from localization.mcl import logsumexp

from .fuzzy import Edges, Partition, degrees, edges

MIN_VARIANCE = 1e-12  # where every value of an attribute was the same


class NaiveBayes:
    """The shared base: labels and memberships, checks, prediction, JSON."""

    n_features: int

    # ------------------------------------------------------------------ training
    def fit(self, X, y):
        """Fit from scratch on features X (n, F) and labels y (n,) or memberships (n, C)."""
        self._clear()
        classes = np.unique(y) if np.ndim(y) == 1 else None
        if classes is None:
            raise ValueError("fit with soft labels (a membership matrix) needs partial_fit(X, Y, classes=...)")
        return self.partial_fit(X, y, classes=classes)

    def partial_fit(self, X, y, classes=None):
        """Add examples: X (n, F), labels y (n,) of `classes_`, or memberships (n, C) in the order of
        `classes_`. The first call needs `classes`."""
        if not hasattr(self, "classes_"):
            if classes is None:
                raise ValueError("the first partial_fit needs classes=[...]")
            classes = np.asarray(classes)
            if classes.ndim != 1 or len(classes) < 2 or len(np.unique(classes)) != len(classes):
                raise ValueError(f"classes must be at least two distinct labels, got {classes.tolist()}")
            self.classes_ = classes
            self._start()
        elif classes is not None and not np.array_equal(np.asarray(classes), self.classes_):
            raise ValueError(f"classes {list(classes)} differ from the fitted {self.classes_.tolist()}")
        X = self._check_X(X)
        Y = self._memberships(y, len(X))
        self._count(X, Y)
        self._changed()
        return self

    def _changed(self) -> None:
        """Forget what prediction derived from the counts (`_derived`): they changed."""
        self.__dict__.pop("_derived_cache", None)

    def _derived(self):
        """What prediction needs of the counts (the model's `_derive`), computed once after they last
        changed (`fit`, `partial_fit`: not on every prediction)."""
        d = self.__dict__.get("_derived_cache")
        if d is None:
            d = self._derived_cache = self._derive()
        return d

    def _memberships(self, y, n: int) -> np.ndarray:
        """Labels (n,) or memberships (n, C) as a membership matrix (n, C)."""
        y = np.asarray(y)
        C = len(self.classes_)
        if y.ndim == 2:
            Y = np.asarray(y, float)
            if Y.shape != (n, C):
                raise ValueError(f"memberships must have shape ({n}, {C}), got {Y.shape}")
            if not np.isfinite(Y).all() or (Y < 0).any() or not np.allclose(Y.sum(axis=1), 1.0):
                raise ValueError("class memberships must be finite, non-negative and sum to 1 in every row")
            return Y
        if y.shape != (n,):
            raise ValueError(f"y must have one label per example ({n}), got shape {y.shape}")
        index = {c: k for k, c in enumerate(self.classes_.tolist())}
        unknown = [v for v in np.unique(y).tolist() if v not in index]
        if unknown:
            raise ValueError(f"unknown classes {unknown}; the classes are {self.classes_.tolist()}")
        Y = np.zeros((n, C))
        Y[np.arange(n), [index[v] for v in y.tolist()]] = 1.0
        return Y

    def _check_X(self, X) -> np.ndarray:
        X = np.asarray(X, float)
        if X.ndim != 2 or X.shape[1] != self.n_features:
            raise ValueError(f"X must have shape (n, {self.n_features}), got {X.shape}")
        if not np.isfinite(X).all():
            raise ValueError("features must be finite (got NaN or inf)")
        return X

    # ------------------------------------------------------------------ prediction
    def _check_fitted(self) -> None:
        if not hasattr(self, "classes_"):
            raise ValueError(f"this {type(self).__name__} is not fitted yet")

    def predict_log_proba(self, X) -> np.ndarray:
        """log P(c | x) (n, C)."""
        self._check_fitted()
        jll = self._joint_log_likelihood(self._check_X(X))
        return jll - logsumexp(jll, axis=1)[:, None]

    def predict_proba(self, X) -> np.ndarray:
        return np.exp(self.predict_log_proba(X))

    def predict(self, X) -> np.ndarray:
        """The most probable class of every example (the MAP rule)."""
        self._check_fitted()
        return self.classes_[np.argmax(self._joint_log_likelihood(self._check_X(X)), axis=1)]

    # ------------------------------------------------------------------ JSON
    def to_json(self) -> str:
        self._check_fitted()
        state = {"model": type(self).__name__, "classes": self.classes_.tolist(), **self._state()}
        return json.dumps(state)

    @staticmethod
    def load(text: str) -> NaiveBayes:
        """A model from `to_json`'s text."""
        state = json.loads(text)
        kinds = {cls.__name__: cls for cls in (FuzzyNaiveBayes, GaussianNaiveBayes)}
        if state.get("model") not in kinds:
            raise ValueError(f"not a saved naive Bayes model: model {state.get('model')!r}")
        model = kinds[state.pop("model")]._from_state(state)
        model.classes_ = np.asarray(state["classes"])
        return model


class FuzzyNaiveBayes(NaiveBayes):
    """Fuzzy Naive Bayes (eqs. 47-50) over one fuzzy `Partition` per attribute."""

    def __init__(self, partitions: Sequence[Partition]) -> None:
        self.partitions = tuple(partitions)
        if not self.partitions or not all(isinstance(p, Partition) for p in self.partitions):
            raise ValueError("FuzzyNaiveBayes needs one Partition per attribute")
        self.n_features = len(self.partitions)

    def _clear(self) -> None:
        for name in ("classes_", "n_examples_", "class_count_", "set_count_", "joint_count_"):
            self.__dict__.pop(name, None)
        self._changed()

    def _start(self) -> None:
        C = len(self.classes_)
        self.n_examples_ = 0.0  # |L|
        self.class_count_ = np.zeros(C)  # sum_e mu_c^e
        self.set_count_ = [np.zeros(len(p.sets)) for p in self.partitions]  # sum_e mu_x^e, per attribute
        self.joint_count_ = [np.zeros((C, len(p.sets))) for p in self.partitions]  # sum_e mu_x^e mu_c^e

    def _count(self, X, Y) -> None:
        self._count_sets([p.memberships(X[:, i]) for i, p in enumerate(self.partitions)], Y)

    def _count_sets(self, mus: list[np.ndarray], Y: np.ndarray) -> None:
        """Add examples given as their attributes' set memberships (one (n, S) per attribute) and
        their class memberships Y (n, C)."""
        self.n_examples_ += len(Y)
        self.class_count_ += Y.sum(axis=0)
        for i, mu in enumerate(mus):
            self.set_count_[i] += mu.sum(axis=0)
            self.joint_count_[i] += Y.T @ mu

    def fit_sets(self, mus: Sequence[np.ndarray], y) -> FuzzyNaiveBayes:
        """`fit` on examples given as their attributes' set memberships (one (n, S) array per
        attribute, as `Partition.memberships` gives them) instead of their values: the same model,
        for a caller that reuses memberships (a search over partitions)."""
        self._clear()
        self.classes_ = np.unique(y)
        self._start()
        self._count_sets(list(mus), self._memberships(y, len(mus[0])))
        self._changed()
        return self

    def predict_log_proba_sets(self, mus: Sequence[np.ndarray]) -> np.ndarray:
        """`predict_log_proba` of examples given as their attributes' set memberships."""
        jll = self._sets_log_likelihood(list(mus))
        return jll - logsumexp(jll, axis=1)[:, None]

    @property
    def class_prior_(self) -> np.ndarray:
        """Eq. (48): (sum mu_c + 1) / (|L| + |D(C)|)."""
        return (self.class_count_ + 1.0) / (self.n_examples_ + len(self.classes_))

    @property
    def set_prob_(self) -> list[np.ndarray]:
        """Eq. (49) per attribute: (sum mu_x + 1) / (|L| + |D(X_i)|)."""
        return [(c + 1.0) / (self.n_examples_ + len(c)) for c in self.set_count_]

    @property
    def conditional_prob_(self) -> list[np.ndarray]:
        """Eq. (50) per attribute (C, S): (sum mu_x mu_c + 1) / (sum mu_c + |D(X_i)|)."""
        return [(j + 1.0) / (self.class_count_[:, None] + j.shape[1]) for j in self.joint_count_]

    def _joint_log_likelihood(self, X) -> np.ndarray:
        """Eq. (47) in logs: log P(c) + sum_i log sum_j P(x_ij | c) / P(x_ij) mu_ij(x)."""
        mu = degrees(X, self._edges())  # every attribute's memberships at once: (n, S_1 + ... + S_F)
        bounds = np.cumsum([0] + [len(p.sets) for p in self.partitions])
        return self._sets_log_likelihood([np.ascontiguousarray(mu[:, a:b]) for a, b in zip(bounds, bounds[1:])])

    def _edges(self) -> Edges:
        """The partitions' `Edges` (column i: attribute i), kept while the partitions are these."""
        cached = self.__dict__.get("_edges_cache")
        if cached is None or cached[0] is not self.partitions:
            cached = self._edges_cache = (self.partitions, edges(self.partitions))
        return cached[1]

    def _derive(self):
        """log P(c) (C,) and, per attribute, P(x_ij | c) / P(x_ij) as (S, C): eq. (47)'s terms."""
        return np.log(self.class_prior_), [
            (cond / prob).T for cond, prob in zip(self.conditional_prob_, self.set_prob_)
        ]

    def _sets_log_likelihood(self, mus: list[np.ndarray]) -> np.ndarray:
        log_prior, ratios = self._derived()
        out = np.tile(log_prior, (len(mus[0]), 1))
        for mu, ratio in zip(mus, ratios):
            out += np.log(mu @ ratio)  # (n, S) @ (S, C)
        return out

    def _state(self) -> dict:
        return {
            "partitions": [p.as_dict() for p in self.partitions],
            "n_examples": self.n_examples_,
            "class_count": self.class_count_.tolist(),
            "set_count": [c.tolist() for c in self.set_count_],
            "joint_count": [j.tolist() for j in self.joint_count_],
        }

    @classmethod
    def _from_state(cls, s: dict) -> FuzzyNaiveBayes:
        m = cls([Partition.from_dict(p) for p in s["partitions"]])
        m.n_examples_ = float(s["n_examples"])
        m.class_count_ = np.asarray(s["class_count"], float)
        m.set_count_ = [np.asarray(c, float) for c in s["set_count"]]
        m.joint_count_ = [np.asarray(j, float) for j in s["joint_count"]]
        return m


class GaussianNaiveBayes(NaiveBayes):
    """Gaussian Naive Bayes (eqs. 51-55) over `n_features` continuous attributes."""

    def __init__(self, n_features: int, var_smoothing: float = 1e-9) -> None:
        if isinstance(n_features, bool) or not isinstance(n_features, (int, np.integer)) or n_features < 1:
            raise ValueError(f"n_features must be a positive integer, got {n_features!r}")
        if not (math.isfinite(var_smoothing) and var_smoothing >= 0):
            raise ValueError(f"var_smoothing must be finite and non-negative, got {var_smoothing}")
        self.n_features = int(n_features)
        self.var_smoothing = float(var_smoothing)

    def _clear(self) -> None:
        for name in ("classes_", "class_count_", "sum_", "sum_sq_"):
            self.__dict__.pop(name, None)
        self._changed()

    def _start(self) -> None:
        C, F = len(self.classes_), self.n_features
        self.class_count_ = np.zeros(C)  # N_c
        self.sum_ = np.zeros((C, F))
        self.sum_sq_ = np.zeros((C, F))

    def _count(self, X, Y) -> None:
        self.class_count_ += Y.sum(axis=0)
        self.sum_ += Y.T @ X
        self.sum_sq_ += Y.T @ (X * X)

    @property
    def theta_(self) -> np.ndarray:
        """Eq. (53): the class means (C, F)."""
        return self.sum_ / np.maximum(self.class_count_, 1e-300)[:, None]

    @property
    def var_(self) -> np.ndarray:
        """Eq. (54) (C, F): E[x^2] - mu^2 per class, plus var_smoothing times the largest variance of
        an attribute over all the data."""
        n = np.maximum(self.class_count_, 1e-300)[:, None]
        var = np.maximum(self.sum_sq_ / n - self.theta_**2, 0.0)
        total = self.class_count_.sum()
        overall = np.maximum(self.sum_sq_.sum(axis=0) / total - (self.sum_.sum(axis=0) / total) ** 2, 0.0)
        return np.maximum(var + self.var_smoothing * overall.max(), MIN_VARIANCE)

    @property
    def class_prior_(self) -> np.ndarray:
        """Eq. (55): N_c / N."""
        return self.class_count_ / self.class_count_.sum()

    def _derive(self):
        """The variances, the means and log P(c) - 1/2 sum_i log(2 pi var_ic) (C,): eq. (52)'s terms."""
        var, theta = self.var_, self.theta_
        with np.errstate(divide="ignore"):  # a class never seen has prior 0: log 0 = -inf
            prior = np.log(self.class_prior_)
        return var, theta, prior - 0.5 * np.sum(np.log(2 * np.pi * var), axis=1)

    def _joint_log_likelihood(self, X) -> np.ndarray:
        """log P(c) + sum_i log N(x_i; mu_ic, var_ic) (eq. 52)."""
        var, theta, base = self._derived()
        d = X[:, None, :] - theta[None]  # (n, C, F)
        return base - 0.5 * np.sum(d * d / var, axis=2)

    def _state(self) -> dict:
        return {
            "n_features": self.n_features,
            "var_smoothing": self.var_smoothing,
            "class_count": self.class_count_.tolist(),
            "sum": self.sum_.tolist(),
            "sum_sq": self.sum_sq_.tolist(),
        }

    @classmethod
    def _from_state(cls, s: dict) -> GaussianNaiveBayes:
        m = cls(s["n_features"], s["var_smoothing"])
        m.class_count_ = np.asarray(s["class_count"], float)
        m.sum_ = np.asarray(s["sum"], float)
        m.sum_sq_ = np.asarray(s["sum_sq"], float)
        return m
