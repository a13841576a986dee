"""The paper's layered agent, for all the agents of a team at once:

    percepts -> localization (AMCL with KFSF) -> world model -> decisions -> skills -> Actions

World model: `soccer.agent.belief.Belief` (per agent: its pose from the localizer, the ball from a
Kalman filter fed by its own sightings and what team-mates say, the players it sees).

Decisions (`PaperTeam.act`, per agent):
- before each kick-off, everyone beams to its formation place;
- the keeper (unum 1) stands between the ball and the middle of its goal, catches a ball in reach in
  its penalty area, and goes for a ball whose interception point lies in that area;
- the player who can reach the ball first (by the intercept skill, against the team-mates it sees)
  intercepts it; within DECIDE of the ball the nearest decides (an agent defers to a team-mate it sees
  nearer the ball). With the ball: shoot at the point of the goal mouth with the best chance of scoring
  (`soccer.agent.shooting`: the motion models against the opponents it sees) when that chance reaches
  `SHOT_CHANCE`; else pass to the receiver of eq. (56) when its worst-case P(SUCCESS) by the classifier
  (`decision`) reaches `pass_threshold` (with `receiver="random"` a random usable team-mate instead;
  the random team, with no classifier, passes to a random team-mate whenever it gets here; a random
  receiver is drawn once and kept while the passer lines up to it), kicked only along a line that
  passes within PASS_MISS of him (pressed or not); else dribble towards the goal, running with the ball
  when no opponent it sees is within FREE of it (the keeper clears upfield instead); one stuck beside it
  (for STUCK cycles within HOVER of it, neither it nor the ball moving) pushes into it and kicks within
  ALIGN_PRESSED;
- the others keep their place in the team's SHAPE around the ball: forwards ahead of it but ONSIDE of
  the second-last opponent they see (the wide ones in to FINAL_WIDTH near the goal), midfielders a
  little behind it, defenders behind them in their own half, marking the nearest opponent they see goal
  side while the ball is in their half.
Skills (`soccer.agent.skills`): goto, intercept, kick_to (meeting the ball where it rolls to), dribble
kicks, look_at_ball.

Kicks of a decision are reported in `intents` (agent -> "pass", "shot", "dribble" or "clear") for the
cycle they are commanded, so that a match can count passes and shots; a pass's decision in `passes`
(agent -> `PassChoice`: the attributes it weighed for every team-mate x opponent pair it saw, and the
team-mate it chose), so that a match can harvest pass episodes (`soccer.tools.harvest`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from decision.naive_bayes import NaiveBayes
from localization.geometry import nan_to_zero, norm, unit

from ..compiled import arg, kernels
from ..protocol.actions import Actions
from ..protocol.constants import Noise
from ..protocol.percepts import Percepts
from ..protocol.playmodes import mode_kind
from ..seeding import player_streams
from .belief import Belief
from .formation import formation_places
from .localizer import Localizer, filter_params, variant
from .passing import FEATURES, LANE_FEATURES, choose_receiver, pass_features, pass_lanes
from .shooting import AIMS, aim_points, shot_chances
from .skills import (
    dribble_cycles,
    dribble_kick_power,
    goto_drive,
    intercept,
    kick_power_for,
    kick_to_commands,
    look_at_ball,
    motion_terms,
)

SHOT_CHANCE = 0.15  # the estimated P(goal) of the best aim that makes a shot
SHOT_ALIGN = math.radians(3.0)  # how far off the line to its aim the ball may be for a shot
KEEPER_OUT = 1.0  # m before its goal line where a keeper the shooter does not see is assumed to stand
DIRECTION_SIGMA = Noise().kick_direction_rad  # a kick's direction noise (Table 1), which the agents know
PASS_THRESHOLD = 0.8  # the best receiver's worst-case P(SUCCESS) that makes a pass
RECEIVERS = ("best", "random")  # whom a pass the classifier finds worth playing goes to
PASS_MIN = 3.0  # m: team-mates closer than this are not passed to
PASS_ARRIVAL = 4.0  # m/s the pass should still have at the receiver (E3's)
PASS_MISS = 1.5  # m: a pass is kicked only along a line that passes this close to the receiver
DECIDE = 2.0  # m: within this of the ball the one who has it decides what to do with it
FIRST_MARGIN = 0.0  # s: an agent goes for the ball unless a team-mate it sees gets there this much sooner (or more)
INTERCEPT_STEP = 0.1  # s between the points of the ball's path the intercept skill tries
# where the field players stand in play, by unum 2-11: x from the ball (team frame), y across the field.
# Defenders stay in their half (up to the halfway line); midfielders support just behind the ball;
# forwards run ahead of it, wide, where a pass finds them in space, but onside
SHAPE = np.array(
    [
        [-18.0, -15.0],
        [-20.0, -5.0],
        [-20.0, 5.0],
        [-18.0, 15.0],
        [-4.0, -12.0],
        [-6.0, 0.0],
        [-4.0, 12.0],
        [8.0, -20.0],
        [8.0, 0.0],
        [8.0, 20.0],
    ]
)
ONSIDE = 1.0  # m: forwards stay this far behind the second-last opponent they see (the offside line)
FINAL_WIDTH = 10.0  # m: with the ball beyond 0.4 of the half, the wide forwards come in to this far from the middle
MARK_GAP = 1.0  # m goal side of the marked opponent
FREE = 3.0  # m: with no opponent this close to the ball, the one who has it runs with it ...
RUN = 3.0  # m ... kicking it this far ahead each time
ALIGN = math.radians(45.0)  # how far off the line to its target the ball may be for a kick
PRESSED = 1.5  # m: an opponent this close to the ball presses: kick at once, aligned or not (a pass: PASS_MISS) ...
ALIGN_PRESSED = math.radians(100.0)  # ... within this
STUCK = 10  # cycles: a player within HOVER of the ball that has not kicked it, while neither it nor the ball moved ...
STUCK_MOVE = 0.1  # m ... this far (as it believes them), pushes straight into the ball and kicks within ALIGN_PRESSED
HOVER = 0.6  # m


@dataclasses.dataclass(frozen=True)
class PassChoice:
    """What a pass was decided on: the usable team-mates (`mates`) and the opponents (`opponents`) the
    passer saw, as vision object names (`left_3`), the attributes (T, O, 5) of eq. (56) for every pair
    from its percept (T x 1 with NaN d_AO and alpha when it saw no opponent), the chosen team-mate's
    index in `mates`, and the lane attributes (T, 2) of every usable team-mate (`passing.pass_lanes`)."""

    mates: tuple[str, ...]
    opponents: tuple[str, ...]
    features: np.ndarray
    chosen: int
    lanes: np.ndarray


class PaperTeam:
    """The layered agent for a team. `classifier`: a fitted `decision` model with classes MISS and
    SUCCESS that scores the pass attributes (None: pass to a random team-mate); `strategy`: the
    localization's SampleLandmarkModel ("kfsf", "average", "closest", "random", or None for MCL);
    `receiver`: whom a pass goes to once the classifier finds one worth playing, "best" (eq. 56) or
    "random" (a random usable team-mate: the classifier decides when to pass, chance whom to).

    It acts for whichever agents it is given, of one team or both: `join` makes one stack of two
    teams, each side passing with its own classifier and threshold, stepped together."""

    def __init__(
        self,
        rng: np.random.Generator,
        classifier: NaiveBayes | None = None,
        strategy: str | None = "kfsf",
        pass_threshold: float = PASS_THRESHOLD,
        receiver: str = "best",
    ) -> None:
        if classifier is not None and "SUCCESS" not in list(classifier.classes_):
            raise ValueError(f"the pass classifier must have a SUCCESS class, has {list(classifier.classes_)}")
        if not 0.0 <= pass_threshold <= 1.0:
            raise ValueError(f"pass_threshold must be in [0, 1], got {pass_threshold}")
        if receiver not in RECEIVERS:
            raise ValueError(f"receiver must be one of {', '.join(RECEIVERS)}, got {receiver!r}")
        self.rng, self.classifier, self.strategy = rng, classifier, strategy
        self.pass_threshold, self.receiver = pass_threshold, receiver
        # (classifier, threshold, receiver) of the left and right agents
        self.passing = ((classifier, pass_threshold, receiver),) * 2
        self.rngs = (rng, rng)  # the random streams of the left and right agents' teams
        self.wm: Belief | None = None
        self.intents: dict[int, str] = {}
        self.passes: dict[int, PassChoice] = {}
        self._choice: PassChoice | None = None
        self._aim: int | None = None  # the team-mate agent i lined up a random pass to in the cycle before
        self.cycle = 0

    def join(self, right) -> PaperTeam | None:
        """One stack playing the agents of both teams: this team's on the left, `right`'s on the right,
        each side passing as its team does, all 22 localized and decided together (each side on its
        team's random stream, each agent on its own child of it). None if `right` is no PaperTeam or
        localizes with another strategy."""
        if not isinstance(right, PaperTeam) or right.strategy != self.strategy:
            return None
        both = PaperTeam(self.rng, self.classifier, self.strategy, self.pass_threshold, self.receiver)
        both.passing = (self.passing[0], right.passing[0])
        both.rngs = (self.rng, right.rng)
        return both

    @property
    def localizer(self) -> Localizer | None:
        return None if self.wm is None else self.wm.localizer

    @property
    def ball_belief(self) -> np.ndarray | None:
        """Where each agent believes the ball is (A, 2), team frame; NaN for those that have not seen it."""
        return None if self.wm is None else self.wm.ball.position

    def act(self, percepts: Percepts) -> Actions:
        if percepts.info is not None:
            self.wm = Belief(percepts, Localizer(percepts, self.rngs, variant(filter_params(percepts), self.strategy)))
            self.choosers = player_streams(self.rngs, percepts.info, "decisions")  # each agent's random choices
            self.kicked = np.zeros(len(percepts), bool)  # who kicked in the cycle before
            self.still = np.zeros(len(percepts), int)  # cycles each has hovered at the ball, it and the ball still
            self.anchor = np.full((len(percepts), 4), np.nan)  # its position and the ball's when that began
            self.aiming: dict[int, int] = {}  # agent -> the team-mate it lines up a random pass to
            self.places = formation_places(percepts)
            self.keepers = np.array([name.endswith("_1") for name in self.wm.names])  # of the players seen
            unum, side = self.wm.unum, self.wm.side
            for s in np.unique(side):  # beside the ball, ready for a kick-off of ours: each team's striker
                team = [int(n.split("_")[1]) for n in percepts.objects if n.startswith(("left_", "right_")[s])]
                striker = (side == s) & (unum == (10 if 10 in team else max(team))) & (unum > 1)
                self.places[striker] = (-1.0, 0.0)
            self.wm.update(percepts)
        elif self.wm is None:
            raise ValueError("the first percepts must carry GameInfo (the percept right after init)")
        else:
            self.wm.update(percepts)
        self.cycle += 1
        self.intents, self.passes = {}, {}
        acts = self._decide(percepts)
        self.wm.localizer.commanded(acts)
        return acts

    # ------------------------------------------------------------------ decisions
    def _decide(self, p: Percepts) -> Actions:
        wm, m = self.wm, self.wm.model
        n = len(p)
        if p.playmode == "BeforeKickOff":
            beam = np.zeros((n, 3))
            beam[:, :2] = self.places
            return dataclasses.replace(Actions.none(n), beam=beam, beam_mask=np.ones(n, bool))
        pos, vel = wm.pos, wm.vel
        known = wm.ball.known
        ball = np.where(known[:, None], pos + wm.ball_rel, 0.0)  # team frame
        bvel = nan_to_zero(wm.ball.velocity)
        keeper = wm.unum == 1
        # who goes for the ball: the one who reaches it first among the team-mates it sees (from rest);
        # within DECIDE of it, unless a team-mate it sees is nearer it
        point, when = intercept(m, pos, vel, ball, bvel, step=INTERCEPT_STEP)
        sooner, drive, to_point = self._support(ball, point, when)
        dist = norm(wm.ball_rel)
        near = dist < DECIDE
        first = known & (~sooner | (near & ~self._mate_nearer(dist)))
        first &= ~keeper | wm.field.in_own_penalty_area(point)
        _, side = mode_kind(p.playmode)
        if side is not None:
            first &= wm.side == int(side)  # their set piece: keep away (the referee clears the circle)
        # the first to the ball runs to where it can meet it; near it, decides what to do with it
        drive = np.where(first[:, None], to_point, drive)
        kick = np.zeros((n, 2))
        kick_mask = np.zeros(n, bool)
        close = first & near
        stuck = self._stuck(close & (dist < HOVER))
        aiming, self.aiming = self.aiming, {}
        for i in np.flatnonzero(close):
            self._aim = aiming.get(int(i))
            (d, k, mask), intent = self._with_ball(i, keeper[i], stuck[i])
            drive[i], kick[i], kick_mask[i] = d[0], k[0], mask[0]
            if intent == "pass" and not mask[0] and self._aim is not None:  # a random pass, lined up
                self.aiming[int(i)] = self._aim
            if mask[0]:
                self.intents[int(i)] = intent
                if intent == "pass":
                    self.passes[int(i)] = self._choice
        # the keeper catches a ball it is not kicking, and not its own kick of the cycle before: a catch
        # puts the ball at rest before it (after this cycle's kick), and the next cycle clears it
        catch = (
            keeper
            & known
            & (dist <= wm.catch_reach)
            & wm.field.in_own_penalty_area(ball)
            & (p.playmode == "PlayOn")
            & ~kick_mask
            & ~self.kicked
        )
        self.kicked = kick_mask
        believed = np.where(known, np.arctan2(wm.ball_rel[:, 1], wm.ball_rel[:, 0]), np.nan)
        turn, wm.sweep = look_at_ball(wm.ball_seen, p.vision[:, wm.k_ball, 1], wm.pan, believed, wm.sweep)
        return Actions(
            drive=drive,
            drive_mask=np.ones(n, bool),
            kick=kick,
            kick_mask=kick_mask,
            beam=np.zeros((n, 3)),
            beam_mask=np.zeros(n, bool),
            pantilt=np.stack([turn, np.zeros(n)], axis=1),
            pantilt_mask=np.ones(n, bool),
            catch=catch,
            say=wm.say(self.cycle),
        )

    def _support(self, ball: np.ndarray, point: np.ndarray, when: np.ndarray):
        """Before anyone decides on the ball: whether each agent sees a team-mate who reaches the ball's
        interception point (`point` at `when`) FIRST_MARGIN sooner from rest (A,); its drive to its place
        (A, 3): the shape around the ball (`ball`, team frame), defenders marking in their own half,
        the keeper guarding the goal; and its drive to `point` (A, 3). By `soccer.kernels.support`
        where it runs (the same numbers)."""
        wm, m = self.wm, self.wm.model
        n, pos, vel, known = len(ball), wm.pos, wm.vel, wm.ball.known
        compiled = kernels()
        if compiled is not None:
            sooner, drive, to_point = np.empty(n, bool), np.empty((n, 3)), np.empty((n, 3))
            beliefs = (wm.mates_rel, wm.mates_seen, wm.opps_rel, wm.opps_seen)
            args = [arg(pos), arg(vel), arg(ball), arg(known, bool), arg(wm.unum, np.int64), arg(self.places)]
            args += [arg(b, bool if b.dtype == bool else float) for b in beliefs] + [arg(point), arg(when)]
            field = np.array([*wm.half, wm.field.goal_width, FIRST_MARGIN, MARK_GAP, ONSIDE, FINAL_WIDTH])
            compiled.support(*args, SHAPE, field, motion_terms(m), drive, to_point, sooner)
            return sooner, drive, to_point
        mates = pos[:, None] + np.where(wm.mates_seen[..., None], wm.mates_rel, 1e6)
        sooner = m.can_reach(mates, np.zeros_like(mates), point[:, None], (when - FIRST_MARGIN)[:, None])
        keeper, hl = wm.unum == 1, wm.half[0]
        own_goal = np.array([-hl, 0.0])
        defender, forward = (wm.unum >= 2) & (wm.unum <= 5), wm.unum >= 9
        shape = SHAPE[np.clip(wm.unum - 2, 0, 9)]
        bx = ball[:, 0]
        # the offside line: the second-last opponent it sees, or the ball if that is further or unseen
        opp = pos[:, None] + wm.opps_rel
        xs = np.sort(np.where(wm.opps_seen, nan_to_zero(opp[..., 0]), -np.inf), axis=1)
        second = xs[:, -2] if xs.shape[1] >= 2 else np.full(n, -np.inf)
        line = np.maximum(np.where(np.isfinite(second), second, bx), bx)
        x = bx + shape[:, 0]
        x = np.where(forward, np.minimum(x, line - ONSIDE), x)
        y = np.where(forward & (bx > 0.4 * hl), np.sign(shape[:, 1]) * FINAL_WIDTH, shape[:, 1])
        target = np.column_stack([x, y])
        # defenders in their half (up to the halfway line), before the goal; forwards onside
        low = np.where(defender, -hl + 2.0, np.where(forward, -0.4 * hl, -0.6 * hl))
        onside = np.maximum(line - ONSIDE, 0.0)
        high = np.where(defender, 0.0, np.where(forward, onside, 0.6 * hl))
        target[:, 0] = np.clip(target[:, 0], low, np.maximum(high, low))
        target = np.where(known[:, None], target, self.places)
        defender &= known & (ball[:, 0] < 0)
        near = np.where(wm.opps_seen, norm(nan_to_zero(opp) - self.places[:, None]), np.inf)
        k = near.argmin(axis=1)
        marked = opp[np.arange(n), k]
        mark = defender & np.isfinite(near.min(axis=1)) & (near.min(axis=1) < 15.0)
        goal_side = marked + MARK_GAP * unit(own_goal - marked)
        target = np.where(mark[:, None], goal_side, target)
        guard = own_goal + 1.0 * unit(nan_to_zero(ball) - own_goal)
        guard[:, 1] = np.clip(guard[:, 1], -wm.field.goal_width / 2, wm.field.goal_width / 2)
        target = np.where(keeper[:, None], guard, target)
        target = np.clip(target, -wm.half + 0.5, wm.half - 0.5)
        return sooner.any(axis=1), goto_drive(m, pos, vel, target), goto_drive(m, pos, vel, point)

    def _mate_nearer(self, dist: np.ndarray) -> np.ndarray:
        """Whether each agent, `dist` (A,) from the ball, sees a team-mate nearer it (A,): it leaves the
        ball to him."""
        wm = self.wm
        gap = np.where(wm.mates_seen, norm(nan_to_zero(wm.mates_rel) - wm.ball_rel[:, None]), np.inf)
        return (gap < dist[:, None]).any(axis=1)

    def _stuck(self, hover: np.ndarray) -> np.ndarray:
        """Whether each agent (A,) is stuck at the ball: `hover`ing within HOVER of it, deciding on it,
        for STUCK cycles in which neither it nor the ball moved STUCK_MOVE (as it believes them). Two
        players of both teams, each on the spot behind the ball that the other needs, push against each
        other out of reach for good otherwise (in PlayOn the referee never drops the ball)."""
        here = np.concatenate([self.wm.pos, self.wm.ball_rel], axis=1)
        same = hover & (np.abs(here - self.anchor).max(axis=1) < STUCK_MOVE)
        self.still = np.where(same, self.still + 1, hover.astype(int))
        self.anchor = np.where(same[:, None], self.anchor, here)
        return self.still >= STUCK

    def _with_ball(self, i: int, keeper: bool, stuck: bool = False) -> tuple[tuple, str]:
        """The kick agent i (near the ball) goes for: a shot, a pass, a dribble or a clearance; as
        kick_to's commands (it runs behind the ball first) and the intent. `stuck` (`_stuck`): whichever
        it goes for, it kicks within ALIGN_PRESSED, and till in reach drives straight into the ball."""
        wm, m = self.wm, self.wm.model
        hl, _ = wm.half
        b = wm.ball_rel[i]  # relative to the agent
        here, v = np.zeros((1, 2)), wm.vel[i][None]
        goal = np.array([hl, 0.0]) - wm.pos[i]
        opps = wm.opps_rel[i][wm.opps_seen[i]]
        pressed = len(opps) and norm(opps - b).min() < PRESSED
        align = ALIGN_PRESSED if pressed else ALIGN

        ball_vel = nan_to_zero(wm.ball.velocity[i])

        def kick(target, power, tolerance=align):
            if stuck:  # held off the spot it needs (by an opponent on it): into the ball, kicking as it can
                tolerance = ALIGN_PRESSED
            drive, kicks, mask = kick_to_commands(m, here, v, b[None], target[None], power, tolerance, ball_vel[None])
            if stuck and not mask[0]:
                drive = np.append(100.0 * unit(b), 0.0)[None]
            return drive, kicks, mask

        if not keeper:
            aim, chance, now, chance_now = self._shot(i)
            if chance_now >= SHOT_CHANCE:  # the kick it can make now is good enough: take it
                return kick(now, 100.0, ALIGN_PRESSED), "shot"
            if chance >= SHOT_CHANCE:  # line up for the best aim
                return kick(aim, 100.0, SHOT_ALIGN), "shot"
        free = not len(opps) or norm(opps - b).min() > FREE
        if free and not keeper:  # space ahead: carry the ball into it
            power = dribble_kick_power(m, wm.vel[i], ball_vel, goal - b, dribble_cycles(m, RUN))
            return kick(goal, power), "dribble"
        mates = wm.mates_seen[i] & (norm(nan_to_zero(wm.mates_rel[i]) - b) >= PASS_MIN)
        receiver = self._receiver(i, mates)
        if receiver is not None:
            t = wm.mates_rel[i, receiver]
            d = float(np.linalg.norm(t - b))
            return kick(t, kick_power_for(m, d, PASS_ARRIVAL), math.atan2(PASS_MISS, d)), "pass"
        if keeper or (pressed and wm.pos[i, 0] < 0):  # clear it upfield, away from the middle
            return kick(goal + np.array([0.0, 15.0 * (np.sign(b[1]) or 1.0)]), 100.0), "clear"
        power = dribble_kick_power(m, wm.vel[i], ball_vel, goal - b, dribble_cycles(m, 1.0))
        return kick(goal, power), "dribble"

    def _shot(self, i: int) -> tuple[np.ndarray | None, float, np.ndarray | None, float]:
        """Agent i's shot at the opponent goal (relative to it): the best aim across the goal mouth and
        its chance of scoring, and where a kick along its line to the ball now would cross the goal
        line and that chance (`shooting.shot_chances`, against the opponents it sees). None and 0 for
        what a full-power kick cannot reach."""
        wm, m = self.wm, self.wm.model
        b = wm.ball_rel[i]
        goal = np.array([wm.half[0], 0.0]) - wm.pos[i]
        if np.linalg.norm(goal - b) >= m.kick_distance(100.0):
            return None, 0.0, None, 0.0
        post = wm.field.goal_width / 2
        aims = aim_points(goal, post, m.ball_radius)
        u = b / max(float(np.linalg.norm(b)), 1e-9)
        now = b + u * (goal[0] - b[0]) / u[0] if u[0] > 1e-6 else None
        if now is not None:
            aims = np.vstack([aims, now])
        seen = wm.opps_seen[i]
        opponents, reach = wm.opps_rel[i][seen], np.where(self.keepers[seen], wm.catch_reach, m.kick_reach)
        if not self.keepers[seen].any():  # a keeper it does not see guards the goal: on its line, in the middle
            opponents = np.vstack([opponents, goal - np.array([KEEPER_OUT, 0.0])])
            reach = np.append(reach, wm.catch_reach)
        chances = shot_chances(m, b, aims, goal, post, opponents, reach, DIRECTION_SIGMA)
        best = int(np.argmax(chances[:AIMS]))
        return aims[best], float(chances[best]), now, (0.0 if now is None else float(chances[-1]))

    def _receiver(self, i: int, mates: np.ndarray) -> int | None:
        """The team-mate (column of `wm.players`) agent i passes to, or None: eq. (56) with the classifier,
        if its worst case clears the threshold (then a random usable one instead for `receiver="random"`);
        a random usable one for the random team."""
        if not mates.any():
            return None
        wm = self.wm
        classifier, threshold, pick = self.passing[wm.side[i]]
        # the usable team-mates against the opponents it sees (the others do not count)
        cand, opps = np.flatnonzero(mates), np.flatnonzero(wm.opps_seen[i])
        # (T, O, 5); with no opponent in sight, one column with NaN for the opponent's attributes
        opp_rel = wm.opps_rel[i, opps] if len(opps) else np.full((1, 2), np.nan)
        f = pass_features(wm.ball_rel[i][None], wm.mates_rel[i, cand][None], opp_rel[None])[0]
        lanes = pass_lanes(wm.ball_rel[i][None], wm.mates_rel[i, cand][None], opp_rel[None])[0]  # (T, 2)
        names = self.wm.names

        def chosen(k: int) -> int:  # team-mate k of `cand`, noted as the choice
            self._choice = PassChoice(tuple(names[cand]), tuple(names[opps]), f, k, lanes)
            return int(cand[k])

        def drawn() -> int:  # the team-mate it lines up to, while usable; else a draw of choice(cand)
            kept = np.flatnonzero(cand == self._aim)
            k = int(kept[0]) if len(kept) else int(self.choosers[i].choice(len(cand)))
            self._aim = int(cand[k])
            return chosen(k)

        if classifier is None:
            return drawn()
        if not len(opps):
            return drawn() if pick == "random" else chosen(0)  # no opponent in sight: every pass is safe
        x = f
        if classifier.n_features == len(FEATURES) + len(LANE_FEATURES):  # one that weighs the lanes too
            x = np.concatenate([f, np.broadcast_to(lanes[:, None], (*f.shape[:2], len(LANE_FEATURES)))], axis=-1)
        ok = np.isfinite(x).all(axis=-1)
        prob = np.full(ok.shape, np.inf)  # (a degenerate attribute: that opponent does not count)
        k = list(classifier.classes_).index("SUCCESS")
        if ok.any():
            prob[ok] = classifier.predict_proba(x[ok])[:, k]
        best = int(choose_receiver(prob[None])[0])
        worst = prob[best].min()
        if (1.0 if np.isinf(worst) else worst) < threshold:
            return None
        return drawn() if pick == "random" else chosen(best)
