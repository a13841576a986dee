"""The world of one game: its state (MjData, drives, kicks, cameras, batteries), its stepping and
its ground truth. The effectors (`soccer.sim.effectors`) and placing bodies (`soccer.sim.placement`)
act on this state. The stepping is split only where something changes (a kick's force ends, a
battery runs out), and each stretch is stepped by MuJoCo in C or, where no contact can begin
(`physics="event"`, the default), advanced in closed form (`soccer.sim.freeflight`). Angles are
radians.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable

import mujoco
import numpy as np

from localization.geometry import norm

from ..protocol.constants import (
    BATTERY_DRAIN,
    DT,
    STEPS_PER_SECOND,
)
from ..protocol.side import signs
from ..seeding import stream
from .config import GameConfig
from .effectors import Effectors
from .freeflight import FreeFlight
from .placement import Placement, Teleport
from .roster import Roster
from .scene import Scene, build_scene

TOUCH_MARGIN = 0.01  # a player touches the ball when their centres are this close beyond contact
PUSH_SPEED = 2.0  # m/s a collision may add to a player's or the ball's speed, for the touch bounds

# called with the times (k,) of k server steps and the positions and velocities (k, B, 3) after each
Recorder = Callable[[np.ndarray, np.ndarray, np.ndarray], None]


class PhysicsError(RuntimeError):
    """MuJoCo could not integrate the world (it warned of an unstable state): the game must stop."""


def _log_mujoco_warning(message: str) -> None:
    logging.getLogger("soccer.mujoco").warning(message)


# MuJoCo's own handler writes MUJOCO_LOG.TXT into the working directory: route its warnings to
# logging instead (World.step turns them into a PhysicsError)
if mujoco.get_mju_user_warning() is None:
    mujoco.set_mju_user_warning(_log_mujoco_warning)


class World(Placement, Effectors):
    """MuJoCo world of one game: its state and its stepping. All per-player quantities are arrays
    over players (A, ...). Placing bodies (`Placement`) and the effectors (`Effectors`) are defined
    in their own modules and act on this state."""

    def __init__(self, config: GameConfig, roster: Roster) -> None:
        self.config = config
        self.scene: Scene = build_scene(config, roster)
        self.model = self.scene.model
        self.data = mujoco.MjData(self.model)
        self.reseed(config.seed)
        s = self.scene
        self.names = s.names
        self.n_players = s.n_players
        self.side = np.array([int(slot.side) for slot in s.slots])
        self.unum = np.array([slot.unum for slot in s.slots])
        self.team_sign = signs(self.side)  # team frame x, y = sign * global x, y
        # qpos / qvel indices of x and y of every body, ball first (ball, players...)
        self._xy_qpos = np.vstack([[s.ball_qpos, s.ball_qpos + 1], s.player_qpos])
        self._xy_dof = np.vstack([[s.ball_dof, s.ball_dof + 1], s.player_dof])
        self.body_names = ("ball",) + self.names
        self._player_body = np.array([self.model.body(f"{name}/player").id for name in self.names])
        b = config.bodies
        self._touch_reach2 = (b.agent_radius + b.ball_radius + TOUCH_MARGIN) ** 2
        self._ball_slice = slice(s.ball_qpos, s.ball_qpos + 3)
        q, v = s.player_blocks()
        self._player_q, self._player_v = self.data.qpos[q].reshape(-1, 2), self.data.qvel[v].reshape(-1, 2)  # views
        self._player_f = self.data.qfrc_applied[v].reshape(-1, 2)
        self.free_flight = (
            FreeFlight(
                config,
                s,
                self.data,
                (self._player_body, self._player_q, self._player_v, self._player_f),
                self.check_warnings,
            )
            if config.physics == "event"
            else None
        )
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Players at their start positions, the ball at the centre, everything at rest: the model's
        initial state."""
        mujoco.mj_resetData(self.model, self.data)
        n = self.n_players
        self.step_index = 0
        self.drive_force = np.zeros((n, 2))  # global, N; persistent
        self.kick_force = np.zeros((n, 3))  # global, N; acts while step_index < kick_until
        self.kick_until = np.zeros(n, dtype=np.int64)
        self.pan_tilt = np.zeros((n, 2))  # team frame, rad
        self.battery = np.full(n, 100.0)  # percent
        self.teleports: list[Teleport] = []  # since the game last took them (at the end of a cycle)
        if self.free_flight is not None:
            self.free_flight.steps = self.free_flight.cluster_steps = 0
        mujoco.mj_forward(self.model, self.data)
        self.begin_cycle()

    def reseed(self, seed: int) -> None:
        """Effector noise streams of `seed` (`soccer.seeding`): one per effector."""
        self.rng = {name: stream(seed, name) for name in ("drive", "kick", "pantilt", "catch")}

    def take_teleports(self) -> tuple[Teleport, ...]:
        """The teleports since the last call, in order, and forget them (the game's cycle reports them)."""
        out, self.teleports = tuple(self.teleports), []
        return out

    @property
    def time(self) -> float:
        """Simulated time since reset (s)."""
        return self.step_index / STEPS_PER_SECOND

    def stepping_shares(self) -> dict[str, float]:
        """The shares of server steps since reset with every body in closed form and with some bodies
        in a cluster model (both 0 in pure-MuJoCo mode)."""
        ff, n = self.free_flight, max(self.step_index, 1)
        return {"closed_form_share": ff.steps / n if ff else 0.0, "cluster_share": ff.cluster_steps / n if ff else 0.0}

    @property
    def ball_pos(self) -> np.ndarray:
        q = self.scene.ball_qpos
        return self.data.qpos[q : q + 3].copy()

    @property
    def ball_vel(self) -> np.ndarray:
        v = self.scene.ball_dof
        return self.data.qvel[v : v + 3].copy()

    @property
    def player_pos(self) -> np.ndarray:
        """(A, 3) global centres."""
        p = np.empty((self.n_players, 3))
        p[:, :2] = self._player_q
        p[:, 2] = self.config.bodies.agent_radius
        return p

    @property
    def player_vel(self) -> np.ndarray:
        v = np.zeros((self.n_players, 3))
        v[:, :2] = self._player_v
        return v

    def body_states(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities (B, 3) of the ball and every player, in `body_names` order."""
        d, s = self.data, self.scene
        pos = np.empty((self.n_players + 1, 3))
        vel = np.zeros((self.n_players + 1, 3))
        pos[:, :2] = d.qpos[self._xy_qpos]
        vel[:, :2] = d.qvel[self._xy_dof]
        pos[0, 2] = d.qpos[s.ball_qpos + 2]
        vel[0, 2] = d.qvel[s.ball_dof + 2]
        pos[1:, 2] = self.config.bodies.agent_radius
        return pos, vel

    # ------------------------------------------------------------------ stepping
    def begin_cycle(self) -> None:
        """Start collecting the ball's path and the touches of the steps to come (for the referee)."""
        self.ball_path = [self.ball_pos]
        self.touches: list[tuple[int, int]] = []  # (step index, player) whenever a player touches the ball

    def _touch_candidates(self, duration: float) -> np.ndarray:
        """Players that could reach the ball within `duration` s: bounds on the ball's speed (plus
        a kick acting, plus what a collision can add) and each player's (plus full drive, plus a
        push). The others are not checked step by step."""
        d = self.data
        b = self.config.bodies
        v_ball = float(np.hypot(*d.qvel[self.scene.ball_dof : self.scene.ball_dof + 2]))
        v_ball += float(np.linalg.norm(d.xfrc_applied[self.scene.ball_body, :2])) / self.config.ball_mass * duration
        v_play = (
            np.hypot(*d.qvel[self.scene.player_dof].T)
            + self.config.coefficients.F_dmax / b.agent_mass * duration
            + PUSH_SPEED
        )
        reach = np.sqrt(self._touch_reach2) + duration * (v_ball + 3 * v_play)
        gap = np.hypot(*(d.qpos[self.scene.player_qpos] - d.qpos[self.scene.ball_qpos : self.scene.ball_qpos + 2]).T)
        return np.flatnonzero(gap <= reach)

    def _mujoco_steps(self, k: int, recorder: Recorder | None) -> None:
        """k server steps of MuJoCo's (each `substeps` steps, in C). After every one the ball's
        position and which nearby players touch it are noted, and the recorder's rows."""
        m, d, sub = self.model, self.data, self.config.contact.substeps
        near = self._touch_candidates(k * DT)
        near_q = self.scene.player_qpos[near]
        q = d.qpos
        rows = [] if recorder is not None else None
        for _ in range(k):
            mujoco.mj_step(m, d, nstep=sub)
            self.step_index += 1
            ball = q[self._ball_slice].copy()
            self.ball_path.append(ball)
            if len(near):
                rel = q[near_q] - ball[:2]
                d2 = np.einsum("ij,ij->i", rel, rel) + (ball[2] - self.config.bodies.agent_radius) ** 2
                if d2.min() <= self._touch_reach2:
                    self.touches.extend((self.step_index, int(i)) for i in near[d2 <= self._touch_reach2])
            if rows is not None:
                rows.append(self.body_states())
        if rows:
            pos, vel = (np.stack(x) for x in zip(*rows))
            recorder(self._times(k), pos, vel)

    def _event_steps(self, k: int, recorder: Recorder | None) -> None:
        """k server steps of constant forces, event-driven: stretches proven free in closed form,
        the bodies that might touch something in a cluster model. A stretch is kept up to where a
        body of the cluster went beyond its bound; a stretch that keeps nothing is tried again
        shorter, and a single step that still fails is MuJoCo's for everyone."""
        ff = self.free_flight
        done, limit = 0, k
        while done < k:
            h = min(limit, k - done)
            safe, involved, goals = ff.prove(h)
            if safe == h or safe >= max(1, h // 4):  # no contact can begin in `safe` steps
                h = safe
                involved[:] = False
            states = ff.step(h, involved, goals)
            if states is not None:
                self._stepped(*states, recorder)
                done += len(states[0])  # fewer than h if a body of the cluster went beyond its bound
                limit = k  # the next stretch may be long again
            elif h > 1:
                limit = max(1, h // 4)
            else:
                self._mujoco_steps(1, recorder)
                done += 1

    def _stepped(self, pos: np.ndarray, vel: np.ndarray, recorder: Recorder | None) -> None:
        """The per-step outputs of k steps taken outside `mj_step`: positions, velocities (k, B, 3)."""
        k = len(pos)
        first = self.step_index + 1
        self.step_index += k
        ball = pos[:, 0]
        self.ball_path.extend(ball)
        rel = pos[:, 1:, :2] - ball[:, None, :2]
        d2 = np.einsum("kij,kij->ki", rel, rel) + ((ball[:, 2] - self.config.bodies.agent_radius) ** 2)[:, None]
        for j, i in zip(*np.nonzero(d2 <= self._touch_reach2)):
            self.touches.append((first + int(j), int(i)))
        if recorder is not None:
            recorder(self._times(k), pos, vel)

    def record(self, recorder: Recorder) -> None:
        """Hand the recorder the current state, as one row."""
        pos, vel = self.body_states()
        recorder(np.array([self.time]), pos[None], vel[None])

    def _times(self, k: int) -> np.ndarray:
        """The times (k,) of the last k server steps."""
        return np.arange(self.step_index - k + 1, self.step_index + 1) / STEPS_PER_SECOND

    def step(self, nsteps: int, recorder: Recorder | None = None) -> None:
        """Advance `nsteps` server steps. After every step the ball's position and the players
        touching it are added to `ball_path` and `touches` (collected since `begin_cycle`); a
        recorder, if given, is called with the times (k,), positions and velocities (k, B, 3) of
        `body_names` of every stretch of k steps. The stepping is split where a force changes (a
        kick's ends, a battery runs out); with event-driven physics, every stretch that `FreeFlight`
        proves free of contacts is done in closed form, the rest by MuJoCo."""
        if nsteps < 0:
            raise ValueError(f"number of steps must be non-negative, got {nsteps}")
        end = self.step_index + nsteps
        d, ball = self.data, self.scene.ball_body
        while self.step_index < end:
            acting = self.kick_until > self.step_index
            stop = end
            if acting.any():
                stop = min(stop, int(self.kick_until[acting].min()))
            force = norm(self.drive_force)
            driving = (force > 0) & (self.battery > 0)
            if driving.any():
                # steps until a battery runs out, capped before the cast (a tiny drive would overflow it)
                empty_in = np.minimum(self.battery[driving] / (force[driving] * BATTERY_DRAIN), end - self.step_index)
                stop = min(stop, self.step_index + max(1, int(np.ceil(empty_in.min()))))
            d.xfrc_applied[ball, :3] = self.kick_force[acting].sum(axis=0) if acting.any() else 0.0
            k = stop - self.step_index
            if self.free_flight is None:
                self._mujoco_steps(k, recorder)
            else:
                self._event_steps(k, recorder)
            if driving.any():
                self.battery[driving] = np.maximum(0.0, self.battery[driving] - force[driving] * BATTERY_DRAIN * k)
                if (self.battery[driving] <= 0).any():
                    self._apply_drive()
        d.xfrc_applied[ball, :3] = 0.0
        self.check_warnings()

    def check_warnings(self, *clusters: mujoco.MjData) -> None:
        """Raise PhysicsError if MuJoCo warned since the reset (it then resets the state itself, so
        going on would be silently wrong), in the world's data or in the given cluster models' (each
        checked right after it stepped), or the state is not finite."""
        d = self.data
        for data in (d, *clusters):
            number = data.warning.number
            if number.any():
                i = int(np.flatnonzero(number)[0])
                text = mujoco.mju_warningText(mujoco.mjtWarning(i), data.warning[i].lastinfo)
                raise PhysicsError(f"MuJoCo: {text} (at t = {self.time:.2f} s; the world cannot go on)")
        finite = math.isfinite(d.qpos.sum() + d.qvel.sum()) or (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all())
        if not finite:  # (a NaN or an infinity carries into the sum; the sum alone is the fast check)
            raise PhysicsError(f"the simulation diverged (a state that is not finite) at t = {self.time:.2f} s")
