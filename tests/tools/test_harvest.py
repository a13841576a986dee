"""Pass episodes from matches: how a pass ends (the rules, on a made-up cycle stream), and a real
self-play match's harvest: every declared pass, with what its passer weighed, in a Parquet file."""

import json
from types import SimpleNamespace

import numpy as np
import pyarrow.parquet as pq
import pytest

from soccer.agent.paper_team import PassChoice
from soccer.tools.harvest import COLUMNS, PassLog, harvest, harvest_match
from soccer.tools.parallel import Local
from soccer.tools.passing_experiment import PASS_TIMEOUT
from soccer.tools.tournament import Settings

NAMES = ("left_1", "left_2", "right_1", "right_2")
SIDES = np.array([0, 0, 1, 1])
CHOICE = PassChoice(("left_2",), ("right_1",), np.ones((1, 1, 5)), 0)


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
