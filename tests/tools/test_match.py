"""Matches: whole games between policies, their logs, summaries and users' own teams; a physics
failure stops them cleanly; the teams take their restarts."""

import contextlib
import ctypes
import io
import json
import os
import signal
import sys
import time

import numpy as np
import pytest

from soccer.agent.chaser import Chasers
from soccer.agent.teams import TwoTeams
from soccer.protocol.playmodes import PLAY_MODES
from soccer.seeding import stream
from soccer.sim.config import GameConfig
from soccer.sim.game import Game
from soccer.sim.roster import Roster
from soccer.tools.cli import main
from soccer.tools.files import stop_once, stops_deferred
from soccer.tools.fit import fit_logs
from soccer.tools.match import make_policy, match_config, play
from soccer.tools.trajectory import read_events, read_log


class Breaks(Chasers):
    """Chasers, until cycle 20, when the ball is given an absurd speed: MuJoCo gives up."""

    def __init__(self, game: Game) -> None:
        super().__init__(np.random.default_rng(0))
        self.game, self.cycle = game, 0

    def act(self, percepts):
        self.cycle += 1
        if self.cycle == 20:
            self.game.world.data.qvel[self.game.world.scene.ball_dof] = 1e40
        return super().act(percepts)


def test_a_physics_failure_stops_the_match_with_a_valid_incomplete_log(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    game = Game(match_config(30, GameConfig.draw(2)), Roster.full(3, 3))
    out = tmp_path / "broken.parquet"
    result = play(game, TwoTeams(Breaks(game), Chasers(np.random.default_rng(1))), out, progress=False)
    assert result["complete"] is False and "MuJoCo: Nan, Inf or huge value" in result["stopped"]
    assert "at t = " in result["stopped"]
    table, consts = read_log(out)
    assert consts["complete"] is False and "MuJoCo" in consts["error"] and table.num_rows > 0
    assert np.isfinite(table.column("x").to_numpy()).all()  # nothing after the failure was logged
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.parquet"]  # and no MUJOCO_LOG.TXT


def test_a_match_stopped_before_its_first_cycle_reports_so(tmp_path, monkeypatch):
    """Ctrl-C while the game resets: a stopped match with nothing played (it raised TypeError before)."""
    game = Game(match_config(30, GameConfig.draw(2)), Roster.full(2, 2))

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(game, "reset", interrupted)
    teams = TwoTeams(Chasers(np.random.default_rng(0)), Chasers(np.random.default_rng(1)))
    result = play(game, teams, tmp_path / "log.parquet", progress=False)
    assert result["complete"] is False and result["stopped"] == "interrupted"
    assert result["localization_error_median"] == [None, None]
    assert read_log(tmp_path / "log.parquet")[1]["complete"] is False


class SwallowsTheStop(Chasers):
    """Chasers in whose act Ctrl-C arrives and comes out as a TypeError, as it does when it lands in
    pybind11's argument conversion (MuJoCo's bindings)."""

    def act(self, percepts):
        if percepts.time > 1.0:
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(1.0)
            except KeyboardInterrupt:
                raise TypeError("(): incompatible function arguments") from None
        return super().act(percepts)


def test_a_stop_that_lands_where_it_becomes_another_error_still_stops_the_match():
    game = Game(match_config(30, GameConfig.draw(2)), Roster.full(2, 2))
    teams = TwoTeams(SwallowsTheStop(np.random.default_rng(0)), Chasers(np.random.default_rng(1)))
    with stop_once():
        result = play(game, teams, progress=False)
    assert result["complete"] is False and result["stopped"] == "interrupted" and result["failed"] is None


class DropsTheStop(Chasers):
    """Chasers in whose act Ctrl-C arrives inside a ctypes callback, which prints the KeyboardInterrupt
    and drops it (as when it lands while numba loads its cached machine code)."""

    def act(self, percepts):
        if percepts.time > 1.0:
            ctypes.CFUNCTYPE(None)(self._interrupt)()
        return super().act(percepts)

    @staticmethod
    def _interrupt():
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):  # the handler runs at the first of these bytecodes, inside the callback
            pass


def test_a_stop_that_a_callback_drops_still_stops_the_match(monkeypatch):
    dropped = []
    monkeypatch.setattr(sys, "unraisablehook", dropped.append)
    game = Game(match_config(30, GameConfig.draw(2)), Roster.full(2, 2))
    teams = TwoTeams(DropsTheStop(np.random.default_rng(0)), Chasers(np.random.default_rng(1)))
    with stop_once():
        result = play(game, teams, progress=False)
    assert [type(d.exc_value) for d in dropped] == [KeyboardInterrupt]  # it did land in the callback
    assert result["complete"] is False and result["stopped"] == "interrupted" and result["game_time"] < 2.0


def test_a_stop_during_work_that_must_not_be_cut_waits_for_it():
    """A recording's flush sends each entity's buffered frames once: a Ctrl-C or SIGTERM in the middle
    is raised when the flush is done, not in it (where it would send the first entities twice)."""
    import os
    import signal

    for sig, error in ((signal.SIGINT, KeyboardInterrupt), (signal.SIGTERM, KeyboardInterrupt)):
        done = []
        with pytest.raises(error):
            with stop_once():
                with stops_deferred():
                    os.kill(os.getpid(), sig)
                    for _ in range(1000):  # the handler would run at the first of these bytecodes
                        pass
                    done.append(True)
        assert done == [True]


@pytest.mark.parametrize(
    "mode, spot",
    [
        ("KickIn_Left", (10.0, 34.0)),
        ("KickIn_Right", (-20.0, -34.0)),
        ("corner_kick_left", (52.5, 34.0)),
        ("corner_kick_right", (-52.5, -34.0)),
        ("goal_kick_left", (-47.5, 0.0)),
        ("goal_kick_right", (47.5, 0.0)),
    ],
)
@pytest.mark.parametrize("policy", ["chaser", "fnb"])
def test_the_teams_take_their_restarts(mode, spot, policy):
    """With a player of its team 12 m from the spot (agents run at 1.6 m/s), the team of a set piece
    plays it before the 30 s drop ball: the scripted chasers and the paper's agents."""
    game = Game(GameConfig.draw(1, field_size=(105.0, 68.0)), Roster.full(11, 11))
    teams = TwoTeams(make_policy(policy, np.random.default_rng(0)), make_policy(policy, np.random.default_rng(1)))
    percepts = game.reset()
    while game.playmode != "PlayOn":
        percepts = game.step(teams.act(percepts)).percepts
    taker = 0 if mode.lower().endswith("left") else 11
    game.world.set_ball((0.0, -25.0, 0.111))
    game.world.place(taker + 9, np.array(spot) * 0.77, "test")  # towards the centre, about 12 m off
    game.referee.set_piece(mode, spot)
    start = game.game_time
    while game.playmode == mode:
        percepts = game.step(teams.act(percepts)).percepts
    assert not any(e.kind == "drop_ball" for e in game.referee.events)
    assert game.game_time - start < 30.0
    assert any(e.kind == "touch" and e.time >= start for e in game.referee.events)


def test_a_whole_short_match_logs_every_play_mode_it_passes_through(tmp_path):
    """Kick-off to GameOver, 3 v 3, two halves of 20 s, the paper's agents against the chasers: every
    play mode the game was in is in the log's events, the score is the goals logged, the summary adds
    up, and the coefficients can be refit from the game log."""
    config = match_config(20, GameConfig.draw(4))
    game = Game(config, Roster.full(3, 3))
    teams = TwoTeams(make_policy("fnb", stream(4, "team", 0)), make_policy("chaser", stream(4, "team", 1)))
    modes = []
    step = game.step

    def step_and_note(actions):
        percepts = step(actions)
        modes.append(game.playmode)
        return percepts

    game.step = step_and_note
    out = tmp_path / "short.parquet"
    r = play(game, teams, out, progress=False)
    assert r["complete"] and r["playmode"] == "GameOver" and r["game_time"] == pytest.approx(40.0)
    events = read_events(out)
    logged = {e["detail"] for e in events if e["kind"] == "playmode"}
    assert set(modes) <= logged | {"BeforeKickOff"} and logged <= set(PLAY_MODES)
    assert {"BeforeKickOff", "PlayOn", "GameOver"} <= set(modes)
    assert sum(r["score"]) == sum(e["kind"] == "goal" for e in events)
    assert all(c <= t for c, t in zip(r["passes_completed"], r["passes_tried"]))
    assert sum(r["possession"]) == pytest.approx(1.0)
    assert all(0.0 < e < 0.5 for e in r["localization_error_median"])
    table, consts = read_log(out)
    assert consts["complete"] is True and np.isfinite(table.column("x").to_numpy()).all()
    fit = fit_logs([out])
    assert fit["segments"]["agent_full_drive"] > 0 and np.isfinite(fit["xi_A"])


def test_a_team_of_ones_own_plays_from_a_file(tmp_path, capsys):
    team = tmp_path / "my_team.py"
    team.write_text(
        "import numpy as np\n"
        "from soccer.protocol.actions import Actions\n\n"
        "class Runners:\n"
        "    def __init__(self, rng):\n"
        "        self.rng = rng\n\n"
        "    def act(self, percepts):\n"
        "        drive = np.zeros((len(percepts), 3))\n"
        "        drive[:, 0] = 100.0\n"
        "        return Actions.drives(drive)\n"
    )
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert (
            main(
                [
                    "match",
                    "--left",
                    f"{team}:Runners",
                    "--right",
                    "random",
                    "--players",
                    "2",
                    "--half",
                    "3",
                    "--quiet",
                    "--json",
                ]
            )
            == 0
        )
    r = json.loads(out.getvalue())
    assert r["complete"] and r["left"] == f"{team}:Runners" and r["localization_error_median"][0] is None
    assert main(["match", "--left", f"{team}:Nobody", "--half", "1"]) == 2
    assert "has no class 'Nobody' with an act(percepts) method" in capsys.readouterr().err


@pytest.mark.parametrize(
    "side, at, shot",
    [
        (0, (45.0, 0.0), True),
        (0, (45.0, 3.0), True),
        (0, (45.0, 3.9), False),
        (1, (45.0, 0.0), False),
        (1, (-45.0, 0.0), True),
        (0, (-20.0, 0.0), False),
    ],
)
def test_a_kick_is_a_shot_when_the_free_ball_would_cross_the_goal_line_between_the_posts(side, at, shot):
    """Any policy's kicks count: the world's kick, judged once its force is spent, on where the ball
    rolling freely would cross the attacked goal line (posts at +-3.66 m; a 20 m kick from -20 m stops
    in the own half)."""
    from soccer.agent.motion import MotionModel
    from soccer.protocol.actions import Action, Actions
    from soccer.protocol.constants import Noise
    from soccer.sim.config import Timing
    from soccer.sim.game import Game
    from soccer.tools.match import Tally

    # the commands take effect 15 steps into the cycle: the kick's force still acts at its end
    config = GameConfig.draw(
        0,
        field_size=(105.0, 68.0),
        ball_mass=0.43,
        noise=Noise.off(),
        refereed=False,
        timing=Timing(action_latency_steps=15),
    )
    game = Game(config, Roster.full(1, 1))
    game.reset()
    world = game.world  # the trainer places the ball and the players
    goal_x = 52.5 * (1 if side == 0 else -1)
    ball = np.array(at)
    towards = np.array([goal_x, at[1]]) - ball
    world.set_ball([*ball, config.bodies.ball_radius])
    kicker = side  # player 0 is the left one, 1 the right one
    world.teleport([kicker], [ball - 0.36 * towards / np.linalg.norm(towards)], "test")
    world.teleport([1 - kicker], [(0.0, 30.0)], "test")
    tally = Tally(game.sides, MotionModel(config.ball_mass, config.coefficients), 52.5, config.field.goal_width)
    power = 100.0 if at[0] != -20.0 else 20.0
    cycle = game.step(Actions.of([Action(kick=(0.0, power)) if i == kicker else None for i in range(2)]))
    assert cycle.kicked[kicker] and cycle.kicking[kicker]  # the kick's force still acts: not judged yet
    truth = game.ground_truth()
    tally.cycle(cycle, {}, truth["ball_pos"], truth["ball_vel"])
    assert tally.shots.tolist() == [0, 0]
    cycle = game.step(Actions.none(2))
    assert not cycle.kicked.any() and not cycle.kicking.any()
    truth = game.ground_truth()
    tally.cycle(cycle, {}, truth["ball_pos"], truth["ball_vel"])
    assert tally.shots[side] == int(shot) and tally.shots[1 - side] == 0
