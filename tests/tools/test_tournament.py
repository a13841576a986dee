"""`soccer tournament`: the round robin, its results file (resumable, never counting a match twice,
whatever stops it), the replay line of each row, and the ratings' statistics."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import soccer_process
from scipy import stats
from scipy.optimize import minimize

from soccer.tools.parallel import Local
from soccer.tools.tournament import (
    COLUMNS,
    PRIOR_SD,
    Settings,
    analyse,
    bradley_terry,
    parse_policies,
    parse_seeds,
    run_tournament,
    schedule,
)

SMALL = Settings(half=3.0, players=2)
# what differs between two plays of the same match: the time it took, and where it ran
UNEQUAL = ("wall_seconds", "versions")


def table(path: Path) -> dict:
    """The rows of a results file by match, without what differs between two plays of it."""
    rows = pq.read_table(path).to_pylist()
    keys = [(r["left_policy"], r["right_policy"], r["seed"]) for r in rows]
    assert len(set(keys)) == len(keys), "a match is counted twice"
    return {k: {c: v for c, v in r.items() if c not in UNEQUAL} for k, r in zip(keys, rows)}


# ---------------------------------------------------------------------- the schedule and its input
def test_every_ordered_pair_plays_every_seed_on_both_sides():
    s = schedule(["a", "b", "c"], [4, 5])
    assert len(s) == 12 and len(set(s)) == 12
    assert all((b, a, seed) in s for a, b, seed in s)  # each pairing on both sides of the same seeds
    assert [x[2] for x in s] == [4] * 6 + [5] * 6  # seed by seed: a stopped run covers the pairings evenly


@pytest.mark.parametrize(
    "text, message",
    [("0", "holds no seed"), ("5:5", "holds no seed"), ("x", r"N \(seeds 0 \.\. N-1\) or A:B"), ("-3:2", "seed")],
)
def test_bad_seeds_are_refused_by_name(text, message):
    with pytest.raises(ValueError, match=message):
        parse_seeds(text)


def test_seed_ranges():
    assert parse_seeds("3") == [0, 1, 2] and parse_seeds("7:10") == [7, 8, 9]


@pytest.mark.parametrize(
    "text, message",
    [
        ("fnb", "at least 2 policies"),
        ("fnb,fnb", "twice"),
        ("fnb,nope", "FILE.py:Class"),
        ("fnb,x.py:C", "no such file"),
        ("fnb,random@nope", "random@NAME passes when NAME would, one of fnb, gnb"),
        ("fnb,chaser@fnb", "random@NAME or FILE.py:Class"),
    ],
)
def test_bad_policies_are_refused_before_any_match(text, message):
    with pytest.raises(ValueError, match=message):
        parse_policies(text)


def test_settings_refuse_what_the_game_refuses():
    with pytest.raises(ValueError, match="half"):
        Settings(half=0)
    with pytest.raises(ValueError, match="players"):
        Settings(players=12)
    with pytest.raises(ValueError, match="ball_mass"):
        Settings(ball_mass=5.0)


# ---------------------------------------------------------------------- the ratings
def _objective(theta, left, right, s, w):
    d = theta[left] - theta[right]
    return -(w * (s * -np.logaddexp(0, -d) + (1 - s) * -np.logaddexp(0, d))).sum() + (theta**2).sum() / (
        2 * PRIOR_SD**2
    )


def test_bradley_terry_is_the_maximum_of_its_objective():
    """Newton's answer against a general optimiser (scipy's BFGS) on the same objective, with draws and weights."""
    rng = np.random.default_rng(3)
    n, m = 4, 60
    left, right = rng.integers(0, n, m), rng.integers(0, n, m)
    keep = left != right
    left, right = left[keep], right[keep]
    s = rng.choice([0.0, 0.5, 1.0], len(left))
    w = rng.integers(0, 3, len(left)).astype(float)
    ours = bradley_terry(left, right, s, w, n)
    oracle = minimize(_objective, np.zeros(n), args=(left, right, s, w), method="BFGS", options={"gtol": 1e-10}).x
    np.testing.assert_allclose(ours, oracle - oracle.mean(), atol=1e-6)
    assert abs(ours.sum()) < 1e-12


def test_bradley_terry_recovers_known_strengths_within_their_standard_errors():
    """Matches drawn from strengths (1, 0, -1) logits: each fitted strength lies within 3 standard errors
    (from the inverse of the objective's Hessian) of the truth."""
    rng = np.random.default_rng(7)
    truth = np.array([1.0, 0.0, -1.0])
    pairs = np.array([(a, b) for a in range(3) for b in range(3) if a != b] * 300)
    left, right = pairs[:, 0], pairs[:, 1]
    p = 1 / (1 + np.exp(-(truth[left] - truth[right])))
    s = (rng.random(len(p)) < p).astype(float)
    est = bradley_terry(left, right, s, np.ones(len(s)), 3)
    A = np.zeros((len(s), 3))
    A[np.arange(len(s)), left], A[np.arange(len(s)), right] = 1, -1
    q = 1 / (1 + np.exp(-(A @ est)))
    cov = np.linalg.inv((A.T * (q * (1 - q))) @ A + np.eye(3) / PRIOR_SD**2)
    # the strengths are centred: compare the differences to the first, whose variances the Hessian gives
    for k in (1, 2):
        var = cov[0, 0] + cov[k, k] - 2 * cov[0, k]
        assert abs((est[0] - est[k]) - (truth[0] - truth[k])) < 3 * np.sqrt(var)


def _rows(results):
    """Rows of a results table from (left, right, seed, left goals, right goals, passes tried, completed)."""
    return [
        {
            "left_policy": a,
            "right_policy": b,
            "seed": s,
            "left_goals": gl,
            "right_goals": gr,
            "left_shots": gl,  # a shot for every goal
            "right_shots": gr,
            "left_passes_tried": t,
            "left_passes_completed": c,
            "right_passes_tried": t,
            "right_passes_completed": c,
        }
        for a, b, s, gl, gr, t, c in results
    ]


def test_the_analysis_counts_draws_as_half_and_orders_the_stronger_first():
    rows = _rows(
        [("a", "b", s, 2, 0, 10, 5) for s in range(8)]
        + [("b", "a", s, 0, 1, 10, 5) for s in range(8)]
        + [("a", "c", s, 0, 0, 4, 1) for s in range(8)]
        + [("c", "a", s, 0, 0, 4, 1) for s in range(8)]
    )
    out = analyse(rows, ["a", "b", "c"])
    r = out["ratings"]
    assert r["a"]["won"] == 16 and r["a"]["drawn"] == 16 and r["b"]["lost"] == 16
    assert r["a"]["elo"] > r["c"]["elo"] > r["b"]["elo"]
    for p in r.values():
        assert p["ci"][0] <= p["elo"] <= p["ci"][1]
    ab = next(q for q in out["pairings"] if {q["a"], q["b"]} == {"a", "b"})
    assert ab["goal_difference"] == 1.5 and ab["ci"] == [1.5, 1.5]  # the same every seed: no spread
    assert out["passing"]["c"]["completion"] == 0.25 and out["passing"]["c"]["tried"] == 64


def test_goals_and_shots_are_counted_per_side_of_a_pairing_and_goals_a_match_get_a_t_interval():
    """Goals, shots and the matches each side shot in are A's and B's whichever side they played; goals a
    match is the mean of each seed's mean over its two sides, with scipy's 95 % t interval over seeds."""
    rng = np.random.default_rng(5)
    rows, per_seed = [], []
    for s in range(6):
        g = rng.integers(0, 4, 4)  # a's and b's goals with a on the left, then on the right
        rows += _rows([("a", "b", s, g[0], g[1], 5, 3), ("b", "a", s, g[3], g[2], 5, 3)])
        per_seed.append((g.sum()) / 2)
    rows[0]["left_shots"] = rows[0]["left_goals"] + 3  # three shots of a's that missed, seed 0, on the left
    rows[1]["left_shots"] = 0  # b did not shoot, seed 0, on the left (whatever it scored)
    q = analyse(rows, ["a", "b"])["pairings"][0]
    goals = [sum(r["left_goals"] if r["left_policy"] == p else r["right_goals"] for r in rows) for p in "ab"]
    assert q["goals"] == goals
    assert q["shots"] == [goals[0] + 3, goals[1] - rows[1]["left_goals"]]
    a_shot = [r["left_shots"] if r["left_policy"] == "a" else r["right_shots"] for r in rows]
    b_shot = [r["right_shots"] if r["left_policy"] == "a" else r["left_shots"] for r in rows]
    assert q["matches_with_a_shot"] == [sum(v > 0 for v in a_shot), sum(v > 0 for v in b_shot)]
    lo, hi = stats.t.interval(0.95, len(per_seed) - 1, np.mean(per_seed), stats.sem(per_seed))
    assert q["goals_per_match"] == pytest.approx(np.mean(per_seed))
    assert q["goals_per_match_ci"] == pytest.approx([lo, hi])


def test_intervals_narrow_with_more_seeds():
    rng = np.random.default_rng(1)

    def rows(seeds):
        out = []
        for s in range(seeds):
            g = rng.poisson([1.2, 0.8])
            out += [("a", "b", s, int(g[0]), int(g[1]), 10, int(rng.integers(3, 8)))]
            g = rng.poisson([0.8, 1.2])
            out += [("b", "a", s, int(g[0]), int(g[1]), 10, int(rng.integers(3, 8)))]
        return _rows(out)

    few, many = analyse(rows(8), ["a", "b"]), analyse(rows(128), ["a", "b"])
    width = lambda r: r["ci"][1] - r["ci"][0]  # noqa: E731
    assert width(many["ratings"]["a"]) < width(few["ratings"]["a"]) / 2
    assert width(many["pairings"][0]) < width(few["pairings"][0]) / 2
    assert width(many["passing"]["a"]) < width(few["passing"]["a"]) / 2


# ---------------------------------------------------------------------- a tournament, stopped and resumed
def test_a_tournament_writes_one_row_per_match_and_a_resumed_one_plays_only_the_missing(tmp_path):
    out = tmp_path / "t"
    first = run_tournament(["chaser", "random"], [0, 1], SMALL, out, Local(2), progress=False)
    assert first["rows"] == first["matches"] == 4 and first["played_now"] == 4 and not first["failures"]
    rows = pq.read_table(out / "results.parquet").to_pylist()
    assert set(COLUMNS) <= set(rows[0]) and len(rows) == 4
    config = json.loads(rows[0]["config"])
    assert config["half"] == 3.0 and config["players"] == 2 and "field_length" in config
    html = (out / "report.html").read_text()
    assert "soccer match --seed" in html and "chaser" in html
    full = table(out / "results.parquet")
    # lose a row, as if its match had not finished: a second run plays it alone and the table is the same
    import pyarrow as pa

    pq.write_table(pa.Table.from_pylist(rows[:3]), out / "results.parquet")
    again = run_tournament(["chaser", "random"], [0, 1], SMALL, out, Local(2), progress=False)
    assert again["played_now"] == 1 and again["rows"] == 4
    assert table(out / "results.parquet") == full
    # more seeds: only the new ones play
    more = run_tournament(["chaser", "random"], [0, 1, 2], SMALL, out, Local(2), progress=False)
    assert more["played_now"] == 2 and more["rows"] == 6


def test_another_tournament_in_the_same_folder_is_refused(tmp_path):
    run_tournament(["chaser", "random"], [0], SMALL, tmp_path, Local(1), progress=False)
    with pytest.raises(ValueError, match="other settings .*half 3.0 there, 4.0 now"):
        run_tournament(["chaser", "random"], [0], Settings(half=4.0, players=2), tmp_path, Local(1), progress=False)


def test_a_row_replays_as_the_same_match(tmp_path):
    """The report's `soccer match` line of a row plays the same game: the same score, shots and passes."""
    run_tournament(["fnb", "chaser"], [3], Settings(half=4.0, players=3), tmp_path, Local(1), progress=False)
    row = next(r for r in pq.read_table(tmp_path / "results.parquet").to_pylist() if r["left_policy"] == "fnb")
    words = row["replay"].split()
    assert words[:2] == ["soccer", "match"]
    done = subprocess.run(
        [sys.executable, "-m", "soccer", "--native", *words[1:], "--quiet", "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    match = json.loads(done.stdout)
    assert match["score"] == [row["left_goals"], row["right_goals"]]
    assert match["shots"] == [row["left_shots"], row["right_shots"]]
    assert match["passes_tried"] == [row["left_passes_tried"], row["right_passes_tried"]]
    assert match["localization_error_median"][0] == row["left_localization_error"]


def chasers_that(path: Path, fail: str) -> Path:
    """A policy file: the chasers, which one second into the game run the statement `fail`."""
    head = (
        "import os\nfrom soccer.agent.chaser import Chasers\n\n\nclass Team(Chasers):\n    def act(self, percepts):\n"
    )
    path.write_text(
        head + f"        if percepts.time > 1.0:\n            {fail}\n        return super().act(percepts)\n"
    )
    return path


def test_a_failing_policy_is_reported_not_written_and_tried_again_later(tmp_path):
    team = chasers_that(tmp_path / "team.py", 'raise RuntimeError("lost")')
    policies = ["chaser", f"{team}:Team"]
    out = run_tournament(policies, [0], SMALL, tmp_path / "t", Local(2), progress=False)
    assert out["rows"] == 0 and len(out["failures"]) == 2
    assert all("RuntimeError: lost" in f["failed"] for f in out["failures"])
    assert not (tmp_path / "t" / "results.parquet").exists()
    team.write_text("from soccer.agent.chaser import Chasers as Team\n")
    out = run_tournament(policies, [0], SMALL, tmp_path / "t", Local(2), progress=False)
    assert out["rows"] == 2 and out["played_now"] == 2 and not out["failures"]


@pytest.mark.slow
@pytest.mark.parametrize(
    "sig, code, workers", [(signal.SIGINT, 130, "2"), (signal.SIGTERM, 143, "2"), (signal.SIGINT, 130, "1")]
)
def test_a_stopped_tournament_keeps_every_finished_row(tmp_path, sig, code, workers):
    """On forked workers, or in the command's own process (one worker), where the signal lands in a match."""
    args = ["tournament", "--policies", "chaser,random", "--seeds", "4", "--half", "3", "--players", "2", "--quiet"]
    args += ["--workers", workers]
    proc = soccer_process([*args, "--out", tmp_path / "t"], tmp_path)
    deadline = time.monotonic() + 60
    while not (tmp_path / "t" / "results.parquet").exists() and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code and "Traceback" not in err.decode()
    kept = table(tmp_path / "t" / "results.parquet")
    assert 1 <= len(kept) < 8
    assert not list((tmp_path / "t").glob(".*partial"))
    rest = soccer_process([*args, "--out", tmp_path / "t", "--json"], tmp_path)
    stdout, _ = rest.communicate(timeout=120)
    result = json.loads(stdout)
    assert result["rows"] == 8 and result["played_now"] == 8 - len(kept)
    final = table(tmp_path / "t" / "results.parquet")
    assert all(final[k] == v for k, v in kept.items())


def test_a_match_that_kills_every_worker_it_gets_is_a_failure_and_the_rest_play(tmp_path):
    team = chasers_that(tmp_path / "crash.py", "os._exit(9)")  # as a segfault in a policy's C extension would
    out = run_tournament(["chaser", "random", f"{team}:Team"], [0], SMALL, tmp_path / "t", Local(2), progress=False)
    assert out["rows"] == 2 and len(out["failures"]) == 4
    assert all("exit code 9) on each of 3 attempts" in f["failed"] for f in out["failures"])
    assert len(out["retried"]) == 8  # each of the four started twice more


def test_pass_completion_differences_are_paired_over_the_seeds():
    """A completes 8 of 10 passes against B's 4 of 10 in every match, with a seed-to-seed wobble that both
    share: the difference is +40 points and its paired interval excludes 0; a policy that never passes has
    no difference."""
    rng = np.random.default_rng(2)
    rows = []
    for s in range(12):
        shared = int(rng.integers(0, 2))
        for a_left in (True, False):
            a = {"tried": 10, "completed": 8 - shared}
            b = {"tried": 10, "completed": 4 - shared}
            left, right = (("a", a), ("b", b)) if a_left else (("b", b), ("a", a))
            rows.append(
                {
                    "left_policy": left[0],
                    "right_policy": right[0],
                    "seed": s,
                    "left_goals": 0,
                    "right_goals": 0,
                    "left_shots": 0,
                    "right_shots": 0,
                    "left_passes_tried": left[1]["tried"],
                    "left_passes_completed": left[1]["completed"],
                    "right_passes_tried": right[1]["tried"],
                    "right_passes_completed": right[1]["completed"],
                }
            )
    for s in range(12):
        rows += _rows([("a", "c", s, 0, 0, 0, 0)])
    out = analyse(rows, ["a", "b", "c"])
    ab = next(q for q in out["pairings"] if (q["a"], q["b"]) == ("a", "b"))
    d = ab["pass_completion_difference"]
    want = out["passing"]["a"]["completion"] - out["passing"]["b"]["completion"]
    assert d["difference"] == pytest.approx(want) and abs(want - 0.4) < 0.05
    assert 0 < d["ci"][0] <= d["difference"] <= d["ci"][1]
    ac = next(q for q in out["pairings"] if {q["a"], q["b"]} == {"a", "c"})
    assert ac["pass_completion_difference"] is None  # c never passed
