"""A game's fingerprint: a SHA-256 over every cycle's commands, percepts and world state (positions and
velocities of every body), play mode, score and touches, and the referee's events (as a set: the
order of events within one physics step is not part of a game). Two runs, or two versions of the
code, played the same game exactly if their fingerprints agree: the check that a refactoring
changed nothing, and that a seed decides a game.

`python -m soccer.tools.fingerprint` prints the fingerprints of the reference games: 11 v 11 chasers
for 40 s and 4 v 4 of the paper's agents (fnb v gnb) for 20 s, seeds 0, 1 and 3, on both physics.
Run it in the portable mode (`python -m soccer.portable python -m soccer.tools.fingerprint`) to
compare across machines.
"""

from __future__ import annotations

import dataclasses
import hashlib

import numpy as np

from ..agent.teams import TwoTeams
from ..protocol.actions import FIELDS as ACTION_FIELDS
from ..seeding import stream
from ..sim.config import GameConfig
from ..sim.game import Game
from ..sim.roster import Roster
from .match import make_policy, match_config

PERCEPT_ARRAYS = ("vision", "seen", "pan_tilt", "battery", "hear_time", "hear_direction", "hear_self", "teleported")
REFERENCE = (("chaser", "chaser", 11, 40.0), ("fnb", "gnb", 4, 20.0))


def _update(h, *arrays) -> None:
    for a in arrays:
        a = np.asarray(a)
        h.update(repr(a.tolist()).encode() if a.dtype == object else np.ascontiguousarray(a).tobytes())


def fingerprint(left: str, right: str, players: int, seed: int, physics: str, seconds: float) -> str:
    """The fingerprint (16 hex digits) of `left` v `right` (POLICY names), `players` a side, one game
    of `seconds` in two halves, on `physics`."""
    config = match_config(seconds / 2, dataclasses.replace(GameConfig.draw(seed), physics=physics))
    game = Game(config, Roster.full(players, players))
    teams = TwoTeams(make_policy(left, stream(seed, "team", 0)), make_policy(right, stream(seed, "team", 1)))
    h = hashlib.sha256()
    percepts = game.reset()
    while not game.game_over:
        actions = teams.act(percepts)
        _update(h, *(getattr(actions, f) for f in ACTION_FIELDS))
        cycle = game.step(actions)
        percepts = cycle.percepts
        _update(
            h, *(getattr(percepts, f) for f in PERCEPT_ARRAYS), percepts.hear_message, *game.ground_truth().values()
        )
        h.update(f"{cycle.playmode}{cycle.score}{cycle.touches}".encode())
    h.update(repr(sorted((e.time, e.step, e.kind, e.detail) for e in game.referee.events)).encode())
    return h.hexdigest()[:16]


def main() -> None:
    for left, right, players, seconds in REFERENCE:
        for seed in (0, 1, 3):
            for physics in ("event", "mujoco"):
                print(
                    f"{left} v {right}, {players} a side, {seconds:g} s, seed {seed}, {physics}: "
                    f"{fingerprint(left, right, players, seed, physics, seconds)}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
