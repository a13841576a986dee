"""Property tests of the protocol text in both directions: every valid percept and action survives
text and back; every text, however malformed, either reads as a valid percept or action or raises
the one documented `ProtocolError`, never another exception; and the text's rules are the in-process
types' rules (`Percept` and `Percepts` accept and refuse the same values)."""

import dataclasses
import math
import string

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from soccer.env import SoccerEnv
from soccer.protocol import sexp
from soccer.protocol.actions import MAX_MESSAGE, Action
from soccer.protocol.constants import PAN_LIMIT, TILT_LIMIT, range_of
from soccer.protocol.field import LANDMARK_NAMES
from soccer.protocol.percepts import INFO_FIELDS, GameInfo, Heard, Percept, Percepts
from soccer.protocol.playmodes import PLAY_MODES
from soccer.protocol.sexp import (
    MAX_DEPTH,
    ProtocolError,
    parse_action,
    parse_percept,
    serialize_action,
    serialize_percept,
)
from soccer.sim.config import GameConfig
from soccer.sim.roster import Roster

OBJECTS = (*LANDMARK_NAMES, "ball", *(f"{side}_{u}" for side in ("left", "right") for u in range(1, 12)))
TEAMS = ("RoboLog", "Other")
TOKEN_CHARS = "".join(c for c in string.printable[:94] if c not in "()")  # printable ASCII but space and ( )

messages = st.text(TOKEN_CHARS, min_size=1, max_size=MAX_MESSAGE)
angles = st.floats(-math.pi, math.pi)
times = st.floats(0.0, 1e6)


def bounded(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def game_infos(draw):
    values = {}
    for name in INFO_FIELDS[2:]:
        lo, hi, _, _ = range_of(GameInfo, name)
        values[name] = draw(bounded(lo, hi))
    return GameInfo(unum=draw(st.integers(1, 11)), side=draw(st.sampled_from(["left", "right"])), **values)


@st.composite
def percepts(draw):
    k = len(OBJECTS)
    seen = np.array(draw(st.lists(st.booleans(), min_size=k, max_size=k)))
    vision = np.full((k, 3), np.nan)
    for i in np.flatnonzero(seen):
        vision[i] = (draw(bounded(0.0, 1e6)), draw(angles), draw(angles))
    agent_state = draw(st.booleans())
    if agent_state:
        pan_tilt = np.array([draw(bounded(-PAN_LIMIT, PAN_LIMIT)), draw(bounded(-TILT_LIMIT, TILT_LIMIT))])
        battery, temperature = draw(bounded(0.0, 100.0)), draw(bounded(-1e300, 1e300))
    else:
        pan_tilt, battery, temperature = np.full(2, np.nan), math.nan, math.nan
    hear = []
    if draw(st.booleans()):
        hear.append(Heard(draw(times), None, draw(messages)))
    if draw(st.booleans()):  # a team-mate's (unless the agent heard itself) or an opponent's
        hear.append(Heard(draw(times), draw(angles), draw(messages), own=not hear and draw(st.booleans())))
    return Percept(
        time=draw(times),
        playmode=draw(st.sampled_from(PLAY_MODES)),
        objects=OBJECTS,
        vision=vision,
        seen=seen,
        agent_state=agent_state,
        pan_tilt=pan_tilt,
        battery=battery,
        temperature=temperature,
        hear=tuple(hear),
        info=draw(st.none() | game_infos()),
    )


def assert_close(back: Percept, p: Percept) -> None:
    """Equal to the 6 significant digits of the text (angles: within the rounding of their degrees)."""
    rel = dict(rel=1e-5, abs=1e-300)
    assert (back.time, back.playmode) == (pytest.approx(p.time, **rel), p.playmode)
    assert np.array_equal(back.seen, p.seen)
    np.testing.assert_allclose(back.vision[p.seen], p.vision[p.seen], rtol=1e-5, atol=1e-5)
    assert back.agent_state == p.agent_state
    if p.agent_state:
        np.testing.assert_allclose(back.pan_tilt, p.pan_tilt, rtol=1e-5, atol=1e-5)
        assert back.battery == pytest.approx(p.battery, **rel)
        assert back.temperature == pytest.approx(p.temperature, **rel)
    assert [(h.message, h.direction is None) for h in back.hear] == [(h.message, h.direction is None) for h in p.hear]
    assert (back.info is None) == (p.info is None)
    if p.info is not None:
        assert (back.info.unum, back.info.side) == (p.info.unum, p.info.side)
        assert back.info.as_array() == pytest.approx(p.info.as_array(), **rel)


@settings(max_examples=300)
@given(percepts())
def test_every_valid_percept_survives_its_text(p):
    text = serialize_percept(p, TEAMS)
    back = parse_percept(text, OBJECTS, TEAMS)
    assert_close(back, p)
    assert serialize_percept(back, TEAMS) == text  # text -> percept -> text is exact


actions = st.builds(
    Action,
    drive=st.none() | st.tuples(*[bounded(-1e300, 1e300)] * 3),
    kick=st.none() | st.tuples(bounded(-1e3, 1e3), bounded(-1e300, 1e300)),
    beam=st.none() | st.tuples(*[bounded(-1e300, 1e300)] * 3),
    pantilt=st.none() | st.tuples(bounded(-1e3, 1e3), bounded(-1e3, 1e3)),
    say=st.none() | messages,
    catch=st.booleans(),
)


@settings(max_examples=300)
@given(actions)
def test_every_valid_action_survives_its_text(a):
    text = serialize_action(a)
    back = parse_action(text)
    assert serialize_action(back) == text
    for name in ("drive", "kick", "beam", "pantilt"):
        assert (getattr(back, name) is None) == (getattr(a, name) is None)
        if getattr(a, name) is not None:
            np.testing.assert_allclose(getattr(back, name), getattr(a, name), rtol=1e-5, atol=1e-300)
    assert (back.say, back.catch) == (a.say, a.catch)


# ---------------------------------------------------------------------- malformed text
# atoms a hostile or broken peer would send: the protocol's own words, numbers float() reads but the
# protocol does not, numbers out of every range, and tokens of garbage
WORDS = (
    "Vision",
    "GameState",
    "AgentState",
    "hear",
    "Ball",
    "Flag",
    "Goal",
    "Player",
    "pol",
    "id",
    "team",
    "time",
    "playmode",
    "unum",
    "pan_tilt",
    "battery",
    "temp",
    "self",
    "FieldLength",
    "BallMass",
    "RoboLog",
    "Other",
    "PlayOn",
    "KickOff_Left",
    "left",
    "right",
    "1_l",
    "2_r",
    "3_l",
    "x",
    "drive",
    "kick",
    "beam",
    "say",
    "catch",
    "pantilt",
    "init",
)
NUMBERS = (
    "0",
    "1",
    "7",
    "11",
    "12",
    "-1",
    "100",
    "180",
    "-180",
    "1e999",
    "-1e999",
    "nan",
    "inf",
    "-inf",
    "1_0",
    "0x10",
    "1e-400",
    "105",
    "0.43",
    "1.5e2",
    ".5",
    "5.",
    "+3",
    "--1",
    "1e",
    "infinity",
)
atoms = st.sampled_from(WORDS + NUMBERS) | st.text(TOKEN_CHARS, min_size=1, max_size=8)
sexps = st.recursive(
    atoms,
    lambda inner: st.tuples(atoms, st.lists(inner, max_size=4)).map(lambda x: "(" + " ".join((x[0], *x[1])) + ")"),
    max_leaves=30,
)
texts = st.lists(sexps, min_size=1, max_size=5).map("".join)


def part(head, *values):
    """'(head v1 v2 ...)' of strategies of texts."""
    return st.tuples(*values).map(lambda vs: f"({head} {' '.join(vs)})")


# the protocol's own shape with values that are mostly, not always, what the part holds
good_number = st.floats(0, 100).map(lambda x: f"{x:.6g}")
number = st.one_of(good_number, good_number, good_number, good_number, st.sampled_from(NUMBERS), atoms)
maybe = st.lists(st.none(), max_size=1).map(bool)  # a part given or left out
pol = part("pol", number, number, number)
seen_object = st.one_of(
    part("Ball", pol),
    part("Flag", part("id", st.sampled_from(["1_l", "2_l", "1_r", "3_l", "x"])), pol),
    part("Goal", part("id", st.sampled_from(["1_r", "2_r", "0_l"])), pol),
    part("Player", part("team", st.sampled_from([*TEAMS, "Third"])), part("id", number), pol),
    sexps,
)
vision = st.lists(seen_object, max_size=4).map(lambda xs: "(Vision " + " ".join(xs) + ")")
game_state = st.tuples(
    part("time", number),
    part("playmode", st.sampled_from([*PLAY_MODES[:4], "Halftime"])),
    st.lists(st.sampled_from(["(unum 3)", "(team left)", "(FieldLength 105)", "(BallMass 9)"]), max_size=3),
).map(lambda x: "(GameState " + " ".join((x[0], x[1], *x[2])) + ")")
agent_state = part("AgentState", part("pan_tilt", number, number), part("battery", number), part("temp", number))
heard = part("hear", number, st.sampled_from(["self"]) | number, st.sampled_from(["Pass_7", "(x)", "a b"]))
protocol_like = st.one_of(
    st.lists(st.one_of(vision, game_state, agent_state, heard, sexps), min_size=1, max_size=6).map("".join),
    st.tuples(vision, game_state, st.lists(agent_state | heard, max_size=3)).map(lambda x: x[0] + x[1] + "".join(x[2])),
)


def mutations(text: str):
    """Texts a few edits away from a valid one: a token replaced, a part dropped or doubled, a
    parenthesis added or removed."""
    tokens = text.replace("(", " ( ").replace(")", " ) ").split()

    @st.composite
    def edit(draw):
        out = list(tokens)
        for _ in range(draw(st.integers(1, 3))):
            i = draw(st.integers(0, len(out) - 1))
            kind = draw(st.sampled_from(["replace", "delete", "double", "paren"]))
            if kind == "replace":
                out[i] = draw(atoms)
            elif kind == "delete":
                del out[i]
            elif kind == "double":
                out.insert(i, out[i])
            else:
                out.insert(i, draw(st.sampled_from(["(", ")"])))
            if not out:
                out = ["("]
        return " ".join(out).replace("( ", "(").replace(" )", ")")

    return edit()


VALID = serialize_percept(
    Percept(
        time=12.4,
        playmode="PlayOn",
        objects=OBJECTS,
        vision=np.where(np.arange(len(OBJECTS))[:, None] < 10, [[5.0, 0.5, -0.1]], np.nan),
        seen=np.arange(len(OBJECTS)) < 10,
        agent_state=True,
        pan_tilt=np.array([0.2, 0.1]),
        battery=99.5,
        temperature=23.0,
        hear=(Heard(12.2, None, "Pass_7"), Heard(12.0, 1.0, "go", own=False)),
        info=GameInfo(7, "left", 105, 68, 40, 7.32, 2, 2, 10, 75, 0.22, 10, 0.111, 0.43),
    ),
    TEAMS,
)


def parses_or_refuses(parse, serialize, text):
    """`text` reads as a valid value, whose own text reads back the same; or ProtocolError (anything
    else propagates and fails the test)."""
    try:
        value = parse(text)
    except ProtocolError:
        return None
    again = serialize(value)
    assert serialize(parse(again)) == again
    return value


@settings(max_examples=400)
@given(st.one_of(protocol_like, texts, mutations(VALID), st.text(max_size=200)))
@example("(Vision (Flag (id (x)) (pol 1 2 3)))")
@example("(hear 1 self (beam 1 2 3))")
@example("(GameState (time 1) (playmode (x y)))(Vision)")
def test_percept_text_reads_as_a_valid_percept_or_raises_protocol_error(text):
    p = parses_or_refuses(lambda t: parse_percept(t, OBJECTS, TEAMS), lambda v: serialize_percept(v, TEAMS), text)
    if p is not None:
        assert p.playmode in PLAY_MODES and math.isfinite(p.time) and p.time >= 0
        assert np.isfinite(p.vision[p.seen]).all() and np.isnan(p.vision[~p.seen]).all()


@settings(max_examples=400)
@given(st.one_of(texts, mutations("(drive 20 50 0)(kick 30 80)(pantilt 30 -5)(say hi)(catch)"), st.text(max_size=200)))
def test_action_text_reads_as_a_valid_action_or_raises_protocol_error(text):
    a = parses_or_refuses(parse_action, serialize_action, text)
    if a is not None:
        assert all(math.isfinite(x) for name in ("drive", "kick", "beam", "pantilt") for x in getattr(a, name) or ())


@pytest.mark.parametrize(
    "text, what",
    [
        ("(Vision (Flag (id (x)) (pol 1 2 3)))", "takes plain values"),
        (
            "(GameState (time 1) (playmode PlayOn))(Vision)(hear 1 self " + "(" * 20_000 + "x" + ")" * 20_000 + ")",
            f"nested deeper than {MAX_DEPTH}",
        ),
        ("(GameState (time 1) (playmode PlayOn))(Vision)(hear 1 self (beam 1 2 3))", "a time, a direction or self"),
        ("(GameState (time 1) (playmode (x y)))(Vision)", "takes plain values"),
        ("(GameState (time 1) (playmode Halftime))(Vision)", "playmode must be one of the server's play modes"),
        ("(GameState (time nan) (playmode PlayOn))(Vision)", "expected a finite number, got 'nan'"),
        ("(GameState (time 1) (playmode PlayOn))(Vision (Ball (pol inf nan 1e999)))", "expected a finite number"),
        (
            "(GameState (time 1) (playmode PlayOn))(Vision (Ball (pol 1e999 0 0)))",
            "expected a finite number, got '1e999'",
        ),
        (
            "(GameState (time 1) (playmode PlayOn))(Vision (Ball (pol -1 0 0)))",
            "distance must be finite and in \\[0, inf\\]",
        ),
        ("(GameState (time 1) (playmode PlayOn))(Vision (Ball (pol 1 270 0)))", "angles must be finite and in"),
        ("(GameState (time 1) (playmode PlayOn))(Vision (Ball (pol 1 2 3)) (Ball (pol 1 2 3)))", "ball seen twice"),
        ("(GameState (time 1) (playmode PlayOn))(Vision (Player (team Third) (id 1) (pol 1 2 3)))", "neither of this"),
        ("(GameState (time 1) (playmode PlayOn))(Vision (Player (team Other) (id 12) (pol 1 2 3)))", "a number 1-11"),
        ("(GameState (time 1) (playmode PlayOn))(Vision (Flag (id 3_l) (pol 1 2 3)))", "1_l, 2_l, 1_r or 2_r"),
        ("(GameState (time 1) (playmode PlayOn))(Vision (Tree (pol 1 2 3)))", "not a kind of seen object"),
        ("(GameState (time 1) (playmode PlayOn) (unum 3) (team left))(Vision)", "lacks \\(FieldLength"),
        (
            "(GameState (time 1) (playmode PlayOn))(Vision)(AgentState (pan_tilt 0 45) (battery 100) (temp 23))",
            "tilt must be finite and in",
        ),
        ("(GameState (time 1) (playmode PlayOn))(Vision)(hear 1 self a)(hear 1 self b)", "at most two heard"),
        ("(GameState (time 1) (playmode PlayOn))(Vision)(hear 1 self a)(hear 1 2 b)(hear 1 3 c)", "at most two heard"),
        ("(GameState (time 1) (playmode PlayOn))(GameState (time 1) (playmode PlayOn))(Vision)", "given twice"),
        ("(GameState (time 1) (playmode PlayOn) (time 2))(Vision)", "\\(time ...\\) given twice"),
        ("(GameState (time 1) (playmode PlayOn))(Vision)(See x)", "not a part of a percept"),
        ("(Vision)", "must have a GameState"),
    ],
)
def test_the_malformed_percepts_the_fuzzing_found_are_refused(text, what):
    with pytest.raises(ProtocolError, match=what):
        parse_percept(text, OBJECTS, TEAMS)


def test_protocol_error_is_a_value_error_for_every_entry_point():
    assert issubclass(ProtocolError, ValueError)
    for call in (
        lambda: parse_action("(drive 1_0 0 0)"),
        lambda: parse_action("(say caf\u00e9)"),
        lambda: parse_action("(" * (MAX_DEPTH + 1)),
        lambda: parse_percept(7, OBJECTS, TEAMS),
    ):
        with pytest.raises(ProtocolError):
            call()


# ---------------------------------------------------------------------- one set of rules
def one_agent(time, playmode, vision, seen, agent_state, pan_tilt, battery):
    """The same values as a `Percept` and as a one-agent `Percepts`: (accepted?, accepted?)."""
    outcomes = []
    for make in (
        lambda: Percept(
            time=time,
            playmode=playmode,
            objects=("ball",),
            vision=vision,
            seen=seen,
            agent_state=agent_state,
            pan_tilt=pan_tilt,
            battery=battery,
            temperature=23.0 if agent_state else math.nan,
        ),
        lambda: Percepts(
            time=time,
            playmode=playmode,
            objects=("ball",),
            vision=vision[None],
            seen=seen[None],
            agent_state=agent_state,
            pan_tilt=pan_tilt[None],
            battery=np.array([battery]),
            hear_time=np.full((1, 2), np.nan),
            hear_direction=np.full((1, 2), np.nan),
            hear_self=np.zeros((1, 2), bool),
            hear_message=np.full((1, 2), "", dtype=object),
            info=None,
            teleported=np.zeros(1, bool),
        ),
    ):
        try:
            make()
            outcomes.append(True)
        except ValueError:
            outcomes.append(False)
    return outcomes


anything = st.floats() | st.sampled_from([0.0, math.pi, -math.pi, 100.0, TILT_LIMIT, 4.0, -1.0])


@settings(max_examples=300)
@given(
    time=anything,
    playmode=st.sampled_from([*PLAY_MODES[:3], "Halftime", ""]),
    d=anything,
    theta=anything,
    phi=anything,
    seen=st.booleans(),
    agent_state=st.booleans(),
    pan=anything,
    tilt=anything,
    battery=anything,
)
def test_percept_and_percepts_accept_and_refuse_the_same_values(
    time, playmode, d, theta, phi, seen, agent_state, pan, tilt, battery
):
    vision = np.array([[d, theta, phi]])
    single, batch = one_agent(time, playmode, vision, np.array([seen]), agent_state, np.array([pan, tilt]), battery)
    assert single == batch
    valid = (
        0 <= time < math.inf
        and playmode in PLAY_MODES
        and (
            np.isfinite(vision).all() and d >= 0 and max(abs(theta), abs(phi)) <= math.pi
            if seen
            else np.isnan(vision).all()
        )
        and (
            abs(pan) <= PAN_LIMIT and abs(tilt) <= TILT_LIMIT and 0 <= battery <= 100
            if agent_state
            else math.isnan(pan) and math.isnan(tilt) and math.isnan(battery)
        )
    )
    assert single == valid


def test_an_observation_that_breaks_the_rules_is_refused(quiet_env_observation):
    obs, objects = quiet_env_observation
    assert len(Percepts.from_observation(obs, objects)) == len(obs["vision"])
    for key, value, what in (
        ("time", np.float64(np.nan), "time must be a finite number"),
        ("playmode", np.int64(-1), "playmode must be one of"),
        ("hear_message", np.full_like(obs["hear_message"], "two words"), "say message"),
    ):
        with pytest.raises(ValueError, match=what):
            Percepts.from_observation({**obs, key: value}, objects)


@pytest.fixture(scope="module")
def quiet_env_observation():
    env = SoccerEnv(GameConfig.draw(0), Roster.full(2, 1))
    ts = env.reset()
    return ts.observation, env.objects


@given(st.text(alphabet="0123456789.eE+-_naifxINy ", min_size=1, max_size=12).filter(lambda t: " " not in t))
def test_a_number_is_read_as_the_grammar_of_g_says(atom):
    """What the reader takes for a number is exactly what C's %g can write (sexp._NUMBER), finite."""
    from soccer.protocol.sexp import _NUMBER, Expr, _number

    expected = _NUMBER.fullmatch(atom) is not None and math.isfinite(float(atom))
    expr = Expr(["kick", atom])
    expr.pos = 0
    try:
        value = _number(expr, atom)
    except ProtocolError:
        assert not expected
    else:
        assert expected and value == float(atom)


def read_strictly(text):
    """What the strict reading (every expression built and checked) makes of `text`: a percept or the error."""
    try:
        return sexp._percept(sexp.parse_sexp(text), OBJECTS, TEAMS)
    except ProtocolError as e:
        return str(e)


def read(text):
    try:
        return parse_percept(text, OBJECTS, TEAMS)
    except ProtocolError as e:
        return str(e)


def assert_same_reading(a, b) -> None:
    if isinstance(a, str) or isinstance(b, str):
        assert a == b
        return
    for field in dataclasses.fields(Percept):
        x, y = getattr(a, field.name), getattr(b, field.name)
        if isinstance(x, np.ndarray):
            assert np.array_equal(x, y, equal_nan=True), field.name
        else:
            assert x == y or (x != x and y != y), field.name


def test_a_percept_as_the_server_writes_it_is_read_by_the_fast_path():
    assert sexp._fast_vision(VALID, OBJECTS, TEAMS) is not None
    assert sexp._fast_vision(VALID.replace("(pol ", "(pol  "), OBJECTS, TEAMS) is None  # not as written
    assert_same_reading(read(VALID), read_strictly(VALID))


@settings(max_examples=400)
@given(st.one_of(percepts().map(lambda p: serialize_percept(p, TEAMS)), mutations(VALID), protocol_like))
@example(VALID.replace("(id 2_l)", "(id 2_L)"))
@example(VALID.replace("(pol 5 ", "(pol 5_0 "))
@example(VALID.replace("(pol 5 ", "(pol 1e999 "))
@example(VALID.replace("(pol 5 ", "(pol nan "))
@example(VALID.replace("(Vision", "(Vision (Ball (pol 1 2 3))"))
@example(VALID.replace("(GameState", "(Vision)(GameState"))
@example(VALID.replace("(time 12.4)", "(time x)"))
def test_the_fast_path_reads_what_the_strict_reading_reads(text):
    """Percept for percept and error for error, where the fast path applies and where it does not."""
    assert_same_reading(read(text), read_strictly(text))
