"""The start-up of every connection to a server (docs/protocol.md section 2), without the sockets: a
connection sends `(create)`, then `(init (unum N)(teamname T))` (`unum` 0 or left out: the next free
number), and plays the player that init gives it. The team and unum rules are the `Roster`'s: the first
team name plays left, the second right, a third is refused, at most 11 a team, no unum twice.

`Handshake.receive` reads one message of a connection and answers with what it did: `Joined` (the
connection's player) or a `Refusal` naming the rule for each start-up command, and a `Refusal` for
anything else a connection sends before it has joined. Nothing refused changes the roster or the
connection, so a connection that is refused can try again. After joining, the connection's other
commands are the player's actions, which `receive` leaves to the caller (`Joined.slot` names the player).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..protocol.sexp import Expr, ProtocolError, _bad, _one, _parts, parse_sexp
from .roster import Roster, Slot


@dataclass(frozen=True)
class Joined:
    """A connection's init was accepted: it plays `slot`."""

    slot: Slot


@dataclass(frozen=True)
class Refusal:
    """A command, or a whole message, that was refused, and why."""

    reason: str


class Handshake:
    """The start-up state of every connection (by any hashable id) against one `roster`."""

    def __init__(self, roster: Roster | None = None) -> None:
        self.roster = roster if roster is not None else Roster()
        self.created: set = set()  # connections that sent (create)
        self.players: dict = {}  # connection -> its Slot, once joined

    def receive(self, connection, text: str) -> list[Joined | Refusal]:
        """What one message of `connection` did to the start-up (see the module's docstring)."""
        try:
            expressions = parse_sexp(text)
        except ProtocolError as e:
            return [Refusal(str(e))]
        out: list[Joined | Refusal] = []
        for expr in expressions:
            head = expr[0]
            if head == "create":
                refused = self._create(connection, expr)
                if refused is not None:
                    out.append(refused)
            elif head == "init":
                out.append(self._init(connection, expr))
            elif connection not in self.players:
                out.append(Refusal(f"({head[:40]} ...) at position {expr.pos} before init: create and init a player"))
        return out

    def _create(self, connection, expr: Expr) -> Refusal | None:
        if len(expr) != 1:
            return Refusal(str(_bad(expr, "takes no arguments")))
        if connection in self.created:
            return Refusal("a second (create): this connection has created its agent")
        self.created.add(connection)
        return None

    def _init(self, connection, expr: Expr) -> Joined | Refusal:
        if connection not in self.created:
            return Refusal("(init ...) before (create)")
        if connection in self.players:
            return Refusal(f"a second (init ...): this connection plays {self.players[connection].name}")
        try:
            parts = _parts(expr, ("unum", "teamname"), ("teamname",))
            unum = _one(parts["unum"]) if "unum" in parts else "0"
            if not unum.isdigit() or len(unum) > 2:
                raise _bad(parts["unum"], f"expected a whole number 0-11, got {unum[:40]!r}")
            slot = self.roster.init(str(_one(parts["teamname"])), int(unum))
        except ValueError as e:  # ProtocolError is one; the Roster's refusals too
            return Refusal(str(e))
        self.players[connection] = slot
        return Joined(slot)
