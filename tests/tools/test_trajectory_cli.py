"""Trajectory logs and the command line: formats, metadata, partial and failed runs, errors."""

import json

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from soccer.provenance import provenance
from soccer.tools.cli import main
from soccer.tools.trajectory import (
    COLUMNS,
    VERSIONS_KEY,
    TrajectoryWriter,
    body_track,
    read_log,
)


def test_scenario_logs_have_the_format(tmp_path, capsys):
    out = tmp_path / "sprint.parquet"
    assert main(["scenario", "sprint", "--seed", "2", "--out", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["log"] == str(out)
    table, consts = read_log(out)
    assert tuple(table.column_names) == COLUMNS
    assert set(table.column("object").to_pylist()) == {"ball", "left_1"}
    assert table.num_rows == 2 * 501  # t = 0 .. 5 s every 0.01 s, ball and agent
    for key in ("ball_mass", "agent_mass", "field_length", "field_width", "F_dmax", "xi_A", "F_kmax", "xi_B", "seed"):
        assert key in consts
    assert consts["agent_mass"] == 75.0 and consts["seed"] == 2 and 0.41 <= consts["ball_mass"] <= 0.45
    assert consts["versions"] == provenance()  # what made the log, in its metadata
    a = body_track(table, "left_1")
    assert np.all(np.diff(a["x"]) >= 0) and a["vx"][-1] > 1.6


def test_kick_scenario_options(tmp_path):
    out = tmp_path / "kick.parquet"
    assert (
        main(
            [
                "scenario",
                "kick",
                "--power",
                "50",
                "--elevation",
                "30",
                "--field",
                "105x68",
                "--ball-mass",
                "0.42",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    table, consts = read_log(out)
    assert consts["ball_mass"] == 0.42 and consts["field_length"] == 105.0
    b = body_track(table, "ball")
    assert b["z"].max() > 0.3  # lofted: the apex of eq. (34) is 0.49 m
    assert b["t"][-1] <= 10.0


def test_bad_arguments_leave_no_file(tmp_path, capsys):
    out = tmp_path / "x.parquet"
    with pytest.raises(SystemExit) as e:
        main(["scenario", "kick", "--power", "nan", "--out", str(out)])
    assert e.value.code == 2 and "--power must be finite" in capsys.readouterr().err
    assert not out.exists() and list(tmp_path.iterdir()) == []
    with pytest.raises(SystemExit):
        main(["scenario", "sprint", "--out", str(tmp_path)])  # a directory
    with pytest.raises(SystemExit):
        main(["scenario", "sprint", "--field", "big", "--out", str(out)])
    assert list(tmp_path.iterdir()) == []


def test_a_failed_run_leaves_nothing_and_an_interrupted_one_a_valid_partial_log(tmp_path):
    bodies = ("ball", "left_1")
    pos, vel = np.zeros((1, 2, 3)), np.zeros((1, 2, 3))
    with pytest.raises(RuntimeError):
        with TrajectoryWriter(tmp_path / "failed.parquet", bodies, {"seed": 0}) as log:
            log([0.0], pos, vel)
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(KeyboardInterrupt):
        with TrajectoryWriter(tmp_path / "cut.parquet", bodies, {"seed": 0}, flush_steps=3) as log:
            for k in range(7):
                log([k * 0.01], pos + k, vel)
            raise KeyboardInterrupt
    table, consts = read_log(tmp_path / "cut.parquet")
    assert table.num_rows == 14 and consts["complete"] is False
    assert body_track(table, "ball")["x"].tolist() == list(range(7))


def test_read_log_refuses_what_is_not_a_log(tmp_path):
    with pytest.raises(ValueError, match="no such log"):
        read_log(tmp_path / "missing.parquet")
    (tmp_path / "text.parquet").write_text("hello")
    with pytest.raises(ValueError, match="not a Parquet file"):
        read_log(tmp_path / "text.parquet")
    pq.write_table(pa.table({"t": [0.0], "x": [1.0]}), tmp_path / "cols.parquet")
    with pytest.raises(ValueError, match="lacks the columns"):
        read_log(tmp_path / "cols.parquet")
    cols = {c: [0.0] for c in COLUMNS}
    cols["object"] = ["ball"]
    pq.write_table(pa.table(cols), tmp_path / "meta.parquet")
    with pytest.raises(ValueError, match="metadata"):
        read_log(tmp_path / "meta.parquet")


def test_a_short_scripted_match_plays_and_logs(tmp_path, capsys):
    out = tmp_path / "match.parquet"
    assert main(["match", "--half", "10", "--seed", "3", "--log", str(out), "--json", "--quiet"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["complete"] and result["game_time"] == pytest.approx(20.0)
    table, consts = read_log(out)
    assert len(set(table.column("object").to_pylist())) == 23
    assert table.num_rows == result["log_rows"] == 23 * (round(result["sim_time"] / 0.01) + 1)
    b = body_track(table, "ball")
    # the players reached the ball and moved it
    assert np.hypot(b["x"], b["y"]).max() > 0.5


def test_scene_command_writes_mjcf(tmp_path):
    out = tmp_path / "scene.xml"
    assert (
        main(["scene", "--field", "100x64", "--goal-height", "1.6", "--left", "2", "--right", "1", "--out", str(out)])
        == 0
    )
    text = out.read_text()
    assert "left_2/" in text and "right_1/" in text and "post_1_r" in text
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.site("F1R").pos.tolist() == [50.0, 32.0, 0.0]
    assert m.geom("crossbar_r").pos[2] == pytest.approx(1.6 + 0.04)


def test_a_log_names_the_versions_that_made_it_and_fit_reports_them(tmp_path, capsys):
    out = tmp_path / "sprint.parquet"
    assert main(["scenario", "sprint", "--out", str(out)]) == 0
    capsys.readouterr()
    # the same log as an older install wrote it: other versions, and before that no versions at all
    table = pq.read_table(out)
    meta = dict(table.schema.metadata)
    older = {**provenance(), "mujoco": "3.3.0"}
    pq.write_table(
        table.replace_schema_metadata({**meta, VERSIONS_KEY: json.dumps(older).encode()}), tmp_path / "older.parquet"
    )
    pq.write_table(
        table.replace_schema_metadata({k: v for k, v in meta.items() if k != VERSIONS_KEY}), tmp_path / "oldest.parquet"
    )
    assert read_log(tmp_path / "oldest.parquet")[1]["versions"] is None
    logs = [str(tmp_path / n) for n in ("sprint.parquet", "older.parquet", "oldest.parquet")]
    assert main(["fit", *logs, "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["logs"] == logs and r["log_versions"] == [provenance(), older, None]
    assert r["versions"] == provenance()
    assert f"{logs[1]} was made with mujoco 3.3.0 (installed: {provenance()['mujoco']})" in r["notes"]
    assert not any(n.startswith((logs[0], logs[2])) for n in r["notes"])
    assert main(["fit", *logs]) == 0
    text = capsys.readouterr().out
    assert f"log {logs[1]}: soccer3d" in text and "mujoco 3.3.0" in text
    assert f"log {logs[2]}: made before logs named their versions" in text


def test_a_match_names_its_versions_in_its_json_log_and_recording(tmp_path, capsys):
    from soccer.tools.recording import read_versions

    log, rrd = tmp_path / "m.parquet", tmp_path / "m.rrd"
    assert (
        main(["match", "--players", "2", "--half", "1", "--quiet", "--json", "--log", str(log), "--rrd", str(rrd)]) == 0
    )
    p = provenance()
    assert json.loads(capsys.readouterr().out)["versions"] == p
    assert read_log(log)[1]["versions"] == p
    assert read_versions(rrd) == p
