"""An emulated serial device: a pseudo-terminal whose other end a driver opens like a real port.

The simulator holds the master side; the slave side is published at a fixed path (a symbolic
link, as udev gives real devices stable names), so the driver's ``port`` parameter is the same
kind of path on the real cell and here. ``unplug`` and ``plug`` emulate a cable pulled and put
back: the link disappears, the driver's reads fail, and a new device appears at the same path.
Writes never block: bytes sent while nobody reads are dropped, as on a serial line.
"""

from __future__ import annotations

import contextlib
import errno
import os
import termios
import tty
from pathlib import Path

__all__ = ['PtyLink']


class PtyLink:
    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._master: int | None = None
        self._slave: int | None = None
        self.plug()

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
