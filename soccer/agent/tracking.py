"""What agents know of themselves from their own commands (`SelfTracker`, for a batch of A agents):
the camera's pan and tilt (each command clamped as the effector clamps it; reset whenever AgentState
reports them) and the velocity (eq. 10 under the drive commanded, which persists until changed;
zeroed when the agent is teleported). Team frame, radians, m/s. Commands are taken to act for the
whole next cycle (no action latency). With the landmark fix of a noise-free world, it makes the
localizer of E1's noise-free agent (`LandmarkFix`, `noise_free_belief`)."""

from __future__ import annotations

import numpy as np

from localization.landmarks import average_position
from localization.mcl import Estimate

from ..protocol.actions import Actions, persistent_drive
from ..protocol.constants import PAN_LIMIT, PAN_STEP_MAX, TILT_LIMIT, TILT_STEP_MAX
from ..protocol.percepts import Percepts
from .belief import Belief
from .landmarks import landmark_map
from .motion import MotionModel


class SelfTracker:
    """Pan, tilt (A, 2) and velocity (A, 2) of A agents, from their percepts and commands."""

    def __init__(self, n: int, model: MotionModel) -> None:
        self.model = model
        self.pan_tilt = np.zeros((n, 2))
        self.vel = np.zeros((n, 2))
        self.drive = np.zeros((n, 2))  # the persistent drive command, percent

    def observe(self, percepts: Percepts) -> None:
        """Take what a percept reports: the rounded pan/tilt of AgentState; a teleport (velocity 0)."""
        if percepts.agent_state:
            ok = np.isfinite(percepts.pan_tilt)
            self.pan_tilt = np.where(ok, percepts.pan_tilt, self.pan_tilt)
        self.vel[percepts.teleported] = 0.0

    def commanded(self, actions: Actions) -> None:
        """Account for the commands sent this cycle: the camera moves by the clamped pantilt, the
        velocity follows eq. (10) over one cycle under the (clipped) drive."""
        m = actions.pantilt_mask
        if m.any():
            d = np.clip(actions.pantilt[m], [-PAN_STEP_MAX, -TILT_STEP_MAX], [PAN_STEP_MAX, TILT_STEP_MAX])
            self.pan_tilt[m] = np.clip(self.pan_tilt[m] + d, [-PAN_LIMIT, -TILT_LIMIT], [PAN_LIMIT, TILT_LIMIT])
        self.drive = persistent_drive(self.drive, actions)
        force = self.model.drive_force(self.drive)
        self.vel = self.model.agent_velocity(self.model.cycle, self.vel, force)


class LandmarkFix:
    """Noise-free self-estimation of A agents: the position the landmarks in sight give (their
    average, `average_position`), pan, tilt and velocity from the agents' own commands
    (`SelfTracker`). Exact in a noise-free world: the localizer of E1's agent (`noise_free_belief`)."""

    def __init__(self, first: Percepts) -> None:
        self.model = MotionModel.from_info(first.info[0])
        names, self.landmarks = landmark_map(first.info)
        self.rows = [first.objects.index(n) for n in names]
        self.tracker = SelfTracker(len(first), self.model)
        self.pos = np.full((len(first), 2), np.nan)  # until the first percept

    def observe(self, percepts: Percepts) -> None:
        self.tracker.observe(percepts)
        pan, tilt = self.tracker.pan_tilt.T
        self.pos = average_position(
            percepts.vision[:, self.rows], percepts.seen[:, self.rows], self.landmarks, pan, tilt
        )

    def commanded(self, actions: Actions) -> None:
        self.tracker.commanded(actions)

    def estimate(self) -> Estimate:
        n = len(self.pos)
        mean = np.column_stack([self.pos, self.tracker.vel, self.tracker.pan_tilt])
        return Estimate(mean, np.zeros((n, 2, 2)), np.zeros(n), np.zeros(n))


def noise_free_belief(first: Percepts) -> Belief:
    """The belief of agents in a noise-free world (E1): a `Belief` whose localizer is `LandmarkFix`."""
    return Belief(first, LandmarkFix(first))
