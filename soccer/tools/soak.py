"""`soccer soak`: seeded random 11 v 11 play, checked after every cycle.

Each game lasts 10 minutes (two halves) with all noise on. Every agent, every cycle, either plays as
a scripted chaser or sends random commands: drives, kicks, pantilts and beams outside their ranges
(clamped by the server), catches, and say with legal texts; illegal texts are offered too and must be
refused where commands are built. After every cycle: no exception, no NaN, no MuJoCo warning, the ball
and every player inside the walls, and no two players overlapping (sunk more than 2 cm into each
other) for more than a cycle.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from ..agent.chaser import Chasers
from ..agent.teams import TwoTeams
from ..protocol.actions import Action, Actions
from ..protocol.constants import STEPS_PER_SECOND
from ..seeding import stream
from ..sim.config import GameConfig, Timing
from ..sim.game import Game
from ..sim.roster import Roster
from .bench import machine

CHECKS = ("exceptions", "nan", "mujoco_warnings", "ball_outside", "player_outside", "overlap")
OVERLAP = 0.02  # m of penetration between two players that counts as overlapping
LEGAL = np.array(["pass", "ball_3", "x" * 20, "~!@#$%^&*_+-=[]{}|;:", "go"], dtype=object)
ILLEGAL = ("", "x" * 21, "two words", "hi)(beam 0 0 0", "caf\u00e9", "nul\0")


def _random_actions(rng: np.random.Generator, n: int) -> Actions:
    def mask(p):
        return rng.random(n) < p

    return Actions(
        drive=rng.uniform(-150, 150, (n, 3)),
        drive_mask=mask(0.7),
        kick=np.stack([rng.uniform(-0.5, 1.2, n), rng.uniform(-10, 150, n)], axis=1),
        kick_mask=mask(0.5),
        beam=rng.uniform(-80, 80, (n, 3)),
        beam_mask=mask(0.1),
        pantilt=rng.uniform(-3, 3, (n, 2)),
        pantilt_mask=mask(0.5),
        catch=mask(0.2),
        say=np.where(mask(0.2), rng.choice(LEGAL, n), ""),
    )


def soak(minutes: float, seed: int = 0, progress: bool = False) -> dict:
    """Play seeded 10-minute games until `minutes` of simulated time; count every failed check."""
    counts = dict.fromkeys(CHECKS, 0)
    errors: list[str] = []
    refused = offered = games = cycles = steps = 0
    start = time.perf_counter()
    while steps < minutes * 60 * STEPS_PER_SECOND:
        cfg = GameConfig.draw(seed + games, timing=Timing(half_time_s=300.0, halves=2))
        game = Game(cfg, Roster.full(11, 11))
        chasers = TwoTeams(Chasers(stream(cfg.seed, "team", 0)), Chasers(stream(cfg.seed, "team", 1)))
        rng = np.random.default_rng([seed, games])
        f, r = cfg.field, cfg.bodies.agent_radius
        box = np.array([f.half_length + f.border, f.half_width + f.border])
        overlapping = np.zeros((22, 22), dtype=bool)
        games += 1
        try:
            percepts = game.reset()
            while not game.game_over and steps < minutes * 60 * STEPS_PER_SECOND:
                acts = Actions.where(rng.random(22) < 0.5, _random_actions(rng, 22), chasers.act(percepts))
                for text in ILLEGAL:  # every illegal text is refused where commands are built
                    offered += 1
                    try:
                        Action(say=text)
                    except ValueError:
                        refused += 1
                before = game.world.step_index
                percepts = game.step(acts).percepts
                cycles += 1
                steps += game.world.step_index - before
                w = game.world
                pos, ball = w.player_pos[:, :2], w.ball_pos
                counts["nan"] += int(not (np.isfinite(w.data.qpos).all() and np.isfinite(w.data.qvel).all()))
                counts["mujoco_warnings"] += int(sum(w.data.warning[i].number for i in range(len(w.data.warning))))
                counts["ball_outside"] += int(np.any(np.abs(ball[:2]) > box) or ball[2] < 0 or ball[2] > f.wall_height)
                counts["player_outside"] += int(np.any(np.abs(pos) > box))
                gap = np.linalg.norm(pos[:, None] - pos[None], axis=2) + np.eye(22) * 99
                now = gap < 2 * r - OVERLAP
                counts["overlap"] += int(np.sum(np.triu(now & overlapping)))
                overlapping = now
        except Exception as e:  # counted, and the next game starts
            counts["exceptions"] += 1
            errors.append(f"game {games} (seed {seed + games - 1}) at {game.world.time:.2f} s: {e!r}")
        if progress:
            print(f"  {steps / STEPS_PER_SECOND / 60:6.1f} of {minutes:g} simulated minutes", file=sys.stderr)
    return {
        "minutes": steps / STEPS_PER_SECOND / 60,
        "games": games,
        "cycles": cycles,
        "wall_seconds": time.perf_counter() - start,
        "counts": counts,
        "errors": errors,
        "illegal_messages_offered": offered,
        "illegal_messages_refused": refused,
        "seed": seed,
        "machine": machine(),
    }
