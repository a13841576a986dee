"""`soccer bench world|localization|decision`: the environment against raw MuJoCo and dm_control's soccer,
the filters batched against a loop, the classifiers against scikit-learn; measured in the same run on this machine."""

from __future__ import annotations

import math
import os
import platform
import sys
import time

import mujoco
import numpy as np

from ..env import SoccerEnv
from ..protocol.actions import Actions
from ..sim.config import GameConfig


def machine() -> dict:
    """The machine a measurement ran on."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(), "mujoco": mujoco.__version__}


def _random_actions(rng: np.random.Generator, n: int) -> Actions:
    on = np.ones(n, dtype=bool)
    return Actions(drive=rng.uniform(-100, 100, (n, 3)), drive_mask=on, kick=np.tile([0.2, 100.0], (n, 1)),
                   kick_mask=on, beam=np.zeros((n, 3)), beam_mask=~on, pantilt=rng.uniform(-0.5, 0.5, (n, 2)),
                   pantilt_mask=on, catch=~on, say=np.full(n, "", dtype=object))


def bench_env(seconds: float, seed: int = 0) -> tuple[float, SoccerEnv, dict]:
    """Sim seconds per wall second of 11 v 11 with random commands and every agent's percepts.
    Also returns the environment and what the raw replay needs: the starting state and the drive
    forces of every cycle."""
    env = SoccerEnv(GameConfig.draw(seed))
    rng = np.random.default_rng(seed)
    env.reset()
    env.game.kick_off()
    world = env.game.world
    d = world.data
    start_state = (d.qpos.copy(), d.qvel.copy())
    cycle = env.game.config.timing.cycle
    cycles = int(round(seconds / cycle))
    actions = [_random_actions(rng, env.n_agents) for _ in range(cycles)]
    ctrl = np.empty((cycles, world.model.nu))
    start = time.perf_counter()
    for k, a in enumerate(actions):
        env.step(a)
        ctrl[k] = d.ctrl  # cheap, and the same in both runs
    wall = time.perf_counter() - start
    return cycles * cycle / wall, env, {"state": start_state, "ctrl": ctrl}


def bench_raw(env: SoccerEnv, replay: dict) -> float:
    """Sim seconds per wall second of bare mj_step on the same model, from the same state, with the
    drive forces the environment applied: the limit the environment can approach."""
    config = env.game.config
    m = env.game.world.model
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = replay["state"]
    mujoco.mj_forward(m, d)
    nstep = config.timing.steps_per_percept * config.contact.substeps
    start = time.perf_counter()
    for c in replay["ctrl"]:
        d.ctrl[:] = c
        mujoco.mj_step(m, d, nstep=nstep)
    return len(replay["ctrl"]) * config.timing.cycle / (time.perf_counter() - start)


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


def bench_world(seconds: float = 20.0, seed: int = 0) -> dict:
    print(f"  soccer3d 11 v 11, {seconds:g} simulated s ...", file=sys.stderr)
    x, env, replay = bench_env(seconds, seed)
    print("  raw mj_step, same model and states ...", file=sys.stderr)
    y = bench_raw(env, replay)
    print("  dm_control soccer 2 v 2 ...", file=sys.stderr)
    z = bench_dm_control(min(seconds, 10.0), seed)
    return {
        "sim_seconds_per_wall_second": x,
        "raw_mj_step_sim_seconds_per_wall_second": y,
        "dm_control_soccer_2v2_sim_seconds_per_wall_second": z,
        "env_over_raw": x / y,
        "env_over_dm_control_2v2": x / z,
        "players": env.n_agents,
        "physics": f"Euler, {env.game.config.contact.substeps} substeps of {env.game.world.model.opt.timestep * 1000:g} ms",
        "seconds_simulated": seconds,
        "machine": machine(),
    }


def bench_localization(particles=(100, 1000, 10000), cycles: int = 40, seed: int = 0) -> dict:
    """Microseconds per filter update (predict and correct) for the 22 agents of a scripted match,
    batched, and the same filter run one agent at a time, on the same recorded percepts."""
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
        percepts = game.step(actions)
        if game.playmode not in ("BeforeKickOff",):
            sequence.append((percepts, actions))
    sequence = sequence[-cycles:]

    def time_one(make, groups):
        """Microseconds per cycle of localizers for `groups` of agents, on the recorded sequence."""
        loc = [make(idx) for idx in groups]
        inputs = [[(a.take(idx), p.take(idx)) for idx in groups] for p, a in sequence]  # split before timing
        start = time.perf_counter()
        for cycle in inputs:
            for lo, (actions, percepts) in zip(loc, cycle):
                lo.commanded(actions)
                lo.observe(percepts)
        return (time.perf_counter() - start) / len(sequence) * 1e6

    out: dict = {"agents": game.n_agents, "cycles": cycles, "per_update_us": {}, "one_agent_loop_us": {},
                 "batched_over_loop": {}}
    everyone = [np.arange(game.n_agents)]
    singles = [np.array([i]) for i in range(game.n_agents)]
    for n in particles:
        print(f"  localization, {n} particles per agent ...", file=sys.stderr)
        params = filter_params(first, particles=n)

        def make(idx, params=params):
            return Localizer(first.take(idx), stream(seed, "bench"), params)

        batched = time_one(make, everyone)
        loop = time_one(make, singles)
        out["per_update_us"][n] = batched
        out["one_agent_loop_us"][n] = loop
        out["batched_over_loop"][n] = loop / batched
    out["target"] = "22 x 100 at most 1000 us per update; batched at least 10 x faster than the loop"
    out["machine"] = machine()
    return out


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
    X = np.column_stack([rng.uniform(0.4, 2.0, examples), rng.uniform(2, 20, examples), rng.uniform(2, 20, examples),
                         rng.uniform(0, np.pi, examples), rng.uniform(0, np.pi / 6, examples)])
    y = np.where(X[:, 2] - X[:, 1] + 10 * X[:, 4] + rng.normal(0, 3, examples) > 0, "SUCCESS", "MISS")
    models = {"fnb": FuzzyNaiveBayes(HAND_PARTITIONS), "gnb": GaussianNaiveBayes(len(FEATURES)),
              "sklearn_gaussian_nb": GaussianNB()}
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
    out["gnb_over_sklearn"] = {"train": out["train_examples_per_s"]["gnb"] / out["train_examples_per_s"][sk],
                               "choice": out["choice_us"][sk] / out["choice_us"]["gnb"]}
    out["machine"] = machine()
    return out
