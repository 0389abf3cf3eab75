"""Publishing a node's health on ``/diagnostics`` the way diagnostic_updater does.

diagnostic_updater is not available from the wheels, so this is the part of it the graph needs:
one DiagnosticStatus per task, named ``<node>: <task>``, with key-value figures, published
periodically on wall time so that health is reported even while simulated time stands still.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from lfo_msgs_py.ros.endpoints import publisher
from lfo_msgs_py.topics import DIAGNOSTICS

__all__ = ['DiagnosticsPublisher', 'Health', 'Level']


class Level(enum.IntEnum):
    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


@dataclass(frozen=True, kw_only=True)
class Health:
    """One task's state: a level, a one-line message and the figures behind it."""

    level: Level
    message: str
    values: Mapping[str, object] = field(default_factory=dict)


class DiagnosticsPublisher:
    """Calls each task's health function every ``period_s`` of wall time and publishes the array."""

    def __init__(
        self,
        node: Node,
        *,
        hardware_id: str,
        tasks: Mapping[str, Callable[[], Health]],
        period_s: float = 1.0,
    ) -> None:
        self._node = node
        self._hardware_id = hardware_id
        self._tasks = dict(tasks)
        self._publisher = publisher(node, DIAGNOSTICS)
        self._timer = node.create_timer(period_s, self.publish, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def publish(self) -> None:
        array = DiagnosticArray()
        array.header.stamp = self._node.get_clock().now().to_msg()
        for task, health_of in self._tasks.items():
            health = health_of()
            array.status.append(
                DiagnosticStatus(
                    level=bytes([int(health.level)]),
                    name=f'{self._node.get_name()}: {task}',
                    message=health.message,
                    hardware_id=self._hardware_id,
                    values=[KeyValue(key=k, value=str(v)) for k, v in health.values.items()],
                )
            )
        self._publisher.publish(array)
