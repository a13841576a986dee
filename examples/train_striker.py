"""Learn to play the ball at the opponent goal, with PPO from skrl on JAX (install the `train` extra).

Scenario: `soccer3d/OneVsOneAtBall-v0` with the "progress" reward and 100-cycle (20 s) episodes. The ball
is in play at a point drawn in the middle of the field, the learner 1 m behind it, one `chaser` 3-8 m away;
the reward of a cycle is the metres the ball moved towards the opponent goal. A random policy loses about
20 m an episode: the chaser takes the ball and dribbles it the other way.

The learner: skrl's PPO (its JAX back end, on the CPU), a Gaussian policy and a value function of two
layers of 64 units each, observations standardised as they come. 16 environments in one process step in
turn (`gymnasium.vector.SyncVectorEnv`); skrl's PPO compiles its advantage computation unrolled over the
rollout, so a rollout is 64 steps of each environment (1,024 transitions an update) rather than one long
rollout of a single environment. An episode's end by its time limit counts as its end (the observation
carries the game time, so the horizon is part of the task, and nothing is bootstrapped across it).

Budget: `--steps 200000` (the default) trains in about 10 minutes on 2 cores (9.3 here). Then the learned
policy (its mean action) and a uniformly random one play the same `--episodes` fresh episodes (seeds no
training episode had), and the example prints both mean returns and their paired difference with a 95 % t
interval.

Writes into OUT (default `striker/`): `curve.csv` (every training episode: the environment steps played when
it ended and its return), `evaluation.json` (the returns of both policies per seed, the means and the
intervals) and `agent.pickle` (skrl's checkpoint of the learned models). docs/learning.md has a run's figures.

    python examples/train_striker.py --out striker
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np
from scipy import stats

try:
    import flax.linen as nn
    import gymnasium
    import jax.numpy as jnp
    from skrl import config
except ImportError as e:  # not installed: say how, rather than a traceback
    raise SystemExit(
        f"examples/train_striker.py needs the train extra ({e.name} is missing): "
        "make striker, or pip install -e '.[train]'"
    ) from e

config.jax.backend = "numpy"  # skrl's memories in numpy arrays: the environments are numpy too
config.jax.device = "cpu"

from skrl.agents.jax.ppo import PPO, PPO_CFG  # noqa: E402
from skrl.envs.wrappers.jax import wrap_env  # noqa: E402
from skrl.memories.jax import RandomMemory  # noqa: E402
from skrl.models.jax import DeterministicMixin, GaussianMixin, Model  # noqa: E402
from skrl.resources.preprocessors.jax import RunningStandardScaler  # noqa: E402
from skrl.trainers.jax import SequentialTrainer  # noqa: E402
from skrl.utils import set_seed  # noqa: E402

from soccer import gym_env  # noqa: E402, F401  (registers the environments)
from soccer.tools.files import output_dir, write_text  # noqa: E402

ENV_ID = "soccer3d/OneVsOneAtBall-v0"
ENV_KWARGS = {"reward": "progress", "max_cycles": 100}
ENVS = 16  # environments stepped in turn
ROLLOUT = 64  # steps of each environment between updates
EVALUATION_SEEDS = 10**9  # the evaluation's episodes: seeds from here on (training draws its own)


class Policy(GaussianMixin, Model):
    """A Gaussian policy: the mean from two tanh layers of 64, a learned log standard deviation per action."""

    def __init__(self, observation_space, action_space, device=None, **kwargs):
        Model.__init__(self, observation_space=observation_space, action_space=action_space, device=device, **kwargs)
        GaussianMixin.__init__(self, clip_actions=True, clip_log_std=True, min_log_std=-5.0, max_log_std=1.0)

    @nn.compact
    def __call__(self, inputs, role):
        x = nn.tanh(nn.Dense(64)(inputs["observations"]))
        x = nn.tanh(nn.Dense(64)(x))
        log_std = self.param("log_std", lambda _: jnp.full(self.num_actions, -0.5))
        return nn.Dense(self.num_actions)(x), {"log_std": log_std}


class Value(DeterministicMixin, Model):
    """The value function: two tanh layers of 64."""

    def __init__(self, observation_space, action_space, device=None, **kwargs):
        Model.__init__(self, observation_space=observation_space, action_space=action_space, device=device, **kwargs)
        DeterministicMixin.__init__(self)

    @nn.compact
    def __call__(self, inputs, role):
        x = nn.tanh(nn.Dense(64)(inputs["observations"]))
        x = nn.tanh(nn.Dense(64)(x))
        return nn.Dense(1)(x), {}


class Episodes(gymnasium.Wrapper):
    """Appends (environment steps played by all environments, return) to `log` at every episode's end, and
    reports the end by the time limit as the end of the task (terminated)."""

    def __init__(self, env, log: list, counter: list):
        super().__init__(env)
        self.log, self.counter, self.total = log, counter, 0.0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.counter[0] += 1
        self.total += reward
        if terminated or truncated:
            self.log.append((self.counter[0], self.total))
            self.total = 0.0
        return obs, reward, terminated or truncated, False, info


def train(steps: int, seed: int, out: Path) -> tuple[PPO, list]:
    """PPO for `steps` environment steps; the agent and the training episodes [(steps, return)]."""
    set_seed(seed)
    log, counter = [], [0]
    envs = gymnasium.vector.SyncVectorEnv(
        [lambda: Episodes(gymnasium.make(ENV_ID, **ENV_KWARGS), log, counter) for _ in range(ENVS)],
        autoreset_mode=gymnasium.vector.AutoresetMode.SAME_STEP,
    )
    env = wrap_env(envs, wrapper="gymnasium")
    models = {
        "policy": Policy(env.observation_space, env.action_space, env.device),
        "value": Value(env.observation_space, env.action_space, env.device),
    }
    for role, model in models.items():
        model.init_state_dict(role=role)
    cfg = PPO_CFG(
        rollouts=ROLLOUT,
        learning_epochs=8,
        mini_batches=4,
        learning_rate=3e-4,
        discount_factor=0.99,
        gae_lambda=0.95,
        observation_preprocessor=RunningStandardScaler,
        observation_preprocessor_kwargs={"size": env.observation_space, "device": env.device},
        value_preprocessor=RunningStandardScaler,
        value_preprocessor_kwargs={"size": 1, "device": env.device},
    )
    cfg.experiment.directory = str(out / "skrl")
    cfg.experiment.write_interval = 0  # no TensorBoard: curve.csv is the record
    cfg.experiment.checkpoint_interval = 0
    memory = RandomMemory(memory_size=ROLLOUT, num_envs=env.num_envs, device=env.device)
    agent = PPO(
        models=models,
        memory=memory,
        cfg=cfg,
        observation_space=env.observation_space,
        action_space=env.action_space,
        device=env.device,
    )
    trainer_cfg = {
        "timesteps": math.ceil(steps / ENVS),
        "headless": True,
        "close_environment_at_exit": False,
        "disable_progressbar": None,  # a progress bar on a terminal only
    }
    SequentialTrainer(cfg=trainer_cfg, env=env, agents=agent).train()
    env.close()
    return agent, log


def returns(act, episodes: int) -> np.ndarray:
    """The return of `act` (observation -> action) in each evaluation episode."""
    env = gymnasium.make(ENV_ID, **ENV_KWARGS)
    out = []
    for k in range(episodes):
        obs, _ = env.reset(seed=EVALUATION_SEEDS + k)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(act(obs))
            total += reward
            done = terminated or truncated
        out.append(total)
    env.close()
    return np.array(out)


def interval(x: np.ndarray) -> list[float]:
    """The 95 % t interval of the mean of `x`."""
    half = stats.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / math.sqrt(len(x))
    return [float(x.mean() - half), float(x.mean() + half)]


def curve_table(log: list, bins: int = 10) -> str:
    """The learning curve as a Markdown table: the mean return of the episodes that ended in each of `bins`
    equal spans of environment steps, with its 95 % t interval."""
    steps, total = np.array(log, float).T
    edges = np.linspace(0.0, steps.max(), bins + 1)
    lines = ["| environment steps | episodes | mean return (m) | 95 % interval |", "| --- | --- | --- | --- |"]
    for lo, hi in zip(edges[:-1], edges[1:]):
        x = total[(steps > lo) & (steps <= hi)]
        ci = interval(x) if len(x) > 1 else [math.nan, math.nan]
        lines.append(f"| {lo:,.0f}-{hi:,.0f} | {len(x)} | {x.mean():+.2f} | [{ci[0]:+.2f}, {ci[1]:+.2f}] |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=200_000, help="environment steps to train for")
    parser.add_argument("--episodes", type=int, default=100, help="evaluation episodes of each policy")
    parser.add_argument("--seed", type=int, default=0, help="the seed of the learner and of training's episodes")
    parser.add_argument("--out", default="striker", help="folder for curve.csv, evaluation.json, agent.pickle")
    args = parser.parse_args()
    if args.steps < ENVS * ROLLOUT:
        parser.error(f"--steps must be at least one update's {ENVS * ROLLOUT}, got {args.steps}")
    if args.episodes < 2:
        parser.error(f"--episodes must be at least 2 (an interval needs two), got {args.episodes}")
    try:
        out = output_dir(args.out, "--out")
    except ValueError as e:
        parser.error(str(e))

    start = time.perf_counter()
    agent, log = train(args.steps, args.seed, out)
    minutes = (time.perf_counter() - start) / 60
    write_text(out / "curve.csv", "steps,return\n" + "".join(f"{n},{r!r}\n" for n, r in log))
    agent.save(str(out / "agent.pickle"))

    agent.enable_training_mode(False)

    def learned(obs):
        _, outputs = agent.act(obs[None], None, timestep=0, timesteps=1)
        return np.clip(np.asarray(outputs["mean_actions"])[0], -1.0, 1.0)

    space = gymnasium.make(ENV_ID).action_space
    space.seed(args.seed)
    mine, theirs = returns(learned, args.episodes), returns(lambda _: space.sample(), args.episodes)
    result = {
        "env": ENV_ID,
        "env_kwargs": ENV_KWARGS,
        "steps": args.steps,
        "seed": args.seed,
        "training_minutes": minutes,
        "learned": {"mean": float(mine.mean()), "ci": interval(mine), "returns": mine.tolist()},
        "random": {"mean": float(theirs.mean()), "ci": interval(theirs), "returns": theirs.tolist()},
        "difference": {"mean": float((mine - theirs).mean()), "ci": interval(mine - theirs)},
    }
    write_text(out / "evaluation.json", json.dumps(result, indent=1) + "\n")
    print(curve_table(log))
    print(f"trained {args.steps} steps in {minutes:.1f} min; {args.episodes} evaluation episodes each")
    for name in ("learned", "random", "difference"):
        r = result[name]
        print(f"{name:10s} {r['mean']:+7.2f} m   95 % [{r['ci'][0]:+.2f}, {r['ci'][1]:+.2f}]")


if __name__ == "__main__":
    main()
