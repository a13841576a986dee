"""The server protocol's s-expression text (PROTOCOL.md sections 4-5), as an encoding of `Percept`
and `Action`: what `perception` produces and agents consume, written the way the 2006 server wrote
it. Numbers are printed like C's %g with 6 significant digits, angles in degrees, so a round trip
keeps 6 significant digits and text -> percept -> text is exact.
"""

from __future__ import annotations

import math

import numpy as np

from .actions import Action
from .percepts import GameInfo, Heard, Percept

_INFO_KEYS = (
    ("FieldLength", "field_length"), ("FieldWidth", "field_width"), ("FieldHeight", "field_height"),
    ("GoalWidth", "goal_width"), ("GoalDepth", "goal_depth"), ("GoalHeight", "goal_height"),
    ("BorderSize", "border_size"), ("AgentMass", "agent_mass"), ("AgentRadius", "agent_radius"),
    ("AgentMaxSpeed", "agent_max_speed"), ("BallRadius", "ball_radius"), ("BallMass", "ball_mass"),
    # not in the 2006 GameState (its values are the defaults when a message lacks them)
    ("Step", "step"), ("PerceptInterval", "percept_interval"), ("KickMargin", "kick_margin"),
    ("CatchMargin", "catch_margin"),
)


def _g(x: float) -> str:
    return f"{x:.6g}"


def _deg(x: float) -> str:
    return _g(math.degrees(x))


# ---------------------------------------------------------------------- reading s-expressions
MAX_TEXT = 1 << 16  # characters: a longer message is refused (a percept of 22 agents is about 3,000)


class Atom(str):
    """A token of a message, with the position (character index) where it starts."""

    pos: int = 0


class Expr(list):
    """A parenthesised expression: its atoms and sub-expressions, with the position of its '('."""

    pos: int = 0


def _atom(text: str, pos: int) -> Atom:
    a = Atom(text)
    a.pos = pos
    return a


def parse_sexp(text: str) -> list[Expr]:
    """The top-level expressions of a message, as nested `Expr` lists of `Atom`s. Raises ValueError,
    with the position, for unbalanced or empty parentheses, text outside an expression, characters
    that are not printable ASCII, and messages longer than MAX_TEXT."""
    if not isinstance(text, str):
        raise ValueError(f"a message must be text, got {type(text).__name__}")
    if len(text) > MAX_TEXT:
        raise ValueError(f"a message may have at most {MAX_TEXT} characters, got {len(text)}")
    out: list[Expr] = []
    stack: list[Expr] = []
    start = None  # where the current token began
    for i, c in enumerate(text + " "):
        if c in "() \t\n\r":
            if start is not None:
                if not stack:
                    raise ValueError(f"text outside an expression at position {start}: {text[start:i]!r}")
                stack[-1].append(_atom(text[start:i], start))
                start = None
            if c == "(":
                e = Expr()
                e.pos = i
                (stack[-1] if stack else out).append(e)
                stack.append(e)
            elif c == ")":
                if not stack:
                    raise ValueError(f"unbalanced ')' at position {i}")
                if not stack[-1]:
                    raise ValueError(f"empty expression () at position {stack[-1].pos}")
                if not isinstance(stack[-1][0], Atom):
                    raise ValueError(f"an expression must start with a name, at position {stack[-1].pos}")
                stack.pop()
        elif not 33 <= ord(c) <= 126:
            raise ValueError(f"character {c!r} at position {i} is not printable ASCII")
        elif start is None:
            start = i
    if stack:
        raise ValueError(f"unbalanced '(' at position {stack[-1].pos}")
    return out


def _bad(expr: Expr, what: str) -> ValueError:
    return ValueError(f"bad ({expr[0]} ...) at position {expr.pos}: {what}")


def _fields(expr: list) -> dict:
    """{head: rest} of the sub-expressions of an expression."""
    return {e[0]: e[1:] for e in expr if isinstance(e, list) and e}


# ---------------------------------------------------------------------- percepts
def _object_sexp(name: str, polar: np.ndarray, teams: tuple[str, str]) -> str:
    pol = f"(pol {_g(polar[0])} {_deg(polar[1])} {_deg(polar[2])})"
    if name == "ball":
        return f"(Ball {pol})"
    if name[0] in "FG" and len(name) == 3:
        kind = "Flag" if name[0] == "F" else "Goal"
        return f"({kind} (id {name[1]}_{name[2].lower()}) {pol})"
    side, unum = name.split("_")
    return f"(Player (team {teams[0 if side == 'left' else 1]}) (id {unum}) {pol})"


def serialize_percept(p: Percept, teams: tuple[str, str]) -> str:
    """One agent's percept as the server's text: Vision, GameState, AgentState, hear."""
    seen = "".join(" " + _object_sexp(n, p.vision[k], teams) for k, n in enumerate(p.objects) if p.seen[k])
    parts = [f"(Vision{seen})"]
    game = f"(GameState (time {_g(p.time)}) (playmode {p.playmode})"
    if p.info is not None:
        game += f" (unum {p.info.unum}) (team {p.info.side.lower})"
        game += "".join(f" ({key} {_g(getattr(p.info, attr))})" for key, attr in _INFO_KEYS)
    parts.append(game + ")")
    if p.agent_state:
        pan, tilt = np.degrees(p.pan_tilt)
        parts.append(f"(AgentState (pan_tilt {_g(pan)} {_g(tilt)}) (battery {_g(p.battery)}) (temp {_g(p.temperature)}))")
    for h in p.hear:
        where = "self" if h.direction is None else _deg(h.direction)
        parts.append(f"(hear {_g(h.time)} {where} {h.message})")
    return "".join(parts)


def parse_percept(text: str, objects: tuple[str, ...], teams: tuple[str, str]) -> Percept:
    """A percept from the server's text; `objects` fixes the rows of vision (the environment's
    `perception.objects`), `teams` the names of the left and right teams."""
    vision = np.full((len(objects), 3), np.nan)
    seen = np.zeros(len(objects), dtype=bool)
    index = {n: k for k, n in enumerate(objects)}
    time, playmode, info = math.nan, "", None
    agent_state, pan_tilt, battery, temp = False, np.full(2, np.nan), math.nan, math.nan
    hear = []
    for expr in parse_sexp(text):
        try:
            head = expr[0]
            if head == "Vision":
                for obj in expr[1:]:
                    f = _fields(obj[1:])
                    kind = obj[0]
                    if kind == "Ball":
                        name = "ball"
                    elif kind in ("Flag", "Goal"):
                        num, end = f["id"][0].split("_")
                        name = f"{kind[0]}{num}{end.upper()}"
                    elif kind == "Player":
                        side = "left" if f["team"][0] == teams[0] else "right"
                        name = f"{side}_{f['id'][0]}"
                    else:
                        continue
                    if name in index:
                        d, th, ph = (float(x) for x in f["pol"])
                        vision[index[name]] = (d, math.radians(th), math.radians(ph))
                        seen[index[name]] = True
            elif head == "GameState":
                f = _fields(expr[1:])
                time, playmode = float(f["time"][0]), str(f["playmode"][0])
                if "unum" in f:
                    values = {attr: float(f[key][0]) for key, attr in _INFO_KEYS if key in f}
                    info = GameInfo(unum=int(f["unum"][0]), side=f["team"][0], **values)
            elif head == "AgentState":
                f = _fields(expr[1:])
                agent_state = True
                pan_tilt = np.radians([float(x) for x in f["pan_tilt"]])
                battery, temp = float(f["battery"][0]), float(f["temp"][0])
            elif head == "hear":
                t, where, message = expr[1], expr[2], expr[3]
                hear.append(Heard(float(t), None if where == "self" else math.radians(float(where)), str(message)))
        except (KeyError, IndexError, TypeError, ValueError) as e:
            raise ValueError(f"malformed ({expr[0]} ...) at position {expr.pos}: {e!r}") from None
    return Percept(time=time, playmode=playmode, objects=tuple(objects), vision=vision, seen=seen,
                   agent_state=agent_state, pan_tilt=pan_tilt, battery=battery, temperature=temp,
                   hear=tuple(hear), info=info)


# ---------------------------------------------------------------------- effector commands
def serialize_action(a: Action) -> str:
    """An agent's commands of one cycle as the text it would send: one well-formed command per field
    (an Action holds finite numbers and legal messages only, so nothing else can be written)."""
    parts = []
    if a.beam is not None:
        parts.append("(beam {} {} {})".format(*map(_g, a.beam)))
    if a.drive is not None:
        parts.append("(drive {} {} {})".format(*map(_g, a.drive)))
    if a.kick is not None:
        parts.append(f"(kick {_deg(a.kick[0])} {_g(a.kick[1])})")
    if a.pantilt is not None:
        parts.append(f"(pantilt {_deg(a.pantilt[0])} {_deg(a.pantilt[1])})")
    if a.say is not None:
        parts.append(f"(say {a.say})")
    if a.catch:
        parts.append("(catch)")
    return "".join(parts)


def parse_action(text: str) -> Action:
    """An Action from an agent's message. Unknown heads (create, init, ...) are ignored, as the
    server ignored them in a cycle's commands; a malformed command raises ValueError with its
    position and what is wrong."""
    arity = {"drive": 3, "beam": 3, "kick": 2, "pantilt": 2, "say": 1, "catch": 0}
    fields: dict = {}
    for expr in parse_sexp(text):
        head, args = expr[0], expr[1:]
        if head not in arity:
            continue
        if len(args) != arity[head] or not all(isinstance(a, Atom) for a in args):
            raise _bad(expr, f"takes {arity[head]} plain values, got {len(args)}")
        if head == "say":
            fields["say"] = str(args[0])
            continue
        if head == "catch":
            fields["catch"] = True
            continue
        try:
            values = [float(a) for a in args]
        except ValueError:
            raise _bad(expr, f"the values must be numbers, got {' '.join(args)}") from None
        if head in ("kick", "pantilt"):
            values = [math.radians(values[0]), values[1] if head == "kick" else math.radians(values[1])]
        fields[head] = tuple(values)
    try:
        return Action(**fields)
    except ValueError as e:
        raise ValueError(f"bad command in {text[:80]!r}: {e}") from None
