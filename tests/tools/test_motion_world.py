"""The world against the paper's motion models (eqs. 11, 18, 22, 29, 34), via the logged scenarios, on
both physics modes."""

import math

import numpy as np
import pytest

from soccer.protocol.constants import Coefficients
from soccer.sim.config import GameConfig
from soccer.tools import scenarios
from soccer.tools.trajectory import body_track, read_log

C = Coefficients()


def agent_position(t, v0=0.0, D=100.0):
    """Eq. (11) from rest along x."""
    tau = 75.0 / C.xi_A
    v_at = D / 100 * C.F_dmax / C.xi_A
    return v_at * t + tau * (v0 - v_at) * (1 - np.exp(-t / tau))


def ball_position(t, m_b, F=C.F_kmax):
    """Eq. (18) during the 10-step kick, eq. (29) after it, from rest."""
    tau = m_b / C.xi_B
    v_bt = F / C.xi_B
    during = v_bt * t - tau * v_bt * (1 - np.exp(-t / tau))
    t1 = 0.1
    p1 = v_bt * t1 - tau * v_bt * (1 - np.exp(-t1 / tau))
    v1 = v_bt * (1 - np.exp(-t1 / tau))  # eq. (27)
    after = p1 + tau * v1 * (1 - np.exp(-(t - t1) / tau))
    return np.where(t <= t1 + 1e-12, during, after)


def ball_height(t, m_b, F_z, z0):
    """Eq. (22) during the kick, eq. (34) after it, until the first landing."""
    tau, g = m_b / C.xi_B, 9.81
    v_zt = (F_z - m_b * g) / C.xi_B
    during = z0 + v_zt * t - tau * v_zt * (1 - np.exp(-t / tau))
    t1 = 0.1
    z1 = z0 + v_zt * t1 - tau * v_zt * (1 - np.exp(-t1 / tau))
    vz1 = v_zt * (1 - np.exp(-t1 / tau))
    s = t - t1
    after = z1 + tau * (vz1 + g * tau) * (1 - np.exp(-s / tau)) - g * tau * s
    return np.where(t <= t1 + 1e-12, during, after)


@pytest.fixture(scope="module")
def sprint_log(tmp_path_factory, physics):
    path = tmp_path_factory.mktemp("logs") / "sprint.parquet"
    scenarios.sprint(path, GameConfig.draw(4, physics=physics))
    return read_log(path)


@pytest.fixture(scope="module")
def kick_log(tmp_path_factory, physics):
    path = tmp_path_factory.mktemp("logs") / "kick.parquet"
    scenarios.kick(path, GameConfig.draw(5, physics=physics))
    return read_log(path)


def test_sprint_follows_eq_11(sprint_log):
    table, consts = sprint_log
    a = body_track(table, "left_1")
    assert a["t"][0] == 0 and np.allclose(np.diff(a["t"]), 0.01)
    assert a["t"][-1] == pytest.approx(5.0)
    keep = a["t"] <= 3.0
    err = np.abs(a["x"][keep] - agent_position(a["t"][keep]))
    assert err.mean() <= 0.002
    assert np.abs(a["y"]).max() < 1e-9
    # top speed of eq. (8)
    assert a["vx"][-1] == pytest.approx(C.F_dmax / C.xi_A, rel=1e-3)


def test_full_power_flat_kick_follows_eqs_18_and_29(kick_log):
    table, consts = kick_log
    b = body_track(table, "ball")
    err = np.abs(b["x"] - ball_position(b["t"], consts["ball_mass"]))
    assert err.mean() <= 0.005
    assert np.abs(b["y"]).max() < 1e-6
    # it stays on the ground: a flat kick has no vertical force
    assert np.all(np.abs(b["z"] - 0.111) < 2e-3)


def test_lofted_kick_follows_eqs_22_and_34_until_landing(tmp_path, physics):
    cfg = GameConfig.draw(6, physics=physics)
    path = scenarios.kick(tmp_path / "loft.parquet", cfg, power=100, elevation_deg=45, seconds=5)
    table, consts = read_log(path)
    b = body_track(table, "ball")
    m_b = consts["ball_mass"]
    Fz = C.F_kmax * math.sin(math.radians(45))
    z_model = ball_height(b["t"], m_b, Fz, 0.111)
    flying = (b["t"] > 0.02) & (z_model > 0.111)
    flight_end = np.flatnonzero(~flying & (b["t"] > 0.2))[0]
    seg = slice(3, flight_end)
    # Euler is first order: about 6 cm at most at a 10 ms step (docs/physics.md), so 1.2 cm at 2 ms
    assert np.abs(b["z"][seg] - z_model[seg]).mean() < 0.01
    x_model = ball_position(b["t"], m_b, F=C.F_kmax * math.cos(math.radians(45)))
    assert np.abs(b["x"][seg] - x_model[seg]).mean() < 0.01
    assert b["z"].max() > 2.0  # a real loft


def test_ball_comes_to_rest_and_scenario_stops(tmp_path, physics):
    path = scenarios.kick(tmp_path / "soft.parquet", GameConfig.draw(1, physics=physics), power=2)
    table, _ = read_log(path)
    b = body_track(table, "ball")
    assert b["t"][-1] < 10.0  # stopped because the ball rests, not on the time limit
    assert math.hypot(b["vx"][-1], b["vy"][-1]) < scenarios.REST_SPEED
