"""Run a simulated cell as processes and watch it from this one, for the benchmarks.

    with LiveCell(node_name='frame_counter') as live:
        subscription(live.node, topic, callback)
        live.spin_until_seen(lambda: bool(received))
        elapsed = live.spin(seconds)

:class:`FramePath` watches a camera frame's way through a cell to the command made of it, and counts
the frames the tracker did not receive.
"""

from __future__ import annotations

import itertools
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

from lfo_bringup.description import load_cell
from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.endpoints import subscription
from lfo_msgs_py.topics import TopicSpec
from support.cells import hockey_cell, maze_cell
from support.devices import free_udp_port

__all__ = ['FramePath', 'LiveCell', 'load', 'summary']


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
        self.niceness = _take_niceness(min(node.nice for node in load_cell(str(path)).nodes))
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


def _take_niceness(wanted: int) -> int:
    """This process's niceness made the cell's, as the command's consumer (the driver) has it; the one it has.

    Arrival times are taken here, so a watcher left at 0 beside a cell at -10 waits for a core behind
    the cell's nodes, and its wait (about 1 ms at the median, measured on the maze agent) was counted
    as the graph's latency.
    """
    try:
        os.nice(wanted - os.nice(0))
    except PermissionError:
        print(f'cannot take the niceness of the cell ({wanted}) without CAP_SYS_NICE: its figures include this '
              f"process's own wait for a core at {os.nice(0)}", file=sys.stderr)
    return os.nice(0)


def summary(name: str, values: list[float], unit: str = 'ms') -> str:
    if not values:
        return f'{name}: no samples'
    ordered = sorted(values)
    median, p99 = ordered[len(ordered) // 2], ordered[min(len(ordered) - 1, int(len(ordered) * 0.99))]
    return f'{name}: median {median:.2f} {unit}, p99 {p99:.2f} {unit}, max {ordered[-1]:.2f} {unit} over {len(ordered)}'


class FramePath:
    """A camera frame's way to the command made of it, and the frames lost on the way to the tracker.

    Watches the camera's ``camera_info`` (published with each image, same stamp), the tracked
    object (stamped with its image's stamp) and the task's command topic. A command's latency is its
    arrival minus the arrival of the frame whose object state it answered (the newest one received
    before it; only the first command made of a frame counts). Arrival times are this process's
    wall clock, so the figures include its own receive delay at both ends.

    blob_tracker's diagnostics give the images it received and the newest one's stamp, so the frames
    the camera published meanwhile are the stamps' span over the frame period (the smallest step
    between the camera_info stamps seen here), and those not received were lost. Its own count from the
    gaps in the stamps it received says how: in one long gap (the tracker held up, with as long a wait
    between two images) or frame by frame (the transport dropping them).
    """

    def __init__(self, node: Any, *, watched: TopicSpec, command: TopicSpec) -> None:
        self.watched, self.command = watched, command
        self.to_object: list[float] = []
        """Camera frame -> object estimate (ms)."""
        self.latency: list[float] = []
        """Camera frame -> command (ms)."""
        self._frames: dict[int, float] = {}
        self._seen: list[int] = []
        self._answered = -1
        self._tracker: list[tuple[int, int]] = []  # (images received, newest image's stamp) at each diagnostics
        self._gaps: list[dict[str, str]] = []  # the tracker's own count of gaps, first and latest since clear()
        subscription(node, topics.CAMERA_INFO, self._on_info)
        subscription(node, watched, self._on_object)
        subscription(node, command, self._on_command)
        subscription(node, topics.DIAGNOSTICS, self._on_diagnostics)

    def clear(self) -> None:
        """Forget what was measured so far (the cell starting up)."""
        self.to_object.clear()
        self.latency.clear()
        self._tracker.clear()
        self._gaps.clear()

    def _on_info(self, msg: Any) -> None:
        self._frames[codecs.stamp_from_msg(msg.header.stamp)] = time.monotonic()

    def _on_object(self, msg: Any) -> None:
        now, stamp = time.monotonic(), codecs.stamp_from_msg(msg.header.stamp)
        self._seen.append(stamp)
        if stamp in self._frames:
            self.to_object.append((now - self._frames[stamp]) * 1e3)

    def _on_command(self, msg: Any) -> None:
        if self._seen and self._seen[-1] in self._frames and self._seen[-1] != self._answered:
            self._answered = self._seen[-1]
            self.latency.append((time.monotonic() - self._frames[self._answered]) * 1e3)

    def _on_diagnostics(self, array: Any) -> None:
        for status in array.status:
            values = {kv.key: kv.value for kv in status.values}
            if status.name == 'blob_tracker: tracking' and int(values.get('last_image_stamp_ns', 0)):
                self._tracker.append((int(values['images_received']), int(values['last_image_stamp_ns'])))
                self._gaps[1:] = []
                self._gaps.append(values)

    def frames_lost(self) -> tuple[int, int] | None:
        """Frames published and lost to the tracker since :meth:`clear`; None before two diagnostics."""
        steps = [b - a for a, b in itertools.pairwise(sorted(self._frames)) if b > a]
        if len(self._tracker) < 2 or not steps:
            return None
        (received_a, stamp_a), (received_b, stamp_b) = self._tracker[0], self._tracker[-1]
        published = round((stamp_b - stamp_a) / min(steps))
        return published, published - (received_b - received_a)

    def report(self, goal: str = '') -> str:
        lost = self.frames_lost()
        counted = ('camera frames -> blob_tracker: too few diagnostics to count' if lost is None else
                   f'camera frames -> blob_tracker: {lost[0]} published, {lost[0] - lost[1]} received, {lost[1]} lost '
                   f'({lost[1] / max(lost[0], 1) * 1e4:.1f} in 10,000; goal: at most 1)')
        if len(self._gaps) == 2 and 'frames_missed' in self._gaps[1]:
            first, last = self._gaps
            counted += (f"\n  blob_tracker's count from its stamps: "
                        f"{int(last['frames_missed']) - int(first['frames_missed'])} missed in "
                        f"{int(last['frame_gaps']) - int(first['frame_gaps'])} gaps, the longest "
                        f"{last['longest_gap_frames']} frames; longest wait between two images {last['longest_pause_ms']} ms "
                        f"(both since the tracker started)")
        return '\n'.join((summary(f'camera frame -> {self.watched.name}', self.to_object),
                          summary(f'camera frame -> {self.command.name}{goal}', self.latency), counted))


def load() -> str:
    """The load average now, for the figures printed beside it (the machine is shared)."""
    one, five, _ = os.getloadavg()
    return f'load average {one:.2f} (5 min {five:.2f}) on {os.cpu_count()} cores'
