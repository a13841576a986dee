"""The scripted chaser team: the player of each team nearest the ball (as each sees it) gets behind it
and kicks it at full power towards the opponent goal (`skills.kick_to`, aimed between the goal's posts
when they are in sight, else straight ahead); the next nearest runs straight at the ball (two at the
same spot would block each other), except in the team's own set pieces, where the nearest alone
plays the ball (a second player running into it pushes it about); the others stop. Before kick-off
everyone beams to its formation place. They act on percepts only, in their own relative frame (no
localization), for any batch of agents (one team or both), all at once."""

from __future__ import annotations

import dataclasses

import numpy as np

from localization.geometry import nan_to_zero, polar_to_team
from localization.mcl import PAN, TILT, VX, VY, X, Y

from ..protocol.actions import Actions
from ..protocol.percepts import Percepts
from ..protocol.playmodes import SET_PIECES, mode_kind
from .formation import formation_places
from .localizer import Localizer
from .skills import kick_to, look_at_ball

CHASERS = 2
KICK_ALIGNMENT = np.radians(15.0)  # kick when the ball is within this of the line to the goal


class Chasers:
    """Percept-driven scripted players; `rng` is their localization's random stream. `act` takes the
    first percepts (with GameInfo) first."""

    def __init__(self, rng: np.random.Generator, chasers: int = CHASERS) -> None:
        self.rng = rng
        self.chasers = chasers  # players of a team that go for the ball
        self.localizer: Localizer | None = None

    def _start(self, percepts: Percepts) -> None:
        info = percepts.info
        if info is None:
            raise ValueError("the first percepts must carry GameInfo (the percept right after init)")
        self.localizer = Localizer(percepts, self.rng)
        self.model = self.localizer.model
        self.goal = np.array([[g.field_length / 2, 0.0] for g in info])  # the opponent goal's centre
        self.places = formation_places(percepts)
        objects = percepts.objects
        self.ball = objects.index("ball")
        self.players = np.flatnonzero(percepts.object_sides >= 0)
        self.player_side = percepts.object_sides[self.players]
        self.side = np.array([int(g.side) for g in info])
        # the opponent goal's posts: G1R, G2R for the left team, G1L, G2L for the right
        self.posts = np.array([[objects.index(f"G{k}{'R' if s == 0 else 'L'}") for k in (1, 2)] for s in self.side])
        self.sweep = np.ones(len(percepts))  # which way to turn when the ball is not in sight

    def act(self, percepts: Percepts) -> Actions:
        """The commands of every agent of `percepts` for this cycle."""
        if self.localizer is None or percepts.info is not None:
            self._start(percepts)
        else:
            self.localizer.observe(percepts)
        loc = self.localizer
        n = len(percepts)
        if percepts.playmode == "BeforeKickOff":
            beam = np.zeros((n, 3))
            beam[:, :2] = self.places
            acts = dataclasses.replace(Actions.none(n), beam=beam, beam_mask=np.ones(n, bool))
            loc.commanded(acts)
            return acts
        est = loc.estimate().mean
        pan, tilt = est[:, PAN], est[:, TILT]
        ball_polar = percepts.vision[:, self.ball]  # (A, 3), NaN if unseen
        seen = percepts.seen[:, self.ball]
        ball = polar_to_team(ball_polar, pan, tilt)[:, :2]
        mates = polar_to_team(percepts.vision[:, self.players], pan[:, None], tilt[:, None])[..., :2]
        same = self.side[:, None] == self.player_side[None, :]
        mate_to_ball = np.linalg.norm(mates - ball[:, None, :], axis=2)
        my_dist = np.linalg.norm(ball, axis=1)
        closer = (same & percepts.seen[:, self.players] & (mate_to_ball < my_dist[:, None])).sum(axis=1)
        kind, taker = mode_kind(percepts.playmode)
        own_piece = kind in SET_PIECES and taker is not None and self.side == int(taker)  # (A,)
        chase = seen & (closer < np.where(own_piece, 1, self.chasers))
        nearest = seen & (closer == 0)
        turn, self.sweep = look_at_ball(seen, ball_polar[:, 1], pan, sweep=self.sweep)
        # aim between the opponent posts when both are in sight, else straight ahead
        rows = np.arange(n)[:, None]
        posts = polar_to_team(percepts.vision[rows, self.posts], pan[:, None], tilt[:, None])[..., :2]
        both = percepts.seen[rows, self.posts].all(axis=1)
        goal = np.where(both[:, None], posts.mean(axis=1), self.goal - est[:, X : Y + 1])
        here = np.zeros((n, 2))
        acts = kick_to(
            self.model, here, est[:, VX : VY + 1], nan_to_zero(ball), nan_to_zero(goal), 100.0, KICK_ALIGNMENT
        )
        rush = np.zeros((n, 3))
        rush[:, :2] = 100.0 * nan_to_zero(ball) / np.maximum(my_dist, 1e-9)[:, None]
        drive = np.where(nearest[:, None], acts.drive, np.where(chase[:, None], rush, 0.0))
        acts = dataclasses.replace(
            acts,
            drive=drive,
            kick_mask=acts.kick_mask & chase,
            pantilt=np.stack([turn, np.zeros(n)], axis=1),
            pantilt_mask=np.ones(n, bool),
        )
        loc.commanded(acts)
        return acts
