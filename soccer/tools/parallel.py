"""Many games at once: seeded episodes in parallel processes, one per core.

A game runs in one process (MuJoCo and the agents hold the GIL between their C calls), so throughput
scales with processes. `parallel_map` is the one pool of the project (E3 uses it too); `run_games`
plays seeded games headless and reports the aggregate simulated seconds per wall second.

    from soccer.tools.parallel import run_games
    run_games(range(8), seconds=60, policy="chaser")  # 8 one-minute 11 v 11 games on every core
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
from collections.abc import Callable, Iterable, Sequence

import numpy as np

POLICIES = ("random_commands", "chaser")  # what plays: random commands, or the scripted chasers


def _worker_start() -> None:
    """A worker leaves Ctrl-C to its parent, which stops every worker at once, and ends quietly on the
    SIGTERM that does it (not with the parent's handler, which a fork copies)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def parallel_map(fn: Callable, items: Sequence, workers: int | None = None) -> list:
    """[fn(item) for item in items], in order, over `workers` processes (default: one per core);
    `fn` must be a module-level function. One worker runs in this process. Ctrl-C, SIGTERM or an
    error stops every worker at once, dropping the items in flight."""
    workers = workers or os.cpu_count() or 1
    if workers <= 1 or len(items) <= 1:
        return [fn(x) for x in items]
    pool = multiprocessing.get_context("fork").Pool(min(workers, len(items)), initializer=_worker_start)
    try:
        out = pool.map(fn, items, chunksize=1)
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.close()
        pool.join()
    return out


def random_actions(rng: np.random.Generator, n: int):
    """Random drives, full-power kicks and camera turns for every agent (the benchmark's play)."""
    from ..protocol.actions import Actions

    on = np.ones(n, dtype=bool)
    return Actions(
        drive=rng.uniform(-100, 100, (n, 3)),
        drive_mask=on,
        kick=np.tile([0.2, 100.0], (n, 1)),
        kick_mask=on,
        beam=np.zeros((n, 3)),
        beam_mask=~on,
        pantilt=rng.uniform(-0.5, 0.5, (n, 2)),
        pantilt_mask=on,
        catch=~on,
        say=np.full(n, "", dtype=object),
    )


def play_game(
    seed: int, seconds: float = 60.0, physics: str = "event", players: int = 11, policy: str = "random_commands"
) -> dict:
    """One seeded game of `players` a side for `seconds`: random commands from kick-off, or the
    scripted chasers from the start (they beam to their formation before kick-off). Its simulated
    and wall seconds (the engine's only: the agents' time is excluded), the shares of server steps
    with every body in closed form and with some in a cluster model, and the score."""
    from ..agent.chaser import Chasers
    from ..agent.teams import TwoTeams
    from ..seeding import stream
    from ..sim.config import GameConfig
    from ..sim.game import Game
    from ..sim.roster import Roster

    if policy not in POLICIES:
        raise ValueError(f"policy must be one of {', '.join(POLICIES)}, got {policy!r}")
    game = Game(GameConfig.draw(seed, physics=physics), Roster.full(players, players))
    percepts = game.reset()
    if policy == "random_commands":
        game.kick_off()
    rng = np.random.default_rng(seed)
    teams = TwoTeams(Chasers(stream(seed, "team", 0)), Chasers(stream(seed, "team", 1))) if policy == "chaser" else None
    cycles = int(round(seconds / game.config.timing.cycle))
    wall = 0.0
    for _ in range(cycles):
        actions = teams.act(percepts) if teams else random_actions(rng, game.n_agents)
        start = time.perf_counter()
        percepts = game.step(actions).percepts
        wall += time.perf_counter() - start
    w = game.world
    return {"seed": seed, "sim_seconds": w.time, "wall_seconds": wall, "score": list(game.score), **w.stepping_shares()}


def _play(args: tuple) -> dict:
    return play_game(*args)


def run_games(
    seeds: Iterable[int],
    seconds: float = 60.0,
    physics: str = "event",
    players: int = 11,
    policy: str = "random_commands",
    workers: int | None = None,
) -> dict:
    """Play one game per seed, in parallel; the aggregate simulated seconds per wall second (all
    games' simulated time over the wall time of the whole run) and every game's figures."""
    jobs = [(int(s), seconds, physics, players, policy) for s in seeds]
    start = time.perf_counter()
    games = parallel_map(_play, jobs, workers)
    wall = time.perf_counter() - start
    sim = sum(g["sim_seconds"] for g in games)
    return {
        "games": games,
        "workers": min(workers or os.cpu_count() or 1, len(jobs)),
        "sim_seconds": sim,
        "wall_seconds": wall,
        "sim_seconds_per_wall_second": sim / wall,
    }
