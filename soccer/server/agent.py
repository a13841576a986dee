"""The project's own agents over the wire: `soccer agent` (one agent process) and `soccer team` (N of them).

An agent process joins a server (`soccer.client.Client`), builds its policy once the first percept
tells it its side (`soccer.tools.match.make_policy`, on the random stream `soccer match` gives that
side: `stream(seed, "team", side)`), and answers every percept with what the policy's `act` returns on
it (`Percepts.of([percept])`), as one frame ending in `(syn)`. Every agent's own random numbers are the
child of its team's stream for its unum (`soccer.seeding.player_streams`), so a team of 11 such
processes plays what the same policy plays in the process, given the same seed.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time

from ..client import Client
from ..compiled import load
from ..protocol.percepts import Percepts
from ..seeding import stream


def run_agent(policy: str, team: str, unum: int = 0, host: str = "127.0.0.1", port: int = 3100, seed: int = 0) -> dict:
    """Play one agent of `team` with POLICY `policy` to the end of the game; what it played."""

    from ..agent.teams import TwoTeams
    from ..tools.match import make_policy

    load()  # the compiled kernels, before joining: the game waits for no one's compiler
    cycles, cpu = 0, 0.0
    try:
        client = Client(host, port)
    except OSError as e:
        raise OSError(f"no soccer server at {host}:{port} ({e.strerror or e})") from e
    with client:
        percept = client.join(team, unum)
        if percept is None:
            raise ConnectionError(f"the server at {host}:{port} closed the connection before the game started")
        side, unum = int(percept.info.side), int(percept.info.unum)
        me = make_policy(policy, stream(seed, "team", side))
        # the policy as a team of one, checked as matches check it (a PolicyError names it and the cycle)
        acting = TwoTeams(me, None, names=(policy, "-")) if side == 0 else TwoTeams(None, me, names=("-", policy))
        start = time.process_time()
        while percept is not None:
            actions = acting.act(Percepts.of([percept]))
            client.send(actions[0])
            cycles += 1
            percept = client.receive()
        cpu = time.process_time() - start
    return {"team": team, "unum": unum, "side": side, "cycles": cycles, "cpu_ms_per_cycle": 1e3 * cpu / max(cycles, 1)}


def run_team(policy: str, team: str, players: int, host: str, port: int, seed: int) -> int:
    """Start `players` agent processes (unums 1..players) and wait for them; their worst exit status. Ctrl-C
    or SIGTERM stops them all."""
    args = [sys.executable, "-m", "soccer", "agent", "--team", team, "--policy", policy]
    args += ["--host", host, "--port", str(port), "--seed", str(seed)]
    children = [subprocess.Popen([*args, "--unum", str(u)]) for u in range(1, players + 1)]
    try:
        codes = [c.wait() for c in children]
    except BaseException:
        for c in children:
            if c.poll() is None:
                c.send_signal(signal.SIGTERM)
        for c in children:
            c.wait()
        raise
    return max(codes, key=abs) if codes else 0
