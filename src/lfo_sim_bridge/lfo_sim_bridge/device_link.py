"""Emulated devices: the simulator's end of a driver's device link, a serial line or a UDP peer.

Both are an :class:`EmulatedPeer`, made from the address the driver's ``port`` parameter names
(:func:`peer_from_address`): a path is a :class:`PtyLink`, ``udp://127.0.0.1:port`` a
:class:`UdpPeer`. ``unplug`` and ``plug`` take the link away and give it back, for fault injection;
the simulator reads and writes the same way whichever it has.

:class:`PtyLink` is a pseudo-terminal whose other end a driver opens like a real port. The
simulator holds the master side; the slave side is published at a fixed path (a symbolic link, as
udev gives real devices stable names), so the driver's ``port`` parameter is the same kind of path
on the real cell and here. ``unplug`` and ``plug`` emulate a cable pulled and put back: the link
disappears, the driver's reads fail, and a new device appears at the same path. Writes never
block: bytes sent while nobody reads are dropped, as on a serial line.

:class:`MemoryPeer` is a link of no transport at all, for a driver core in the same process (tests,
the in-process games): the bytes are the protocol's, passed as lists of datagrams.
"""

from __future__ import annotations

import contextlib
import errno
import ipaddress
import os
import socket
import termios
import tty
from pathlib import Path
from typing import Protocol

from lfo_primitives_ros.devices.link import udp_endpoint

__all__ = ['EmulatedPeer', 'MemoryPeer', 'PeerTap', 'PtyLink', 'UdpPeer', 'peer_from_address']


class EmulatedPeer(Protocol):
    """The device's end of a link, as the simulator drives it: non-blocking, and pluggable for fault injection."""

    @property
    def address(self) -> str:
        """What the driver's ``port`` parameter names to reach this device."""
        ...

    @property
    def connected(self) -> bool:
        ...

    def plug(self) -> None:
        ...

    def unplug(self) -> None:
        ...

    def fileno(self) -> int | None:
        """Readable when the driver has sent something; None while unplugged."""
        ...

    def read(self) -> bytes:
        """Whatever the driver has sent since the last read (possibly nothing), as one byte stream."""
        ...

    def write(self, data: bytes) -> None:
        """Send whole frames to the driver (one datagram on a network link); dropped if nobody can take them."""
        ...

    def close(self) -> None:
        ...


class PeerTap:
    """A peer passed through unchanged, for a subclass that watches the frames going by (``read``/``write``).

    The lockstep of a synchronous simulator and a test's record of what a driver sent both need to see the
    bytes without becoming another device; everything else is the wrapped peer's.
    """

    def __init__(self, peer: EmulatedPeer) -> None:
        self.peer = peer

    @property
    def address(self) -> str:
        return self.peer.address

    @property
    def connected(self) -> bool:
        return self.peer.connected

    def plug(self) -> None:
        self.peer.plug()

    def unplug(self) -> None:
        self.peer.unplug()

    def fileno(self) -> int | None:
        return self.peer.fileno()

    def read(self) -> bytes:
        return self.peer.read()

    def write(self, data: bytes) -> None:
        self.peer.write(data)

    def close(self) -> None:
        self.peer.close()


class MemoryPeer:
    """The device's end of a link that is a pair of datagram lists; ``unplug`` drops both ways.

    The driver's side reads ``to_driver`` (and clears it) and appends its answers to ``to_controller``.
    """

    address = 'memory'

    def __init__(self) -> None:
        self.to_controller: list[bytes] = []
        self.to_driver: list[bytes] = []
        self.connected = True

    def plug(self) -> None:
        self.connected = True

    def unplug(self) -> None:
        self.connected = False

    def fileno(self) -> int | None:
        return None

    def read(self) -> bytes:
        data = b''.join(self.to_controller)
        self.to_controller.clear()
        return data

    def write(self, data: bytes) -> None:
        if self.connected:
            self.to_driver.append(data)

    def close(self) -> None:
        self.connected = False


class PtyLink:
    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._master: int | None = None
        self._slave: int | None = None
        self.plug()

    @property
    def address(self) -> str:
        return str(self.path)

    @property
    def connected(self) -> bool:
        return self._master is not None

    def plug(self) -> None:
        if self._master is not None:
            return
        master, slave = os.openpty()
        tty.setraw(slave, termios.TCSANOW)
        os.set_blocking(master, False)
        self._master, self._slave = master, slave
        slave_name = os.ttyname(slave)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with contextlib.suppress(FileNotFoundError):
            self.path.unlink()
        os.symlink(slave_name, self.path)

    def unplug(self) -> None:
        if self._master is None:
            return
        with contextlib.suppress(FileNotFoundError):
            self.path.unlink()
        for fd in (self._master, self._slave):
            with contextlib.suppress(OSError):
                os.close(fd)  # type: ignore[arg-type]
        self._master = self._slave = None

    def fileno(self) -> int | None:
        return self._master

    def read(self) -> bytes:
        """Whatever the driver has sent since the last read (possibly nothing)."""
        if self._master is None:
            return b''
        chunks = []
        while True:
            try:
                chunk = os.read(self._master, 4096)
            except BlockingIOError:
                break
            except OSError as error:
                if error.errno == errno.EIO:  # no process has the slave side open
                    break
                raise
            if not chunk:
                break
            chunks.append(chunk)
        return b''.join(chunks)

    def write(self, data: bytes) -> None:
        if self._master is None:
            return
        with contextlib.suppress(BlockingIOError):
            os.write(self._master, data)

    def close(self) -> None:
        self.unplug()


class UdpPeer:
    """An emulated network device: a UDP socket bound on this machine, answering whoever spoke to it last.

    The driver's link speaks first (an empty datagram when it opens, then its answers), and the
    peer sends its frames to the address it last heard from. ``unplug`` emulates the network
    dropping: everything sent to the peer is thrown away unread and it sends nothing, while its
    port stays its own (a dropped network sends no "port unreachable" back either). ``plug``
    resumes both, towards the last address heard. Only loopback addresses: the emulated device
    lives on the simulator's machine.
    """

    def __init__(self, host: str, port: int) -> None:
        try:
            loopback = ipaddress.ip_address(host).is_loopback
        except ValueError:
            loopback = False
        if not loopback:
            raise ValueError(f'an emulated device binds a loopback address (127.0.0.1 or ::1), not {host}')
        self._socket = socket.socket(socket.AF_INET6 if ':' in host else socket.AF_INET, socket.SOCK_DGRAM)
        self._socket.setblocking(False)
        self._socket.bind((host, port))
        self._driver: tuple[str, int] | None = None
        self._plugged = True
        bound_host, bound_port = self._socket.getsockname()[:2]
        self._address = f'udp://[{bound_host}]:{bound_port}' if ':' in bound_host else f'udp://{bound_host}:{bound_port}'

    @property
    def address(self) -> str:
        """``udp://host:port`` with the port actually bound (a free one if 0 was asked for)."""
        return self._address

    @property
    def connected(self) -> bool:
        return self._plugged

    def plug(self) -> None:
        self._plugged = True

    def unplug(self) -> None:
        self._plugged = False

    def fileno(self) -> int | None:
        return self._socket.fileno() if self._plugged else None

    def read(self) -> bytes:
        chunks = []
        while True:
            try:
                data, sender = self._socket.recvfrom(65536)
            except (BlockingIOError, ConnectionRefusedError):
                break
            if self._plugged:
                self._driver = sender
                chunks.append(data)
        return b''.join(chunks)

    def write(self, data: bytes) -> None:
        if not self._plugged or self._driver is None:
            return
        with contextlib.suppress(BlockingIOError, ConnectionRefusedError):
            self._socket.sendto(data, self._driver)

    def close(self) -> None:
        self._socket.close()


def peer_from_address(address: str) -> EmulatedPeer:
    """The emulated device a driver reaches at ``address``: ``udp://host:port`` a UdpPeer, a path a PtyLink."""
    if address.startswith('udp:'):
        return UdpPeer(*udp_endpoint(address))
    return PtyLink(address)
