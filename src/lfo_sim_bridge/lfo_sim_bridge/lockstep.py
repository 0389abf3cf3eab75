"""Waiting for the graph's answer in synchronous time, shared by the simulated cells.

A synchronous simulator sends something (a device frame, a camera image) and does not move on until
its answer has come. What may go wrong is the same every time: the first ones go out before the other
side listens (a driver opening its port, a tracker still starting), and a busy machine makes an
answer late. :class:`AnswerWait` keeps the arithmetic of one wait: when to send again (every
``stall_s``), and when a wait is a stall worth reporting (once the other side has answered anything
at all: before that it is only starting up). Plain arithmetic on the caller's wall clock.
"""

from __future__ import annotations

__all__ = ['AnswerWait']


class AnswerWait:
    def __init__(self, stall_s: float) -> None:
        if not stall_s > 0.0:
            raise ValueError(f'stall_s must be positive, got {stall_s}')
        self.stall_s = stall_s
        self.answered_once = False
        """The other side has answered something: from then on a long wait is a stall."""
        self.stalls = 0
        self.stalled_since: float | None = None
        self.stall_began = False
        """Set by :meth:`overdue`: this wait has just become a stall (report it once)."""
        self._started = 0.0
        self._again_at = 0.0

    def begin(self, now: float) -> None:
        """A new wait starts (something was just sent)."""
        self._started, self._again_at = now, now + self.stall_s

    def restart(self, now: float) -> None:
        """Nobody can answer now (a link pulled out on purpose): the wait so far is no stall."""
        self.begin(now)

    def remaining(self, now: float) -> float:
        """Wall seconds until :meth:`overdue` is next true."""
        return max(self._again_at - now, 0.0)

    def overdue(self, now: float) -> bool:
        """True once every ``stall_s`` of waiting: send again (or give up); the first after an answer starts a stall."""
        if now < self._again_at:
            return False
        self._again_at = now + self.stall_s
        self.stall_began = self.answered_once and self.stalled_since is None
        if self.stall_began:
            self.stalled_since = self._started
            self.stalls += 1
        return True

    def end(self, now: float) -> float | None:
        """The answer came; how long the stall it ended lasted (None: there was none)."""
        self.answered_once = True
        stalled, self.stalled_since = self.stalled_since, None
        return None if stalled is None else now - stalled
