"""The maze cell and its real driver in one process, wired through the board protocol's bytes.

Tests and the experiment harness use this to run games far faster than real time with the same
objects the node graph runs: every STATUS frame is encoded by the simulated board, decoded and
answered by :class:`~lfo_primitives_ros.maze.driver.MazeDriverCore`, and its COMMAND decoded by the
board, exactly as over the serial line.
"""

from __future__ import annotations

from collections.abc import Callable

from lfo_msgs_py.values import GameEvent
from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.maze.board_protocol import BOARD_FORMAT
from lfo_primitives_ros.maze.driver import DriverParams, MazeDriverCore, Mode
from lfo_primitives_ros.maze.layout import Layout
from lfo_sim_bridge.maze.cell import CellParams, SimulatedMazeCell

__all__ = ['InProcessMaze']


class InProcessMaze:
    def __init__(self, layout: Layout, *, seed: int, cell: CellParams | None = None,
                 driver: DriverParams | None = None) -> None:
        self.cell = SimulatedMazeCell(layout, cell or CellParams(), seed=seed)
        self.driver = MazeDriverCore(driver or DriverParams())
        self._decoder = FrameDecoder(BOARD_FORMAT)

    @property
    def time_s(self) -> float:
        return self.cell.time_s

    def step(self) -> list[GameEvent]:
        """One board period: the board reports, the driver answers, the board acts."""
        data, events = self.cell.step()
        for status in self._decoder.feed(data):
            self.cell.receive(self.driver.on_status(status))
        return events

    def run_until(self, done: Callable[[], bool], *, timeout_s: float) -> bool:
        end = self.time_s + timeout_s
        while not done():
            if self.time_s >= end:
                return False
            self.step()
        return True

    def level(self, *, timeout_s: float = 30.0) -> None:
        """Level the board as the driver's level service does; raises if it does not converge."""
        self.step()
        reason = self.driver.start_levelling()
        if reason:
            raise RuntimeError(reason)
        if not self.run_until(lambda: self.driver.levelled or bool(self.driver.fault), timeout_s=timeout_s):
            raise RuntimeError(f'levelling did not finish within {timeout_s} s')
        if not self.driver.levelled:
            raise RuntimeError(self.driver.fault)

    def set_mode(self, mode: Mode) -> None:
        reason = self.driver.set_mode(mode)
        if reason:
            raise RuntimeError(reason)
