"""Trajectory logs: Parquet, one row per body per physics step.

Columns `t, object, x, y, z, vx, vy, vz` (`t` in seconds of simulated time, `object` is `ball`,
`left_1` ... `right_11`, global frame, SI units). The game's constants are JSON in the file's
metadata under the key `soccer3d`, what made the log (`soccer.provenance`: the versions and the CPU
features) under `soccer3d_versions`, and whether the run completed under `complete` ("true"/"false";
with `error` when it stopped on one). A log is written to a temporary file beside its target and
renamed when closed (`soccer.tools.files`), so a run that fails before it starts leaves nothing, and
one interrupted or failing midway leaves a valid log of what it did, marked incomplete.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from ..provenance import provenance
from .files import output_path, partial_path

METADATA_KEY = b"soccer3d"
EVENTS_KEY = b"soccer3d_events"
VERSIONS_KEY = b"soccer3d_versions"
COLUMNS = ("t", "object", "x", "y", "z", "vx", "vy", "vz")
_SCHEMA = pa.schema(
    [("t", pa.float64()), ("object", pa.dictionary(pa.int16(), pa.string()))] + [(c, pa.float64()) for c in COLUMNS[2:]]
)


class TrajectoryWriter:
    """Collects body states step by step and writes them in row groups. Use as a context manager,
    or call `close()`; `abort()` removes the partial file. Callable as a world recorder."""

    def __init__(
        self, path: str | os.PathLike, bodies: tuple[str, ...], constants: dict, flush_steps: int = 2000
    ) -> None:
        self.path = output_path(path, "log")
        self.bodies = tuple(bodies)
        self.constants = dict(constants)
        self._tmp = partial_path(self.path)
        meta = {METADATA_KEY: json.dumps(self.constants).encode(), VERSIONS_KEY: json.dumps(provenance()).encode()}
        self._writer = None
        try:
            # written from C++ (a signal cannot cut a write in two, as it can a Python file's), to a partial
            # name that is UTF-8 whatever the target's (`partial_path`)
            self._writer = pq.ParquetWriter(str(self._tmp), _SCHEMA.with_metadata(meta))
        except OSError as e:
            self._discard()
            raise self._error(e) from None
        self._flush_steps = flush_steps
        self._chunks: list[tuple[np.ndarray, np.ndarray]] = []
        self._pending = 0
        self._names = pa.array(self.bodies, pa.string())
        self._failed: OSError | None = None
        self.rows = 0

    def __call__(self, t: np.ndarray, pos: np.ndarray, vel: np.ndarray) -> None:
        """Rows of k steps: times (k,), positions and velocities (k, B, 3)."""
        t = np.asarray(t, float)
        # one append per chunk: a Ctrl-C between two statements can never leave times and states unpaired
        self._chunks.append((t, np.concatenate([pos, vel], axis=2)))
        self._pending += len(t)
        if self._pending >= self._flush_steps:
            self.flush()

    def flush(self) -> None:
        """Write the buffered steps as one row group. A write that fails (a full disk) raises OSError,
        and the log can then only be discarded: `close` keeps the previous file."""
        if self._failed is not None:
            raise self._failed
        chunks, self._chunks, self._pending = self._chunks, [], 0
        if not chunks:
            return
        b = len(self.bodies)
        steps = np.concatenate([c[0] for c in chunks])
        states = np.concatenate([c[1] for c in chunks]).reshape(-1, 6)
        t = np.repeat(steps, b)
        idx = np.tile(np.arange(b, dtype=np.int16), len(steps))
        cols = [pa.array(t), pa.DictionaryArray.from_arrays(pa.array(idx), self._names)]
        cols += [pa.array(states[:, k]) for k in range(6)]
        try:
            self._writer.write_table(pa.Table.from_arrays(cols, schema=self._writer.schema))
        except OSError as e:
            self._failed = self._error(e)
            raise self._failed from None
        self.rows += len(t)

    def _error(self, e: Exception) -> OSError:
        kept = "the previous file is kept" if self.path.exists() else "nothing was written"
        return OSError(f"cannot write the log {self.path}: {getattr(e, 'strerror', None) or e}; {kept}")

    def _discard(self) -> None:
        """Drop the partial file, whatever state its writer is in."""
        try:
            if self._writer is not None:
                self._writer.close()
        except (OSError, ValueError):
            pass
        self._tmp.unlink(missing_ok=True)

    def close(self, complete: bool = True, events: list[dict] | None = None, error: str | None = None) -> Path:
        """Write what is buffered, finish the file and move it into place. `events` (the referee's,
        as dicts) go into the file's metadata under `soccer3d_events`; `error` says why a run stopped.
        A write that fails (now or earlier) removes the partial file, keeps the previous one and
        raises OSError saying so."""
        try:
            self.flush()
            meta = {"complete": "true" if complete else "false"}
            if error is not None:
                meta["error"] = error
            self._writer.add_key_value_metadata(meta)
            if events is not None:
                self._writer.add_key_value_metadata({EVENTS_KEY.decode(): json.dumps(events)})
            self._writer.close()
            _ = pq.ParquetFile(self._tmp).metadata  # a whole file: its footer reads back
            with open(self._tmp, "rb+") as f:
                os.fsync(f.fileno())  # on disk before it replaces the previous file
        except (OSError, pa.ArrowInvalid) as e:
            failed = self._failed or self._error(e)
            self._discard()
            raise failed from None
        os.replace(self._tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Drop the partial file."""
        self._discard()

    def __enter__(self) -> TrajectoryWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        elif issubclass(exc_type, KeyboardInterrupt):
            self.close(complete=False, error="interrupted")
        else:
            self.abort()


def read_log(path: str | os.PathLike) -> tuple[pa.Table, dict]:
    """The log's table and its constants, with `complete` (False for a log whose run was stopped, or
    that lacks the key, as a partial file that was never finished does), `error` (why it stopped,
    if it did) and `versions` (what made it, `soccer.provenance`; None for logs written before it
    was stored). Raises ValueError for a file that is not such a log."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no such log file: {path}")
    try:
        file = pq.ParquetFile(path)
        table = file.read()
    except (pa.ArrowInvalid, OSError) as e:
        raise ValueError(f"{path} is not a Parquet file: {e}") from None
    missing = [c for c in COLUMNS if c not in table.column_names]
    if missing:
        raise ValueError(f"{path} lacks the columns {missing}; a trajectory log has {list(COLUMNS)}")
    meta = file.metadata.metadata or {}
    if METADATA_KEY not in meta:
        raise ValueError(f"{path} has no '{METADATA_KEY.decode()}' metadata with the game's constants")
    constants = json.loads(meta[METADATA_KEY])
    constants["complete"] = meta.get(b"complete") == b"true"  # a file without the key was never finished
    constants["versions"] = json.loads(meta[VERSIONS_KEY]) if VERSIONS_KEY in meta else None
    if b"error" in meta:
        constants["error"] = meta[b"error"].decode()
    return table, constants


def read_events(path: str | os.PathLike) -> list[dict]:
    """The referee's events stored in a log (time, step, kind, detail), or [] if it has none."""
    meta = pq.ParquetFile(path).metadata.metadata or {}
    return json.loads(meta[EVENTS_KEY]) if EVENTS_KEY in meta else []


def body_track(table: pa.Table, name: str) -> dict[str, np.ndarray]:
    """The rows of one body as arrays t, x, y, z, vx, vy, vz, sorted by time."""
    mask = pc.equal(table.column("object").cast(pa.string()), name)
    sub = table.filter(mask)
    order = np.argsort(sub.column("t").to_numpy(), kind="stable")
    return {c: sub.column(c).to_numpy()[order] for c in COLUMNS if c != "object"}
