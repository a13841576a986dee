"""Percepts of every agent at once: Vision, GameState, AgentState and hear (PROTOCOL.md section 5).

One percept representation: `Percepts` holds the arrays of all agents (leading axis A, agent order
of the world), `Percepts[i]` is agent i's `Percept`. Vision is polar, (distance m, theta rad,
phi rad): theta is the object's horizontal angle in the agent's team frame minus pan, normalised to
(-pi, pi]; phi its elevation minus tilt. Objects are the 8 landmarks, the ball, then every player in
world order (an agent never sees itself). Rows of unseen objects are NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import GameConfig

HALF_FOV_H = math.radians(90.0)  # 180 degrees horizontally around pan
HALF_FOV_V = math.radians(45.0)  # 90 degrees in latitude around tilt
MIN_DISTANCE = 0.1  # closer objects are skipped
HEAR_RANGE = 50.0
HEAR_INTERVAL = 0.4  # at most one message per team every 0.4 s per listener
MAX_MESSAGE = 20
TEMPERATURE = 23.0


@dataclass(frozen=True)
class GameInfo:
    """The constants the first GameState carries (m, kg), and who the agent is."""

    unum: int
    side: str  # "left" or "right"
    field_length: float
    field_width: float
    field_height: float
    goal_width: float
    goal_depth: float
    goal_height: float
    border_size: float
    agent_mass: float
    agent_radius: float
    agent_max_speed: float
    ball_radius: float
    ball_mass: float


@dataclass(frozen=True)
class Heard:
    """A heard message: game time it was said, direction of the speaker in the listener's team frame
    (rad; None for the agent's own message) and the text."""

    time: float
    direction: float | None
    message: str


@dataclass(frozen=True, eq=False)
class Percept:
    """One agent's percept. `vision` (K, 3) and `seen` (K,) follow `objects` (K names)."""

    time: float
    playmode: str
    objects: tuple[str, ...]
    vision: np.ndarray
    seen: np.ndarray
    agent_state: bool  # pan_tilt, battery and temperature are reported in this percept
    pan_tilt: np.ndarray  # (2,) rad; integer degrees when rounding is on; NaN when not reported
    battery: float
    temperature: float
    hear: tuple[Heard, ...] = ()
    info: GameInfo | None = None
    teleported: bool = False  # moved by the rules since the last percept (not in the 2006 protocol)

    def polar(self, name: str) -> np.ndarray | None:
        """(d, theta, phi) of a named object, or None if it was not seen."""
        k = self.objects.index(name)
        return self.vision[k] if self.seen[k] else None


@dataclass(frozen=True, eq=False)
class Percepts:
    """The percepts of all A agents of one cycle. Arrays have a leading agent axis."""

    time: float
    playmode: str
    objects: tuple[str, ...]
    vision: np.ndarray  # (A, K, 3)
    seen: np.ndarray  # (A, K)
    agent_state: bool
    pan_tilt: np.ndarray  # (A, 2)
    battery: np.ndarray  # (A,)
    hear: tuple[tuple[Heard, ...], ...]  # A tuples
    info: tuple[GameInfo, ...] | None
    teleported: np.ndarray  # (A,) moved by the rules since the last percept

    def __len__(self) -> int:
        return self.vision.shape[0]

    def __getitem__(self, i: int) -> Percept:
        return Percept(
            time=self.time,
            playmode=self.playmode,
            objects=self.objects,
            vision=self.vision[i],
            seen=self.seen[i],
            agent_state=self.agent_state,
            pan_tilt=self.pan_tilt[i],
            battery=float(self.battery[i]),
            temperature=TEMPERATURE if self.agent_state else math.nan,
            hear=self.hear[i],
            info=None if self.info is None else self.info[i],
            teleported=bool(self.teleported[i]),
        )

    def __iter__(self):
        return (self[i] for i in range(len(self)))


def legal_message(message: str) -> bool:
    """A `say` message: one token of printable ASCII without space or parentheses, 1-20 characters."""
    return (
        isinstance(message, str)
        and 0 < len(message) <= MAX_MESSAGE
        and all(33 <= ord(c) <= 126 and c not in "()" for c in message)
    )


class Perception:
    """Computes the noisy percepts of all agents from the world's ground truth."""

    def __init__(self, config: GameConfig, names: tuple[str, ...], side: np.ndarray, unum: np.ndarray,
                 landmark_names: tuple[str, ...], landmarks: np.ndarray, rng: np.random.Generator) -> None:
        self.config = config
        self.rng = rng
        self.names = names
        self.n = len(names)
        self.team_sign = np.where(side == 0, 1.0, -1.0)
        self.side = side
        self.landmarks = np.asarray(landmarks, float)
        self.objects = tuple(landmark_names) + ("ball",) + tuple(names)
        self._n_static = len(landmark_names) + 1
        # an agent never sees itself
        self._self_mask = np.zeros((self.n, len(self.objects)), dtype=bool)
        self._self_mask[np.arange(self.n), self._n_static + np.arange(self.n)] = True
        self._last_heard = np.full((self.n, 2), -np.inf)  # per listener and speaker side
        f, b = config.field, config.bodies
        self._info = tuple(
            GameInfo(int(u), "left" if s == 0 else "right", f.length, f.width, f.wall_height, f.goal_width,
                     f.goal_depth, f.goal_height, 2 * f.border, b.agent_mass, b.agent_radius,
                     b.agent_max_speed, b.ball_radius, config.ball_mass)
            for s, u in zip(side, unum)
        )

    def reset(self) -> None:
        self._last_heard[:] = -np.inf

    def vision(self, player_pos: np.ndarray, ball_pos: np.ndarray, pan_tilt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Noisy polar vision (A, K, 3) and the seen mask (A, K) for every agent."""
        obj = np.concatenate([self.landmarks, ball_pos[None], player_pos])  # (K, 3)
        rel = obj[None, :, :] - player_pos[:, None, :]  # (A, K, 3)
        rel[:, :, :2] *= self.team_sign[:, None, None]
        horiz = np.hypot(rel[..., 0], rel[..., 1])
        d = np.sqrt(horiz**2 + rel[..., 2] ** 2)
        theta = _wrap(np.arctan2(rel[..., 1], rel[..., 0]) - pan_tilt[:, 0:1])
        phi = np.arctan2(rel[..., 2], horiz) - pan_tilt[:, 1:2]
        seen = (d >= MIN_DISTANCE) & (np.abs(theta) <= HALF_FOV_H) & (np.abs(phi) <= HALF_FOV_V) & ~self._self_mask
        noise = self.config.noise
        sig = np.array([1.0, math.radians(noise.vision_theta_deg), math.radians(noise.vision_phi_deg)])
        polar = np.stack([d, theta, phi], axis=-1)
        if noise.vision_distance > 0 or sig[1] > 0 or sig[2] > 0:
            z = self.rng.standard_normal(polar.shape)
            polar[..., 0] += noise.vision_distance * d * z[..., 0]
            polar[..., 1] = _wrap(theta + sig[1] * z[..., 1])
            polar[..., 2] += sig[2] * z[..., 2]
        polar[~seen] = np.nan
        return polar, seen

    def hear(self, said: list[tuple[int, str, float]], player_pos: np.ndarray) -> tuple[tuple[Heard, ...], ...]:
        """Deliver messages said since the last percept: (speaker index, text, game time) in order of
        arrival. Heard within 50 m; per listener at most one message per speaker team every 0.4 s,
        the first to arrive wins."""
        out: list[list[Heard]] = [[] for _ in range(self.n)]
        for speaker, text, t in said:
            if not legal_message(text):
                continue
            team = int(self.side[speaker])
            rel = player_pos[speaker, :2] - player_pos[:, :2]
            dist = np.hypot(rel[:, 0], rel[:, 1])
            listen = (dist <= HEAR_RANGE) & (t - self._last_heard[:, team] >= HEAR_INTERVAL - 1e-9)
            direction = np.arctan2(rel[:, 1] * self.team_sign, rel[:, 0] * self.team_sign)
            for i in np.flatnonzero(listen):
                out[i].append(Heard(t, None if i == speaker else float(direction[i]), text))
            self._last_heard[listen, team] = t
        return tuple(tuple(h) for h in out)

    def sense(self, time: float, playmode: str, index: int, player_pos: np.ndarray, ball_pos: np.ndarray,
              pan_tilt: np.ndarray, battery: np.ndarray, heard: tuple[tuple[Heard, ...], ...],
              teleported: np.ndarray) -> Percepts:
        """The percepts of the `index`-th percept cycle (0 = the first, carrying GameInfo)."""
        vision, seen = self.vision(player_pos, ball_pos, pan_tilt)
        agent_state = index % self.config.timing.agent_state_every == 0
        if agent_state:
            pt = pan_tilt.copy()
            if self.config.noise.agent_state_rounding:
                pt = np.radians(np.round(np.degrees(pt)))
            batt = battery.copy()
        else:
            pt = np.full((self.n, 2), np.nan)
            batt = np.full(self.n, np.nan)
        return Percepts(
            time=time,
            playmode=playmode,
            objects=self.objects,
            vision=vision,
            seen=seen,
            agent_state=agent_state,
            pan_tilt=pt,
            battery=batt,
            hear=heard,
            info=self._info if index == 0 else None,
            teleported=teleported,
        )


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles to (-pi, pi]."""
    return np.pi - np.mod(np.pi - a, 2 * np.pi)
