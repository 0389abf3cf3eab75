"""``referee``: judges the task's games from what the cell observes, as a person watching the board would.

Task-generic (``task:=maze``, see :mod:`lfo_primitives_ros.bindings`): it watches the object the
game is about on its vision topic (the maze: ``/vision/marble``) and a topic that keeps coming
whether that object is seen or not (the maze: the board's ``/maze/joint_states``), and publishes
the task's game events (the maze: ``/maze/game_events``: started, goal, fell, stuck, resumed,
aborted) that the selector, the controllers, the recogniser, the learner and ``game_report`` follow.
The judging is the task's referee core (the maze: :mod:`lfo_primitives_ros.maze.referee`), so a real
cell needs nothing the simulator has: the simulated cells run this node on vision too, and the
simulator's own ground-truth judgement goes to ``/sim/maze/game_events`` only.

    ros2 run lfo_primitives_ros referee --ros-args --params-file config/maze/cell.yaml

Events are stamped with when they happened, which the referee may know only a moment later (a fall
is certain once the marble has stayed gone for ``vanish_s``). Messages that do not decode (NaN,
missing frame), sightings in another frame or older than the last are counted by cause on
``/diagnostics`` and never judged; so are the events judged, by kind, and what the referee is
judging now.
"""

from __future__ import annotations

import sys
from collections import Counter
from collections.abc import Callable
from typing import Any, TypeVar

from rclpy.node import Node

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import publisher, subscription
from lfo_msgs_py.ros.params import declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.topics import TopicSpec
from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.bindings import declare_task

T = TypeVar('T')


class RefereeNode(Node):
    def __init__(self) -> None:
        super().__init__('referee')
        task = declare_task(self)
        self._task = self.get_parameter('task').value
        self._referee = task.make_referee(declare_parameters(self, task.referee_params))
        self._malformed: Counter[str] = Counter()
        self._judged: Counter[str] = Counter()
        self._events_pub = publisher(self, task.game_events)
        watched = topics.vision_topic(task.referee_object)
        self._judge(watched, codecs.object_state_from_msg, self._referee.on_sighting)
        self._judge(task.referee_clock, task.referee_clock_stamp, self._referee.on_time)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id=self._task, tasks={'games': self._health})
        self.get_logger().info(f'judging {self._task} games from {watched.name} and {task.referee_clock.name}')

    def _judge(self, topic: TopicSpec, decode: Callable[[Any], T], judge: Callable[[T], list[GameEvent]]) -> None:
        """Subscribe: each message decoded and judged; one that does not decode is counted (and logged once)."""
        def receive(msg: Any) -> None:
            try:
                value = decode(msg)
            except codecs.EncodingError as error:
                if not self._malformed[topic.name]:
                    self.get_logger().warn(f'ignoring malformed {topic.name} messages: {error} (logged once; counted)')
                self._malformed[topic.name] += 1
                return
            self._publish(judge(value))

        subscription(self, topic, receive)

    def _publish(self, events: list[GameEvent]) -> None:
        for event in events:
            self._events_pub.publish(codecs.envelope_to_msg(event))
            self._judged[event.kind.value] += 1
            text = f'game {event.game}: {event.kind.value} at ({event.x:.3f}, {event.y:.3f}) m {event.detail}'.rstrip()
            if event.kind in (GameEventKind.FELL, GameEventKind.STUCK, GameEventKind.ABORTED):
                self.get_logger().warn(text)
            else:
                self.get_logger().info(text)

    def _health(self) -> Health:
        summary = self._referee.summary()
        refused = {f'rejected {cause}': n for cause, n in sorted(self._referee.rejected.items())} | \
            {f'malformed {topic}': n for topic, n in sorted(self._malformed.items())}
        values = {**summary, **{f'judged {kind}': n for kind, n in sorted(self._judged.items())}, **refused}
        message = f"game {summary.get('game')}, {summary.get('phase')}"
        if refused:
            message += f', {sum(refused.values())} input(s) refused'
        return Health(level=Level.OK, message=message, values=values)

def main() -> None:
    sys.exit(run_node(RefereeNode, name='referee'))
