"""The monitor port's text: what a viewer reads of a game, back to 6 significant digits, and strictly."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soccer.protocol.actions import Action, Actions
from soccer.protocol.monitor import INIT_KEYS, MonitorInfo, info_text, init_text, parse_info, parse_init
from soccer.protocol.sexp import ProtocolError
from soccer.sim.config import GameConfig
from soccer.sim.game import Game
from soccer.sim.roster import Roster


@pytest.fixture(scope="module")
def played():
    game = Game(GameConfig.draw(4), Roster.full(3, 2))
    game.reset()
    game.kick_off()
    for _ in range(40):
        game.step(Actions.of([Action(drive=(80.0, 30.0, 0.0))] * 5))
    return game


def test_info_gives_a_viewer_every_player_and_the_ball_where_they_are(played):
    info = parse_info(info_text(played.monitor()))
    truth = played.ground_truth()
    assert [(s, u) for s, u, _ in info.players] == [(0, 1), (0, 2), (0, 3), (1, 1), (1, 2)]
    assert np.allclose([p for *_, p in info.players], truth["player_pos"], rtol=1e-5, atol=1e-4)
    assert np.allclose(info.ball, truth["ball_pos"], rtol=1e-5, atol=1e-4)
    assert (info.time, info.half, info.score, info.playmode) == (
        pytest.approx(played.game_time),
        1,
        played.score,
        played.playmode,
    )


def test_init_carries_the_fields_constants(played):
    text = init_text(played.monitor_constants())
    assert text.startswith("(Init (FieldLength ")
    constants = parse_init(text)
    assert list(constants) == list(INIT_KEYS)
    assert constants["FieldLength"] == pytest.approx(played.config.field.length, rel=1e-5)
    assert constants["GoalHeight"] == pytest.approx(played.config.field.goal_height)


def test_only_the_players_given_are_listed():
    info = MonitorInfo(1.0, 2, (1, 0), "PlayOn", ((1, 7, np.array([1.0, 2.0, 0.22])),), np.array([0.0, 0.0, 0.111]))
    text = info_text(info)
    assert text.count("(P ") == 1 and "(P (s right)(id 7)(pos 1 2 0.22))" in text
    assert parse_info(text).players[0][:2] == (1, 7)


GOOD = "(Info (time 1)(half 1)(score_left 0)(score_right 0)(play_mode 3)(P (s left)(id 2)(pos 1 2 3))(B (pos 0 0 0.1)))"


@pytest.mark.parametrize(
    "text, rule",
    [
        (GOOD.replace("(B (pos 0 0 0.1))", ""), "lacks \\(B"),
        (GOOD.replace("(half 1)", ""), "lacks \\(half"),
        (GOOD.replace("(s left)", "(s middle)"), "left or right"),
        (GOOD.replace("(id 2)", "(id 12)"), "unum 1-11"),
        (GOOD.replace("(id 2)", "(id (x))"), "unum 1-11"),
        (GOOD.replace("(s left)", "(s (x))"), "left or right"),
        (GOOD.replace("(B (pos 0 0 0.1))", "(B (pos 0 0 0.1)(pos 1 1 1))"), "one \\(pos"),
        (GOOD.replace("(play_mode 3)", "(play_mode 17)"), "play_mode"),
        (GOOD.replace("(score_left 0)", "(score_left 0.5)"), "score_left"),
        (GOOD.replace("(time 1)", "(time nan)"), "finite number"),
        (GOOD.replace("(half 1)", "(half 1)(half 2)"), "twice"),
        (GOOD.replace("(B ", "(P (s left)(id 2)(pos 0 0 0))(B "), "a player twice"),
        (GOOD.replace("(B ", "(Q 1)(B "), "unknown part"),
        ("(Init (FieldLength 1))", "one \\(Info"),
    ],
)
def test_a_malformed_info_is_refused_naming_the_rule(text, rule):
    assert parse_info(GOOD).players[0][1] == 2
    with pytest.raises(ProtocolError, match=rule):
        parse_info(text)


def test_a_malformed_init_is_refused():
    with pytest.raises(ProtocolError, match="lacks"):
        parse_init("(Init (FieldLength 105))")
    with pytest.raises(ValueError, match="BallRadius"):
        init_text({k: 1.0 for k in INIT_KEYS[:-1]})


@settings(max_examples=300)
@given(st.text(alphabet="()InfoPB sidpostime0123456789.-leftrighthalf_", max_size=200))
def test_any_text_is_an_info_or_a_protocol_error(text):
    try:
        parse_info(text)
    except ProtocolError:
        pass


@settings(max_examples=400)
@given(
    st.lists(
        st.tuples(st.integers(0, len(GOOD)), st.integers(0, 12), st.sampled_from(["", "(", ")", " ", "(x)", "1e9"])),
        max_size=5,
    )
)
def test_any_edit_of_an_info_is_read_or_refused_as_a_protocol_error(edits):
    """Cut, doubled and inserted pieces of a good message: parsed, or a ProtocolError, never another error."""
    text = GOOD
    for at, length, insert in edits:
        text = (
            text[:at] + insert + text[at + length :]
            if length % 3
            else text[:at] + text[at : at + length] * 2 + text[at:]
        )
    try:
        parse_info(text)
    except ProtocolError:
        pass
