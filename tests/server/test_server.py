"""The soccer server over real sockets: start-up rules, every refusal, bad clients, the monitor and the
trainer, fuzzed connections; and a served game against the same game played in the process."""

import contextlib
import io
import socket
import struct
import threading
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from soccer.client import Client
from soccer.protocol.framing import frame
from soccer.protocol.monitor import parse_info, parse_init
from soccer.server.server import ABUSE, QUEUE, Server
from soccer.sim.config import GameConfig
from soccer.tools.match import match_config

HOST = "127.0.0.1"


class Raw(Client):
    """A client that sends whatever frames and bytes a test gives it (no (syn) added) and reads frames back."""

    def __init__(self, port: int) -> None:
        super().__init__(HOST, port, timeout=10)

    def send(self, text: str) -> None:
        self.sock.sendall(frame(text))

    def raw(self, data: bytes) -> None:
        self.sock.sendall(data)

    read = Client.receive_text


class Served:
    """A server (ports chosen by the system) running its game in a thread; `log` is what it said."""

    def __init__(self, players=1, half=3600.0, seed=3, **kwargs) -> None:
        self.log = io.StringIO()
        cfg = match_config(half, GameConfig.draw(seed))
        self.server = Server(cfg, players, port=0, monitor_port=0, log=self.log, token="trainer0token", **kwargs)
        self.port, self.monitor = self.server.ports
        self.result, self.error = {}, None
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        try:
            self.result.update(self.server.run())
        except BaseException as e:  # the test sees it
            self.error = e

    def said(self, text: str, timeout: float = 10.0) -> bool:
        """Whether the server logs `text` within `timeout` s."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if text in self.log.getvalue():
                return True
            time.sleep(0.01)
        return False

    def refused(self, who: str, reason: str, timeout: float = 10.0) -> bool:
        """Whether the server logs a refusal of `who`'s giving `reason` within `timeout` s."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if any(f"{who}: refused: " in line and reason in line for line in self.log.getvalue().splitlines()):
                return True
            time.sleep(0.01)
        return False

    def end(self) -> dict:
        """End the game by the trainer's (playMode GameOver) and return the match's result."""
        if self.thread.is_alive():
            try:
                t = Raw(self.monitor)
                t.send("(auth trainer0token)")
                t.send("(playMode GameOver)")
            except OSError:  # refused or reset: it has just ended by itself, closing its ports
                pass
            else:  # kept open until the game is over: closing a socket with unread data resets it
                self.thread.join(30)
                t.close()
            self.thread.join(30)
        assert not self.thread.is_alive() and self.error is None, (self.error, self.log.getvalue()[-3000:])
        return self.result


class Answering(threading.Thread):
    """A well-behaved agent: answers every percept with (syn), noting the game times it saw."""

    def __init__(self, port: int, team: str, unum: int = 0) -> None:
        super().__init__(daemon=True)
        self.client = Client(HOST, port, timeout=30)
        self.team, self.unum, self.times, self.first = team, unum, [], None
        self.start()

    def run(self) -> None:
        p = self.first = self.client.join(self.team, self.unum)
        while p is not None:
            self.times.append(p.time)
            try:
                self.client.send("")
            except OSError:  # the game ended as it answered
                return
            p = self.client.receive()


@contextlib.contextmanager
def game_with_attacker(**kwargs):
    """A 1 v 1 game in sync mode: the attacker plays left_1 from the test, a well-behaved agent right_1."""
    s = Served(players=1, sync=True, deadline=0.05, **kwargs)
    attacker = Raw(s.port)
    attacker.send("(create)")
    attacker.send("(init (unum 1)(teamname Attack))")
    assert s.said("joined team Attack as left_1")
    other = Answering(s.port, "Calm")
    assert "unum 1" in attacker.read()  # the first percept: the game has started
    try:
        yield s, attacker, other
    finally:
        attacker.close()
        s.end()


def test_start_up_rules_refuse_with_the_reason_and_keep_the_connection():
    s = Served(players=2, sync=True, deadline=0.05)
    a, b, c, d = (Raw(s.port) for _ in range(4))
    a.send("(init (unum 1)(teamname Red))")
    assert s.said("refused: (init ...) before (create)")
    a.send("(create)")
    a.send("(create)")
    assert s.said("refused: a second (create)")
    a.send("(init (unum 1)(teamname Red))")  # the same connection, after its refusals
    assert s.said("joined team Red as left_1")
    b.send("(create)")
    b.send("(init (unum 1)(teamname Red))")
    assert s.said("unum 1 is already taken in team 'Red'")
    b.send("(init (unum 0)(teamname Red))")  # 0: the next free number
    assert s.said("joined team Red as left_2")
    c.send("(create)")
    c.send("(init (teamname Blue))")
    assert s.said("joined team Blue as right_1")
    d.send("(create)")
    d.send("(init (unum 2)(teamname Green))")
    assert s.said("a third team cannot join")
    d.send("(init (unum 2)(teamname Blue))")
    assert s.said("joined team Blue as right_2")  # complete: the game starts
    late = Raw(s.port)
    late.send("(create)")
    assert s.said("the game has started: no one joins it now")
    first = {k: conn.read() for k, conn in zip("abcd", (a, b, c, d))}
    assert "(unum 1) (team left)" in first["a"] and "(unum 2) (team right)" in first["d"]
    assert "(TeamLeft Red) (UnumsLeft 1 2) (TeamRight Blue) (UnumsRight 1 2)" in first["a"]
    assert s.server.refusals == 5
    for conn in (a, b, c, d, late):
        conn.close()
    s.end()


def test_a_twelfth_player_is_refused():
    s = Served(players=11, sync=True, deadline=0.05)
    conns = [Raw(s.port) for _ in range(12)]
    for k, conn in enumerate(conns):
        conn.send("(create)")
        conn.send("(init (teamname Full))")
        assert s.said(f"left_{k + 1}" if k < 11 else "team 'Full' is full (11 players)")
    right = Raw(s.port)
    right.send("(create)")
    right.send("(init (teamname Other))")
    trainer = Raw(s.monitor)
    trainer.send("(auth trainer0token)")
    trainer.send("(kickOff Left)")  # 11 v 1: the trainer starts it
    assert s.said("the trainer kicks off with 11 v 1")
    for conn in (*conns, right, trainer):
        conn.close()
    s.end()


BAD = [
    (struct.pack(">I", 70000) + b"x" * 70000, "a frame may carry at most 65536 bytes, got 70000"),
    (b"\0\0\0\0", "a frame must carry at least one byte"),
    (frame("(drive 1 2"), "unbalanced '('"),
    (frame("(foo 0 0 0 0 0)"), "unknown command (foo ...)"),
    (frame("(drive nan 0 0)"), "expected a finite number, got 'nan'"),
    (frame("(kick 0 inf)"), "expected a finite number, got 'inf'"),
    (frame("(drive 1e999 0 0)"), "expected a finite number, got '1e999'"),
    (frame("(say " + "x" * 600 + ")"), "(say ...)"),
    (frame("(kick 10)"), "takes 2 plain values, got 1"),
    (b"\0\0\0\x02\xff\xfe", "a frame is ASCII text"),
    (frame("(create)"), "(create ...) after joining: this connection plays left_1"),
    (frame("(init (unum 3)(teamname X))"), "(init ...) after joining"),
]


def test_every_refusal_is_logged_and_counted_and_the_connection_plays_on():
    with game_with_attacker() as (s, attacker, other):
        for data, reason in BAD:
            before = s.server.refusals
            attacker.raw(data)
            assert s.refused("(left_1)", reason), reason
            assert s.server.refusals == before + 1
        # still the game's left_1: its commands play, its percepts come
        t0 = len(other.times)
        for _ in range(10):
            attacker.send("(drive 100 0 0)(syn)")
            assert attacker.read().startswith("(Vision")
        assert len(other.times) > t0
        assert s.server.refusals == len(BAD)


def test_repeated_abuse_closes_the_connection_and_the_game_goes_on():
    with game_with_attacker() as (s, attacker, other):
        for _ in range(ABUSE):
            attacker.send("(foo)")
        assert s.said(f"closed after {ABUSE} refusals")
        while attacker.read() is not None:  # what was sent before it closed, then the end
            pass
        t0 = len(other.times)
        time.sleep(0.5)
        assert len(other.times) > t0  # the game steps on: left_1 stands still, nobody waits for it


def test_half_frames_resets_and_a_thousand_dropped_connections_cost_nothing():
    with game_with_attacker() as (s, attacker, other):
        half = Raw(s.port)
        half.raw(struct.pack(">I", 100) + b"(cre")  # a half-sent frame, then gone
        half.close()
        reset = Raw(s.port)
        reset.sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        reset.raw(b"\0\0")
        reset.close()  # a reset connection (RST)
        for _ in range(1000):
            c = socket.create_connection((HOST, s.port))
            c.close()
        for _ in range(200):
            c = socket.create_connection((HOST, s.monitor))
            c.close()
        t0 = len(other.times)
        deadline = time.monotonic() + 10
        while (len(s.server.connections) > 2 or len(other.times) < t0 + 5) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert len(s.server.connections) == 2  # the two agents; every dropped one freed
        assert len(other.times) >= t0 + 5  # and the game steps on


def test_a_viewer_that_never_reads_does_not_hold_up_the_game():
    with game_with_attacker() as (s, attacker, other):
        stuck = socket.create_connection((HOST, s.monitor))
        stuck.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        t0 = len(other.times)
        for _ in range(2000):  # far more Info (about 200 bytes each) than the sockets buffer
            attacker.send("(syn)")
            attacker.read()
        assert len(other.times) >= t0 + 1999  # (the other agent's thread may be one percept behind)
        viewer = next(c for c in s.server.connections if c.kind == "monitor")
        assert len(viewer.out) <= QUEUE and viewer.dropped > 0
        stuck.close()


def test_the_monitor_shows_the_game_and_only_the_trainer_moves_it():
    with game_with_attacker() as (s, attacker, other):
        viewer = Raw(s.monitor)
        constants = parse_init(viewer.read())
        assert constants["FieldLength"] == pytest.approx(s.server.config.field.length, rel=1e-5)
        viewer.send("(ball (pos 1 2 0.111))")
        assert s.said("a viewer cannot command the game")
        viewer.send("(auth wrongtoken1)")
        assert s.said("wrong trainer token")
        trainer = Raw(s.monitor)
        trainer.read()
        trainer.send("(auth trainer0token)")
        assert s.said("trainer authenticated")
        trainer.send("(agent (team Right)(unum 7)(pos 0 0 0.22))")
        assert s.said("no player right_7 in this game")
        trainer.send("(ball (pos 1 2 0.111))")
        assert s.said("PlaceBall carried out")
        for _ in range(3):
            attacker.send("(syn)")
            attacker.read()
        info = [parse_info(viewer.read()) for _ in range(3)][-1]
        assert [(side, unum) for side, unum, _ in info.players] == [(0, 1), (1, 1)]  # only those who joined
        trainer.close()
        viewer.close()


@settings(max_examples=150, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(
    st.lists(
        st.one_of(
            st.binary(max_size=300),
            st.builds(frame, st.text(st.characters(min_codepoint=32, max_codepoint=126), min_size=1, max_size=200)),
            st.builds(
                lambda head, args: frame(f"({head} {' '.join(args)})"),
                st.sampled_from(["drive", "kick", "beam", "pantilt", "say", "catch", "syn", "init", "create", "x"]),
                st.lists(st.sampled_from(["0", "-1e9", "nan", "inf", "1", "()", "(a b)", "90", "xyz"]), max_size=4),
            ),
        ),
        max_size=8,
    ),
    st.booleans(),
    st.sampled_from(["agent", "monitor"]),
)
def test_fuzzed_connections_never_stop_the_server(live, messages, joined, port):
    s, other = live
    c = Raw(s.port if port == "agent" else s.monitor)
    if joined and port == "agent":
        c.send("(create)")
    for m in messages:
        try:
            c.raw(m)
        except OSError:  # closed for abuse
            break
    c.close()
    n = len(other.times)
    deadline = time.monotonic() + 10
    while len(other.times) <= n and time.monotonic() < deadline:
        time.sleep(0.005)
    assert len(other.times) > n and s.thread.is_alive()  # still stepping


@pytest.fixture(scope="module")
def live():
    s = Served(players=1, sync=True, deadline=0.02)
    a = Answering(s.port, "One")
    b = Answering(s.port, "Two")
    yield s, a
    result = s.end()
    assert result["server"]["refusals"] > 0 and b.times


def test_a_served_game_ends_with_the_matchs_summary_and_counts():
    s = Served(players=1, half=1.0, sync=True)
    a, b = Answering(s.port, "One"), Answering(s.port, "Two")
    s.thread.join(60)
    result = s.end()
    assert result["complete"] and result["left"] == "One" and result["right"] == "Two"
    assert result["server"]["missed_answers"] == 0 and result["server"]["refusals"] == 0
    # every cycle's percept, up to the one the last cycle was played on (the game then closes the connections)
    assert a.times[-1] == pytest.approx(result["game_time"] - 0.2) and np.all(np.diff(a.times) >= 0)
    assert a.first.info.unum == 1 and int(a.first.info.side) == 0 and int(b.first.info.side) == 1


def test_the_readmes_example_agent_plays_a_served_game():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).parents[2] / "examples" / "client_agent.py"
    spec = importlib.util.spec_from_file_location("client_agent", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    s = Served(players=1, half=2.0, sync=True)
    played = {}
    mine = threading.Thread(target=lambda: played.update(mine=example.play("Mine", port=s.port)))
    mine.start()
    assert s.said("as left_1")
    theirs = Answering(s.port, "Theirs")
    mine.join(60)
    result = s.end()
    assert result["complete"] and result["server"]["refusals"] == 0 and result["server"]["missed_answers"] == 0
    assert played["mine"] == len(theirs.times) > 20


@pytest.mark.slow
def test_a_live_match_serves_its_recording_to_viewers_while_it_plays(tmp_path):
    """`--live PORT`: rerun's relay listens on PORT while the game plays, and the file recording is
    written as without it."""
    import subprocess
    import sys

    with socket.socket() as s:
        s.bind((HOST, 0))
        port = s.getsockname()[1]
    args = ["match", "--players", "1", "--half", "20", "--live", str(port), "--rrd", "m.rrd", "--quiet"]
    match = subprocess.Popen([sys.executable, "-m", "soccer", *args], cwd=tmp_path, stderr=subprocess.PIPE)
    listening, end = False, time.monotonic() + 60
    while not listening and match.poll() is None and time.monotonic() < end:
        try:
            socket.create_connection((HOST, port), timeout=1).close()
            listening = True
        except OSError:
            time.sleep(0.05)
    assert match.wait(120) == 0, match.stderr.read().decode()
    assert listening and (tmp_path / "m.rrd").stat().st_size > 1000


def test_without_sync_a_frame_is_the_answer_and_in_real_time_a_cycle_takes_its_0_2_s():
    s = Served(players=1, half=1.0, deadline=1.0)  # default mode: no (syn)
    a = Raw(s.port)
    a.send("(create)")
    a.send("(init (teamname Plain))")
    b = Answering(s.port, "Other")  # its (syn) frames are answers too
    cycles, start = 0, time.monotonic()
    while a.read() is not None:
        a.send("(drive 50 0 0)")  # one frame, no (syn): the cycle's answer
        cycles += 1
    result = s.end()
    assert result["complete"] and result["server"]["missed_answers"] == 0 and cycles > 10 and b.times
    assert time.monotonic() - start < cycles * 0.2  # as fast as the answers come, not at 0.2 s a cycle
    a.close()
    r = Served(players=1, half=0.6, realtime=True)
    c, d = Answering(r.port, "One"), Answering(r.port, "Two")
    r.thread.join(60)
    result = r.end()
    cycles = len(c.times)
    assert result["complete"] and cycles > 5 and len(d.times) == cycles
    assert result["wall_seconds"] >= 0.2 * (cycles - 1)  # every cycle waits for its 0.2 s of wall time


@pytest.mark.slow
def test_sigterm_stops_a_served_game_with_its_log_kept_and_marked_incomplete(tmp_path):
    import signal
    import subprocess
    import sys

    from soccer.tools.trajectory import read_log

    with socket.socket() as sock:
        sock.bind((HOST, 0))
        port = sock.getsockname()[1]
    serve = subprocess.Popen(
        [sys.executable, "-m", "soccer", "serve", "--players-per-team", "1", "--port", str(port)]
        + ["--monitor-port", "0", "--log", "cut.parquet", "--quiet"],
        cwd=tmp_path,
        stderr=subprocess.PIPE,
    )
    end = time.monotonic() + 60
    while True:
        try:
            a = Answering(port, "One")
            break
        except OSError:
            assert time.monotonic() < end and serve.poll() is None
            time.sleep(0.1)
    b = Answering(port, "Two")
    while len(a.times) < 30:
        time.sleep(0.05)
    serve.send_signal(signal.SIGTERM)
    _, err = serve.communicate(timeout=60)
    assert serve.returncode == 143, err.decode()
    table, consts = read_log(tmp_path / "cut.parquet")
    assert consts["complete"] is False and table.num_rows > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.parquet"]
    assert b.times  # both agents played until it stopped


@pytest.mark.slow
def test_an_agent_whose_policy_fails_says_so_in_one_line_and_the_game_goes_on(tmp_path):
    import subprocess
    import sys

    (tmp_path / "bad.py").write_text(
        "class Bad:\n    def __init__(self, rng):\n        pass\n\n"
        "    def act(self, percepts):\n        raise RuntimeError('boom')\n"
    )
    s = Served(players=1, sync=True, deadline=0.05)
    proc = subprocess.Popen(
        [sys.executable, "-m", "soccer", "agent", "--team", "Bad", "--port", str(s.port), "--policy", "bad.py:Bad"],
        cwd=tmp_path,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert s.said("joined team Bad as left_1", timeout=60)
    other = Answering(s.port, "Good")
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 3 and err.count("\n") == 1, err
    assert "policy bad.py:Bad failed in cycle 1: act raised RuntimeError: boom" in err
    n = len(other.times)
    time.sleep(0.5)
    assert len(other.times) > n  # the game goes on without it
    s.end()


def test_in_real_time_a_cycle_ends_0_2_s_after_the_last_and_a_late_one_still_gets_its_0_2_s():
    from soccer.server.server import CYCLE, next_tick

    assert next_tick(None, 5.0) == 5.0 + CYCLE
    assert next_tick(5.2, 5.21) == pytest.approx(5.4)  # on time: the pace of the wall clock
    assert next_tick(5.2, 5.9) == pytest.approx(6.1)  # behind: the agents still get their 0.2 s
