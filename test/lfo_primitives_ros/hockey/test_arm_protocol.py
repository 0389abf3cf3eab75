"""The joint controller's protocol: frames survive the trip; corrupt and foreign datagrams are refused and counted."""

from __future__ import annotations

from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.hockey.arm_protocol import (
    ARM_FORMAT,
    ControllerFlags,
    ControllerState,
    JointSetpoints,
    encode_setpoints,
    encode_state,
)

POSITIONS = (0.5, -0.25, 0.125, 1.0, -1.5, -0.75, 0.0625, 0.25, -0.5)
VELOCITIES = tuple(-v for v in POSITIONS)


def test_setpoints_and_state_round_trip_with_sequence_numbers() -> None:
    decoder = FrameDecoder(ARM_FORMAT, datagrams=True)
    setpoints = JointSetpoints(123456, True, POSITIONS, VELOCITIES)
    state = ControllerState(987654, 123456, ControllerFlags.TRACKING | ControllerFlags.WATCHDOG, POSITIONS, VELOCITIES)
    assert decoder.feed(encode_setpoints(setpoints, 7)) == [setpoints]
    assert decoder.feed(encode_state(state, 8)) == [state]
    decoder.feed(encode_state(state, 11))
    assert decoder.sequence.lost == 2


def test_every_flipped_bit_is_refused_and_counted() -> None:
    frame = encode_setpoints(JointSetpoints(1, True, POSITIONS, VELOCITIES), 1)
    decoder = FrameDecoder(ARM_FORMAT, datagrams=True)
    for bit in range(len(frame) * 8):
        corrupt = bytearray(frame)
        corrupt[bit // 8] ^= 1 << (bit % 8)
        assert decoder.feed(bytes(corrupt)) == []
    assert decoder.dropped == len(frame) * 8


def test_truncated_and_wrong_length_frames_are_refused() -> None:
    frame = encode_state(ControllerState(1, 0, ControllerFlags.HOLDING, POSITIONS, VELOCITIES), 3)
    decoder = FrameDecoder(ARM_FORMAT, datagrams=True)
    assert decoder.feed(frame[:-1]) == []
    assert decoder.feed(frame[:20]) == []
    assert decoder.feed(b'garbage that is no frame at all') == []
    assert decoder.dropped == 3


def test_a_wrong_number_of_joints_cannot_be_encoded() -> None:
    try:
        encode_setpoints(JointSetpoints(1, True, POSITIONS[:7], VELOCITIES), 1)
    except ValueError as error:
        assert '7 values' in str(error)
    else:
        raise AssertionError('seven positions were encoded for nine joints')
