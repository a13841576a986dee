"""Event-driven stepping: bodies that cannot touch anything move in closed form, the rest in MuJoCo.

Away from contacts each body follows a linear ODE with an exact solution (the paper's motion models):
a player under a constant drive F and linear drag xi_A (eqs. 10-11), the ball under drag xi_B, a
constant kick force and gravity (eqs. 18-34), or sliding on the ground when it rests there (z and a
zero vz held, as the frictionless ground holds them), its spin constant (no torque acts on it). With
tau = m / xi and v_T = F / xi, over t:

    v(t) = v_T + (v0 - v_T) exp(-t / tau)
    x(t) = x0 + v_T t + tau (v0 - v_T) (1 - exp(-t / tau))

`FreeFlight.prove(n)` finds the bodies that might touch something within the next n server steps,
with MuJoCo's own collision pass on a copy of the model whose geom margins are inflated by how far
each body can move under its forces: |v| T + |a| T^2 / 2 (drag only slows it; in MuJoCo 4 a pair's
margin is the sum of its geoms'). A body in no contact of the copy cannot touch anything within T
while every body keeps to its bound. The ball's contact with the ground is allowed while it slides.
(The refinements measured and left out: docs/performance.md.)

`FreeFlight.step(n, involved)` then moves the uninvolved bodies in closed form and steps the involved
ones (and the ball) in MuJoCo, in a model of the field with only as many players as are involved
(and the ball far away when it is not involved). Contacts among them can push them beyond their
bounds, so their paths are checked afterwards: the proof holds, and the steps are kept, up to where a
body first went further than its bound. If that was in the first step, or a kick was acting on the
ball when it went beyond its bound (Euler's steps carry a kicked ball a little further than the exact
solution; a shorter proof clears it, and it then flies in closed form), nothing is kept and the
caller tries a shorter stretch, down to one MuJoCo step of the whole world.
"""

from __future__ import annotations

import copy
import functools
import math

import mujoco
import numpy as np

from ..protocol.constants import DT, STEPS_PER_PERCEPT, G
from .config import GameConfig
from .roster import Roster
from .scene import build_scene

SLACK = 1e-4  # m added to every bound: a ball resting on the ground still settles by some micrometres
GROUND_HEIGHT = 1e-3  # m: the ball slides on the ground when its centre is this close to its radius ...
GROUND_SPEED = 1e-3  # m/s ... and it moves up or down slower than this
GROUND_OFF = 1e3  # m taken off the ground's margin in the proof: no contact with it can be found
BALL_AWAY = (-1e4, -1e4, 1e3, 1.0, 0.0, 0.0, 0.0)  # where a cluster's ball waits while the ball moves in closed form


@functools.lru_cache(maxsize=64)
def _cluster_scene(config: GameConfig, k: int, goals: bool):
    """The compiled model of a cluster (shared by every world of this config: it is never changed)."""
    return build_scene(config, Roster.full(min(k, 11), max(0, k - 11)), goals=goals, bare=True)


class _Cluster:
    """A model of the field with the ball and k players (and the goals and walls, or not), views of
    its state, and buffers for the states of its steps."""

    def __init__(self, config, k: int, goals: bool) -> None:
        # a model has at least one player: for the ball alone, it waits far away
        s = self.scene = _cluster_scene(config, max(k, 1), goals)
        self.model = s.model
        d = self.data = mujoco.MjData(self.model)
        q, v = s.player_blocks()
        if k == 0:
            d.qpos[q][:2] = (1e4, 1e4)
        self.play = slice(q.start, q.start + 2 * k), slice(v.start, v.start + 2 * k)  # the k players' x, y
        # views, taken once: the state, the players' (k, 2) and the ball's
        self.qpos_now, self.qvel_now = d.qpos, d.qvel
        self.play_q, self.play_v = d.qpos[self.play[0]].reshape(-1, 2), d.qvel[self.play[1]].reshape(-1, 2)
        self.play_f = d.qfrc_applied[self.play[1]].reshape(-1, 2)
        self.ball_q, self.ball_v = d.qpos[s.ball_qpos : s.ball_qpos + 7], d.qvel[s.ball_dof : s.ball_dof + 6]
        self.ball_f = d.xfrc_applied[s.ball_body, :3]
        self.warnings = d.warning.number
        self.qpos = np.empty((STEPS_PER_PERCEPT, self.model.nq))
        self.qvel = np.empty((STEPS_PER_PERCEPT, self.model.nv))

    def buffers(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Room for the states of n steps."""
        if len(self.qpos) < n:
            self.qpos, self.qvel = np.empty((n, self.model.nq)), np.empty((n, self.model.nv))
        return self.qpos, self.qvel


class FreeFlight:
    """The proof, the closed-form motion and the cluster stepping of one world's bodies."""

    def __init__(
        self, config, scene, data, players: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], check_warnings
    ) -> None:
        """The free flight of the world whose `scene` is stepped in `data`; `players`: the players'
        bodies, and views of their (A, 2) x, y positions, velocities and applied forces in `data`;
        `check_warnings(data)` raises if MuJoCo gave up in a cluster's data."""
        self.config, self.world_data, self.check_warnings = config, data, check_warnings
        player_body, q_play, v_play, f_play = players
        m, d, s = scene.model, data, scene
        self.model = copy.copy(m)  # the proof's copy: its margins are rewritten
        self.data = mujoco.MjData(self.model)
        self.base_margin = m.geom_margin.copy()
        ball_geom = int(m.body_geomadr[s.ball_body])
        self.moving_geoms = np.concatenate([[ball_geom], m.body_geomadr[player_body]])  # one sphere each
        moving = slice(ball_geom, ball_geom + len(self.moving_geoms))
        if not np.array_equal(self.moving_geoms, np.arange(moving.start, moving.stop)):
            raise RuntimeError(f"the ball's and players' geoms are not one block: {self.moving_geoms.tolist()}")
        self.margin, self.base_moving = self.model.geom_margin[moving], self.base_margin[moving]  # a view, a copy
        self.body_of_geom = np.full(m.ngeom, -1)  # geom -> body row (0 ball, 1.. players), -1 static
        self.body_of_geom[self.moving_geoms] = np.arange(len(self.moving_geoms))
        self.ground = m.geom("ground").id
        # of the moving bodies, only the ball collides with the ground; the proof turns that pair off
        # while the ball slides (its contact is part of the closed form) with a negative margin
        self.ground_margin = self.model.geom_margin[self.ground : self.ground + 1]
        self.ground_margins = {False: self.base_margin[self.ground], True: self.base_margin[self.ground] - GROUND_OFF}
        c, b = config.coefficients, config.bodies
        self.xi_A, self.xi_B = c.xi_A, c.xi_B
        self.mass_B = config.ball_mass
        self.radius = b.ball_radius
        # views of the world's state: the ball's position, quaternion, velocity and spin, the players' x, y
        self.q_ball, self.v_ball = d.qpos[s.ball_qpos : s.ball_qpos + 3], d.qvel[s.ball_dof : s.ball_dof + 3]
        self.q_spin, self.v_spin = d.qpos[s.ball_qpos + 3 : s.ball_qpos + 7], d.qvel[s.ball_dof + 3 : s.ball_dof + 6]
        self.q_play, self.v_play, self.f_play = q_play, v_play, f_play
        self.f_kick = d.xfrc_applied[s.ball_body, :3]
        bodies = len(self.moving_geoms)
        self.tau = np.full(bodies, b.agent_mass / c.xi_A)  # m / xi per body, ball first
        self.tau[0] = config.ball_mass / c.xi_B
        self._factors = (np.zeros((0, 3 * bodies)),) * 3  # of `_factors_of`, for as many steps as asked so far
        # each body's free motion: position, velocity, terminal velocity (B, 3); players stay at their height
        self.p0, self.v0, self.vt = np.zeros((bodies, 3)), np.zeros((bodies, 3)), np.zeros((bodies, 3))
        self.p0[1:, 2] = b.agent_radius
        self.p0_play, self.v0_play, self.vt_play = self.p0[1:, :2], self.v0[1:, :2], self.vt[1:, :2]  # views
        self.clusters: dict[tuple[int, bool], _Cluster] = {}  # by (players, goals)
        self.travel = np.zeros(bodies)  # bounds of the last proof, m
        # speed and acceleration bounds of the last proof; a last row of 0 for static geoms (row -1)
        self.speed_of = np.zeros(bodies + 1)
        self.accel_of = np.zeros(bodies + 1)
        self.speed, self.accel = self.speed_of[:-1], self.accel_of[:-1]
        self.steps = 0  # server steps with every body in closed form
        self.cluster_steps = 0  # ... with some bodies in a cluster model

    # ------------------------------------------------------------------ state
    def ball_on_ground(self) -> bool:
        return abs(self.q_ball[2] - self.radius) <= GROUND_HEIGHT and abs(self.v_ball[2]) <= GROUND_SPEED

    def _free_state(self) -> bool:
        """Fill p0, v0, vt with every body's free motion now (the ball's force: kick, and gravity
        unless the ground holds it); whether the ball slides on the ground."""
        on_ground = self.ball_on_ground()
        p0, v0, vt = self.p0, self.v0, self.vt
        p0[0], v0[0] = self.q_ball, self.v_ball
        if on_ground:
            v0[0, 2] = 0.0
            np.divide(self.f_kick, self.xi_B, out=vt[0])
        else:
            vt[0] = self.f_kick
            vt[0, 2] -= self.mass_B * G
            vt[0] /= self.xi_B
        self.p0_play[:], self.v0_play[:] = self.q_play, self.v_play
        np.multiply(self.f_play, 1.0 / self.xi_A, out=self.vt_play)
        return on_ground

    def _factors_of(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per step k = 1..n and body coordinate, (n, 3 B): exp(-t / tau), b = tau (1 - exp(-t / tau))
        and t - b at t = k DT. A free body is then at x0 + (t - b) v_T + b v0, with velocity
        v_T + exp(-t / tau) (v0 - v_T). (Flat rows: numpy's loops run along them.)"""
        if len(self._factors[0]) < n:  # one table for steps 1..N, the first n rows of it for any n <= N
            t = (DT * np.arange(1, max(n, 2 * len(self._factors[0])) + 1))[:, None]
            tau = np.repeat(self.tau, 3)[None, :]
            b = tau * -np.expm1(-t / tau)
            self._factors = (np.exp(-t / tau), b, t - b)
        e, b, rest = self._factors
        return e[:n], b[:n], rest[:n]

    # ------------------------------------------------------------------ the proof
    def prove(self, n: int) -> tuple[int, np.ndarray, bool]:
        """With the forces now applied: how many of the next n server steps no contact can begin in
        (for any body), the bodies (B,) bool, ball first, that might touch something within n, and
        whether any might touch a goal or a wall."""
        on_ground = self._free_state()
        T = n * DT
        speed, accel = self.speed, self.accel
        np.sqrt(np.einsum("ij,ij->i", self.v0, self.v0), out=speed)
        speed[0] = math.sqrt(self.v_ball @ self.v_ball)  # a ball on the ground may still settle
        np.sqrt(np.einsum("ij,ij->i", self.vt, self.vt), out=accel)
        accel /= self.tau  # |F| / m = |v_T| / tau
        travel = self.travel
        np.multiply(accel, T * T / 2, out=travel)
        travel += speed * T + SLACK
        m, td = self.model, self.data
        np.add(self.base_moving, travel, out=self.margin)
        self.ground_margin[0] = self.ground_margins[on_ground]
        td.qpos[:] = self.world_data.qpos
        mujoco.mj_kinematics(m, td)
        mujoco.mj_collision(m, td)
        involved = np.zeros(len(travel), dtype=bool)
        safe, goals = n, False
        if td.ncon:
            con = td.contact
            g = con.geom[: td.ncon]  # (C, 2)
            b = self.body_of_geom[g]
            gap = con.dist[: td.ncon] - self.base_margin[g].sum(axis=1) - 2 * SLACK  # short of touching
            static = b < 0
            involved[b[~static]] = True
            goals = bool((static & (g != self.ground)).any())
            if (gap <= 0).any():
                safe = 0
            else:
                # the first time each pair could touch: (s1 + s2) t + (a1 + a2) t^2 / 2 = its gap
                sp = self.speed_of[b].sum(axis=1)  # statics (row -1) stand still
                ac = self.accel_of[b].sum(axis=1)
                with np.errstate(divide="ignore"):
                    t_hit = np.where(ac > 0, (np.sqrt(sp * sp + 2 * ac * gap) - sp) / np.maximum(ac, 1e-300), gap / sp)
                safe = min(n, int(t_hit.min() / DT))
        if on_ground and self.f_kick[2] != 0.0:
            involved[0] = True  # a kick into or off the ground: MuJoCo's contact decides
            safe = 0
        return safe, involved, goals

    # ------------------------------------------------------------------ moving
    def _closed_form(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Every body's positions and velocities (n, B, 3) after each of n steps in closed form (from
        the free motion `_free_state` filled: the ball sliding on the ground keeps its height)."""
        e, lag, drift = self._factors_of(n)
        p0, v0, vt = self.p0.reshape(-1), self.v0.reshape(-1), self.vt.reshape(-1)
        shape = (n, len(self.p0), 3)
        return (p0 + drift * vt + lag * v0).reshape(shape), (vt + e * (v0 - vt)).reshape(shape)

    def step(self, n: int, involved: np.ndarray, goals: bool = True) -> tuple[np.ndarray, np.ndarray] | None:
        """Right after `prove`: advance up to n server steps, the uninvolved bodies in closed form, the
        involved ones (and the ball) in a cluster model (`goals`: with the goals and walls); the
        positions and velocities (k, B, 3) after each of the k steps taken (ball first), the last
        left in MjData. If a body of the cluster went beyond its bound, the steps taken are those
        before it did (the proof holds up to there). None, and nothing changed, if that was in the first step, or if a
        kicked ball went beyond its bound."""
        pos, vel = self._closed_form(n)  # from the free motion the proof just took
        spin = None
        if involved.any():
            players = np.flatnonzero(involved[1:])
            k, ball = len(players), bool(involved[0])
            c = self.clusters.get((k, goals))
            if c is None:
                c = self.clusters[(k, goals)] = _Cluster(self.config, k, goals)
            if ball:
                c.ball_q[:3], c.ball_q[3:], c.ball_v[:3], c.ball_v[3:] = (
                    self.q_ball,
                    self.q_spin,
                    self.v_ball,
                    self.v_spin,
                )
                c.ball_f[:] = self.f_kick
            else:  # the ball moves in closed form: in the cluster it waits far away, in the air
                c.ball_q[:], c.ball_v[:], c.ball_f[:] = BALL_AWAY, 0.0, 0.0
            start = self.q_play[players]
            c.play_q[:] = start
            np.take(self.v_play, players, axis=0, out=c.play_v)
            np.take(self.f_play, players, axis=0, out=c.play_f)
            sub, m, cd = self.config.contact.substeps, c.model, c.data
            qs, vs = c.buffers(n)
            cq, cv = c.qpos_now, c.qvel_now
            for j in range(n):
                mujoco.mj_step(m, cd, nstep=sub)
                qs[j], vs[j] = cq, cv
            if c.warnings.any():
                self.check_warnings(cd)  # MuJoCo gave up (and reset the cluster): nothing of it is kept
            # the proof holds while every involved body keeps to its bound
            cs, (pq, pv) = c.scene, c.play
            play_q, play_v = qs[:n, pq].reshape(n, k, 2), vs[:n, pv].reshape(n, k, 2)
            moved = play_q - start
            bound = self.travel[1 + players]
            beyond = (np.einsum("nkj,nkj->nk", moved, moved) > bound * bound).any(axis=1)  # (n,)
            if ball:
                ball_q = qs[:n, cs.ball_qpos : cs.ball_qpos + 3]
                moved = ball_q - self.q_ball
                ball_beyond = np.einsum("nj,nj->n", moved, moved) > self.travel[0] ** 2
                if ball_beyond.any():
                    if self.f_kick.any():
                        return (
                            None  # a kicked ball, which Euler's steps carry past its bound: a shorter proof clears it
                        )
                    beyond |= ball_beyond  # a pushed ball, as a pushed player
            if beyond.any():  # a body pushed: the steps before it went beyond its bound hold
                n = int(np.argmax(beyond))
                if n == 0:
                    return None
                pos, vel = pos[:n], vel[:n]
            pos[:, 1 + players, :2], vel[:, 1 + players, :2] = play_q[:n], play_v[:n]
            if ball:
                pos[:, 0], vel[:, 0] = ball_q[:n], vs[:n, cs.ball_dof : cs.ball_dof + 3]
                spin = (qs[n - 1, cs.ball_qpos + 3 : cs.ball_qpos + 7], vs[n - 1, cs.ball_dof + 3 : cs.ball_dof + 6])
            self.cluster_steps += n
        else:
            self.steps += n
        if spin is None:  # constant spin
            mujoco.mju_quatIntegrate(self.q_spin, self.v_spin, n * DT)
        else:
            self.q_spin[:], self.v_spin[:] = spin
        last_p, last_v = pos[-1], vel[-1]
        self.q_play[:], self.v_play[:] = last_p[1:, :2], last_v[1:, :2]
        self.q_ball[:], self.v_ball[:] = last_p[0], last_v[0]
        self.world_data.time += n * DT
        return pos, vel
