"""The command line as a user meets it: files it may write, values it refuses, its signals, its help."""

import json
import os
import re
import signal
import stat
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import soccer_process

from soccer import __version__
from soccer.tools.cli import main, parser
from soccer.tools.trajectory import TrajectoryWriter, read_log

ROOT = Path(__file__).resolve().parents[2]


def run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def one_line_error(err: str, pattern: str) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and re.search(pattern, lines[0]), err


# ---------------------------------------------------------------- item 1: files
def test_a_device_is_never_replaced(capsys):
    with pytest.raises(SystemExit) as e:
        main(["match", "--half", "0.5", "--log", "/dev/null"])
    assert e.value.code == 2
    one_line_error(capsys.readouterr().err, "/dev/null exists and is not a regular file")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_symlink_is_written_through_to_its_target(tmp_path, capsys):
    target, link = tmp_path / "target.parquet", tmp_path / "link.parquet"
    link.symlink_to(target)
    code, _, _ = run(["match", "--half", "0.5", "--quiet", "--log", str(link)], capsys)
    assert code == 0 and link.is_symlink() and target.is_file()
    assert read_log(link)[1]["complete"] is True
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.parquet", "target.parquet"]


def test_unwritable_targets_and_a_file_for_a_folder_are_one_line_errors(tmp_path, capsys):
    code, _, err = run(["match", "--half", "0.5", "--log", "/proc/x.parquet"], capsys)
    assert code == 2
    one_line_error(err, "cannot write the log /proc/x.parquet")
    (tmp_path / "file").write_text("x")
    with pytest.raises(SystemExit) as e:
        main(["experiment", "motion", "--plots", str(tmp_path / "file")])
    assert e.value.code == 2
    one_line_error(capsys.readouterr().err, "--plots: .*file exists and is not a directory")
    with pytest.raises(SystemExit):
        main(["scene", "--out", str(tmp_path / "missing" / "scene.xml")])
    one_line_error(capsys.readouterr().err, "the directory .*missing does not exist")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


@pytest.mark.slow
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_match_leaves_a_valid_log_marked_incomplete(tmp_path, sig, code):
    out = tmp_path / "cut.parquet"
    proc = soccer_process(["match", "--half", "300", "--quiet", "--log", out], tmp_path)
    partial = tmp_path / ".cut.parquet.partial"
    deadline = time.monotonic() + 60
    while not partial.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)  # let it play a while
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    table, consts = read_log(out)
    assert consts["complete"] is False and table.num_rows > 0 and not partial.exists()
    assert table.num_rows % 23 == 0  # whole steps only
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.parquet"]


# ---------------------------------------------------------------- item 3: values
@pytest.mark.parametrize(
    "argv, message",
    [
        (["match", "--field", "0.5x8"], "field length must be in \\[90, 120\\] m, got 0.5"),
        (["match", "--field", "5x68"], "field length must be in \\[90, 120\\] m, got 5"),
        (["match", "--field", "105x8"], "field width must be in \\[45, 90\\] m, got 8"),
        (["match", "--field", "100000x100000"], "field length must be in \\[90, 120\\] m, got 100000"),
        (["match", "--ball-mass", "1e-3"], "ball_mass must be in \\[0.2, 2\\] kg, got 0.001"),
        (["match", "--ball-mass", "1e9"], "ball_mass must be in \\[0.2, 2\\] kg, got 1000000000"),
        (["match", "--ball-mass", "0.1999999"], "ball_mass must be in \\[0.2, 2\\] kg, got 0.1999999$"),
        (["match", "--ball-mass", "1e-9"], "ball_mass must be in \\[0.2, 2\\] kg"),
        (["match", "--goal-height", "100"], "goal_height must be in \\[0.5, 5\\] m, got 100"),
        (["match", "--seed", "-1"], "seed must be a non-negative integer, got -1"),
        (["match", "--seed", "1.5"], "seed must be a non-negative integer, got '1.5'"),
        (["match", "--half", "0"], "--half must be in \\[0.01, 3600\\] s, got 0"),
        (["match", "--players", "12"], "--players must be in \\[1, 11\\], got 12"),
        (
            ["match", "--left", "nobody"],
            "a policy is one of fnb, gnb, fnb_learned, fnb_match, gnb_match, fnb_match_learned, fnb_match_lanes, "
            "gnb_match_lanes, fnb_match_learned_lanes, random, chaser, random@NAME or FILE.py:Class, got 'nobody'",
        ),
        (["match", "--right", "missing.py:Team"], "no such file missing.py"),
        (["bench", "world", "--seconds", "0"], "--seconds must be in \\[0.2, 3600\\] s, got 0"),
        (["bench", "world", "--seconds", "-1"], "--seconds must be in \\[0.2, 3600\\] s, got -1"),
        (["bench", "world", "--seconds", "nan"], "--seconds must be finite, got nan"),
        (
            ["bench", "localization", "--seconds", "5"],
            "--seconds applies to bench world, match, tournament, rl and server, not to bench localization",
        ),
        (
            ["bench", "decision", "--seconds", "5"],
            "--seconds applies to bench world, match, tournament, rl and server, not to bench decision",
        ),
        (["bench", "match", "--workers", "2"], "--workers applies to bench world and tournament, not to bench match"),
        (
            ["scenario", "sprint", "--seconds", "0", "--out", "x.parquet"],
            "--seconds must be in \\[0.01, 600\\] s, got 0",
        ),
        (["scenario", "kick", "--power", "150", "--out", "x.parquet"], "--power must be in \\[1, 100\\] %, got 150"),
        (["scene", "--left", "12", "--out", "x.xml"], "--left must be in \\[0, 11\\], got 12"),
    ],
)
def test_absurd_values_are_refused_with_the_value_and_the_range(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(argv)
    except SystemExit as e:
        code = e.code
    assert code == 2
    one_line_error(capsys.readouterr().err, message)
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- item 7: the smaller things
def test_version_and_help_on_every_option(capsys):
    with pytest.raises(SystemExit):
        main(["--version"])
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"soccer3d {__version__}" and any(line.startswith("mujoco ") for line in lines)
    commands = parser()._subparsers._group_actions[0].choices
    for name, sub in commands.items():
        for action in sub._actions:
            assert action.help, f"soccer {name} {action.option_strings or action.dest} has no help"


def test_the_readme_lists_every_option_of_every_command():
    readme = (ROOT / "README.md").read_text()
    rows = {m[1]: m[0] for m in re.findall(r"^\| `(soccer (\w+)[^`]*)` \|", readme, re.M)}
    commands = parser()._subparsers._group_actions[0].choices
    assert set(rows) == set(commands)
    for name, sub in commands.items():
        for action in sub._actions:
            for option in action.option_strings:
                if option not in ("-h", "--help"):
                    assert option in rows[name], f"the README's row for soccer {name} lacks {option}"


def test_figures_are_printed_without_float_noise(capsys):
    code, out, _ = run(["match", "--half", "2.8", "--quiet"], capsys)
    assert code == 0 and " 5.6 s of game in " in out
    assert not re.search(r"\d\.\d*0000000\d|\d\.\d*9999999\d", out), out


def test_read_log_reports_complete_for_every_log(tmp_path):
    for complete in (True, False):
        log = TrajectoryWriter(tmp_path / f"{complete}.parquet", ("ball",), {"dt": 0.01})
        log([0.0], np.array([[[0.0, 0.0, 0.111]]]), np.zeros((1, 1, 3)))
        log.close(complete=complete)
        assert read_log(tmp_path / f"{complete}.parquet")[1]["complete"] is complete


def test_fit_json_reports_intervals(tmp_path, capsys):
    out = tmp_path / "s.parquet"
    assert main(["scenario", "sprint", "--out", str(out)]) == 0
    capsys.readouterr()
    code, text, _ = run(["fit", str(out), "--json"], capsys)
    r = json.loads(text)
    assert code == 0 and r["F_dmax_ci"][0] < r["F_dmax"] < r["F_dmax_ci"][1] and r["F_kmax"] is None


@pytest.mark.parametrize("drive", [np.full((1, 3), "1.0"), np.full((1, 3), 1 + 1j), np.array([[None, 0, 0]])])
def test_commands_of_strings_or_complex_numbers_are_refused(drive):
    from soccer.protocol.actions import Actions

    with pytest.raises(ValueError, match="drive must be an array of real numbers of shape \\(1, 3\\)"):
        Actions.drives(drive)
