"""What agents know of themselves from their own commands (`SelfTracker`, for a batch of A agents):
the camera's pan and tilt (each command clamped as the effector clamps it; reset whenever AgentState
reports them) and the velocity (eq. 10 under the drive commanded, which persists until changed;
zeroed when the agent is teleported). Team frame, radians, m/s. Commands are taken to act for the
whole next cycle (no action latency). With the landmark fix of a noise-free world, it makes the
belief of E1's noise-free agent (`NoiseFreeBelief`)."""

from __future__ import annotations

import numpy as np

from localization.geometry import polar_to_team
from localization.landmarks import average_position

from ..protocol.actions import Actions, persistent_drive
from ..protocol.constants import PAN_LIMIT, PAN_STEP_MAX, TILT_LIMIT, TILT_STEP_MAX
from ..protocol.percepts import Percepts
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


class NoiseFreeBelief:
    """A noise-free single agent's beliefs, from its percepts and its own commands only: its
    position from the landmarks it sees (the map from GameInfo), its pan, tilt and velocity from its
    commands (`SelfTracker`), the ball's position from vision."""

    def __init__(self, first: Percepts) -> None:
        self.model = MotionModel.from_info(first.info[0])
        names, self.landmarks = landmark_map(first.info)
        self.k_landmarks = [first.objects.index(n) for n in names]
        self.k_ball = first.objects.index("ball")
        self.tracker = SelfTracker(1, self.model)

    @property
    def vel(self) -> np.ndarray:
        return self.tracker.vel[0]

    def observe(self, percepts: Percepts) -> tuple[np.ndarray, np.ndarray | None]:
        """Own position (2,) and the ball's (2,), None if unseen."""
        self.tracker.observe(percepts)
        pan, tilt = self.tracker.pan_tilt[0]
        k = self.k_landmarks
        pos = average_position(percepts.vision[0, k], percepts.seen[0, k], self.landmarks[0], pan, tilt)
        ball = None
        if percepts.seen[0, self.k_ball]:
            ball = pos + polar_to_team(percepts.vision[0, self.k_ball], pan, tilt)[:2]
        return pos, ball

    def look_at_ball(self, percepts: Percepts) -> tuple[float, float]:
        """A pantilt command that centres the ball (or turns 90 degrees to find it)."""
        seen = percepts.seen[0, self.k_ball]
        turn = float(np.clip(percepts.vision[0, self.k_ball, 1], -PAN_STEP_MAX, PAN_STEP_MAX)) if seen else PAN_STEP_MAX
        return (turn, 0.0)

    def commanded(self, actions: Actions) -> None:
        self.tracker.commanded(actions)
