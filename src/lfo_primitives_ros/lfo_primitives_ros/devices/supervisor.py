"""Keeping a device link open for a driver: frames in, answers out, silence and failure noticed, reconnection.

A driver's safety rests on three things this loop guarantees the same way for every link. Each
frame is answered on the link's own thread the moment it is decoded (the answer must reach the
device well inside one control period, which a trip through a ROS executor would not promise). A
link that fails, or on which no valid frame arrived for ``timeout_s``, is declared lost at once, so
the driver can stop trusting it and report it. And a lost link is reopened every
``reconnect_period_s`` with no restart of anything, however long the device stays away.
"""

from __future__ import annotations

import math
import os
import select
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, TypeVar

from lfo_primitives_ros.devices.framing import FrameDecoder, FrameFormat
from lfo_primitives_ros.devices.link import DeviceLink, LinkLost

__all__ = ['LinkParams', 'LinkSupervisor', 'Send']

T = TypeVar('T')
Send = Callable[[bytes], None]
"""Writes to the link now (a handler's way to answer a frame)."""

_MAX_READS = 256
"""Reads per turn at most, so that a flood of datagrams cannot keep the loop from its other checks."""
_POLL_S = 0.01
"""The longest a turn waits for data: how soon a stop request or a silent link is noticed."""


@dataclass(frozen=True, kw_only=True)
class LinkParams:
    timeout_s: float = 0.1
    """No valid frame for this long (wall time) and an open link is lost."""
    reconnect_period_s: float = 0.5
    """How long a lost link stays closed before it is opened again."""
    priority: int = 0
    """The link thread's real-time (SCHED_FIFO) priority, 1-99; 0 leaves it to the normal scheduler.

    The device needs its answer within a control period however busy the PC is: with CPU-bound processes beside
    it, a thread of the normal scheduler can wait for a core long enough for the device's watchdog (and the
    link timeout) to fire. It takes a core only while it answers; without the right to it (CAP_SYS_NICE, or an
    rtprio limit) the thread stays on the normal scheduler and :attr:`LinkSupervisor.scheduling` says why."""

    def __post_init__(self) -> None:
        for name in ('timeout_s', 'reconnect_period_s'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'{name} must be a positive finite number, got {value}')
        if not 0 <= self.priority <= 99:
            raise ValueError(f'priority must be within 0-99 (0: the normal scheduler), got {self.priority}')


class LinkSupervisor(Generic[T]):
    """Runs one device link on a thread of its own (:meth:`start`), or a turn at a time (:meth:`poll`).

    ``handle(message, send)`` is called for every decoded frame; ``send(data)`` writes to the link at
    once, so a handler answers first and does its slower work (publishing what it learnt) after.
    ``on_up()`` is called when the first frame arrives after the link was down; ``on_down(reason,
    was_up)`` once per outage, with why, including one that began before the link ever came up (it
    cannot be opened, or nobody answers on it). All three run on the supervisor's thread.
    """

    def __init__(self, link: DeviceLink, frame_format: FrameFormat[T], *, handle: Callable[[T, Send], None],
                 on_up: Callable[[], None] = lambda: None, on_down: Callable[[str, bool], None] = lambda reason, was_up: None,
                 params: LinkParams | None = None, clock: Callable[[], float] = time.monotonic) -> None:
        self.link = link
        self.decoder = FrameDecoder(frame_format, datagrams=link.datagrams)
        self.params = params or LinkParams()
        self.up = False
        """Frames are arriving: the link is open and the device answers."""
        self.frames = 0
        """Valid frames received, over every connection."""
        self.reason = 'not opened yet'
        """Why the link is down (empty while up)."""
        self.outages = 0
        """How often the link was lost after it had been up."""
        self.scheduling = 'normal'
        """How the link thread is scheduled: ``SCHED_FIFO <priority>``, or normal (and why, if a priority was asked)."""
        self._handle, self._on_up, self._on_down, self._clock = handle, on_up, on_down, clock
        self._open = False
        self._next_open = -math.inf
        self._last_frame = 0.0
        self._reported = False
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def figures(self) -> dict[str, object]:
        """The link's counts for a driver's diagnostics: where it is, frames received, what was lost on the way."""
        decoder = self.decoder
        values: dict[str, object] = {'link': self.link.name, 'frames': self.frames, 'dropped_frames': decoder.dropped,
                                     'crc_errors': decoder.crc_errors, 'lost_frames': decoder.sequence.lost,
                                     'late_frames': decoder.sequence.late, 'outages': self.outages,
                                     'scheduling': self.scheduling}
        if not self.up:
            values['reason'] = self.reason
        return values

    def start(self, name: str = 'device_link') -> None:
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop the thread (if started) and close the link."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self.link.close()

    def _run(self) -> None:
        if self.params.priority:
            try:  # pid 0: this thread alone, not the process's others (the ROS executor stays where it was)
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(self.params.priority))
                self.scheduling = f'SCHED_FIFO {self.params.priority}'
            except OSError as error:
                self.scheduling = f'normal (SCHED_FIFO {self.params.priority} refused: {error.strerror})'
        while not self._stop.is_set():
            self.poll(_POLL_S)

    def poll(self, wait_s: float) -> None:
        """One turn: open the link if it is due, wait up to ``wait_s`` for data, answer every frame, check for silence."""
        if not self._open:
            remaining = self._next_open - self._clock()
            if remaining > 0:
                self._stop.wait(min(wait_s, remaining))
                return
            try:
                self.link.open()
            except LinkLost as error:
                self._lost(error)
                return
            self._open = True
            self.decoder.reset()
            self._last_frame = self._clock()
        try:
            self._serve(wait_s)
        except LinkLost as error:
            self._lost(error)

    def _serve(self, wait_s: float) -> None:
        link, decoder, handle = self.link, self.decoder, self._handle
        if wait_s > 0:
            select.select([link.fileno()], [], [], wait_s)
        received = self.frames
        for _ in range(_MAX_READS):
            data = link.read()
            if not data:
                break
            for message in decoder.feed(data):
                self.frames += 1
                handle(message, link.write)
        now = self._clock()
        if self.frames != received:
            self._last_frame = now
            if not self.up:
                self.up, self.reason, self._reported = True, '', False
                self._on_up()
        elif now - self._last_frame > self.params.timeout_s:
            raise LinkLost(f'no valid frame for {self.params.timeout_s:g} s')

    def _lost(self, error: LinkLost) -> None:
        self.link.close()
        self._open = False
        self._next_open = self._clock() + self.params.reconnect_period_s
        self.reason = str(error)
        was_up, self.up = self.up, False
        self.outages += was_up
        if was_up or not self._reported:
            self._reported = True
            self._on_down(self.reason, was_up)
