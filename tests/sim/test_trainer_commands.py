"""The trainer's commands of the monitor port: read strictly, carried out on a game, refused with nothing changed."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soccer.protocol.monitor import DropBall, KickOff, PlaceAgent, PlaceBall, PlayMode, parse_trainer
from soccer.protocol.sexp import ProtocolError
from soccer.sim.config import GameConfig
from soccer.sim.game import Game
from soccer.sim.roster import Roster


def _game() -> Game:
    game = Game(GameConfig.draw(5, field_size=(105, 68)), Roster.full(2, 1))
    game.reset()
    return game


def test_every_command_is_read():
    commands = parse_trainer(
        "(kickOff Right)(playMode corner_kick_left)(agent (team Left)(unum 2)(pos 10 5 0.22)(vel 0 0 0))"
        "(ball (pos 1 2 0.111)(vel 3 0 0))(ball (pos 0 0 0.111))(dropBall)"
    )
    assert commands[:2] == [KickOff(1), PlayMode("corner_kick_left")]
    agent, ball, still, drop = commands[2:]
    assert isinstance(agent, PlaceAgent) and (agent.side, agent.unum) == (0, 2) and agent.pos.tolist() == [10, 5, 0.22]
    assert isinstance(ball, PlaceBall) and ball.vel.tolist() == [3, 0, 0] and still.vel.tolist() == [0, 0, 0]
    assert drop == DropBall()


@pytest.mark.parametrize(
    "text, rule",
    [
        ("(kickOff Middle)", "Left or Right"),
        ("(playMode corner_kick)", "unknown play mode"),
        ("(agent (team Left)(unum 12)(pos 0 0 0))", "unum 1-11"),
        ("(agent (team Left)(unum 2)(pos 0 0 0)(vel 1 0 0))", "at rest"),
        ("(agent (team Left)(pos 0 0 0))", "lacks \\(unum"),
        ("(ball (pos nan 0 0.111))", "finite number"),
        ("(ball (pos 0 0))", "takes 3 values"),
        ("(dropBall now)", "no arguments"),
        ("(teleport everything)", "unknown trainer command"),
        ("(playMode PlayOn)(kickOff", "unbalanced"),
    ],
)
def test_a_malformed_command_is_refused_naming_the_rule(text, rule):
    with pytest.raises(ProtocolError, match=rule):
        parse_trainer(text)


def test_a_kick_off_for_a_team_starts_its_kick_off_and_the_other_has_the_second_halfs():
    game = _game()
    game.train(KickOff(1))
    assert game.playmode == "KickOff_Right" and game.referee.first_kicker == 1
    with pytest.raises(ValueError, match="BeforeKickOff only"):
        game.train(KickOff(0))
    assert game.playmode == "KickOff_Right"


def test_play_modes_players_and_the_ball_are_put_as_told():
    game = _game()
    game.train(PlayMode("PlayOn"))
    game.train(PlaceAgent(0, 2, np.array([10.0, 5.0, 3.0])))
    game.train(PlaceBall(np.array([-5.0, 2.0, 0.111]), np.array([2.0, 0.0, 0.0])))
    truth = game.ground_truth()
    assert game.playmode == "PlayOn"
    assert np.allclose(truth["player_pos"][1], [10.0, 5.0, game.config.bodies.agent_radius])
    assert np.allclose(truth["ball_pos"], [-5.0, 2.0, 0.111]) and np.allclose(truth["ball_vel"], [2.0, 0.0, 0.0])


@pytest.mark.parametrize(
    "command, rule",
    [
        (PlaceAgent(1, 5, np.array([0.0, 0.0, 0.22])), "no player right_5"),
        (PlaceAgent(0, 1, np.array([500.0, 0.0, 0.22])), "inside the walls"),
        (PlaceBall(np.array([0.0, 0.0, -1.0]), np.zeros(3)), "above the ground"),
    ],
)
def test_a_place_the_game_cannot_take_is_refused_with_nothing_changed(command, rule):
    game = _game()
    before = {k: v.copy() for k, v in game.ground_truth().items()}
    with pytest.raises(ValueError, match=rule):
        game.train(command)
    assert all(np.array_equal(v, game.ground_truth()[k]) for k, v in before.items())


def test_a_drop_ball_plays_on_where_the_ball_is_with_both_teams_cleared_from_it():
    game = _game()
    game.train(PlayMode("corner_kick_left"))
    game.train(PlaceBall(np.array([20.0, 10.0, 0.111]), np.zeros(3)))
    game.train(PlaceAgent(0, 1, np.array([21.0, 10.0, 0.22])))
    game.train(PlaceAgent(1, 1, np.array([19.0, 11.0, 0.22])))
    game.train(DropBall())
    truth = game.ground_truth()
    assert game.playmode == "PlayOn"
    gaps = np.linalg.norm(truth["player_pos"][[0, 2], :2] - [20.0, 10.0], axis=1)
    assert (gaps >= game.config.referee.clear_radius).all()
    assert any(e.kind == "drop_ball" for e in game.referee.events)


GOOD = (
    "(kickOff Left)(playMode PlayOn)(agent (team Right)(unum 1)(pos 3 4 0.22))"
    "(ball (pos 1 2 0.111)(vel 1 0 0))(dropBall)"
)


@settings(max_examples=400)
@given(
    st.lists(
        st.tuples(st.integers(0, len(GOOD)), st.integers(0, 9), st.sampled_from(["", "(", ")", " ", "x"])), max_size=5
    )
)
def test_any_edit_of_trainer_text_is_read_or_refused_as_a_protocol_error(edits):
    text = GOOD
    for at, length, insert in edits:
        text = text[:at] + insert + text[at + length :]
    try:
        parse_trainer(text)
    except ProtocolError:
        pass
