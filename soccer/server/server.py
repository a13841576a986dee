"""The game behind TCP ports (docs/server.md): agents in any language, viewers and a trainer.

Agents connect to the agent port (3100), send `(create)` and `(init (unum N)(teamname T))`, and from
then on get their percept every cycle (the text of `soccer.protocol.sexp`; the first carries GameInfo
and the roster) and answer it with their commands. Viewers connect to the monitor port (3200) and get
`(Init ...)` once, then `(Info ...)` every cycle; a viewer that sends `(auth TOKEN)` first becomes a
trainer, whose commands (`soccer.protocol.monitor.parse_trainer`) the game carries out. Every frame, both
ways, is a 4-byte big-endian length, then the text (`soccer.protocol.framing`).

One thread does everything: a `selectors` loop serves every connection while the game waits for its
agents' answers, and the game is played by `soccer.tools.match.play`, the agents' answers being one team
policy (`Wire`), so that a served game has the log, recording, tally and stop handling of `soccer match`.

- Start: the game is built (once) when both teams have `players` agents, or when a trainer sends
  `(kickOff Left)`; it then plays as `soccer match` plays it, from BeforeKickOff. No one joins after that.
- A cycle: every agent's percept is sent, then the server waits for every connected agent's answer, at
  most `deadline` seconds (wall). An answer is one frame (by default), or the commands up to `(syn)`
  (`sync`); `realtime` steps every 0.2 s of wall time with the answers that arrived. An agent that has not
  answered stands still for that cycle (drive 0). Given the agents' answers, the game is reproducible.
- Refusals: anything a connection sends that the rules do not allow (a bad frame, text that does not parse,
  an unknown or malformed command, a value an `Action` refuses, a join the roster refuses, a trainer
  command without the token or that the game cannot carry out) is refused, logged with the reason and
  counted; the connection stays, until its ABUSE-th refusal, when it is closed.
- Bounds: a connection holds at most one frame being read (64 KiB) and QUEUE frames to send (the oldest is
  dropped when a client does not read) in SEND_BUFFER bytes of the system's; the server never blocks on a
  send; at most MAX_CONNECTIONS are open.
"""

from __future__ import annotations

import hmac
import secrets
import selectors
import socket
import statistics
import sys
import time
from collections import deque

from ..agent.teams import TwoTeams
from ..protocol.actions import Action, Actions
from ..protocol.framing import Deframer, Refused, frame
from ..protocol.monitor import TEAMS, KickOff, info_text, init_text, parse_trainer
from ..protocol.sexp import EFFECTORS, ProtocolError, parse_command, parse_sexp, serialize_percepts
from ..sim.config import GameConfig
from ..sim.game import Game
from ..sim.handshake import Handshake, Refusal

AGENT_PORT, MONITOR_PORT = 3100, 3200
DEADLINE = 1.0  # s of wall time an agent has to answer a cycle
ABUSE = 50  # refusals after which a connection is closed
QUEUE = 8  # frames waiting to be sent to one connection; beyond, the oldest is dropped
MAX_CONNECTIONS = 256  # open at once; beyond, a new connection is closed at once
READ = 65536  # bytes read from a connection at a time
SEND_BUFFER = 65536  # bytes the system buffers for sending to one connection
CYCLE = 0.2  # s of wall time per cycle in real time


class Connection:
    """One client: its socket, what it has sent and not yet been read as frames, what waits to be sent,
    its refusals; an agent's player and answers, or whether a monitor client is a trainer."""

    def __init__(self, sock: socket.socket, kind: str, peer: str) -> None:
        self.sock, self.kind, self.peer = sock, kind, peer
        self.deframer = Deframer()
        self.out: deque[bytes] = deque()
        self.sending = memoryview(b"")  # the rest of the frame being sent
        self.refused = self.dropped = self.missed = 0
        self.slot = None  # an agent's Slot, once it has joined
        self.partial: dict = {}  # an agent's commands of the answer it is writing
        self.answers: deque[dict] = deque(maxlen=4)  # its finished answers, oldest first
        self.trainer = False
        self.closed = False

    @property
    def name(self) -> str:
        return f"{self.peer} ({self.slot.name})" if self.slot is not None else self.peer


class Server:
    """A game of `config` served on `host`'s ports (0: any free one; `ports` gives them), for `players`
    agents a team; `sync`, `realtime` and `deadline` as the module's docstring says; `token` the trainer's
    (drawn if None). Messages go to `log`. The sockets are bound at construction."""

    def __init__(
        self,
        config: GameConfig,
        players: int = 11,
        host: str = "127.0.0.1",
        port: int = AGENT_PORT,
        monitor_port: int = MONITOR_PORT,
        sync: bool = False,
        realtime: bool = False,
        deadline: float = DEADLINE,
        token: str | None = None,
        log=sys.stderr,
    ) -> None:
        if not 1 <= players <= 11:
            raise ValueError(f"players per team must be 1-11, got {players}")
        if not deadline > 0:
            raise ValueError(f"the deadline must be a positive number of seconds, got {deadline}")
        if token is not None and (not token.isascii() or not token.isalnum() or len(token) < 8):
            raise ValueError("a trainer token is at least 8 letters and digits")
        self.config, self.players, self.sync, self.realtime, self.deadline = config, players, sync, realtime, deadline
        self.token = token if token is not None else secrets.token_hex(8)
        self.log = log
        self.handshake = Handshake()
        self.selector = selectors.DefaultSelector()
        self.connections: set[Connection] = set()
        self.trainer_commands: deque = deque()  # (connection, command) not yet carried out
        self.game: Game | None = None
        self.refusals = self.misses = self.accepted = self.rejected = 0
        self._listeners = []
        try:
            for p, kind in ((port, "agent"), (monitor_port, "monitor")):
                try:
                    sock = socket.create_server((host, p))
                except OSError as e:
                    raise OSError(f"cannot listen on {host}:{p} for the {kind}s: {e.strerror or e}") from e
                sock.setblocking(False)
                self.selector.register(sock, selectors.EVENT_READ, kind)
                self._listeners.append(sock)
        except BaseException:
            self.close()
            raise

    @property
    def ports(self) -> tuple[int, int]:
        """The agent and monitor ports, as bound."""
        return tuple(s.getsockname()[1] for s in self._listeners)

    def say(self, text: str) -> None:
        if self.log is not None:
            print(f"soccer serve: {text}", file=self.log, flush=True)

    # ------------------------------------------------------------------ the game
    def run(self, out=None, rrd=None, progress: bool = False, live: int | None = None) -> dict:
        """Wait for the teams, then play the game to its end (`soccer.tools.match.play`: `out` the log,
        `rrd` the recording, `live` a port where rerun viewers watch it); the match's summary, with the
        server's counts under `server`. The connections are closed at the end, whatever ends it."""
        from ..tools.match import play

        try:
            self.wait_for_teams()
            roster = self.handshake.roster
            self.game = game = Game(self.config, roster)
            self.wire = wire = Wire(self, game)
            result = play(game, TwoTeams(wire, wire, names=wire.teams), out, progress, rrd, live=live)
        finally:
            self.close()
        result["left"], result["right"] = self.game_teams()
        result["server"] = {
            "connections": self.accepted,
            "turned_away": self.rejected,
            "refusals": self.refusals,
            "missed_answers": self.misses,
            "answer_wait_ms_median": 1e3 * statistics.median(self.wire.waits) if self.wire.waits else None,
            "sync": self.sync,
            "realtime": self.realtime,
        }
        return result

    def game_teams(self) -> tuple[str, str]:
        """The left and right team names (TEAMS' for a side nobody joined), never the same twice."""
        teams = list(self.handshake.roster.teams) + list(TEAMS[len(self.handshake.roster.teams) :])
        if teams[0] == teams[1]:
            teams[1] = "none"
        return teams[0], teams[1]

    def wait_for_teams(self) -> None:
        """Serve until both teams are complete, or a trainer's kick-off asks for the game at once."""
        while True:
            sides = [s.side for s in self.handshake.roster.slots()]
            if sides.count(0) == self.players and sides.count(1) == self.players:
                self.say(f"both teams complete ({self.players} a side): the game starts")
                return
            for conn, cmd in list(self.trainer_commands):
                if isinstance(cmd, KickOff):
                    if not sides:
                        self.trainer_commands.remove((conn, cmd))
                        self.refuse(conn, "a kick-off needs at least one player in the game")
                        continue
                    self.say(f"the trainer kicks off with {sides.count(0)} v {sides.count(1)}: the game starts")
                    return
                self.trainer_commands.remove((conn, cmd))
                self.refuse(conn, "the game has not started: a trainer can only kick it off, (kickOff Left)")
            self.poll(0.05)

    def train(self, game: Game) -> None:
        """Carry out the trainer commands that came in (a refusal for those the game cannot take)."""
        while self.trainer_commands:
            conn, cmd = self.trainer_commands.popleft()
            try:
                game.train(cmd)
            except ValueError as e:
                self.refuse(conn, str(e))
            else:
                self.say(f"{conn.name}: trainer: {type(cmd).__name__} carried out")

    # ------------------------------------------------------------------ connections
    def poll(self, timeout: float) -> None:
        """Serve whatever the connections did, waiting up to `timeout` s for something to happen."""
        for key, events in self.selector.select(max(timeout, 0.0)):
            if isinstance(key.data, str):
                self._accept(key.fileobj, key.data)
                continue
            conn = key.data
            if events & selectors.EVENT_READ and not conn.closed:
                self._read(conn)
            if events & selectors.EVENT_WRITE and not conn.closed:
                self._flush(conn)

    def _accept(self, listener: socket.socket, kind: str) -> None:
        while True:
            try:
                sock, addr = listener.accept()
            except (BlockingIOError, InterruptedError):
                return
            except OSError as e:  # out of file descriptors, or a connection reset before it was accepted
                self.say(f"a {kind} connection could not be accepted: {e}")
                return
            if len(self.connections) >= MAX_CONNECTIONS:
                self.rejected += 1
                sock.close()
                continue
            sock.setblocking(False)
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER)
            conn = Connection(sock, kind, f"{kind} {addr[0]}:{addr[1]}")
            self.connections.add(conn)
            self.accepted += 1
            self.selector.register(sock, selectors.EVENT_READ, conn)
            if kind == "monitor":
                self.send(conn, init_text(self.config.monitor_constants()))

    def _read(self, conn: Connection) -> None:
        try:
            data = conn.sock.recv(READ)
        except (BlockingIOError, InterruptedError):
            return
        except OSError:
            data = b""
        if not data:
            self.drop(conn, "closed by the client")
            return
        for item in conn.deframer.feed(data):
            if conn.closed:
                return
            if isinstance(item, Refused):
                self.refuse(conn, item.reason + f", got {item.length}")
                continue
            try:
                text = item.decode("ascii")
            except UnicodeDecodeError as e:
                self.refuse(conn, f"a frame is ASCII text, got byte {item[e.start]:#04x} at {e.start}")
                continue
            (self._agent if conn.kind == "agent" else self._monitor)(conn, text)

    def _agent(self, conn: Connection, text: str) -> None:
        if conn.slot is None:
            if self.game is not None:
                self.refuse(conn, "the game has started: no one joins it now")
                return
            for result in self.handshake.receive(conn, text):
                if isinstance(result, Refusal):
                    self.refuse(conn, result.reason)
                else:
                    conn.slot = result.slot
                    self.say(f"{conn.peer}: joined team {result.slot.team} as {result.slot.name}")
            return
        try:
            expressions = parse_sexp(text)
        except ProtocolError as e:
            self.refuse(conn, str(e))
            return
        for expr in expressions:
            head = expr[0]
            if head in EFFECTORS:
                try:
                    field, value = parse_command(expr)
                except ProtocolError as e:
                    self.refuse(conn, str(e))
                    continue
                conn.partial[field] = value
            elif head == "syn" and len(expr) == 1:
                if self.sync:
                    conn.answers.append(conn.partial)
                    conn.partial = {}
            elif head in ("create", "init"):
                self.refuse(conn, f"({head} ...) after joining: this connection plays {conn.slot.name}")
            else:
                self.refuse(conn, f"unknown command ({head[:40]} ...) at position {expr.pos}")
        if not self.sync:  # a frame is an answer
            conn.answers.append(conn.partial)
            conn.partial = {}

    def _monitor(self, conn: Connection, text: str) -> None:
        try:
            expressions = parse_sexp(text)
        except ProtocolError as e:
            self.refuse(conn, str(e))
            return
        if expressions and expressions[0][0] == "auth":
            given = expressions[0][1] if len(expressions) == 1 and len(expressions[0]) == 2 else None
            if isinstance(given, str) and hmac.compare_digest(given.encode(), self.token.encode()):
                conn.trainer = True
                self.say(f"{conn.peer}: trainer authenticated")
            else:
                self.refuse(conn, "wrong trainer token (a frame of its own: (auth TOKEN))")
            return
        if not conn.trainer:
            self.refuse(conn, "a viewer cannot command the game: trainer commands need (auth TOKEN) first")
            return
        try:
            commands = parse_trainer(text)
        except ProtocolError as e:
            self.refuse(conn, str(e))
            return
        self.trainer_commands.extend((conn, c) for c in commands)

    def refuse(self, conn: Connection, reason: str) -> None:
        """Log and count a refusal; close the connection at its ABUSE-th."""
        conn.refused += 1
        self.refusals += 1
        self.say(f"{conn.name}: refused: {reason}")
        if conn.refused >= ABUSE:
            self.drop(conn, f"closed after {ABUSE} refusals")

    def send(self, conn: Connection, text: str) -> None:
        """Queue one frame for `conn` (dropping its oldest queued one when QUEUE are waiting) and send
        what its socket takes now."""
        if conn.closed:
            return
        if len(conn.out) >= QUEUE:
            conn.out.popleft()
            conn.dropped += 1
        conn.out.append(frame(text))
        self._flush(conn)

    def _flush(self, conn: Connection) -> None:
        while conn.sending or conn.out:
            if not conn.sending:
                conn.sending = memoryview(conn.out.popleft())
            try:
                n = conn.sock.send(conn.sending)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self.drop(conn, "the connection broke")
                return
            conn.sending = conn.sending[n:]
        want = selectors.EVENT_READ | (selectors.EVENT_WRITE if conn.sending or conn.out else 0)
        if self.selector.get_key(conn.sock).events != want:
            self.selector.modify(conn.sock, want, conn)

    def drop(self, conn: Connection, why: str) -> None:
        """Close a connection and free what it held (an agent's player stands still from then on)."""
        if conn.closed:
            return
        conn.closed = True
        self.connections.discard(conn)
        try:
            self.selector.unregister(conn.sock)
        except (KeyError, ValueError):
            pass
        conn.sock.close()
        conn.out.clear()
        conn.answers.clear()
        if conn.slot is not None or conn.refused:
            self.say(f"{conn.name}: {why}")

    def close(self) -> None:
        """Close every connection and the ports."""
        for conn in list(self.connections):
            self.drop(conn, "the server closes")
        for sock in self._listeners:
            try:
                self.selector.unregister(sock)
            except (KeyError, ValueError):
                pass
            sock.close()


def next_tick(tick: float | None, now: float) -> float:
    """In real time, when the cycle that starts `now` ends: 0.2 s after the last one's end, or, when the
    server has fallen behind that (a slow step), 0.2 s from now, so that the agents always get a cycle's
    time to answer (it then keeps the pace from there instead of catching up)."""
    if tick is None or tick + CYCLE <= now:
        return now + CYCLE
    return tick + CYCLE


class Wire:
    """The served agents as one team policy of all the game's agents: `act` sends every agent its
    percept and every viewer the cycle's Info, waits for the answers (see the module's docstring), carries
    out the trainer's commands and returns the answers as the game's Actions."""

    def __init__(self, server: Server, game: Game) -> None:
        self.server, self.game = server, game
        self.teams = server.game_teams()
        by_name = {c.slot.name: c for c in server.connections if c.slot is not None}
        self.agents = [by_name.get(name) for name in game.names]  # None: its connection closed before
        self.tick = None
        self.waits: list[float] = []  # wall seconds from the percepts sent to the last answer, per cycle

    def join(self, right) -> Wire:
        return self

    def act(self, percepts) -> Actions:
        srv, game = self.server, self.game
        start = time.monotonic()
        texts = serialize_percepts(percepts, self.teams)  # all written first, then sent in one burst
        for conn, text in zip(self.agents, texts):
            if conn is not None and not conn.closed:
                srv.send(conn, text)
        info = info_text(game.monitor())
        for conn in [c for c in srv.connections if c.kind == "monitor"]:
            srv.send(conn, info)
        if srv.realtime:
            self.tick = next_tick(self.tick, start)
        deadline = start + srv.deadline if not srv.realtime else min(start + srv.deadline, self.tick)
        srv.poll(0.0)  # every cycle serves the connections, even with no agent to wait for
        while True:
            now = time.monotonic()
            waiting = [c for c in self.agents if c is not None and not c.closed and not c.answers]
            if now >= deadline or (not waiting and not srv.realtime):
                break
            srv.poll(deadline - now)
        self.waits.append(time.monotonic() - start)
        if srv.realtime:
            time.sleep(max(0.0, self.tick - time.monotonic()))
        actions = []
        for conn in self.agents:
            if conn is not None and conn.answers:
                actions.append(Action(**conn.answers.popleft()))
                continue
            if conn is not None and not conn.closed:
                conn.missed += 1
                srv.misses += 1
                if conn.missed == 1:
                    srv.say(f"{conn.name}: no answer within {srv.deadline:g} s: stands still (said once)")
            actions.append(Action(drive=(0.0, 0.0, 0.0)))  # silent, or gone: stands still
        srv.train(game)
        return Actions.of(actions)
