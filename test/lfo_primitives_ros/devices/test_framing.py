"""The shared framing: frames survive a stream split anywhere and datagrams; what is corrupt is counted once.

The maze board's own bytes are pinned in test_board_protocol; here the generic layer, with the test
protocol's sequenced header and variable payloads.
"""

from __future__ import annotations

import struct

import pytest
from hypothesis import given
from hypothesis import strategies as st

from lfo_primitives_ros.devices.framing import FrameDecoder, FrameFormat, MessageType, SequenceCounter, crc16
from support.devices import ACK, DATA, PROTOCOL

messages = st.lists(st.tuples(st.sampled_from([DATA, ACK]), st.binary(max_size=300)), max_size=12)


def _stream(frames: list[tuple[int, bytes]]) -> list[bytes]:
    return [PROTOCOL.encode(kind, payload, seq) for seq, (kind, payload) in enumerate(frames)]


def test_the_header_is_magic_version_sequence_type_length() -> None:
    frame = PROTOCOL.encode(DATA, b'\x01\x02\x03', seq=0x1234)
    assert frame[:9] == b'LF\x01\x34\x12\x10\x03\x00\x01'
    assert struct.unpack('<H', frame[-2:])[0] == crc16(frame[2:-2])  # over everything after the magic
    assert len(frame) == PROTOCOL.overhead + 3


@given(messages, st.integers(1, 50))
def test_frames_round_trip_however_a_stream_is_split(frames: list[tuple[int, bytes]], chunk: int) -> None:
    stream = b''.join(_stream(frames))
    decoder = FrameDecoder(PROTOCOL)
    decoded = []
    for i in range(0, len(stream), chunk):
        decoded += decoder.feed(stream[i:i + chunk])
    assert decoded == frames
    assert (decoder.dropped, decoder.sequence.lost) == (0, 0)


@given(messages, st.integers(1, 4))
def test_frames_round_trip_in_datagrams_of_one_or_more(frames: list[tuple[int, bytes]], per_datagram: int) -> None:
    encoded = _stream(frames)
    decoder = FrameDecoder(PROTOCOL, datagrams=True)
    decoded = []
    for i in range(0, len(encoded), per_datagram):
        decoded += decoder.feed(b''.join(encoded[i:i + per_datagram]))
    assert decoded == frames
    assert decoder.dropped == 0


@pytest.mark.parametrize(('damage', 'crc_error'), [
    (lambda frame: frame[:-1], False),                                    # truncated
    (lambda frame: frame[:9] + bytes([frame[9] ^ 0x80]) + frame[10:], True),  # a payload bit flipped
    (lambda frame: frame[:2] + b'\x02' + frame[3:], False),               # another protocol version
    (lambda frame: frame[:5] + b'\x7f' + frame[6:], False),               # an unknown type
    (lambda frame: b'xx' + frame, False),                                 # garbage before the magic
])
def test_a_bad_datagram_is_one_rejection_and_the_next_one_decodes(damage, crc_error: bool) -> None:
    good = PROTOCOL.encode(DATA, b'payload', seq=1)
    decoder = FrameDecoder(PROTOCOL, datagrams=True)
    assert decoder.feed(damage(PROTOCOL.encode(DATA, b'payload', seq=0))) == []
    assert (decoder.dropped, decoder.crc_errors) == (1, int(crc_error))
    assert decoder.feed(good) == [(DATA, b'payload')]
    assert decoder.feed(b'') == []  # an empty datagram (a link saying hello) is nothing at all
    assert decoder.dropped == 1


def test_a_stream_resynchronises_after_garbage_and_counts_it() -> None:
    decoder = FrameDecoder(PROTOCOL)
    first, second = PROTOCOL.encode(DATA, b'one', 0), PROTOCOL.encode(ACK, b'two', 1)
    corrupt = bytearray(PROTOCOL.encode(DATA, b'lost', 2))
    corrupt[-1] ^= 1
    third = PROTOCOL.encode(DATA, b'three', 3)
    assert decoder.feed(b'\x00LLF' + first + b'noise' + second + bytes(corrupt) + third) == \
        [(DATA, b'one'), (ACK, b'two'), (DATA, b'three')]
    assert decoder.crc_errors == 1 and decoder.dropped >= 3
    assert decoder.sequence.lost == 1


def test_after_a_reset_neither_old_bytes_nor_the_old_count_matter() -> None:
    decoder = FrameDecoder(PROTOCOL)
    decoder.feed(PROTOCOL.encode(DATA, b'a', 0))
    decoder.feed(PROTOCOL.encode(DATA, b'half a frame', 1)[:7])
    decoder.reset()  # the link was reopened; the device counted on meanwhile
    assert decoder.feed(PROTOCOL.encode(DATA, b'b', 500)) == [(DATA, b'b')]
    assert (decoder.sequence.lost, decoder.dropped) == (0, 0)


@pytest.mark.parametrize(('numbers', 'lost', 'late', 'repeated'), [
    ([65533, 65534, 65535, 0, 1], 0, 0, 0),           # the count wraps
    ([65534, 1], 2, 0, 0),                            # losses across the wrap
    ([1, 2, 5, 3, 4, 6], 0, 2, 0),                    # reordered: late, not lost
    ([1, 2, 2, 3, 1], 0, 0, 2),                       # repeated
    ([0, 100], 99, 0, 0),                             # a gap longer than the window
    ([5000, 5001, 3, 4, 5], 0, 0, 0),                 # far behind: the sender restarted
    ([10, 9, 8], 0, 0, 2),                            # before the first: never counted lost, so not late
])
def test_the_sequence_counter(numbers: list[int], lost: int, late: int, repeated: int) -> None:
    counter = SequenceCounter()
    for number in numbers:
        counter.observe(number)
    assert (counter.lost, counter.late, counter.repeated) == (lost, late, repeated)


def test_a_format_refuses_what_it_cannot_frame() -> None:
    with pytest.raises(ValueError, match='not part of this format'):
        PROTOCOL.encode(0x7F, b'')
    fixed = FrameFormat(magic=b'\xaa', version=3, messages=[MessageType(1, 4, lambda b, o, n: bytes(b[o:o + n]))])
    with pytest.raises(ValueError, match='takes 4'):
        fixed.encode(1, b'abc')
    with pytest.raises(ValueError, match='does not fit'):
        FrameFormat(magic=b'\xaa', version=1, messages=[MessageType(1, 300, lambda b, o, n: b'')])
