"""Soccer's compiled kernels give their numpy references' numbers, and SOCCER3D_KERNELS picks between
them: bit for bit in the portable mode (where a game must play the same with either), and for the
rounding natively too."""

import os
import subprocess
import sys

import numpy as np
import pytest

from soccer import compiled
from soccer.protocol.precision import wire_round

pytest.importorskip("numba")


def portable(script: str) -> list[str]:
    """What `script` prints, run in a portable process, split into words."""
    r = subprocess.run(
        [sys.executable, "-m", "soccer.portable", sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    )
    return r.stdout.split()


EDGES = [0.0, -0.0, np.nan, np.inf, -np.inf, 1e-300, -5e-17, 5e17, 123456.5, 0.5, 99999.95, 999999.5, 1e-16, 1e17]


def numbers(n: int, seed: int = 5) -> np.ndarray:
    """Magnitudes from 1e-20 to 1e20, the powers of ten and their neighbours, and the edge cases."""
    rng = np.random.default_rng(seed)
    powers = 10.0 ** np.arange(-15, 16)
    return np.concatenate(
        [
            rng.normal(size=n) * 10 ** rng.uniform(-20, 20, n),
            powers,
            np.nextafter(powers, 0),
            np.nextafter(powers, np.inf),
            EDGES,
        ]
    )


def test_the_compiled_rounding_is_the_reference_bit_for_bit(monkeypatch):
    x = numbers(100_000)
    monkeypatch.setenv("SOCCER3D_KERNELS", "numpy")
    assert compiled.kernels() is None
    ref = wire_round(x)
    monkeypatch.setenv("SOCCER3D_KERNELS", "numba")
    assert compiled.kernels() is not None
    got = wire_round(x)
    assert np.array_equal(ref, got, equal_nan=True) and np.array_equal(np.signbit(ref), np.signbit(got))
    view = x[::2]  # a strided view is rounded as its copy is
    assert np.array_equal(wire_round(view), got[::2], equal_nan=True)


# in a portable process: the intercept and kick_to skills by both backends on 5,000 random agents
INTERCEPT = """
import os, numpy as np
from soccer.agent.motion import MotionModel
from soccer.agent.skills import intercept
from soccer.sim.config import GameConfig
cfg = GameConfig.draw(0)
m = MotionModel(cfg.ball_mass, cfg.coefficients)
rng = np.random.default_rng(7)
n = 5000
pos, vel = rng.uniform(-50, 50, (n, 2)), rng.normal(0, 1, (n, 2))
ball, bvel = pos + rng.normal(0, 10, (n, 2)), rng.normal(0, 3, (n, 2))
vel[:100], bvel[100:200], ball[200:300], ball[300:310] = 0.0, 0.0, pos[200:300], np.nan
out = []
for backend in ("numpy", "numba"):
    os.environ["SOCCER3D_KERNELS"] = backend
    out.append([intercept(m, pos, vel, ball, bvel, step=s) for s in (0.1, 0.05)])
# and kick_to's commands for agents around the ball (some on it, some aiming at the ball itself)
from soccer.agent.skills import kick_to_commands
near, ball = rng.normal(0, 0.5, (n, 2)), rng.normal(0, 0.5, (n, 2))
target, power = rng.normal(0, 20, (n, 2)), rng.uniform(1, 100, n)
ball[:50], target[50:100] = near[:50], ball[50:100]
kicks = []
for backend in ("numpy", "numba"):
    os.environ["SOCCER3D_KERNELS"] = backend
    kicks.append(kick_to_commands(m, near, vel, ball, target, power, 0.05))
    kicks.append(kick_to_commands(m, near, vel, ball, target, power, 0.05, bvel))  # a rolling ball, met
same = all(np.array_equal(a, b, equal_nan=True) for x, y in zip(*out) for a, b in zip(x, y))
same &= all(np.array_equal(a, b, equal_nan=True) for a, b in zip(kicks[0] + kicks[1], kicks[2] + kicks[3]))
reached = np.isfinite(out[0][0][1]).mean()
met = (kicks[0][0] != kicks[1][0]).any(axis=1).mean()  # the agents whose drive the ball's roll changes
print(same, reached, met)
"""


def test_the_compiled_skills_are_the_reference_bit_for_bit_in_the_portable_mode():
    same, reached, met = portable(INTERCEPT)
    assert same == "True"
    assert float(reached) > 0.9  # the agents' times are numbers (the NaN balls aside), not all refused
    assert float(met) > 0.1  # agents behind a rolling ball run to meet it (the others kick, round it or are
    # further than MEET): that path is compared too, not only the ball at rest


# in a portable process: 40 cycles of an 11 v 11 game (noisy vision, everyone driving and turning) with
# each backend, every agent's percepts compared
VISION = """
import dataclasses, os, numpy as np
from soccer.protocol.actions import Actions
from soccer.sim.config import GameConfig
from soccer.sim.game import Game
rng = np.random.default_rng(3)
drives = [rng.uniform(-100, 100, (22, 3)) for _ in range(40)]
out = []
for backend in ("numpy", "numba"):
    os.environ["SOCCER3D_KERNELS"] = backend
    game = Game(GameConfig.draw(4))
    p = game.reset()
    seen = []
    for d in drives:
        turn = np.column_stack([d[:, 2] / 200, np.zeros(22)])  # up to a quarter radian a cycle
        acts = dataclasses.replace(Actions.drives(d), pantilt=turn, pantilt_mask=np.ones(22, bool))
        p = game.step(acts).percepts
        seen.append((p.vision, p.seen))
    out.append(seen)
same = all(np.array_equal(a[0], b[0], equal_nan=True) and np.array_equal(a[1], b[1]) for a, b in zip(*out))
print(same, sum(int(s.sum()) for _, s in out[0]))
"""


def test_the_compiled_vision_is_the_reference_bit_for_bit_in_the_portable_mode():
    same, sightings = portable(VISION)
    assert same == "True" and int(sightings) > 10_000  # 40 cycles of 22 agents seeing about half the 41 objects


# in a portable process: 150 cycles of the paper's teams with each backend, every agent's ball filter
# (state, covariance, age), the ball relative to it and its commands compared after every cycle
BALL = """
import os, numpy as np
from soccer.sim.config import GameConfig
from soccer.sim.game import Game
from soccer.tools.match import build_teams
out = []
for backend in ("numpy", "numba"):
    os.environ["SOCCER3D_KERNELS"] = backend
    config = GameConfig.draw(6)
    game, teams = Game(config), build_teams(config, "fnb", "gnb")
    p, beliefs = game.reset(), []
    for _ in range(150):
        acts = teams.act(p)
        wm = (teams.joint or teams.policies[0]).wm
        ball = wm.ball
        beliefs.append((ball.x.copy(), ball.P.copy(), ball.age.copy(), wm.ball_rel.copy(), acts.drive, acts.kick))
        p = game.step(acts).percepts
    out.append(beliefs)
same = all(np.array_equal(a, b, equal_nan=True) for x, y in zip(*out) for a, b in zip(x, y))
print(same, int(np.isfinite(out[0][-1][0][:, 0]).sum()))
"""


def test_the_compiled_ball_filter_and_decisions_are_the_reference_bit_for_bit_in_the_portable_mode():
    same, knowing = portable(BALL)
    assert same == "True" and int(knowing) >= 6  # most of the agents have seen the ball by then


def test_a_number_the_text_rounds_sends_vision_to_the_reference(monkeypatch):
    """An angle below 1e-16 degrees is rounded through the text: the kernel leaves the cycle to the reference."""
    from conftest import make_game

    from soccer.protocol.constants import Noise

    game = make_game(noise=Noise.off())
    w = game.world
    w.teleport([0], [[-10.0, 0.0]], "test")
    ball = np.array([0.0, 1e-17, w.player_pos[0, 2]])  # 10 m ahead, 1e-18 rad to the side, at eye level
    out = []
    for backend in ("numpy", "numba"):
        monkeypatch.setenv("SOCCER3D_KERNELS", backend)
        out.append(game.perception.vision(w.player_pos, ball, np.zeros((1, 2)), rounded=True))
    k = game.perception.objects.index("ball")
    assert 0 < abs(np.degrees(out[0][0][0, k, 1])) < 1e-16  # the case: an angle the text rounds
    assert np.array_equal(out[0][0], out[1][0], equal_nan=True) and np.array_equal(out[0][1], out[1][1])


def test_a_game_compiles_nothing_beyond_what_warm_compiles(monkeypatch):
    """Every kernel is called with the types `warm` gives it (`soccer.compiled.arg`), so that the cache
    `make` fills is all a game needs: nothing compiles mid-game."""
    from soccer import kernels
    from soccer.sim.config import GameConfig
    from soccer.tools.match import match_config, run_match

    monkeypatch.delenv("SOCCER3D_KERNELS", raising=False)
    kernels.warm()
    names = [n for n in dir(kernels) if hasattr(getattr(kernels, n), "signatures") and not n.startswith("_")]
    before = {n: len(getattr(kernels, n).signatures) for n in names}
    assert len(before) >= 7 and all(v >= 1 for v in before.values())
    run_match(match_config(10.0, GameConfig.draw(3)), progress=False)
    assert {n: len(getattr(kernels, n).signatures) for n in names} == before


def test_without_numba_the_references_play():
    """Where numba is missing a game plays on the numpy references (numba looked for once); asking for
    the kernels then says what is missing."""
    script = (
        "import sys; sys.modules['numba'] = None\n"  # import numba raises ImportError
        "from soccer import compiled\n"
        "from soccer.sim.config import GameConfig\n"
        "from soccer.tools.match import match_config, run_match\n"
        "r = run_match(match_config(2.0, GameConfig.draw(1)), progress=False)\n"
        "import os; os.environ['SOCCER3D_KERNELS'] = 'numba'\n"
        "try:\n    compiled.backend()\nexcept ImportError as e:\n    print(str(e).replace(' ', '_'))\n"
        "del os.environ['SOCCER3D_KERNELS']\n"
        "print(compiled.load(), r['complete'])\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("SOCCER3D_KERNELS", "SOCCER3D_LOCALIZATION")}
    run = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    why, backend, complete = run.stdout.split()
    assert "numba_is_not_installed" in why and backend == "numpy" and complete == "True"


def test_the_backend_is_chosen_by_its_variable(monkeypatch):
    monkeypatch.setenv("SOCCER3D_KERNELS", "fortran")
    with pytest.raises(ValueError, match="SOCCER3D_KERNELS must be 'numpy' or 'numba', got 'fortran'"):
        compiled.backend()
    monkeypatch.setenv("SOCCER3D_KERNELS", "numpy")
    assert compiled.backend() == "numpy" and compiled.kernels() is None
    monkeypatch.delenv("SOCCER3D_KERNELS")
    assert compiled.backend() == "numba"
