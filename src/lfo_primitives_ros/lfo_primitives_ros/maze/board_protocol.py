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


_LENGTHS = {FrameType.COMMAND: _COMMAND.size, FrameType.ZERO: 0, FrameType.STATUS: _STATUS.size}


class StatusFlags(enum.IntFlag):
    MOTORS_ENABLED = 1
    WATCHDOG = 2
    FAULT = 4
    ZEROED = 8


@dataclass(frozen=True, slots=True)
class BoardCommand:
    answers: int
    enable: bool
    effort_x: float
    effort_y: float


@dataclass(frozen=True, slots=True)
class BoardZero:
    pass


@dataclass(frozen=True, slots=True)
class BoardStatus:
    seq: int
    time_us: int
    flags: StatusFlags
    motor_x: int
    motor_y: int
    knob_x: int
    knob_y: int
    level_x: float
    level_y: float


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE: the standard library's crc_hqx from 0xFFFF (C speed, 240 frames/s)."""
    return binascii.crc_hqx(data, 0xFFFF)


def _frame(kind: FrameType, payload: bytes) -> bytes:
    body = _HEADER.pack(PROTOCOL_VERSION, kind, len(payload)) + payload
    return SYNC + body + _CRC.pack(crc16(body))


def _effort(value: float) -> int:
    """Effort on the wire, clamped to full scale; a non-finite effort is none at all."""
    if not math.isfinite(value):
        return 0
    return max(-EFFORT_SCALE, min(EFFORT_SCALE, round(value * EFFORT_SCALE)))


def encode_command(command: BoardCommand) -> bytes:
    return _frame(FrameType.COMMAND, _COMMAND.pack(command.answers & 0xFFFF, int(command.enable),
                                                   _effort(command.effort_x), _effort(command.effort_y)))


def encode_zero() -> bytes:
    return _frame(FrameType.ZERO, b'')


def _level(value: float) -> int:
    return max(-32768, min(32767, round(value / LEVEL_UNIT_RAD)))


def encode_status(status: BoardStatus) -> bytes:
    return _frame(FrameType.STATUS, _STATUS.pack(
        status.seq & 0xFFFF, status.time_us & 0xFFFFFFFF, int(status.flags), status.motor_x, status.motor_y,
        status.knob_x, status.knob_y, _level(status.level_x), _level(status.level_y)))


Frame = BoardCommand | BoardZero | BoardStatus


class FrameDecoder:
    """Turns a byte stream into frames, dropping and counting whatever is corrupt."""

    def __init__(self) -> None:
        self._buffer = bytearray()
        self.dropped = 0
        """Frames or stray bytes discarded: bad CRC, unknown type or version, wrong length."""

    def feed(self, data: bytes) -> list[Frame]:
        buffer = self._buffer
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
            body = bytes(buffer[2:5 + length])
            (crc,) = _CRC.unpack_from(buffer, 5 + length)
            frame = self._parse(version, kind, length, body, crc)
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

    @staticmethod
    def _parse(version: int, kind: int, length: int, body: bytes, crc: int) -> Frame | None:
        if crc16(body) != crc or version != PROTOCOL_VERSION:
            return None
        try:
            frame_type = FrameType(kind)
        except ValueError:
            return None
        if _LENGTHS[frame_type] != length:
            return None
        payload = body[3:]
        if frame_type is FrameType.STATUS:
            seq, time_us, flags, mx, my, kx, ky, lx, ly = _STATUS.unpack(payload)
            return BoardStatus(seq, time_us, StatusFlags(flags & 0x0F), mx, my, kx, ky, lx * LEVEL_UNIT_RAD, ly * LEVEL_UNIT_RAD)
        if frame_type is FrameType.COMMAND:
            answers, flags, ex, ey = _COMMAND.unpack(payload)
            return BoardCommand(answers, bool(flags & 1), ex / EFFORT_SCALE, ey / EFFORT_SCALE)
        return BoardZero()
