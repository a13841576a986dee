"""The local backend: results in order, an error stops the run, a dead worker's item is played again,
and an item that kills every worker it gets fails the run by name."""

import os
import signal

import pytest

from soccer.tools.parallel import Local, WorkerLost, backend, parallel_map


def square(x):
    return x * x


def fail_on_three(x):
    if x == 3:
        raise KeyError(f"no {x}")
    return x


def die_once(args):
    """Kill its own process the first time it sees `marker` missing (then leaves the marker)."""
    x, marker = args
    if x == 2 and not os.path.exists(marker):
        open(marker, "w").close()
        os.kill(os.getpid(), signal.SIGKILL)
    return x


def always_die(x):
    os._exit(7)


def test_results_come_back_in_order_on_any_number_of_workers():
    for workers in (1, 2, 3):
        assert parallel_map(square, list(range(7)), workers) == [x * x for x in range(7)]


def test_an_error_in_a_worker_is_raised_here():
    with pytest.raises(KeyError, match="no 3"):
        parallel_map(fail_on_three, list(range(6)), 2)


def test_a_killed_worker_is_started_again_and_its_item_reported_once(tmp_path):
    retried = []
    items = [(x, str(tmp_path / "marker")) for x in range(5)]
    got = dict(Local(2).imap(die_once, items, lambda i, why: retried.append((i, why))))
    assert got == {x: x for x in range(5)}
    assert retried == [(2, "its worker died (exit code -9)")]


def test_an_item_that_kills_every_worker_fails_the_run_by_name():
    with pytest.raises(WorkerLost, match=r"item 0: its worker died \(exit code 7\) on each of 3 attempts"):
        parallel_map(always_die, [0], 2)


def test_unknown_backends_and_misplaced_addresses_are_refused():
    with pytest.raises(ValueError, match="backend must be one of local, ray, got 'spark'"):
        backend("spark")
    with pytest.raises(ValueError, match="--address names a Ray cluster"):
        backend("local", address="10.0.0.1:6379")


def test_with_on_lost_an_item_that_kills_every_worker_is_reported_and_the_rest_go_on():
    lost = []
    got = dict(Local(2).imap(die_on_two, list(range(5)), on_lost=lambda i, why: lost.append((i, why))))
    assert got == {0: 0, 1: 1, 3: 3, 4: 4}
    assert lost == [(2, "its worker died (exit code 7) on each of 3 attempts")]


def die_on_two(x):
    if x == 2:
        os._exit(7)
    return x
