"""The s-expression text of the server protocol is a faithful encoding of percepts and actions."""

import dataclasses
import math

import numpy as np
import pytest

from soccer.protocol.actions import Action, Actions
from soccer.protocol.sexp import parse_action, parse_percept, parse_sexp, serialize_action, serialize_percept
from soccer.sim.config import GameConfig
from soccer.sim.game import Game
from soccer.sim.roster import Roster

TEAMS = ("RoboLog", "Other")


def percepts():
    roster = Roster()
    for name in TEAMS:
        for u in range(1, 12):
            roster.init(name, u)
    game = Game(GameConfig.draw(2), roster)
    first = game.reset()
    out = [first[i] for i in (0, 11)]  # first percepts: with GameInfo and AgentState
    acts = [Action(say="Pass_7") if i == 3 else Action(pantilt=(0.4, 0.05)) for i in range(22)]
    obs = game.step(Actions.of(acts)).percepts
    out += [obs[i] for i in (0, 3, 20)]  # hear, self
    return game, out


def close(a, b):
    assert a.time == pytest.approx(b.time) and a.playmode == b.playmode and a.objects == b.objects
    assert np.array_equal(a.seen, b.seen)
    assert a.vision[a.seen] == pytest.approx(b.vision[b.seen], rel=1e-5, abs=1e-7)
    assert a.agent_state == b.agent_state
    assert (a.info is None) == (b.info is None)
    if a.info is not None:
        assert (a.info.unum, a.info.side) == (b.info.unum, b.info.side)
        assert dataclasses.astuple(a.info)[2:] == pytest.approx(dataclasses.astuple(b.info)[2:], rel=1e-5)
    if a.agent_state:
        assert a.pan_tilt == pytest.approx(b.pan_tilt) and a.battery == pytest.approx(b.battery, rel=1e-5)
    assert [(h.message, h.direction is None) for h in a.hear] == [(h.message, h.direction is None) for h in b.hear]


def test_percept_round_trip():
    env, ps = percepts()
    for p in ps:
        text = serialize_percept(p, TEAMS)
        back = parse_percept(text, p.objects, TEAMS)
        close(back, p)
        assert serialize_percept(back, TEAMS) == text  # text -> percept -> text is exact
    assert "(unum 1) (team left)" in serialize_percept(ps[0], TEAMS)
    assert "(team RoboLog)" in serialize_percept(ps[1], TEAMS)
    assert "(hear 0 self Pass_7)" in serialize_percept(ps[3], TEAMS)


def test_protocol_example_parses():
    text = (
        "(Vision (Flag (id 1_l) (pol 54.3137 -148.083 -0.152227)) (Goal (id 1_r) (pol 54.9749 0.874504 -0.149385)) "
        "(Ball (pol 6.2928 45.0858 -0.94987)) (Player (team robolog) (id 1) (pol 7.33643 37.5782 5.86774)))"
        "(GameState (time 12.4) (playmode PlayOn))(AgentState (pan_tilt -89 -2) (battery 100) (temp 23))"
        "(hear 0.8 -179.99 Pass_7)"
    )
    objects = ("F1L", "F2L", "F1R", "F2R", "G1L", "G2L", "G1R", "G2R", "ball", "left_1", "right_1")
    p = parse_percept(text, objects, ("robolog", "x"))
    assert p.polar("F1L") == pytest.approx([54.3137, math.radians(-148.083), math.radians(-0.152227)])
    assert p.polar("left_1")[0] == 7.33643 and p.polar("G1R") is not None and p.polar("F2R") is None
    assert p.time == 12.4 and p.playmode == "PlayOn" and p.battery == 100
    assert np.degrees(p.pan_tilt) == pytest.approx([-89, -2])
    assert p.hear[0].message == "Pass_7" and math.degrees(p.hear[0].direction) == pytest.approx(-179.99)


def test_action_round_trip_and_unknown_heads():
    a = Action(
        drive=(20.0, 50.0, 0.0),
        kick=(math.radians(30), 80.0),
        pantilt=(math.radians(30), math.radians(-5)),
        say="hi",
        catch=True,
    )
    text = serialize_action(a)
    assert text == "(drive 20 50 0)(kick 30 80)(pantilt 30 -5)(say hi)(catch)"
    back = parse_action(text)
    assert back.drive == a.drive and back.say == "hi"
    assert back.kick == pytest.approx(a.kick) and back.pantilt == pytest.approx(a.pantilt) and back.catch
    assert parse_action("(init (unum 7)(teamname RoboLog))(drive 1 2 3)").drive == (1.0, 2.0, 3.0)
    with pytest.raises(ValueError, match="bad \\(kick"):
        parse_action("(kick 30)")
    with pytest.raises(ValueError, match="bad \\(drive ...\\) at position 0: expected a finite number, got 'nan'"):
        parse_action("(drive nan 0 0)")
    with pytest.raises(ValueError, match="unbalanced"):
        parse_sexp("(drive 1 2 3")


def test_illegal_messages_cannot_be_said_nor_smuggle_commands():
    for text in ("", "x" * 21, "two words", "hi)(beam 0 0 0", "(x", "caf\u00e9", "nul\0", "x" * 1_000_000, 7, b"hi"):
        with pytest.raises(ValueError, match="say message must be|say must be"):
            Action(say=text)
    # what can be constructed serializes to exactly one command per field, which reads back the same
    a = Action(drive=(1e155, -0.0, 3.5), say="Pass_7", catch=True)
    text = serialize_action(a)
    assert [e[0] for e in parse_sexp(text)] == ["drive", "say", "catch"]
    assert parse_action(text) == Action(drive=(1e155, -0.0, 3.5), say="Pass_7", catch=True)


@pytest.mark.parametrize(
    "text, where",
    [
        ("()", "empty expression \\(\\) at position 0"),
        ("(drive 1 2 3)()", "empty expression \\(\\) at position 13"),
        ("drive 1 2 3", "text outside an expression at position 0"),
        ("(drive 1 2", "unbalanced '\\(' at position 0"),
        ("(drive 1 2 3))", "unbalanced '\\)' at position 13"),
        ("((drive) 1)", "must start with a name, at position 0"),
        ("(kick 30)", "bad \\(kick ...\\) at position 0: takes 2 plain values, got 1"),
        ("(init (unum 1))(drive 1 (2) 3)", "bad \\(drive ...\\) at position 15"),
        ("(drive 1 two 3)", "expected a finite number, got 'two'"),
        ("(say a b)", "takes 1 plain values, got 2"),
        ("(say caf\u00e9)", "not printable ASCII"),
        ("(drive nan 0 0)", "expected a finite number, got 'nan'"),
        ("(drive 1e999 0 0)", "expected a finite number, got '1e999'"),
        ("(drive 1_0 0 0)", "expected a finite number, got '1_0'"),
    ],
)
def test_malformed_commands_give_a_value_error_with_the_position(text, where):
    with pytest.raises(ValueError, match=where):
        parse_action(text)


def test_malformed_percepts_give_a_value_error():
    objects = ("F1L", "ball")
    for text in (
        "(Vision (Ball (pol 1 2)))",
        "(GameState (time x) (playmode PlayOn))",
        "(hear 0.2)",
        "(AgentState (battery 100))",
        "(Vision (Flag (id 1) (pol 1 2 3)))",
        "(" * 70_000,
    ):
        with pytest.raises(ValueError):
            parse_percept(text, objects, TEAMS)


@pytest.mark.parametrize(
    "value",
    [
        "123",
        b"abc",
        {1.0, 2.0, 3.0},
        {"x": 1, "y": 2, "z": 3},
        (1.0, True, 0.0),
        ("1", 2, 3),
        5.0,
        iter([1.0, 2.0, 3.0]),
    ],
)
def test_vectors_must_be_sequences_of_numbers(value):
    with pytest.raises(ValueError, match="drive must be a sequence of 3 numbers"):
        Action(drive=value)
