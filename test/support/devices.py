"""For the device-link tests: a tiny device protocol, and a free UDP port on this machine.

The protocol is what a datagram protocol on the shared framing looks like: a sequenced header with
a two-byte length, as the humanoid's joint controller will have; the device sends DATA, the driver
answers ACK, each with a payload of any length.
"""

from __future__ import annotations

import socket

from lfo_primitives_ros.devices.framing import Buffer, FrameFormat, MessageType

__all__ = ['ACK', 'DATA', 'PROTOCOL', 'Message', 'free_udp_port']

DATA, ACK = 0x10, 0x11
Message = tuple[int, bytes]
"""(type, payload)."""


def _data(buffer: Buffer, offset: int, length: int) -> Message:
    return DATA, bytes(buffer[offset:offset + length])


def _ack(buffer: Buffer, offset: int, length: int) -> Message:
    return ACK, bytes(buffer[offset:offset + length])


PROTOCOL: FrameFormat[Message] = FrameFormat(magic=b'LF', version=1, sequenced=True, wide_length=True,
                                             messages=(MessageType(DATA, None, _data), MessageType(ACK, None, _ack)))


def free_udp_port() -> int:
    """A UDP port on 127.0.0.1 that nothing is bound to (the kernel's choice, released again)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(('127.0.0.1', 0))
        return probe.getsockname()[1]
