"""The monitor port's text (docs/protocol.md section 9), what a server streams to its viewers:

    (Init (FieldLength 105)(FieldWidth 68)(FieldHeight 40)(GoalWidth 7.32)(GoalDepth 2)(GoalHeight 2)
          (BorderSize 10)(AgentRadius 0.22)(BallRadius 0.111))                        once, then every cycle
    (Info (time 12.4)(half 1)(score_left 0)(score_right 1)(play_mode 3)
          (P (s left)(id 7)(pos -10.5 3.2 0.22)) ... (B (pos 0 0 0.111)))

`play_mode` is the index of the mode in PLAY_MODES (the 2006 server's order); positions are global, in
metres; only the players that have joined are listed. Numbers are printed like C's %g with 6 significant
digits, as in the agents' protocol. `info_text` and `init_text` write them; `parse_info` and `parse_init`
read them back strictly (ProtocolError naming the position and the rule), for viewers written in Python.

A trainer's commands (`parse_trainer`; `Game.train` carries them out):

    (kickOff Left)                                   the kick-off of Left or Right, from BeforeKickOff
    (playMode corner_kick_left)                      any play mode by its name
    (agent (team Left)(unum 3)(pos x y z))           a player put at (x, y), global ((vel 0 0 0) may follow)
    (ball (pos x y z)(vel vx vy vz))                 the ball put there, moving so ((vel ...) may be left out)
    (dropBall)                                       play on where the ball is, both teams cleared from it
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .constants import MAX_TEAM_SIZE
from .playmodes import PLAY_MODES
from .sexp import ProtocolError, _bad, _g, _number, _numbers, _one, _parts, parse_sexp

INIT_KEYS = (
    "FieldLength",
    "FieldWidth",
    "FieldHeight",
    "GoalWidth",
    "GoalDepth",
    "GoalHeight",
    "BorderSize",
    "AgentRadius",
    "BallRadius",
)
SIDES = ("left", "right")


@dataclass(frozen=True)
class KickOff:
    side: int  # 0 left, 1 right


@dataclass(frozen=True)
class PlayMode:
    mode: str


@dataclass(frozen=True)
class PlaceAgent:
    side: int
    unum: int
    pos: np.ndarray  # (3,) global; z is the agent's radius whatever is given


@dataclass(frozen=True)
class PlaceBall:
    pos: np.ndarray  # (3,) global
    vel: np.ndarray  # (3,)


@dataclass(frozen=True)
class DropBall:
    pass


TrainerCommand = KickOff | PlayMode | PlaceAgent | PlaceBall | DropBall
TEAMS = ("Left", "Right")


def parse_trainer(text: str) -> list[TrainerCommand]:
    """The trainer's commands of one message; ProtocolError, naming the position and the rule, for a
    malformed or unknown one (the message's other commands are not carried out then either)."""
    out: list[TrainerCommand] = []
    for expr in parse_sexp(text):
        head = expr[0]
        if head == "kickOff":
            out.append(KickOff(_choice(expr, _one(expr), TEAMS)))
        elif head == "playMode":
            mode = _one(expr)
            if mode not in PLAY_MODES:
                raise _bad(expr, f"unknown play mode {str(mode)[:40]!r}; play modes are {', '.join(PLAY_MODES)}")
            out.append(PlayMode(str(mode)))
        elif head == "agent":
            parts = _parts(expr, ("team", "unum", "pos", "vel"), ("team", "unum", "pos"))
            side, unum = _choice(parts["team"], _one(parts["team"]), TEAMS), _unum(parts["unum"])
            if "vel" in parts and any(_numbers(parts["vel"], 3)):
                raise _bad(parts["vel"], "a player is put at rest: its velocity can only be (vel 0 0 0)")
            out.append(PlaceAgent(side, unum, np.array(_numbers(parts["pos"], 3))))
        elif head == "ball":
            parts = _parts(expr, ("pos", "vel"), ("pos",))
            vel = _numbers(parts["vel"], 3) if "vel" in parts else [0.0, 0.0, 0.0]
            out.append(PlaceBall(np.array(_numbers(parts["pos"], 3)), np.array(vel)))
        elif head == "dropBall":
            if len(expr) != 1:
                raise _bad(expr, "takes no arguments")
            out.append(DropBall())
        else:
            raise _bad(expr, "unknown trainer command; they are kickOff, playMode, agent, ball, dropBall")
    return out


@dataclass(frozen=True)
class MonitorInfo:
    """One cycle as a viewer sees it: game time, half, score, play mode, the joined players (side 0 left,
    1 right; unum; global position (3,)) and the ball's global position (3,)."""

    time: float
    half: int
    score: tuple[int, int]
    playmode: str
    players: tuple[tuple[int, int, np.ndarray], ...]
    ball: np.ndarray


def init_text(constants: dict[str, float]) -> str:
    """The Init message from the field's and bodies' constants (a value for every key of INIT_KEYS)."""
    missing = [k for k in INIT_KEYS if k not in constants]
    if missing:
        raise ValueError(f"the Init message needs {', '.join(missing)}")
    return "(Init " + "".join(f"({k} {_g(float(constants[k]))})" for k in INIT_KEYS) + ")"


def parse_init(text: str) -> dict[str, float]:
    """The constants of an Init message; ProtocolError for anything else."""
    exprs = parse_sexp(text)
    if len(exprs) != 1 or exprs[0][0] != "Init":
        raise ProtocolError("a monitor Init message is one (Init ...) expression")
    out = {}
    for part in exprs[0][1:]:
        if isinstance(part, str) or part[0] not in INIT_KEYS or part[0] in out:
            raise _bad(exprs[0], f"expected each of ({' ...), ('.join(INIT_KEYS)} ...) once")
        out[str(part[0])] = _number(part, _one(part))
    if len(out) != len(INIT_KEYS):
        raise _bad(exprs[0], f"lacks ({next(k for k in INIT_KEYS if k not in out)} ...)")
    return out


def info_text(info: MonitorInfo) -> str:
    """The Info message of one cycle."""
    head = (
        f"(Info (time {_g(info.time)})(half {info.half})(score_left {info.score[0]})(score_right {info.score[1]})"
        f"(play_mode {PLAY_MODES.index(info.playmode)})"
    )
    players = "".join(
        f"(P (s {SIDES[side]})(id {unum})(pos {' '.join(map(_g, pos))}))" for side, unum, pos in info.players
    )
    return head + players + f"(B (pos {' '.join(map(_g, info.ball))}))" + ")"


def parse_info(text: str) -> MonitorInfo:
    """An Info message read back; ProtocolError, naming the position and the rule, for anything else."""
    exprs = parse_sexp(text)
    if len(exprs) != 1 or exprs[0][0] != "Info":
        raise ProtocolError("a monitor Info message is one (Info ...) expression")
    info = exprs[0]
    fields: dict = {}
    players, ball = [], None
    for part in info[1:]:
        if isinstance(part, str):
            raise _bad(info, f"expected (name ...) parts, got {part[:40]!r}")
        head = part[0]
        if head in ("time", "half", "score_left", "score_right", "play_mode"):
            if head in fields:
                raise _bad(info, f"({head} ...) given twice, at position {part.pos}")
            fields[head] = _number(part, _one(part))
        elif head == "P":
            players.append(_player(part))
        elif head == "B":
            if ball is not None:
                raise _bad(info, f"(B ...) given twice, at position {part.pos}")
            ball = _position(part)
        else:
            raise _bad(info, f"unknown part ({head[:40]} ...) at position {part.pos}")
    for key in ("time", "half", "score_left", "score_right", "play_mode"):
        if key not in fields:
            raise _bad(info, f"lacks ({key} ...)")
    whole = {k: fields[k] for k in ("half", "score_left", "score_right", "play_mode")}
    bad = [k for k, v in whole.items() if v != math.floor(v) or v < 0]
    if bad or whole["play_mode"] >= len(PLAY_MODES):
        raise _bad(info, f"({(bad or ['play_mode'])[0]} ...) must be a whole number in range")
    if ball is None:
        raise _bad(info, "lacks (B ...)")
    if len({(s, u) for s, u, _ in players}) != len(players):
        raise _bad(info, "lists a player twice")
    return MonitorInfo(
        time=fields["time"],
        half=int(whole["half"]),
        score=(int(whole["score_left"]), int(whole["score_right"])),
        playmode=PLAY_MODES[int(whole["play_mode"])],
        players=tuple(players),
        ball=ball,
    )


def _position(expr) -> np.ndarray:
    if len(expr) != 2 or isinstance(expr[1], str) or expr[1][0] != "pos":
        raise _bad(expr, "takes one (pos x y z)")
    return np.array(_numbers(expr[1], 3))


def _player(expr) -> tuple[int, int, np.ndarray]:
    parts = {p[0]: p for p in expr[1:] if not isinstance(p, str)}
    if sorted(parts) != ["id", "pos", "s"] or len(expr) != 4:
        raise _bad(expr, "takes (s left|right), (id n) and (pos x y z), once each")
    return _choice(parts["s"], _one(parts["s"]), SIDES), _unum(parts["id"]), np.array(_numbers(parts["pos"], 3))


def _choice(expr, value, options: tuple[str, ...]) -> int:
    """The index of `value` (a part's one value) in `options`; ProtocolError naming them otherwise."""
    if not isinstance(value, str) or value not in options:
        raise _bad(expr, f"expected {' or '.join(options)}, got {str(value)[:40]!r}")
    return options.index(value)


def _unum(part) -> int:
    """The unum of a part holding one (1-11); ProtocolError otherwise."""
    unum = _one(part)
    if not isinstance(unum, str) or not unum.isdigit() or not 1 <= int(unum) <= MAX_TEAM_SIZE:
        raise _bad(part, f"expected a unum 1-{MAX_TEAM_SIZE}, got {str(unum)[:40]!r}")
    return int(unum)
