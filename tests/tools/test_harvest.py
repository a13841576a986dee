"""Pass episodes from matches: how a pass ends (the rules, on a made-up cycle stream), and a real
self-play match's harvest: every declared pass, with what its passer weighed, in a Parquet file."""

import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import soccer.agent
from soccer.agent.paper_team import PassChoice
from soccer.tools.harvest import COLUMNS, PassLog, harvest, harvest_match, training_examples
from soccer.tools.parallel import Local
from soccer.tools.passing_experiment import PASS_TIMEOUT
from soccer.tools.tournament import Settings

NAMES = ("left_1", "left_2", "right_1", "right_2")
SIDES = np.array([0, 0, 1, 1])
CHOICE = PassChoice(("left_2",), ("right_1",), np.ones((1, 1, 5)), 0, np.array([[1.0, 0.5]]))


def cycle(time, touches=(), kicked=(), playmode="PlayOn"):
    k = np.zeros(4, bool)
    k[list(kicked)] = True
    return SimpleNamespace(game_time=time, touches=[(time, p) for p in touches], kicked=k, playmode=playmode)


def ends(*cycles) -> list[tuple[str, str, str]]:
    """(label, ended, first touch) of the passes of a stream in which left_1 passes in the first cycle."""
    teams = SimpleNamespace(intents={}, passes={})
    log = PassLog(NAMES, SIDES, teams)
    for k, c in enumerate(cycles):
        teams.intents, teams.passes = ({0: "pass"}, {0: CHOICE}) if k == 0 else ({}, {})
        log(c)
    return [(e["label"], e["ended"], e["first_touch"]) for e in log.episodes]


def test_a_pass_ends_at_the_first_touch_of_another_player():
    assert ends(cycle(1.0, kicked=[0]), cycle(1.2, touches=[0]), cycle(2.0, touches=[1])) == [
        ("SUCCESS", "mate", "left_2")
    ]
    assert ends(cycle(1.0, kicked=[0]), cycle(2.0, touches=[3])) == [("MISS", "opponent", "right_2")]


def test_a_pass_nobody_touches_is_a_miss_when_play_stops_or_time_runs_out():
    assert ends(cycle(1.0, kicked=[0]), cycle(3.0, playmode="KickIn_Right")) == [("MISS", "out of play", "")]
    late = 1.0 + PASS_TIMEOUT + 0.2
    assert ends(cycle(1.0, kicked=[0]), cycle(late - 0.4), cycle(late)) == [("MISS", "timeout", "")]
    assert ends(cycle(1.0, kicked=[0]), cycle(2.0)) == []  # still in flight when the stream ends: left out


def test_a_kick_the_world_did_not_carry_out_is_no_pass():
    assert ends(cycle(1.0), cycle(2.0, touches=[1])) == []


@pytest.mark.slow
def test_a_self_play_match_yields_every_declared_pass_with_what_its_passer_weighed():
    r = harvest_match(("random", 2, Settings(half=40.0).as_dict()))
    rows = r["rows"]
    passes = {row["pass"] for row in rows}
    assert r["passes"] == len(passes) >= 3
    for p in passes:
        mine = [row for row in rows if row["pass"] == p]
        assert sum(row["chosen"] for row in mine) == len({row["opponent"] for row in mine})  # one mate, each opponent
        assert len({(row["label"], row["ended"], row["time"], row["passer"]) for row in mine}) == 1
        row = mine[0]
        assert (row["label"] == "SUCCESS") == (row["ended"] == "mate")
        if row["ended"] in ("mate", "opponent"):
            assert row["first_touch"].split("_")[0] == (
                row["passer"].split("_")[0]
                if row["ended"] == "mate"
                else {"left": "right", "right": "left"}[row["passer"].split("_")[0]]
            )
        assert all(x["mate"].split("_")[0] == row["passer"].split("_")[0] for x in mine)
        assert all(0.3 < x["d_AB"] < 2.5 and x["d_AT"] >= 2.9 for x in mine)  # at the ball; PASS_MIN away


@pytest.mark.slow
def test_the_harvest_file(tmp_path):
    out = harvest(["random"], [2], Settings(half=20.0), tmp_path / "h.parquet", Local(1))
    table = pq.read_table(tmp_path / "h.parquet")
    assert tuple(table.column_names) == COLUMNS and table.num_rows == out["rows"]
    meta = json.loads(table.schema.metadata[b"soccer3d_harvest"])
    assert meta["settings"]["half"] == 20.0 and meta["seeds"] == [2] and "numpy" in meta["versions"]
    r = out["policies"]["random"]
    assert r["matches"] == 1 and sum(r["ended"].values()) == r["passes"]


def harvest_table(rows):
    import pyarrow as pa

    from soccer.tools.harvest import _schema

    full = [{c: None for c in COLUMNS} | r for r in rows]
    return pa.Table.from_pylist(full, schema=_schema())


def example(pass_, chosen, label, opponent=1.0):
    return {
        "pass": pass_,
        "chosen": chosen,
        "label": label,
        "d_AB": 0.5,
        "d_AT": 8.0,
        "d_AO": opponent,
        "theta": 0.2,
        "alpha": opponent,
    }


def test_the_training_examples_are_the_chosen_team_mate_against_each_opponent_seen():
    table = harvest_table(
        [
            example(0, True, "SUCCESS", 3.0),
            example(0, True, "SUCCESS", 4.0),  # the same pass, a second opponent
            example(0, False, "SUCCESS", 5.0),  # a team-mate not chosen
            example(1, True, "MISS", float("nan")),  # no opponent in sight: left out
            example(2, True, "MISS", 6.0),
        ]
    )
    X, y = training_examples(table)
    assert X.shape == (3, 5) and X[:, 2].tolist() == [3.0, 4.0, 6.0] and y.tolist() == ["SUCCESS", "SUCCESS", "MISS"]


def test_soccer_train_writes_the_match_models_and_refuses_what_is_no_harvest(tmp_path, capsys):
    import pyarrow.parquet as pq

    from decision.naive_bayes import NaiveBayes
    from soccer.tools.cli import main

    rng = np.random.default_rng(0)
    rows = [example(k, True, "SUCCESS" if d > 6 else "MISS", d) for k, d in enumerate(rng.uniform(1.0, 12.0, 120))]
    pq.write_table(harvest_table(rows), tmp_path / "h.parquet")
    assert main(["train", "--episodes", str(tmp_path / "h.parquet"), "--models", str(tmp_path / "m"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["examples"] == 120 and sum(out["outcomes"].values()) == 120
    for name in ("fnb_match", "gnb_match", "fnb_match_learned"):
        model = NaiveBayes.load((tmp_path / "m" / f"{name}.json").read_text())
        near, far = model.predict_proba(np.array([[0.5, 8.0, 2.0, 0.2, 2.0], [0.5, 8.0, 11.0, 0.2, 11.0]]))
        assert list(model.classes_) == ["MISS", "SUCCESS"] and far[1] > 0.5 > near[1], name  # far is safe
    (tmp_path / "other.parquet").write_bytes(b"not parquet")
    assert main(["train", "--episodes", str(tmp_path / "other.parquet"), "--models", str(tmp_path / "n")]) == 2
    assert "cannot read the episodes" in capsys.readouterr().err
    assert not (tmp_path / "n").exists()


SHIPPED = Path(soccer.agent.__file__).parent / "data"

TRAIN = """
import json, sys
import pyarrow.parquet as pq
from decision.naive_bayes import FuzzyNaiveBayes, GaussianNaiveBayes, NaiveBayes
from soccer.agent.passing import HAND_PARTITIONS, LANE_PARTITIONS
from soccer.tools.harvest import training_examples
out = {}
for suffix, partitions in (("", HAND_PARTITIONS), ("_lanes", HAND_PARTITIONS + LANE_PARTITIONS)):
    X, y = training_examples(pq.read_table(sys.argv[1]), lanes=bool(suffix))
    learned = NaiveBayes.load(open(sys.argv[2].replace(".json", suffix + ".json")).read()).partitions
    out.update({"examples": len(X), "outcomes": sorted(set(y)),
        "fnb_match" + suffix: FuzzyNaiveBayes(partitions).fit(X, y).to_json(),
        "gnb_match" + suffix: GaussianNaiveBayes(len(partitions)).fit(X, y).to_json(),
        "fnb_match_learned" + suffix: FuzzyNaiveBayes(learned).fit(X, y).to_json()})
print(json.dumps(out))
"""

REPLAY = """
import json, sys
import pyarrow.parquet as pq
from soccer.tools.harvest import harvest_match
meta = json.loads(pq.read_schema(sys.argv[1]).metadata[b"soccer3d_harvest"])
print(json.dumps(harvest_match(("random", 100, meta["settings"]))["rows"]))
"""


def portable(script, *args):
    """What `script` prints as JSON, run in the portable mode (as `soccer` and `make models` compute)."""
    done = subprocess.run(
        [sys.executable, "-m", "soccer.portable", sys.executable, "-c", script, *map(str, args)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_the_shipped_match_classifiers_are_the_training_on_the_shipped_harvest():
    """`make models` harvests 30 self-play matches (seeds 100-109) and trains on them: the shipped
    fnb_match and gnb_match are that training, to the byte, and fnb_match_learned is FNB on the shipped
    harvest with its own fuzzy sets (their search, 48 s, is `make models`' alone); the same for the
    models that weigh the lanes too (`_lanes`)."""
    harvest_file = SHIPPED / "match_passes.parquet"
    meta = json.loads(pq.read_schema(harvest_file).metadata[b"soccer3d_harvest"])
    assert meta["seeds"] == list(range(100, 110)) and meta["policies"] == ["random", "fnb", "gnb"]
    out = portable(TRAIN, harvest_file, SHIPPED / "fnb_match_learned.json")
    assert out["examples"] > 5000 and out["outcomes"] == ["MISS", "SUCCESS"]
    for name in ("fnb_match", "gnb_match", "fnb_match_learned"):
        for suffix in ("", "_lanes"):
            assert out[name + suffix] == (SHIPPED / f"{name}{suffix}.json").read_text(), name + suffix


@pytest.mark.slow
def test_a_shipped_harvest_match_plays_again_to_the_bit():
    """One of the 30 matches of the shipped harvest (random, seed 100), played again in the portable mode:
    the same rows."""
    harvest_file = SHIPPED / "match_passes.parquet"
    again = portable(REPLAY, harvest_file)
    mine = [r for r in pq.read_table(harvest_file).to_pylist() if r["policy"] == "random" and r["seed"] == 100]
    first = min(r["pass"] for r in mine)
    assert len(again) == len(mine) > 0
    for a, b in zip(again, mine):
        a["pass"] += first  # numbered across the harvest's matches
        assert all(a[k] == b[k] or (a[k] != a[k] and b[k] != b[k]) for k in COLUMNS), (a, b)  # NaN as NaN


def test_the_auc_is_the_mann_whitney_statistic_with_its_standard_error():
    from scipy.stats import mannwhitneyu
    from sklearn.metrics import roc_auc_score

    from soccer.tools.harvest import auc

    rng = np.random.default_rng(3)
    positive = rng.random(400) < 0.4
    score = rng.normal(0.0, 1.0, 400) + 0.8 * positive
    score[:40] = np.round(score[:40])  # ties, counted half
    a, se = auc(score, positive)
    assert a == pytest.approx(roc_auc_score(positive, score), abs=1e-12)
    assert a == pytest.approx(mannwhitneyu(score[positive], score[~positive]).statistic / (160 * 240), rel=0.05)
    # Hanley and McNeil's error: near the spread of the AUC over 300 independent samples of the same kind
    draws = []
    for _ in range(300):
        p = rng.random(400) < 0.4
        draws.append(auc(rng.normal(0.0, 1.0, 400) + 0.8 * p, p)[0])
    assert se == pytest.approx(np.std(draws), rel=0.2)
    with pytest.raises(ValueError, match="needs both outcomes"):
        auc(score, np.ones(400, bool))


def test_a_pass_is_scored_by_its_worst_opponent():
    from types import SimpleNamespace

    from soccer.tools.harvest import pass_scores

    table = harvest_table(
        [
            {**example(0, True, "SUCCESS", 3.0), "seed": 1, "policy": "fnb"},
            {**example(0, True, "SUCCESS", 9.0), "seed": 1, "policy": "fnb"},
            {**example(1, True, "MISS", 4.0), "seed": 1, "policy": "fnb"},
        ]
    )
    # a "model" whose P(SUCCESS) is d_AO / 10
    model = SimpleNamespace(
        n_features=5,
        classes_=np.array(["MISS", "SUCCESS"]),
        predict_proba=lambda X: np.column_stack([1 - X[:, 2] / 10, X[:, 2] / 10]),
    )
    score, success = pass_scores(model, table)
    assert score.tolist() == pytest.approx([0.3, 0.4]) and success.tolist() == [True, False]


def test_the_match_classifiers_play_at_their_own_threshold():
    """E3's classifiers (90 % of their training passes arrive) pass at the paper's 0.8; those trained on
    match passes (69 % arrive) at the score above which 80 % of the harvest's passes arrived."""
    from soccer.agent.paper_team import PASS_THRESHOLD
    from soccer.tools.match import MATCH_PASS_THRESHOLD, make_policy

    rng = np.random.default_rng(0)
    assert {n: make_policy(n, rng).pass_threshold for n in ("fnb", "gnb", "fnb_match", "gnb_match")} == {
        "fnb": PASS_THRESHOLD,
        "gnb": PASS_THRESHOLD,
        "fnb_match": MATCH_PASS_THRESHOLD,
        "gnb_match": MATCH_PASS_THRESHOLD,
    }
    drawn = make_policy("random@fnb_match", rng)  # fnb_match's when, a random whom
    assert (drawn.pass_threshold, drawn.receiver) == (MATCH_PASS_THRESHOLD, "random")
    assert drawn.classifier.to_json() == make_policy("fnb_match", rng).classifier.to_json()
    assert drawn.classifier.to_json() != make_policy("fnb", rng).classifier.to_json()
    shipped = pq.read_table(SHIPPED / "match_passes.parquet")
    _, y = training_examples(shipped)
    assert abs(np.mean(y == "SUCCESS") - 0.69) < 0.02  # the base rate the comment names


def test_the_match_threshold_is_the_least_score_at_which_four_in_five_harvested_passes_arrived():
    """MATCH_PASS_THRESHOLD, by the rule its comment names: `fnb_match`'s kind of classifier, trained on four
    fifths of the shipped harvest's seeds and scoring the passes of the other fifth (five folds by pairs of
    seeds), finds that of the passes it scores at the threshold or more at least 80 % arrived, and of those
    at 0.05 less, fewer."""
    import pyarrow.compute as pc

    from decision.naive_bayes import FuzzyNaiveBayes
    from soccer.agent.passing import HAND_PARTITIONS
    from soccer.tools.harvest import pass_scores
    from soccer.tools.match import MATCH_PASS_THRESHOLD
    from soccer.tools.passing_experiment import CLASSES

    shipped = pq.read_table(SHIPPED / "match_passes.parquet")
    seeds = sorted(set(shipped["seed"].to_pylist()))
    scores, arrived = [], []
    for fold in range(0, len(seeds), 2):
        held = pc.is_in(shipped["seed"], pa.array(seeds[fold : fold + 2]))
        X, y = training_examples(shipped.filter(pc.invert(held)))
        model = FuzzyNaiveBayes(HAND_PARTITIONS).partial_fit(X, y, classes=CLASSES)
        s, ok = pass_scores(model, shipped.filter(held))
        scores, arrived = scores + list(s), arrived + list(ok)
    scores, arrived = np.array(scores), np.array(arrived, bool)
    assert arrived[scores >= MATCH_PASS_THRESHOLD].mean() >= 0.8
    assert arrived[scores >= MATCH_PASS_THRESHOLD - 0.05].mean() < 0.8
