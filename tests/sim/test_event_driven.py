"""Event-driven stepping against MuJoCo's steps: the same trajectories within the Euler error, the
same collision outcomes, a proof that never misses a contact, and a match that stays sound."""

import math

import mujoco
import numpy as np
import pytest
from conftest import make_world

from soccer.agent.chaser import Chasers
from soccer.agent.teams import TwoTeams
from soccer.protocol.constants import DT, Noise
from soccer.seeding import stream
from soccer.sim.config import GameConfig
from soccer.sim.game import Game
from soccer.sim.roster import Roster
from soccer.sim.world import PhysicsError, World

R = 0.111


def run(physics, ball=None, vel=(0.0, 0.0, 0.0), steps=100, player=(0.0, -30.0), drive=None, kick=None):
    """A noise-free world with one player: place, drive or kick, and the ball's and the player's
    positions and velocities after every step."""
    w = make_world(noise=Noise.off(), physics=physics)
    w.set_ball(ball or (0.0, 20.0, R), vel)
    w.teleport([0], [player], "test")
    if drive is not None:
        w.drive(np.array([True]), np.array([drive]))
    if kick is not None:
        assert w.kick(np.array([True]), *kick)[0]
    rows = []
    w.step(steps, recorder=lambda t, p, v: rows.append((p, v)))
    return np.concatenate([r[0] for r in rows]), np.concatenate([r[1] for r in rows])


def contact_steps(u, axis):
    """Steps (mask over u[:-1]) in which the ball's acceleration along `axis` is not free flight's
    (drag, and gravity on z) by more than 20 m/s^2: contacts push with hundreds."""
    c = GameConfig().coefficients
    free = -c.xi_B / 0.43 * u[:-1] - (9.81 if axis == 2 else 0.0)
    return np.abs(np.diff(u) / DT - free) > 20.0


def impact(u, axis):
    """Restitution of the first impact in a velocity series u along `axis`: the speed before the
    contact over the speed after it."""
    contact = contact_steps(u, axis)
    first = int(np.flatnonzero(contact)[0])
    last = first + int(np.flatnonzero(~contact[first:])[0])
    return -u[last] / u[first]


@pytest.mark.parametrize(
    "name, ball, vel, axis, limit",
    [
        ("post", (45.0, 3.70, 1.0), (20.0, 0.0, 0.0), 0, 52.5),
        ("crossbar", (50.0, 0.0, 2.1), (20.0, 0.0, 0.0), 0, 52.5),
        ("back net", (45.0, 0.0, 1.0), (20.0, 0.0, 0.0), 0, 54.5),
        ("wall", (50.0, 20.0, 1.0), (20.0, 0.0, 0.0), 0, 57.5),
        ("bounce", (0.0, 10.0, 3.0), (0.0, 0.0, 0.0), 2, None),
    ],
)
def test_collisions_have_the_same_outcome_on_both_physics(name, ball, vel, axis, limit):
    (p_e, v_e), (p_m, v_m) = run("event", ball, vel, 150), run("mujoco", ball, vel, 150)
    e_event, e_mujoco = impact(v_e[:, 0, axis], axis), impact(v_m[:, 0, axis], axis)
    assert e_event > 0 and e_mujoco > 0  # bounced
    assert abs(e_event - e_mujoco) <= 0.01, (e_event, e_mujoco)
    if limit is not None:  # not through
        assert p_e[:, 0, axis].max() < limit and p_m[:, 0, axis].max() < limit
    # before the impact both fly the same way, within semi-implicit Euler's first-order error at the
    # 2 ms substep h: a position error of at most h t |a| / 2 for an acceleration |a| (gravity, drag)
    before = int(np.flatnonzero(contact_steps(v_m[:, 0, axis], axis))[0])
    h, t = DT / 5, DT * np.arange(1, before + 1)
    a = 9.81 + GameConfig().coefficients.xi_B / 0.43 * np.linalg.norm(vel)
    err = np.linalg.norm(p_e[:before, 0] - p_m[:before, 0], axis=1)
    assert (err <= h * t * a / 2 * 1.05 + 1e-6).all(), err.max()


@pytest.mark.parametrize("scenario", ["sprint", "flat kick", "lofted kick"])
def test_free_motion_agrees_within_the_euler_error_and_is_exact_on_event(scenario):
    b = 0.22 + R + 0.01
    if scenario == "sprint":
        kw = dict(player=(0.0, 0.0), drive=(100.0, 0.0, 0.0), steps=300)
        body, bound = 1, 0.002  # test_sprint_follows_eq_11's bound
    else:
        elevation = 0.0 if scenario == "flat kick" else math.radians(45)
        kw = dict(player=(-b, 0.0), ball=(0.0, 0.0, R), kick=(elevation, 100.0), steps=300)
        body, bound = 0, 0.005 if scenario == "flat kick" else 0.012
    (p_e, _), (p_m, _) = run("event", **kw), run("mujoco", **kw)
    if scenario == "lofted kick":  # until the landing
        n = int(np.flatnonzero(p_m[10:, 0, 2] < R + 0.01)[0]) + 10
        p_e, p_m = p_e[:n], p_m[:n]
    assert np.abs(p_e[:, body] - p_m[:, body]).mean() <= bound
    if scenario == "sprint":  # the event-driven world is eq. (11) itself
        c = GameConfig().coefficients
        tau, v_at = 75.0 / c.xi_A, c.F_dmax / c.xi_A
        t = DT * np.arange(1, len(p_e) + 1)
        assert np.abs(p_e[:, 1, 0] - (v_at * t - tau * v_at * (1 - np.exp(-t / tau)))).max() < 1e-9


def test_the_proof_never_misses_a_contact():
    """Random crowded states: every body that touches something within the next n steps of pure
    MuJoCo stepping was named by the proof, and none touches anything within its `safe` steps."""
    rng = np.random.default_rng(7)
    cfg = GameConfig.draw(3, noise=Noise.off())
    world = World(cfg, Roster.full(11, 11))
    ff = world.free_flight
    m = world.model
    body_of_geom = ff.body_of_geom
    checked = 0
    for trial in range(60):
        world.reset()
        centre = rng.uniform([-50, -30], [50, 30])
        spots = centre + rng.uniform(-4, 4, (22, 2))
        for i, s in enumerate(spots):
            try:
                world.teleport([i], [s], "test")
            except ValueError:
                pass
        try:
            world.set_ball(
                (*(centre + rng.uniform(-2, 2, 2)), rng.choice([R, rng.uniform(R, 2.0)])),
                rng.uniform(-15, 15, 3) * rng.choice([0.0, 1.0]),
            )
        except ValueError:
            continue
        world.data.qvel[world.scene.player_dof] = rng.uniform(-2, 2, (22, 2))
        world.drive(np.ones(22, bool), rng.uniform(-100, 100, (22, 3)))
        n = int(rng.integers(1, 21))
        safe, involved, _ = ff.prove(n)
        d = mujoco.MjData(m)
        d.qpos[:], d.qvel[:], d.qfrc_applied[:] = world.data.qpos, world.data.qvel, world.data.qfrc_applied
        on_ground = ff.ball_on_ground()
        touched = np.zeros(23, bool)
        first = None
        for k in range(n * cfg.contact.substeps):
            mujoco.mj_step(m, d)
            for c in range(d.ncon):
                g1, g2 = int(d.contact.geom1[c]), int(d.contact.geom2[c])
                if on_ground and {g1, g2} == {ff.ground, int(m.body_geomadr[world.scene.ball_body])}:
                    continue
                for b in (body_of_geom[g1], body_of_geom[g2]):
                    if b >= 0:
                        touched[b] = True
                first = k // cfg.contact.substeps if first is None else first
        assert not (touched & ~involved).any(), (trial, np.flatnonzero(touched & ~involved))
        if first is not None:
            assert first >= safe, (trial, first, safe)
            checked += 1
    assert checked >= 20  # the trials did produce contacts


@pytest.mark.slow
def test_a_scripted_match_stays_sound_on_both_physics():
    """60 s of 11 v 11 chasers with every noise on: no NaN, nobody outside the walls or inside
    another player, on both modes; most steps are not MuJoCo's on the event-driven one."""
    for physics in ("event", "mujoco"):
        game = Game(GameConfig.draw(1, physics=physics))
        teams = TwoTeams(Chasers(stream(1, "team", 0)), Chasers(stream(1, "team", 1)))
        f = game.config.field
        box = np.array([f.half_length + f.border, f.half_width + f.border])
        rows = []
        game.recorder = lambda t, p, v: rows.append(p)
        percepts = game.reset()
        modes = set()
        for _ in range(300):
            percepts = game.step(teams.act(percepts)).percepts
            modes.add(game.playmode)
        pos = np.concatenate(rows)
        assert np.isfinite(pos).all()
        assert (np.abs(pos[:, :, :2]) < box).all()
        players = pos[:, 1:, :2]
        gaps = np.linalg.norm(players[:, :, None] - players[:, None], axis=3) + np.eye(22) * 9
        assert gaps.min() > 0.44 - 0.02
        assert {"BeforeKickOff", "PlayOn"} <= modes
        if physics == "event":
            ff, n = game.world.free_flight, game.world.step_index
            assert (ff.steps + ff.cluster_steps) / n > 0.9


@pytest.mark.parametrize("physics", ["mujoco", "event"])
def test_a_diverging_state_stops_the_world_with_a_physics_error(physics):
    """A player pushed into the ball at a speed MuJoCo cannot integrate: MuJoCo warns and resets (the
    world's data or, event-driven, the cluster model it went to), and the world raises PhysicsError
    rather than going on from a reset state."""
    w = make_world(noise=Noise.off(), physics=physics)
    w.set_ball((0.0, 0.0, R))
    w.teleport([0], [(-0.5, 0.0)], "test")
    w.data.qvel[w.scene.player_dof[0]] = (1e30, 0.0)
    with pytest.raises(PhysicsError, match="MuJoCo|not finite"):
        w.step(20)


@pytest.mark.parametrize("target", ["player", "ball"])
def test_a_stretch_is_kept_up_to_where_a_pushed_body_went_beyond_its_bound(target):
    """A player or the ball at rest (its bound: almost nothing) rammed by a player: the cluster's steps
    before the push are kept, and they are MuJoCo's own; the step is refused only when the push is in
    its first."""
    kept = []
    reach = 0.44 if target == "player" else 0.22 + R  # centre to centre at contact
    for gap in (0.15, 0.0):  # the contact begins after some steps, or at once
        w = make_world(left=2, noise=Noise.off(), physics="event")
        w.set_ball((0.0, 20.0, R) if target == "player" else (0.0, 0.0, R))
        w.teleport([0, 1], [(0.0, 0.0) if target == "player" else (0.0, -20.0), (-(reach + gap), 0.0)], "test")
        w.data.qvel[w.scene.player_dof[1]] = (3.0, 0.0)  # running into the target at 3 m/s
        ref = mujoco.MjData(w.model)
        ref.qpos[:], ref.qvel[:], ref.qfrc_applied[:] = w.data.qpos, w.data.qvel, w.data.qfrc_applied
        ff = w.free_flight
        _, involved, _ = ff.prove(20)
        assert involved[:3].tolist() == ([False, True, True] if target == "player" else [True, False, True])
        states = ff.step(20, involved, goals=False)
        kept.append(0 if states is None else len(states[0]))
        if states is not None:
            mujoco.mj_step(w.model, ref, nstep=kept[-1] * w.config.contact.substeps)
            q = np.concatenate([w.scene.player_qpos.ravel(), w.scene.ball_qpos + np.arange(7)])
            if target == "player":  # the ball far away is in closed form (MuJoCo lets it settle by micrometres)
                q = w.scene.player_qpos
            assert np.array_equal(w.data.qpos[q], ref.qpos[q])  # what MuJoCo itself does, bit for bit (a bare model)
            assert w.step_index == 0 and w.data.time == pytest.approx(kept[-1] * DT)
    assert 1 <= kept[0] < 20 and kept[1] == 0, kept
