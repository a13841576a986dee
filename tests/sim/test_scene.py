"""The exported MJCF is the game's world: stepped with plain mj_step it moves as the world does; and
the physics model's speed-ups (walls as separate bodies, no line geoms, the drive in qfrc_applied)
change no trajectory."""

import mujoco
import numpy as np
import pytest
from conftest import config

from soccer.protocol.constants import Noise
from soccer.sim.roster import Roster
from soccer.sim.scene import _build_spec, build_scene, scene_xml
from soccer.sim.world import World


def test_exported_scene_starts_as_the_game_and_steps_as_the_world(tmp_path):
    cfg = config(seed=3, noise=Noise.off(), physics="mujoco")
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
    assert m.dof_damping[dof : dof + 6] == pytest.approx([cfg.coefficients.xi_B] * 3 + [0.0] * 3)
    # the same commands: drives, and a ball flying at two players and a post
    rng = np.random.default_rng(0)
    world.set_ball((40.0, 3.0, 0.6), (12.0, 0.4, 2.0))
    d.qpos[:], d.qvel[:] = world.data.qpos, world.data.qvel
    sub = cfg.contact.substeps
    for k in range(300):
        if k % 20 == 0:
            world.drive(np.ones(22, bool), rng.uniform(-100, 100, (22, 3)))
        d.ctrl[:] = world.data.qfrc_applied[world.scene.player_dof].ravel()  # the motors, in slot order
        mujoco.mj_step(m, d, nstep=sub)
        world.step(1)
    assert d.qpos == pytest.approx(world.data.qpos, abs=1e-6)  # the XML's numbers have 9-10 digits
    assert np.abs(world.ball_pos[:2] - [40.0, 3.0]).max() > 1.0  # it moved


def test_the_cheaper_physics_model_steps_bit_for_bit_as_the_full_one():
    """The reference is the model as it was: lines, motors driven through ctrl, and the four walls in
    one body. 10 s of random drives with the ball flying into a wall: the same numbers, bit for bit."""
    cfg = config(seed=3, noise=Noise.off(), physics="mujoco")
    roster = Roster.full(11, 11)
    spec = _build_spec(cfg, roster, visual=True)
    walls = spec.worldbody.add_body(name="walls")
    for name in ("wall_x_pos", "wall_x_neg", "wall_y_pos", "wall_y_neg"):
        g = spec.geom(name)
        walls.add_geom(
            name=f"{name}_in_one_body",
            type=g.type,
            size=g.size,
            pos=g.pos,
            contype=g.contype,
            conaffinity=g.conaffinity,
            condim=g.condim,
            solref=g.solref,
            solimp=g.solimp,
            margin=g.margin,
            gap=g.gap,
            friction=g.friction,
            priority=g.priority,
        )
        spec.delete(spec.body(name))
    m = spec.compile()
    d = mujoco.MjData(m)
    world = World(cfg, roster)
    assert (
        m.ngeom > world.model.ngeom
        and m.nu == 44
        and world.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_ACTUATION
    )
    world.set_ball((40.0, 3.0, 0.6), (12.0, 0.4, 2.0))
    d.qpos[:], d.qvel[:] = world.data.qpos, world.data.qvel
    rng = np.random.default_rng(0)
    bounced = False
    for k in range(1000):
        if k % 20 == 0:
            world.drive(np.ones(22, bool), rng.uniform(-100, 100, (22, 3)))
        d.ctrl[:] = world.data.qfrc_applied[world.scene.player_dof].ravel()
        mujoco.mj_step(m, d, nstep=cfg.contact.substeps)
        world.step(1)
        bounced |= world.ball_vel[0] < 0
        assert np.array_equal(d.qpos, world.data.qpos) and np.array_equal(d.qvel, world.data.qvel), k
    assert bounced  # off the wall


def test_a_bare_model_steps_bit_for_bit_as_the_full_one():
    """Without its empty static bodies (the landmarks' sites, the lines' and goals' holders) a
    model moves the same bodies in the same way: 2 s of three players and the ball in contact."""
    cfg = config(seed=1, noise=Noise.off())
    for goals in (False, True):
        traj = []
        for bare in (False, True):
            s = build_scene(cfg, Roster.full(3, 0), goals=goals, bare=bare)
            d = mujoco.MjData(s.model)
            for i, xy in enumerate([(0.0, 0.5), (0.43, 0.5), (0.3, -0.3)]):
                d.qpos[s.player_qpos[i]] = xy
            d.qfrc_applied[s.player_dof] = [(100.0, 0.0), (-100.0, 20.0), (0.0, 300.0)]
            d.qpos[s.ball_qpos : s.ball_qpos + 3], d.qvel[s.ball_dof : s.ball_dof + 3] = (
                (0.1, 0.1, 0.5),
                (3.0, 1.0, -2.0),
            )
            rows = []
            for _ in range(1000):
                mujoco.mj_step(s.model, d)
                rows.append(np.concatenate([d.qpos[s.player_qpos].ravel(), d.qpos[s.ball_qpos : s.ball_qpos + 7]]))
            traj.append((s.model.nbody, np.array(rows)))
        (n_full, full), (n_bare, bare_rows) = traj
        assert n_bare < n_full and np.array_equal(full, bare_rows)
