"""What the in-process experiment harnesses of both tasks share: their progress line and the database copy they learn into."""

from __future__ import annotations

import shutil
import time
from pathlib import Path
from typing import TextIO

from lfo_primitives_ros.framework.database import PrimitiveDatabase

__all__ = ['Progress', 'fresh_copy']


class Progress:
    """One line, redrawn as work ends: how far, simulated and wall time, and the speed-up.

    On a terminal the line is redrawn in place; in a log (CI, a file) every ``every``-th item and
    the last are printed, so a long run shows it is alive without flooding the log.
    """

    def __init__(self, total: int, out: TextIO, *, unit: str = 'games', every: int = 10) -> None:
        self.total, self.out, self.unit, self.every = total, out, unit, every
        self.done, self.simulated_s = 0, 0.0
        self.started = time.perf_counter()
        self._interactive = out.isatty()

    def advance(self, label: str, simulated_s: float, count: int = 1) -> None:
        self.done += count
        self.simulated_s += simulated_s
        wall = time.perf_counter() - self.started
        filled = round(30 * self.done / self.total)
        line = (f'[{"#" * filled}{"." * (30 - filled)}] {self.done}/{self.total} {self.unit}  {label:<28}'
                f' {self.simulated_s:6.0f} s simulated in {wall:5.1f} s ({self.simulated_s / wall:4.0f}x)')
        if self._interactive:
            print('\r' + line, end='' if self.done < self.total else '\n', file=self.out, flush=True)
        elif self.done // self.every > (self.done - count) // self.every or self.done == self.total:
            print(line, file=self.out, flush=True)


def fresh_copy(source: Path, target: Path, *, task: str) -> PrimitiveDatabase:
    """A copy of the observed database to learn into (the observed file itself is never written)."""
    for suffix in ('', '-wal', '-shm'):
        Path(f'{target}{suffix}').unlink(missing_ok=True)
    with PrimitiveDatabase(source, task=task) as observed:  # refuses another task's file; a WAL is checkpointed on close
        observed.snapshot()
    shutil.copyfile(source, target)
    return PrimitiveDatabase(target, task=task)
