"""``practice_learner``: learns from the agent's own play, into the primitive database the selector reads.

Task-generic (``task:=maze``, see :mod:`lfo_primitives_ros.bindings`, which names the topic its
games are judged on). Watches the selector's decisions (``/primitives/active``, which carry the
state, the points the sub-goal was made from and the selector's value of the state) and the games
(the maze: ``/maze/game_events``: falls, stuck marbles, goals). When a primitive is over (the next decision,
or the goal) its cost (time + 10 s per failure) and the next state's value update the points it
was made from, and the execution becomes a new point marked practice
(:mod:`lfo_primitives_ros.framework.practice`). Each lesson is one committed transaction, so
``kill -9`` at any moment loses no committed learning; the selector rereads the database when its
revision changes and decides with what was learned while the cell runs.

    ros2 run lfo_primitives_ros practice_learner --ros-args --params-file config/maze/agent.yaml

The selector must select by value (``practice.enabled: true``); decisions of an observation-only
selector carry no values and teach nothing (reported on ``/diagnostics``).
"""

from __future__ import annotations

import sys

from rclpy.node import Node

from lfo_msgs_py import topics
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import envelope_subscription
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.values import ActivePrimitive, GameEvent
from lfo_primitives_ros.bindings import declare_task
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase
from lfo_primitives_ros.framework.practice import Learner, LearningParams, learning_params

_DEFAULTS = LearningParams()

PARAMS = (
    Param(name='database', type=str, description='The primitive database the selector reads (must exist).'),
    Param(name='learning_rate', type=float, default=_DEFAULTS.learning_rate, low=0.001, high=1.0,
          description='How far one experience moves a value towards its target.'),
    Param(name='merge_distance', type=float, default=_DEFAULTS.merge_distance, low=0.0, high=1e3,
          description='An execution this near (weighted distance) a point it was made from adds no new point.'),
    Param(name='source', type=str, default=_DEFAULTS.source, description='The source the practice points are marked with.'),
    Param(name='settle_s', type=float, default=1.0, low=0.0, high=10.0,
          description='How long (s, node clock) decisions and game events wait for each other before learning; '
                      "more than the referee's vanish_s, which it stamps a fall with before it publishes it."),
    Param(name='period_s', type=float, default=0.1, low=0.01, high=10.0,
          description='How often (s, node clock) complete experiences are learned.'),
)


class PracticeLearnerNode(Node):
    def __init__(self) -> None:
        super().__init__('practice_learner')
        task = declare_task(self)
        config = declare_parameters(self, PARAMS)
        try:
            database = PrimitiveDatabase(config['database'], task=task.name)
            params = learning_params(config)
        except (DatabaseError, ValueError) as error:
            raise ParameterError(f"parameter 'database': {error}") from None
        self._learner = Learner(database, params, settle_ns=round(config['settle_s'] * 1e9))
        self._problem = ''
        self._decisions = self._valueless = 0
        envelope_subscription(self, topics.PRIMITIVE_ACTIVE, ActivePrimitive, self._on_decision)
        envelope_subscription(self, task.game_events, GameEvent, self._learner.add)
        self.create_timer(config['period_s'], self._commit)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id='primitive_database', tasks={'practice': self._health})
        self.get_logger().info(f'learning into {database.path} ({database.count()} points so far)')

    def _on_decision(self, decision: ActivePrimitive) -> None:
        if decision.kind:
            self._decisions += 1
            self._valueless += decision.expected_cost_s < 0
        self._learner.add(decision)

    def _commit(self, *, everything: bool = False) -> None:
        try:
            added = self._learner.flush() if everything else self._learner.commit(self.get_clock().now().nanoseconds)
        except (DatabaseError, ValueError, OSError) as error:  # the lesson is lost, the node goes on
            self._problem = f'cannot store a lesson: {error}'
            self.get_logger().error(self._problem)
            return
        self._problem = ''
        if added:
            self.get_logger().info(f'learned from {len(added)} primitive(s); {self._learner.lessons} lessons so far')

    def destroy_node(self) -> None:
        self._commit(everything=True)  # stopped (SIGINT, SIGTERM) right after a goal: that game still teaches
        self._learner.database.close()
        super().destroy_node()

    def _health(self) -> Health:
        values = {'database': str(self._learner.database.path), 'lessons': self._learner.lessons,
                  'game': self._learner.tracker.game, 'decisions seen': self._decisions,
                  'decisions without values': self._valueless, 'late items dropped': self._learner.tracker.late}
        if self._problem:
            return Health(level=Level.ERROR, message=self._problem, values=values)
        if self._valueless:
            return Health(level=Level.WARN, values=values,
                          message='decisions without values: is the selector practising (practice.enabled)?')
        return Health(level=Level.OK, message=f'{self._learner.lessons} lessons learned', values=values)


def main() -> None:
    sys.exit(run_node(PracticeLearnerNode, name='practice_learner'))
