"""E3 from the command line: Table 5, saved episodes and models, their reuse, and bad input."""

import contextlib
import io
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from scipy.stats import binom

import soccer.agent
from decision.naive_bayes import FuzzyNaiveBayes, NaiveBayes
from soccer.agent.passing import FEATURES
from soccer.tools.cli import main
from soccer.tools.passing_experiment import CLASSES, paired_difference, wilson

# the fixture trains on seed 0's 1,000 training episodes, what `make models` plays for the shipped classifiers
N_TRAIN, N_TEST = 1000, 50


def soccer_json(argv) -> dict:
    """`soccer ARGV` run as a program, in the portable mode (where models come out the same on any CPU):
    its JSON."""
    done = subprocess.run(
        [sys.executable, "-m", "soccer", *argv], capture_output=True, text=True, check=False, timeout=1800
    )
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["versions"]["cpu"]["portable"] is True
    return result


def run_json(argv):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(argv) == 0
    return json.loads(out.getvalue())


@pytest.fixture(scope="module")
def e3(tmp_path_factory):
    """E3 of seed 0 as `make models` trains it (1,000 training episodes), with 50 test episodes: run as
    `soccer` runs, in the portable mode (the command restarts itself in it), as `make models` does."""
    folder = tmp_path_factory.mktemp("e3")
    episodes, models = folder / "episodes.parquet", folder / "models"
    result = soccer_json(
        [
            "experiment",
            "passing",
            "--train",
            str(N_TRAIN),
            "--test",
            str(N_TEST),
            "--seed",
            "0",
            "--workers",
            "2",
            "--json",
            "--save-episodes",
            str(episodes),
            "--models",
            str(models),
        ]
    )
    return result, episodes, models


@pytest.mark.slow
def test_e3_table_5(e3):
    r, _, _ = e3
    assert r["n_train"] == N_TRAIN and r["n_test"] == N_TEST
    for s in ("fnb", "gnb", "fnb_learned", "random"):
        lo, hi = r[s]["ci"]
        assert lo <= r[s]["success"] <= hi and r[s]["success"] == 100 * r[s]["wins"] / N_TEST
    assert (r["fnb"]["paper"], r["gnb"]["paper"], r["random"]["paper"]) == (80.8, 79.6, 56.6)
    # about 87 % (docs/passing.md's 500 test episodes): 68 % is 4 standard errors (4.8 points at n = 50) below
    assert r["fnb"]["success"] >= 68 and r["gnb"]["success"] >= 68
    # the random receiver clearly below: the paired 95 % interval of the difference excludes 0
    assert r["differences"]["fnb-random"]["ci"][0] > 0 and r["differences"]["gnb-random"]["ci"][0] > 0
    # the learned fuzzy sets are not worse than the hand-set ones (at 95 %, paired)
    assert r["differences"]["fnb_learned-fnb"]["ci"][1] >= 0


@pytest.mark.slow
def test_saved_episodes_and_models(e3):
    r, episodes, models = e3
    table = pq.read_table(episodes)
    assert table.column_names == [*FEATURES, "label"] and table.num_rows == N_TRAIN
    assert set(table.column("label").to_pylist()) == set(CLASSES)
    share = np.mean(np.array(table.column("label").to_pylist()) == "SUCCESS")
    assert share == pytest.approx(r["train_success_share"])
    d_ab, alpha = table.column("d_AB").to_numpy(), table.column("alpha").to_numpy()
    assert d_ab.min() > 0.3 and d_ab.max() < 2.3  # placed in [kick reach, 2] m, seen with noise
    assert alpha.max() < math.pi / 6 + 0.2
    assert sorted(p.name for p in models.iterdir()) == ["fnb.json", "fnb_learned.json", "gnb.json"]
    fnb = NaiveBayes.load((models / "fnb.json").read_text())
    assert isinstance(fnb, FuzzyNaiveBayes) and fnb.n_examples_ == N_TRAIN
    learned = NaiveBayes.load((models / "fnb_learned.json").read_text())
    assert [p.as_dict() for p in learned.partitions] == r["learned_partitions"]


@pytest.mark.slow
def test_training_on_saved_episodes_gives_the_same_models(e3, tmp_path):
    _, episodes, models = e3
    # in the fixture's mode: a model's last digits depend on the code numpy runs (the portable mode's point)
    again = soccer_json(
        [
            "experiment",
            "passing",
            "--episodes",
            str(episodes),
            "--test",
            "2",
            "--workers",
            "1",
            "--json",
            "--models",
            str(tmp_path),
        ]
    )
    assert again["n_train"] == N_TRAIN and again["n_test"] == 2
    for name in ("fnb", "gnb", "fnb_learned"):
        assert (tmp_path / f"{name}.json").read_text() == (models / f"{name}.json").read_text()


def test_bad_episode_files_are_one_line_errors(tmp_path, capsys):
    text = tmp_path / "text.parquet"
    text.write_text("not parquet")
    assert main(["experiment", "passing", "--episodes", str(text), "--test", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is not a Parquet file of training episodes" in err
    partial = tmp_path / "partial.parquet"
    pq.write_table(pa.table({"d_AB": [1.0], "label": ["MISS"]}), partial)
    assert main(["experiment", "passing", "--episodes", str(partial), "--test", "1"]) == 2
    assert "lacks the columns ['d_AT', 'd_AO', 'theta', 'alpha']" in capsys.readouterr().err
    labels = tmp_path / "labels.parquet"
    pq.write_table(pa.table({**{f: [1.0] for f in FEATURES}, "label": ["GOAL"]}), labels)
    assert main(["experiment", "passing", "--episodes", str(labels), "--test", "1"]) == 2
    assert "labels must be ('MISS', 'SUCCESS'), got ['GOAL']" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["experiment", "passing", "--train", "5"])
    assert "--train must be in [10, 1e+06], got 5" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["labels.parquet", "partial.parquet", "text.parquet"]


def test_wilson_interval_by_hand_and_its_coverage():
    assert wilson(8, 10) == pytest.approx([0.4901624, 0.9433178], abs=1e-7)
    assert wilson(0, 20)[0] == pytest.approx(0.0, abs=1e-15) and wilson(20, 20)[1] == pytest.approx(1.0)
    # the exact coverage of the 95 % interval over all outcomes of n = 150 trials
    for p in (0.55, 0.8, 0.87):
        k = np.arange(151)
        covered = np.array([lo <= p <= hi for lo, hi in (wilson(int(i), 150) for i in k)])
        assert binom.pmf(k, 150, p)[covered].sum() >= 0.93


def test_paired_difference():
    a = np.array([1, 1, 0, 1, 0, 1, 1, 1], bool)
    b = np.array([1, 0, 0, 1, 0, 0, 1, 1], bool)
    d = a.astype(float) - b
    r = paired_difference(a, b)
    half = 1.959963984540054 * d.std(ddof=1) / math.sqrt(8)
    assert r["difference"] == pytest.approx(25.0) and r["ci"] == pytest.approx(
        [100 * (0.25 - half), 100 * (0.25 + half)]
    )
    assert paired_difference(a, a) == {"difference": 0.0, "ci": [0.0, 0.0]}


SHIPPED = Path(soccer.agent.__file__).parent / "data"


@pytest.mark.slow
@pytest.mark.locked
def test_the_shipped_classifiers_are_what_make_models_trains(e3):
    """soccer/agent/data holds the models the agents play with, not the episodes: playing E3's 1,000
    training episodes of seed 0 again (what `make models` runs) gives those models, to the byte, on the
    locked versions (in the portable mode, which `soccer` computes in: on any x86-64 CPU)."""
    _, _, models = e3
    for name in ("fnb", "gnb", "fnb_learned"):
        assert (models / f"{name}.json").read_text() == (SHIPPED / f"{name}.json").read_text(), name


@pytest.mark.slow
def test_the_shipped_classifiers_hold_the_statistics_of_this_world(e3):
    """On any versions and CPU: a Gaussian Naive Bayes trained again on seed 0's 1,000 episodes has the
    shipped one's class counts and class means within 4 standard errors of their difference (taken as
    of two independent samples; the episodes share their placements, which only makes it smaller)."""
    _, _, models = e3
    new, old = (NaiveBayes.load((d / "gnb.json").read_text()) for d in (models, SHIPPED))
    assert list(new.classes_) == list(old.classes_) == list(CLASSES)
    n = old.class_count_.sum()
    assert new.class_count_.sum() == n == N_TRAIN
    p = old.class_count_[1] / n
    assert abs(new.class_count_[1] - old.class_count_[1]) <= 4 * math.sqrt(2 * n * p * (1 - p))
    se = np.sqrt(old.var_ / old.class_count_[:, None] + new.var_ / new.class_count_[:, None])
    assert np.all(np.abs(new.theta_ - old.theta_) <= 4 * se), (new.theta_, old.theta_, se)
