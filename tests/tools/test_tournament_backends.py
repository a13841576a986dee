"""The backends under a tournament: Ray gives the same tables as the local processes for the same seeds
(tournament, E3's episodes, E2's seeds), and a worker killed mid-match, local or Ray, costs nothing but
the time to play its match again: the result is complete, counted once, and the same."""

import json
import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import soccer_process
from test_tournament import table

from soccer.tools.bench import bench_tournament
from soccer.tools.localization_experiment import localization_experiment
from soccer.tools.parallel import Local, Ray, parallel_map
from soccer.tools.passing_experiment import training_set
from soccer.tools.tournament import Settings, run_tournament

pytestmark = pytest.mark.slow

# matches of a few seconds each, so that a worker can be killed in the middle of one
# matches long enough to be killed mid-match: 2 v 2, 2 x 60 s, about 0.7 s each on a fast core (0.24 s at 2 x 20 s:
# over before the killer's 0.3 s)
POLICIES, SEEDS, LONGER = ["fnb", "chaser"], [0, 1], Settings(half=60.0, players=2)


@pytest.fixture(scope="module")
def ray():
    """A local Ray instance, `ray.init(num_cpus=2)`, for the tests of this module."""
    on = Ray(2)
    yield on
    on.close()


@pytest.fixture(scope="module")
def calm(tmp_path_factory):
    """The table of the matches played undisturbed on local processes (before Ray starts here: the tests
    ask for it first)."""
    out = tmp_path_factory.mktemp("calm")
    result = run_tournament(POLICIES, SEEDS, LONGER, out, Local(2), progress=False)
    return table(out / "results.parquet"), result


def _processes(match) -> list[int]:
    """The processes whose /proc entry satisfies `match(pid, parent, cmdline)`."""
    out = []
    for entry in Path("/proc").glob("[0-9]*"):
        try:
            parent = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            if match(int(entry.name), parent, (entry / "cmdline").read_bytes()):
                out.append(int(entry.name))
        except (OSError, ValueError, IndexError):
            continue
    return out


def _kill_one_mid_match(workers, within: float = 120.0) -> bool:
    """SIGKILL one of the processes `workers()` lists once it has played for 0.3 s (a match of LONGER
    takes longer); whether one was killed."""
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        for pid in workers():
            time.sleep(0.3)
            try:
                os.kill(pid, signal.SIGKILL)
                return True
            except ProcessLookupError:
                break  # its match ended: look again
        time.sleep(0.05)
    return False


def test_a_killed_local_worker_is_played_again_and_counted_once(tmp_path, calm):
    me, cmdline = os.getpid(), Path(f"/proc/{os.getpid()}/cmdline").read_bytes()
    forked = lambda: _processes(lambda pid, parent, cmd: parent == me and cmd == cmdline)  # noqa: E731
    killed = []
    killer = threading.Thread(target=lambda: killed.append(_kill_one_mid_match(forked)))
    killer.start()
    result = run_tournament(POLICIES, SEEDS, LONGER, tmp_path, Local(2), progress=False)
    killer.join()
    assert killed == [True]
    assert result["rows"] == 4 and not result["failures"]
    assert len(result["retried"]) == 1 and "exit code -9" in result["retried"][0]["why"]
    assert table(tmp_path / "results.parquet") == calm[0]


def test_ray_and_local_give_identical_tables(tmp_path, calm, ray):
    on_ray = run_tournament(POLICIES, SEEDS, LONGER, tmp_path / "ray", ray, progress=False)
    assert on_ray["backend"] == "ray" and on_ray["rows"] == 4
    assert table(tmp_path / "ray" / "results.parquet") == calm[0]
    assert on_ray["ratings"] == calm[1]["ratings"] and on_ray["pairings"] == calm[1]["pairings"]
    local = Local(1)  # in this process: a fork of a Ray driver can crash (see Local.imap)
    for a, b in zip(training_set(8, seed=5, on=ray), training_set(8, seed=5, on=local)):
        np.testing.assert_array_equal(a, b)
    assert localization_experiment(1, on=ray) == localization_experiment(1, on=local)


@pytest.mark.filterwarnings("ignore:Ray runs in this process")  # its local runs play here, one at a time
def test_the_tournament_benchmark_measures_both_backends(ray):
    """`soccer bench tournament` on short matches: every figure measured, the backends' rows the same (it
    uses the Ray instance running here rather than starting one)."""
    r = bench_tournament(game_seconds=2.0, seeds=1)
    assert r["same_rows"] and r["local"]["matches"] == r["ray"]["matches"] == 2
    assert r["matches_per_hour_per_core"] > 0 and r["ray"]["per_task_seconds"] > 0 and r["ray_over_local"] > 0


def test_a_killed_ray_worker_is_played_again_and_counted_once(tmp_path, calm, ray):
    """The command line on the running Ray instance (`--address`; native, as the instance's workers and the
    `calm` table are): Ray plays the killed worker's match again, its note of the loss goes to stderr, the
    JSON to stdout."""
    address = ray.ray.get_runtime_context().gcs_address
    args = ["--native", "tournament", "--policies", ",".join(POLICIES), "--seeds", "2", "--half", f"{LONGER.half:g}"]
    args += ["--players", "2", "--backend", "ray", "--address", address, "--out", tmp_path, "--json"]
    proc = soccer_process(args, tmp_path)
    busy = lambda: _processes(lambda pid, parent, cmd: cmd.startswith(b"ray::play_match"))  # noqa: E731
    assert _kill_one_mid_match(busy)
    stdout, err = proc.communicate(timeout=180)
    assert proc.returncode == 0, err.decode()
    result = json.loads(stdout)
    assert result["backend"] == "ray" and result["rows"] == 4 and not result["failures"]
    assert table(tmp_path / "results.parquet") == calm[0]


def test_the_local_backend_does_not_fork_a_ray_driver(ray):
    """A fork of a process running Ray's threads can crash (SIGSEGV, seen here): with Ray running, the
    local backend plays its items in this process, and says so."""
    with pytest.warns(UserWarning, match="Ray runs in this process"):
        assert parallel_map(_own_pid, [0, 1, 2], 2) == [os.getpid()] * 3


def _own_pid(_):
    return os.getpid()
