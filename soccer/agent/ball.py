"""Where each agent believes the ball is and how it moves: a Kalman filter per agent, batched, on the
ball motion model of eqs. (26)-(29) (a free ball under drag), fed with the ball's position from vision
(the agent's own estimated position plus the seen relative vector). Team frame, ground plane.

A kick or a bump is not in the model: when a sighting is far outside what the filter expects (a
chi-square test of 3 sigma in 2 dimensions), the velocity is taken as unknown again and the filter
restarts from the sighting. Between sightings the prediction runs on (the ball is remembered).
"""

from __future__ import annotations

import math

import numpy as np

from localization.geometry import nan_to_zero
from localization.kalman import inv2
from localization.landmarks import sighting

from ..compiled import arg, kernels
from ..protocol.constants import Noise
from .motion import MotionModel

MANOEUVRE_CHI2 = 11.8  # chi-square of 2 degrees of freedom at 3 sigma (p = 0.0027)
VELOCITY_PRIOR = 5.0  # m/s: how fast an unknown ball may be moving
PROCESS_ACCELERATION = 0.5  # m/s^2 of unmodelled acceleration (bumps, the ground)


class BallTracker:
    """Position and velocity of the ball (A, 2) each, with covariance (A, 4, 4), for A agents."""

    def __init__(self, n: int, model: MotionModel, noise: Noise | None = None) -> None:
        self.model = model
        self.sigma = (noise or Noise()).vision_sigma
        self.x = np.full((n, 4), np.nan)  # x, y, vx, vy
        self.P = np.tile(np.eye(4), (n, 1, 1))
        self.age = np.full(n, np.inf)  # seconds since the last sighting

    @property
    def known(self) -> np.ndarray:
        """(A,) agents that have seen the ball at least once."""
        return np.isfinite(self.x[:, 0])

    @property
    def position(self) -> np.ndarray:
        return self.x[:, :2]

    @property
    def velocity(self) -> np.ndarray:
        return self.x[:, 2:]

    def predict(self, dt: float) -> None:
        """The free ball's motion over dt (eqs. 26, 29), for every agent."""
        tau = self.model.tau_B
        e = math.exp(-dt / tau)
        s = tau * (1 - e)
        F = np.array([[1, 0, s, 0], [0, 1, 0, s], [0, 0, e, 0], [0, 0, 0, e]])
        q = PROCESS_ACCELERATION**2
        Q = q * np.array(
            [
                [dt**4 / 4, 0, dt**3 / 2, 0],
                [0, dt**4 / 4, 0, dt**3 / 2],
                [dt**3 / 2, 0, dt**2, 0],
                [0, dt**3 / 2, 0, dt**2],
            ]
        )
        compiled = kernels()
        if compiled is not None:  # the same numbers (soccer.kernels)
            x, P = np.empty_like(self.x), np.empty_like(self.P)
            compiled.ball_predict(self.x, self.P, s, e, Q, x, P)
            self.x, self.P = x, P
        else:
            self.x = self.x @ F.T
            self.P = F @ self.P @ F.T + Q
        self.age = self.age + dt

    def observe(self, polar, seen, own_position, pan, tilt, own_cov=None, angle_sigma=(0.0, 0.0)) -> np.ndarray:
        """Sightings of the ball (polar (A, 3), seen (A,)) by agents at own_position (A, 2) with their
        camera at pan, tilt (A,); own_cov (A, 2, 2) is the uncertainty of own_position, angle_sigma
        (pan's, tilt's (A,)) that of the camera. Returns the ball relative to each agent (A, 2) as
        seen (zero where not)."""
        compiled = kernels()
        if compiled is not None and own_cov is not None:  # the same numbers (soccer.kernels)
            n = len(seen)
            s_d, s_theta, s_phi = self.sigma
            squares = np.array([s_d**2, s_theta**2, s_phi**2])  # Python's powers, as sighting's
            pan, tilt, s_pan, s_tilt = (np.broadcast_to(np.asarray(a, float), (n,)) for a in (pan, tilt, *angle_sigma))
            args = [arg(polar), arg(seen, bool), arg(own_position), arg(pan), arg(tilt), arg(own_cov), arg(s_pan)]
            z, R, rel = np.empty((n, 2)), np.empty((n, 2, 2)), np.empty((n, 2))
            compiled.ball_sighting(*args, arg(s_tilt), squares, z, R, rel)
            self.observe_position(z, seen, R)
            return rel
        rel, R = sighting(np.where(seen[:, None], polar, 0.0), pan, tilt, self.sigma, angle_sigma)
        if own_cov is not None:
            R = R + own_cov
        self.observe_position(np.asarray(own_position, float) + rel[:, :2], seen, R + 1e-6 * np.eye(2))
        return rel[:, :2]

    def observe_position(self, z, mask, R) -> None:
        """Positions z (A, 2) of the ball with covariance R (A, 2, 2) for the agents of `mask` (A,):
        their own sightings, or what a team-mate said."""
        seen = np.asarray(mask, bool)
        if not seen.any():
            return
        compiled = kernels()
        if compiled is not None:  # the same numbers (soccer.kernels)
            z, seen, R = arg(z), arg(seen, bool), arg(R)
            compiled.ball_observe(self.x, self.P, self.age, z, seen, R, MANOEUVRE_CHI2, VELOCITY_PRIOR**2)
            return
        fresh = seen & ~self.known
        innov = z - self.x[:, :2]
        S = self.P[:, :2, :2] + R
        Sinv = inv2(np.where(seen[:, None, None], S, np.eye(2)))
        v = nan_to_zero(innov)
        chi2 = np.einsum("ai,ai->a", v, np.einsum("aij,aj->ai", Sinv, v))  # (einsum of three is far slower)
        restart = fresh | (seen & (chi2 > MANOEUVRE_CHI2))
        update = seen & ~restart
        if update.any():
            K = self.P[update][:, :, :2] @ Sinv[update]  # (M, 4, 2)
            self.x[update] += (K @ innov[update][..., None])[..., 0]
            self.P[update] = self.P[update] - K @ self.P[update][:, :2, :]
        if restart.any():
            self.x[restart] = np.column_stack([z[restart], np.zeros((int(restart.sum()), 2))])
            P = np.zeros((int(restart.sum()), 4, 4))
            P[:, :2, :2] = R[restart]
            P[:, 2:, 2:] = VELOCITY_PRIOR**2 * np.eye(2)
            self.P[restart] = P
        self.age[seen] = 0.0
