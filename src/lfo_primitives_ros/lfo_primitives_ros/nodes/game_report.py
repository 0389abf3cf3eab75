"""``game_report``: prints a results table of the games a cell plays, and can end the run after N.

Task-generic (``task:=maze``, see :mod:`lfo_primitives_ros.bindings`): it watches the task's game
events (the maze: ``/maze/game_events``) and prints one row per finished game as it ends, the
columns the task's binding brings (the maze: time, falls, stuck events, 10 s penalties, cost,
completed; hockey: goals for and against, the robot's shots by kind, shots on target, saves). The
agent's decisions (``/primitives/active``) are given to the table, and so are the sightings of the
object the games are about (``/vision/<object>``) when the task's table reads play from them (hockey's
shots). With ``games`` > 0 it prints the totals after that many games and exits 0, which ends a cell
where it is required. What it prints is from what the cell published, so it reports a person's games,
the agent's, or a replayed bag's the same way.

    ros2 run lfo_primitives_ros game_report --ros-args -p games:=10
    ros2 run lfo_primitives_ros game_report --ros-args -p task:=hockey -p games:=3
"""

from __future__ import annotations

import sys

from nav_msgs.msg import Odometry
from rclpy.node import Node

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.endpoints import envelope_subscription, subscription
from lfo_msgs_py.ros.params import Param, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.values import ActivePrimitive, GameEvent
from lfo_primitives_ros.bindings import declare_task

PARAMS = (
    Param(name='games', type=int, default=0, low=0, high=100_000,
          description='Exit after this many games, with the totals; 0 reports until stopped.'),
)


class GameReportNode(Node):
    def __init__(self) -> None:
        super().__init__('game_report')
        task = declare_task(self)
        config = declare_parameters(self, (*task.report_params, *PARAMS))
        self._games = config['games']
        self._report = task.make_report(config)
        self._malformed = 0
        self.finished = False
        envelope_subscription(self, task.game_events, GameEvent, self._on_event)
        envelope_subscription(self, topics.PRIMITIVE_ACTIVE, ActivePrimitive, self._report.on_decision)
        if self._report.watches_object:
            self._object = topics.vision_topic(task.referee_object)
            subscription(self, self._object, self._on_sighting)

    def _on_sighting(self, msg: Odometry) -> None:
        try:
            state = codecs.object_state_from_msg(msg)
        except codecs.EncodingError as error:
            if not self._malformed:
                self.get_logger().warn(f'ignoring malformed {self._object.name} messages: {error} (logged once; counted)')
            self._malformed += 1
            return
        self._report.on_sighting(state)

    def _on_event(self, event: GameEvent) -> None:
        row = self._report.on_event(event)
        if row is None:
            return
        print(row, flush=True)
        if self._games and self._report.finished >= self._games and not self.finished:
            print(self._report.totals(), flush=True)
            self.finished = True

    def destroy_node(self) -> None:
        if not self.finished and self._report.finished:
            print(self._report.table(), flush=True)  # stopped early: what was played
        super().destroy_node()


def main() -> None:
    sys.exit(run_node(GameReportNode, name='game_report'))
