"""The length-prefixed framing: what a peer's bytes give, however they are split, and what bad frames cost."""

import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soccer.protocol.framing import HEADER, MAX_FRAME, Deframer, FrameError, Refused, frame

payloads = st.binary(min_size=1, max_size=300)


def _split(data: bytes, cuts: list[int]) -> list[bytes]:
    points = sorted({c % (len(data) + 1) for c in cuts})
    return [data[a:b] for a, b in zip([0, *points], [*points, len(data)])]


def test_a_frame_is_its_big_endian_length_then_the_payload():
    assert frame("(syn)") == b"\x00\x00\x00\x05(syn)"
    assert Deframer().feed(b"\x00\x00\x00\x05(syn)") == [b"(syn)"]


@settings(max_examples=300)
@given(st.lists(payloads, max_size=8), st.lists(st.integers(0, 10**6), max_size=12))
def test_frames_split_anywhere_come_back_whole_and_in_order(messages, cuts):
    stream = b"".join(frame(m) for m in messages)
    reader = Deframer()
    got = [f for piece in _split(stream, cuts) for f in reader.feed(piece)]
    assert got == messages and reader.pending == 0


@settings(max_examples=300)
@given(st.binary(max_size=2000), st.lists(st.integers(0, 10**6), max_size=12))
def test_any_bytes_in_any_pieces_give_the_same_events_and_hold_at_most_one_frame(data, cuts):
    whole = Deframer(max_frame=64).feed(data)
    reader = Deframer(max_frame=64)
    got = []
    for piece in _split(data, cuts):
        got += reader.feed(piece)
        assert reader.pending <= HEADER + 64
    assert got == whole
    assert all(isinstance(e, Refused) or 1 <= len(e) <= 64 for e in got)


def test_a_frame_of_exactly_max_frame_bytes_is_read():
    big = b"x" * MAX_FRAME
    assert Deframer().feed(frame(big) + frame("(syn)")) == [big, b"(syn)"]


def test_a_zero_length_frame_is_refused_and_the_stream_goes_on():
    assert Deframer().feed(b"\x00\x00\x00\x00" + frame("(syn)")) == [
        Refused(0, "a frame must carry at least one byte"),
        b"(syn)",
    ]


def test_a_long_frame_is_refused_skipped_unbuffered_and_the_next_frame_read():
    reader = Deframer(max_frame=16)
    events = reader.feed(struct.pack(">I", 1000))
    assert events == [Refused(1000, "a frame may carry at most 16 bytes")] and reader.pending == 0
    for _ in range(10):
        assert reader.feed(b"x" * 100) == [] and reader.pending == 0
    assert reader.feed(frame("(syn)")) == [b"(syn)"]


def test_a_256_mib_header_allocates_nothing():
    reader = Deframer()
    assert reader.feed(struct.pack(">I", 256 * 1024 * 1024)) == [
        Refused(256 * 1024 * 1024, f"a frame may carry at most {MAX_FRAME} bytes")
    ]
    assert reader.pending == 0


def test_a_half_sent_frame_waits_for_the_rest():
    reader = Deframer()
    data = frame("(init (unum 7)(teamname RoboLog))")
    assert reader.feed(data[:2]) == [] and reader.feed(data[2:9]) == [] and reader.pending == 9
    assert reader.feed(data[9:]) == [b"(init (unum 7)(teamname RoboLog))"]


@pytest.mark.parametrize(
    "payload, rule",
    [(b"", "must not be empty"), (b"x" * (MAX_FRAME + 1), f"at most {MAX_FRAME} bytes"), ("(say héllo)", "ASCII")],
)
def test_a_payload_that_cannot_be_framed_is_refused_naming_the_rule(payload, rule):
    with pytest.raises(FrameError, match=rule):
        frame(payload)
