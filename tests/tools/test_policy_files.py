"""A user's policy file gets the README's promise: one that cannot be loaded is a one-line error naming
FILE:LINE (exit 2, nothing written); one that fails during play stops the match with one line naming
the policy and the cycle, the log and recording kept and marked incomplete with that reason (exit 3)."""

import textwrap

import pytest

from soccer.tools.cli import main
from soccer.tools.trajectory import read_log

HEAD = "import numpy as np\nfrom soccer.protocol.actions import Actions\n\n"


@pytest.fixture
def soccer(monkeypatch, capsys, tmp_path):
    """`soccer ARGS` in this process, in tmp_path: (exit status, stderr). What is checked here is the
    error handling; the same code runs as a program (tests/tools/test_cli.py starts it so)."""
    monkeypatch.chdir(tmp_path)
    # set (not deleted) so that monkeypatch restores the variable's original state after the test, also
    # undoing what `--debug` writes into this process's environment
    monkeypatch.setenv("SOCCER3D_DEBUG", "0")

    def run(args, env=None):
        for k, v in (env or {}).items():
            monkeypatch.setenv(k, v)
        try:
            code = main(list(map(str, args)))
        except SystemExit as e:
            code = e.code
        return code, capsys.readouterr().err

    return run


def write(tmp_path, body: str) -> str:
    (tmp_path / "team.py").write_text(HEAD + textwrap.dedent(body))
    return "team.py:Team"


def one_line(err: str) -> str:
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


LOAD_FAILURES = [
    ("class Team:\n    def act(self, p)\n        return None\n", "team.py:5: SyntaxError"),
    ("import no_such_module_here\n", "team.py:4: ModuleNotFoundError: No module named 'no_such_module_here'"),
    ("raise SystemExit(0)\n", "team.py:4: SystemExit: 0"),
    (
        "class Team:\n    def __init__(self):\n        pass\n\n    def act(self, p):\n        return None\n",
        "cannot be built as Team(rng): team.py: TypeError",
    ),
    (
        "class Team:\n    def __init__(self, rng):\n        1 / 0\n\n    def act(self, p):\n        return None\n",
        "cannot be built as Team(rng): team.py:6: ZeroDivisionError: division by zero",
    ),
    (
        "class Team:\n    def __init__(self, rng):\n        pass\n\n    def act(self, p):\n        return None\n\n"
        "    def join(self, right):\n        return 5\n",
        "join returned int, not a policy",
    ),
]


@pytest.mark.parametrize("body, message", LOAD_FAILURES)
def test_a_policy_that_cannot_be_loaded_is_one_line_and_writes_nothing(tmp_path, soccer, body, message):
    spec = write(tmp_path, body)
    code, err = soccer(
        ["match", "--left", spec, "--players", "2", "--half", "1", "--quiet", "--log", "m.parquet", "--rrd", "m.rrd"]
    )
    assert code == 2 and message in one_line(err)
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != "__pycache__") == ["team.py"]  # Python's own cache


PLAY_FAILURES = [
    ("def act(self, p):\n    1 / 0", "act raised ZeroDivisionError: division by zero"),
    ("def act(self, p):\n    raise SystemExit(0)", "act raised SystemExit: 0"),
    ("def act(self, p):\n    return None", "act returned NoneType, not Actions"),
    ("def act(self, p):\n    return 3", "act returned int, not Actions"),
    ("def act(self, p):\n    return [None] * len(p)", "act returned list, not Actions"),
    ("def act(self, p):\n    return {0: None}", "act returned dict, not Actions"),
    ("def act(self, p):\n    return Actions.none(len(p) + 1)", "act returned the actions of 3 agents for its 2"),
    (
        "def act(self, p):\n    return Actions.drives(np.full((len(p), 3), np.nan))",
        "act raised ValueError: drive of agent 0 must be finite, got [nan, nan, nan]",
    ),
    (
        "def act(self, p):\n    a = Actions.drives(np.zeros((len(p), 3)))\n    a.drive[0] = np.inf\n    return a",
        "its actions raised ValueError: drive of agent 0 must be finite",
    ),
    (
        "intents = {7: 'pass'}\ndef act(self, p):\n    return Actions.none(len(p))",
        "intents maps its agent index (0-1) to one of pass, shot, dribble, clear, got 7: 'pass'",
    ),
    ("intents = {0: 'score'}\ndef act(self, p):\n    return Actions.none(len(p))", "got 0: 'score'"),
    ("intents = [1]\ndef act(self, p):\n    return Actions.none(len(p))", "intents must be a dict, got list"),
    (
        "localizer = object()\ndef act(self, p):\n    return Actions.none(len(p))",
        "localizer.position raised AttributeError",
    ),
]


@pytest.mark.parametrize("method, message", PLAY_FAILURES)
def test_a_policy_that_fails_in_play_stops_the_match_with_its_files_kept(tmp_path, soccer, method, message):
    spec = write(
        tmp_path, "class Team:\n    def __init__(self, rng):\n        pass\n\n" + textwrap.indent(method, "    ") + "\n"
    )
    code, err = soccer(
        [
            "match",
            "--left",
            "chaser",
            "--right",
            spec,
            "--players",
            "2",
            "--half",
            "1",
            "--quiet",
            "--log",
            "m.parquet",
            "--rrd",
            "m.rrd",
        ]
    )
    assert code == 3, err
    err = one_line(err)
    assert f"policy {spec} failed in cycle 1: " in err and message in err and "the log and recording keep" in err
    _, consts = read_log(tmp_path / "m.parquet")
    assert consts["complete"] is False and message in consts["error"] and spec in consts["error"]
    assert (tmp_path / "m.rrd").stat().st_size > 0


def test_debug_shows_the_traceback(tmp_path, soccer):
    spec = write(
        tmp_path,
        "class Team:\n    def __init__(self, rng):\n        pass\n\n    def act(self, p):\n        return 1 / 0\n",
    )
    for args, env in ((["--debug"], None), ([], {"SOCCER3D_DEBUG": "1"})):
        code, err = soccer([*args, "match", "--right", spec, "--players", "1", "--half", "0.5", "--quiet"], env)
        assert code == 3 and "Traceback" in err and 'team.py", line 9' in err
        assert err.strip().splitlines()[-1].startswith("soccer match: error: policy team.py:Team failed")


def test_ctrl_c_before_the_game_starts_is_one_line(tmp_path, soccer):
    """A Ctrl-C while the teams are being built (here: raised by the policy's constructor, the moment a
    user's signal would arrive there): one line, exit 130, nothing written."""
    spec = write(
        tmp_path,
        "class Team:\n    def __init__(self, rng):\n        raise KeyboardInterrupt\n\n"
        "    def act(self, p):\n        return None\n",
    )
    code, err = soccer(["match", "--left", spec, "--players", "1", "--half", "1", "--quiet", "--log", "m.parquet"])
    assert code == 130 and err == "soccer match: interrupted\n"
    assert not (tmp_path / "m.parquet").exists()
