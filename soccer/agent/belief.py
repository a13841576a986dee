"""What an agent believes of itself, the ball and the players it sees, from its percepts and its own
commands only: one type for the paper's team, the experiments and any policy that wants it.

Its pose comes from a localizer; the ball's position and velocity from a Kalman filter on the ball
model of eqs. (26)-(29), fed with its own sightings and, when it has not seen the ball for a while,
with what team-mates say ("b<x>,<y>", team frame)."""

from __future__ import annotations

import math

import numpy as np

from localization.geometry import nan_to_zero, polar_to_team

from ..protocol.actions import Actions
from ..protocol.percepts import OWN, Percepts
from .ball import BallTracker

HEARD_AFTER = 0.4  # s without a sighting before an agent takes what a team-mate says
HEARD_SIGMA = 1.0  # m: what a team-mate says, as a sighting
SAY_EVERY = 2  # cycles: the server passes one message per team every 0.4 s


class Belief:
    """What each of A agents believes, updated from its percepts and its own commands (team frame):
    its pose (`pos`, `vel`, `pan`, `tilt`, `cov` and the angles' standard deviations) from its
    `localizer`, the ball (`ball`, a `BallTracker`, and `ball_rel` relative to the agent), the
    team-mates and opponents it sees (`mates_rel`, `opps_rel`). The localizer is anything with
    `model`, `observe(percepts)`, `commanded(actions)` and `estimate()` (a
    `localization.mcl.Estimate`): a `Localizer`, or `Localizers` of groups of agents."""

    def __init__(self, first: Percepts, localizer) -> None:
        self.localizer = localizer
        self.model = localizer.model
        n = len(first)
        self.ball = BallTracker(n, self.model)
        objects = first.objects
        self.k_ball = objects.index("ball")
        info = first.info
        # the agents may be of one team or of both (a stack stepping both teams: see PaperTeam.join)
        self.side = np.array([int(g.side) for g in info])
        self.players = np.flatnonzero(first.object_sides >= 0)
        self.names = np.array(objects)[self.players]  # (P,) the players' vision names, `left_3`
        player_side = first.object_sides[self.players]
        self.mate = self.side[:, None] == player_side[None, :]  # (A, P): which players are each agent's team-mates
        self.unum = np.array([g.unum for g in info])
        g = info[0]
        self.field = g.field()
        self.half = np.array([self.field.half_length, self.field.half_width])
        self.catch_reach = g.catch_reach
        self.sweep = np.ones(n)

    def commanded(self, actions: Actions) -> None:
        """The commands the agents sent this cycle (the localizer predicts with them)."""
        self.localizer.commanded(actions)

    def update(self, p: Percepts) -> None:
        """Localize with this percept, then place the ball and the players it shows."""
        self.localizer.observe(p)
        e = self.localizer.estimate()
        self.pos, self.vel, self.cov = e.mean[:, 0:2], e.mean[:, 2:4], e.cov
        self.pan, self.tilt = e.mean[:, 4], e.mean[:, 5]
        self.pan_std, self.tilt_std = e.pan_std, e.tilt_std
        self.ball.predict(self.model.cycle)
        k = self.k_ball
        self.ball_seen = p.seen[:, k]
        seen_rel = self.ball.observe(
            p.vision[:, k], self.ball_seen, self.pos, self.pan, self.tilt, self.cov, (e.pan_std, e.tilt_std)
        )
        heard = self._heard(p)
        take = ~self.ball_seen & (self.ball.age > HEARD_AFTER) & np.isfinite(heard[:, 0])
        if take.any():
            self.ball.observe_position(heard, take, np.tile(HEARD_SIGMA**2 * np.eye(2), (len(p), 1, 1)))
        # the ball as seen (more precise than a difference of two estimates), else as believed
        self.ball_rel = np.where(self.ball_seen[:, None], seen_rel, self.ball.position - self.pos)
        # every player it sees (A, P, 2), as team-mates and as opponents (NaN for the others)
        rel = polar_to_team(p.vision[:, self.players], self.pan[:, None], self.tilt[:, None])[..., :2]
        seen, mate = p.seen[:, self.players], self.mate[..., None]
        self.mates_rel, self.opps_rel = np.where(mate, rel, np.nan), np.where(mate, np.nan, rel)
        self.mates_seen, self.opps_seen = seen & self.mate, seen & ~self.mate

    @staticmethod
    def _heard(p: Percepts) -> np.ndarray:
        """The ball's position (A, 2) a team-mate said, NaN where none did."""
        out = np.full((len(p), 2), np.nan)
        texts = p.hear_message[:, OWN]
        said: dict[str, tuple[float, float] | None] = {}  # a message is heard by many: read each once
        for i in np.flatnonzero((texts != "") & ~p.hear_self[:, OWN]):
            text = texts[i]
            if text not in said:
                said[text] = _ball_said(text)
            if said[text] is not None:
                out[i] = said[text]
        return out

    def say(self, cycle: int) -> np.ndarray:
        """What each agent says (A,): the ball's position when it sees it, every SAY_EVERY cycles."""
        out = np.full(len(self.ball_seen), "", dtype=object)
        if cycle % SAY_EVERY == 0:
            b = nan_to_zero(self.ball.position)
            for i in np.flatnonzero(self.ball_seen):
                out[i] = f"b{b[i, 0]:.1f},{b[i, 1]:.1f}"
        return out


def _ball_said(text: str) -> tuple[float, float] | None:
    """The ball's position a message "b<x>,<y>" says, or None for any other text."""
    if not text.startswith("b"):
        return None
    try:
        x, y = (float(v) for v in text[1:].split(","))
    except ValueError:
        return None
    return (x, y) if math.isfinite(x) and math.isfinite(y) else None
