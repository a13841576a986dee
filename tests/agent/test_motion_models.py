"""The analytic models of soccer.motion against closed forms, numerical integration and the world."""

import math

import numpy as np
import pytest
from conftest import make_world
from scipy.integrate import solve_ivp

from soccer.agent.motion import MotionModel
from soccer.protocol.constants import Coefficients, Noise
from soccer.sim.config import GameConfig
from soccer.tools.motion_experiment import model_of

M = MotionModel(ball_mass=0.43)
KICK_TIME = M.kick_time
C = Coefficients()


def integrate(force, mass, xi, v0, p0, t, gravity=False):
    """Numerical solution of m dv/dt = F(t) - xi v (- m g), to compare with the closed forms."""

    def rhs(s, y):
        n = len(v0)
        f = force(s)
        acc = (f - xi * y[n:]) / mass
        if gravity:
            acc[-1] -= 9.81
        return np.concatenate([y[n:], acc])

    sol = solve_ivp(rhs, (0, t[-1]), np.concatenate([p0, v0]), t_eval=t, rtol=1e-11, atol=1e-12, max_step=0.005)
    return sol.y[: len(v0)].T, sol.y[len(v0) :].T


def test_agent_model_is_the_solution_of_eq_6():
    t = np.linspace(0, 4, 81)
    F = np.array([200.0, -100.0])
    v0, p0 = np.array([0.5, 1.0]), np.array([3.0, -2.0])
    p, v = integrate(lambda s: F, 75.0, C.xi_A, v0, p0, t)
    assert M.agent_position(t, p0, v0, F) == pytest.approx(p, abs=1e-8)
    assert M.agent_velocity(t, v0, F) == pytest.approx(v, abs=1e-8)
    assert M.v_AT == pytest.approx(308.0904 / 190.65) and M.tau_A == pytest.approx(75 / 190.65)


def test_ball_model_is_the_solution_of_eqs_15_16_and_24_25():
    t = np.linspace(0, 3, 301)
    F = np.array([30.0, 10.0, 25.0])
    v0, p0 = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.111])
    p, v = integrate(lambda s: F if s < KICK_TIME else np.zeros(3), 0.43, C.xi_B, v0, p0, t, gravity=True)
    mp, mv = M.ball_state(t, p0, v0, F)
    assert mp == pytest.approx(p, abs=1e-6) and mv == pytest.approx(v, abs=1e-6)


def test_closed_forms_for_rest_distance_arrival_and_eq_41():
    # a flat kick from rest travels F_k T / xi_B in all
    assert M.kick_power_for_distance(C.F_kmax * KICK_TIME / C.xi_B) == pytest.approx(100.0)
    far, _ = M.ball_state(200.0, np.zeros(2), np.zeros(2), np.array([0.4 * C.F_kmax, 0.0]), gravity=False)
    assert far[0] == pytest.approx(0.4 * C.F_kmax * KICK_TIME / C.xi_B)
    # the kick that arrives 10 m away at 2 m/s
    K = M.kick_power_for_arrival(10.0, 2.0)
    t = np.linspace(0.1, 20, 200001)
    p, v = M.ball_state(t, np.zeros(2), np.zeros(2), np.array([M.kick_force(K), 0.0]), gravity=False)
    k = np.searchsorted(p[:, 0], 10.0)
    assert v[k, 0] == pytest.approx(2.0, abs=1e-3)
    # rest point and slowing time (eq. 29, 28)
    assert M.rest_point(np.zeros(2), np.array([3.0, 4.0])) == pytest.approx(M.tau_B * np.array([3.0, 4.0]))
    assert M.time_to_slow(4.0, 1.0) == pytest.approx(M.tau_B * math.log(4.0))
    assert M.stop_distance(1.5) == pytest.approx(1.5 * M.tau_A)  # eq. (40)
    # eq. (41) as written, and the exact form it approximates when the ball starts at rest
    d = 1.0
    tau = M.tau_B
    expect = C.xi_B * d / (tau * (1 - math.exp(-d / (M.v_AT * tau))) * (1 - math.exp(-0.1 / tau)))
    assert M.dribble_kick_force(d) == pytest.approx(expect)
    exact = M.kick_force_for_displacement(d, d / M.v_AT, 0.0)
    assert exact == pytest.approx(expect, rel=0.1)  # eq. (41) neglects the 0.1 s kick phase's own travel
    x, _ = M.ball_state(d / M.v_AT, np.zeros(1), np.zeros(1), np.array([exact]), gravity=False)
    assert x[0] == pytest.approx(d)


def test_time_to_reach_inverts_eq_11():
    target = np.array([[10.0, 0.0], [0.0, -3.0]])
    t = M.time_to_reach(np.zeros((2, 2)), np.array([[0.5, 0.0], [0.0, 0.0]]), target)
    assert M.agent_position(t[0], np.zeros(2), np.array([0.5, 0.0]), np.array([C.F_dmax, 0.0]))[0] == pytest.approx(
        10.0
    )
    assert M.agent_position(t[1], np.zeros(2), np.zeros(2), np.array([0.0, -C.F_dmax]))[1] == pytest.approx(-3.0)


def test_bounce_aware_height_against_the_world(physics):
    """A 45-degree full-power kick, followed 5 s: the issue's bound is 0.05 m mean."""
    w = make_world(noise=Noise.off(), seed=2, physics=physics)
    w.teleport([0], [[-math.sqrt(0.37**2 - 0.109**2), 0.0]], "test")
    w.set_ball((0.0, 0.0, 0.111))
    assert w.kick(np.array([True]), math.radians(45), 100.0)[0]
    z = [w.ball_pos[2]]
    w.step(500, recorder=lambda t, p, v: z.extend(p[:, 0, 2]))
    t = np.arange(501) * 0.01
    model = model_of(w.config)
    fz = C.F_kmax * math.sin(math.radians(45))
    err = np.abs(model.ball_height_bounce(t, kick_fz=fz) - np.array(z))
    assert err.mean() <= 0.05
    # the bounces are real: the ball rises again after landing
    assert np.max(np.array(z)[300:]) > 0.3


def test_model_of_a_game_takes_its_ball_mass():
    cfg = GameConfig.draw(4)
    m = model_of(cfg)
    assert m.ball_mass == cfg.ball_mass and m.tau_B == pytest.approx(cfg.ball_mass / C.xi_B)
