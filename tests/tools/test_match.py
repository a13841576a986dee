"""Matches: a physics failure stops them cleanly; the scripted teams take their restarts."""

import numpy as np
import pytest

from soccer.agent.chaser import Chasers
from soccer.agent.teams import TwoTeams
from soccer.sim.config import GameConfig
from soccer.sim.game import Game
from soccer.sim.roster import Roster
from soccer.tools.match import match_config, play
from soccer.tools.trajectory import read_log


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
    game = Game(match_config(60, GameConfig.draw(2)), Roster.full(3, 3))
    out = tmp_path / "broken.parquet"
    result = play(game, TwoTeams(Breaks(game), Chasers(np.random.default_rng(1))), out, progress=False)
    assert result["complete"] is False and "MuJoCo: Nan, Inf or huge value" in result["stopped"]
    assert "at t = " in result["stopped"]
    table, consts = read_log(out)
    assert consts["complete"] is False and "MuJoCo" in consts["error"] and table.num_rows > 0
    assert np.isfinite(table.column("x").to_numpy()).all()  # nothing after the failure was logged
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.parquet"]  # and no MUJOCO_LOG.TXT


@pytest.mark.parametrize("mode, spot", [
    ("KickIn_Left", (10.0, 34.0)), ("KickIn_Right", (-20.0, -34.0)), ("corner_kick_left", (52.5, 34.0)),
    ("corner_kick_right", (-52.5, -34.0)), ("goal_kick_left", (-47.5, 0.0)), ("goal_kick_right", (47.5, 0.0)),
])
def test_the_scripted_teams_take_their_restarts(mode, spot):
    """With a player of its team 12 m from the spot (agents run at 1.6 m/s), the team of a set piece
    plays it before the 30 s drop ball."""
    game = Game(GameConfig.draw(1, field_size=(105.0, 68.0)), Roster.full(11, 11))
    teams = TwoTeams(Chasers(np.random.default_rng(0)), Chasers(np.random.default_rng(1)))
    percepts = game.reset()
    while game.playmode != "PlayOn":
        percepts = game.step(teams.act(percepts))
    taker = 0 if mode.lower().endswith("left") else 11
    game.world.set_ball((0.0, -25.0, 0.111))
    game.world.place(taker + 9, np.array(spot) * 0.77, "test")  # towards the centre, about 12 m off
    game.referee.set_piece(mode, spot)
    start = game.game_time
    while game.playmode == mode:
        percepts = game.step(teams.act(percepts))
    assert not any(e.kind == "drop_ball" for e in game.referee.events)
    assert game.game_time - start < 30.0
    assert any(e.kind == "touch" and e.time >= start for e in game.referee.events)
