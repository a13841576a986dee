"""Output files: what a command may write to, and writing it so that a failure loses nothing.

A target is a path that does not exist yet or is a regular file (replaced). A symlink is followed on
purpose: its target is what gets written, and the link stays. Anything else that exists (a device
such as /dev/null, a directory, a pipe) is refused. Files are written to a temporary file beside the
target and renamed over it when complete, so a failed command leaves no half-written file.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import os
import signal
import stat
import threading
from collections.abc import Callable, Iterator
from pathlib import Path


def output_path(path: str | os.PathLike, what: str = "output") -> Path:
    """The file to write for `path` (a symlink's target), or ValueError saying why it cannot be: a name
    that ends in a separator (a directory), a symlink loop, a name too long, something that exists and
    is not a regular file, or a directory that is missing or not writable."""
    text = os.fspath(path)
    if isinstance(text, str) and text.endswith(("/", os.sep)):
        raise ValueError(f"{what} {text} names a directory: give a file path")
    path = Path(path)
    if any(len(os.fsencode(part)) > 255 for part in path.parts):
        raise ValueError(f"{what} {path}: the file name is longer than 255 bytes")
    try:
        real = Path(os.path.realpath(path))
        mode = real.stat().st_mode if real.exists() else None
        if mode is None and path.is_symlink():
            os.stat(path)  # a loop raises ELOOP here
    except FileNotFoundError:
        mode = None  # a dangling link: written through to its target
    except OSError as e:
        why = "is a symlink loop" if e.errno == errno.ELOOP else f"cannot be used ({e.strerror})"
        raise ValueError(f"{what} {path} {why}") from None
    if mode is not None and not stat.S_ISREG(mode):
        kind = "a directory" if stat.S_ISDIR(mode) else "not a regular file"
        shown = f"{path} (a link to {real})" if real != path.absolute() else str(path)
        raise ValueError(f"{what} {shown} exists and is {kind}: give a file path")
    parent = real.parent
    if not parent.is_dir():
        raise ValueError(f"{what} {path}: the directory {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise ValueError(f"{what} {path}: cannot write in {parent}")
    return real


def partial_path(target: Path) -> Path:
    """The temporary file beside `target` that becomes it when complete: `.NAME.partial`, or, for a
    name that is not UTF-8 (rerun and pyarrow take only UTF-8 paths) or too long for the suffix, a
    name made from its hash."""
    name = f".{target.name}.partial"
    raw = os.fsencode(name)
    try:
        raw.decode("utf-8")
        if len(raw) <= 255:
            return target.with_name(name)
    except UnicodeDecodeError:
        pass
    return target.with_name(f".soccer3d-{hashlib.sha256(os.fsencode(target.name)).hexdigest()[:16]}.partial")


def write_file(path: str | os.PathLike, write: Callable[[Path], object], what: str = "output") -> Path:
    """Write the file for `path` all or nothing: `write(tmp)` writes it in full beside the target."""
    target = output_path(path, what)
    tmp = partial_path(target)
    try:
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())  # on disk before it replaces the previous file
        os.replace(tmp, target)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        kept = "the previous file is kept" if target.exists() else "nothing was written"
        raise OSError(f"cannot write {what} {target}: {e.strerror or e}; {kept}") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target


def write_text(path: str | os.PathLike, text: str, what: str = "output") -> Path:
    """Write `text` to the file for `path`, all or nothing."""
    return write_file(path, lambda tmp: tmp.write_text(text), what)


def output_dir(path: str | os.PathLike, what: str = "output directory") -> Path:
    """A directory to write files in (created if missing), or ValueError if `path` is something else."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{what} {path} exists and is not a directory")
    if not path.exists() and not path.parent.is_dir():
        raise ValueError(f"{what} {path}: the directory {path.parent} does not exist")
    path.mkdir(exist_ok=True)
    if not os.access(path, os.W_OK):
        raise ValueError(f"{what} {path}: cannot write in it")
    return path


def finish_all(*closers: Callable[[], object]) -> None:
    """Call every closer, even when one fails; a failure to write (OSError) is raised after all have
    run, naming every file that failed. (A second signal meanwhile is `stop_once`'s to ignore.)"""
    failures = []
    for close in closers:
        try:
            close()
        except OSError as e:
            failures.append(str(e))
    if failures:
        raise OSError("; ".join(failures))


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled as Ctrl-C is: what was done so far is kept."""


@contextlib.contextmanager
def stop_once() -> Iterator[None]:
    """Inside the block, the first SIGINT raises KeyboardInterrupt and the first SIGTERM `Terminated`;
    any signal after that is ignored, so that a second Ctrl-C cannot interrupt the finishing of what
    the first one stopped, wherever it lands."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    stopping = _STOPPING
    stopping.clear()

    def handler(signum, frame):
        if stopping:
            return
        stopping.append(signum)
        raise Terminated("terminated") if signum == signal.SIGTERM else KeyboardInterrupt()

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        stopping.clear()


_STOPPING: list[int] = []  # the signal that `stop_once` turned into an exception, while its block runs
STOPS = (signal.SIGINT, signal.SIGTERM)  # the signals that stop a command, keeping what it did


@contextlib.contextmanager
def stops_deferred() -> Iterator[None]:
    """Ctrl-C and SIGTERM wait until the block is done (then their handler runs as usual): for work
    that must not be cut in two, such as sending a batch of buffered frames once and only once."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = {sig: signal.signal(sig, lambda signum, frame: caught.append(signum)) for sig in STOPS}
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        if caught:
            signal.raise_signal(caught[0])


def stop_requested() -> str | None:
    """ "interrupted" or "terminated" once `stop_once` has raised for a signal: also where the code the
    exception landed in turned it into another error (pybind11's argument conversion, as in MuJoCo's
    bindings, reports any exception raised meanwhile as TypeError), or None."""
    if not _STOPPING:
        return None
    return "terminated" if _STOPPING[0] == signal.SIGTERM else "interrupted"
