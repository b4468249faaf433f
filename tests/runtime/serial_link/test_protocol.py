"""The wire protocol (docs/device-protocol.md): frames round-trip, the CRC is the documented
one, and the streaming parser survives garbage, corrupted and truncated frames."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teleoplab.errors import InputError
from teleoplab.runtime.serial_link.protocol import (
    MAX_PAYLOAD,
    SYNC,
    Command,
    Frame,
    FrameParser,
    Hello,
    HelloAck,
    Release,
    State,
    crc16,
    decode,
    encode,
    seq_newer,
)

i16 = st.integers(-(2**15), 2**15 - 1)
u16 = st.integers(0, 2**16 - 1)
commands = st.builds(Command, i16, i16, i16, u16)
states = st.builds(
    State, st.integers(0, 2**32 - 1), st.integers(-(2**31), 2**31 - 1), u16, i16, i16, i16, u16
)
messages = st.one_of(
    commands,
    states,
    st.builds(Hello, u16),
    st.builds(HelloAck, u16, u16, st.integers(0, 2**32 - 1), u16, u16, u16, u16),
    st.just(Release()),
)


def test_the_crc_is_crc16_ccitt_false() -> None:
    """The catalogue check value of CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF)."""
    assert crc16(b"123456789") == 0x29B1


@given(u16, messages)
def test_every_message_round_trips(seq: int, message: object) -> None:
    frame = encode(seq, message)  # type: ignore[arg-type]
    assert frame[:2] == SYNC and len(frame) <= 6 + MAX_PAYLOAD + 2
    assert decode(frame) == Frame(seq, message)  # type: ignore[arg-type]


@settings(max_examples=40)
@given(st.lists(st.tuples(u16, messages), min_size=1, max_size=8), st.data())
def test_the_parser_finds_every_frame_between_garbage_in_any_pieces(
    frames: list[tuple[int, object]], data: st.DataObject
) -> None:
    stream = b""
    for seq, m in frames:
        garbage = data.draw(st.binary(max_size=12).filter(lambda b: SYNC[:1] not in b))
        stream += garbage + encode(seq, m)  # type: ignore[arg-type]
    cuts = sorted(data.draw(st.lists(st.integers(0, len(stream)), max_size=6)))
    parser, got = FrameParser(), []
    for a, b in zip([0, *cuts], [*cuts, len(stream)], strict=True):
        got += parser.feed(stream[a:b])
    assert got == [Frame(seq, m) for seq, m in frames]  # type: ignore[arg-type]
    assert parser.crc_errors == 0 and parser.pending == 0


def test_a_corrupted_frame_is_skipped_and_the_next_one_found() -> None:
    good = encode(2, Command(100, 200, 300, 20))
    bad = bytearray(encode(1, Command(1, 2, 3, 20)))
    bad[7] ^= 0x10
    parser = FrameParser()
    assert parser.feed(bytes(bad) + good) == [Frame(2, Command(100, 200, 300, 20))]
    assert parser.crc_errors == 1


def test_a_truncated_frame_does_not_swallow_the_next() -> None:
    """A frame cut short (a reset mid-frame) is followed by a whole one: the parser waits,
    then the CRC fails over the mixture and it resynchronises on the whole frame's sync."""
    good = encode(9, State(5, -7, 8, 1, 2, 3, 1))
    parser = FrameParser()
    frames = parser.feed(encode(8, State(1, 2, 3, 4, 5, 6, 7))[:10] + good)
    assert frames == [Frame(9, State(5, -7, 8, 1, 2, 3, 1))]
    assert parser.crc_errors >= 1


def test_an_impossible_length_is_malformed_not_awaited() -> None:
    parser = FrameParser()
    junk = SYNC + bytes([0x02, 0, 0, MAX_PAYLOAD + 1])
    assert parser.feed(junk + encode(3, Release())) == [Frame(3, Release())]
    assert parser.malformed == 1


def test_an_unknown_type_with_a_good_crc_is_malformed() -> None:
    body = bytes([0x7F, 1, 0, 0])
    frame = SYNC + body + crc16(body).to_bytes(2, "little")
    parser = FrameParser()
    assert parser.feed(frame) == [] and parser.malformed == 1


def test_decode_refuses_anything_but_one_frame() -> None:
    one = encode(1, Release())
    with pytest.raises(InputError, match="one whole frame"):
        decode(one + one)
    with pytest.raises(InputError, match="one whole frame"):
        decode(one[:-1])


def test_a_value_that_does_not_fit_is_refused() -> None:
    with pytest.raises(InputError, match="cannot encode"):
        encode(0, Command(40_000, 0, 0, 20))


@pytest.mark.parametrize(
    ("seq", "than", "newer"),
    [(1, 0, True), (0, 1, False), (5, 5, False), (0, 0xFFFF, True), (0x7FFF, 0, True)],
)
def test_sequence_numbers_compare_across_the_wrap(seq: int, than: int, newer: bool) -> None:
    assert seq_newer(seq, than) is newer
