"""Shared fixtures: real MuJoCo worlds, never mocks; and the `locked` mark's rule."""

import dataclasses
import re
import signal
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

from soccer.protocol.actions import Actions
from soccer.protocol.constants import Noise
from soccer.sim.config import GameConfig
from soccer.sim.game import Game
from soccer.sim.roster import Roster
from soccer.sim.world import World

# property tests draw the same examples on every run (a fixed seed, no example database), with no
# per-example deadline (CI machines differ in speed); a failure prints the example that made it
settings.register_profile("soccer3d", derandomize=True, database=None, deadline=None)
settings.load_profile("soccer3d")


def config(seed=0, noise=None, **kwargs) -> GameConfig:
    cfg = GameConfig.draw(seed, field_size=(105.0, 68.0), ball_mass=0.43, **kwargs)
    return cfg if noise is None else dataclasses.replace(cfg, noise=noise)


def make_world(left=1, right=0, noise=None, seed=0, **kwargs) -> World:
    return World(config(seed, noise, **kwargs), Roster.full(left, right))


def make_game(left=1, right=0, noise=None, seed=0, refereed=True, **kwargs) -> Game:
    return Game(config(seed, noise, refereed=refereed, **kwargs), Roster.full(left, right))


def step(game: Game, actions):
    """One cycle with a list of Action (or None) per agent: its percepts."""
    return game.step(Actions.of(list(actions))).percepts


def soccer_process(args, cwd) -> subprocess.Popen:
    """`python -m soccer ARGS` as a user starts it from a terminal: with Ctrl-C (SIGINT) at its default
    even when the tests themselves run in the background, where shells start jobs ignoring SIGINT
    (and an ignored signal stays ignored in the processes they start)."""
    return subprocess.Popen(
        [sys.executable, "-m", "soccer", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=cwd,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def std_within(samples, sigma, k=3.0) -> tuple[bool, float, float]:
    """Whether the sample standard deviation is within k standard errors of sigma.
    For normal samples the standard error of s is sigma / sqrt(2 (n - 1))."""
    samples = np.asarray(samples, float)
    s = samples.std(ddof=1)
    se = sigma / np.sqrt(2 * (len(samples) - 1))
    return abs(s - sigma) <= k * se, s, se


@pytest.fixture
def quiet_world():
    return make_world(noise=Noise.off())


@pytest.fixture(scope="module", params=("event", "mujoco"))
def physics(request) -> str:
    """Both ways of stepping the world: event-driven (the default) and MuJoCo's steps throughout."""
    return request.param


LOCK = Path(__file__).resolve().parents[1] / "requirements.txt"
# the distributions whose versions a game's bits depend on
PHYSICS_LIBRARIES = ("mujoco", "numpy")


def locked_differences() -> list[str]:
    """Why the locked answers cannot be given here: the physics libraries installed differ from the
    lock file's (empty when they agree). The tests compute those answers through `soccer`, which runs
    in the portable mode, so they hold on any x86-64 CPU."""
    if not LOCK.is_file():
        return [f"no lock file at {LOCK}"]
    text = LOCK.read_text()
    out = []
    for dist in PHYSICS_LIBRARIES:
        m = re.search(rf"^{dist}==([^\s;\\]+)", text, flags=re.MULTILINE)
        installed = metadata.version(dist)
        if m is None or m.group(1) != installed:
            out.append(f"{dist} {m.group(1) if m else '?'} is locked, {installed} installed")
    return out


def _shares_a_fixture(item) -> bool:
    """Whether `item` uses a fixture of wider than function scope defined in its own module (an expensive
    result its module's tests share)."""
    module = item.nodeid.split("::")[0]
    return any(
        d.scope != "function" and d.baseid == module
        for defs in item._fixtureinfo.name2fixturedefs.values()
        for d in defs
    )


def pytest_collection_modifyitems(config, items):
    """The schedule of `pytest -n 2 --dist loadgroup`: the tests of a module whose tests share a fixture of
    their own go to one worker together (an `xdist_group`), any other test to whichever worker is free;
    those modules first, then the tests marked `slow`, so that the longest work starts at once instead
    of last. And tests marked `locked` (answers bound to the locked physics) skip, with the reason,
    where this process differs from the lock."""
    grouped = {item.module.__name__ for item in items if _shares_a_fixture(item)}
    for item in items:
        if item.module.__name__ in grouped:
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))
    order = {id(item): k for k, item in enumerate(items)}
    items.sort(key=lambda item: (item.module.__name__ not in grouped, "slow" not in item.keywords, order[id(item)]))
    why = locked_differences()
    if not why:
        return
    skip = pytest.mark.skip(reason="bound to the locked physics: " + "; ".join(why))
    for item in items:
        if "locked" in item.keywords:
            item.add_marker(skip)
