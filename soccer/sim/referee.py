"""Play modes and rules of the 2006 server (docs/protocol.md sections 6-7).

The referee runs once per percept cycle on what the world tracked during it: the ball's position
after every physics step (so a ball that enters the goal and leaves it within a cycle is still a
goal), every step at which a player touched the ball (contacts, kicks and catches, all recorded
by the world) and the teleports the world recorded, which it logs as events.

Modes: BeforeKickOff (ball at the centre, teams in their own halves, beam allowed, clock stopped)
-> KickOff_X (opponents of X outside the centre circle; first touch -> PlayOn) -> PlayOn. A goal
gives Goal_X (X scored) for 3 s, then the conceding team's kick-off. The whole ball over a touch
line gives KickIn to the team that did not touch it last, at the crossing point; over a goal line a
corner (last touched by the defenders) or a goal kick. Set pieces hold the ball on its spot; after a
1 s pause opponents within 9.15 m are moved 15.15-17.15 m away; the first touch gives PlayOn (goal
kick: the ball leaving the penalty area); 30 s without a touch gives a drop ball. Offside (on a
team-mate's touch, FIFA-like) gives offside_X, a free kick for X. Halves of 300 s; GameOver.
With `refereed=False` (experiments) the game is PlayOn throughout and nothing is held or moved.

Offside positions are judged with the players where they are at the end of the cycle of the pass
(at most 0.2 s, about 0.3 m of running, after the touch): the world tracks the ball, not the
players, step by step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from localization.geometry import norm

from ..protocol.constants import DT, STEPS_PER_SECOND
from ..protocol.playmodes import PLAY_MODES, SET_PIECES, mode_kind, mode_name
from ..protocol.side import Side
from ..seeding import stream
from .config import GameConfig
from .placement import PLAYER_GAP
from .world import World


@dataclass(frozen=True)
class Event:
    """Something the referee saw or decided: game time (s), the physics step, what and details."""

    time: float
    step: int
    kind: str  # "playmode", "goal", "out", "touch", "offside", "drop_ball", "teleport", "half"
    detail: str

    def as_dict(self) -> dict:
        return {"time": self.time, "step": self.step, "kind": self.kind, "detail": self.detail}


class Referee:
    """Keeps the play mode, game time, score and last touch of one game, and applies the rules."""

    def __init__(self, config: GameConfig, world: World) -> None:
        self.config = config
        self.world = world
        self.rules = config.referee
        self.reseed(config.seed)
        self._clear()

    def reseed(self, seed: int) -> None:
        """The referee's random stream (coin toss, clearance distances) of `seed`."""
        self.rng = stream(seed, "referee")

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Start the game again, in BeforeKickOff (PlayOn without rules); the world must be at its start."""
        self._clear()
        first = self.rules.first_kickoff
        self.first_kicker = int(self.rng.integers(2)) if first == "coin" else ("left", "right").index(first)
        self._event("playmode", self.playmode)
        if self.config.refereed:
            self._hold_before_kickoff()

    def _clear(self) -> None:
        """The state of a game not begun: also what a game stopped before its first reset finished reports."""
        world = self.world
        self.playmode = "BeforeKickOff" if self.config.refereed else "PlayOn"
        self.half = 1
        self.game_steps = 0  # game time in physics steps: it runs only while the game is on
        self.mode_steps = 0
        self.score = [0, 0]
        self.events: list[Event] = []
        self.last_touch: int | None = None  # player index
        self.spot: np.ndarray | None = None  # where a held ball lies
        self.touched_since_mode = False
        self._offside_marks: np.ndarray = np.zeros(world.n_players, dtype=bool)
        self._offside_passer: int | None = None
        self._held = True

    @property
    def game_time(self) -> float:
        return self.game_steps / STEPS_PER_SECOND

    @property
    def clock_runs(self) -> bool:
        return self.playmode not in ("BeforeKickOff", "GameOver")

    @property
    def beam_allowed(self) -> bool:
        return self.playmode == "BeforeKickOff" or not self.config.refereed

    @property
    def ball_held(self) -> bool:
        """Kicks and catches are ignored: before kick-off, after a goal, in a set piece's pause."""
        if not self.config.refereed:
            return False
        kind, _ = mode_kind(self.playmode)
        pause = self.mode_steps * DT < self.rules.set_piece_pause_s - 1e-9
        return kind in ("BeforeKickOff", "Goal", "GameOver") or (kind in SET_PIECES and pause)

    @property
    def catch_allowed(self) -> bool:
        return self.playmode == "PlayOn" or not self.config.refereed

    @property
    def game_over(self) -> bool:
        return self.playmode == "GameOver"

    @property
    def duration(self) -> float:
        t = self.config.timing
        return t.half_time_s * t.halves

    # ------------------------------------------------------------------ inputs
    def set_mode(self, mode: str) -> None:
        if mode not in PLAY_MODES:
            raise ValueError(f"unknown play mode {mode!r}; play modes are {', '.join(PLAY_MODES)}")
        if mode != self.playmode:
            self.playmode = mode
            self.mode_steps = 0
            self.touched_since_mode = False
            self._event("playmode", mode)

    def kick_off(self, side: int | None = None) -> None:
        """End BeforeKickOff now: the kick-off of the half's kicking team, or of `side` (0 left, 1 right; in
        the first half that team then kicks off first, so the other kicks off the second)."""
        if self.playmode == "BeforeKickOff":
            if side is not None and self.half == 1:
                self.first_kicker = int(side)
            self._start_kickoff(self._half_kicker() if side is None else int(side))

    def drop_ball(self) -> None:
        """A trainer's drop ball: play on where the ball is, both teams cleared from around it."""
        spot = self._inside(self.world.ball_pos[:2].copy())
        self._event("drop_ball", "trainer")
        self._clear_around(spot, 0)
        self._clear_around(spot, 1)
        self.set_mode("PlayOn")

    def begin_cycle(self) -> None:
        """Called as a cycle starts: whether its touches count (not while the ball is held)."""
        self._held = self.ball_held

    def advance(self, nsteps: int) -> None:
        """Count `nsteps` physics steps of the current mode."""
        self.mode_steps += nsteps
        if self.clock_runs:
            self.game_steps += nsteps

    # ------------------------------------------------------------------ the cycle
    def after_cycle(self) -> None:
        """Apply the rules to the cycle just simulated."""
        # the teleports made before the rules act (a trainer's, beams) come first in the log, which is
        # in the order of (time, step); the world keeps them until the game takes them after this call
        logged = self._log_teleports(0)
        if not self.config.refereed:
            return
        world = self.world
        path = np.array(world.ball_path)  # (n+1, 3): positions before and after every step
        first_step = world.step_index - (len(path) - 1)
        touches = sorted(set(world.touches))
        kind, side = mode_kind(self.playmode)
        if kind == "BeforeKickOff":
            self._hold_before_kickoff()
            if self.mode_steps * DT >= self.config.timing.kickoff_wait_s - 1e-9:
                self.kick_off()
        elif kind == "Goal":
            if self.mode_steps * DT >= self.rules.goal_pause_s - 1e-9:
                self._start_kickoff(1 - side)
        elif kind == "KickOff":
            if touches:
                self._touched(touches, path, first_step)
                self.set_mode("PlayOn")
                self._play_on(path, [], first_step)
            else:
                self._hold_kickoff(side)
        elif kind in SET_PIECES:
            self._set_piece(kind, side, path, touches, first_step)
        elif kind == "PlayOn":
            self._play_on(path, touches, first_step)
        self._check_time()
        self._log_teleports(logged)  # the rules' own, a new half's included

    # ------------------------------------------------------------------ PlayOn
    def _play_on(self, path, touches, first_step) -> None:
        """Goals and outs along the ball's path; touches (and offside) in order."""
        f = self.config.field
        r = self.config.bodies.ball_radius
        hl, hw, gw, gh = f.half_length, f.half_width, f.goal_width / 2, f.goal_height
        x, y, z = path[:, 0], path[:, 1], path[:, 2]
        far_x, far_y = np.abs(path[:, :2]).max(axis=0)
        k = None
        if far_x >= hl + r or far_y > hw + r:  # else the ball stayed on the field
            goal = (np.abs(x) >= hl + r) & (np.abs(y) < gw) & (z < gh)
            out_touch = np.abs(y) > hw + r
            out_goal = (np.abs(x) > hl + r) & ~goal
            event = goal | out_touch | out_goal
            k = int(np.argmax(event)) if event.any() else None
        cut = first_step + (k if k is not None else len(path))
        before = [t for t in touches if t[0] <= cut]
        if self._offside(before, path, first_step):
            return
        if k is None:
            return
        if goal[k]:
            scorer = 0 if x[k] > 0 else 1
            self.score[scorer] += 1
            by = (
                ""
                if self.last_touch is None
                else f", last touched by {self.world.names[self.last_touch]}"
                + (" (own goal)" if int(self.world.side[self.last_touch]) != scorer else "")
            )
            self._event("goal", f"{Side(scorer).title} {self.score[0]}:{self.score[1]}{by}")
            self.set_mode(mode_name("Goal", scorer))
            return
        last_side = None if self.last_touch is None else int(self.world.side[self.last_touch])
        if out_touch[k]:
            # where the ball's centre crossed the touch line, between steps k-1 and k
            sy = math.copysign(1.0, y[k])
            a = _crossing(path[k - 1], path[k], 1, sy * hw)
            spot = np.array([np.clip(a[0], -hl, hl), sy * hw])
            taker = 0 if last_side is None else 1 - last_side
            self._event("out", f"touch line at x={spot[0]:.2f}")
            self._start_set_piece("KickIn", taker, spot)
            return
        sx = math.copysign(1.0, x[k])
        defender = 0 if sx < 0 else 1
        a = _crossing(path[k - 1], path[k], 0, sx * hl)
        self._event("out", f"goal line at y={a[1]:.2f}")
        if last_side == defender:
            corner = np.array([sx * hl, math.copysign(hw, a[1])])
            self._start_set_piece("corner_kick", 1 - defender, corner)
        else:
            self._start_set_piece("goal_kick", defender, np.array([sx * (hl - self.rules.goal_kick_distance), 0.0]))

    def _offside(self, touches, path, first_step) -> bool:
        """Walk the touches in order: the last toucher, and the offside rule. True if offside was
        called (and the free kick set up)."""
        for step, player in touches:
            if player == self.last_touch:
                self._mark_offside(player, path[step - first_step])
                continue
            team = int(self.world.side[player])
            passer = self._offside_passer
            if (
                self.rules.offside
                and passer is not None
                and int(self.world.side[passer]) == team
                and self._offside_marks[player]
            ):
                pos = self.world.player_pos[player, :2]
                self._event("offside", f"{self.world.names[player]} after a touch by {self.world.names[passer]}")
                self.last_touch = player
                self._start_set_piece("offside", 1 - team, self._inside(pos))
                return True
            self.last_touch = player
            self._event("touch", self.world.names[player])
            self._mark_offside(player, path[step - first_step])
        return False

    def _mark_offside(self, player: int, ball: np.ndarray) -> None:
        """Team-mates of `player` in an offside position when it touches the ball: in the opponent
        half, nearer the opponent goal line than the ball and the second-last opponent."""
        w = self.world
        team = int(w.side[player])
        x = w.player_pos[:, 0] * w.team_sign[player]  # the toucher's team frame: attacking +x
        opp = np.sort(x[w.side != team])[::-1]
        second_last = opp[1] if len(opp) >= 2 else self.config.field.half_length  # fewer than two: no offside
        ball_x = ball[0] * w.team_sign[player]
        marks = (w.side == team) & (x > 0) & (x > ball_x) & (x > second_last)
        marks[player] = False
        self._offside_marks = marks
        self._offside_passer = player

    def _touched(self, touches, path, first_step, offside: bool = True) -> None:
        """Record touches outside PlayOn's own check; `offside=False` for restarts that cannot
        put a receiver offside (kick-in, corner and goal kick, as in FIFA's law 11)."""
        for step, player in touches:
            if player != self.last_touch:
                self._event("touch", self.world.names[player])
            self.last_touch = player
            self._mark_offside(player, path[step - first_step])
            if not offside:
                self._offside_marks[:] = False

    # ------------------------------------------------------------------ set pieces
    def set_piece(self, mode: str, spot) -> None:
        """Trainer: start the set piece `mode` (e.g. "corner_kick_left") with the ball on `spot`
        (global x, y, moved into the field), as if the ball had gone out there."""
        kind, side = mode_kind(mode)
        if kind not in SET_PIECES or side is None:
            pieces = ", ".join(m for m in PLAY_MODES if mode_kind(m)[0] in SET_PIECES)
            raise ValueError(f"{mode!r} is not a set piece; they are {pieces}")
        self._start_set_piece(kind, side, spot)

    def _start_set_piece(self, kind: str, taker: int, spot) -> None:
        self.set_mode(mode_name(kind, taker))
        self.spot = self._inside(np.asarray(spot, float))
        self._place_ball()

    def _set_piece(self, kind, taker, path, touches, first_step) -> None:
        rules = self.rules
        restart_offside = kind not in ("KickIn", "corner_kick", "goal_kick")
        if kind == "goal_kick" and self.touched_since_mode:
            # the goal kick is taken: PlayOn once the ball has left the penalty area
            self._touched(touches, path, first_step, offside=False)
            if self.config.field.in_own_penalty_area(self.world.ball_pos[:2] * Side(taker).sign):
                self._clear_penalty_area(taker)
            else:
                self.set_mode("PlayOn")
                self._play_on(path, [], first_step)
            return
        if touches and not self._held:
            self.touched_since_mode = True
            self._touched(touches, path, first_step, offside=restart_offside)
            if kind == "goal_kick":
                self._clear_penalty_area(taker)
            else:
                self.set_mode("PlayOn")
                self._play_on(path, [], first_step)
            return
        self._place_ball()
        if self.mode_steps * DT >= rules.set_piece_pause_s - 1e-9:
            self._clear_around(self.spot, 1 - taker)
            if kind == "goal_kick":
                self._clear_penalty_area(taker)
        if self.mode_steps * DT >= rules.drop_ball_s - 1e-9:
            self._event("drop_ball", mode_name(kind, taker))
            self._clear_around(self.spot, 0)
            self._clear_around(self.spot, 1)
            self.set_mode("PlayOn")

    def _clear_penalty_area(self, defender: int) -> None:
        """Opponents of the team taking a goal kick leave its penalty area."""
        w, f = self.world, self.config.field
        sign = Side(defender).sign
        pos = w.player_pos[:, :2]
        inside = f.in_own_penalty_area(pos * sign)
        for i in np.flatnonzero((w.side != defender) & inside):
            target = np.array([sign * (-f.half_length + f.penalty_depth + 1.0), pos[i, 1]])
            w.place(i, target, "goal kick")

    # ------------------------------------------------------------------ kick-off and halves
    def _half_kicker(self) -> int:
        return self.first_kicker if self.half % 2 == 1 else 1 - self.first_kicker

    def _start_kickoff(self, side: int) -> None:
        self.spot = np.zeros(2)
        self.set_mode(mode_name("KickOff", side))
        self._place_ball()
        self._hold_kickoff(side)

    def _hold_before_kickoff(self) -> None:
        self.spot = np.zeros(2)
        self._place_ball()
        self._keep_halves()

    def _hold_kickoff(self, side: int) -> None:
        self._place_ball()
        self._keep_halves()
        self._clear_around(np.zeros(2), 1 - side, own_half=True)

    def _check_time(self) -> None:
        half_end = self.config.timing.half_time_s * self.half
        if self.clock_runs and self.game_time >= half_end - 1e-9:
            self.game_steps = round(half_end / DT)
            if self.half >= self.config.timing.halves:
                self.set_mode("GameOver")
            else:
                self.half += 1
                self._event("half", f"half {self.half}")
                self.set_mode("BeforeKickOff")
                self._hold_before_kickoff()

    # ------------------------------------------------------------------ moving things
    def _inside(self, p: np.ndarray) -> np.ndarray:
        return self.config.field.inside(p)

    def _place_ball(self) -> None:
        """The held ball on its spot, at rest; a player standing on the spot steps aside (before and at
        a kick-off, into its own half)."""
        w, b = self.world, self.config.bodies
        kick_off = mode_kind(self.playmode)[0] in ("BeforeKickOff", "KickOff")
        pos = np.array([self.spot[0], self.spot[1], b.ball_radius])
        if np.abs(w.ball_pos - pos).max() <= 1e-3 and np.abs(w.ball_vel).max() <= 1e-2:  # still there
            return
        d = np.linalg.norm(w.player_pos[:, :2] - self.spot, axis=1)
        for i in np.flatnonzero(d < b.agent_radius + b.ball_radius + 0.05):
            away = w.player_pos[i, :2] - self.spot
            n = np.linalg.norm(away)
            away = away / n if n > 1e-9 else np.array([-w.team_sign[i], 0.0])
            w.place(
                i, self.spot + away * PLAYER_GAP, "ball placed", keep_from=[(self.spot, PLAYER_GAP)], own_half=kick_off
            )
        w.set_ball(pos)

    def _keep_halves(self) -> None:
        """Players in the opponent half go back to their own (team-frame x <= 0)."""
        w = self.world
        pos = w.player_pos
        team_x = pos[:, 0] * w.team_sign
        for i in np.flatnonzero(team_x > 0):
            w.place(
                i,
                np.array([-w.team_sign[i] * (self.config.bodies.agent_radius + 0.05), pos[i, 1]]),
                "own half",
                own_half=True,
            )

    def _clear_around(self, centre, side: int, own_half: bool = False) -> None:
        """Players of `side` within the clear radius of `centre` move 15.15-17.15 m away from it."""
        w, rules = self.world, self.rules
        pos = w.player_pos[:, :2]
        d = norm(pos - centre)
        for i in np.flatnonzero((w.side == side) & (d < rules.clear_radius)):
            away = pos[i] - centre
            n = np.linalg.norm(away)
            away = away / n if n > 1e-9 else np.array([-w.team_sign[i], 0.0])
            if own_half and away[0] * w.team_sign[i] > 0:
                away[0] = -away[0]
            target = centre + away * self.rng.uniform(*rules.clear_to)
            w.place(i, target, "cleared", keep_from=[(centre, rules.clear_radius)], own_half=own_half)

    # ------------------------------------------------------------------ log
    def _event(self, kind: str, detail: str) -> None:
        self.events.append(Event(self.game_time, self.world.step_index, kind, detail))

    def _log_teleports(self, start: int) -> int:
        """Log the world's teleports from the `start`-th on; how many it holds."""
        w = self.world
        for t in w.teleports[start:]:
            self.events.append(
                Event(
                    self.game_time,
                    t.step,
                    "teleport",
                    f"{w.names[t.player]} to ({t.position[0]:.2f}, {t.position[1]:.2f}): {t.reason}",
                )
            )
        return len(w.teleports)


def _crossing(a: np.ndarray, b: np.ndarray, axis: int, value: float) -> np.ndarray:
    """The point of the segment a -> b where coordinate `axis` equals `value` (b if it never does)."""
    da = b[axis] - a[axis]
    if abs(da) < 1e-12:
        return b[:2].copy()
    s = float(np.clip((value - a[axis]) / da, 0.0, 1.0))
    return (a + s * (b - a))[:2]
