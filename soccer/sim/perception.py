"""Percepts of every agent at once from the world's ground truth: Vision, GameState, AgentState and
hear (docs/protocol.md section 5), with the paper's Table 1 noise. What they contain is described in
`soccer.protocol.percepts`; this module is the only place that computes them, and the only place
that handles `say` and hearing. Their numbers have the precision of the server's text (6 significant
digits, angles in degrees: `soccer.protocol.precision`), so that an agent reading them over the
wire sees exactly what an agent in the process sees.
"""

from __future__ import annotations

import numpy as np

from localization.geometry import team_to_polar, wrap

from ..compiled import arg, kernels
from ..protocol.actions import legal_message
from ..protocol.constants import HALF_FOV_H, HALF_FOV_V, HEAR_INTERVAL, HEAR_RANGE, MIN_DISTANCE
from ..protocol.percepts import OPPONENTS, OWN, Percepts
from ..protocol.precision import wire_many
from ..protocol.sexp import wire_info
from ..protocol.side import Side, signs
from ..seeding import stream
from .config import GameConfig


class Perception:
    """Computes the noisy percepts of all agents, and delivers what they said."""

    def __init__(
        self,
        config: GameConfig,
        names: tuple[str, ...],
        side: np.ndarray,
        unum: np.ndarray,
        landmark_names: tuple[str, ...],
        landmarks: np.ndarray,
    ) -> None:
        self.config = config
        self.reseed(config.seed)
        self.names = names
        self.n = len(names)
        self.side = np.asarray(side, dtype=int)
        self.team_sign = signs(self.side)
        self.landmarks = np.asarray(landmarks, float)
        self.objects = tuple(landmark_names) + ("ball",) + tuple(names)
        self._n_static = len(landmark_names) + 1
        self._objects = np.zeros((len(self.objects), 3))  # the landmarks, then the ball and players' rows
        self._objects[: len(self.landmarks)] = self.landmarks
        self._frame_turn = np.where(self.team_sign < 0, np.pi, 0.0)[:, None]  # the team frame's, from the global
        # an agent never sees itself
        self._self_mask = np.zeros((self.n, len(self.objects)), dtype=bool)
        self._self_mask[np.arange(self.n), self._n_static + np.arange(self.n)] = True
        self._self_row = self._n_static + np.arange(self.n)
        self._limits = np.array([MIN_DISTANCE, HALF_FOV_H, HALF_FOV_V])
        self._no_noise = np.zeros((3, 1, 1))
        self.info = tuple(wire_info(config.game_info(int(u), Side(int(s)))) for s, u in zip(self.side, unum))
        self.reset()

    def reseed(self, seed: int) -> None:
        self.rng = stream(seed, "vision")

    def reset(self) -> None:
        self._last_heard = np.full((self.n, 2), -np.inf)  # sim time, per listener and speaker side
        self._said: list[tuple[int, str, float, float]] = []  # speaker, text, game time, sim time

    def vision(
        self, player_pos: np.ndarray, ball_pos: np.ndarray, pan_tilt: np.ndarray, rounded: bool = False
    ) -> tuple[np.ndarray, np.ndarray]:
        """Noisy polar vision (A, K, 3) and the seen mask (A, K) for every agent; `rounded`: with its numbers
        at the text's precision, as percepts carry them (by `soccer.kernels.vision` where it runs)."""
        obj = self._objects
        obj[self._n_static - 1], obj[self._n_static :] = ball_pos, player_pos
        sigma = self.config.noise.vision_sigma
        shape = (self.n, len(self.objects))
        z = self.rng.standard_normal((3, *shape)) if max(sigma) > 0 else None  # all three drawn, whichever are on
        compiled = kernels() if rounded else None
        if compiled is not None:
            polar, seen = np.empty((*shape, 3)), np.empty(shape, bool)
            pan, tilt = pan_tilt[:, 0] + self._frame_turn[:, 0], arg(pan_tilt[:, 1])
            args = (self._self_row, self._no_noise if z is None else z, arg(sigma), self._limits)
            if compiled.vision(obj, arg(player_pos), pan, tilt, *args, polar, seen) == 0:
                return polar, seen
        rel = obj[None, :, :] - player_pos[:, None, :]  # (A, K, 3), global: the team frame turns by 0 or pi
        polar = team_to_polar(rel, pan_tilt[:, 0:1] + self._frame_turn, pan_tilt[:, 1:2])
        d, theta, phi = polar[..., 0], polar[..., 1].copy(), polar[..., 2]
        seen = (d >= MIN_DISTANCE) & (np.abs(theta) <= HALF_FOV_H) & (np.abs(phi) <= HALF_FOV_V) & ~self._self_mask
        if z is not None:
            s_d, s_theta, s_phi = sigma
            polar[..., 0] *= 1.0 + s_d * z[0]
            polar[..., 1] = wrap(theta + s_theta * z[1])
            polar[..., 2] += s_phi * z[2]
        np.copyto(polar, np.nan, where=~seen[..., None])
        if rounded:
            d, angles = wire_many((polar[..., 0], False), (polar[..., 1:], True))
            polar = np.concatenate([d[..., None], angles], axis=-1)
        return polar, seen

    # ------------------------------------------------------------------ say and hear
    def say(self, speakers: np.ndarray, texts: np.ndarray, game_time: float, sim_time: float) -> None:
        """Queue the messages of `speakers` (indices; `texts` theirs) said now. Illegal texts are
        dropped, as the server dropped them (`Actions` refuses them before they get here)."""
        for i, text in zip(speakers, texts):
            if legal_message(text):
                self._said.append((int(i), text, game_time, sim_time))

    def _hear(self, player_pos: np.ndarray):
        """Deliver the messages said since the last percept, in order of arrival: heard within 50 m;
        per listener at most one message per speaker team every 0.4 s (the first wins). (A percept
        interval is shorter than 0.4 s, so a listener takes at most one message per team from it.)"""
        n = self.n
        time = np.full((n, 2), np.nan)
        direction = np.full((n, 2), np.nan)
        me = np.zeros((n, 2), dtype=bool)
        message = np.full((n, 2), "", dtype=object)
        if self._said:
            speakers = np.array([s for s, *_ in self._said])
            t_game = np.array([t for _, _, t, _ in self._said])
            t_sim = np.array([t for *_, t in self._said])
            texts = np.array([m for _, m, _, _ in self._said], dtype=object)
            first = np.full((n, 2), -1)  # the message each listener takes, per hear slot
            compiled = kernels()
            if compiled is not None:  # the same choice and numbers (soccer.kernels)
                args = (self.side, self._last_heard, arg(player_pos), self.team_sign, HEAR_RANGE, HEAR_INTERVAL - 1e-9)
                compiled.hear(speakers, t_sim, *args, first, direction)
            else:
                self._choose(speakers, t_sim, player_pos, first, direction)
            i, slot = np.nonzero(first >= 0)
            m = first[i, slot]
            time[i, slot], me[i, slot], message[i, slot] = t_game[m], speakers[m] == i, texts[m]
        self._said = []
        return time, direction, me, message

    def _choose(self, speakers, t_sim, player_pos, first, direction) -> None:
        """`_hear`'s choice (the numpy reference of `soccer.kernels.hear`): per listener and speaker team
        the first message said within range and 0.4 s after the last it took from that team, into
        first (A, 2) (its index; -1 for none) and direction (A, 2); the listeners' last times updated."""
        rel = player_pos[speakers, None, :2] - player_pos[None, :, :2]  # (M, A, 2) speaker - listener
        dist = np.sqrt(np.sum(rel * rel, axis=2))
        for team in (0, 1):
            said = np.flatnonzero(self.side[speakers] == team)
            if not len(said):
                continue
            ok = (dist[said] <= HEAR_RANGE) & (
                t_sim[said, None] - self._last_heard[None, :, team] >= HEAR_INTERVAL - 1e-9
            )
            heard = ok.any(axis=0)
            taken = said[np.argmax(ok, axis=0)][heard]  # the first message each listener can take
            i = np.flatnonzero(heard)
            slot = np.where(self.side[i] == team, OWN, OPPONENTS)
            first[i, slot] = taken
            r = rel[taken, i] * self.team_sign[i, None]
            direction[i, slot] = np.where(speakers[taken] == i, np.nan, np.arctan2(r[:, 1], r[:, 0]))
            self._last_heard[i, team] = t_sim[taken]

    def sense(
        self,
        time: float,
        playmode: str,
        index: int,
        player_pos: np.ndarray,
        ball_pos: np.ndarray,
        pan_tilt: np.ndarray,
        battery: np.ndarray,
        teleported: np.ndarray,
    ) -> Percepts:
        """The percepts of the `index`-th percept cycle (0 = the first, carrying GameInfo)."""
        vision, seen = self.vision(player_pos, ball_pos, pan_tilt, rounded=True)
        agent_state = index % self.config.timing.agent_state_every == 0
        if agent_state:
            pt = pan_tilt.copy()
            if self.config.noise.agent_state_rounding:
                pt = np.radians(np.round(np.degrees(pt)))
            batt = battery
        else:
            pt = np.full((self.n, 2), np.nan)
            batt = np.full(self.n, np.nan)
        h_time, h_dir, h_self, h_msg = self._hear(player_pos)
        # every number at the text's precision (vision's already)
        pt, batt, h_time, h_dir, time = wire_many(
            (pt, True), (batt, False), (h_time, False), (h_dir, True), (time, False)
        )
        return Percepts(
            time=float(time),
            playmode=playmode,
            objects=self.objects,
            vision=vision,
            seen=seen,
            agent_state=agent_state,
            pan_tilt=pt,
            battery=batt,
            hear_time=h_time,
            hear_direction=h_dir,
            hear_self=h_self,
            hear_message=h_msg,
            info=self.info if index == 0 else None,
            teleported=teleported,
        )
