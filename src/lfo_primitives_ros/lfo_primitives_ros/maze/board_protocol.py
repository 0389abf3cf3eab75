"""The maze motor board's serial protocol, version 1.

The board drives the two tilt motors and reads the motor encoders, the two knob encoders and the
two-axis level sensor. The host (``maze_driver``) sends commands; the board sends a status frame
at its fixed rate (240 Hz) whether or not it is commanded. Every frame is::

    0xA5 0x5A | version (u8) | type (u8) | length (u8) | payload (length bytes) | CRC-16 (u16 LE)

The CRC is CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF) over version, type, length and
payload. All multi-byte fields are little-endian. A receiver scans for the sync bytes, drops any
frame with a bad CRC, an unknown type, another version or the wrong length, and resynchronises on
the next sync bytes. The CRC catches every error burst of up to 16 bits and every odd number of
flipped bits; other corruption slips through about once in 65,536 corrupted frames, which is why the
driver still bounds what any frame can make the motors do.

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

import binascii
import enum
import math
import struct
from dataclasses import dataclass
from typing import NamedTuple

__all__ = [
    'EFFORT_SCALE',
    'LEVEL_UNIT_RAD',
    'PROTOCOL_VERSION',
    'BoardCommand',
    'BoardStatus',
    'BoardZero',
    'FrameDecoder',
    'FrameType',
    'StatusFlags',
    'crc16',
    'encode_command',
    'encode_status',
    'encode_zero',
    'status_flags',
]

PROTOCOL_VERSION = 1
SYNC = b'\xa5\x5a'
EFFORT_SCALE = 10000
LEVEL_UNIT_RAD = 1e-5
_HEADER = struct.Struct('<BBB')
_CRC = struct.Struct('<H')
_COMMAND = struct.Struct('<HBhh')
_STATUS = struct.Struct('<HIBiiiihh')
_MAX_BUFFER = 4096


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


def crc16(data: bytes | bytearray) -> int:
    """CRC-16/CCITT-FALSE: the standard library's crc_hqx from 0xFFFF (C speed, 240 frames/s)."""
    return binascii.crc_hqx(data, 0xFFFF)


def _body(payload: struct.Struct) -> struct.Struct:
    """One struct for version, type, length and payload, so a frame's body is packed in one call."""
    return struct.Struct(_HEADER.format + payload.format.lstrip('<'))


_COMMAND_BODY = _body(_COMMAND)
_STATUS_BODY = _body(_STATUS)
_COMMAND_HEADER = (PROTOCOL_VERSION, int(FrameType.COMMAND), _COMMAND.size)
_STATUS_HEADER = (PROTOCOL_VERSION, int(FrameType.STATUS), _STATUS.size)


def _frame(body: bytes) -> bytes:
    return SYNC + body + _CRC.pack(crc16(body))


_ZERO_FRAME = _frame(_HEADER.pack(PROTOCOL_VERSION, FrameType.ZERO, 0))


def _effort(value: float) -> int:
    """Effort on the wire, clamped to full scale; a non-finite effort is none at all."""
    if not math.isfinite(value):
        return 0
    counts = round(value * EFFORT_SCALE)
    return -EFFORT_SCALE if counts < -EFFORT_SCALE else (EFFORT_SCALE if counts > EFFORT_SCALE else counts)


def encode_command(command: BoardCommand) -> bytes:
    answers, enable, effort_x, effort_y = command
    return _frame(_COMMAND_BODY.pack(*_COMMAND_HEADER, answers & 0xFFFF, int(enable), _effort(effort_x),
                                     _effort(effort_y)))


def encode_zero() -> bytes:
    return _ZERO_FRAME


def _level(value: float) -> int:
    units = round(value / LEVEL_UNIT_RAD)
    return -32768 if units < -32768 else (32767 if units > 32767 else units)


def encode_status(status: BoardStatus) -> bytes:
    seq, time_us, flags, motor_x, motor_y, knob_x, knob_y, level_x, level_y = status
    return _frame(_STATUS_BODY.pack(
        *_STATUS_HEADER, seq & 0xFFFF, time_us & 0xFFFFFFFF, int(flags),
        motor_x, motor_y, knob_x, knob_y, _level(level_x), _level(level_y)))


def _parse_status(buffer: bytes | bytearray) -> BoardStatus:
    seq, time_us, flags, mx, my, kx, ky, lx, ly = _STATUS.unpack_from(buffer, 5)
    return BoardStatus(seq, time_us, _FLAGS[flags & 0x0F], mx, my, kx, ky, lx * LEVEL_UNIT_RAD, ly * LEVEL_UNIT_RAD)


def _parse_command(buffer: bytes | bytearray) -> BoardCommand:
    answers, flags, ex, ey = _COMMAND.unpack_from(buffer, 5)
    return BoardCommand(answers, bool(flags & 1), ex / EFFORT_SCALE, ey / EFFORT_SCALE)


def _parse_zero(buffer: bytes | bytearray) -> BoardZero:
    return BoardZero()


Frame = BoardCommand | BoardZero | BoardStatus


class FrameDecoder:
    """Turns a byte stream into frames, dropping and counting whatever is corrupt."""

    def __init__(self) -> None:
        self._buffer = bytearray()
        self.dropped = 0
        """Frames or stray bytes discarded: bad CRC, unknown type or version, wrong length."""

    def feed(self, data: bytes) -> list[Frame]:
        buffer = self._buffer
        if not buffer and len(data) > 6 and data[:2] == SYNC and len(data) == data[4] + 7:
            # Exactly one frame, as a link mostly delivers them: if it is sound, the scan below
            # would return it and leave the buffer empty, so skip the buffer.
            frame = _parse(data, data[2], data[3], data[4])
            if frame is not None:
                return [frame]
        buffer += data
        frames: list[Frame] = []
        while True:
            start = buffer.find(SYNC)
            if start < 0:
                if len(buffer) > 1:
                    self.dropped += 1
                    del buffer[:-1]  # a lone 0xA5 may be the first sync byte of the next frame
                break
            if start > 0:
                self.dropped += 1
                del buffer[:start]
            if len(buffer) < 5:
                break
            version, kind, length = _HEADER.unpack_from(buffer, 2)
            end = 5 + length + 2
            if len(buffer) < end:
                if length > 64:  # no frame is this long: the header is garbage
                    self.dropped += 1
                    del buffer[:2]
                    continue
                break
            frame = _parse(buffer, version, kind, length)
            if frame is None:
                self.dropped += 1
                del buffer[:2]
                continue
            frames.append(frame)
            del buffer[:end]
        if len(buffer) > _MAX_BUFFER:
            self.dropped += 1
            buffer.clear()
        return frames


_PARSERS = {FrameType.COMMAND: (_COMMAND.size, _parse_command), FrameType.ZERO: (0, _parse_zero),
            FrameType.STATUS: (_STATUS.size, _parse_status)}
"""Payload length and parser of every frame type, by type byte."""


def _parse(buffer: bytes | bytearray, version: int, kind: int, length: int) -> Frame | None:
    """The whole frame at the start of ``buffer``, or None if it is not one a receiver accepts."""
    expected, parse = _PARSERS.get(kind, (-1, None))
    if parse is None or expected != length or version != PROTOCOL_VERSION:
        return None
    (crc,) = _CRC.unpack_from(buffer, 5 + length)
    if crc16(buffer[2:5 + length]) != crc:
        return None
    return parse(buffer)
