"""The server's framing (docs/protocol.md section 2): every message, both directions, is a 4-byte unsigned
big-endian length, not counting itself, then that many bytes of ASCII payload, with no terminator.

`frame` writes one; a `Deframer` reads a byte stream that arrives in pieces of any size and gives back the
frames it completes, in order. It never holds more than one frame's header and up to MAX_FRAME bytes of
payload, whatever a peer sends: a zero-length frame and a frame longer than MAX_FRAME are refused (a
`Refused` in place of the frame, naming the length and the rule) and the stream goes on after them (the
payload of a long frame is skipped as it arrives, never buffered), so one bad frame costs its sender that
frame only.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

HEADER = 4  # bytes of the length prefix
MAX_FRAME = 64 * 1024  # bytes: the longest payload a frame may carry


class FrameError(ValueError):
    """A payload that cannot be sent as a frame (empty, too long, or not ASCII)."""


@dataclass(frozen=True)
class Refused:
    """A frame of `length` bytes that was not accepted, and why."""

    length: int
    reason: str


def frame(payload: bytes | str) -> bytes:
    """The frame of `payload` (text is ASCII-encoded): its length, big-endian, then the payload.
    FrameError for an empty payload, one over MAX_FRAME bytes, or text that is not ASCII."""
    if isinstance(payload, str):
        try:
            payload = payload.encode("ascii")
        except UnicodeEncodeError as e:
            raise FrameError(f"a frame's payload must be ASCII, got {payload[e.start : e.end]!r} at {e.start}") from e
    if not payload:
        raise FrameError("a frame's payload must not be empty")
    if len(payload) > MAX_FRAME:
        raise FrameError(f"a frame's payload must be at most {MAX_FRAME} bytes, got {len(payload)}")
    return struct.pack(">I", len(payload)) + bytes(payload)


class Deframer:
    """Reads frames from a byte stream fed in pieces (`feed`); see the module's docstring."""

    def __init__(self, max_frame: int = MAX_FRAME) -> None:
        self.max_frame = max_frame
        self._buffer = bytearray()
        self._skip = 0  # payload bytes of a refused long frame still to drop

    @property
    def pending(self) -> int:
        """Bytes held for a frame not yet complete (at most HEADER + max_frame)."""
        return len(self._buffer)

    def feed(self, data: bytes) -> list[bytes | Refused]:
        """The frames `data` completes (payloads), and a `Refused` for each frame refused, in stream order."""
        out: list[bytes | Refused] = []
        view = memoryview(data)
        while view:
            if self._skip:
                n = min(self._skip, len(view))
                self._skip -= n
                view = view[n:]
                continue
            if len(self._buffer) < HEADER:
                n = min(HEADER - len(self._buffer), len(view))
                self._buffer += view[:n]
                view = view[n:]
                if len(self._buffer) < HEADER:
                    break
                length = struct.unpack(">I", self._buffer)[0]
                if length == 0:
                    out.append(Refused(0, "a frame must carry at least one byte"))
                    self._buffer.clear()
                elif length > self.max_frame:
                    out.append(Refused(length, f"a frame may carry at most {self.max_frame} bytes"))
                    self._buffer.clear()
                    self._skip = length
                continue
            length = struct.unpack(">I", self._buffer[:HEADER])[0]
            n = min(HEADER + length - len(self._buffer), len(view))
            self._buffer += view[:n]
            view = view[n:]
            if len(self._buffer) == HEADER + length:
                out.append(bytes(self._buffer[HEADER:]))
                self._buffer.clear()
        return out
