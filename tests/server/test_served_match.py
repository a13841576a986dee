"""A game of agent processes over TCP is the game `soccer match` plays in the process."""

import socket
import threading
import time

import pyarrow.parquet as pq
import pytest
from conftest import soccer_process


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Lines(threading.Thread):
    """The lines a process writes to stderr, as they come."""

    def __init__(self, process) -> None:
        super().__init__(daemon=True)
        self.process, self.lines = process, []
        self.start()

    def run(self) -> None:
        for line in self.process.stderr:
            self.lines.append(line.decode())

    def wait_for(self, text: str, timeout: float = 60.0) -> None:
        end = time.monotonic() + timeout
        while not any(text in line for line in self.lines):
            assert time.monotonic() < end and self.process.poll() is None, "".join(self.lines)
            time.sleep(0.05)


@pytest.mark.slow
def test_a_game_of_agent_processes_in_sync_mode_logs_what_soccer_match_logs(tmp_path):
    port, monitor = free_port(), free_port()
    game = ["--seed", 7, "--half", 4]
    serve = soccer_process(
        ["serve", *game, "--sync", "--players-per-team", 3, "--port", port, "--monitor-port", monitor]
        + ["--log", "tcp.parquet", "--quiet"],
        tmp_path,
    )
    said = Lines(serve)
    said.wait_for("waiting for 3 a side")
    left = soccer_process(
        ["team", "--team", "Red", "--players", 3, "--policy", "fnb", "--seed", 7, "--port", port], tmp_path
    )
    for unum in (1, 2, 3):
        said.wait_for(f"as left_{unum}")
    right = soccer_process(
        ["team", "--team", "Blue", "--players", 3, "--policy", "random", "--seed", 7, "--port", port], tmp_path
    )
    for p in (left, right):
        assert p.wait(120) == 0, p.stderr.read().decode()
    assert serve.wait(60) == 0, "".join(said.lines)
    here = soccer_process(
        ["match", *game, "--players", 3, "--left", "fnb", "--right", "random", "--log", "here.parquet", "--quiet"],
        tmp_path,
    )
    assert here.wait(120) == 0, here.stderr.read().decode()
    served, played = pq.read_table(tmp_path / "tcp.parquet"), pq.read_table(tmp_path / "here.parquet")
    assert served.num_rows > 1000
    assert served.equals(played) and served.schema.metadata == played.schema.metadata
    assert "missed_answers 0" in serve.stdout.read().decode()
