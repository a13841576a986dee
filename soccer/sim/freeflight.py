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

`FreeFlight.step(n, involved)` then moves the uninvolved bodies in closed form and steps the involved
ones (and the ball) in MuJoCo, in a model of the field with only as many players as are involved.
Contacts among them can push them beyond their bounds, so their paths are checked afterwards: if one
went further than its bound, the proof does not hold and nothing is kept (the caller retries a
shorter stretch, down to one MuJoCo step of the whole world).
"""

from __future__ import annotations

import copy
import functools

import mujoco
import numpy as np

from ..protocol.constants import DT, STEPS_PER_PERCEPT
from .config import GameConfig
from .roster import Roster
from .scene import build_scene

SLACK = 1e-4  # m added to every bound: a ball resting on the ground still settles by some micrometres
GROUND_HEIGHT = 1e-3  # m: the ball slides on the ground when its centre is this close to its radius ...
GROUND_SPEED = 1e-3  # m/s ... and it moves up or down slower than this
G = 9.81


@functools.lru_cache(maxsize=64)
def _cluster_scene(config: GameConfig, k: int, goals: bool):
    """The compiled model of a cluster (shared by every world of this config: it is never changed)."""
    return build_scene(config, Roster.full(min(k, 11), max(0, k - 11)), goals=goals)


class _Cluster:
    """A model of the field with the ball and k players (and the goals and walls, or not), where
    they live in its arrays, and buffers for the states of its steps."""

    def __init__(self, world, k: int, goals: bool) -> None:
        # a model has at least one player: for the ball alone, it waits far away
        s = self.scene = _cluster_scene(world.config, max(k, 1), goals)
        self.model = s.model
        self.data = mujoco.MjData(self.model)
        if k == 0:
            self.data.qpos[s.player_qpos[0]] = (1e4, 1e4)
        self.ball_q = slice(s.ball_qpos, s.ball_qpos + 7)  # position and quaternion
        self.ball_v = slice(s.ball_dof, s.ball_dof + 6)
        self.qpos = np.empty((STEPS_PER_PERCEPT, self.model.nq))
        self.qvel = np.empty((STEPS_PER_PERCEPT, self.model.nv))

    def buffers(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Room for the states of n steps."""
        if len(self.qpos) < n:
            self.qpos, self.qvel = np.empty((n, self.model.nq)), np.empty((n, self.model.nv))
        return self.qpos, self.qvel


class FreeFlight:
    """The proof, the closed-form motion and the cluster stepping of one world's bodies."""

    def __init__(self, world) -> None:
        self.world = world
        m = world.model
        self.model = copy.copy(m)  # the proof's copy: its margins are rewritten
        self.data = mujoco.MjData(self.model)
        self.base_margin = m.geom_margin.copy()
        s = world.scene
        ball_geom = int(m.body_geomadr[s.ball_body])
        self.moving_geoms = np.concatenate([[ball_geom], m.body_geomadr[world._player_body]])  # one sphere each
        self.body_of_geom = np.full(m.ngeom, -1)  # geom -> body row (0 ball, 1.. players), -1 static
        self.body_of_geom[self.moving_geoms] = np.arange(len(self.moving_geoms))
        self.ground = m.geom("ground").id
        c, b = world.config.coefficients, world.config.bodies
        self.tau_A, self.tau_B = b.agent_mass / c.xi_A, world.config.ball_mass / c.xi_B
        self.xi_A, self.xi_B = c.xi_A, c.xi_B
        self.mass_A, self.mass_B = b.agent_mass, world.config.ball_mass
        self.radius, self.agent_radius = b.ball_radius, b.agent_radius
        self.ball_q = slice(s.ball_qpos, s.ball_qpos + 3)
        self.ball_v = slice(s.ball_dof, s.ball_dof + 3)
        self.spin_q = slice(s.ball_qpos + 3, s.ball_qpos + 7)  # the ball joint's quaternion
        self.spin_v = slice(s.ball_dof + 3, s.ball_dof + 6)
        self.clusters: dict[int, _Cluster] = {}
        self.travel = np.zeros(len(self.moving_geoms))  # bounds of the last proof, m
        # speed and acceleration bounds of the last proof; a last row of 0 for static geoms (row -1)
        self.speed_of = np.zeros(len(self.moving_geoms) + 1)
        self.accel_of = np.zeros(len(self.moving_geoms) + 1)
        self.speed, self.accel = self.speed_of[:-1], self.accel_of[:-1]
        self.steps = 0  # server steps with every body in closed form
        self.cluster_steps = 0  # ... with some bodies in a cluster model

    # ------------------------------------------------------------------ state
    def ball_on_ground(self) -> bool:
        d = self.world.data
        return abs(d.qpos[self.ball_q.start + 2] - self.radius) <= GROUND_HEIGHT and \
            abs(d.qvel[self.ball_v.start + 2]) <= GROUND_SPEED

    def _ball_force(self, on_ground: bool) -> np.ndarray:
        """The constant force on the ball (kick, gravity unless the ground holds it)."""
        f = self.world.data.xfrc_applied[self.world.scene.ball_body, :3].copy()
        if not on_ground:
            f[2] -= self.mass_B * G
        return f

    # ------------------------------------------------------------------ the proof
    def prove(self, n: int) -> tuple[int, np.ndarray, bool]:
        """With the forces now applied: how many of the next n server steps no contact can begin in
        (for any body), the bodies (B,) bool, ball first, that might touch something within n, and
        whether any might touch a goal or a wall."""
        w = self.world
        d, s = w.data, w.scene
        on_ground = self.ball_on_ground()
        f_ball = self._ball_force(on_ground)
        T = n * DT
        v_ball, v_play = d.qvel[self.ball_v], d.qvel[s.player_dof]
        f_play = d.qfrc_applied[s.player_dof]
        speed, accel = self.speed, self.accel
        speed[0], accel[0] = np.sqrt(v_ball @ v_ball), np.sqrt(f_ball @ f_ball) / self.mass_B
        speed[1:] = np.sqrt(np.einsum("ij,ij->i", v_play, v_play))
        accel[1:] = np.sqrt(np.einsum("ij,ij->i", f_play, f_play)) / self.mass_A
        travel = self.travel
        np.multiply(accel, T * T / 2, out=travel)
        travel += speed * T + SLACK
        m, td = self.model, self.data
        m.geom_margin[self.moving_geoms] = self.base_margin[self.moving_geoms] + travel
        td.qpos[:] = d.qpos
        mujoco.mj_kinematics(m, td)
        mujoco.mj_collision(m, td)
        involved = np.zeros(len(travel), dtype=bool)
        safe, goals = n, False
        if td.ncon:
            con = td.contact
            g1, g2, gap = con.geom1[: td.ncon], con.geom2[: td.ncon], con.dist[: td.ncon]
            b1, b2 = self.body_of_geom[g1], self.body_of_geom[g2]
            if on_ground:  # the sliding ball's contact with the ground is part of its closed form
                keep = ~(((g1 == self.ground) | (g2 == self.ground)) & ((b1 == 0) | (b2 == 0)))
                g1, g2, b1, b2, gap = g1[keep], g2[keep], b1[keep], b2[keep], gap[keep]
            if len(gap):
                rows = np.concatenate([b1, b2])
                involved[rows[rows >= 0]] = True
                goals = bool((((b1 < 0) & (g1 != self.ground)) | ((b2 < 0) & (g2 != self.ground))).any())
                # the first time each pair could touch: (s1 + s2) t + (a1 + a2) t^2 / 2 = its gap,
                # a contact beginning at the pair's own margin (the ground's resting margin)
                s = self.speed_of[b1] + self.speed_of[b2]  # statics (row -1) stand still
                a = self.accel_of[b1] + self.accel_of[b2]
                gap = gap - self.base_margin[g1] - self.base_margin[g2] - 2 * SLACK
                if (gap <= 0).any():
                    safe = 0
                else:
                    with np.errstate(divide="ignore"):
                        t_hit = np.where(a > 0, (np.sqrt(s * s + 2 * a * gap) - s) / np.maximum(a, 1e-300), gap / s)
                    safe = min(n, int(t_hit.min() / DT))
        if on_ground and f_ball[2] != 0.0:
            involved[0] = True  # a kick into or off the ground: MuJoCo's contact decides
            safe = 0
        return safe, involved, goals

    # ------------------------------------------------------------------ moving
    def _closed_form(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every body's positions and velocities (n, B, 3) after each of n steps in closed form, and
        the ball's quaternion after the last."""
        w = self.world
        d, s = w.data, w.scene
        t = DT * np.arange(1, n + 1)  # (n,)
        on_ground = self.ball_on_ground()
        pos = np.empty((n, w.n_players + 1, 3))
        vel = np.zeros((n, w.n_players + 1, 3))
        p0, v0 = d.qpos[s.player_qpos], d.qvel[s.player_dof]
        vt = d.qfrc_applied[s.player_dof] / self.xi_A
        e = np.exp(-t / self.tau_A)[:, None, None]
        vel[:, 1:, :2] = vt + (v0 - vt) * e
        pos[:, 1:, :2] = p0 + vt * t[:, None, None] + self.tau_A * (v0 - vt) * (1 - e)
        pos[:, 1:, 2] = self.agent_radius
        q0, u0 = d.qpos[self.ball_q].copy(), d.qvel[self.ball_v].copy()
        if on_ground:
            u0[2] = 0.0
        ut = self._ball_force(on_ground) / self.xi_B
        e = np.exp(-t / self.tau_B)[:, None]
        vel[:, 0] = ut + (u0 - ut) * e
        pos[:, 0] = q0 + ut * t[:, None] + self.tau_B * (u0 - ut) * (1 - e)
        if on_ground:
            vel[:, 0, 2], pos[:, 0, 2] = 0.0, q0[2]
        quat = d.qpos[self.spin_q].copy()
        mujoco.mju_quatIntegrate(quat, d.qvel[self.spin_v], t[-1])
        return pos, vel, quat

    def step(self, n: int, involved: np.ndarray, goals: bool = True) -> tuple[np.ndarray, np.ndarray] | None:
        """Advance n server steps: the uninvolved bodies in closed form, the involved ones (and the
        ball) in a cluster model (`goals`: with the goals and walls); the positions and velocities
        (n, B, 3) after each step (ball first), the last left in MjData. None, and nothing changed,
        if an involved body went beyond its bound."""
        w = self.world
        d, s = w.data, w.scene
        pos, vel, quat = self._closed_form(n)
        spin = None
        if involved.any():
            players = np.flatnonzero(involved[1:])
            key = (len(players), goals)
            c = self.clusters.get(key)
            if c is None:
                c = self.clusters[key] = _Cluster(w, len(players), goals)
            cd, cs = c.data, c.scene
            pq, pv = cs.player_qpos[: len(players)], cs.player_dof[: len(players)]
            cd.qpos[c.ball_q] = d.qpos[s.ball_qpos : s.ball_qpos + 7]
            cd.qvel[c.ball_v] = d.qvel[s.ball_dof : s.ball_dof + 6]
            cd.qpos[pq] = d.qpos[s.player_qpos[players]]
            cd.qvel[pv] = d.qvel[s.player_dof[players]]
            cd.qfrc_applied[pv] = d.qfrc_applied[s.player_dof[players]]
            cd.xfrc_applied[cs.ball_body, :3] = d.xfrc_applied[s.ball_body, :3]
            sub, m = w.config.contact.substeps, c.model
            qs, vs = c.buffers(n)
            for j in range(n):
                mujoco.mj_step(m, cd, nstep=sub)
                qs[j], vs[j] = cd.qpos, cd.qvel
            if cd.warning.number.any():
                w.check_warnings(cd)  # MuJoCo gave up (and reset the cluster): nothing of it is kept
            # the proof holds only if every involved body kept to its bound
            play_q, play_v = qs[:n, pq], vs[:n, pv]
            moved = np.sqrt(((play_q - d.qpos[s.player_qpos[players]]) ** 2).sum(axis=2)).max(axis=0)
            if (moved > self.travel[1:][players]).any():
                return None
            pos[:, 1 + players, :2], vel[:, 1 + players, :2] = play_q, play_v
            if involved[0]:
                ball_q = qs[:n, cs.ball_qpos : cs.ball_qpos + 3]
                if np.sqrt(((ball_q - d.qpos[self.ball_q]) ** 2).sum(axis=1)).max() > self.travel[0]:
                    return None
                pos[:, 0], vel[:, 0] = ball_q, vs[:n, cs.ball_dof : cs.ball_dof + 3]
                spin = (cd.qpos[cs.ball_qpos + 3 : cs.ball_qpos + 7], cd.qvel[cs.ball_dof + 3 : cs.ball_dof + 6])
            self.cluster_steps += n
        else:
            self.steps += n
        d.qpos[s.player_qpos] = pos[-1, 1:, :2]
        d.qvel[s.player_dof] = vel[-1, 1:, :2]
        d.qpos[self.ball_q] = pos[-1, 0]
        d.qvel[self.ball_v] = vel[-1, 0]
        if spin is None:
            d.qpos[self.spin_q] = quat
        else:
            d.qpos[self.spin_q], d.qvel[self.spin_v] = spin
        d.time += n * DT
        return pos, vel
