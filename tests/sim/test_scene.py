"""The exported MJCF is the game's world: stepped with plain mj_step it moves as the world does."""

import mujoco
import numpy as np
import pytest

from soccer.protocol.constants import Noise
from soccer.sim.roster import Roster
from soccer.sim.scene import scene_xml
from soccer.sim.world import World

from conftest import config


def test_exported_scene_starts_as_the_game_and_steps_as_the_world(tmp_path):
    cfg = config(seed=3, noise=Noise.off())
    roster = Roster.full(11, 11)
    path = tmp_path / "scene.xml"
    path.write_text(scene_xml(cfg, roster))
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    world = World(cfg, roster)
    # the initial state (and the keyframe) is the start of the game: nobody on the ball
    assert d.qpos == pytest.approx(world.data.qpos)
    assert m.key("start").qpos == pytest.approx(world.data.qpos)
    mujoco.mj_forward(m, d)
    assert d.ncon <= 1  # at most the ball on the ground
    # the ball's drag is in the file: xi_B on its three slides, none on its spin
    dof = world.scene.ball_dof
    assert m.dof_damping[dof:dof + 6] == pytest.approx([cfg.coefficients.xi_B] * 3 + [0.0] * 3)
    # the same commands: drives, and a ball flying at two players and a post
    rng = np.random.default_rng(0)
    world.set_ball((40.0, 3.0, 0.6), (12.0, 0.4, 2.0))
    d.qpos[:], d.qvel[:] = world.data.qpos, world.data.qvel
    sub = cfg.contact.substeps
    for k in range(300):
        if k % 20 == 0:
            world.drive(np.ones(22, bool), rng.uniform(-100, 100, (22, 3)))
        d.ctrl[:] = world.data.ctrl
        mujoco.mj_step(m, d, nstep=sub)
        world.step(1)
    assert d.qpos == pytest.approx(world.data.qpos, abs=1e-6)
    assert np.abs(world.ball_pos[:2] - [40.0, 3.0]).max() > 1.0  # it moved
