"""Output files: what a command may write to, and writing it so that a failure loses nothing.

A target is a path that does not exist yet or is a regular file (replaced). A symlink is followed on
purpose: its target is what gets written, and the link stays. Anything else that exists (a device
such as /dev/null, a directory, a pipe) is refused. Files are written to a temporary file beside the
target and renamed over it when complete, so a failed command leaves no half-written file.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Callable


def output_path(path: str | os.PathLike, what: str = "output") -> Path:
    """The file to write for `path` (a symlink's target), or ValueError saying why it cannot be."""
    path = Path(path)
    real = Path(os.path.realpath(path))
    if real.exists() and not stat.S_ISREG(real.stat().st_mode):
        kind = "a directory" if real.is_dir() else "not a regular file"
        shown = f"{path} (a link to {real})" if real != path.absolute() else str(path)
        raise ValueError(f"{what} {shown} exists and is {kind}: give a file path")
    parent = real.parent
    if not parent.is_dir():
        raise ValueError(f"{what} {path}: the directory {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise ValueError(f"{what} {path}: cannot write in {parent}")
    return real


def partial_path(target: Path) -> Path:
    """The temporary file beside `target` that becomes it when complete."""
    return target.with_name(f".{target.name}.partial")


def write_file(path: str | os.PathLike, write: Callable[[Path], object], what: str = "output") -> Path:
    """Write the file for `path` all or nothing: `write(tmp)` writes it in full beside the target."""
    target = output_path(path, what)
    tmp = partial_path(target)
    try:
        write(tmp)
        os.replace(tmp, target)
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
