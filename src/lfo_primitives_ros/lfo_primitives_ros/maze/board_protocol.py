"""The maze motor board's protocol, version 1, on its serial line (or any device link).

The board drives the two tilt motors and reads the motor encoders, the two knob encoders and the
two-axis level sensor. The host (``maze_driver``) sends commands; the board sends a status frame
at its fixed rate (240 Hz) whether or not it is commanded. Every frame is::

    0xA5 0x5A | version (u8) | type (u8) | length (u8) | payload (length bytes) | CRC-16 (u16 LE)

This is a frame format of :mod:`lfo_primitives_ros.devices.framing` (magic 0xA5 0x5A, no
sequence number in the header, a one-byte length): the CRC (CRC-16/CCITT-FALSE over version, type,
length and payload), the resynchronisation after corruption and the counting of lost STATUS frames
(by their ``seq``) are that module's. All multi-byte fields are little-endian.

Host to board:
    COMMAND (0x01): answers (u16, the seq of the status being answered), flags (u8: bit 0 motors
        enabled), effort_x, effort_y (i16, 1/10000 of full motor effort, clamped to +-10000).
        The board stops both motors if no COMMAND arrives for 50 ms.
    ZERO (0x02): no payload. Sets both motor encoder counts to 0 at the current position; sent
        once the board is level.

Board to host:
    STATUS (0x81): seq (u16, wraps), time_us (u32, board clock), flags (u8: bit 0 motors enabled,
        bit 1 watchdog stopped the motors, bit 2 motor fault, bit 3 encoders zeroed since power-up),
        motor_x, motor_y, knob_x, knob_y (i32 encoder counts), level_x, level_y (i16, 1e-5 rad).
"""

from __future__ import annotations

import enum
import math
import struct
from dataclasses import dataclass
from typing import NamedTuple

from lfo_primitives_ros.devices.framing import Buffer, FrameFormat, MessageType

__all__ = [
    'BOARD_FORMAT',
    'EFFORT_SCALE',
    'LEVEL_UNIT_RAD',
    'PROTOCOL_VERSION',
    'BoardCommand',
    'BoardStatus',
    'BoardZero',
    'Frame',
    'FrameType',
    'StatusFlags',
    'encode_command',
    'encode_status',
    'encode_zero',
    'status_flags',
]

PROTOCOL_VERSION = 1
EFFORT_SCALE = 10000
LEVEL_UNIT_RAD = 1e-5
_COMMAND = struct.Struct('<HBhh')
_STATUS = struct.Struct('<HIBiiiihh')


class FrameType(enum.IntEnum):
    COMMAND = 0x01
    ZERO = 0x02
    STATUS = 0x81


class StatusFlags(enum.IntFlag):
    MOTORS_ENABLED = 1
    WATCHDOG = 2
    FAULT = 4
    ZEROED = 8


_FLAGS = tuple(StatusFlags(value) for value in range(16))


def status_flags(value: int) -> StatusFlags:
    """The flags of a status byte's defined bits, looked up rather than built by the enum machinery.

    Building an IntFlag costs about a microsecond, and every board period makes one on each side
    of the link; the sixteen possible values are made once here.
    """
    return _FLAGS[value & 0x0F]


# Frames are named tuples rather than frozen dataclasses: one of each is built and taken apart
# every board period on each side of the link, and a frozen dataclass's __init__ costs several
# times a tuple's. They are immutable, compare by value and hash all the same.
class BoardCommand(NamedTuple):
    answers: int
    enable: bool
    effort_x: float
    effort_y: float


@dataclass(frozen=True, slots=True)
class BoardZero:
    pass


class BoardStatus(NamedTuple):
    seq: int
    time_us: int
    flags: StatusFlags
    motor_x: int
    motor_y: int
    knob_x: int
    knob_y: int
    level_x: float
    level_y: float


def _parse_status(buffer: Buffer, offset: int, length: int) -> BoardStatus:
    seq, time_us, flags, mx, my, kx, ky, lx, ly = _STATUS.unpack_from(buffer, offset)
    return BoardStatus(seq, time_us, _FLAGS[flags & 0x0F], mx, my, kx, ky, lx * LEVEL_UNIT_RAD, ly * LEVEL_UNIT_RAD)


def _parse_command(buffer: Buffer, offset: int, length: int) -> BoardCommand:
    answers, flags, ex, ey = _COMMAND.unpack_from(buffer, offset)
    return BoardCommand(answers, bool(flags & 1), ex / EFFORT_SCALE, ey / EFFORT_SCALE)


def _parse_zero(buffer: Buffer, offset: int, length: int) -> BoardZero:
    return BoardZero()


Frame = BoardCommand | BoardZero | BoardStatus

BOARD_FORMAT: FrameFormat[Frame] = FrameFormat(magic=b'\xa5\x5a', version=PROTOCOL_VERSION, messages=(
    MessageType(FrameType.COMMAND, _COMMAND.size, _parse_command),
    MessageType(FrameType.ZERO, 0, _parse_zero),
    MessageType(FrameType.STATUS, _STATUS.size, _parse_status, sequence_at=0),
))
"""The board's frames, both ways; a decoder of it counts STATUS frames lost by their ``seq``."""

_COMMAND_BODY = BOARD_FORMAT.body(_COMMAND)
_STATUS_BODY = BOARD_FORMAT.body(_STATUS)
_COMMAND_HEADER = (PROTOCOL_VERSION, int(FrameType.COMMAND), _COMMAND.size)
_STATUS_HEADER = (PROTOCOL_VERSION, int(FrameType.STATUS), _STATUS.size)
_ZERO_FRAME = BOARD_FORMAT.encode(FrameType.ZERO)


def _effort(value: float) -> int:
    """Effort on the wire, clamped to full scale; a non-finite effort is none at all."""
    if not math.isfinite(value):
        return 0
    counts = round(value * EFFORT_SCALE)
    return -EFFORT_SCALE if counts < -EFFORT_SCALE else (EFFORT_SCALE if counts > EFFORT_SCALE else counts)


def encode_command(command: BoardCommand) -> bytes:
    answers, enable, effort_x, effort_y = command
    return BOARD_FORMAT.frame(_COMMAND_BODY.pack(*_COMMAND_HEADER, answers & 0xFFFF, int(enable), _effort(effort_x),
                                                 _effort(effort_y)))


def encode_zero() -> bytes:
    return _ZERO_FRAME


def _level(value: float) -> int:
    units = round(value / LEVEL_UNIT_RAD)
    return -32768 if units < -32768 else (32767 if units > 32767 else units)


def encode_status(status: BoardStatus) -> bytes:
    seq, time_us, flags, motor_x, motor_y, knob_x, knob_y, level_x, level_y = status
    return BOARD_FORMAT.frame(_STATUS_BODY.pack(
        *_STATUS_HEADER, seq & 0xFFFF, time_us & 0xFFFFFFFF, int(flags),
        motor_x, motor_y, knob_x, knob_y, _level(level_x), _level(level_y)))
