"""The effectors of docs/protocol.md section 4 with the paper's Table 1 noise: drive, kick, beam,
pantilt and the keeper's catch, applied to all players at once as arrays. `Effectors` is part of
`World` (it acts on the world's state: forces on MjData, kick timers, camera angles, batteries).
Vectors given in a team frame are converted here (the right team's frame is the global one rotated
by 180 degrees)."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ..protocol.actions import check_mask, clip_drive, command_rows
from ..protocol.constants import (
    KICK_ELEVATION_MAX_DEG,
    KICK_POWER_MAX,
    KICK_POWER_MIN,
    KICK_STEPS,
    PAN_LIMIT,
    PAN_STEP_MAX,
    TILT_LIMIT,
    TILT_STEP_MAX,
)
from .placement import PLACE_MARGIN, PLAYER_GAP

_PANTILT_STEP = np.array([PAN_STEP_MAX, TILT_STEP_MAX])  # rad, per command
_PANTILT_LIMIT = np.array([PAN_LIMIT, TILT_LIMIT])
# the catch (the 2006 server's): the ball at rest just in front of the keeper, and every other player
# within 2 m of the keeper moved 5 to 7 m away from it
CATCH_BALL_GAP = 0.01  # m between the caught ball and the keeper
CATCH_CLEAR_RADIUS = 2.0  # m
CATCH_CLEAR_TO = (5.0, 7.0)  # m


class Effectors:
    """The effectors of a `World`."""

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
        both = np.empty((n, 2))  # (elevation, power), each a number or one per player
        both[:, 0], both[:, 1] = elevation, power
        mask, both = command_rows("kick", mask, both, n, 2, self.names)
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
        front = keeper[:2] + np.array([self.team_sign[k], 0.0]) * (b.agent_radius + b.ball_radius + CATCH_BALL_GAP)
        away = np.linalg.norm(self.player_pos[:, :2] - keeper[:2], axis=1)
        near = np.flatnonzero((away < CATCH_CLEAR_RADIUS) & (np.arange(self.n_players) != k))
        if len(near):
            d = self.player_pos[near, :2] - keeper[:2]
            norm = np.linalg.norm(d, axis=1, keepdims=True)
            d = np.where(norm > 1e-9, d / np.maximum(norm, 1e-300), [[self.team_sign[k], 0.0]])
            target = keeper[:2] + d * self.rng["catch"].uniform(*CATCH_CLEAR_TO, (len(near), 1))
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
