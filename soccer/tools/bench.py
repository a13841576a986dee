"""`soccer bench world|localization|decision`: the environment against raw MuJoCo and dm_control's soccer,
the compiled filter against its numpy reference, the classifiers against scikit-learn; measured in the same run on this
machine."""

from __future__ import annotations

import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

from ..env import SoccerEnv
from ..protocol.constants import DT
from ..sim.config import GameConfig
from .parallel import random_actions


def machine() -> dict:
    """The machine a measurement ran on."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(), "mujoco": mujoco.__version__}


def bench_env(seconds: float, seed: int = 0, physics: str = "event") -> tuple[float, SoccerEnv, dict]:
    """Sim seconds per wall second of the dm_env environment, 11 v 11 with random commands and
    every agent's percepts. Also returns the environment and what the raw replay needs: the starting
    state and the drive forces of every cycle."""
    env = SoccerEnv(GameConfig.draw(seed, physics=physics))
    rng = np.random.default_rng(seed)
    env.reset()
    env.game.kick_off()
    world = env.game.world
    d = world.data
    start_state = (d.qpos.copy(), d.qvel.copy())
    cycle = env.game.config.timing.cycle
    cycles = int(round(seconds / cycle))
    actions = [random_actions(rng, env.n_agents) for _ in range(cycles)]
    drive = np.empty((cycles, world.model.nv))
    start = time.perf_counter()
    for k, a in enumerate(actions):
        env.step(a)
        drive[k] = d.qfrc_applied  # cheap, and the same in both runs
    wall = time.perf_counter() - start
    return cycles * cycle / wall, env, {"state": start_state, "drive": drive}


def bench_raw(env: SoccerEnv, replay: dict) -> float:
    """Sim seconds per wall second of bare mj_step on the same model, from the same state, with the
    drive forces the environment applied: what MuJoCo alone costs."""
    config = env.game.config
    m = env.game.world.model
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = replay["state"]
    mujoco.mj_forward(m, d)
    nstep = config.timing.steps_per_percept * config.contact.substeps
    start = time.perf_counter()
    for f in replay["drive"]:
        d.qfrc_applied[:] = f
        mujoco.mj_step(m, d, nstep=nstep)
    return len(replay["drive"]) * config.timing.cycle / (time.perf_counter() - start)


def bench_dm_control(seconds: float, seed: int = 0) -> float:
    """Sim seconds per wall second of dm_control's 2 v 2 BoxHead soccer with random actions."""
    os.environ.setdefault("MUJOCO_GL", "disable")
    from dm_control.locomotion import soccer as dm_soccer

    env = dm_soccer.load(team_size=2, time_limit=1e6, random_state=seed, terminate_on_goal=False)
    rng = np.random.default_rng(seed)
    spec = env.action_spec()
    env.reset()
    dt = env.control_timestep()
    steps = int(round(seconds / dt))
    acts = [[rng.uniform(s.minimum, s.maximum) for s in spec] for _ in range(steps)]
    start = time.perf_counter()
    for a in acts:
        env.step(a)
    return steps * dt / (time.perf_counter() - start)


MATCH_SECONDS = 60.0
MATCH_SEEDS = 4  # scripted matches of seeds seed .. seed + 3, one timed round each but the first


def _match_speed(seed: int, physics: str) -> float:
    """Sim seconds per wall second of the engine in a scripted match (`play_game`)."""
    from .parallel import play_game

    g = play_game(seed, MATCH_SECONDS, physics, policy="chaser")
    return g["sim_seconds"] / g["wall_seconds"]


def bench_world(seconds: float = 20.0, seed: int = 0, workers: int = 1, rounds: int = 3) -> dict:
    """The event-driven and the pure-MuJoCo environment, in random play (`seconds`) and in a 60 s
    scripted 11 v 11 match from its start, interleaved over `rounds` (medians), beside raw mj_step
    of the same model and dm_control's soccer; the match's ratio also for the games of the next
    seeds (it depends on the game); with `workers` > 1, also the aggregate of 2 W games on W
    processes against W games on one."""
    from .parallel import play_game, run_games

    random = {"event": [], "mujoco": []}
    match = {"event": [], "mujoco": []}
    raw, shares = [], {"random": [], "match": [], "match_cluster": [], "random_cluster": []}
    for r in range(rounds):
        for physics in ("event", "mujoco"):
            print(
                f"  round {r + 1}/{rounds}: {physics}, {seconds:g} s of random commands and a {MATCH_SECONDS:g} s "
                "scripted match ...",
                file=sys.stderr,
            )
            x, env, replay = bench_env(seconds, seed, physics)
            random[physics].append(x)
            g = play_game(seed, MATCH_SECONDS, physics, policy="chaser")
            match[physics].append(g["sim_seconds"] / g["wall_seconds"])
            if physics == "event":
                random_shares = env.game.world.stepping_shares()
                shares["random"].append(random_shares["closed_form_share"])
                shares["random_cluster"].append(random_shares["cluster_share"])
                shares["match"].append(g["closed_form_share"])
                shares["match_cluster"].append(g["cluster_share"])
            else:
                raw.append(bench_raw(env, replay))
    # the match's ratio depends on its game (how much the chasers crowd): one game of each other seed,
    # after a first play of it that compiles its cluster models (as the rounds above do for `seed`)
    by_seed = {seed: float(np.median(np.array(match["event"]) / np.array(match["mujoco"])))}
    for other in range(seed + 1, seed + MATCH_SEEDS):
        print(
            f"  the {MATCH_SEEDS}-seed spread: a {MATCH_SECONDS:g} s scripted match of seed {other} "
            "on both physics ...",
            file=sys.stderr,
        )
        play_game(other, MATCH_SECONDS, "event", policy="chaser")
        by_seed[other] = _match_speed(other, "event") / _match_speed(other, "mujoco")
    print("  dm_control soccer 2 v 2 ...", file=sys.stderr)
    z = bench_dm_control(min(seconds, 10.0), seed)
    med = {k: {p: float(np.median(v)) for p, v in d.items()} for k, d in (("random", random), ("match", match))}
    y = float(np.median(raw))
    out = {
        "sim_seconds_per_wall_second": med["random"]["event"],
        "mujoco_sim_seconds_per_wall_second": med["random"]["mujoco"],
        "match_sim_seconds_per_wall_second": med["match"]["event"],
        "match_mujoco_sim_seconds_per_wall_second": med["match"]["mujoco"],
        "raw_mj_step_sim_seconds_per_wall_second": y,
        "dm_control_soccer_2v2_sim_seconds_per_wall_second": z,
        "event_over_mujoco": {
            "random": float(np.median(np.array(random["event"]) / np.array(random["mujoco"]))),
            "match": float(np.median(np.array(match["event"]) / np.array(match["mujoco"]))),
        },
        "match_event_over_mujoco_by_seed": {
            "seeds": {str(k): v for k, v in by_seed.items()},
            "median": float(np.median(list(by_seed.values()))),
        },
        "closed_form_share": {"random": float(np.median(shares["random"])), "match": float(np.median(shares["match"]))},
        "cluster_share": {
            "random": float(np.median(shares["random_cluster"])),
            "match": float(np.median(shares["match_cluster"])),
        },
        "env_over_raw": med["random"]["event"] / y,
        "env_over_dm_control_2v2": med["random"]["event"] / z,
        "targets": "event_over_mujoco at least 2.0 (random) and 1.5 (match)",
        "players": 22,
        "physics": f"Euler, {GameConfig().contact.substeps} substeps of "
        f"{DT / GameConfig().contact.substeps * 1000:g} ms (mujoco); closed form between contacts (event)",
        "seconds_simulated": seconds,
        "rounds": rounds,
        "machine": machine(),
    }
    if workers > 1:
        print(f"  {2 * workers} random games on 1 and on {workers} processes ...", file=sys.stderr)
        one = run_games(range(seed, seed + workers), seconds, workers=1)
        many = run_games(range(seed, seed + 2 * workers), seconds, workers=workers)
        out["parallel"] = {
            "workers": workers,
            "games": 2 * workers,
            "sim_seconds_per_wall_second": many["sim_seconds_per_wall_second"],
            "one_process_sim_seconds_per_wall_second": one["sim_seconds_per_wall_second"],
            "speedup": many["sim_seconds_per_wall_second"] / one["sim_seconds_per_wall_second"],
        }
    return out


def bench_localization(
    particles=(100, 1000, 10000), cycles: int = 40, seed: int = 0, rounds: int = 3, start: bool = True
) -> dict:
    """Microseconds per filter update (predict and correct, with the Localizer's bookkeeping) of the 22
    agents of a scripted match, by the compiled kernel and by the numpy reference on the same recorded
    percepts: the best of `rounds` alternating rounds of each, from fresh filters (the same work every
    round). With `start`, also what numba costs a process: its import, the kernel's first compilation
    (in an empty cache) and its first call from the on-disk cache, each in a fresh interpreter."""
    from ..agent.chaser import Chasers
    from ..agent.localizer import Localizer, filter_params
    from ..agent.teams import TwoTeams
    from ..seeding import stream
    from ..sim.game import Game

    game = Game(GameConfig.draw(seed))
    teams = TwoTeams(Chasers(stream(seed, "team", 0)), Chasers(stream(seed, "team", 1)))
    first = percepts = game.reset()
    sequence = []
    while len(sequence) < cycles + 10:  # the first 10 s of play, after kick-off
        actions = teams.act(percepts)
        percepts = game.step(actions).percepts
        if game.playmode not in ("BeforeKickOff",):
            sequence.append((percepts, actions))
    sequence = sequence[-cycles:]

    def time_one(params):
        """Microseconds per cycle of a localizer of all agents, on the recorded sequence."""
        loc = Localizer(first, stream(seed, "bench"), params)
        start = time.perf_counter()
        for percepts, actions in sequence:
            loc.commanded(actions)
            loc.observe(percepts)
        return (time.perf_counter() - start) / len(sequence) * 1e6

    backends = ("numba", "numpy")
    out: dict = {
        "agents": game.n_agents,
        "cycles": cycles,
        "rounds": rounds,
        "per_update_us": {b: {} for b in backends},
    }
    out["numba_over_numpy"] = {}
    for n in particles:
        print(f"  localization, {n} particles per agent ...", file=sys.stderr)
        params = {b: filter_params(first, particles=n, backend=b) for b in backends}
        time_one(params["numba"])  # compiled (or loaded) before timing
        timings = [[time_one(params[b]) for b in backends] for _ in range(rounds)]
        best = dict(zip(backends, (min(t) for t in zip(*timings))))
        for b in backends:
            out["per_update_us"][b][n] = best[b]
        out["numba_over_numpy"][n] = best["numpy"] / best["numba"]
    if start:
        out["numba_start"] = _numba_start()
    out["target"] = "22 x 100 at most 250 us per update by the kernel, the numpy reference beside it"
    out["machine"] = machine()
    return out


def _numba_start() -> dict:
    """Seconds a fresh interpreter spends importing numba, compiling the kernel into an empty cache, and
    loading it from that cache in the next interpreter."""
    import subprocess
    import tempfile

    probe = (
        "import time, json; t = time.perf_counter(); import numba; i = time.perf_counter() - t; "
        "from localization import kernel; t = time.perf_counter(); kernel.warm(); "
        "print(json.dumps([i, time.perf_counter() - t]))"
    )
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        runs = [
            json.loads(
                subprocess.run(
                    [sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True
                ).stdout
            )
            for _ in range(2)
        ]
    return {"import_s": runs[1][0], "compile_s": runs[0][1], "cached_first_call_s": runs[1][1]}


def _best_us(fn, repeat: int) -> float:
    """The best of 5 rounds of `repeat` calls, microseconds per call."""
    best = math.inf
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(repeat):
            fn()
        best = min(best, (time.perf_counter() - start) / repeat * 1e6)
    return best


def bench_decision(examples: int = 100_000, seed: int = 0) -> dict:
    """One receiver choice (3 team-mates x 4 opponents: the attributes, the classifier, eq. 56) and
    training throughput, for the fuzzy and Gaussian naive Bayes and scikit-learn's GaussianNB on the
    same data in the same run."""
    from sklearn.naive_bayes import GaussianNB

    from decision.naive_bayes import FuzzyNaiveBayes, GaussianNaiveBayes

    from ..agent.passing import FEATURES, HAND_PARTITIONS, choose_receiver, pass_features

    rng = np.random.default_rng(seed)
    # training data in the ranges of E3's training scenario, labelled by a noisy rule
    X = np.column_stack(
        [
            rng.uniform(0.4, 2.0, examples),
            rng.uniform(2, 20, examples),
            rng.uniform(2, 20, examples),
            rng.uniform(0, np.pi, examples),
            rng.uniform(0, np.pi / 6, examples),
        ]
    )
    y = np.where(X[:, 2] - X[:, 1] + 10 * X[:, 4] + rng.normal(0, 3, examples) > 0, "SUCCESS", "MISS")
    models = {
        "fnb": FuzzyNaiveBayes(HAND_PARTITIONS),
        "gnb": GaussianNaiveBayes(len(FEATURES)),
        "sklearn_gaussian_nb": GaussianNB(),
    }
    out: dict = {"examples": examples, "train_examples_per_s": {}, "choice_us": {}}
    print(f"  training on {examples} examples ...", file=sys.stderr)
    for name, m in models.items():
        out["train_examples_per_s"][name] = examples / (_best_us(lambda m=m: m.fit(X, y), 1) * 1e-6)
    ball = rng.uniform(-1, 1, (1, 2))
    mates, opponents = rng.uniform(-20, 20, (1, 3, 2)), rng.uniform(-20, 20, (1, 4, 2))
    print("  one receiver choice, 3 x 4 ...", file=sys.stderr)
    for name, m in models.items():
        k = list(m.classes_).index("SUCCESS")

        def choose(m=m, k=k):
            f = pass_features(ball, mates, opponents)  # (1, 3, 4, 5)
            p = m.predict_proba(f.reshape(12, 5))[:, k].reshape(1, 3, 4)
            return choose_receiver(p)

        out["choice_us"][name] = _best_us(choose, 2000)
    sk = "sklearn_gaussian_nb"
    out["gnb_over_sklearn"] = {
        "train": out["train_examples_per_s"]["gnb"] / out["train_examples_per_s"][sk],
        "choice": out["choice_us"][sk] / out["choice_us"]["gnb"],
    }
    out["machine"] = machine()
    return out


class _Timers:
    """Wall time spent in named functions, by patching them (`(owner, attribute, layer)`), for the
    length of a `with` block; a layer's time excludes the layers timed inside it."""

    def __init__(self, targets) -> None:
        self.targets = targets
        self.total: dict[str, float] = {layer: 0.0 for _, _, layer in targets}
        self._stack: list[list[float]] = []

    def _wrap(self, fn, layer):
        def timed(*args, **kwargs):
            start = time.perf_counter()
            self._stack.append([0.0])
            try:
                return fn(*args, **kwargs)
            finally:
                inner = self._stack.pop()[0]
                spent = time.perf_counter() - start
                self.total[layer] += spent - inner
                if self._stack:
                    self._stack[-1][0] += spent

        return timed

    def __enter__(self):
        self._saved = [(owner, name, getattr(owner, name)) for owner, name, _ in self.targets]
        for (owner, name, layer), (_, _, fn) in zip(self.targets, self._saved):
            setattr(owner, name, self._wrap(fn, layer))
        return self

    def __exit__(self, *exc) -> None:
        for owner, name, fn in self._saved:
            setattr(owner, name, fn)


def bench_match(half: float = 300.0, seed: int = 0, left: str = "fnb", right: str = "gnb", rounds: int = 3) -> dict:
    """Simulated seconds per wall second of a whole 11 v 11 match with every agent's stack, without
    recording and with it (each the median of `rounds` plays of the same game: the same seed and
    commands give the same game), and of the world alone replaying the same commands (median of
    `rounds`); and the cost of one 0.2 s cycle by layer, from one more recorded play with timers."""
    import tempfile

    from ..agent import paper_team
    from ..agent.belief import Belief
    from ..agent.localizer import Localizer
    from ..agent.paper_team import PaperTeam
    from ..protocol.actions import Actions
    from ..protocol.percepts import Percepts
    from ..sim.game import Game
    from ..sim.perception import Perception
    from ..sim.roster import Roster
    from . import match as match_tool
    from .match import match_config, run_match

    config = match_config(half, GameConfig.draw(seed))
    print(f"  {left} v {right}, 2 x {half:g} s, no recording ...", file=sys.stderr)
    commands = []

    layers = [
        (Game, "step", "world"),
        (Perception, "sense", "perception"),
        (Localizer, "observe", "localization"),
        (Localizer, "commanded", "localization"),
        (Belief, "update", "world model"),
        (PaperTeam, "_decide", "decisions"),
        (match_tool, "_record", "recording"),
        (Actions, "__post_init__", "checks"),  # every Actions and Percepts is checked where it is built
        (Percepts, "__post_init__", "checks"),
        (match_tool, "localization_errors", "match loop"),  # what the match driver scores and counts
        (match_tool.Tally, "cycle", "match loop"),
        (Game, "ground_truth", "match loop"),
    ]
    layers += [
        (paper_team, name, "skills")
        for name in (
            "goto_drive",
            "intercept",
            "kick_to_commands",
            "kick_power_for",
            "dribble_kick_power",
            "look_at_ball",
        )
    ]
    from ..compiled import backend as compiled_backend
    from ..compiled import load

    backend = load()  # numba's import and the kernels' load, before any timing
    plain = run_match(config, left, right, progress=False, on_cycle=lambda cycle: commands.append(cycle.actions))
    speeds = [plain["sim_seconds_per_wall_second"]]
    for r in range(1, rounds):
        print(f"  the same match again ({r + 1}/{rounds}) ...", file=sys.stderr)
        again = run_match(config, left, right, progress=False)
        if again["score"] != plain["score"] or again["sim_time"] != plain["sim_time"]:
            raise RuntimeError("the same match played twice differed: the game is not deterministic")
        speeds.append(again["sim_seconds_per_wall_second"])
    from . import recording  # noqa: F401  rerun's import (about 1 s), before any timing

    recorded_speeds = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(rounds):
            print(f"  the same match with its recording ({r + 1}/{rounds}) ...", file=sys.stderr)
            recorded = run_match(config, left, right, rrd=Path(tmp) / f"bench{r}.rrd", progress=False)
            recorded_speeds.append(recorded["sim_seconds_per_wall_second"])
        print("  the same match with its recording, timed by layer ...", file=sys.stderr)
        with _Timers(layers) as timers:  # the timers' own cost is in this run only
            run_match(config, left, right, rrd=Path(tmp) / "timed.rrd", progress=False)
    print("  the world alone, replaying the commands ...", file=sys.stderr)
    world = []
    for _ in range(rounds):
        game = Game(config, Roster.full())
        game.reset()
        start = time.perf_counter()
        for a in commands:
            game.step(a)
        world.append(game.world.time / (time.perf_counter() - start))
    cycles = len(commands)
    return {
        "sim_seconds_per_wall_second": float(np.median(speeds)),
        "sim_seconds_per_wall_second_rounds": speeds,
        "with_recording_sim_seconds_per_wall_second": float(np.median(recorded_speeds)),
        "with_recording_sim_seconds_per_wall_second_rounds": recorded_speeds,
        "world_alone_sim_seconds_per_wall_second": float(np.median(world)),
        "cycle_us": {layer: t / cycles * 1e6 for layer, t in timers.total.items()},
        "cycle_share": {layer: t / sum(timers.total.values()) for layer, t in timers.total.items()},
        "localization_backend": backend,
        "kernels_backend": compiled_backend(),  # soccer's kernels (soccer.compiled), or their numpy references
        "cycle_us_note": "one 0.2 s cycle of a recorded run timed by layer (the timers add a little; the speeds "
        "above are of runs without them); world excludes "
        "perception; checks: building Actions and Percepts; match loop: the driver's scoring and counting",
        "match": {
            "left": left,
            "right": right,
            "half": half,
            "score": plain["score"],
            "sim_seconds": plain["sim_time"],
        },
        "targets": "twice the speed before the compiled localization and the columnar recording (docs/performance.md)",
        "machine": machine(),
    }


def _noop(x):
    return x


def _per_task(on, tasks: int = 40) -> float:
    """Seconds a backend spends on one task that does nothing: started, answered and collected."""
    from contextlib import closing

    start = time.perf_counter()
    with closing(on.imap(_noop, list(range(tasks)))) as results:
        for _ in results:
            pass
    return (time.perf_counter() - start) / tasks * on.workers  # per task, per worker


def bench_tournament(game_seconds: float = 60.0, seeds: int = 4, workers: int = 2, policies=("fnb", "chaser")) -> dict:
    """The same small round robin (11 v 11, `seeds` seeds, `game_seconds` of game each) on one local
    process, on `workers` local processes and on `workers` Ray workers of a local Ray instance: matches
    per wall hour of each, their ratios, Ray's start and its cost per task (a task that does nothing,
    beside a forked process's), and whether the backends gave the same rows."""
    import tempfile

    from .parallel import Local, Ray
    from .tournament import Settings, read_results, run_tournament

    settings = Settings(half=game_seconds / 2)
    seed_list = list(range(seeds))
    out: dict = {"machine": machine(), "policies": list(policies), "seeds": seeds, "game_seconds": game_seconds}
    tables = {}
    with tempfile.TemporaryDirectory() as tmp:

        def run(name, on):
            print(f"  {name} ...", file=sys.stderr)
            r = run_tournament(policies, seed_list, settings, Path(tmp) / name, on, progress=False)
            rows = read_results(Path(r["results"]))
            tables[name] = sorted(
                tuple((k, v) for k, v in row.items() if k not in ("wall_seconds", "versions")) for row in rows
            )
            sim = sum(row["sim_seconds"] for row in rows)
            return {
                "workers": on.workers,
                "matches": r["rows"],
                "wall_seconds": r["wall_seconds"],
                "matches_per_hour": 3600 * r["rows"] / r["wall_seconds"],
                "sim_seconds_per_wall_second": sim / r["wall_seconds"],
            }

        out["local_1"] = run("local_1", Local(1))
        local = Local(workers)
        out["local"] = run("local", local)
        out["local"]["per_task_seconds"] = _per_task(local)
        start = time.perf_counter()
        ray = Ray(workers)
        out["ray_start_seconds"] = time.perf_counter() - start
        try:
            _per_task(ray, 8)  # the workers start
            out["ray"] = run("ray", ray)
            out["ray"]["per_task_seconds"] = _per_task(ray)
        finally:
            ray.close()
    per_match = out["local_1"]["wall_seconds"] / out["local_1"]["matches"]
    out["matches_per_hour_per_core"] = 3600 / per_match
    out["full_matches_per_hour_per_core"] = 3600 / (per_match * 600.0 / game_seconds)  # 2 x 300 s, scaled
    out["ray_over_local"] = out["ray"]["matches_per_hour"] / out["local"]["matches_per_hour"]
    out["local_speedup"] = out["local"]["matches_per_hour"] / out["local_1"]["matches_per_hour"]
    out["ray_overhead_per_match_seconds"] = (
        (out["ray"]["wall_seconds"] - out["local"]["wall_seconds"]) * workers / out["ray"]["matches"]
    )
    out["same_rows"] = tables["ray"] == tables["local"] == tables["local_1"]
    return out


WARM_STEPS = 5  # steps of every env before bench_rl times it


def bench_rl(seconds: float = 60.0, seed: int = 0, counts=(1, 2, 4)) -> dict:
    """Environment steps per second of the single-agent Gymnasium env (`soccer3d/OneVsOne-v0`: the
    learner against a chaser, random actions): one env alone, and N envs in Gymnasium's sync vector env
    (one process) and async one (a process each), for N in `counts`; beside the raw world of the same
    1 v 1 game stepping with no commands (no agent stack, no policy). `seconds` of game time per
    measurement; a vector env's steps count every env's."""
    import gymnasium

    from .. import gym_env  # noqa: F401  (registers the envs)
    from ..protocol.actions import Actions
    from ..sim.game import Game
    from ..sim.roster import Roster

    steps = max(1, int(round(seconds / 0.2)))

    from ..compiled import load

    load()  # numba's import and the kernels' load (the chaser localizes), before any timing

    def rate(env, vector: int) -> float:
        env.reset(seed=seed if vector == 0 else [seed + k for k in range(vector)])
        env.action_space.seed(seed)
        actions = [env.action_space.sample() for _ in range(steps)]
        for a in actions[:WARM_STEPS]:  # the policies' first percept (they build their stacks there)
            env.step(a)
        start = time.perf_counter()
        for a in actions:
            env.step(a)
        return steps * max(vector, 1) / (time.perf_counter() - start)

    out: dict = {"game_seconds": steps * 0.2, "single": None, "sync": {}, "async": {}}
    print("  one env ...", file=sys.stderr)
    env = gymnasium.make("soccer3d/OneVsOne-v0", max_cycles=None)
    out["single"] = rate(env, 0)
    env.close()
    for kind in ("sync", "async"):
        for n in counts:
            print(f"  {n} envs, {kind} ...", file=sys.stderr)
            envs = gymnasium.make_vec("soccer3d/OneVsOne-v0", num_envs=n, vectorization_mode=kind, max_cycles=None)
            try:
                out[kind][n] = rate(envs, n)
            finally:
                envs.close()
    game = Game(GameConfig.draw(seed), Roster.full(1, 1))
    game.reset()
    none = Actions.none(game.n_agents)
    start = time.perf_counter()
    for _ in range(steps):
        game.step(none)
    out["world_alone"] = steps / (time.perf_counter() - start)
    out["single_over_world"] = out["single"] / out["world_alone"]
    out["async_over_single"] = {n: v / out["single"] for n, v in out["async"].items()}
    out["units"] = "environment steps (0.2 s cycles) per wall second, over all envs of a vector env"
    out["machine"] = machine()
    return out


def _served_match(config_args: list[str], seconds: float, left: str, right: str, players: int, out: Path) -> dict:
    """A match of 2 x `players` `soccer agent` processes over TCP in --sync mode (`soccer serve`, two
    `soccer team`), its log at `out`: the server's JSON summary."""
    import json
    import socket
    import subprocess

    def free() -> int:
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            return s.getsockname()[1]

    port, monitor = free(), free()
    soccer = [sys.executable, "-m", "soccer"]
    serve = subprocess.Popen(
        [*soccer, "serve", *config_args, "--half", f"{seconds / 2:g}", "--sync", "--players-per-team", str(players)]
        + ["--port", str(port), "--monitor-port", str(monitor), "--log", str(out), "--quiet", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    teams = []
    try:
        for line in serve.stderr:  # the server says when it listens, and who joined
            if "waiting for" in line:
                break
        team = [*soccer, "team", "--players", str(players), "--port", str(port), "--quiet", *config_args[:2]]
        teams.append(subprocess.Popen([*team, "--team", "L", "--policy", left], stderr=subprocess.DEVNULL))
        joined = 0
        for line in serve.stderr:
            joined += "joined team L" in line
            if joined == players:
                break
        teams.append(subprocess.Popen([*team, "--team", "R", "--policy", right], stderr=subprocess.DEVNULL))
        stdout, _ = serve.communicate(timeout=3600)
    finally:
        for p in (serve, *teams):
            if p.poll() is None:
                p.kill()
            p.wait()
    if serve.returncode != 0:
        raise RuntimeError(f"soccer serve ended with status {serve.returncode}")
    return json.loads(stdout)


def _rss_mib() -> float:
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS")) / 1024


def _server_memory(seed: int) -> dict:
    """The server's resident memory (MiB) in a 1 v 1 game served in a thread, as clients abuse it: 1,000
    connections opened and dropped, 200 connections each holding a 64 KiB frame but one byte, 50 viewers
    that never read while 3,000 cycles play."""
    import socket
    import struct
    import threading

    from ..client import Client
    from ..protocol.framing import frame
    from ..server.server import Server
    from .match import match_config

    server = Server(match_config(3600.0, GameConfig.draw(seed)), 1, port=0, monitor_port=0, sync=True, log=None)
    port, monitor = server.ports
    threading.Thread(target=server.run, daemon=True).start()
    calm = Client(port=port)
    threading.Thread(
        target=lambda: calm.join("Calm") and [calm.send() for _ in iter(calm.receive, None)], daemon=True
    ).start()
    me = Client(port=port)
    me.join("Me")

    def cycles(n: int) -> None:
        for _ in range(n):
            me.send()
            me.receive()

    cycles(200)
    out = {"after_200_cycles": _rss_mib()}
    for _ in range(1000):
        socket.create_connection(("127.0.0.1", port)).close()
    cycles(100)
    out["after_1000_connections_dropped"] = _rss_mib()
    holders = []
    for _ in range(200):
        h = socket.create_connection(("127.0.0.1", port))
        h.sendall(struct.pack(">I", 65536) + b"x" * 65535)
        holders.append(h)
    cycles(100)
    out["with_200_held_64kib_frames"] = _rss_mib()
    viewers = [socket.create_connection(("127.0.0.1", monitor)) for _ in range(50)]
    cycles(3000)
    out["with_50_viewers_not_reading_3000_cycles"] = _rss_mib()
    trainer = socket.create_connection(("127.0.0.1", monitor))
    trainer.sendall(frame("(auth " + server.token + ")") + frame("(playMode GameOver)"))
    cycles(2)
    for h in (*holders, *viewers, trainer):
        h.close()
    me.close()
    return out


def bench_server(seconds: float = 60.0, seed: int = 0, left: str = "fnb", right: str = "gnb") -> dict:
    """The server: messages written and read per second (percepts of an 11 v 11 game, the agents'
    commands), and an 11 v 11 match of 22 `soccer agent` processes over TCP in --sync mode beside the
    same match in the process, in the same run: simulated seconds per wall second of both, the wait for
    the agents' answers per cycle, and whether the two logs are the same."""
    import tempfile

    import pyarrow.parquet as pq

    from ..protocol.sexp import parse_action, parse_percept, serialize_action, serialize_percepts
    from ..sim.game import Game
    from ..sim.roster import Roster
    from .match import build_teams, match_config, run_match

    config = match_config(seconds / 2, GameConfig.draw(seed))
    print(f"  the text of an 11 v 11 game ({left} v {right}) ...", file=sys.stderr)
    game, teams = Game(config, Roster.full()), build_teams(config, left, right)
    p, percepts, actions = game.reset(), [], []
    for _ in range(150):
        percepts.append(p)
        a = teams.act(p)
        actions += [a[i] for i in range(len(a))]
        p = game.step(a).percepts
    names = ("L", "R")
    start = time.perf_counter()
    texts = [t for q in percepts for t in serialize_percepts(q, names)]
    written = time.perf_counter() - start
    start = time.perf_counter()
    for t in texts[len(percepts[0]) :]:  # (the first cycle's, which carry the roster, are left out)
        parse_percept(t, game.objects, names)
    read = time.perf_counter() - start
    start = time.perf_counter()
    commands = [serialize_action(a) for a in actions]
    commands_written = time.perf_counter() - start
    start = time.perf_counter()
    for c in commands:
        parse_action(c)
    commands_read = time.perf_counter() - start
    print("  the server's memory under abusive clients ...", file=sys.stderr)
    memory = _server_memory(seed)
    with tempfile.TemporaryDirectory() as tmp:
        print(f"  {left} v {right}, 2 x {seconds / 2:g} s, 22 agent processes over TCP (--sync) ...", file=sys.stderr)
        served = _served_match(["--seed", str(seed)], seconds, left, right, 11, Path(tmp) / "tcp.parquet")
        print("  the same match in the process ...", file=sys.stderr)
        here = run_match(config, left, right, log=Path(tmp) / "here.parquet", progress=False)
        a, b = pq.read_table(Path(tmp) / "tcp.parquet"), pq.read_table(Path(tmp) / "here.parquet")
        same = a.equals(b) and a.schema.metadata == b.schema.metadata
    tcp, local = served["sim_seconds_per_wall_second"], here["sim_seconds_per_wall_second"]
    return {
        "percepts_written_per_second": len(texts) / written,
        "percepts_read_per_second": (len(texts) - len(percepts[0])) / read,
        "percept_bytes_mean": float(np.mean([len(t) for t in texts])),
        "commands_written_per_second": len(commands) / commands_written,
        "commands_read_per_second": len(commands) / commands_read,
        "tcp_match_sim_seconds_per_wall_second": tcp,
        "in_process_sim_seconds_per_wall_second": local,
        "tcp_over_in_process": tcp / local,
        "tcp_over_real_time_target_10": tcp / 10.0,
        "answer_wait_ms_median": served["server"]["answer_wait_ms_median"],
        "missed_answers": served["server"]["missed_answers"],
        "same_log": bool(same),
        "server_memory_mib": memory,
        "score": served["score"],
        "game_seconds": seconds,
        "rcsssmj_11v11_real_time_factor_quoted": 0.89,  # from the issue; rcsssmj is not installed here
        "machine": machine(),
    }
