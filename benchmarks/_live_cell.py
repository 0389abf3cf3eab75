"""Run a simulated cell as processes and watch it from this one, for the benchmarks.

    with LiveCell(node_name='frame_counter') as live:
        subscription(live.node, topic, callback)
        live.spin_until_seen(lambda: bool(received))
        elapsed = live.spin(seconds)
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import rclpy
from rclpy.experimental import EventsExecutor

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test'))

from support.cells import hockey_cell, maze_cell
from support.devices import free_udp_port

__all__ = ['LiveCell']


class LiveCell:
    """A shipped cell (by default maze_sim, the demonstrator playing, real time) on a domain of its own.

    A hockey cell (``hockey_*``) gets a joint controller port of its own, as the tests give it.
    """

    def __init__(self, *, node_name: str, domain_id: int, sim: dict[str, Any] | None = None, cell: str = 'maze_sim',
                 nodes: dict[str, dict[str, Any]] | None = None) -> None:
        self._node_name = node_name
        self._cell_name = cell
        self._nodes = nodes
        self._sim = sim if sim is not None else {} if cell.startswith('hockey') else {'player': 'demonstrator'}
        os.environ.setdefault('ROS_DOMAIN_ID', str(domain_id))
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

    def __enter__(self) -> LiveCell:
        self._tmp = tempfile.TemporaryDirectory()
        folder = Path(self._tmp.name)
        if self._cell_name.startswith('hockey'):
            path = hockey_cell(folder, port=free_udp_port(), cell=self._cell_name, sim=self._sim, nodes=self._nodes)
        else:
            path = maze_cell(folder, cell=self._cell_name, sim=self._sim, nodes=self._nodes)
        self._cell = subprocess.Popen(['cell', str(path)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      start_new_session=True)
        rclpy.init()
        self.node = rclpy.create_node(self._node_name)
        self._executor = EventsExecutor()  # as the cell's nodes spin: its own receive delay stays out of the figures
        self._executor.add_node(self.node)
        return self

    def spin_until_seen(self, seen: Callable[[], bool], timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while not seen():
            if time.monotonic() > deadline:
                raise RuntimeError(f'the cell published nothing within {timeout} s')
            self._executor.spin_once(timeout_sec=0.1)

    def spin(self, seconds: float) -> float:
        """Process messages for ``seconds``; the wall time that took."""
        start = time.monotonic()
        while time.monotonic() - start < seconds:
            self._executor.spin_once(timeout_sec=0.1)
        return time.monotonic() - start

    def __exit__(self, *exc: object) -> None:
        os.killpg(self._cell.pid, signal.SIGINT)
        self._cell.wait(30)
        self.node.destroy_node()
        rclpy.shutdown()
        self._tmp.cleanup()
