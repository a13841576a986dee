"""Faults a user meets: a full disk under every writer, a second Ctrl-C while files are finished,
outputs that name one file, names the filesystem refuses. Nothing that was there before is lost, and
nothing half-written is left."""

import concurrent.futures
import contextlib
import os
import random
import resource
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest
from conftest import soccer_process

from soccer.tools.files import write_text
from soccer.tools.trajectory import read_log

pytestmark = pytest.mark.slow


@contextlib.contextmanager
def small_disk(folder: Path, size: str = "1m"):
    """A filesystem of `size` at `folder` (a tmpfs; root only), or None where none can be mounted."""
    folder.mkdir()
    mounted = (
        os.geteuid() == 0
        and subprocess.run(
            ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)], capture_output=True, check=False
        ).returncode
        == 0
    )
    try:
        yield folder if mounted else None
    finally:
        if mounted:
            subprocess.run(["umount", "-l", str(folder)], check=False)


def limit_writes(nbytes: int):
    """For a child process: files cannot grow past `nbytes` (EFBIG, as a full disk gives ENOSPC)."""

    def start():
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))

    return start


def soccer(args, cwd, preexec=None, timeout=300) -> subprocess.CompletedProcess:
    """`soccer --native ARGS` (the faults, not the CPU mode, are tested here: one interpreter start, not two)."""
    return subprocess.run(
        [sys.executable, "-m", "soccer", "--native", *map(str, args)],
        cwd=cwd,
        capture_output=True,
        timeout=timeout,
        preexec_fn=preexec or (lambda: signal.signal(signal.SIGINT, signal.SIG_DFL)),
        check=False,
    )


def one_line(err: bytes) -> str:
    text = err.decode(errors="replace")
    assert text.count("\n") == 1 and "Traceback" not in text, text
    return text


def partials(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".partial"))


def rrd_whole(path: Path) -> bool:
    from rerun.chunk import RrdReader

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        RrdReader(str(path))
    return not any("footer" in str(w.message) for w in caught)


@pytest.fixture
def full(tmp_path):
    """(folder, preexec): a folder whose filesystem fills up after about 1 MB of new data."""
    with small_disk(tmp_path / "disk") as disk:
        if disk is not None:
            yield disk, None
        else:
            folder = tmp_path / "limited"
            folder.mkdir()
            yield folder, limit_writes(1 << 20)


BIG_MATCH = ["--players", "11", "--half", "20", "--quiet"]


@pytest.mark.parametrize("option", ["--log", "--rrd"])
def test_a_full_disk_keeps_the_previous_file(full, option):
    folder, preexec = full
    name = "m.parquet" if option == "--log" else "m.rrd"
    first = soccer(["match", "--players", "1", "--half", "0.5", "--quiet", option, name], folder)
    assert first.returncode == 0, first.stderr
    before = (folder / name).read_bytes()
    second = soccer(["match", *BIG_MATCH, option, name], folder, preexec)
    assert second.returncode == 2
    err = one_line(second.stderr)
    assert f"cannot write the {'log' if option == '--log' else 'recording'}" in err and "previous file is kept" in err
    assert (folder / name).read_bytes() == before
    assert partials(folder) == []


def test_a_full_disk_under_every_other_writer_loses_nothing(full):
    folder, preexec = full
    for args, name in (
        (["scene", "--out", "s.xml"], "s.xml"),
        (["scenario", "sprint", "--out", "k.parquet"], "k.parquet"),
    ):
        assert soccer(args, folder).returncode == 0
    if preexec is None:  # the tmpfs filled up to its last byte
        with contextlib.suppress(OSError), open(folder / "filler", "wb", buffering=0) as filler:
            while True:
                filler.write(b"\0" * 4096)
    for args, name in (
        (["scene", "--out", "s.xml"], "s.xml"),
        (["scenario", "sprint", "--seconds", "600", "--out", "k.parquet"], "k.parquet"),
    ):
        before = (folder / name).read_bytes()
        r = soccer(args, folder, limit_writes(2000) if preexec is not None else None)
        assert r.returncode == 2, (args, r.stderr)
        assert "previous file is kept" in one_line(r.stderr)
        assert (folder / name).read_bytes() == before
    assert partials(folder) == []


def test_write_text_on_a_full_disk_keeps_the_previous_file(tmp_path):
    with small_disk(tmp_path / "disk", "64k") as disk:
        if disk is None:
            pytest.skip("no tmpfs can be mounted here (not root)")
        write_text(disk / "models.json", "{}")
        with pytest.raises(OSError, match="previous file is kept"):
            write_text(disk / "models.json", "x" * (1 << 20), "--models")
        assert (disk / "models.json").read_text() == "{}" and partials(disk) == []


def test_a_second_ctrl_c_while_finishing_loses_nothing(tmp_path):
    """Twenty matches each stopped by two SIGINTs, the second 20-100 ms after the first (seeded delays;
    two matches at a time): every one leaves a whole log marked incomplete and a whole recording, and
    no partial file."""

    def one(k: int) -> tuple:
        rng = random.Random(k)
        folder = tmp_path / str(k)
        folder.mkdir()
        args = ["match", "--players", "1", "--half", "300", "--quiet", "--log", "m.parquet", "--rrd", "m.rrd"]
        proc = soccer_process(["--native", *args], folder)
        deadline = time.monotonic() + 60
        while not (folder / ".m.rrd.partial").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(rng.uniform(0.2, 0.8))
        proc.send_signal(signal.SIGINT)
        time.sleep(rng.uniform(0.02, 0.1))
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        return folder, proc.returncode, err

    with concurrent.futures.ThreadPoolExecutor(2) as pool:  # the processes; the files are checked here
        runs = list(pool.map(one, range(20)))
    for folder, code, err in runs:
        assert code == 130, err
        _, consts = read_log(folder / "m.parquet")
        assert consts["complete"] is False
        assert rrd_whole(folder / "m.rrd")
        assert partials(folder) == []


def test_a_log_that_was_never_finished_is_not_complete(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from soccer.tools.trajectory import _SCHEMA, METADATA_KEY, VERSIONS_KEY

    table = pa.table({c: pa.array([0.0]) for c in ("t", "x", "y", "z", "vx", "vy", "vz")})
    table = table.add_column(1, "object", pa.array(["ball"]).dictionary_encode().cast(_SCHEMA.field("object").type))
    pq.write_table(table.replace_schema_metadata({METADATA_KEY: b"{}", VERSIONS_KEY: b"{}"}), tmp_path / "p.parquet")
    assert read_log(tmp_path / "p.parquet")[1]["complete"] is False


def in_process(args, capsys) -> tuple[int, bytes]:
    """`soccer ARGS` run by this process's `main` (exit status, stderr): the checks before anything runs."""
    from soccer.tools.cli import main

    try:
        code = main(list(map(str, args)))
    except SystemExit as e:
        code = e.code
    return code, capsys.readouterr().err.encode(errors="surrogateescape")


@pytest.mark.parametrize("second", ["./m.out", "link.out", "sub/../m.out"])
def test_outputs_that_name_one_file_are_refused_before_anything_runs(tmp_path, second, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "link.out").symlink_to(tmp_path / "m.out")
    start = time.monotonic()
    code, err = in_process(["match", "--log", "m.out", "--rrd", second], capsys)
    assert code == 2 and "--log and --rrd name the same file" in one_line(err)
    assert time.monotonic() - start < 30 and not (tmp_path / "m.out").exists() and partials(tmp_path) == []


WRITERS = [
    ["match", "--quiet", "--half", "0.2", "--players", "1", "--log"],
    ["scenario", "sprint", "--out"],
    ["scene", "--out"],
    ["experiment", "localization", "--seeds", "1", "--rrd"],
]


@pytest.mark.parametrize("command", WRITERS, ids=lambda c: c[0])
def test_names_the_filesystem_refuses_are_one_line_errors(tmp_path, command, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    for name, why in (
        ("x" * 300, "longer than 255 bytes"),
        ("loop", "is a symlink loop"),
        ("newdir/", "names a directory"),
    ):
        code, err = in_process([*command, name], capsys)
        assert code == 2 and why in one_line(err), (name, err)
    assert (tmp_path / "loop").is_symlink() and sorted(p.name for p in tmp_path.iterdir()) == ["loop"]


@pytest.mark.parametrize("command", WRITERS[:3], ids=lambda c: c[0])
def test_a_file_name_that_is_not_utf8_works(tmp_path, command):
    name = os.fsdecode(b"caf\xe9.out")
    r = soccer([*command, name], tmp_path)
    assert r.returncode == 0, r.stderr
    assert os.listdir(os.fsencode(tmp_path)) == [b"caf\xe9.out"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_the_passing_experiment_stops_within_a_second_or_two_of_a_signal(tmp_path, sig):
    args = ["--native", "experiment", "passing", "--train", "2000", "--test", "1000", "--workers", "2"]
    proc = soccer_process(args, tmp_path)
    time.sleep(5)  # playing its training episodes on two workers
    start = time.monotonic()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    took = time.monotonic() - start
    assert proc.returncode == (130 if sig == signal.SIGINT else 143) and "Traceback" not in err.decode()
    assert took < 2.5, took


def whole_files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.parametrize(
    "command, earlier, check",
    [
        (
            ["experiment", "localization", "--seeds", "40", "--rrd", "l.rrd"],
            {"l.rrd": b"an earlier recording"},
            "recording",
        ),
        (
            ["experiment", "passing", "--train", "3000", "--test", "100", "--models", "m"],
            {"m/fnb.json": b"{}", "m/gnb.json": b"{}"},
            "models",
        ),
    ],
    ids=["localization", "passing"],
)
def test_every_other_long_writer_interrupted_keeps_whole_files(tmp_path, command, earlier, check):
    """Each long-running writer stopped by Ctrl-C midway, over the files an earlier run left: exit 130
    within seconds, no partial file, and what is there is whole: the localization's recording of the
    seeds it finished (replacing the earlier one), the earlier models untouched (models are written
    only once trained)."""
    for name, data in earlier.items():
        (tmp_path / name).parent.mkdir(exist_ok=True)
        (tmp_path / name).write_bytes(data)
    before = whole_files(tmp_path)
    proc = soccer_process(["--native", *command], tmp_path)
    time.sleep(4)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and "Traceback" not in err.decode(), err
    assert partials(tmp_path) == [] and not any(p.name.endswith(".partial") for p in tmp_path.rglob("*"))
    if check == "recording":
        assert rrd_whole(tmp_path / "l.rrd") and (tmp_path / "l.rrd").read_bytes() != before["l.rrd"]
    else:
        assert whole_files(tmp_path) == before
