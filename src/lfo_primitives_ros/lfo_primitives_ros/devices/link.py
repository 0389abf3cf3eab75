"""Device links: the byte pipe between a driver and its hardware, a serial line or a UDP socket.

A driver never blocks on its link: it waits for ``fileno()`` to become readable, reads what has
arrived, and writes its answers, which are dropped rather than queued if the link cannot take them
now (a late motor command is worse than none: the device's own watchdog covers a lost one). Every
way a link can fail (it cannot be opened, the device is unplugged, the peer refuses) raises the one
error :class:`LinkLost`, and a driver reacts to all of them alike: motors off, reopen later.

Which link a driver uses is a matter of its address (:func:`link_from_address`): ``udp://host:port``
is a :class:`UdpLink` to that peer, anything else the path of a serial device (:class:`SerialLink`).
"""

from __future__ import annotations

import contextlib
import os
import socket
from typing import Protocol
from urllib.parse import urlsplit

import serial

__all__ = ['DeviceLink', 'LinkLost', 'SerialLink', 'UdpLink', 'link_from_address', 'udp_endpoint']

_READ_SIZE = 65536


class LinkLost(ConnectionError):
    """The link is down: it could not be opened, it failed, or the device fell silent.

    Its message says why, not which link: whoever reports it names the link.
    """


class DeviceLink(Protocol):
    """What a driver needs of a link; see the module's docstring for the rules every link keeps."""

    name: str
    """The address the link was made from, for logs and diagnostics."""
    datagrams: bool
    """True: every read returns one datagram of whole frames. False: a byte stream, split anywhere."""

    @property
    def connected(self) -> bool:
        """Open (which does not mean anyone answers)."""
        ...

    def open(self) -> None:
        """Open it if it is closed; raises LinkLost if it cannot be."""
        ...

    def close(self) -> None:
        """Close it if it is open; never raises."""
        ...

    def fileno(self) -> int:
        """The descriptor to wait on: readable when :meth:`read` has something. Only while open."""
        ...

    def read(self) -> bytes:
        """What has arrived (one datagram, or the bytes so far), b'' if nothing; never blocks."""
        ...

    def write(self, data: bytes) -> None:
        """Send ``data`` (one datagram) now, or drop it if the link cannot take it; never blocks."""
        ...


def _closed() -> LinkLost:
    return LinkLost('not open')


class SerialLink:
    """A serial device (a USB serial adapter, or the simulator's pseudo terminal), locked for this driver alone.

    pyserial opens and configures the port; writes go straight to its descriptor, because pyserial's
    non-blocking write spins until the kernel's buffer has room.
    """

    datagrams = False

    def __init__(self, path: str, baud_rate: int) -> None:
        self.name = path
        self._baud_rate = baud_rate
        self._port: serial.Serial | None = None

    @property
    def connected(self) -> bool:
        return self._port is not None

    def open(self) -> None:
        if self._port is not None:
            return
        try:
            # exclusive: a second driver on the same board would fight the first for the motors
            self._port = serial.Serial(self.name, self._baud_rate, timeout=0, exclusive=True)
        except (serial.SerialException, OSError, ValueError) as error:
            raise LinkLost(f'cannot open: {error}') from error

    def close(self) -> None:
        port, self._port = self._port, None
        if port is not None:
            with contextlib.suppress(serial.SerialException, OSError):
                port.close()

    def fileno(self) -> int:
        if self._port is None:
            raise _closed()
        return self._port.fileno()

    def read(self) -> bytes:
        if self._port is None:
            raise _closed()
        try:
            return self._port.read(_READ_SIZE)  # timeout=0: what is there, at once
        except (serial.SerialException, OSError) as error:  # readable but no data: the device is gone
            raise LinkLost(str(error)) from error

    def write(self, data: bytes) -> None:
        if self._port is None:
            raise _closed()
        try:
            os.write(self._port.fileno(), data)
        except BlockingIOError:
            pass  # the line is backed up: this answer is dropped, the device's watchdog covers it
        except OSError as error:
            raise LinkLost(f'write failed: {error}') from error


class UdpLink:
    """A UDP socket connected to one peer (a joint controller, or the simulator on 127.0.0.1).

    Opening resolves the peer's name again and binds a fresh socket, then sends an empty datagram:
    a peer that speaks first only once it knows who listens (it answers whoever it heard from last)
    learns the driver's address from it. The socket is connected, so datagrams from anyone else are
    never delivered, and a peer with no socket bound at the port is reported by the kernel (port
    unreachable) and read as a lost link.
    """

    datagrams = True

    def __init__(self, host: str, port: int) -> None:
        if not 0 < port < 65536:
            raise ValueError(f'UDP port {port} is not a port a peer can listen on')
        self.name = f'udp://{f"[{host}]" if ":" in host else host}:{port}'
        self._peer = (host, port)
        self._socket: socket.socket | None = None

    @property
    def connected(self) -> bool:
        return self._socket is not None

    def open(self) -> None:
        if self._socket is not None:
            return
        sock: socket.socket | None = None
        try:
            family, kind, proto, _, address = socket.getaddrinfo(*self._peer, type=socket.SOCK_DGRAM)[0]
            sock = socket.socket(family, kind, proto)
            sock.setblocking(False)
            sock.connect(address)
            sock.send(b'')
        except OSError as error:
            if sock is not None:
                sock.close()
            raise LinkLost(f'cannot reach: {error}') from error
        self._socket = sock

    def close(self) -> None:
        sock, self._socket = self._socket, None
        if sock is not None:
            sock.close()

    def fileno(self) -> int:
        if self._socket is None:
            raise _closed()
        return self._socket.fileno()

    def read(self) -> bytes:
        if self._socket is None:
            raise _closed()
        try:
            return self._socket.recv(_READ_SIZE)
        except BlockingIOError:
            return b''
        except OSError as error:  # ConnectionRefusedError: nobody listens at the peer's port
            raise LinkLost(str(error)) from error

    def write(self, data: bytes) -> None:
        if self._socket is None:
            raise _closed()
        try:
            self._socket.send(data)
        except BlockingIOError:
            pass  # the socket's buffer is full: this datagram is lost, as the network may lose any
        except OSError as error:
            raise LinkLost(f'send failed: {error}') from error


def udp_endpoint(address: str) -> tuple[str, int]:
    """Host and port of ``udp://host:port`` (``udp://[::1]:port`` for IPv6); ValueError for anything else."""
    parts = urlsplit(address)
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme != 'udp' or not parts.hostname or port is None or parts.path or parts.query or parts.fragment:
        raise ValueError(f'{address!r} is not a UDP address of the form udp://host:port')
    return parts.hostname, port


def link_from_address(address: str, *, baud_rate: int) -> DeviceLink:
    """``udp://host:port``: a UDP link to that peer; anything else: the serial device at that path."""
    if address.startswith('udp:'):
        return UdpLink(*udp_endpoint(address))
    return SerialLink(address, baud_rate)
