"""Effector rules of docs/protocol.md section 4 and the paper's Table 1 noise, on the real world."""

import math

import numpy as np
import pytest
from conftest import make_game, make_world, std_within, step

from soccer.protocol.actions import Action
from soccer.protocol.constants import BATTERY_DRAIN, Noise

R_A, R_B = 0.22, 0.111
ONE = np.array([True])
N_SAMPLES = 2000


def at_distance(d):
    """Horizontal offset putting a grounded ball's centre d from a grounded agent's centre (3-D)."""
    return math.sqrt(d**2 - (R_A - R_B) ** 2)


def put(world, agent_xy, ball_xyz):
    """The agent and the ball placed (the ball out of the way first, so that neither lands on the other)."""
    world.set_ball((0.0, -30.0, R_B))
    world.teleport([0], [agent_xy], "test")
    world.set_ball(ball_xyz)


# ---------------------------------------------------------------- drive
def test_drive_length_is_clipped_to_100_and_z_ignored(quiet_world):
    w = quiet_world
    F = w.config.coefficients.F_dmax
    w.drive(ONE, [[300.0, 400.0, 50.0]])
    assert np.linalg.norm(w.drive_force[0]) == pytest.approx(F * 500 / np.linalg.norm([300, 400, 50]))
    w.drive(ONE, [[30.0, 40.0, 0.0]])
    assert w.drive_force[0] == pytest.approx([0.3 * F, 0.4 * F])


def test_huge_drives_clip_without_overflow_and_z_counts_as_the_server_counted_it(quiet_world):
    w = quiet_world
    F = w.config.coefficients.F_dmax
    w.drive(ONE, [[1e155, 0.0, 0.0]])
    assert w.drive_force[0] == pytest.approx([F, 0.0])  # full drive, not none
    w.drive(ONE, [[-1e300, 1e300, 0.0]])
    assert w.drive_force[0] == pytest.approx([-F / math.sqrt(2), F / math.sqrt(2)])
    # the 2006 server clipped the length of the whole (x, y, z) vector: (100, 0, 100) drives at 70.7 %
    w.drive(ONE, [[100.0, 0.0, 100.0]])
    assert w.drive_force[0] == pytest.approx([F / math.sqrt(2), 0.0]) and w.drive_force[0, 0] == pytest.approx(
        217.85, abs=0.01
    )


def test_drive_persists_until_changed(quiet_world):
    w = quiet_world
    w.teleport([0], [[0.0, 10.0]], "test")
    w.drive(ONE, [[100.0, 0.0, 0.0]])
    w.step(100)
    v1 = w.player_vel[0, 0]
    w.step(200)  # no new command
    assert w.player_vel[0, 0] > v1 > 0
    w.drive(ONE, [[0.0, 0.0, 0.0]])
    w.step(300)
    assert abs(w.player_vel[0, 0]) < 0.01


def test_right_team_drives_in_its_own_frame():
    w = make_world(left=1, right=1, noise=Noise.off())
    w.drive(np.array([True, True]), [[100.0, 0, 0], [100.0, 0, 0]])
    w.step(50)
    assert w.player_vel[0, 0] > 0 and w.player_vel[1, 0] < 0  # both towards the opponent goal


def test_drive_noise_is_multiplicative_per_component():
    w = make_world(noise=Noise(), seed=11)
    F = w.config.coefficients.F_dmax
    fx, fy = [], []
    for _ in range(N_SAMPLES):
        w.drive(ONE, [[60.0, -80.0, 0.0]])
        fx.append(w.drive_force[0, 0] / F * 100)
        fy.append(w.drive_force[0, 1] / F * 100)
    for samples, D in ((fx, 60.0), (fy, -80.0)):
        ok, s, se = std_within(samples, 0.005 * abs(D))
        assert ok, f"drive noise sd {s} vs {0.005 * abs(D)} (se {se})"
        assert abs(np.mean(samples) - D) < 3 * 0.005 * abs(D) / math.sqrt(N_SAMPLES)


def test_battery_drains_while_driving(quiet_world):
    w = quiet_world
    w.teleport([0], [[0.0, 10.0]], "test")
    w.drive(ONE, [[100.0, 0.0, 0.0]])
    w.step(100)
    assert w.battery[0] == pytest.approx(100.0 - 100 * w.config.coefficients.F_dmax * BATTERY_DRAIN)


def test_an_empty_battery_stops_driving(quiet_world):
    w = quiet_world
    w.teleport([0], [[0.0, 10.0]], "test")
    w.battery[0] = 308.0904 * BATTERY_DRAIN * 30  # 30 steps of full drive left
    w.drive(ONE, [[100.0, 0.0, 0.0]])
    w.step(30)
    assert w.battery[0] == pytest.approx(0.0, abs=1e-12)
    assert w.data.qfrc_applied[w.scene.player_dof[0, 0]] == 0.0
    v = w.player_vel[0, 0]
    w.step(50)
    assert w.player_vel[0, 0] < v


# ---------------------------------------------------------------- kick
@pytest.mark.parametrize("gap, kicked", [(0.069, True), (0.0705, False)])
def test_kick_reach_is_0_07_beyond_contact(quiet_world, gap, kicked):
    w = quiet_world
    put(w, (0.0, 0.0), (at_distance(R_A + R_B + gap), 0.0, R_B))
    assert bool(w.kick(ONE, 0.0, 100.0)[0]) is kicked


def test_kick_direction_is_agent_to_ball_whatever_the_command(quiet_world):
    w = quiet_world
    d = (R_A + R_B + 0.03) / math.sqrt(2)
    put(w, (0.0, 0.0), (d, d, R_B))
    assert w.kick(ONE, 0.0, 100.0)[0]
    f = w.kick_force[0]
    assert math.atan2(f[1], f[0]) == pytest.approx(math.pi / 4)


@pytest.mark.parametrize(
    "elev_deg, power, want_elev, want_power",
    [(70.0, 150.0, 50.0, 100.0), (-10.0, 0.2, 0.0, 1.0), (30.0, 42.0, 30.0, 42.0)],
)
def test_kick_clamps_elevation_and_power(quiet_world, elev_deg, power, want_elev, want_power):
    w = quiet_world
    put(w, (0.0, 0.0), (R_A + R_B + 0.03, 0.0, R_B))
    w.kick(ONE, math.radians(elev_deg), power)
    f = w.kick_force[0]
    assert math.degrees(math.atan2(f[2], math.hypot(f[0], f[1]))) == pytest.approx(want_elev)
    assert np.linalg.norm(f) == pytest.approx(want_power / 100 * w.config.coefficients.F_kmax)


def test_kick_force_acts_for_10_steps_and_a_repeat_is_ignored(quiet_world):
    w = quiet_world
    put(w, (0.0, 0.0), (R_A + R_B + 0.001, 0.0, R_B))
    assert w.kick(ONE, 0.0, 100.0)[0]
    w.step(1)
    assert w.in_kick_reach()[0]  # still in reach, but the kick is acting
    assert not w.kick(ONE, 0.0, 100.0)[0]
    w.step(9)
    m_b, xi = w.config.ball_mass, w.config.coefficients.xi_B
    v_bt = w.config.coefficients.F_kmax / xi
    # Euler at 2 ms is first order: 5e-4 relative after 0.1 s
    assert w.ball_vel[0] == pytest.approx(v_bt * (1 - math.exp(-0.1 * xi / m_b)), rel=2e-3)  # eq. (27)
    v10 = w.ball_vel[0]
    w.step(10)
    assert w.ball_vel[0] == pytest.approx(v10 * math.exp(-0.1 * xi / m_b), rel=2e-3)  # no force: eq. (26)


def _kicks(w, elev_deg, n=N_SAMPLES):
    out = []
    for _ in range(n):
        put(w, (0.0, 0.0), (R_A + R_B + 0.03, 0.0, R_B))
        assert w.kick(ONE, math.radians(elev_deg), 60.0)[0]
        out.append(w.kick_force[0].copy())
    f = np.array(out)
    horiz = np.hypot(f[:, 0], f[:, 1])
    return (
        np.linalg.norm(f, axis=1) / w.config.coefficients.F_kmax * 100,
        np.arctan2(f[:, 1], f[:, 0]),
        np.degrees(np.arctan2(f[:, 2], horiz)),
    )


def test_kick_power_and_direction_noise():
    w = make_world(noise=Noise(), seed=12)
    power, azimuth, _ = _kicks(w, 25.0)
    for samples, sigma, what in ((power, 0.4, "power"), (azimuth, 0.02, "direction")):
        ok, s, se = std_within(samples, sigma)
        assert ok, f"kick {what} noise sd {s} vs {sigma} (se {se})"


@pytest.mark.parametrize("elev, sigma", [(25.0, 4.5), (50.0, 0.9), (0.0, 0.9)])
def test_kick_elevation_noise_of_table_1(elev, sigma):
    w = make_world(noise=Noise(), seed=13)
    _, _, e = _kicks(w, elev)
    ok, s, se = std_within(e, sigma)
    assert ok, f"elevation noise sd at {elev} deg: {s} vs {sigma} (se {se})"


def test_server_elevation_noise_interpolates():
    n = Noise(kick_elevation_model="server")
    assert n.kick_elevation_sigma_deg(np.array([0.0, 12.5, 25.0, 50.0])) == pytest.approx([0.9, 2.7, 4.5, 0.9])


# ---------------------------------------------------------------- pantilt
def test_pantilt_is_relative_and_clamped(quiet_world):
    w = quiet_world
    w.pantilt(ONE, [[math.radians(120), math.radians(30)]])  # per command: 90 and 10 degrees
    assert np.degrees(w.pan_tilt[0]) == pytest.approx([90.0, 10.0])
    w.pantilt(ONE, [[math.radians(60), math.radians(5)]])
    assert np.degrees(w.pan_tilt[0]) == pytest.approx([150.0, 10.0])  # tilt stays in [-10, 10]
    w.pantilt(ONE, [[math.radians(60), 0.0]])
    assert np.degrees(w.pan_tilt[0, 0]) == pytest.approx(180.0)  # pan clamped to [-180, 180]


def test_pantilt_noise():
    w = make_world(noise=Noise(), seed=14)
    pans = []
    for _ in range(N_SAMPLES):
        w.pan_tilt[0] = 0.0
        w.pantilt(ONE, [[math.radians(10), 0.0]])
        pans.append(math.degrees(w.pan_tilt[0, 0]))
    ok, s, se = std_within(pans, 0.25)
    assert ok, f"pantilt noise sd {s} vs 0.25 (se {se})"


# ---------------------------------------------------------------- beam and catch
def test_beam_only_before_kick_off_clamped_and_at_rest():
    game = make_game(left=1, right=1, noise=Noise.off())
    game.reset()
    step(game, [Action(beam=(10.0, 50.0, 3.0)), Action(beam=(-20.0, 5.0, 0.0))])
    pos = game.world.player_pos
    assert pos[0] == pytest.approx([0.0, 34.0, R_A])  # x to the own half, y into the field, z forced
    assert pos[1] == pytest.approx([20.0, -5.0, R_A])  # the right team's frame is rotated
    assert np.all(game.world.player_vel == 0)
    game.kick_off()
    step(game, [Action(beam=(-30.0, 0.0, 0.0)), None])
    assert game.world.player_pos[0] == pytest.approx([0.0, 34.0, R_A])


def test_a_beam_of_many_places_them_as_one_by_one_placing_would():
    """Beams to free spots (in one teleport) and to crowded ones, into a goal and onto the ball:
    the same positions and teleport log as placing each player in turn."""
    rng = np.random.default_rng(4)
    for trial in range(20):
        worlds = [make_world(left=6, right=5, noise=Noise.off(), seed=trial) for _ in range(2)]
        spots = rng.uniform([-52.0, -6.0, 0.0], [0.0, 6.0, 0.0], (11, 3)) * rng.choice([0.05, 1.0])
        if trial % 4 == 0:
            spots[0, :2] = (-52.0, 0.0)  # inside the own goal
        mask = rng.random(11) < 0.8
        if trial % 3 == 0:  # the ball where players beam to
            ball = (rng.uniform(-5, 0), 0.0, R_B)
            for w in worlds:
                w.set_ball(ball)
        worlds[0].beam(mask, spots)
        f = worlds[1].config.field
        x, y = np.clip(spots[mask, 0], -f.half_length, 0.0), np.clip(spots[mask, 1], -f.half_width, f.half_width)
        for i, p in zip(np.flatnonzero(mask), np.stack([x, y], axis=1) * worlds[1].team_sign[mask, None]):
            worlds[1].place(int(i), p, "beam")
        a, b = worlds
        assert np.array_equal(a.data.qpos, b.data.qpos) and np.array_equal(a.data.qvel, b.data.qvel), trial
        assert a.teleports == b.teleports


def test_only_the_keeper_catches_in_its_own_penalty_area():
    w = make_world(left=2, right=1, noise=Noise.off(), seed=3)
    both = np.array([True, True, False])
    ball = (-50.0, 0.5, R_B)
    # unum 2 next to the ball: no catch
    w.teleport([0, 1, 2], [[-40.0, 0.0], [-50.0, 0.0], [0.0, 5.0]], "test")
    w.set_ball(ball)
    assert not w.catch(np.array([False, True, False])).any()
    # keeper (unum 1) 1 m away: caught, ball in front at rest, unum 2 within 2 m moved 5-7 m away
    w.teleport([0, 1], [[-50.0, -0.5], [-50.5, 0.5]], "test")
    w.set_ball(ball)
    w.set_ball(ball, (3.0, 0.0, 0.0))
    assert w.catch(both)[0]
    assert w.ball_pos == pytest.approx([-50.0 + R_A + R_B + 0.01, -0.5, R_B])
    assert np.all(w.ball_vel == 0)
    moved = np.linalg.norm(w.player_pos[1, :2] - [-50.0, -0.5])
    assert 5.0 <= moved <= 7.0
    assert w.teleports[-1].reason == "catch"
    # the right team's keeper cannot catch in the left penalty area
    w.teleport([2], [[-50.0, 1.0]], "test")
    w.set_ball(ball)
    assert not w.catch(np.array([False, False, True])).any()
    # nor the left keeper outside it
    w.teleport([0, 2], [[-30.0, 0.0], [0.0, 0.0]], "test")
    w.set_ball((-30.0, 0.5, R_B))
    assert not w.catch(both).any()


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "call",
    [
        lambda w: w.drive(ONE, [[np.nan, 0, 0]]),
        lambda w: w.kick(ONE, 0.0, np.inf),
        lambda w: w.kick(ONE, np.nan, 50.0),
        lambda w: w.beam(ONE, [[0, np.inf, 0]]),
        lambda w: w.pantilt(ONE, [[np.nan, 0]]),
        lambda w: w.set_ball((0, np.nan, 0.2)),
        lambda w: w.drive(np.array([True, False]), [[1, 0, 0]]),
    ],
)
def test_bad_values_raise_and_leave_the_world_unharmed(quiet_world, call):
    w = quiet_world
    put(w, (0.0, 0.0), (R_A + R_B + 0.01, 0.0, R_B))
    before = (w.data.qpos.copy(), w.data.qvel.copy(), w.drive_force.copy(), w.kick_force.copy(), w.pan_tilt.copy())
    with pytest.raises(ValueError, match="finite|shape"):
        call(w)
    after = (w.data.qpos, w.data.qvel, w.drive_force, w.kick_force, w.pan_tilt)
    assert all(np.array_equal(a, b) for a, b in zip(before, after))


def test_catch_clearance_places_players_on_free_spots():
    """Players near the keeper move 5-7 m away, each to a free spot (one placement rule for all moves)."""
    w = make_world(left=6, right=0, noise=Noise.off(), seed=4)
    keeper = np.array([-50.0, 0.0])
    near = keeper + np.array([[1.0, 0.0], [1.2, 0.6], [1.2, -0.6], [0.0, 1.0], [0.0, -1.0]])
    w.teleport(np.arange(6), np.vstack([keeper, near]), "test")
    w.set_ball((-49.6, 0.0, R_B))
    assert w.catch(np.array([True] + [False] * 5))[0]
    pos = w.player_pos[:, :2]
    gaps = np.linalg.norm(pos[:, None] - pos[None], axis=2) + np.eye(6) * 99
    assert gaps.min() >= 0.5  # nobody on top of anybody
    moved = np.linalg.norm(pos[1:] - keeper, axis=1)
    assert np.all((moved >= 5.0 - 0.5) & (moved <= 7.0 + 0.5))  # 5-7 m, or the nearest free spot
    assert np.linalg.norm(w.ball_pos[:2] - pos[1:], axis=1).min() >= 0.5


def test_one_penalty_area_for_the_catch_and_the_referee():
    """Behind the goal line is not in the penalty area, for the keeper's catch as for the referee."""
    w = make_world(left=1, right=0, noise=Noise.off())
    area = w.config.field.in_own_penalty_area
    assert area(np.array([[-52.5, 0.0], [-36.0, 20.16], [-36.0, 20.2], [-52.6, 0.0], [-35.9, 0.0]])).tolist() == [
        True,
        True,
        False,
        False,
        False,
    ]
    w.teleport([0], [[-52.2, 0.0]], "test")
    w.set_ball((-52.7, 0.0, R_B))  # in the goal, behind the line
    assert not w.catch(ONE)[0]
    w.set_ball((-52.3, 0.3, R_B))
    assert w.catch(ONE)[0]
