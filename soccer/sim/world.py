"""The world of one game: effectors applied to all players as arrays, stepping, ground truth.

Effectors follow docs/protocol.md section 4 with the paper's Table 1 noise. Forces are set on MjData; the
stepping is split only where something changes (a kick's force ends, a battery runs out), and each
stretch is stepped by MuJoCo in C or, where no contact can begin (`physics="event"`, the default),
advanced in closed form (`soccer.sim.freeflight`). Angles are radians; vectors given in a team
frame are converted here (the right team's frame is the global one rotated by 180 degrees).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from localization.geometry import norm

from ..protocol.actions import check_mask, clip_drive, command_rows
from ..protocol.constants import (
    BATTERY_DRAIN,
    DT,
    KICK_ELEVATION_MAX_DEG,
    KICK_POWER_MAX,
    KICK_POWER_MIN,
    KICK_STEPS,
    PAN_LIMIT,
    PAN_STEP_MAX,
    STEPS_PER_SECOND,
    TILT_LIMIT,
    TILT_STEP_MAX,
)
from ..protocol.side import signs
from ..seeding import stream
from .config import GameConfig
from .freeflight import FreeFlight
from .roster import Roster
from .scene import Scene, build_scene

PLAYER_GAP = 0.5  # a placed player keeps this far (centre to centre) from every other body
PLACE_MARGIN = 0.05  # m a placed player keeps from the walls
PENETRATION_TOLERANCE = 1e-3  # m: a trainer's placement may not sink deeper than this into a body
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


@dataclass(frozen=True)
class Teleport:
    """A player moved by the rules (beam, catch clearance, referee): velocity zeroed."""

    step: int  # the physics step at which it happened
    player: int
    position: tuple[float, float, float]  # global, m
    reason: str
    told: bool = True  # the player's next percept says it was moved (a trainer may move it silently)


_PANTILT_STEP = np.array([PAN_STEP_MAX, TILT_STEP_MAX])  # rad, per command
_PANTILT_LIMIT = np.array([PAN_LIMIT, TILT_LIMIT])


class World:
    """MuJoCo world of one game. All per-player quantities are arrays over players (A, ...)."""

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

    # ------------------------------------------------------------------ trainer (ground truth tools)
    def set_ball(self, pos, vel=(0.0, 0.0, 0.0)) -> None:
        """Place the ball (global, m and m/s), at rest by default, and cancel kicks acting on it.
        Refused (ValueError, nothing changed) outside the walls, below the ground or inside a body."""
        pos, vel = np.asarray(pos, float), np.asarray(vel, float)
        if pos.shape != (3,) or vel.shape != (3,) or not (np.isfinite(pos).all() and np.isfinite(vel).all()):
            raise ValueError(f"ball position and velocity must be 3 finite numbers, got {pos.tolist()}, {vel.tolist()}")
        f, r = self.config.field, self.config.bodies.ball_radius
        lim = np.append(f.walls_limit(r), f.wall_height - r)
        if np.any(np.abs(pos[:2]) > lim[:2]) or not r - PENETRATION_TOLERANCE <= pos[2] <= lim[2]:
            raise ValueError(
                f"the ball must be placed inside the walls and on or above the ground: |x| <= {lim[0]:g}, "
                f"|y| <= {lim[1]:g}, {r:g} <= z <= {lim[2]:g} m, got {pos.tolist()}"
            )
        q, v = self.scene.ball_qpos, self.scene.ball_dof
        saved = self.data.qpos.copy(), self.data.qvel.copy()
        self.data.qpos[q : q + 3] = pos
        self.data.qpos[q + 3 : q + 7] = (1, 0, 0, 0)
        self.data.qvel[v : v + 3] = vel
        self.data.qvel[v + 3 : v + 6] = 0
        mujoco.mj_forward(self.model, self.data)
        self._refuse_overlaps([self.scene.ball_body], saved, "the ball")
        self.kick_until[:] = 0

    def teleport(self, players, positions, reason: str, told: bool = True) -> None:
        """Move players (global x, y) and zero their velocity; recorded in `teleports` (`told`: the
        players' next percepts say so). Refused (ValueError, nothing changed) outside the walls or
        inside another body."""
        players = np.atleast_1d(np.asarray(players, dtype=int))
        positions = np.asarray(positions, dtype=float).reshape(len(players), -1)[:, :2]
        if not np.isfinite(positions).all():
            raise ValueError(f"teleport positions must be finite, got {positions.tolist()}")
        f, r = self.config.field, self.config.bodies.agent_radius
        lim = f.walls_limit(r)
        if np.any(np.abs(positions) > lim):
            raise ValueError(
                f"players must be placed inside the walls, |x| <= {lim[0]:g} and |y| <= {lim[1]:g} m, "
                f"got {positions.tolist()}"
            )
        s = self.scene
        saved = self.data.qpos.copy(), self.data.qvel.copy()
        self.data.qpos[s.player_qpos[players]] = positions
        self.data.qvel[s.player_dof[players]] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._refuse_overlaps(self._player_body[players], saved, "a player")
        for i, p in zip(players, positions):
            self.teleports.append(Teleport(self.step_index, int(i), (float(p[0]), float(p[1]), r), reason, told))

    def _refuse_overlaps(self, bodies, saved, what: str) -> None:
        """After a placement: if any of `bodies` penetrates another body, restore the state `saved`
        (qpos, qvel) and raise ValueError naming what overlaps."""
        d, m = self.data, self.model
        n = d.ncon
        if n == 0:
            return
        deep = d.contact.dist[:n] < -PENETRATION_TOLERANCE
        body = m.geom_bodyid[d.contact.geom[:n]]  # (n, 2)
        hit = deep & np.isin(body, bodies).any(axis=1)
        if hit.any():
            g = d.contact.geom[int(np.flatnonzero(hit)[0])]
            names = " and ".join(m.geom(int(k)).name or "ground" for k in g)
            d.qpos[:], d.qvel[:] = saved
            mujoco.mj_forward(m, d)
            raise ValueError(f"{what} cannot be placed inside another body ({names} would overlap)")

    def place(self, i: int, target, reason: str, keep_from=(), own_half: bool = False) -> None:
        """Teleport player i to the free spot nearest `target` (global x, y) inside the walls: no other
        player within PLAYER_GAP, not on the ball, not in a goal, outside every (centre, radius) of
        `keep_from`, and with `own_half` in its own half (team-frame x <= 0). Every player the rules
        move is placed this way."""
        f, b = self.config.field, self.config.bodies
        lim = f.walls_limit(b.agent_radius, PLACE_MARGIN)
        others = np.delete(self.player_pos[:, :2], i, axis=0)
        keep = [(self.ball_pos[:2], PLAYER_GAP)] + [(np.asarray(c, float), rad) for c, rad in keep_from]
        target = np.clip(np.asarray(target, float), -lim, lim)  # the nearest point inside the walls first
        for radius in np.arange(0.0, 2.0 * float(np.hypot(*lim)), 0.25):  # out to the whole field if need be
            n = 1 if radius == 0 else max(8, int(2 * math.pi * radius / 0.25))
            a = np.linspace(0, 2 * math.pi, n, endpoint=False)
            p = np.clip(target + radius * np.stack([np.cos(a), np.sin(a)], axis=1), -lim, lim)  # (n, 2)
            ok = np.ones(n, dtype=bool)
            if len(others):
                ok &= np.linalg.norm(p[:, None] - others[None], axis=2).min(axis=1) >= PLAYER_GAP
            for centre, rad in keep:
                ok &= np.linalg.norm(p - centre, axis=1) >= rad
            if own_half:
                ok &= p[:, 0] * self.team_sign[i] <= 0
            for k in np.flatnonzero(ok):
                try:
                    self.teleport([i], [p[k]], reason)
                    return
                except ValueError:  # in a goal's posts or nets: the next spot
                    continue
        raise RuntimeError(f"no free spot to move {self.names[i]} to near {target.tolist()}")

    # ------------------------------------------------------------------ effectors
    def drive(self, mask, vector) -> None:
        """Set the persistent drive of the masked players: a team-frame vector in percent of F_dmax,
        the length of (x, y, z) clipped to 100 (`clip_drive`), then x and y each times N(1, sigma)
        drawn once per command. The z component then has no effect (spheres cannot jump)."""
        mask, vector = command_rows("drive", mask, vector, self.n_players, 3, self.names)
        if not mask.any():
            return
        v = clip_drive(vector[mask])
        sigma = self.config.noise.drive
        if sigma > 0:
            v[:, :2] *= 1.0 + sigma * self.rng["drive"].standard_normal((len(v), 2))
        force = v[:, :2] / 100.0 * self.config.coefficients.F_dmax
        self.drive_force[mask] = force * self.team_sign[mask, None]
        self._apply_drive()

    def _apply_drive(self) -> None:
        """The drive as generalized forces on the slides, clamped per axis as the motors' ctrlrange
        would clamp it (noise can take a component past F_dmax); none with an empty battery."""
        f, out = self.config.coefficients.F_dmax, self._player_f
        np.minimum(np.maximum(self.drive_force, -f), f, out=out)
        out[self.battery <= 0] = 0.0

    def in_kick_reach(self) -> np.ndarray:
        """(A,) players whose centre is within kick reach (0.401 m) of the ball's centre."""
        rel = self.player_pos - self.ball_pos
        return np.einsum("ij,ij->i", rel, rel) <= self.config.bodies.kick_reach**2

    def kick(self, mask, elevation, power) -> np.ndarray:
        """Kick for the masked players in reach whose previous kick no longer acts. The direction is
        from the agent's centre to the ball's (plus noise), the elevation clamped to [0, 50] degrees
        then noised, the power clamped to [1, 100] then noised; the force acts for 10 steps.
        Returns the (A,) mask of kicks that took effect."""
        n = self.n_players
        both = np.stack(np.broadcast_arrays(np.asarray(elevation, float), np.asarray(power, float), np.zeros(n)), 1)
        mask, both = command_rows("kick", mask, both[:, :2], n, 2, self.names)  # (elevation, power)
        if not mask.any():
            return np.zeros(n, dtype=bool)
        elevation, power = both[:, 0], both[:, 1]
        ok = mask & self.in_kick_reach() & (self.kick_until <= self.step_index)
        if not ok.any():
            return ok
        k = int(ok.sum())
        noise = self.config.noise
        rel = self.ball_pos[None, :2] - self.player_pos[ok, :2]
        azimuth = np.arctan2(rel[:, 1], rel[:, 0])
        elev_deg = np.clip(np.degrees(elevation[ok]), 0.0, KICK_ELEVATION_MAX_DEG)
        pw = np.clip(power[ok], KICK_POWER_MIN, KICK_POWER_MAX)
        sigma_elev = noise.kick_elevation_sigma_deg(elev_deg)
        if noise.kick_direction_rad > 0 or noise.kick_power > 0 or np.any(sigma_elev > 0):
            z = self.rng["kick"].standard_normal((k, 3))  # all three drawn, whichever are on
            azimuth = azimuth + noise.kick_direction_rad * z[:, 0]
            elev_deg = elev_deg + sigma_elev * z[:, 1]
            pw = pw + noise.kick_power * z[:, 2]
        f = pw / 100.0 * self.config.coefficients.F_kmax
        phi = np.radians(elev_deg)
        self.kick_force[ok] = np.stack(
            [f * np.cos(phi) * np.cos(azimuth), f * np.cos(phi) * np.sin(azimuth), f * np.sin(phi)], axis=1
        )
        self.kick_until[ok] = self.step_index + KICK_STEPS
        self.touches.extend((self.step_index, int(i)) for i in np.flatnonzero(ok))
        return ok

    def beam(self, mask, position) -> None:
        """Teleport the masked players to a team-frame position: x clamped to the own half, y to the
        field, z forced to the agent radius, velocity zeroed. No noise. A spot another body occupies
        gives the nearest free one (`place`)."""
        mask, position = command_rows("beam", mask, position, self.n_players, 3, self.names)
        if not mask.any():
            return
        f = self.config.field
        x = np.clip(position[mask, 0], -f.half_length, 0.0)
        y = np.clip(position[mask, 1], -f.half_width, f.half_width)
        xy = np.stack([x, y], axis=1) * self.team_sign[mask, None]
        idx = np.flatnonzero(mask)
        lim = f.walls_limit(self.config.bodies.agent_radius, PLACE_MARGIN)
        xy = np.clip(xy, -lim, lim)  # as `place` clips
        if self._all_free(idx, xy):  # what `place` would do for each in turn, in one teleport
            try:
                self.teleport(idx, xy, "beam")
                return
            except ValueError:  # in a goal's posts or nets: the nearest free spots, one by one
                pass
        for i, p in zip(idx, xy):
            self.place(int(i), p, "beam")

    def _all_free(self, players: np.ndarray, spots: np.ndarray) -> bool:
        """Whether every spot (m, 2) is at least PLAYER_GAP from the ball and from every other player,
        where it stands now and where its spot is: then `place` would put each player of `players`
        (m,) on its own spot, whatever the order."""
        pos = self.player_pos[:, :2]
        near = np.linalg.norm(spots[:, None] - pos[None], axis=2)  # (m, A)
        near[np.arange(len(players)), players] = np.inf
        among = np.linalg.norm(spots[:, None] - spots[None], axis=2) + np.diag(np.full(len(players), np.inf))
        ball = np.linalg.norm(spots - self.ball_pos[:2], axis=1)
        return bool((near >= PLAYER_GAP).all() and (among >= PLAYER_GAP).all() and (ball >= PLAYER_GAP).all())

    def pantilt(self, mask, delta) -> None:
        """Relative camera move (rad): each part clamped to 90 / 10 degrees per command, plus
        N(0, 0.25 deg); the result clamped to pan [-180, 180] and tilt [-10, 10] degrees."""
        mask, delta = command_rows("pantilt", mask, delta, self.n_players, 2, self.names)
        if not mask.any():
            return
        d = np.minimum(np.maximum(delta[mask], -_PANTILT_STEP), _PANTILT_STEP)
        sigma = math.radians(self.config.noise.pantilt_deg)
        if sigma > 0:
            d += sigma * self.rng["pantilt"].standard_normal(d.shape)
        d += self.pan_tilt[mask]
        self.pan_tilt[mask] = np.minimum(np.maximum(d, -_PANTILT_LIMIT), _PANTILT_LIMIT)

    def in_own_penalty_area(self, point: np.ndarray) -> np.ndarray:
        """(A,) whether a global point lies in each player's own penalty area."""
        return self.config.field.in_own_penalty_area(point[None, :2] * self.team_sign[:, None])

    def catch(self, mask) -> np.ndarray:
        """Goalkeepers (unum 1) catch a ball in their own penalty area within 0.22 + 0.111 + 0.8 m:
        it is placed at rest in front of the keeper, and other players within 2 m are moved 5 to 7 m
        away. Returns the (A,) mask of the catch that took effect (at most one)."""
        mask = check_mask("catch", mask, self.n_players)
        if not mask.any():
            return np.zeros(self.n_players, dtype=bool)
        ball = self.ball_pos
        dist = np.linalg.norm(self.player_pos - ball, axis=1)
        ok = mask & (self.unum == 1) & self.in_own_penalty_area(ball) & (dist <= self.config.bodies.catch_reach)
        done = np.zeros_like(ok)
        if not ok.any():
            return done
        k = int(np.flatnonzero(ok)[0])
        done[k] = True
        b = self.config.bodies
        keeper = self.player_pos[k]
        front = keeper[:2] + np.array([self.team_sign[k], 0.0]) * (b.agent_radius + b.ball_radius + 0.01)
        away = np.linalg.norm(self.player_pos[:, :2] - keeper[:2], axis=1)
        near = np.flatnonzero((away < 2.0) & (np.arange(self.n_players) != k))
        if len(near):
            d = self.player_pos[near, :2] - keeper[:2]
            norm = np.linalg.norm(d, axis=1, keepdims=True)
            d = np.where(norm > 1e-9, d / np.maximum(norm, 1e-300), [[self.team_sign[k], 0.0]])
            target = keeper[:2] + d * self.rng["catch"].uniform(5.0, 7.0, (len(near), 1))
            for i, p in zip(near, target):
                self.place(int(i), p, "catch", keep_from=[(front, PLAYER_GAP)])
        try:
            self.set_ball((front[0], front[1], b.ball_radius))
        except ValueError:  # in front of the keeper is a goal post: the ball stops where it was caught
            v = self.scene.ball_dof
            self.data.qvel[v : v + 6] = 0.0
            self.kick_until[:] = 0
            mujoco.mj_forward(self.model, self.data)
        self.touches.append((self.step_index, k))
        return done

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
