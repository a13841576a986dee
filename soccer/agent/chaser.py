"""The scripted chaser team: until the paper's agent stack plays, the two players of each team nearest
the ball (as each sees it) run at it, get behind it and kick it towards the opponent goal; the others
hold their formation places. Before kick-off everyone beams to its place. They act on percepts only,
for any batch of agents (one team or both), all at once."""

from __future__ import annotations

import dataclasses

import numpy as np

from localization.geometry import polar_to_team

from ..protocol.actions import Actions
from ..protocol.constants import PAN_STEP_MAX
from ..protocol.percepts import Percepts
from .motion import MotionModel
from .tracking import SelfTracker

# team-frame formation places by unum (x as a fraction of the half length, y of the half width)
FORMATION = np.array(
    [[-0.95, 0.0], [-0.7, -0.6], [-0.7, -0.2], [-0.7, 0.2], [-0.7, 0.6], [-0.4, -0.5],
     [-0.4, -0.15], [-0.4, 0.15], [-0.4, 0.5], [-0.15, -0.2], [-0.15, 0.2]]
)
CHASERS = 2


def formation_places(percepts: Percepts) -> np.ndarray:
    """Team-frame formation places (A, 2) of the agents, from their GameInfo (unum, field size)."""
    info = percepts.info
    unum = np.array([g.unum for g in info])
    size = np.array([[g.field_length / 2, g.field_width / 2] for g in info])
    return FORMATION[unum - 1] * size


class Chasers:
    """Percept-driven scripted players. `act` takes the first percepts (with GameInfo) first."""

    def __init__(self) -> None:
        self.tracker: SelfTracker | None = None

    def _start(self, percepts: Percepts) -> None:
        info = percepts.info
        if info is None:
            raise ValueError("the first percepts must carry GameInfo (the percept right after init)")
        self.model = MotionModel.from_info(info[0])
        self.tracker = SelfTracker(len(percepts), self.model)
        self.places = formation_places(percepts)
        objects = percepts.objects
        self.ball = objects.index("ball")
        self.players = np.array([k for k, n in enumerate(objects) if n.startswith(("left_", "right_"))])
        self.player_side = np.array([0 if objects[k].startswith("left_") else 1 for k in self.players])
        self.side = np.array([int(g.side) for g in info])

    def act(self, percepts: Percepts) -> Actions:
        """The commands of every agent of `percepts` for this cycle."""
        if self.tracker is None or percepts.info is not None:
            self._start(percepts)
        tr = self.tracker
        tr.observe(percepts)
        n = len(percepts)
        if percepts.playmode == "BeforeKickOff":
            beam = np.zeros((n, 3))
            beam[:, :2] = self.places
            acts = dataclasses.replace(Actions.none(n), beam=beam, beam_mask=np.ones(n, bool))
            tr.commanded(acts)
            return acts
        pan, tilt = tr.pan_tilt[:, 0], tr.pan_tilt[:, 1]
        ball_polar = percepts.vision[:, self.ball]  # (A, 3), NaN if unseen
        seen = percepts.seen[:, self.ball]
        ball = polar_to_team(ball_polar, pan, tilt)[:, :2]
        mates = polar_to_team(percepts.vision[:, self.players], pan[:, None], tilt[:, None])[..., :2]
        same = self.side[:, None] == self.player_side[None, :]
        mate_to_ball = np.linalg.norm(mates - ball[:, None, :], axis=2)
        my_dist = np.linalg.norm(ball, axis=1)
        closer = (same & percepts.seen[:, self.players] & (mate_to_ball < my_dist[:, None])).sum(axis=1)
        chase = seen & (closer < CHASERS)
        # look at the ball, or turn 90 degrees to find it
        turn = np.where(seen, np.clip(np.nan_to_num(ball_polar[:, 1]), -PAN_STEP_MAX, PAN_STEP_MAX), PAN_STEP_MAX)
        ahead = ball[:, 0] > 0.1 * my_dist + 0.05
        kick = chase & (ball_polar[:, 0] <= self.model.kick_reach) & ahead
        target = ball + np.array([-0.3, 0.0])
        side_step = np.stack([np.full(n, -0.5), -0.6 * np.sign(np.nan_to_num(ball[:, 1]) + 1e-300)], axis=1)
        target = np.where((ball[:, 0] < 0.1)[:, None], ball + side_step, target)  # beside or behind: go round
        dist = np.linalg.norm(target, axis=1, keepdims=True)
        run = np.where(dist > 0.05, 100.0 * target / np.maximum(dist, 1e-300), 0.0)
        drive = np.zeros((n, 3))
        drive[:, :2] = np.where((chase & ~kick)[:, None], np.nan_to_num(run), 0.0)
        kicks = np.zeros((n, 2))
        kicks[:, 1] = 100.0
        acts = Actions(drive=drive, drive_mask=np.ones(n, bool), kick=kicks, kick_mask=kick,
                       beam=np.zeros((n, 3)), beam_mask=np.zeros(n, bool),
                       pantilt=np.stack([turn, np.zeros(n)], axis=1), pantilt_mask=np.ones(n, bool),
                       catch=np.zeros(n, bool), say=np.full(n, "", dtype=object))
        tr.commanded(acts)
        return acts
