"""Frames on a device link: one layout, one CRC, one resynchronisation and one loss count for every device.

A device's protocol (the maze's motor board, the humanoid's joint controller) is a :class:`FrameFormat`:
its magic bytes, its version, whether its header numbers the frames, and its message types. Every
frame is, little-endian::

    magic | version (u8) | sequence (u16, if the format has one) | type (u8) | length (u8, or u16) | payload | CRC-16 (u16)

The CRC is CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF) over everything between the magic
and the CRC. It catches every error burst of up to 16 bits and every odd number of flipped bits;
other corruption slips through about once in 65,536 corrupted frames, which is why a driver still
bounds what any frame can make its motors do.

A receiver accepts a frame only if its version, type and length are the format's and its CRC holds.
On a byte stream (a serial line) :class:`FrameDecoder` scans for the magic and resynchronises on the
next one after anything corrupt; on datagrams (UDP) every datagram carries whole frames, and one that
does not decode is one rejected datagram. Either way what was thrown away is counted, and the frames'
sequence numbers (in the header, or for a format without one in a named field of a message's
payload) tell frames lost, late and repeated on the way (:class:`SequenceCounter`).
"""

from __future__ import annotations

import binascii
import struct
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Generic, TypeVar

__all__ = ['Buffer', 'FrameDecoder', 'FrameFormat', 'MessageType', 'SequenceCounter', 'crc16']

T = TypeVar('T')
Buffer = bytes | bytearray

_CRC = struct.Struct('<H')
_U16 = struct.Struct('<H')
_INCOMPLETE = -1
_BAD_HEADER = -2
_BAD_CRC = -3


def crc16(data: Buffer) -> int:
    """CRC-16/CCITT-FALSE: the standard library's crc_hqx from 0xFFFF (C speed, thousands of frames/s)."""
    return binascii.crc_hqx(data, 0xFFFF)


@dataclass(frozen=True, slots=True)
class MessageType(Generic[T]):
    code: int
    """The type byte."""
    size: int | None
    """Payload bytes; None for a payload of any length up to the format's longest."""
    parse: Callable[[Buffer, int, int], T]
    """The message from (frame buffer, offset of the payload in it, payload length); the CRC already holds."""
    sequence_at: int | None = None
    """For a format whose header has no sequence number: the offset in this message's payload of the
    u16 that numbers the sender's frames, so that losses are counted all the same."""


class FrameFormat(Generic[T]):
    """A device protocol's frames: header layout and message types, and the encoding helpers for them."""

    def __init__(self, *, magic: bytes, version: int, messages: Iterable[MessageType[T]], sequenced: bool = False,
                 wide_length: bool = False) -> None:
        if not magic:
            raise ValueError('a frame format needs magic bytes to resynchronise on')
        self.magic = magic
        self.version = version
        self.sequenced = sequenced
        self.header = struct.Struct('<B' + ('H' if sequenced else '') + 'B' + ('H' if wide_length else 'B'))
        """Version, [sequence,] type and length: the header after the magic."""
        self.payload_at = len(magic) + self.header.size
        self.overhead = self.payload_at + _CRC.size
        self.messages = {message.code: message for message in messages}
        longest = 0xFFFF if wide_length else 0xFF
        sizes = [message.size for message in self.messages.values()]
        self.max_payload: int = max((size if size is not None else longest for size in sizes), default=0)
        """The longest payload a receiver waits for: the longest fixed size, or anything a variable one may hold."""
        if self.max_payload > longest:
            raise ValueError(f'a payload of {self.max_payload} bytes does not fit the length field')

    def body(self, payload: struct.Struct) -> struct.Struct:
        """One struct for the header and a fixed payload, so an encoder packs a frame's body in one call."""
        return struct.Struct(self.header.format + payload.format.lstrip('<'))

    def frame(self, body: Buffer) -> bytes:
        """The whole frame around a packed body (header and payload)."""
        return self.magic + body + _CRC.pack(crc16(body))

    def encode(self, code: int, payload: bytes = b'', seq: int = 0) -> bytes:
        """A frame of any message type; ``seq`` goes into the header of a sequenced format."""
        message = self.messages.get(code)
        if message is None:
            raise ValueError(f'message type {code:#04x} is not part of this format')
        if (message.size is not None and len(payload) != message.size) or len(payload) > self.max_payload:
            raise ValueError(f'message type {code:#04x} takes {message.size} payload bytes, not {len(payload)}')
        fields = (self.version, seq & 0xFFFF, code, len(payload)) if self.sequenced else (self.version, code, len(payload))
        return self.frame(self.header.pack(*fields) + payload)


class SequenceCounter:
    """Frames lost, late and repeated, from the 16-bit numbers a sender counts its frames with.

    A number ahead of the highest so far (by less than half the range) is new, and the numbers it
    skipped are counted lost; one behind it within the last ``WINDOW`` that was counted lost is late
    (it arrived after all: it is no longer lost); one behind that was already seen is repeated. A
    number further behind means the sender counts afresh (it restarted), and counting starts from it.
    """

    WINDOW = 64
    _MASK = (1 << WINDOW) - 1

    def __init__(self) -> None:
        self.lost = 0
        self.late = 0
        self.repeated = 0
        self._highest = -1
        self._seen = 0
        """Bit i: number (highest - i) has arrived."""

    def restart(self) -> None:
        """A new link: the next number is taken as it comes, not as a gap after the last one."""
        self._highest = -1

    def observe(self, seq: int) -> None:
        highest = self._highest
        ahead = (seq - highest) & 0xFFFF
        if ahead == 1 and highest >= 0:  # the next one, as nearly every frame is
            self._seen = (self._seen << 1 | 1) & self._MASK
            self._highest = seq
        elif highest < 0 or (ahead >= 0x8000 and (highest - seq) & 0xFFFF >= self.WINDOW):
            # The first number (numbers before it are taken as seen: they were never counted lost).
            self._highest, self._seen = seq, self._MASK
        elif 0 < ahead < 0x8000:
            self.lost += ahead - 1
            self._seen = (self._seen << ahead | 1) & self._MASK if ahead < self.WINDOW else 1
            self._highest = seq
        else:
            bit = 1 << ((highest - seq) & 0xFFFF)
            if self._seen & bit:
                self.repeated += 1
            else:
                self._seen |= bit
                self.lost -= 1
                self.late += 1


class FrameDecoder(Generic[T]):
    """Turns what a link delivers into messages, dropping and counting whatever is corrupt.

    ``datagrams=False``: a byte stream, split anywhere. ``datagrams=True``: every :meth:`feed` is
    one datagram of whole frames; a frame never continues into the next one.
    """

    def __init__(self, frame_format: FrameFormat[T], *, datagrams: bool = False) -> None:
        self.format = frame_format
        self.sequence = SequenceCounter()
        self.dropped = 0
        """Frames, datagrams or stray bytes discarded: bad CRC, unknown type or version, wrong length."""
        self.crc_errors = 0
        """Of those, frames whose header was sound but whose CRC failed: corruption on the way."""
        self.feed: Callable[[Buffer], list[T]] = self._feed_datagram if datagrams else self._feed_stream
        """The messages of what the link delivered next (a datagram, or the next bytes of the stream)."""
        self._buffer = bytearray()
        self._magic_size = len(frame_format.magic)
        self._max_buffer = max(4096, 2 * (frame_format.overhead + frame_format.max_payload))
        # The format's fields as locals of the decoder: every frame of a 240 Hz link passes here.
        self._unpack_header = frame_format.header.unpack_from
        self._version, self._sequenced = frame_format.version, frame_format.sequenced
        self._payload_at, self._max_payload = frame_format.payload_at, frame_format.max_payload
        self._accepted = {code: (-1 if m.size is None else m.size, m.parse, -1 if m.sequence_at is None else m.sequence_at)
                          for code, m in frame_format.messages.items()}
        """By type byte: payload size (-1: any), parser, offset of the payload's sequence number (-1: none)."""

    def reset(self) -> None:
        """A link (re)opened: bytes left from before and the old sequence count mean nothing now."""
        self._buffer.clear()
        self.sequence.restart()

    def _reject(self, reason: int) -> None:
        self.dropped += 1
        if reason == _BAD_CRC:
            self.crc_errors += 1

    def _decode_at(self, buffer: Buffer, start: int) -> tuple[int, T] | int:
        """The frame whose magic is at ``start`` (its header is there): its end and message, or why not (< 0)."""
        header_at = start + self._magic_size
        fields = self._unpack_header(buffer, header_at)
        accepted = self._accepted.get(fields[-2])
        length = fields[-1]
        if accepted is None or fields[0] != self._version or length != (accepted[0] if accepted[0] >= 0 else length) \
                or length > self._max_payload:
            return _BAD_HEADER
        payload_at = start + self._payload_at
        crc_at = payload_at + length
        if len(buffer) < crc_at + 2:
            return _INCOMPLETE
        if binascii.crc_hqx(buffer[header_at:crc_at], 0xFFFF) != _CRC.unpack_from(buffer, crc_at)[0]:
            return _BAD_CRC
        if self._sequenced:
            self.sequence.observe(fields[1])
        elif accepted[2] >= 0:
            self.sequence.observe(_U16.unpack_from(buffer, payload_at + accepted[2])[0])
        return crc_at + 2, accepted[1](buffer, payload_at, length)

    def _feed_datagram(self, data: Buffer) -> list[T]:
        messages: list[T] = []
        start, payload_at, magic = 0, self.format.payload_at, self.format.magic
        while start < len(data):
            decoded = self._decode_at(data, start) if len(data) - start >= payload_at and data.startswith(magic, start) \
                else _BAD_HEADER
            if isinstance(decoded, int):
                self._reject(decoded)  # a truncated datagram (incomplete) is as corrupt as any other
                break
            start = decoded[0]
            messages.append(decoded[1])
        return messages

    def _feed_stream(self, data: Buffer) -> list[T]:
        buffer = self._buffer
        magic, payload_at = self.format.magic, self.format.payload_at
        messages: list[T] = []
        if not buffer and len(data) >= payload_at and data.startswith(magic):
            # Whole frames, as a link mostly delivers them: decode the first without copying it into
            # the buffer; a bad one is left to the scan below, which drops and counts it once.
            decoded = self._decode_at(data, 0)
            if not isinstance(decoded, int):
                end, message = decoded
                if end == len(data):
                    return [message]
                messages.append(message)
                data = data[end:]
        buffer += data
        keep = self._magic_size - 1  # the start of a magic may end the buffer
        while True:
            start = buffer.find(magic)
            if start < 0:
                if len(buffer) > keep:
                    self.dropped += 1
                    del buffer[:len(buffer) - keep]
                break
            if start > 0:
                self.dropped += 1
                del buffer[:start]
            if len(buffer) < payload_at:
                break
            decoded = self._decode_at(buffer, 0)
            if decoded == _INCOMPLETE:
                break
            if isinstance(decoded, int):
                self._reject(decoded)
                del buffer[:self._magic_size]  # the next frame may begin inside this one
                continue
            messages.append(decoded[1])
            del buffer[:decoded[0]]
        if len(buffer) > self._max_buffer:
            self.dropped += 1
            buffer.clear()
        return messages
