"""For the device-link tests: a tiny device protocol, and a free UDP port on this machine.

The protocol is what a datagram protocol on the shared framing looks like: a sequenced header with
a two-byte length, as the humanoid's joint controller will have; the device sends DATA, the driver
answers ACK, each with a payload of any length.
"""

from __future__ import annotations

import random
import socket
from pathlib import Path
from typing import IO

from lfo_primitives_ros.devices.framing import Buffer, FrameFormat, MessageType
from support.ros_graph import try_lock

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


_claimed: list[IO[str]] = []
"""Locks on the ports handed out: held until this process exits, so no test run on the machine is given them too."""


def free_udp_port() -> int:
    """A UDP port on 127.0.0.1 that nothing is bound to, and that no other caller is given while this process lives.

    Not a port the kernel picked and released again (bind to port 0): the kernel hands those out again, and
    every DDS participant a test starts binds several of them, so one took the simulator's port before the
    simulator bound it ("Address already in use": 1 of 12 hockey cell runs beside two CPU-bound processes).
    The port comes from above the kernel's ephemeral range, which only an explicit bind uses.
    """
    low, high = _ephemeral_range()
    ports = list(range(high + 1, 65536)) if high < 65535 else list(range(1024, min(low, 7400)))
    start = random.randrange(len(ports))
    for port in ports[start:] + ports[:start]:
        lock = try_lock(Path(f'/tmp/lfo-udp-port-{port}.lock'))
        if lock is None:
            continue
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            try:
                probe.bind(('127.0.0.1', port))
            except OSError:
                lock.close()
                continue
        _claimed.append(lock)
        return port
    raise RuntimeError(f'no free UDP port outside the ephemeral range {low}-{high}')


def _ephemeral_range() -> tuple[int, int]:
    try:
        low, high = Path('/proc/sys/net/ipv4/ip_local_port_range').read_text().split()
        return int(low), int(high)
    except (OSError, ValueError):
        return 32768, 60999  # Linux's default
