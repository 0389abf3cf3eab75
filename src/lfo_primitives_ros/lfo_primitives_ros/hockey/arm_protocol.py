"""The humanoid joint controller's protocol, version 1, over UDP (or any device link).

The joint controller (the humanoid's servo computer) runs the joints' servo loops and reads their
encoders. It sends a STATE datagram every 2 ms (500 Hz, its own clock) once a host has spoken to it,
and the host (``arm_driver``) answers each with one SETPOINTS datagram. The controller's watchdog
holds every joint where it is (position servo on the measured position, velocity zero) when no
SETPOINTS frame has arrived for 20 ms, and when the host asks it to (enable cleared): a lost or
silent host never leaves a joint moving. Every datagram is one frame::

    0x48 0x4A ('HJ') | version (u8) | seq (u16) | type (u8) | length (u8) | payload | CRC-16 (u16 LE)

This is a frame format of :mod:`lfo_primitives_ros.devices.framing` (sequenced header, one-byte
length): the CRC (CRC-16/CCITT-FALSE over version to payload), the rejection of corrupt or foreign
datagrams and the counting of lost, late and repeated frames by ``seq`` (each side numbers its own
frames) are that module's. All fields are little-endian; joint values are float32 in the order of
:data:`JOINTS` (the model's configuration order: head_pan, head_tilt, then the right arm shoulder
to wrist), in rad and rad/s.

Host to controller:
    SETPOINTS (0x01): answers (u32, the time_us of the STATE answered), flags (u8: bit 0 enable: track
        the set-points; clear: hold), position[9] (f32), velocity[9] (f32). A frame with a
        non-finite value is refused (and counted) by the controller, which keeps its last set-points.

Controller to host:
    STATE (0x81): time_us (u32, controller clock), answered (u32, the ``answers`` of the last
        SETPOINTS applied: its round trip), flags (u8: bit 0 tracking set-points, bit 1 holding, bit 2 the watchdog
        tripped (no SETPOINTS for 20 ms; cleared by the next one), bit 3 fault: a servo fault, the
        joints are held), position[9] (f32), velocity[9] (f32) measured.
"""

from __future__ import annotations

import enum
import struct
from typing import NamedTuple

from lfo_primitives_ros.devices.framing import Buffer, FrameFormat, MessageType

__all__ = [
    'ARM_FORMAT',
    'JOINTS',
    'PROTOCOL_VERSION',
    'STATE_PERIOD_S',
    'WATCHDOG_S',
    'ControllerFlags',
    'ControllerState',
    'Frame',
    'FrameType',
    'JointSetpoints',
    'encode_setpoints',
    'encode_state',
]

PROTOCOL_VERSION = 1
STATE_PERIOD_S = 0.002
"""The controller's STATE rate: 500 Hz."""
WATCHDOG_S = 0.02
"""No SETPOINTS for this long and the controller holds the arm."""
JOINTS: tuple[str, ...] = ('head_pan', 'head_tilt', 'r_shoulder_pitch', 'r_shoulder_roll', 'r_shoulder_yaw', 'r_elbow',
                           'r_wrist_yaw', 'r_wrist_pitch', 'r_wrist_roll')
"""The joints of every frame, in this order (the humanoid model's configuration order)."""
_N = len(JOINTS)
_SETPOINTS = struct.Struct(f'<IB{_N}f{_N}f')
_STATE = struct.Struct(f'<IIB{_N}f{_N}f')


class FrameType(enum.IntEnum):
    SETPOINTS = 0x01
    STATE = 0x81


class ControllerFlags(enum.IntFlag):
    TRACKING = 1
    HOLDING = 2
    WATCHDOG = 4
    FAULT = 8


class JointSetpoints(NamedTuple):
    answers: int
    enable: bool
    position: tuple[float, ...]
    velocity: tuple[float, ...]


class ControllerState(NamedTuple):
    time_us: int
    answered: int
    flags: ControllerFlags
    position: tuple[float, ...]
    velocity: tuple[float, ...]


def _parse_setpoints(buffer: Buffer, offset: int, length: int) -> JointSetpoints:
    fields = _SETPOINTS.unpack_from(buffer, offset)
    return JointSetpoints(fields[0], bool(fields[1] & 1), fields[2:2 + _N], fields[2 + _N:])


def _parse_state(buffer: Buffer, offset: int, length: int) -> ControllerState:
    fields = _STATE.unpack_from(buffer, offset)
    return ControllerState(fields[0], fields[1], ControllerFlags(fields[2] & 0x0F), fields[3:3 + _N], fields[3 + _N:])


Frame = JointSetpoints | ControllerState

ARM_FORMAT: FrameFormat[Frame] = FrameFormat(magic=b'HJ', version=PROTOCOL_VERSION, sequenced=True, messages=(
    MessageType(FrameType.SETPOINTS, _SETPOINTS.size, _parse_setpoints),
    MessageType(FrameType.STATE, _STATE.size, _parse_state),
))
"""Both directions' frames; each side's decoder counts the other's frames lost by the header's seq."""

_SETPOINTS_BODY = ARM_FORMAT.body(_SETPOINTS)
_STATE_BODY = ARM_FORMAT.body(_STATE)


def _joints(values: tuple[float, ...] | list[float], what: str) -> tuple[float, ...]:
    if len(values) != _N:
        raise ValueError(f'{what}: {len(values)} values for the {_N} joints')
    return tuple(values)


def encode_setpoints(setpoints: JointSetpoints, seq: int) -> bytes:
    """A SETPOINTS frame; ``seq`` numbers the host's frames."""
    answers, enable, position, velocity = setpoints
    return ARM_FORMAT.frame(_SETPOINTS_BODY.pack(
        PROTOCOL_VERSION, seq & 0xFFFF, int(FrameType.SETPOINTS), _SETPOINTS.size, answers & 0xFFFFFFFF, int(enable),
        *_joints(position, 'set-point positions'), *_joints(velocity, 'set-point velocities')))


def encode_state(state: ControllerState, seq: int) -> bytes:
    """A STATE frame; ``seq`` numbers the controller's frames."""
    time_us, answered, flags, position, velocity = state
    return ARM_FORMAT.frame(_STATE_BODY.pack(
        PROTOCOL_VERSION, seq & 0xFFFF, int(FrameType.STATE), _STATE.size, time_us & 0xFFFFFFFF, answered & 0xFFFFFFFF,
        int(flags), *_joints(position, 'positions'), *_joints(velocity, 'velocities')))
