"""Placing bodies: the trainer's tools (the ball and players put anywhere inside the walls, refused
inside another body) and the rules' placement of a player on the free spot nearest a target. Every
teleport is recorded (`Teleport`). `Placement` is part of `World` (it acts on the world's MjData)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

PLAYER_GAP = 0.5  # a placed player keeps this far (centre to centre) from every other body
PLACE_MARGIN = 0.05  # m a placed player keeps from the walls
PENETRATION_TOLERANCE = 1e-3  # m: a trainer's placement may not sink deeper than this into a body


@dataclass(frozen=True)
class Teleport:
    """A player moved by the rules (beam, catch clearance, referee): velocity zeroed."""

    step: int  # the physics step at which it happened
    player: int
    position: tuple[float, float, float]  # global, m
    reason: str
    told: bool = True  # the player's next percept says it was moved (a trainer may move it silently)


class Placement:
    """Placing the bodies of a `World`."""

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
