"""The motor board protocol: frames survive the trip; corruption is refused as far as the CRC can tell."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lfo_primitives_ros.devices.framing import FrameDecoder, crc16
from lfo_primitives_ros.maze.board_protocol import (
    BOARD_FORMAT,
    BoardCommand,
    BoardStatus,
    BoardZero,
    StatusFlags,
    encode_command,
    encode_status,
    encode_zero,
)

i32 = st.integers(-(2**31), 2**31 - 1)
statuses = st.builds(
    BoardStatus, seq=st.integers(0, 0xFFFF), time_us=st.integers(0, 2**32 - 1),
    flags=st.sampled_from(list(StatusFlags)) | st.just(StatusFlags(0)), motor_x=i32, motor_y=i32, knob_x=i32,
    knob_y=i32, level_x=st.integers(-32768, 32767).map(lambda n: n * 1e-5),
    level_y=st.integers(-32768, 32767).map(lambda n: n * 1e-5),
)
commands = st.builds(BoardCommand, answers=st.integers(0, 0xFFFF), enable=st.booleans(),
                     effort_x=st.integers(-10000, 10000).map(lambda n: n / 10000),
                     effort_y=st.integers(-10000, 10000).map(lambda n: n / 10000))


def _encode(frame) -> bytes:
    if isinstance(frame, BoardStatus):
        return encode_status(frame)
    if isinstance(frame, BoardCommand):
        return encode_command(frame)
    return encode_zero()


def test_crc_is_ccitt_false() -> None:
    assert crc16(b'123456789') == 0x29B1


def test_the_bytes_on_the_wire_are_the_boards() -> None:
    """What a real board and the simulator speak, byte for byte: a change here breaks every board."""
    status = BoardStatus(0xBEEF, 123456, StatusFlags.ZEROED | StatusFlags.MOTORS_ENABLED, 10, -20, 30, -40, 0.001, -0.002)
    assert encode_status(status).hex(' ') == ('a5 5a 01 81 1b ef be 40 e2 01 00 09 0a 00 00 00 ec ff ff ff 1e 00 00 00 '
                                              'd8 ff ff ff 64 00 38 ff 25 c6')
    assert encode_command(BoardCommand(0xBEEF, True, 0.25, -0.5)).hex(' ') == 'a5 5a 01 01 07 ef be 01 c4 09 78 ec 85 bb'
    assert encode_zero().hex(' ') == 'a5 5a 01 02 00 ce 9d'


@given(st.lists(st.one_of(statuses, commands, st.just(BoardZero())), max_size=20), st.integers(1, 40))
def test_frames_round_trip_however_the_stream_is_split(frames: list, chunk: int) -> None:
    stream = b''.join(_encode(f) for f in frames)
    decoder = FrameDecoder(BOARD_FORMAT)
    decoded = []
    for i in range(0, len(stream), chunk):
        decoded += decoder.feed(stream[i:i + chunk])
    assert decoded == frames
    assert decoder.dropped == 0


@settings(max_examples=300)
@given(st.lists(statuses, min_size=1, max_size=10), st.data())
def test_a_burst_of_up_to_16_bits_loses_the_frame_but_never_invents_one(frames: list, data: st.DataObject) -> None:
    stream = bytearray(b''.join(encode_status(f) for f in frames))
    frame_size = len(stream) // len(frames)
    hit = data.draw(st.integers(0, len(frames) - 1))
    start = hit * frame_size + data.draw(st.integers(5, frame_size - 2))  # within payload and CRC
    stream[start] ^= data.draw(st.integers(1, 255))
    stream[start + 1] ^= data.draw(st.integers(0, 255))
    decoded = FrameDecoder(BOARD_FORMAT).feed(bytes(stream))
    assert frames[hit] not in decoded or frames.count(frames[hit]) > 1
    assert all(frame in frames for frame in decoded)


def test_random_corruption_slips_through_at_most_as_often_as_a_16_bit_crc_allows() -> None:
    rng = np.random.default_rng(0)  # fixed: the figure is a measurement, not a dice roll per run
    frame = encode_status(BoardStatus(7, 123456, StatusFlags.ZEROED, 10, -20, 30, -40, 0.001, -0.002))
    invented = 0
    trials = 100_000
    for _ in range(trials):
        corrupted = bytearray(frame)
        for position in rng.choice(len(frame), size=3, replace=False):
            corrupted[position] ^= int(rng.integers(1, 256))
        invented += sum(1 for f in FrameDecoder(BOARD_FORMAT).feed(bytes(corrupted)) if encode_status(f) != frame)
    assert invented <= 10 * trials / 65536  # about 1.5 expected


def test_garbage_between_frames_is_skipped() -> None:
    status = BoardStatus(1, 2, StatusFlags.ZEROED, 3, 4, 5, 6, 0.0, 0.0)
    decoder = FrameDecoder(BOARD_FORMAT)
    frames = decoder.feed(b'\x00\xa5\xa5\x5a\xff' + encode_status(status) + b'noise' + encode_zero())
    assert frames == [status, BoardZero()]
    assert decoder.dropped >= 1


def test_efforts_are_clamped_to_full_scale_and_non_finite_ones_are_none() -> None:
    [command] = FrameDecoder(BOARD_FORMAT).feed(encode_command(BoardCommand(0, True, 5.0, -3.0)))
    assert (command.effort_x, command.effort_y) == (1.0, -1.0)
    [command] = FrameDecoder(BOARD_FORMAT).feed(encode_command(BoardCommand(0, True, float('nan'), -float('inf'))))
    assert (command.effort_x, command.effort_y) == (0.0, 0.0)
