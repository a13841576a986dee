"""A connection's start-up: create, then init; every refusal names its rule and changes nothing."""

from hypothesis import given, settings
from hypothesis import strategies as st

from soccer.sim.handshake import Handshake, Joined, Refusal


def _joined(events):
    return [e.slot.name for e in events if isinstance(e, Joined)]


def test_create_then_init_joins_the_first_team_left_and_the_second_right():
    h = Handshake()
    assert h.receive(1, "(create)") == []
    assert _joined(h.receive(1, "(init (unum 7)(teamname RoboLog))")) == ["left_7"]
    assert _joined(h.receive(2, "(create)(init (teamname Other))")) == ["right_1"]  # no unum: the next free
    assert _joined(h.receive(3, "(create)(init (unum 0)(teamname RoboLog))")) == ["left_1"]
    assert h.players[1].team == "RoboLog" and h.players[2].team == "Other"


def _refusal(events) -> str:
    (event,) = events
    assert isinstance(event, Refusal), event
    return event.reason


def test_init_before_create_a_second_create_and_a_second_init_are_refused():
    h = Handshake()
    assert "before (create)" in _refusal(h.receive(1, "(init (teamname A))"))
    h.receive(1, "(create)")
    assert "second (create)" in _refusal(h.receive(1, "(create)"))
    h.receive(1, "(init (teamname A))")
    assert "second (init" in _refusal(h.receive(1, "(init (teamname A))")) and h.players[1].name == "left_1"


def test_a_third_team_a_duplicate_unum_and_a_twelfth_player_are_refused_and_change_nothing():
    h = Handshake()
    for c, team in enumerate(["A"] * 11 + ["B"]):
        h.receive(c, f"(create)(init (teamname {team}))")
    assert "third team" in _refusal(h.receive(20, "(create)(init (teamname C))"))
    assert "full" in _refusal(h.receive(21, "(create)(init (teamname A))"))
    assert "already taken" in _refusal(h.receive(22, "(create)(init (unum 1)(teamname B))"))
    assert h.roster.teams == ("A", "B") and len(h.players) == 12
    assert _joined(h.receive(22, "(init (unum 2)(teamname B))")) == ["right_2"]  # refused, then tries again


def test_malformed_start_up_text_is_refused_naming_the_rule_and_the_connection_can_go_on():
    h = Handshake()
    assert "unbalanced" in _refusal(h.receive(1, "(create"))
    h.receive(1, "(create)")
    assert "lacks (teamname" in _refusal(h.receive(1, "(init (unum 3))"))
    assert "whole number" in _refusal(h.receive(1, "(init (unum -3)(teamname A))"))
    assert "unum must be in 1..11" in _refusal(h.receive(1, "(init (unum 12)(teamname A))"))
    assert "unknown part" in _refusal(h.receive(1, "(init (team A))"))
    assert "takes no arguments" in _refusal(h.receive(2, "(create now)"))
    assert _joined(h.receive(1, "(init (unum 3)(teamname A))")) == ["left_3"]


def test_commands_before_joining_are_refused_and_after_it_left_to_the_caller():
    h = Handshake()
    assert "before init" in _refusal(h.receive(1, "(drive 10 0 0)"))
    h.receive(1, "(create)(init (teamname A))")
    assert h.receive(1, "(drive 10 0 0)(syn)") == []


@settings(max_examples=200)
@given(
    st.lists(
        st.tuples(
            st.integers(0, 30),
            st.sampled_from(
                ["(create)", "(init (teamname A))", "(init (teamname B))", "(init (teamname C))", "(init (unum 5)"]
                + [f"(init (unum {u})(teamname {t}))" for u in (0, 1, 5, 11, 12) for t in "AB"]
                + ["(drive 1 2 3)", "(create)(create)", ")", "(init (unum x)(teamname A))"]
            ),
        ),
        max_size=80,
    )
)
def test_any_start_up_traffic_keeps_the_rules(traffic):
    """However connections interleave their messages: no exception, at most two teams, at most 11
    players a team, no player twice, and a connection plays at most one player, the one it joined as."""
    h = Handshake()
    joined = {}
    for connection, text in traffic:
        for event in h.receive(connection, text):
            if isinstance(event, Joined):
                assert connection not in joined
                joined[connection] = event.slot
    slots = list(h.players.values())
    assert h.players == joined and len(set(slots)) == len(slots)
    assert len({s.team for s in slots}) <= 2 and all(sum(s.side == side for s in slots) <= 11 for side in (0, 1))
