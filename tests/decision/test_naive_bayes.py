"""Fuzzy partitions and the two naive Bayes classifiers, against hand computation and scikit-learn."""

import numpy as np
import pytest
from sklearn.naive_bayes import CategoricalNB, GaussianNB

from decision.fuzzy import FuzzySet, Partition
from decision.naive_bayes import FuzzyNaiveBayes, GaussianNaiveBayes, NaiveBayes


def test_partitions_sum_to_one_and_bad_ones_are_refused():
    p = Partition.three("d", ("short", "medium", "long"), (1.0, 2.0, 4.0, 6.0))
    x = np.linspace(-5, 15, 2001)
    assert p.memberships(x).sum(axis=1) == pytest.approx(np.ones_like(x), abs=1e-12)
    assert p.memberships([1.5, 3.0, 5.0]).tolist() == [[0.5, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.5, 0.5]]
    with pytest.raises(ValueError, match="must sum to 1 everywhere .* at 1.5 they sum to 0.5"):
        Partition("d", (FuzzySet("a", "left", (1, 2)), FuzzySet("b", "right", (1.5, 2))))
    with pytest.raises(ValueError, match="breakpoints must be finite and increasing"):
        FuzzySet("a", "triangle", (3, 2, 4))
    with pytest.raises(ValueError, match="a trapezoid has 4 breakpoints"):
        FuzzySet("a", "trapezoid", (1, 2, 3))
    crisp = Partition.three("c", ("a", "b", "c"), (1.0, 1.0, 2.0, 2.0))  # steps: crisp sets
    assert crisp.memberships([0.5, 1.0, 1.5, 2.0, 3.0]).tolist() == [
        [1, 0, 0],
        [0, 1, 0],
        [0, 1, 0],
        [0, 0, 1],
        [0, 0, 1],
    ]


def two_attributes():
    return [
        Partition.three("a", ("lo", "mid", "hi"), (0.0, 1.0, 2.0, 3.0)),
        Partition("b", (FuzzySet("near", "left", (0.0, 4.0)), FuzzySet("far", "right", (0.0, 4.0)))),
    ]


def test_fuzzy_naive_bayes_against_eqs_47_to_50_by_hand():
    X = np.array([[0.5, 1.0], [2.5, 3.0], [1.5, 0.0]])
    y = np.array(["hit", "miss", "hit"])
    m = FuzzyNaiveBayes(two_attributes()).fit(X, y)
    # memberships: a: 0.5 -> (0.5, 0.5, 0), 2.5 -> (0, 0.5, 0.5), 1.5 -> (0, 1, 0);
    # b: 1 -> (.75, .25), 3 -> (.25, .75), 0 -> (1, 0)
    assert m.class_prior_ == pytest.approx([(2 + 1) / (3 + 2), (1 + 1) / (3 + 2)])  # eq. (48)
    assert m.set_prob_[0] == pytest.approx([(0.5 + 1) / 6, (2.0 + 1) / 6, (0.5 + 1) / 6])  # eq. (49)
    assert m.set_prob_[1] == pytest.approx([(2.0 + 1) / 5, (1.0 + 1) / 5])
    assert m.conditional_prob_[0][0] == pytest.approx([(0.5 + 1) / 5, (1.5 + 1) / 5, (0 + 1) / 5])  # eq. (50), hit
    assert m.conditional_prob_[1][1] == pytest.approx([(0.25 + 1) / 3, (0.75 + 1) / 3])  # b given miss
    # eq. (47) for a new example a = 1.0 (mid only), b = 2.0 (half near, half far)
    score = {}
    for k, c in enumerate(m.classes_):
        pa = m.conditional_prob_[0][k][1] / m.set_prob_[0][1]
        pb = (
            0.5 * m.conditional_prob_[1][k][0] / m.set_prob_[1][0]
            + 0.5 * m.conditional_prob_[1][k][1] / m.set_prob_[1][1]
        )
        score[c] = m.class_prior_[k] * pa * pb
    proba = m.predict_proba([[1.0, 2.0]])[0]
    assert proba == pytest.approx([score["hit"] / sum(score.values()), score["miss"] / sum(score.values())])


def test_crisp_fuzzy_naive_bayes_counts_like_categorical_naive_bayes():
    rng = np.random.default_rng(0)
    parts = [Partition.three(f"x{i}", ("a", "b", "c"), (1.0, 1.0, 2.0, 2.0)) for i in range(3)]
    X = rng.uniform(0, 3, (400, 3))
    y = rng.integers(0, 2, 400)
    m = FuzzyNaiveBayes(parts).fit(X, y)
    cats = np.stack([p.memberships(X[:, i]).argmax(axis=1) for i, p in enumerate(parts)], axis=1)
    ref = CategoricalNB(alpha=1.0, min_categories=3).fit(cats, y)
    assert m.class_count_ == pytest.approx(ref.class_count_)
    for i in range(3):
        assert m.joint_count_[i] == pytest.approx(ref.category_count_[i])
        assert np.log(m.conditional_prob_[i]) == pytest.approx(ref.feature_log_prob_[i], rel=1e-12)


def test_gaussian_naive_bayes_equals_scikit_learn():
    rng = np.random.default_rng(1)
    X = rng.normal([1.0, -2.0, 30.0], [0.5, 3.0, 10.0], (300, 3))
    y = rng.integers(0, 3, 300)
    m = GaussianNaiveBayes(3).fit(X, y)
    ref = GaussianNB().fit(X, y)
    assert m.theta_ == pytest.approx(ref.theta_, rel=1e-10)
    assert m.var_ == pytest.approx(ref.var_, rel=1e-8)
    assert m.class_prior_ == pytest.approx(ref.class_prior_)
    T = rng.normal(0, 5, (50, 3))
    assert m.predict_log_proba(T) == pytest.approx(ref.predict_log_proba(T), rel=1e-8, abs=1e-8)
    assert (m.predict(T) == ref.predict(T)).all()


def test_a_class_seen_once_still_gives_finite_probabilities():
    m = GaussianNaiveBayes(2).fit(np.array([[0.0, 1.0], [1.0, 2.0], [2.0, 0.5], [5.0, 5.0]]), [0, 0, 0, 1])
    p = m.predict_proba([[5.0, 5.0], [0.0, 0.0]])
    assert np.isfinite(p).all() and p[0, 1] > 0.99 and p[1, 0] > 0.99


@pytest.mark.parametrize("make", [lambda: FuzzyNaiveBayes(two_attributes()), lambda: GaussianNaiveBayes(2)])
def test_partial_fit_in_chunks_is_fit_and_json_round_trips(make):
    rng = np.random.default_rng(2)
    X = rng.uniform(0, 4, (500, 2))
    y = np.where(X[:, 0] + rng.normal(0, 1, 500) > 2, "SUCCESS", "MISS")
    whole = make().fit(X, y)
    parts = make()
    for k in range(0, 500, 70):
        parts.partial_fit(X[k : k + 70], y[k : k + 70], classes=["MISS", "SUCCESS"])
    T = rng.uniform(0, 4, (100, 2))
    assert parts.predict_log_proba(T) == pytest.approx(whole.predict_log_proba(T), rel=1e-12, abs=1e-12)
    back = NaiveBayes.load(whole.to_json())
    assert type(back) is type(whole) and back.classes_.tolist() == ["MISS", "SUCCESS"]
    assert back.predict_log_proba(T) == pytest.approx(whole.predict_log_proba(T), rel=1e-15, abs=1e-15)
    assert (back.predict(T) == whole.predict(T)).all()


def test_soft_class_memberships_are_weights():
    """A soft example (0.3, 0.7) counts as 0.3 of one class and 0.7 of the other."""
    X = np.array([[0.5, 1.0], [2.5, 3.0]])
    soft = FuzzyNaiveBayes(two_attributes()).partial_fit(X, np.array([[0.3, 0.7], [1.0, 0.0]]), classes=["a", "b"])
    assert soft.class_count_ == pytest.approx([1.3, 0.7]) and soft.n_examples_ == 2
    twice = FuzzyNaiveBayes(two_attributes()).partial_fit(
        np.repeat(X, [10, 10], axis=0), np.array(["a"] * 3 + ["b"] * 7 + ["a"] * 10), classes=["a", "b"]
    )
    assert soft.joint_count_[0] * 10 == pytest.approx(twice.joint_count_[0])


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda m: m.fit(np.array([[np.nan, 1.0], [1.0, 1.0]]), [0, 1]), "features must be finite"),
        (lambda m: m.fit(np.ones((3, 3)), [0, 1, 0]), "X must have shape \\(n, 2\\)"),
        (lambda m: m.fit(np.ones((3, 2)), [0, 1]), "one label per example"),
        (lambda m: m.fit(np.ones((2, 2)), [0, 1]).partial_fit(np.ones((1, 2)), [7]), "unknown classes \\[7\\]"),
        (lambda m: m.partial_fit(np.ones((1, 2)), [0]), "the first partial_fit needs classes"),
        (lambda m: m.predict(np.ones((1, 2))), "not fitted yet"),
        (lambda m: m.partial_fit(np.ones((2, 2)), np.array([[0.5, 0.6], [1, 0]]), classes=[0, 1]), "sum to 1"),
    ],
)
def test_bad_inputs_are_refused(call, message):
    for m in (FuzzyNaiveBayes(two_attributes()), GaussianNaiveBayes(2)):
        with pytest.raises(ValueError, match=message):
            call(m)
    with pytest.raises(ValueError, match="not a saved naive Bayes model"):
        NaiveBayes.load('{"model": "Other"}')


def test_a_partition_gives_its_sets_degrees_bit_for_bit():
    """`Partition.memberships` (all sets at once, from their edges) is each `FuzzySet`'s own degree, at the
    breakpoints, between and beyond them, for steps (a set whose edge has no width) and NaN too."""
    partitions = [
        Partition.three("d", ("near", "mid", "far"), (0.6, 0.9, 1.4, 1.8)),
        Partition.three("s", ("a", "b", "c"), (1.0, 1.0, 2.0, 2.0)),  # steps
        Partition(
            "t",
            (
                FuzzySet("low", "left", (0.0, 1.0)),
                FuzzySet("peak", "triangle", (0.0, 1.0, 2.5)),
                FuzzySet("high", "right", (1.0, 2.5)),
            ),
        ),
    ]
    x = np.concatenate([np.random.default_rng(2).uniform(-1, 4, 500), [0.0, 0.6, 0.9, 1.0, 1.4, 1.8, 2.0, 2.5, np.nan]])
    for p in partitions:
        ref = np.stack([s(x) for s in p.sets], axis=-1)
        got = p.memberships(x)
        assert np.array_equal(got, ref, equal_nan=True)
        # laid out as the stack is, so that what is summed over them (training's counts) sums the same
        assert got.strides == ref.strides and np.array_equal(got.sum(axis=0), ref.sum(axis=0), equal_nan=True)
        assert p.memberships(x.reshape(-1, 1)).shape == (len(x), 1, len(p.sets))


def test_predictions_follow_the_counts_after_every_fit():
    """What prediction derives from the counts is kept between predictions and redone when they change."""
    rng = np.random.default_rng(4)
    X, y = rng.uniform(0, 3, (200, 2)), rng.integers(0, 2, 200)
    for make in (
        lambda: FuzzyNaiveBayes([Partition.three(f"x{i}", ("l", "m", "h"), (0.5, 1.0, 2.0, 2.5)) for i in range(2)]),
        lambda: GaussianNaiveBayes(2),
    ):
        grown, whole = make().fit(X[:100], y[:100]), make().fit(X, y)
        first = grown.predict_proba(X)
        grown.partial_fit(X[100:], y[100:])
        # the counts of two chunks are those of all but for the order of their sums: each of 200 terms is off
        # by at most 200 eps relative (4e-14), and a probability through log and exp by a few times that
        assert np.allclose(grown.predict_proba(X), whole.predict_proba(X), rtol=1e-12, atol=0)
        assert not np.allclose(first, whole.predict_proba(X), rtol=1e-6, atol=0)
        again = grown.fit(X[:100], y[:100]).predict_proba(X)  # a refit forgets the rest
        assert np.array_equal(again, first)
