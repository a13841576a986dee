"""The server protocol's s-expression text (docs/protocol.md sections 4-5), as an encoding of `Percept`
and `Action`: what `perception` produces and agents consume, written the way the 2006 server wrote
it. Numbers are printed like C's %g with 6 significant digits, angles in degrees. The percepts a game
delivers, and the commands it carries out, hold numbers of that precision already (`soccer.protocol.
precision`), so percept -> text -> percept and command -> text -> command are exact: an agent reading
and writing the text plays what an agent in the process plays.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re

import numpy as np

from .actions import Action
from .constants import MAX_TEAM_SIZE, TEMPERATURE
from .field import LANDMARK_NAMES
from .percepts import OPPONENTS, OWN, GameInfo, Heard, Percept, Percepts
from .precision import _g, wire_round

_INFO_KEYS = (
    ("FieldLength", "field_length"),
    ("FieldWidth", "field_width"),
    ("FieldHeight", "field_height"),
    ("GoalWidth", "goal_width"),
    ("GoalDepth", "goal_depth"),
    ("GoalHeight", "goal_height"),
    ("BorderSize", "border_size"),
    ("AgentMass", "agent_mass"),
    ("AgentRadius", "agent_radius"),
    ("AgentMaxSpeed", "agent_max_speed"),
    ("BallRadius", "ball_radius"),
    ("BallMass", "ball_mass"),
    # not in the 2006 GameState (its values are the defaults when a message lacks them)
    ("Step", "step"),
    ("PerceptInterval", "percept_interval"),
    ("KickMargin", "kick_margin"),
    ("CatchMargin", "catch_margin"),
)


def wire_info(info: GameInfo) -> GameInfo:
    """GameInfo with its numbers as the first GameState's text carries them (`wire_round`)."""
    values = {attr: float(wire_round(getattr(info, attr))) for _, attr in _INFO_KEYS}
    return dataclasses.replace(info, **values)


def _deg(x: float) -> str:
    return _g(math.degrees(x))


# ---------------------------------------------------------------------- reading s-expressions
MAX_TEXT = 1 << 16  # characters: a longer message is refused (a percept of 22 agents is about 3,000)
MAX_DEPTH = 8  # nesting of parentheses: the protocol's deepest is 3, (Vision (Player (pol ...)))
_TOKEN = re.compile(r"[()]|[^()\s]+")  # within printable ASCII and " \t\n\r", the only whitespace allowed
_BAD = re.compile(r"[^\x21-\x7e \t\n\r]")
_OPEN = re.compile(r"\(")
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")  # what %g writes; no nan, inf, 1_0


class ProtocolError(ValueError):
    """The one exception for text that is not a well-formed message of the protocol: unbalanced or
    too deep parentheses, unknown or repeated parts, values that are not what the part holds, and
    contents the in-process types (`Percept`, `Action`) refuse. Says the position and what is wrong."""


Atom = str  # a token of a message (the positions in messages are those of its expressions)


class Expr(list):
    """A parenthesised expression: its atoms and sub-expressions, with the position of its '('."""

    __slots__ = ("pos",)  # set by whoever makes one (no __init__ of its own: parsing makes thousands)


def parse_sexp(text: str) -> list[Expr]:
    """The top-level expressions of a message, as nested `Expr` lists of `Atom`s. Raises
    ProtocolError, with the position, for unbalanced or empty parentheses, nesting deeper than
    MAX_DEPTH, text outside an expression, characters that are not printable ASCII, and messages
    longer than MAX_TEXT. Reads with an explicit stack: no input can exhaust Python's."""
    if not isinstance(text, str):
        raise ProtocolError(f"a message must be text, got {type(text).__name__}")
    if len(text) > MAX_TEXT:
        raise ProtocolError(f"a message may have at most {MAX_TEXT} characters, got {len(text)}")
    bad = _BAD.search(text)
    end = bad.start() if bad is not None else len(text)
    tokens = _TOKEN.findall(text, 0, end)
    if bad is not None and tokens and text[end - 1] not in "() \t\n\r":
        tokens.pop()  # a token running into the bad character: that character is the error
    opens = [m.start() for m in _OPEN.finditer(text, 0, end)]  # the positions of the expressions
    out: list[Expr] = []
    stack: list[Expr] = []
    o = 0
    for k, token in enumerate(tokens):
        if token == "(":
            if len(stack) == MAX_DEPTH:
                raise ProtocolError(f"parentheses nested deeper than {MAX_DEPTH} at position {opens[o]}")
            e = Expr()
            e.pos = opens[o]
            o += 1
            (stack[-1] if stack else out).append(e)
            stack.append(e)
        elif token == ")":
            if not stack:
                raise ProtocolError(f"unbalanced ')' at position {_start(text, end, k)}")
            if not stack[-1]:
                raise ProtocolError(f"empty expression () at position {stack[-1].pos}")
            if not isinstance(stack[-1][0], Atom):
                raise ProtocolError(f"an expression must start with a name, at position {stack[-1].pos}")
            stack.pop()
        elif not stack:
            raise ProtocolError(f"text outside an expression at position {_start(text, end, k)}: {token[:40]!r}")
        else:
            stack[-1].append(token)
    if bad is not None:
        raise ProtocolError(f"character {bad.group()!r} at position {end} is not printable ASCII")
    if stack:
        raise ProtocolError(f"unbalanced '(' at position {stack[-1].pos}")
    return out


def _start(text: str, end: int, k: int) -> int:
    """Where the k-th token of text[:end] starts (for an error's message)."""
    for j, m in enumerate(_TOKEN.finditer(text, 0, end)):
        if j == k:
            return m.start()
    raise AssertionError(k)


def _bad(expr: Expr, what: str) -> ProtocolError:
    return ProtocolError(f"bad ({expr[0]} ...) at position {expr.pos}: {what}")


def _number(expr: Expr, atom) -> float:
    """A finite number written as %g writes one (no nan, inf, hex or underscores): within an atom's
    printable ASCII, what Python's float reads, finite and without '_', is exactly what _NUMBER matches."""
    if isinstance(atom, Atom) and "_" not in atom:
        try:
            value = float(atom)
        except ValueError:
            value = math.nan
        if math.isfinite(value):
            return value
    shown = atom[:40] if isinstance(atom, Atom) else "(...)"
    raise _bad(expr, f"expected a finite number, got {shown!r}")


def _numbers(expr: Expr, n: int) -> list[float]:
    """The n numbers that are all of `expr`'s arguments."""
    if len(expr) != n + 1:
        raise _bad(expr, f"takes {n} value{'s' * (n != 1)}, got {len(expr) - 1}")
    return [_number(expr, a) for a in expr[1:]]


def _parts(expr: Expr, allowed: tuple[str, ...], required: tuple[str, ...]) -> dict[str, Expr]:
    """{head: part} of the sub-expressions that are all of `expr`'s arguments: each part's head one of
    `allowed`, none twice, every one of `required` present, a part's own arguments plain values."""
    parts: dict[str, Expr] = {}
    for part in expr[1:]:
        if not isinstance(part, Expr):
            raise _bad(expr, f"expected (name ...) parts, got {part[:40]!r}")
        if part[0] not in allowed:
            raise _bad(expr, f"unknown part ({part[0][:40]} ...) at position {part.pos}; allowed: {', '.join(allowed)}")
        if part[0] in parts:
            raise _bad(expr, f"({part[0]} ...) given twice, at position {part.pos}")
        if not all(isinstance(x, Atom) for x in part[1:]):
            raise _bad(part, "takes plain values, not expressions")
        parts[part[0]] = part
    missing = [k for k in required if k not in parts]
    if missing:
        raise _bad(expr, f"lacks ({missing[0]} ...)")
    return parts


def _one(part: Expr) -> Atom:
    if len(part) != 2:
        raise _bad(part, f"takes 1 value, got {len(part) - 1}")
    return part[1]


# ---------------------------------------------------------------------- percepts
@functools.lru_cache(maxsize=32)
def _vision_heads(objects: tuple[str, ...], teams: tuple[str, str]) -> tuple[str, ...]:
    """The text of each vision row up to its numbers: ` (Ball (pol `, ` (Flag (id 1_l) (pol `, ..."""
    out = []
    for name in objects:
        kind, team, ident = _row_key(name, teams)
        parts = (f"(team {team}) " if team else "") + (f"(id {ident}) " if ident else "")
        out.append(f" ({kind} {parts}(pol ")
    return tuple(out)


def _row_key(name: str, teams: tuple[str, str]) -> tuple[str, str, str]:
    """How a Vision row names the object `name` of the vision rows ("ball", "F1L", "left_7"): its kind, its
    team's name and its id ("" where the row has none)."""
    if name == "ball":
        return "Ball", "", ""
    if name[0] in "FG" and len(name) == 3:
        return ("Flag" if name[0] == "F" else "Goal"), "", f"{name[1]}_{name[2].lower()}"
    side, unum = name.split("_")
    return "Player", teams[0 if side == "left" else 1], unum


def serialize_percept(p: Percept, teams: tuple[str, str]) -> str:
    """One agent's percept as the server's text (`serialize_percepts`)."""
    return serialize_percepts(Percepts.of([p]), teams, p.temperature)[0]


def serialize_percepts(p: Percepts, teams: tuple[str, str], temperature: float = TEMPERATURE) -> list[str]:
    """Every agent's percept as the server's text: Vision, GameState, AgentState, hear. The first percept's
    GameState also names the teams and their players' unums (`TeamLeft`, `UnumsLeft`, ...: what a client
    needs to read the rest), a teleported agent's says `(teleported 1)`, and an opponent's heard message
    ends in `opponent` (none of which is in the 2006 text). AgentState reports `temperature` (a batch holds
    none: the server's is constant)."""
    heads = _vision_heads(tuple(p.objects), tuple(teams))
    numbers = p.vision.copy()
    numbers[..., 1:] = np.degrees(numbers[..., 1:])
    game = f"(GameState (time {_g(p.time)}) (playmode {p.playmode})"
    roster = ""
    for k, side in enumerate(("left", "right")):
        unums = "".join(f" {n.split('_')[1]}" for n in p.objects if n.startswith(side + "_"))
        roster += f" (Team{side.title()} {teams[k]}) (Unums{side.title()}{unums})"
    pan_tilt = np.degrees(p.pan_tilt).tolist()
    out = []
    for i in range(len(p)):
        rows = np.flatnonzero(p.seen[i])
        values = numbers[i, rows].tolist()
        vision = "".join(f"{heads[k]}{_g(d)} {_g(th)} {_g(ph)}))" for k, (d, th, ph) in zip(rows.tolist(), values))
        text = f"(Vision{vision}){game}"
        if p.info is not None:
            info = p.info[i]
            text += f" (unum {info.unum}) (team {info.side.lower})"
            text += "".join(f" ({key} {_g(getattr(info, attr))})" for key, attr in _INFO_KEYS) + roster
        if p.teleported[i]:
            text += " (teleported 1)"
        text += ")"
        if p.agent_state:
            pan, tilt = pan_tilt[i]
            text += (
                f"(AgentState (pan_tilt {_g(pan)} {_g(tilt)}) (battery {_g(p.battery[i])}) (temp {_g(temperature)}))"
            )
        for _, slot in sorted((p.hear_time[i, s], s) for s in (OWN, OPPONENTS) if p.hear_message[i, s]):
            where = "self" if p.hear_self[i, slot] else _deg(p.hear_direction[i, slot])
            mark = "" if slot == OWN else " opponent"
            text += f"(hear {_g(p.hear_time[i, slot])} {where} {p.hear_message[i, slot]}{mark})"
        out.append(text)
    return out


_UNUM = re.compile(r"[1-9][0-9]?")
_LANDMARK_ID = re.compile(r"([12])_([lr])")
_VISION_PARTS = {"Ball": ("pol",), "Flag": ("id", "pol"), "Goal": ("id", "pol"), "Player": ("team", "id", "pol")}
_STATE_KEYS = ("pan_tilt", "battery", "temp")
_INFO_REQUIRED = tuple(
    key for key, attr in _INFO_KEYS if attr not in ("step", "percept_interval", "kick_margin", "catch_margin")
)
_ROSTER_KEYS = ("TeamLeft", "UnumsLeft", "TeamRight", "UnumsRight")
_GAME_KEYS = ("time", "playmode", "unum", "team", *(key for key, _ in _INFO_KEYS), *_ROSTER_KEYS, "teleported")


def _roster(game: Expr, f: dict[str, Expr]) -> tuple[tuple[str, ...], tuple[str, str]]:
    """The vision rows and the team names that the first GameState's roster parts describe."""
    teams, names = [], []
    for side in ("Left", "Right"):
        team = str(_one(f[f"Team{side}"]))
        unums = f[f"Unums{side}"][1:]
        if not all(isinstance(u, Atom) and _UNUM.fullmatch(u) and int(u) <= MAX_TEAM_SIZE for u in unums):
            raise _bad(f[f"Unums{side}"], f"lists player numbers 1-{MAX_TEAM_SIZE}")
        if len(set(unums)) != len(unums):
            raise _bad(f[f"Unums{side}"], "lists a player twice")
        teams.append(team)
        names += [f"{side.lower()}_{u}" for u in unums]
    if teams[0] == teams[1]:
        raise _bad(game, f"the two teams have one name, {teams[0][:40]!r}")
    return (*LANDMARK_NAMES, "ball", *names), (teams[0], teams[1])


def _vision_object(obj: Expr, teams: tuple[str, str]) -> tuple[str, Expr]:
    """The row name ("ball", "F1L", "left_7") of a Vision object, and its (pol ...)."""
    if obj[0] not in _VISION_PARTS:
        raise _bad(obj, f"not a kind of seen object (one of {', '.join(_VISION_PARTS)})")
    f = _parts(obj, _VISION_PARTS[obj[0]], _VISION_PARTS[obj[0]])
    if obj[0] == "Ball":
        return "ball", f["pol"]
    ident = _one(f["id"])
    if obj[0] == "Player":
        team = _one(f["team"])
        if team not in teams:
            raise _bad(obj, f"team {team[:40]!r} is neither of this game's ({teams[0]}, {teams[1]})")
        if not _UNUM.fullmatch(ident) or not 1 <= int(ident) <= MAX_TEAM_SIZE:
            raise _bad(obj, f"a player's id is a number 1-{MAX_TEAM_SIZE}, got {ident[:40]!r}")
        return f"{'left' if team == teams[0] else 'right'}_{int(ident)}", f["pol"]
    m = _LANDMARK_ID.fullmatch(ident)
    if not m:
        raise _bad(obj, f"a {obj[0].lower()}'s id is 1_l, 2_l, 1_r or 2_r, got {ident[:40]!r}")
    return f"{obj[0][0]}{m.group(1)}{m.group(2).upper()}", f["pol"]


def parse_percept(text: str, objects: tuple[str, ...] | None = None, teams: tuple[str, str] | None = None) -> Percept:
    """A percept from the server's text; `objects` fixes the rows of vision (the environment's
    `perception.objects`), `teams` the names of the left and right teams; for the first percept, whose
    GameState names them, they may be left out (given, they must agree). The text must hold one Vision,
    one GameState, at most one AgentState and at most two hear messages, each well-formed, naming only
    `objects`, and saying what a `Percept` accepts; ProtocolError otherwise. `percept_roster` gives the
    objects and teams of a first percept."""
    fast = _fast_vision(text, objects, teams)
    if fast is not None:
        try:
            return _percept(parse_sexp(text[fast[0] :]), objects, teams, fast[1:])
        except ProtocolError:
            pass  # the strict reading of the whole text below says what is wrong, and where
    return _percept(parse_sexp(text), objects, teams)


# a Vision block exactly as `serialize_percepts` writes it; its rows, and the atoms of each row
_ATOM = r"[\x21-\x27\x2a-\x7e]+"  # printable ASCII but parentheses
_KIND = rf"(?:Ball|(?:Flag|Goal) \(id {_ATOM}\)|Player \(team {_ATOM}\) \(id {_ATOM}\))"
_ROW = rf" \({_KIND} \(pol {_ATOM} {_ATOM} {_ATOM}\)\)"
_FAST_VISION = re.compile(rf"\(Vision(?:{_ROW})*\)")
_FAST_ROW = re.compile(
    rf" \((Ball|Flag|Goal|Player)(?: \(team ({_ATOM})\))?(?: \(id ({_ATOM})\))? \(pol ({_ATOM}) ({_ATOM}) ({_ATOM})\)\)"
)


def _fast_vision(text, objects, teams) -> tuple[int, np.ndarray, np.ndarray] | None:
    """The Vision of a percept after the first whose Vision is written as `serialize_percepts` writes it,
    read without building its expressions: (where the rest of the text starts, vision, seen); None for any
    other text, or for a Vision the strict reading refuses (which then says why). Reads what the strict
    reading reads: the same names, the same numbers."""
    if objects is None or teams is None or not isinstance(text, str) or len(text) > MAX_TEXT:
        return None
    m = _FAST_VISION.match(text)
    if m is None:
        return None
    index = _row_index(tuple(objects), tuple(teams))
    vision = np.full((len(objects), 3), np.nan)
    seen = np.zeros(len(objects), dtype=bool)
    for kind, team, ident, d, th, ph in _FAST_ROW.findall(text, 0, m.end()):
        k = index.get((kind, team, ident))
        if k is None or seen[k] or "_" in d + th + ph:
            return None
        try:
            row = (float(d), math.radians(float(th)), math.radians(float(ph)))
        except ValueError:
            return None
        if not all(map(math.isfinite, row)):
            return None
        vision[k] = row
        seen[k] = True
    return m.end(), vision, seen


@functools.lru_cache(maxsize=32)
def _row_index(objects: tuple[str, ...], teams: tuple[str, str]) -> dict[tuple[str, str, str], int]:
    """{(kind, team, id) as a Vision row writes them (`_row_key`): row of `objects`}; ids as written, so a
    Player's with a leading zero is not among them (the strict reader refuses it)."""
    return {_row_key(name, teams): k for k, name in enumerate(objects)}


def _percept(expressions: list[Expr], objects, teams, vision_seen=None) -> Percept:
    """The percept of `expressions` (parse_percept's); `vision_seen`, the Vision read already by
    `_fast_vision` (and not among the expressions)."""
    roster = _first_roster(expressions)
    if roster is not None:
        if (objects is not None and tuple(objects) != roster[0]) or (teams is not None and tuple(teams) != roster[1]):
            raise ProtocolError("the first percept names other players or teams than this game's")
        objects, teams = roster
    if objects is None or teams is None:
        raise ProtocolError("a percept after the first is read with the objects and teams of the first")
    index = {n: k for k, n in enumerate(objects)}
    vision = np.full((len(objects), 3), np.nan)
    seen = np.zeros(len(objects), dtype=bool)
    time, playmode, info, teleported = math.nan, "", None, False
    agent_state, pan_tilt, battery, temp = False, np.full(2, np.nan), math.nan, math.nan
    hear = []
    done: set[str] = set()
    if vision_seen is not None:
        vision, seen = vision_seen
        done.add("Vision")
    for expr in expressions:
        head = expr[0]
        if head in done and head != "hear":
            raise _bad(expr, "given twice")
        done.add(head)
        if head == "Vision":
            for obj in expr[1:]:
                if not isinstance(obj, Expr):
                    raise _bad(expr, f"expected seen objects, got {obj[:40]!r}")
                name, pol = _vision_object(obj, teams)
                if name not in index:
                    raise _bad(obj, f"{name} is not one of the objects of this game")
                k = index[name]
                if seen[k]:
                    raise _bad(obj, f"{name} seen twice")
                d, th, ph = _numbers(pol, 3)
                vision[k] = (d, math.radians(th), math.radians(ph))
                seen[k] = True
        elif head == "GameState":
            f = _parts(expr, _GAME_KEYS, ("time", "playmode"))
            (time,) = _numbers(f["time"], 1)
            playmode = str(_one(f["playmode"]))
            if "teleported" in f:
                if _one(f["teleported"]) != "1":
                    raise _bad(f["teleported"], "is written (teleported 1) or left out")
                teleported = True
            if any(k in f for k in _ROSTER_KEYS) and "unum" not in f:
                raise _bad(expr, "names the teams in the first percept only, with unum and team")
            if ("unum" in f) != ("team" in f):
                raise _bad(expr, "unum and team come together")
            if "unum" in f:
                missing = [key for key in _INFO_REQUIRED if key not in f]
                if missing:
                    raise _bad(expr, f"lacks ({missing[0]} ...), which comes with unum and team")
                unum = _one(f["unum"])
                if not _UNUM.fullmatch(unum):
                    raise _bad(f["unum"], f"expected a player number, got {unum[:40]!r}")
                values = {attr: _numbers(f[key], 1)[0] for key, attr in _INFO_KEYS if key in f}
                try:
                    info = GameInfo(unum=int(unum), side=str(_one(f["team"])), **values)
                except ValueError as e:
                    raise _bad(expr, str(e)) from None
        elif head == "AgentState":
            f = _parts(expr, _STATE_KEYS, _STATE_KEYS)
            agent_state = True
            pan_tilt = np.radians(_numbers(f["pan_tilt"], 2))
            (battery,), (temp,) = _numbers(f["battery"], 1), _numbers(f["temp"], 1)
        elif head == "hear":
            if len(expr) not in (4, 5) or not all(isinstance(x, Atom) for x in expr[1:]):
                raise _bad(expr, "takes a time, a direction or self, one message, and opponent for theirs")
            if len(expr) == 5 and expr[4] != "opponent":
                raise _bad(expr, f"ends in opponent (an opponent's message) or after the message, got {expr[4][:40]!r}")
            said, where = _number(expr, expr[1]), None if expr[2] == "self" else math.radians(_number(expr, expr[2]))
            try:
                hear.append(Heard(said, where, str(expr[3]), own=len(expr) == 4))
            except ValueError as e:
                raise _bad(expr, str(e)) from None
        else:
            raise _bad(expr, "not a part of a percept (Vision, GameState, AgentState or hear)")
    for head in ("Vision", "GameState"):
        if head not in done:
            raise ProtocolError(f"a percept must have a {head}")
    try:
        return Percept(
            time=time,
            playmode=playmode,
            objects=tuple(objects),
            vision=vision,
            seen=seen,
            agent_state=agent_state,
            pan_tilt=pan_tilt,
            battery=battery,
            temperature=temp,
            hear=tuple(hear),
            info=info,
            teleported=teleported,
        )
    except ValueError as e:
        raise ProtocolError(f"not a valid percept: {e}") from None


def percept_roster(text: str) -> tuple[tuple[str, ...], tuple[str, str]]:
    """The vision rows and the left and right team names that a first percept's GameState names;
    ProtocolError for any other text."""
    roster = _first_roster(parse_sexp(text))
    if roster is None:
        raise ProtocolError("not a first percept: its GameState does not name the teams (TeamLeft ...)")
    return roster


def _first_roster(expressions: list[Expr]) -> tuple[tuple[str, ...], tuple[str, str]] | None:
    game = [e for e in expressions if e[0] == "GameState"]
    if not game or not any(isinstance(x, Expr) and x and x[0] == "TeamLeft" for x in game[0][1:]):
        return None
    return _roster(game[0], _parts(game[0], _GAME_KEYS, _ROSTER_KEYS))


# ---------------------------------------------------------------------- effector commands
def serialize_action(a: Action) -> str:
    """An agent's commands of one cycle as the text it would send: one well-formed command per field
    (an Action holds finite numbers and legal messages only, so nothing else can be written), each
    number as the game rounds it (`precision.wire_round`; angles in degrees): the server reads back
    exactly the command a game in the process would carry out."""

    def g(*values) -> str:
        return " ".join(_g(v) for v in wire_round(np.array(values, dtype=float)))

    parts = []
    if a.beam is not None:
        parts.append(f"(beam {g(*a.beam)})")
    if a.drive is not None:
        parts.append(f"(drive {g(*a.drive)})")
    if a.kick is not None:
        parts.append(f"(kick {g(math.degrees(a.kick[0]))} {g(a.kick[1])})")
    if a.pantilt is not None:
        parts.append(f"(pantilt {g(*np.degrees(a.pantilt))})")
    if a.say is not None:
        parts.append(f"(say {a.say})")
    if a.catch:
        parts.append("(catch)")
    return "".join(parts)


EFFECTORS = {"drive": 3, "beam": 3, "kick": 2, "pantilt": 2, "say": 1, "catch": 0}  # head: its arguments


def parse_command(expr: Expr) -> tuple[str, object]:
    """(the `Action` field, its value) of one effector command; ProtocolError, with its position and what
    is wrong, for another head, a malformed command, or a value an `Action` refuses."""
    head, args = expr[0], expr[1:]
    if head not in EFFECTORS:
        raise _bad(expr, f"not an effector command (one of {', '.join(EFFECTORS)})")
    if len(args) != EFFECTORS[head] or not all(isinstance(a, Atom) for a in args):
        raise _bad(expr, f"takes {EFFECTORS[head]} plain values, got {len(args)}")
    if head == "say":
        value = str(args[0])
    elif head == "catch":
        value = True
    else:
        value = [_number(expr, a) for a in args]
        if head in ("kick", "pantilt"):
            value = [math.radians(value[0]), value[1] if head == "kick" else math.radians(value[1])]
        value = tuple(value)
    try:
        Action(**{head: value})
    except ValueError as e:
        raise _bad(expr, str(e)) from None
    return head, value


def parse_action(text: str) -> Action:
    """An Action from an agent's message. Unknown heads (create, init, syn, ...) are ignored, as the
    server ignored them in a cycle's commands; a malformed command, or one an `Action` refuses,
    raises ProtocolError with its position and what is wrong."""
    fields = dict(parse_command(expr) for expr in parse_sexp(text) if expr[0] in EFFECTORS)
    return Action(**fields)
