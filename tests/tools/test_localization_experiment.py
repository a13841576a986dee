"""E2 from the command line, a match's localization and its rerun recording."""

import collections
import contextlib
import io
import json
import signal
import time

import numpy as np
import pytest
from conftest import soccer_process
from rerun.chunk import RrdReader

from soccer.tools.cli import main
from soccer.tools.trajectory import read_log

VARIANTS = ("mcl", "random", "closest", "average", "kfsf")


@pytest.fixture(scope="module")
def e2(tmp_path_factory):
    rrd = tmp_path_factory.mktemp("e2") / "e2.rrd"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["experiment", "localization", "--json", "--seeds", "5", "--rrd", str(rrd)]) == 0
    return json.loads(out.getvalue()), rrd


@pytest.mark.slow
def test_e2_reproduces_table_4_and_its_ordering(e2):
    r, _ = e2
    assert r["seeds"] == [0, 1, 2, 3, 4]
    for v in VARIANTS:
        for axis in ("x", "y", "abs"):
            assert set(r[v][axis]) == {"min", "max", "mean", "std"}
        assert len(r[v]["seed_means"]) == 5  # each seed's mean absolute error, for intervals over seeds
        assert min(r[v]["seed_means"]) <= r[v]["abs"]["mean"] <= max(r[v]["seed_means"])
    mean = {v: r[v]["abs"]["mean"] for v in VARIANTS}
    assert mean["kfsf"] <= 0.05  # the paper: 0.033
    # the paper's ordering, judged over the seeds, paired (the same percepts): KFSF < Average < Closest by
    # more than 2 standard errors of the paired difference; Closest and Random are close (the paper's
    # 0.079 and 0.142; here 0.0027 m apart, sd 0.0027 m over 40 seeds: 2.2 standard errors at 5 seeds), so
    # Closest must be no worse than Random by 2 standard errors
    seeds = {v: np.array(r[v]["seed_means"]) for v in VARIANTS}
    for better, worse, margin in (("kfsf", "average", 2), ("average", "closest", 2), ("closest", "random", -2)):
        d = seeds[worse] - seeds[better]
        assert d.mean() > margin * d.std(ddof=1) / np.sqrt(len(d)), (better, worse, d)
    assert r["paper"]["table_4"]["kfsf"]["mean"] == 0.033


@pytest.mark.slow
def test_e2_kidnap_recovery(e2):
    r, _ = e2
    rec = r["kidnap_recovery_percepts"]
    assert set(rec) == set(VARIANTS)
    assert rec["kfsf"]["median"] <= 5
    assert rec["mcl"]["median"] is None  # plain MCL cannot recover from an unflagged kidnap


def recorded(path):
    """entity -> its temporal rows of the recording: [(sim_time, game_time or None, {component: value})]."""
    out = collections.defaultdict(list)
    for chunk in RrdReader(str(path)).stream().to_chunks():
        batch = chunk.to_record_batch()
        if "sim_time" not in batch.schema.names:
            continue  # static
        rows = batch.to_pylist()
        for row in rows:
            t = row.pop("sim_time").total_seconds()
            g = row.pop("game_time", None)
            g = None if g is None else g.total_seconds()
            row.pop("rerun.controls.RowId", None)
            out[str(chunk.entity_path)].append((t, g, row))
    for rows in out.values():
        rows.sort(key=lambda r: r[0])
    return out


def cloud_sizes(rows):
    return [len(r["Points3D:positions"]) for _, _, r in rows]


@pytest.mark.slow
def test_e2_recording_holds_one_cloud_per_variant_and_percept(e2):
    r, rrd = e2
    rows = recorded(rrd)
    sizes = cloud_sizes(rows["/kfsf/agent/particles"])
    assert len(sizes) > 250 and set(sizes) == {100}
    assert len(rows["/errors/kfsf/agent"]) == len(sizes)


@pytest.mark.slow
def test_a_scripted_match_localizes_every_agent_and_records_their_clouds(tmp_path, capsys):
    """Every agent's own entities, one row per cycle, at the same sim_time as the truth; the game clock
    on its own timeline; the ball belief of every agent that has seen the ball; the layout saved."""
    rrd = tmp_path / "m.rrd"
    assert main(["match", "--half", "30", "--seed", "1", "--quiet", "--json", "--rrd", str(rrd)]) == 0
    r = json.loads(capsys.readouterr().out)
    assert max(r["localization_error_median"]) <= 0.1  # per team, over its agents and percepts, all noise on
    rows = recorded(rrd)
    cycles = round(r["sim_time"] / 0.2)
    truth = [t for t, _, _ in rows["/game/players"]]
    assert len(truth) == cycles + 1  # every cycle the agents saw, and how the game ended
    truth = truth[:-1]
    agents = [f"{side}_{unum}" for side in ("left", "right") for unum in range(1, 12)]
    for agent in agents:
        base = f"/agents/{agent}"
        assert cloud_sizes(rows[f"{base}/particles"]) == [100] * cycles, agent
        for part in ("particles", "estimate", "covariance"):
            assert [t for t, _, _ in rows[f"{base}/{part}"]] == truth, (agent, part)
        assert [t for t, _, _ in rows[f"/errors/agents/{agent}"]] == truth
        balls = cloud_sizes(rows[f"{base}/ball_belief"])
        assert len(balls) == cycles and set(balls) <= {0, 1} and balls[-1] == 1
    game_clock = [g for _, g, _ in rows["/game/players"]]
    # sim_time ran on while the clock stood still before kick-off
    assert game_clock[0] == 0 and game_clock[-1] == pytest.approx(60.0) and truth[-1] > 60.0
    states = [row["TextLog:text"][0] for _, _, row in rows["/game/state"]]
    assert states[0].startswith("BeforeKickOff") and states[-1].startswith("GameOver")
    reader = RrdReader(str(rrd))
    assert len(reader.blueprints()) == 1  # the default layout is in the file


@pytest.mark.slow
def test_an_interrupted_match_leaves_a_valid_recording(tmp_path):
    rrd, log = tmp_path / "cut.rrd", tmp_path / "cut.parquet"
    proc = soccer_process(["match", "--half", "300", "--quiet", "--log", log, "--rrd", rrd], tmp_path)
    deadline = time.monotonic() + 60
    while not (tmp_path / ".cut.rrd.partial").exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    rows = recorded(rrd)
    sizes = {a: cloud_sizes(rows[f"/agents/{a}/particles"]) for a in ("left_1", "right_11")}
    assert len(sizes["left_1"]) > 0 and sizes["left_1"] == sizes["right_11"] == [100] * len(sizes["left_1"])
    # the buffered frames were sent at the stop, once (the truth of the last frame may be without its clouds)
    assert len(rows["/game/players"]) - len(sizes["left_1"]) in (0, 1)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.parquet", "cut.rrd"]
    table, constants = read_log(log)
    assert not constants["complete"] and constants["error"] == "interrupted"
    t = table.column("t").to_numpy()
    assert len(t) > 0 and len(t) % 23 == 0 and np.all(np.diff(t[::23]) > 0)  # whole steps, in order
