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
from decision.naive_bayes import FuzzyNaiveBayes, GaussianNaiveBayes, NaiveBayes
from soccer.agent.passing import FEATURES
from soccer.sim.config import GameConfig
from soccer.tools.cli import main
from soccer.tools.passing_experiment import CLASSES, _marking, evaluate, paired_difference, wilson

SHIPPED = Path(soccer.agent.__file__).parent / "data"
EPISODES = SHIPPED / "e3_training.parquet"  # seed 0's 1,000 training episodes, what `make models` plays and trains on
N_TRAIN, N_TEST = 1000, 50
REPLAYED = range(0, N_TRAIN, 10)  # the training episodes played again here: every tenth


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
    """E3 of seed 0 as `make models` trains it, on its 1,000 shipped training episodes, with 50 test
    episodes: run as `soccer` runs, in the portable mode (the command restarts itself in it), as `make
    models` does."""
    models = tmp_path_factory.mktemp("e3")
    argv = ["experiment", "passing", "--episodes", EPISODES, "--test", N_TEST, "--seed", 0, "--workers", 2]
    return soccer_json([*map(str, argv), "--json", "--models", str(models)]), models


REPLAY = """
import json, sys
from soccer.tools.parallel import parallel_map
from soccer.tools.passing_experiment import _training_chunk
indices = [int(i) for i in sys.argv[1:]]
chunks = [indices[k::4] for k in range(4)]
out = {i: o for c, r in zip(chunks, parallel_map(_training_chunk, [(0, c) for c in chunks], 2)) for i, o in zip(c, r)}
print(json.dumps({i: [list(map(float, o.features)), o.label] for i, o in out.items()}))
"""


@pytest.fixture(scope="module")
def replayed():
    """Every tenth of seed 0's training episodes played again, in the portable mode: {index: (features, label)}."""
    done = subprocess.run(
        [sys.executable, "-m", "soccer.portable", sys.executable, "-c", REPLAY, *map(str, REPLAYED)],
        capture_output=True,
        text=True,
        check=True,
        timeout=1800,
    )
    return {int(i): (np.array(f), label) for i, (f, label) in json.loads(done.stdout).items()}


@pytest.mark.slow
def test_e3_table_5(e3):
    r, _ = e3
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


def test_the_shipped_training_episodes():
    table = pq.read_table(EPISODES)
    assert table.column_names == [*FEATURES, "label"] and table.num_rows == N_TRAIN
    assert set(table.column("label").to_pylist()) == set(CLASSES)
    d_ab, alpha = table.column("d_AB").to_numpy(), table.column("alpha").to_numpy()
    # placed in [kick reach, 2] m; the passer sees it through its own and the ball's estimates, whose
    # errors (E2's KFSF: mean 0.03 m, sd 0.03 m) stay within 0.1 m, 3 sd, bar a few
    bodies = GameConfig().bodies
    contact = bodies.agent_radius + bodies.ball_radius
    assert d_ab.min() > contact - 0.1 and np.quantile(d_ab, 0.01) > bodies.kick_reach - 0.1 and d_ab.max() < 2.1
    assert alpha.max() < math.pi / 6 + 0.2


@pytest.mark.slow
def test_models_trained_on_saved_episodes(e3):
    r, models = e3
    y = pq.read_table(EPISODES).column("label").to_pylist()
    assert np.mean(np.array(y) == "SUCCESS") == pytest.approx(r["train_success_share"])
    assert sorted(p.name for p in models.iterdir()) == ["fnb.json", "fnb_learned.json", "gnb.json"]
    fnb = NaiveBayes.load((models / "fnb.json").read_text())
    assert isinstance(fnb, FuzzyNaiveBayes) and fnb.n_examples_ == N_TRAIN
    learned = NaiveBayes.load((models / "fnb_learned.json").read_text())
    assert [p.as_dict() for p in learned.partitions] == r["learned_partitions"]


@pytest.mark.slow
def test_saved_episodes_train_the_models_of_the_run_that_saved_them(tmp_path):
    first, again = tmp_path / "first", tmp_path / "again"
    episodes = tmp_path / "episodes.parquet"
    argv = ["experiment", "passing", "--test", "1", "--workers", "1", "--json"]
    run_json([*argv, "--train", "10", "--save-episodes", str(episodes), "--models", str(first)])
    assert pq.read_table(episodes).num_rows == 10
    run_json([*argv, "--episodes", str(episodes), "--models", str(again)])
    for name in ("fnb", "gnb", "fnb_learned"):
        assert (again / f"{name}.json").read_text() == (first / f"{name}.json").read_text()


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


@pytest.mark.slow
@pytest.mark.locked
def test_the_shipped_classifiers_are_what_make_models_trains(e3, replayed):
    """soccer/agent/data holds the models the agents play with and the 1,000 training episodes of seed 0
    they were trained on (both written by `make models`): the episodes train those models, to the byte,
    and every tenth episode played again is its shipped row, to the bit, on the locked versions (in the
    portable mode, which `soccer` computes in: on any x86-64 CPU). `make models` plays all 1,000."""
    _, models = e3
    for name in ("fnb", "gnb", "fnb_learned"):
        assert (models / f"{name}.json").read_text() == (SHIPPED / f"{name}.json").read_text(), name
    table = pq.read_table(EPISODES)
    X = np.column_stack([table.column(f).to_numpy() for f in FEATURES])
    y = table.column("label").to_pylist()
    for i, (features, label) in replayed.items():
        assert label == y[i] and np.array_equal(features, X[i]), i


@pytest.mark.slow
def test_the_shipped_classifiers_hold_the_statistics_of_this_world(replayed):
    """On any versions and CPU: a Gaussian Naive Bayes trained on 100 of seed 0's training episodes
    played again has the shipped one's success share and class means within 4 standard errors of their
    difference (taken as of two independent samples; the episodes are a subset of the shipped ones,
    which only makes it smaller)."""
    X = np.array([f for f, _ in replayed.values()])
    y = np.array([label for _, label in replayed.values()])
    new = GaussianNaiveBayes(len(FEATURES)).fit(X, y)
    old = NaiveBayes.load((SHIPPED / "gnb.json").read_text())
    assert list(new.classes_) == list(old.classes_) == list(CLASSES)
    n, m = old.class_count_.sum(), new.class_count_.sum()
    assert n == N_TRAIN and m == len(REPLAYED)
    p = old.class_count_[1] / n
    assert abs(new.class_count_[1] / m - p) <= 4 * math.sqrt(p * (1 - p) * (1 / n + 1 / m))
    se = np.sqrt(old.var_ / old.class_count_[:, None] + new.var_ / new.class_count_[:, None])
    assert np.all(np.abs(new.theta_ - old.theta_) <= 4 * se), (new.theta_, old.theta_, se)


def test_marking_opponents_stand_near_a_team_mate_inside_the_papers_region():
    rng = np.random.default_rng(3)
    for radius in (0.5, 4.0, 20.0):
        for _ in range(50):
            mates = np.column_stack([rng.uniform(-30.0, -10.0, 3), rng.uniform(10.0, 30.0, 3)])
            opp = _marking(mates, radius, rng)
            assert ((opp[:, 0] >= -30) & (opp[:, 0] <= -10) & (opp[:, 1] >= 10) & (opp[:, 1] <= 30)).all()
            assert (np.linalg.norm(opp[:, None] - mates[None], axis=2).min(axis=1) <= radius + 1e-12).all()


@pytest.mark.slow
def test_marking_opponents_make_the_random_receiver_fail_more_often():
    """The same 100 test episodes' team-mates (seed 0), the opponents placed by the paper and marking within
    2 m: about 74 % and 46 % of the random receiver's passes arrive (docs/passing.md, 200 episodes), a
    difference of about 5 standard errors of two rates of 100."""
    n = 100
    paper = evaluate({"random": None}, n, seed=0, workers=2)["random"]
    marked = evaluate({"random": None}, n, seed=0, workers=2, marking=2.0)["random"]
    se = math.sqrt(paper.mean() * (1 - paper.mean()) / n + marked.mean() * (1 - marked.mean()) / n)
    assert paper.mean() - marked.mean() > 2 * se


def test_a_marking_distance_out_of_range_is_a_one_line_error(capsys):
    with pytest.raises(SystemExit):
        main(["experiment", "passing", "--marking", "0", "--test", "1"])
    err = capsys.readouterr().err
    assert "--marking" in err and "0.5" in err and "Traceback" not in err
