"""The single-agent Gymnasium environments, checked by Gymnasium's own env checker."""

import warnings
from pathlib import Path

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

from soccer import gym_env  # noqa: E402  (registers the environments)
from soccer.agent.motion import MotionModel  # noqa: E402
from soccer.numeric import ACTION_NAMES  # noqa: E402

IDS = tuple(name for name in gymnasium.registry if name.startswith("soccer3d/"))


def test_the_documented_envs_are_registered():
    assert {"soccer3d/OneVsOne-v0", "soccer3d/Striker-v0", "soccer3d/OneVsOneAtBall-v0"} <= set(IDS)


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasiums_checker_passes_on_every_registered_env(env_id):
    env = gymnasium.make(env_id, max_cycles=20)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_stable_baselines3s_checker_passes_on_every_registered_env_without_a_warning(env_id):
    """Where Stable-Baselines3 is installed (it is no dependency: its torch is gigabytes): its checker, whose
    warnings name what its algorithms cannot take, raises none."""
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    env = gymnasium.make(env_id, max_cycles=20)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_checker.check_env(env.unwrapped, warn=True)
    env.close()


def test_make_imports_the_module_itself():
    env = gymnasium.make("soccer.gym_env:soccer3d/OneVsOne-v0")
    assert isinstance(env.unwrapped, gym_env.SoloEnv)


def test_an_episode_is_truncated_after_max_cycles_and_the_same_seed_plays_it_again():
    def episode():
        env = gymnasium.make("soccer3d/OneVsOne-v0", max_cycles=25)
        obs, _ = env.reset(seed=4)
        env.action_space.seed(4)
        seen, steps = [obs], 0
        while True:
            obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            seen.append(obs)
            steps += 1
            if terminated or truncated:
                return np.array(seen), steps, terminated, truncated

    a, steps, terminated, truncated = episode()
    assert steps == 25 and truncated and not terminated
    b, *_ = episode()
    assert np.array_equal(a, b)


def test_the_learner_drives_and_the_opponent_plays():
    env = gym_env.SoloEnv("chaser", max_cycles=None, seed=3)
    env.reset(seed=1)
    start = env.game.world.player_pos.copy()
    action = np.zeros(len(ACTION_NAMES), np.float32)  # the middle of every range; every flag off
    action[ACTION_NAMES.index("drive.x")], action[ACTION_NAMES.index("drive.on")] = 1.0, 1.0  # full drive, on
    for _ in range(40):  # through BeforeKickOff into play: the chaser runs at the ball
        env.step(action)
    moved = np.linalg.norm(env.game.world.player_pos[:, :2] - start[:, :2], axis=1)
    assert moved[0] > 1.0 and moved[1] > 1.0


def test_an_unknown_opponent_is_refused_at_once():
    with pytest.raises(ValueError, match="nobody"):
        gym_env.SoloEnv("nobody")


@pytest.mark.parametrize("kind", ["sync", "async"])
def test_gymnasium_vector_envs_step_the_solo_env(kind):
    """`gymnasium.make_vec` with the sync and the async vector env: two envs step together, each its
    own episode, and truncate after max_cycles (then reset by themselves)."""
    envs = gymnasium.make_vec("soccer3d/OneVsOne-v0", num_envs=2, vectorization_mode=kind, max_cycles=6)
    try:
        obs, _ = envs.reset(seed=[1, 2])
        assert obs.shape == (2, envs.single_observation_space.shape[0])
        assert not np.array_equal(obs[0], obs[1])  # two seeds, two noises
        truncated = []
        for _ in range(6):
            obs, reward, term, trunc, _ = envs.step(envs.action_space.sample())
            truncated.append(trunc.copy())
        assert reward.shape == (2,) and not np.array(truncated)[:5].any() and truncated[5].all()
    finally:
        envs.close()


RENDER = """
import json, gymnasium, numpy as np
from gymnasium.utils.env_checker import check_env
from soccer import gym_env
try:
    env = gymnasium.make("soccer3d/OneVsOne-v0", render_mode="rgb_array", max_cycles=10)
    env.reset(seed=1)
    first = env.render()
except RuntimeError as e:
    print(json.dumps({"no_renderer": str(e)}))
    raise SystemExit
for _ in range(8):
    env.step(env.action_space.sample())
check_env(env.unwrapped)  # with its render check
img = env.render()
colours = len(np.unique(img.reshape(-1, 3), axis=0))
print(json.dumps({"shape": list(img.shape), "dtype": str(img.dtype), "colours": colours}))
"""


@pytest.mark.slow
def test_rgb_array_renders_the_field_from_above():
    """In a fresh interpreter with MUJOCO_GL=egl (MuJoCo reads it at import): a 480 x 320 image with the
    field, goals and players in it; skipped where no EGL exists (the error names what to set)."""
    import json
    import os
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-c", RENDER],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "MUJOCO_GL": "egl"},
    )
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.strip().splitlines()[-1])
    if "no_renderer" in out:
        assert "MUJOCO_GL=egl" in out["no_renderer"]
        pytest.skip(f"no offscreen renderer here: {out['no_renderer']}")
    assert out["shape"] == [320, 480, 3] and out["dtype"] == "uint8" and out["colours"] > 50


def test_a_bad_render_mode_is_refused():
    with pytest.raises(ValueError, match="render_mode must be None, 'rgb_array' or 'rerun'"):
        gym_env.SoloEnv(render_mode="human")


def test_the_reward_options_follow_the_ball_and_the_last_touch():
    """The learner behind the ball, in play, kicks it at full power towards the opponent goal: the
    progress reward adds up to the ball's gain along x, possession is 1 from its kick on, and every
    step's info holds all three rewards (the chosen one is the reward)."""
    env = gym_env.SoloEnv("chaser", seed=3, max_cycles=None, reward="progress")
    env.reset(seed=2)
    w = env.game.world
    w.teleport([0, 1], [[-0.37, 0.0], [-30.0, 20.0]], "test")
    w.set_ball((0.0, 0.0, 0.111))
    env.game.referee.set_mode("PlayOn")
    kick = -np.ones(len(ACTION_NAMES), np.float32)  # every range at its low end, every flag off
    kick[ACTION_NAMES.index("kick.power")] = kick[ACTION_NAMES.index("kick.on")] = 1.0  # flat, full power, on
    idle = np.zeros(len(ACTION_NAMES), np.float32)
    start, total, infos = float(w.ball_pos[0]), 0.0, []
    for action in [kick] + [idle] * 10:
        _, reward, *_, info = env.step(action)
        total += reward
        infos.append(info["rewards"])
        assert reward == info["rewards"]["progress"]
    assert total == pytest.approx(float(w.ball_pos[0]) - start) and total > 5.0
    kicked = next(k for k, i in enumerate(infos) if i["possession"] == 1.0)
    assert all(i["possession"] == 1.0 for i in infos[kicked:]) and kicked <= 2
    assert all(set(i) == set(gym_env.REWARDS) for i in infos)


def test_an_unknown_reward_is_refused():
    with pytest.raises(ValueError, match="reward must be one of goal, progress, possession"):
        gym_env.SoloEnv(reward="points")


def test_the_at_ball_start_is_in_play_with_the_learner_behind_the_ball_and_seeded():
    env = gymnasium.make("soccer3d/OneVsOneAtBall-v0")
    first, _ = env.reset(seed=9)
    game = env.unwrapped.game
    w = game.world
    assert game.playmode == "PlayOn" and env.unwrapped.episode.steps == 0
    # the learner idles and the ball lies untouched through the start's cycle: 1 m behind it, towards its own goal
    assert (w.ball_pos[:2] - w.player_pos[0, :2]).tolist() == pytest.approx([1.0, 0.0], abs=1e-9)
    model = MotionModel(game.config.ball_mass, game.config.coefficients)
    drift = model.agent_position(0.2, np.zeros(2), np.zeros(2), np.array([model.coefficients.F_dmax, 0.0]))[0]
    assert 3.0 - drift <= np.linalg.norm(w.player_pos[1, :2] - w.ball_pos[:2]) <= 8.0 + drift
    again, _ = env.reset(seed=9)
    other, _ = env.reset(seed=10)
    assert np.array_equal(first, again) and not np.array_equal(first, other)


def test_the_pass_start_is_e3s_test_placement_in_play_and_seeded():
    env = gymnasium.make("soccer3d/Pass-v0")
    first, _ = env.reset(seed=4)
    game = env.unwrapped.game
    w = game.world
    assert game.playmode == "PlayOn" and game.names[:4] == ("left_1", "left_2", "left_3", "left_4")
    assert w.ball_pos[:2].tolist() == [-20.0, 0.0]  # placed at rest, untouched since
    # the start's one cycle after the placement: nobody moves further than a full drive from rest does in it
    model = MotionModel(game.config.ball_mass, game.config.coefficients)
    drift = model.agent_position(0.2, np.zeros(2), np.zeros(2), np.array([model.coefficients.F_dmax, 0.0]))[0]
    assert np.linalg.norm(w.player_pos[0, :2] - w.ball_pos[:2]) <= np.hypot(2.0, 2.0) + drift
    others = w.player_pos[1:, :2]
    assert len(others) == 7 and (others[:, 0] >= -30 - drift).all() and (others[:, 0] <= -10 + drift).all()
    assert (others[:, 1] >= 10 - drift).all() and (others[:, 1] <= 30 + drift).all()
    gaps = np.linalg.norm(w.player_pos[:, None, :2] - w.player_pos[None, :, :2], axis=2) + 99 * np.eye(8)
    assert gaps.min() > 1.0 - 2 * drift
    names = gym_env.numeric.observation_names(game.objects)
    assert first[names.index("ball.seen")] == 1.0 and abs(first[names.index("ball.theta")]) < 0.2  # looked at (rad)
    again, _ = env.reset(seed=4)
    other, _ = env.reset(seed=5)
    assert np.array_equal(first, again) and not np.array_equal(first, other)


@pytest.mark.parametrize("receiver, outcome", [("left_2", 1.0), ("right_1", -1.0)])
def test_a_pass_ends_the_pass_episode_with_the_first_touch_after_the_learners(receiver, outcome):
    """The learner kicks the ball flat at full power at a player 4 m ahead, everybody else far away: the
    episode terminates when that player touches it, +1 for a team-mate and -1 for an opponent."""
    env = gymnasium.make("soccer3d/Pass-v0").unwrapped
    env.reset(seed=1)
    w, names = env.game.world, env.game.names
    target = names.index(receiver)
    away = [i for i in range(1, 8) if i != target]
    w.teleport(away, [[-45.0 + 3.0 * k, -30.0] for k in range(len(away))], "test")
    w.teleport([0, target], [[-0.37, 0.0], [4.0, 0.0]], "test")
    w.set_ball((0.0, 0.0, 0.111))
    kick = -np.ones(len(ACTION_NAMES), np.float32)
    kick[ACTION_NAMES.index("kick.power")] = kick[ACTION_NAMES.index("kick.on")] = 1.0
    idle = np.zeros(len(ACTION_NAMES), np.float32)
    rewards = []
    for action in [kick] + [idle] * 20:
        _, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        if terminated:
            break
    assert terminated and not truncated and rewards[-1] == outcome and rewards[:-1] == [0.0] * (len(rewards) - 1)
    assert info["rewards"]["pass"] == outcome


def test_the_pass_start_needs_a_team_mate():
    with pytest.raises(ValueError, match="teammates=0"):
        gym_env.SoloEnv("chaser", start="pass")


def test_an_unknown_start_is_refused():
    with pytest.raises(ValueError, match="start must be one of kickoff, at_ball"):
        gym_env.SoloEnv(start="midfield")


def test_the_rerun_mode_records_every_episode_whole(tmp_path):
    """render_mode "rerun": each episode to its own recording, closed (whole) when it ends, with the
    ball's position at every step and the play mode."""
    from rerun.chunk import RrdReader

    env = gymnasium.make("soccer3d/OneVsOne-v0", render_mode="rerun", recordings=str(tmp_path), max_cycles=12)
    for seed in (1, 2):
        env.reset(seed=seed)
        done = False
        while not done:
            *_, terminated, truncated, _ = env.step(env.action_space.sample())
            done = terminated or truncated
    env.close()
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == ["episode_0.rrd", "episode_1.rrd"]
    for name in files:
        times = set()
        for chunk in RrdReader(str(tmp_path / name)).stream().to_chunks():
            batch = chunk.to_record_batch()
            if str(chunk.entity_path) == "/game/ball" and "sim_time" in batch.schema.names:
                times |= {t.total_seconds() for t in batch.column("sim_time").to_pylist()}
        assert len(times) == 13  # the start and the 12 steps


def test_the_rerun_mode_records_into_a_folder_of_its_own_and_only_it_takes_one(tmp_path):
    env = gym_env.SoloEnv(render_mode="rerun", max_cycles=2)
    env.reset(seed=1)
    env.step(np.zeros(len(ACTION_NAMES), np.float32))
    env.step(np.zeros(len(ACTION_NAMES), np.float32))
    assert [p.name for p in Path(env.recordings).iterdir()] == ["episode_0.rrd"]
    with pytest.raises(ValueError, match="go with render_mode 'rerun' only"):
        gym_env.SoloEnv(recordings=str(tmp_path))


def test_the_progress_reward_does_not_count_the_referees_placement_after_a_goal():
    """The ball sent into the opponent goal from 4 m: progress adds up the ball's way into the goal, and
    nothing of its placement back at the centre for the kick-off."""
    env = gym_env.SoloEnv("chaser", seed=3, max_cycles=None, reward="progress")
    env.reset(seed=2)
    w, f = env.game.world, env.game.config.field
    w.teleport([0, 1], [[-30.0, 0.0], [-30.0, 20.0]], "test")
    w.set_ball((f.half_length - 4.0, 0.0, 0.111), (8.0, 0.0, 0.0))
    env.game.referee.set_mode("PlayOn")
    env.step(np.zeros(len(ACTION_NAMES), np.float32))  # the first cycle from the trainer's placement
    total = 0.0
    for _ in range(40):
        _, reward, *_, info = env.step(np.zeros(len(ACTION_NAMES), np.float32))
        total += reward
    assert env.game.score == (1, 0)
    assert 0.0 < total < 6.0  # the rest of the way into the goal, not minus the way back to the centre
