"""The paper's analytic motion models (eqs. 7-41), vectorised over any leading shape.

Times are seconds from the start of the motion, positions and velocities are arrays whose last axis
is the spatial one (2 for the agent, 2 or 3 for the ball). Every function broadcasts.

Agent: constant drive force F (eq. 5) against linear drag xi_A (eqs. 7-11).
Ball: a kick force F_k for T_k = 0.1 s (eqs. 17-22), then drag and gravity alone (eqs. 26-34).
Beyond the paper: a bounce-aware height model, closed forms for where a ball comes to rest and for
the kick that sends it a distance or makes it arrive with a speed, and the exact dribble kick that
keeps the ball's current speed in eq. (27) (eq. 41 drops it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from localization.geometry import dot, norm

from ..protocol.constants import DT, KICK_MARGIN, KICK_STEPS, RESTITUTION, STEPS_PER_PERCEPT, Coefficients, G, reach
from ..protocol.percepts import GameInfo


@dataclass(frozen=True)
class MotionModel:
    """Coefficients, masses and timing of one game; the methods are eqs. (5)-(41). Build it from the
    first percept's GameInfo with `from_info`; the defaults are the server's."""

    ball_mass: float  # drawn per game: from GameInfo
    coefficients: Coefficients = field(default_factory=Coefficients)
    agent_mass: float = 75.0
    ball_radius: float = 0.111
    restitution: float = RESTITUTION  # the ground's bounce, for the bounce-aware height model
    agent_radius: float = 0.22
    kick_margin: float = KICK_MARGIN  # kick reach beyond contact
    step: float = DT  # physics step, s
    cycle: float = DT * STEPS_PER_PERCEPT  # percept interval: commands change this often, s

    @classmethod
    def from_info(
        cls, info: GameInfo, coefficients: Coefficients | None = None, restitution: float = RESTITUTION
    ) -> MotionModel:
        """The model of the game a GameInfo describes (masses, radii, reach, timing), with the paper's
        coefficients unless others (e.g. refitted) are given."""
        return cls(
            info.ball_mass,
            coefficients or Coefficients(),
            info.agent_mass,
            info.ball_radius,
            restitution,
            info.agent_radius,
            info.kick_margin,
            info.step,
            info.percept_interval,
        )

    @property
    def kick_reach(self) -> float:
        """Centre-to-centre distance within which a kick takes effect (0.401 m), m."""
        return reach(self.agent_radius, self.ball_radius, self.kick_margin)

    @property
    def kick_time(self) -> float:
        """How long a kick's force acts (10 steps, 0.1 s), s."""
        return KICK_STEPS * self.step

    # ------------------------------------------------------------------ constants
    @property
    def tau_A(self) -> float:
        """Agent time constant m_A / xi_A (eq. 9), s."""
        return self.agent_mass / self.coefficients.xi_A

    @property
    def tau_B(self) -> float:
        """Ball time constant m_B / xi_B, s."""
        return self.ball_mass / self.coefficients.xi_B

    @property
    def v_AT(self) -> float:
        """Agent top speed at D = 100 (eq. 8), m/s."""
        return self.coefficients.F_dmax / self.coefficients.xi_A

    def drive_force(self, D):
        """Drive force (N) of a drive command D percent (eq. 5)."""
        return np.asarray(D, float) / 100.0 * self.coefficients.F_dmax

    def kick_force(self, K):
        """Kick force (N) of a kick power K percent (eq. 14)."""
        return np.asarray(K, float) / 100.0 * self.coefficients.F_kmax

    # ------------------------------------------------------------------ agent (eqs. 7-11, 40)
    def agent_velocity(self, t, v0, force):
        """Velocity at t under a constant drive force vector (eqs. 7, 10)."""
        t, v0, force = _col(t), np.asarray(v0, float), np.asarray(force, float)
        v_t = force / self.coefficients.xi_A
        return v_t + (v0 - v_t) * np.exp(-t / self.tau_A)

    def agent_position(self, t, p0, v0, force):
        """Position at t under a constant drive force vector (eq. 11)."""
        t, p0, v0, force = _col(t), np.asarray(p0, float), np.asarray(v0, float), np.asarray(force, float)
        v_t = force / self.coefficients.xi_A
        return p0 + v_t * t + self.tau_A * (v0 - v_t) * (1 - np.exp(-t / self.tau_A))

    def stop_distance(self, speed):
        """Distance an agent coasts with the drive off (eq. 40): v tau_A."""
        return np.asarray(speed, float) * self.tau_A

    def can_reach(self, p0, v0, target, t):
        """Whether an agent at p0 moving at v0 can be at `target` by time t driving at full force
        straight at it: eq. (11) along the line covers the distance by then (time_to_reach <= t,
        without inverting eq. 11)."""
        delta = np.asarray(target, float) - p0
        dist = norm(delta)
        v = np.minimum(dot(v0, delta) / np.maximum(dist, 1e-12), self.v_AT)
        a, tau = self.v_AT, self.tau_A
        return a * t + tau * (v - a) * (1 - np.exp(-np.asarray(t, float) / tau)) >= dist

    def time_to_reach(self, p0, v0, target):
        """Time (s) for an agent at p0 moving at v0 to reach `target` driving at full force straight
        at it (eq. 11 along the line; the velocity across the line is ignored). Newton's method on
        eq. (11), which is convex in t below top speed, from the asymptote's time, which lies above
        the root: it converges from above, to 1e-13 s in 8 steps over the field."""
        p0, v0, target = np.asarray(p0, float), np.asarray(v0, float), np.asarray(target, float)
        delta = target - p0
        dist = norm(delta)
        u = delta / np.maximum(dist, 1e-12)[..., None]
        v = np.minimum(dot(v0, u), self.v_AT)  # faster than top speed: as at top speed
        a, tau = self.v_AT, self.tau_A
        t = (dist + tau * (a - v)) / a
        slow = v - a  # the loop's invariants, as the formulas group them
        lag = tau * slow
        for _ in range(8):
            e = np.exp(-t / tau)
            t = t - (a * t + lag * (1 - e) - dist) / np.maximum(a + slow * e, 1e-12)
        return np.maximum(t, 0.0)

    # ------------------------------------------------------------------ ball (eqs. 17-34)
    def ball_state(self, t, p0, v0, kick_force=None, kick_time: float | None = None, gravity: bool = True):
        """Ball position and velocity at times t (s) after a kick starts: force `kick_force` (N,
        vector) for `kick_time`, then drag alone (eqs. 17-18, 21-22, 26-34). With `gravity` and 3-D
        vectors the last axis is z and falls with g (no ground). Returns (positions, velocities)."""
        t = _col(t)
        kick_time = self.kick_time if kick_time is None else kick_time
        p0, v0 = np.asarray(p0, float), np.asarray(v0, float)
        f = np.zeros_like(v0) if kick_force is None else np.asarray(kick_force, float) * np.ones_like(v0)
        xi, m, tau = self.coefficients.xi_B, self.ball_mass, self.tau_B
        acc = f / xi  # terminal velocity of the kick phase (eq. 17 / 20, without gravity)
        if gravity and v0.shape[-1] == 3:
            grav = np.zeros(3)
            grav[2] = -m * G / xi
        else:
            grav = np.zeros(v0.shape[-1])
        t1 = np.minimum(t, kick_time)
        # kick phase: constant force f plus gravity
        v_t = acc + grav
        p1 = p0 + v_t * t1 + tau * (v0 - v_t) * (1 - np.exp(-t1 / tau))
        v1 = v_t + (v0 - v_t) * np.exp(-t1 / tau)
        # free phase: gravity only (eqs. 28-29, 33-34)
        s = np.maximum(t - kick_time, 0.0)
        p = p1 + grav * s + tau * (v1 - grav) * (1 - np.exp(-s / tau))
        v = grav + (v1 - grav) * np.exp(-s / tau)
        return p, v

    def _height(self, s, z0, vz0, fz=0.0):
        """Height and vertical speed s seconds into a phase of constant vertical force fz with drag
        and gravity: eqs. (21)-(22) with an initial speed, and (33)-(34) when fz = 0."""
        tau = self.tau_B
        v_t = (fz - self.ball_mass * G) / self.coefficients.xi_B  # eq. (20); -g tau_B when fz = 0
        decay = np.exp(-np.asarray(s, float) / tau)
        return z0 + v_t * s + tau * (vz0 - v_t) * (1 - decay), v_t + (vz0 - v_t) * decay

    def ball_height_bounce(self, t, z0: float | None = None, vz0: float = 0.0, kick_fz: float = 0.0):
        """Ball height (m) at times t (s) after a kick with vertical force `kick_fz` (N) starts, with
        bounces: eqs. (22) and (34) between contacts, the vertical speed reversed and scaled by the
        restitution at each landing, at rest once a bounce would rise under a millimetre. A ball the
        kick cannot lift stays on the ground. Horizontal motion is unaffected (frictionless)."""
        t = np.asarray(t, float)
        r, e = self.ball_radius, self.restitution
        z0 = r if z0 is None else z0
        z = np.full(t.shape, r)
        zs, vs = z0, vz0
        if not (kick_fz <= self.ball_mass * G and z0 <= r + 1e-9 and vz0 <= 0):
            during = t <= self.kick_time
            z[during] = np.maximum(self._height(t[during], z0, vz0, kick_fz)[0], r)
            zs, vs = (float(x) for x in self._height(self.kick_time, z0, vz0, kick_fz))
            if zs < r:
                zs, vs = r, 0.0
        t0 = self.kick_time
        while vs > 0 and vs**2 / (2 * G) >= 1e-3 or zs > r + 1e-9:
            land = self._landing_time(zs, vs)
            sel = (t > t0) & (t <= t0 + land)
            z[sel] = self._height(t[sel] - t0, zs, vs)[0]
            v_in = float(self._height(land, zs, vs)[1])
            t0, zs, vs = t0 + land, r, -e * v_in
        return z

    def _landing_time(self, z0: float, vz0: float) -> float:
        """Time until a free ball at z0 rising at vz0 comes down to its radius (eq. 34), by bisection."""
        r = self.ball_radius

        def above(s):
            return float(self._height(s, z0, vz0)[0]) - r

        hi = 2 * max(vz0, 0.0) / G + math.sqrt(2 * max(z0 - r, 0.0) / G) + 0.1
        while above(hi) > 0:
            hi *= 2
        lo = 0.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if above(mid) > 0 else (lo, mid)
        return hi

    def rolling_ball(self, t, p0, v0):
        """Where a ball rolling at v0 with no force is t seconds later (eq. 29): p0 + tau_B v0 (1 - exp(-t / tau_B))."""
        return np.asarray(p0, float) + self.tau_B * np.asarray(v0, float) * (1 - np.exp(-_col(t) / self.tau_B))

    def rest_point(self, p0, v0):
        """Where a ball rolling at v0 with no force comes to rest: p0 + tau_B v0 (eq. 29, t -> inf)."""
        return np.asarray(p0, float) + self.tau_B * np.asarray(v0, float)

    def time_to_slow(self, speed, to_speed):
        """Time (s) for a free ball to slow from `speed` to `to_speed` (eq. 28)."""
        return self.tau_B * np.log(np.asarray(speed, float) / np.asarray(to_speed, float))

    def kick_power_for_distance(self, distance):
        """Power (percent) of a flat kick of a ball at rest that stops `distance` away. The impulse
        F_k T_k over xi_B is the whole distance (eqs. 18, 27, 29 as t -> inf)."""
        return self._power(np.asarray(distance, float) * self.coefficients.xi_B / self.kick_time)

    def kick_distance(self, power):
        """Where a flat kick of `power` (percent) sends a ball at rest: `kick_power_for_distance` inverted."""
        return np.asarray(power, float) / 100.0 * self.coefficients.F_kmax * self.kick_time / self.coefficients.xi_B

    def kick_power_for_arrival(self, distance, speed):
        """Power of a flat kick of a ball at rest that passes `distance` with `speed` (m/s): from eq.
        (29), distance + tau_B speed = F_k T_k / xi_B (valid beyond the 0.1 s kick phase)."""
        d, v = np.asarray(distance, float), np.asarray(speed, float)
        return self._power((d + self.tau_B * v) * self.coefficients.xi_B / self.kick_time)

    def _power(self, force):
        return force / self.coefficients.F_kmax * 100.0

    # ------------------------------------------------------------------ dribble (eq. 41)
    def dribble_kick_force(self, d):
        """Eq. (41): the kick force so that an agent at top speed meets the ball again after d (m),
        assuming the ball's speed before the kick is negligible."""
        d = np.asarray(d, float)
        tau, xi = self.tau_B, self.coefficients.xi_B
        return xi * d / (tau * (1 - np.exp(-d / (self.v_AT * tau))) * (1 - math.exp(-self.kick_time / tau)))

    def kick_force_for_displacement(self, displacement, t, v0=0.0):
        """Kick force (N) that moves a ball with speed v0 along the kick `displacement` (m) in t (s),
        the kick acting the first 0.1 s (eqs. 18, 27, 29 with the ball's own speed kept)."""
        x, t, v0 = np.asarray(displacement, float), np.asarray(t, float), np.asarray(v0, float)
        tau, xi = self.tau_B, self.coefficients.xi_B
        t1 = np.minimum(t, self.kick_time)
        s = np.maximum(t - self.kick_time, 0.0)
        # position = a * F + b * v0 along the line
        a = (t1 - tau * (1 - np.exp(-t1 / tau)) + tau * (1 - np.exp(-t1 / tau)) * (1 - np.exp(-s / tau))) / xi
        b = tau * (1 - np.exp(-t1 / tau)) + tau * np.exp(-t1 / tau) * (1 - np.exp(-s / tau))
        return (x - b * v0) / a


def _col(t):
    """Times as a column for broadcasting against vectors: (..., 1)."""
    return np.asarray(t, float)[..., None]
