"""The motor board protocol: frames survive the trip, and line noise never yields a wrong value."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from lfo_primitives_ros.maze.board_protocol import (
    BoardCommand,
    BoardStatus,
    BoardZero,
    FrameDecoder,
    StatusFlags,
    crc16,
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


@given(st.lists(st.one_of(statuses, commands, st.just(BoardZero())), max_size=20), st.integers(1, 40))
def test_frames_round_trip_however_the_stream_is_split(frames: list, chunk: int) -> None:
    stream = b''.join(_encode(f) for f in frames)
    decoder = FrameDecoder()
    decoded = []
    for i in range(0, len(stream), chunk):
        decoded += decoder.feed(stream[i:i + chunk])
    assert decoded == frames
    assert decoder.dropped == 0


@settings(max_examples=300)
@given(st.lists(statuses, min_size=1, max_size=10), st.data())
def test_corruption_loses_frames_but_never_invents_one(frames: list, data: st.DataObject) -> None:
    stream = bytearray(b''.join(encode_status(f) for f in frames))
    for _ in range(data.draw(st.integers(1, 5))):
        position = data.draw(st.integers(0, len(stream) - 1))
        stream[position] ^= data.draw(st.integers(1, 255))
    decoded = FrameDecoder().feed(bytes(stream))
    assert all(frame in frames for frame in decoded)


def test_garbage_between_frames_is_skipped() -> None:
    status = BoardStatus(1, 2, StatusFlags.ZEROED, 3, 4, 5, 6, 0.0, 0.0)
    decoder = FrameDecoder()
    frames = decoder.feed(b'\x00\xa5\xa5\x5a\xff' + encode_status(status) + b'noise' + encode_zero())
    assert frames == [status, BoardZero()]
    assert decoder.dropped >= 1


def test_efforts_are_clamped_to_full_scale_and_non_finite_ones_are_none() -> None:
    [command] = FrameDecoder().feed(encode_command(BoardCommand(0, True, 5.0, -3.0)))
    assert (command.effort_x, command.effort_y) == (1.0, -1.0)
    [command] = FrameDecoder().feed(encode_command(BoardCommand(0, True, float('nan'), -float('inf'))))
    assert (command.effort_x, command.effort_y) == (0.0, 0.0)
