"""Learned fuzzy sets: a variable that decides the label gets sets that fit it, one that is noise keeps
the sets it started with (the search's significance test)."""

import numpy as np

from decision.fuzzy import Partition
from decision.learning import learn_partitions


def test_the_informative_variable_is_learned_and_the_noise_is_left_alone():
    rng = np.random.default_rng(0)
    X = rng.uniform(0.0, 1.0, (400, 2))
    y = np.where(X[:, 0] > 0.8, "yes", "no")  # only x0 matters, at 0.8
    labels = ("low", "mid", "high")
    start = [Partition.three(f"x{i}", labels, (0.1, 0.2, 0.3, 0.4)) for i in range(2)]
    parts, loglik, record = learn_partitions(X, y, start, np.random.default_rng(1), passes=1)
    taken = {r["variable"]: r["taken"] for r in record}
    assert taken == {"x0": True, "x1": False}
    assert parts[1] == start[1] and parts[0] != start[0]
    assert [p.labels for p in parts] == [labels, labels]
    # the learned sets separate the classes: "high" holds (nearly) only the examples above 0.8
    high = parts[0].memberships(X[:, 0])[:, 2]
    assert high[y == "yes"].mean() > 0.5 > high[y == "no"].mean()
    assert np.isfinite(loglik) and loglik < 0
