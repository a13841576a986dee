"""Bounces and collisions: ground, posts, crossbar, nets, walls and players; no tunnelling at 30 m/s.
Every test runs on both physics modes."""

import numpy as np
import pytest
from conftest import make_world

from soccer.protocol.constants import Noise

R = 0.111


def fly(world, pos, vel, steps=100):
    world.set_ball(pos, vel)
    track = []
    world.step(steps, recorder=lambda t, p, v: track.extend(p[:, 0]))
    track = np.array(track)
    assert np.isfinite(track).all()
    return track


@pytest.fixture(scope="module")
def world(physics):
    # one player, parked far from the goals; 105 x 68 field, goals 7.32 x 2 x 2
    w = make_world(noise=Noise.off(), physics=physics)
    w.teleport([0], [[0.0, -30.0]], "test")
    return w


@pytest.mark.parametrize(
    "target, start, vel, check",
    [
        ("post", (45.0, 3.70, 1.0), (30, 0, 0), lambda tr: tr[:, 0].max() < 52.5),
        ("crossbar", (51.0, 0.0, 2.05), (30, 0, 0), lambda tr: tr[:, 0].max() < 52.5),
        ("back net", (45.0, 0.0, 1.0), (30, 0, 0), lambda tr: tr[:, 0].max() < 54.5),
        ("side net", (53.5, 0.0, 1.0), (0, 30, 0), lambda tr: tr[:, 1].max() < 3.66 + 0.02),
        ("roof net", (53.5, 0.0, 0.5), (0, 0, 30), lambda tr: tr[:, 2].max() < 2.08 + 0.02),
        ("wall +x", (55.0, 20.0, 1.0), (30, 0, 0), lambda tr: tr[:, 0].max() < 57.5),
        ("wall -x", (-50.0, 20.0, 1.0), (-30, 0, 0), lambda tr: tr[:, 0].min() > -57.5),
        ("wall +y", (10.0, 35.0, 1.0), (0, 30, 0), lambda tr: tr[:, 1].max() < 39.0),
        ("wall -y", (10.0, -35.0, 1.0), (0, -30, 0), lambda tr: tr[:, 1].min() > -39.0),
    ],
)
def test_no_tunnelling_at_30_m_per_s(world, target, start, vel, check):
    track = fly(world, start, vel)
    assert check(track), f"the ball went through the {target}"


def test_ball_bounces_back_from_post_and_wall(world):
    track = fly(world, (45.0, 3.70, 1.0), (10, 0, 0), steps=150)
    assert track[-1, 0] < track[:, 0].max() - 1.0  # it came back
    track = fly(world, (55.0, 20.0, 1.0), (10, 0, 0), steps=150)
    assert track[-1, 0] < track[:, 0].max() - 1.0


def test_ball_bounces_off_a_player(physics):
    w = make_world(noise=Noise.off(), physics=physics)
    w.set_ball((-5.0, 0.0, 0.22))
    w.teleport([0], [[0.0, 0.0]], "test")
    w.begin_cycle()
    track = fly(w, (-5.0, 0.0, 0.22), (30, 0, 0))
    assert {p for _, p in w.touches} == {0}  # the touch is seen, 5 m away at the cycle's start
    # a stiff contact (omega = sqrt(1e5) /s) lets a 30 m/s ball sink about v / omega = 9.5 cm
    assert track[:, 0].max() < -(0.22 + R) + 0.1
    assert track[-1, 0] < -2.0  # rebounded
    assert w.player_vel[0, 0] > 0  # the player was pushed


@pytest.mark.parametrize("impact", [3.0, 5.0, 8.0, 13.0])
def test_ground_restitution_about_0_8(world, impact):
    """Averaged over 8 impact phases within a step (the restitution of a discrete contact depends on
    where in a step the impact falls); speeds from energy, so the sampling instant does not matter."""
    ratios = []
    for phase in np.linspace(0.0, 1.0, 8, endpoint=False):
        world.set_ball((0.0, 10.0, R + impact**2 / (2 * 9.81) + phase * 0.01 * impact))
        vz, z = [], []
        world.step(
            int(2 * impact / 9.81 / 0.01) + 60, recorder=lambda t, p, v: (vz.extend(v[:, 0, 2]), z.extend(p[:, 0, 2]))
        )
        vz, z = np.array(vz), np.array(z)
        first = np.flatnonzero(z < R)[0]
        after = first + np.flatnonzero((vz[first:] > 0) & (z[first:] > R))[0]
        v_in = np.sqrt(vz[first - 1] ** 2 + 2 * 9.81 * (z[first - 1] - R))
        v_out = np.sqrt(vz[after] ** 2 + 2 * 9.81 * (z[after] - R))
        ratios.append(v_out / v_in)
    # air drag takes 0.2-0.6 % of the speed over the flights measured here
    assert 0.75 <= np.mean(ratios) <= 0.85
    # the ground's impedance ramp makes the bounce nearly independent of the impact's phase
    # (a step impedance scatters by 0.03, which the bounce-aware height model cannot follow)
    assert np.std(ratios) < 0.015


def test_ball_comes_to_rest_on_the_ground(world):
    world.set_ball((0.0, 10.0, 1.0))
    world.step(1000)
    assert abs(world.ball_pos[2] - R) < 1e-3 and abs(world.ball_vel[2]) < 0.01


def test_players_collide_and_never_overlap(physics):
    w = make_world(left=1, right=1, noise=Noise.off(), physics=physics)
    w.teleport([0, 1], [[-3.0, 0.0], [3.0, 0.0]], "test")
    w.set_ball((0.0, 20.0, R))
    w.drive(np.array([True, True]), np.array([[100.0, 0, 0], [100.0, 0, 0]]))  # both towards the centre
    gaps = []
    w.step(600, recorder=lambda t, p, v: gaps.extend(np.linalg.norm(p[:, 1] - p[:, 2], axis=1)))
    assert min(gaps) > 0.44 - 0.01
    assert abs(w.player_pos[0, 0] + w.player_pos[1, 0]) < 0.05  # they push each other to a standstill


def test_a_driving_player_pushes_the_ball(physics):
    w = make_world(noise=Noise.off(), physics=physics)
    w.teleport([0], [[-1.0, 0.0]], "test")
    w.set_ball((0.0, 0.0, R))  # where it starts
    w.drive(np.array([True]), np.array([[100.0, 0, 0]]))
    w.step(300)
    assert w.ball_pos[0] > 1.0
    assert w.ball_pos[0] > w.player_pos[0, 0]
