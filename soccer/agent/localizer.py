"""The localization layer of a batch of agents: a particle filter (`localization.mcl`) fed with each
agent's percepts and its own commands. The map comes from the first percept's GameInfo, the motion
model from the game's constants, the noise levels from Table 1 (or the caller). Team frame.

Each cycle: `observe(percepts)` predicts with the commands sent the cycle before (they act for the
whole cycle: no action latency) and corrects with the percept; `commanded(actions)` records this
cycle's commands for the next prediction.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from localization.mcl import PAN, TILT, VX, VY, Estimate, FilterParams, ParticleFilter, X, Y

from ..protocol.actions import Actions, persistent_drive
from ..protocol.constants import PAN_LIMIT, PAN_STEP_MAX, TILT_LIMIT, TILT_STEP_MAX, Coefficients, Noise
from ..protocol.percepts import Percepts
from ..seeding import player_streams
from .landmarks import landmark_map
from .motion import MotionModel


def filter_params(percepts: Percepts, noise: Noise | None = None, **overrides) -> FilterParams:
    """The filter's settings for the game the first percepts describe: the camera's height from
    GameInfo, the noise levels of `noise` (Table 1 by default), the effector's clamps."""
    noise = noise or Noise()
    info = percepts.info[0]
    values = dict(
        vision_sigma=noise.vision_sigma,
        drive_noise=noise.drive,
        pantilt_noise=np.radians(noise.pantilt_deg),
        pantilt_step=(PAN_STEP_MAX, TILT_STEP_MAX),
        pantilt_limit=(PAN_LIMIT, TILT_LIMIT),
        rounding=np.radians(0.5) if noise.agent_state_rounding else 0.0,
        height=info.agent_radius,
    )
    values.update(overrides)
    return FilterParams(**values)


class Localizer:
    """Self-localization of the agents of `first` (the percepts that carry GameInfo). `start` (A, 2):
    where they are known to start (team frame, e.g. where they beamed), else the first percept's
    landmarks say it (or the whole field, for an agent that sees none); `start_pan_tilt` (A, 2): their
    camera angles if known, else AgentState's (or 0). `rng`: the team's random stream (or the left and
    right teams', for agents of both), from which every agent gets its own (`seeding.player_streams`)."""

    def __init__(
        self,
        first: Percepts,
        rng: np.random.Generator,
        params: FilterParams | None = None,
        coefficients: Coefficients | None = None,
        start=None,
        spread: float = 0.1,
        start_pan_tilt=None,
    ) -> None:
        if first.info is None:
            raise ValueError("a Localizer starts from the percepts that carry GameInfo (the first after init)")
        self.model = MotionModel.from_info(first.info[0], coefficients)
        self.params = params or filter_params(first)
        names, maps = landmark_map(first.info)
        self.rows = [first.objects.index(n) for n in names]
        self.filter = ParticleFilter(maps, self.params, self.model, player_streams(rng, first.info, "localization"))
        n = len(first)
        self.drive = np.zeros((n, 2))  # the persistent drive command, percent
        self.pantilt = np.zeros((n, 2))
        self.pantilt_mask = np.zeros(n, dtype=bool)
        if start_pan_tilt is not None:
            pan_tilt = np.asarray(start_pan_tilt, float)
        else:
            pan_tilt = np.nan_to_num(first.pan_tilt) if first.agent_state else np.zeros((n, 2))
        if start is not None:
            self.filter.initialise(np.arange(n), np.asarray(start, float), spread, pan_tilt=pan_tilt)
        else:
            self.filter.initialise(np.arange(n), np.zeros((n, 2)), 0.0, pan_tilt=pan_tilt)
            self.filter.relocate(np.arange(n), *self._vision(first))  # as after a kidnap

    def _vision(self, percepts: Percepts):
        return percepts.vision[:, self.rows], percepts.seen[:, self.rows]

    def observe(self, percepts: Percepts) -> None:
        """Predict with the last cycle's commands, then correct with this percept."""
        polar, seen = self._vision(percepts)
        force = self.model.drive_force(self.drive)
        pan_tilt = percepts.pan_tilt if percepts.agent_state else None
        self.filter.update(force, polar, seen, self.pantilt, self.pantilt_mask, pan_tilt, percepts.teleported)
        self.pantilt_mask = np.zeros_like(self.pantilt_mask)

    def commanded(self, actions: Actions) -> None:
        """Record this cycle's commands: the drive persists until changed, a pantilt acts once."""
        self.drive = persistent_drive(self.drive, actions)
        self.pantilt = np.where(actions.pantilt_mask[:, None], actions.pantilt, 0.0)
        self.pantilt_mask = actions.pantilt_mask.copy()

    # ------------------------------------------------------------------ beliefs
    def estimate(self) -> Estimate:
        return self.filter.estimate()

    @property
    def position(self) -> np.ndarray:
        """(A, 2) estimated positions, team frame."""
        return self.estimate().mean[:, X : Y + 1]

    @property
    def velocity(self) -> np.ndarray:
        return self.estimate().mean[:, VX : VY + 1]

    @property
    def pan_tilt(self) -> np.ndarray:
        return self.estimate().mean[:, PAN : TILT + 1]


def variant(params: FilterParams, strategy: str | None, **changes) -> FilterParams:
    """The same settings with another SampleLandmarkModel (None: plain MCL)."""
    return dataclasses.replace(params, strategy=strategy, **changes)


class Localizers:
    """Separate localizers of groups of agents (each its own random stream and start: the two teams
    of an experiment), used as one localizer of all `n` agents: the commands and percepts split by
    group, the estimates merged (zero for agents of no group)."""

    def __init__(self, groups: list[tuple[np.ndarray, Localizer]], n: int) -> None:
        if not groups:
            raise ValueError("Localizers needs at least one group of agents")
        self.groups, self.n = groups, n
        self.model = groups[0][1].model

    def observe(self, percepts: Percepts) -> None:
        for idx, loc in self.groups:
            loc.observe(percepts.take(idx))

    def commanded(self, actions: Actions) -> None:
        for idx, loc in self.groups:
            loc.commanded(actions.take(idx))

    def estimate(self) -> Estimate:
        n = self.n
        out = Estimate(np.zeros((n, 6)), np.zeros((n, 2, 2)), np.zeros(n), np.zeros(n))
        for idx, loc in self.groups:
            e = loc.estimate()
            out.mean[idx], out.cov[idx], out.pan_std[idx], out.tilt_std[idx] = e.mean, e.cov, e.pan_std, e.tilt_std
        return out
