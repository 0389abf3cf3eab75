"""``practice_learner``: learns from the agent's own play, into the primitive database the cell reads.

Task-generic (``task:=maze``, see :mod:`lfo_primitives_ros.bindings`): the task's binding
(``make_practice``) subscribes to what it learns from and says what a lesson is. The maze learns the
values of its primitives from the selector's decisions and its games (each primitive's cost updates
the points it was made from, the execution becomes a new point marked practice); air hockey learns
its environment models from the robot's own shots (each impact of its paddle and the puck's flight
after it, recognised from what the cell sees, become samples marked practice). Each lesson is one
committed transaction, so ``kill -9`` at any moment loses no committed learning; the selector and the
controllers reread the database when its revision changes and act on what was learned while the cell runs.

    ros2 run lfo_primitives_ros practice_learner --ros-args --params-file config/maze/agent.yaml
"""

from __future__ import annotations

import sys

from rclpy.node import Node

from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_primitives_ros.bindings import declare_task
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase

PARAMS = (
    Param(name='database', type=str, description='The primitive database the cell reads (must exist).'),
    Param(name='period_s', type=float, default=0.1, low=0.01, high=10.0,
          description='How often (s, node clock) complete lessons are stored.'),
)


class PracticeLearnerNode(Node):
    def __init__(self) -> None:
        super().__init__('practice_learner')
        task = declare_task(self)
        config = declare_parameters(self, (*PARAMS, *task.practice_params))
        try:
            self._database = PrimitiveDatabase(config['database'], task=task.name)
        except (DatabaseError, ValueError) as error:
            raise ParameterError(f"parameter 'database': {error}") from None
        self._practice = task.make_practice(self, self._database, config)
        self._problem = ''
        self.create_timer(config['period_s'], self._commit)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id='primitive_database', tasks={'practice': self._health})

    def _commit(self, *, everything: bool = False) -> None:
        try:
            added = self._practice.flush() if everything else self._practice.commit(self.get_clock().now().nanoseconds)
        except (DatabaseError, ValueError, OSError) as error:  # the lesson is lost, the node goes on
            self._problem = f'cannot store a lesson: {error}'
            self.get_logger().error(self._problem)
            return
        self._problem = ''
        if added:
            self.get_logger().info(f'learned {added} lesson(s); {self._practice.lessons} so far')

    def destroy_node(self) -> None:
        self._commit(everything=True)  # stopped (SIGINT, SIGTERM) right after a lesson completed: it still teaches
        self._database.close()
        super().destroy_node()

    def _health(self) -> Health:
        health = self._practice.health()
        values = {'database': str(self._database.path), **health.values}
        if self._problem:
            return Health(level=Level.ERROR, message=self._problem, values=values)
        return Health(level=health.level, message=health.message, values=values)


def main() -> None:
    sys.exit(run_node(PracticeLearnerNode, name='practice_learner'))
