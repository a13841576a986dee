"""A client for agents of your own, in Python: one connection to a soccer server (`soccer serve`).

    from soccer.client import Client

    with Client("127.0.0.1", 3100) as c:
        p = c.join("MyTeam")                        # (create), (init ...); the first Percept
        while p is not None:
            ball = p.polar("ball")                  # (d, theta, phi) or None
            c.send("(drive 100 0 0)" if ball is None else f"(drive 100 {50 if ball[1] > 0 else -50} 0)")
            p = c.receive()                         # the next Percept; None once the game is over

`join` sends the start-up and returns the first percept, which carries GameInfo (`p.info`: unum, side,
field); `receive` reads every later one with the first one's roster (`soccer.protocol.sexp.parse_percept`);
`send` takes text or an `Action` and ends the answer with `(syn)` (what a `--sync` server waits for; a
server in its default mode takes the frame as the answer). It uses `soccer.protocol` only.
"""

from __future__ import annotations

import socket

from .protocol.actions import Action
from .protocol.framing import Deframer, Refused, frame
from .protocol.percepts import Percept
from .protocol.sexp import parse_percept, percept_roster, serialize_action


class Client:
    """One agent's connection to the agent port of a server at `host`:`port`; `timeout` s for each read
    (None: wait as long as it takes)."""

    def __init__(self, host: str = "127.0.0.1", port: int = 3100, timeout: float | None = None) -> None:
        self.sock = socket.create_connection((host, port), timeout=timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._deframer = Deframer()
        self._frames: list[bytes] = []
        self.objects: tuple[str, ...] | None = None  # the rows of vision, from the first percept
        self.teams: tuple[str, str] | None = None  # the left and right team names, from the first percept

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def join(self, team: str, unum: int = 0) -> Percept | None:
        """Create the agent, join `team` with `unum` (0: the next free number) and return its first percept
        (None if the server closed the connection first)."""
        self.sock.sendall(frame("(create)") + frame(f"(init (unum {int(unum)})(teamname {team}))"))
        text = self.receive_text()
        if text is None:
            return None
        self.objects, self.teams = percept_roster(text)
        return parse_percept(text, self.objects, self.teams)

    def receive_text(self) -> str | None:
        """The next frame's text; None once the server has closed the connection (a reset too: a server
        that closes while the client's last answer is unread resets it)."""
        while not self._frames:
            try:
                data = self.sock.recv(65536)
            except ConnectionResetError:
                return None
            if not data:
                return None
            for item in self._deframer.feed(data):
                if isinstance(item, Refused):
                    raise ConnectionError(f"the server sent a frame the protocol refuses: {item.reason}")
                self._frames.append(item)
        return self._frames.pop(0).decode("ascii")

    def receive(self) -> Percept | None:
        """The next percept; None once the server has closed the connection (the game is over)."""
        text = self.receive_text()
        return None if text is None else parse_percept(text, self.objects, self.teams)

    def send(self, commands: str | Action = "") -> None:
        """Answer the cycle: `commands` (text, or an Action written as `serialize_action` writes it), then (syn)."""
        text = serialize_action(commands) if isinstance(commands, Action) else str(commands)
        self.sock.sendall(frame(text + "(syn)"))

    def close(self) -> None:
        self.sock.close()
