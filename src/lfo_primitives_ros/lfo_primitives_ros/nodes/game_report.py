"""``game_report``: prints a results table of the games a cell plays, and can end the run after N.

Task-generic (``task:=maze``, see :mod:`lfo_primitives_ros.bindings`): it watches the task's game
events (the maze: ``/maze/game_events``) and prints one row per finished game (time, falls, stuck events,
10 s penalties, cost, completed) as it ends; with ``games`` > 0 it prints the totals after that
many games and exits 0, which ends a cell where it is required. What it prints is from the events
alone, so it reports a person's games, the agent's, or a replayed bag's the same way.

    ros2 run lfo_primitives_ros game_report --ros-args -p games:=10
"""

from __future__ import annotations

import sys

from rclpy.node import Node

from lfo_msgs_py.ros.endpoints import envelope_subscription
from lfo_msgs_py.ros.params import Param, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.values import GameEvent
from lfo_primitives_ros.bindings import declare_task
from lfo_primitives_ros.framework.games import GameTally, format_table

PARAMS = (
    Param(name='games', type=int, default=0, low=0, high=100_000,
          description='Exit after this many games, with the totals; 0 reports until stopped.'),
)


class GameReportNode(Node):
    def __init__(self) -> None:
        super().__init__('game_report')
        task = declare_task(self)
        self._games = declare_parameters(self, PARAMS)['games']
        self._tally = GameTally()
        self.finished = False
        envelope_subscription(self, task.game_events, GameEvent, self._on_event)

    def _on_event(self, event: GameEvent) -> None:
        record = self._tally.on_event(event)
        if record is None:
            return
        print(format_table([record], header=len(self._tally.records) == 1, total=False), flush=True)
        if self._games and len(self._tally.records) >= self._games:
            print(format_table(self._tally.records, header=False, rows=False), flush=True)
            self.finished = True

    def destroy_node(self) -> None:
        if not self.finished and self._tally.records:
            print(format_table(self._tally.records), flush=True)  # stopped early: what was played
        super().destroy_node()


def main() -> None:
    sys.exit(run_node(GameReportNode, name='game_report'))
