"""What makes a served game the game played in the process: the text carries percepts and commands
exactly, and an agent alone acts as it does in its team."""

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from soccer.protocol.actions import FIELDS, Action, Actions
from soccer.protocol.percepts import _PER_AGENT, Percepts
from soccer.protocol.precision import wire_many, wire_round
from soccer.protocol.sexp import parse_action, parse_percept, serialize_action, serialize_percept
from soccer.seeding import stream
from soccer.sim.config import GameConfig
from soccer.sim.game import Game
from soccer.sim.roster import Roster
from soccer.tools.match import build_teams, make_policy, match_config

TEAMS = ("Red", "Blue")


def same(a, b) -> bool:
    if isinstance(a, np.ndarray) and a.dtype != object:
        return np.array_equal(a, b, equal_nan=True)
    return np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e300, max_value=1e300))
def test_a_number_at_wire_precision_prints_and_reads_back_to_the_bit(x):
    v = float(wire_round(x))
    assert float(f"{v:.6g}") == v
    assert abs(v - x) <= 5e-6 * abs(x)  # half a unit of the 6th significant digit, at most
    assert float(wire_round(v)) == v  # rounding twice changes nothing
    (a,) = wire_many((math.radians(x % 360.0), True))
    a = float(a)
    assert math.radians(float(f"{math.degrees(a):.6g}")) == a


def test_a_games_percepts_and_commands_cross_the_text_unchanged():
    """Every percept of a 4 v 4 game of the paper's agents (heard messages included), read back from its
    text, is the percept the game delivered; every command, read back from its text, is what the game
    carries out."""
    cfg = match_config(10.0, GameConfig.draw(3))
    game = Game(cfg, Roster.full(4, 4))
    teams = build_teams(cfg, "fnb", "random")
    p, heard, cycles = game.reset(), 0, 0
    while not game.game_over:
        texts = [serialize_percept(x, TEAMS) for x in p]
        if p.info is not None:
            back = Percepts.of([parse_percept(t) for t in texts])
            assert back.info == p.info
        else:
            back = Percepts.of([parse_percept(t, game.objects, TEAMS) for t in texts])
        for f in (*_PER_AGENT, "time", "playmode", "agent_state", "objects"):
            assert same(getattr(p, f), getattr(back, f)), f
        heard += int((p.hear_message != "").sum())
        actions = teams.act(p)
        carried = Actions.of([actions.at_wire_precision()[i] for i in range(len(actions))])  # masked rows only
        read = Actions.of([parse_action(serialize_action(actions[i])) for i in range(len(actions))])
        for f in FIELDS:
            assert same(getattr(carried, f), getattr(read, f)), f
        p = game.step(actions).percepts
        cycles += 1
    assert heard > 50 and game.game_time == pytest.approx(20.0) and cycles > 100


def alone_and_in_the_team() -> str | None:
    """Each agent of a 3 v 3 game played by a policy of its own, on its percept alone, against what the
    two teams' joined policy commands for it, cycle by cycle: the first difference, or None."""
    cfg = match_config(20.0, GameConfig.draw(5))
    game = Game(cfg, Roster.full(3, 3))
    teams = build_teams(cfg, "fnb", "random")
    alone = [make_policy(("fnb", "random")[s], stream(cfg.seed, "team", int(s))) for s in game.sides]
    p = game.reset()
    while not game.game_over:
        actions = teams.act(p)
        for i, policy in enumerate(alone):
            mine = policy.act(p.take([i]))
            for f in FIELDS:
                if not same(getattr(actions, f)[i : i + 1], getattr(mine, f)):
                    team, own = getattr(actions, f)[i], getattr(mine, f)[0]
                    return f"{game.names[i]} at {game.game_time} s: {f} {team} in the team, {own} alone"
        p = game.step(actions).percepts
    return None


@pytest.mark.slow
def test_an_agent_alone_acts_as_it_does_in_its_team():
    """In the portable mode (the default of every command), where numpy's and BLAS's results do not
    depend on how many agents an array holds."""
    r = subprocess.run(
        [sys.executable, "-m", "soccer.portable", sys.executable, __file__], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_a_command_read_from_text_is_one_an_action_takes():
    a = parse_action("(drive 100 0 0)(kick 20 50)(pantilt 10 -5)(say hello)(catch)(syn)")
    assert isinstance(a, Action) and a.catch and a.say == "hello"
    assert a.kick[0] == math.radians(20.0)


if __name__ == "__main__":
    difference = alone_and_in_the_team()
    print(difference or "the same")
    sys.exit(difference is not None)
