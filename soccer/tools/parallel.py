"""Many games at once: the backends that map work over processes, and seeded games played in parallel.

A game runs in one process (MuJoCo and the agents hold the GIL between their C calls), so throughput
scales with processes. A backend maps a module-level function over items and yields each result as it
comes: `Local` forks one process per item on this machine, at most `workers` at a time (the default);
`Ray` runs them as Ray tasks, on a local Ray instance or an existing cluster (the `dist` extra). The
caller decides what to run; the backend only maps it. Both play again an item whose worker died (a
killed process, a lost node), at most `attempts` times, and never report an item twice. Ctrl-C, SIGTERM
or an error raised by the function stops every worker at once.

    from soccer.tools.parallel import run_games
    run_games(range(8), seconds=60, policy="chaser")  # 8 one-minute 11 v 11 games on every core
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import sys
import time
import traceback
import warnings
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from multiprocessing.connection import wait

import numpy as np

from ..compiled import load as load_kernels
from .files import STOPS, stops_deferred

POLICIES = ("random_commands", "chaser")  # what plays: random commands, or the scripted chasers
BACKENDS = ("local", "ray")
ATTEMPTS = 3  # times an item is started before its worker's deaths fail the run


class WorkerLost(RuntimeError):
    """An item's worker died (killed, out of memory, its node lost) on each of its attempts."""


@contextlib.contextmanager
def _stops_held():
    """Ctrl-C and SIGTERM held back (not lost) inside the block: a fork runs the at-fork hooks of the
    libraries (logging's among them), which swallow the exception a signal's handler raises in them."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, STOPS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _child(fn: Callable, item, send) -> None:
    """In a forked worker: fn(item), sent to the parent as ("ok", value) or ("error", exception)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # the parent's handler was copied by the fork
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOPS)  # held by the parent while it forked
    try:
        message = ("ok", fn(item))
    except BaseException as e:  # noqa: BLE001 - everything goes to the parent, which decides
        message = ("error", e, traceback.format_exc())
    try:
        send.send(message)
    except Exception:  # an exception that cannot be pickled: its text instead
        send.send(("error", RuntimeError(message[-1] if message[0] == "error" else "unpicklable result"), ""))
    send.close()
    os._exit(0)  # none of the parent's exit handlers


def _ray_running() -> bool:
    """Whether this process is a Ray driver (or worker)."""
    ray = sys.modules.get("ray")
    return ray is not None and ray.is_initialized()


def _lost(on_lost: Callable[[int, str], None] | None, i: int, why: str) -> None:
    if on_lost is None:
        raise WorkerLost(f"item {i}: {why}")
    on_lost(i, why)


class Local:
    """Forked processes on this machine, one per item, at most `workers` at a time (default: one per core);
    with one worker, the items run in this process."""

    name = "local"

    def __init__(self, workers: int | None = None, attempts: int = ATTEMPTS) -> None:
        self.workers = int(workers or os.cpu_count() or 1)
        self.attempts = attempts

    def imap(
        self,
        fn: Callable,
        items: Sequence,
        on_retry: Callable[[int, str], None] | None = None,
        on_lost: Callable[[int, str], None] | None = None,
    ) -> Iterator[tuple[int, object]]:
        """(index, fn(item)) of every item, in the order they finish. `on_retry(index, why)` is told of an
        item started again because its worker died; `on_lost(index, why)` of one whose worker died on
        each of its attempts (the others go on), or without it WorkerLost is raised. In a process that
        runs a Ray driver the items run here, one after another: a fork copies Ray's threads mid-call,
        and the copy can crash (it did, with SIGSEGV)."""
        with stops_deferred():  # loaded here once, not in each forked worker (see soccer.compiled.load)
            load_kernels()
        here = self.workers <= 1
        if not here and _ray_running():
            warnings.warn(
                "Ray runs in this process: the local backend plays its items here, one at a time", stacklevel=2
            )
            here = True
        if here:
            for i, x in enumerate(items):
                yield i, fn(x)
            return
        ctx = multiprocessing.get_context("fork")
        todo, tries, running = deque(range(len(items))), [0] * len(items), {}
        try:
            while todo or running:
                while todo and len(running) < self.workers:
                    i = todo.popleft()
                    tries[i] += 1
                    recv, send = ctx.Pipe(duplex=False)
                    proc = ctx.Process(target=_child, args=(fn, items[i], send), daemon=True)
                    with _stops_held():
                        proc.start()
                    send.close()
                    running[i] = (proc, recv)
                ready = set(wait([o for proc, recv in running.values() for o in (recv, proc.sentinel)]))
                for i in [i for i, (proc, recv) in running.items() if recv in ready or proc.sentinel in ready]:
                    proc, recv = running.pop(i)
                    message = None
                    try:
                        message = recv.recv()
                    except (EOFError, OSError):
                        pass  # it died before it answered
                    except Exception as e:  # an answer that cannot be unpickled here
                        message = ("error", RuntimeError(f"item {i}: its answer cannot be read: {e!r}"), "")
                    recv.close()
                    proc.join()
                    if message is None:
                        why = f"its worker died (exit code {proc.exitcode})"
                        if tries[i] >= self.attempts:
                            _lost(on_lost, i, f"{why} on each of {tries[i]} attempts")
                            continue
                        if on_retry is not None:
                            on_retry(i, why)
                        todo.appendleft(i)
                    elif message[0] == "error":
                        raise message[1]
                    else:
                        yield i, message[1]
        finally:
            for proc, recv in running.values():
                proc.kill()
                proc.join()
                recv.close()

    def close(self) -> None:
        pass


class Ray:
    """Ray tasks: on the cluster at `address` (`ray start --head` made it), or on a Ray instance started
    here with `workers` CPUs (default: every core). The portable mode of this process is passed to every
    worker, so a cluster computes the same games. Ray starts a task again whose worker died."""

    name = "ray"

    def __init__(self, workers: int | None = None, address: str | None = None, attempts: int = ATTEMPTS) -> None:
        try:
            import ray
        except ImportError:
            raise ValueError("--backend ray needs Ray: install the dist extra (`pip install -e '.[dist]'`)") from None
        from .. import portable

        self.ray, self.attempts = ray, attempts
        self.owned = not ray.is_initialized()
        if self.owned:
            keys = ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_NUM_THREADS", "OPENBLAS_CORETYPE", "GLIBC_TUNABLES")
            env = {k: v for k, v in portable.environment().items() if k in keys or k == "SOCCER3D_PORTABLE"}
            env = env if portable.active() else {}
            if os.environ.get("SOCCER3D_LOCALIZATION"):  # the localization backend the driver was told to use
                env["SOCCER3D_LOCALIZATION"] = os.environ["SOCCER3D_LOCALIZATION"]
            options = {"address": address} if address else {"num_cpus": int(workers or os.cpu_count() or 1)}
            ray.init(
                **options,
                include_dashboard=False,
                log_to_driver=False,
                configure_logging=False,
                runtime_env={"env_vars": env} if env else None,
            )
        self.workers = int(workers or ray.cluster_resources().get("CPU", 1))

    def imap(
        self,
        fn: Callable,
        items: Sequence,
        on_retry: Callable[[int, str], None] | None = None,
        on_lost: Callable[[int, str], None] | None = None,
    ) -> Iterator[tuple[int, object]]:
        """(index, fn(item)) of every item, in the order they finish, with at most `workers` tasks in
        flight. Ray itself starts again a task whose worker died (`on_retry` is not told); `on_lost` as
        for `Local.imap`."""
        ray = self.ray
        task = ray.remote(max_retries=self.attempts - 1, retry_exceptions=False)(fn)
        todo, flight = deque(range(len(items))), {}
        try:
            while todo or flight:
                while todo and len(flight) < self.workers:
                    i = todo.popleft()
                    flight[task.remote(items[i])] = i
                done, _ = ray.wait(list(flight), num_returns=1)
                for ref in done:
                    i = flight.pop(ref)
                    try:
                        value = ray.get(ref)
                    except ray.exceptions.RayTaskError as e:
                        raise e.as_instanceof_cause() from None
                    except (ray.exceptions.WorkerCrashedError, ray.exceptions.NodeDiedError) as e:
                        _lost(on_lost, i, f"its worker died on each of {self.attempts} attempts ({type(e).__name__})")
                        continue
                    yield i, value
        finally:
            for ref in flight:
                with contextlib.suppress(Exception):
                    ray.cancel(ref, force=True)

    def close(self) -> None:
        """Stop the Ray instance if this backend started it."""
        if self.owned and self.ray.is_initialized():
            self.ray.shutdown()


def backend(name: str = "local", workers: int | None = None, address: str | None = None) -> Local | Ray:
    """The backend called `name` (one of BACKENDS)."""
    if name == "local":
        if address is not None:
            raise ValueError("--address names a Ray cluster: it needs --backend ray")
        return Local(workers)
    if name == "ray":
        return Ray(workers, address)
    raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {name!r}")


def parallel_map(fn: Callable, items: Sequence, workers: int | None = None, on: Local | Ray | None = None) -> list:
    """[fn(item) for item in items], in order, on the backend `on` (default: `Local(workers)`); `fn` must
    be a module-level function."""
    on = on or Local(workers)
    out = [None] * len(items)
    with contextlib.closing(on.imap(fn, items)) as results:
        for i, value in results:
            out[i] = value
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
