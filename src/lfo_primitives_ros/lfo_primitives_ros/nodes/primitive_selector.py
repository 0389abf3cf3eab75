"""``primitive_selector``: chooses the primitive to run and its sub-goal, from the primitive database.

Task-generic: the task (``task:=maze``, see :mod:`lfo_primitives_ros.bindings`) brings its kinds,
the names of its selection state (the length of ``weights``), the topics it is observed on and
the topic its games are judged on.

At each observation while a game runs, if no primitive is running, it selects one (paper, section
3: the kind of the nearest data point under the weighted distance, the sub-goal by locally
weighted learning over the nearest points of that kind) and publishes it on ``/primitives/active``.
A primitive ends when its controller reports on ``/primitives/status``, at its kind's time limit
(``time_limit_s.<kind>``), or, with ``preempt_on_new_kind``, when another kind is selected. Between
games, after a fall and while nothing can be decided, it publishes an idle primitive (empty kind):
every controller goes quiet and the driver holds the board where it is (level, before any play).

    ros2 run lfo_primitives_ros primitive_selector --ros-args -p database:=var/maze/observed.db \
        --params-file config/maze/agent.yaml

With ``practice.enabled`` it selects by value instead (learning from practice,
:mod:`lfo_primitives_ros.framework.practice`): the lowest ``Q + lambda d`` among the nearest points,
sub-goals weighted by value, and every decision carries what
``practice_learner`` needs to learn from it.

The database is reread whenever its revision changes (the recogniser or the learner wrote to it),
in the background, so the cell never pauses; an empty database is reported on ``/diagnostics`` and
waited for. A file that is not a primitive database, of another schema version, or of another task
(a hockey database given to a maze selector), or built for another environment than the task's
file (the maze's ``layout``, the hockey's ``table``) or recording none, stops the node at start
(exit code 2) with the file and the problem named.

Only points usable from the state are selected from: the task binding's reachability (the maze: no
point across a wall from the marble, none whose way from it passes over a hole). A primitive its
controller reports over within ``at_once_s`` of its decision leaves the state as it was; the decisions
after it do not use the points it was made from (:mod:`lfo_primitives_ros.framework.executive`).
"""

from __future__ import annotations

import sys
import threading
import time
from collections import deque
from typing import Any

from rclpy.node import Node

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import envelope_subscription, publisher
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.values import GameEvent, GameEventKind, PrimitiveOutcome
from lfo_primitives_ros.bindings import TaskBinding, declare_task, task_environment
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase
from lfo_primitives_ros.framework.executive import Executive, ExecutiveParams, executive_params
from lfo_primitives_ros.framework.practice import PracticeParams, ValueSelector, practice_params
from lfo_primitives_ros.framework.selection import SelectionError, SelectionParams, Selector, selection_params

_PRACTICE = PracticeParams()


def _params(task: TaskBinding) -> tuple[Param, ...]:
    return (
        Param(name='database', type=str, description='The primitive database file (SQLite).'),
        Param(name='weights', type=list[float], length=len(task.state_names), low=0.0, high=1e6,
              description=f'Weight of each state dimension in the distance: {", ".join(task.state_names)}.'),
        Param(name='alpha', type=float, default=SelectionParams.alpha, low=0.0, high=1e12,
              description='LWL kernel width K(d) = exp(-alpha d^2).'),
        Param(name='n', type=int, default=SelectionParams.n, low=1, high=1000,
              description='Points of the chosen kind the sub-goal averages.'),
        Param(name='vote', type=int, default=SelectionParams.vote, low=1, high=1000,
              description='1: the nearest point chooses the kind; N: a vote among the N nearest.'),
        task.environment_param,
        Param(name='preempt_on_new_kind', type=bool, default=ExecutiveParams.preempt_on_new_kind,
              description='End the running primitive as soon as the state selects another kind.'),
        Param(name='at_once_s', type=float, default=ExecutiveParams.at_once_s, low=0.0, high=10.0,
              description='A primitive reported over this soon after its decision ended at once: the next decisions '
                          'do not use its points.'),
        Param(name='reload_period_s', type=float, default=1.0, low=0.05, high=3600.0,
              description='How often the database revision is checked (wall s).'),
        *(Param(name=f'time_limit_s.{kind}', type=float, default=ExecutiveParams.default_time_limit_s, low=0.1, high=600.0,
                description=f'The longest a {kind} primitive runs before a new decision.') for kind in task.kinds),
        Param(name='practice.enabled', type=bool, default=False,
              description='Select by value (learning from practice) instead of by the nearest point alone.'),
        Param(name='practice.candidates', type=int, default=_PRACTICE.candidates, low=1, high=1000,
              description='The nearest points a decision by value chooses among.'),
        Param(name='practice.distance_cost_s', type=float, default=_PRACTICE.distance_cost_s, low=0.0, high=1e6,
              description='Seconds of expected cost per unit of weighted distance from where an action was done.'),
        Param(name='practice.value_temperature_s', type=float, default=_PRACTICE.value_temperature_s, low=1e-3,
              high=1e3, description='How much lower-cost candidates count for more in the sub-goal (s).'),
    )


class PrimitiveSelectorNode(Node):
    def __init__(self) -> None:
        super().__init__('primitive_selector')
        task = declare_task(self)
        config = declare_parameters(self, _params(task))
        self._environment = task_environment(task, config)
        self._reachable = task.make_reachability(config) if task.make_reachability is not None else None
        try:
            self._database = PrimitiveDatabase(config['database'], task=task.name, environment=self._environment)
            self._task = task.name  # the reload thread opens its own connection (one per thread, as sqlite3 wants)
            self._params = selection_params(config)
        except (DatabaseError, ValueError) as error:
            raise ParameterError(f"parameter 'database': {error}") from None
        self._practice = practice_params(config) if config['practice.enabled'] else None
        self._executive_params = executive_params(config, task.kinds)
        # Numbered from the clock, so a restarted selector never reuses a number still in /primitives/status.
        self._executive = Executive(None, self._executive_params, first_sequence=time.time_ns() // 1_000_000)
        self._database_problem = ''
        self._selection_problem = 'database not read yet'
        self._loading = False
        self._revision = -1
        self._playing = False
        self._idle_published = False
        self._decisions = 0
        self._decision_s: deque[float] = deque(maxlen=600)
        self._active_pub = publisher(self, topics.PRIMITIVE_ACTIVE)
        self._status_pub = publisher(self, topics.PRIMITIVE_STATUS)
        envelope_subscription(self, topics.PRIMITIVE_STATUS, PrimitiveOutcome, self._on_status)
        envelope_subscription(self, task.game_events, GameEvent, self._on_game_event)
        self._observations = task.observe(self, self._on_observation, True)
        self._reload()
        self.create_timer(config['reload_period_s'], self._reload)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id='primitive_database', tasks={'selection': self._health})
        self._publish_idle()

    # -- the database --------------------------------------------------------------------------
    def _reload(self) -> None:
        """Start rereading the database if its revision changed; the current selector keeps deciding.

        A failed read is retried at the next period. The database is added to while the selector
        runs (by the recogniser, the learner); a file deleted and rebuilt under the same name is not
        followed (SQLite's WAL files belong to the old one), so rebuild with the selector stopped.
        """
        if self._loading:
            return
        try:
            revision = self._database.revision
        except DatabaseError as error:
            self._database_problem = str(error)
            return
        self._database_problem = ''
        if revision == self._revision:
            return
        self._loading = True
        threading.Thread(target=self._load, args=(revision,), name='database-reload', daemon=True).start()

    def _load(self, revision: int) -> None:
        try:
            with PrimitiveDatabase(self._database.path, task=self._task, environment=self._environment) as database:
                points = database.snapshot()
            selector = Selector(points, self._params, reachable=self._reachable) if self._practice is None \
                else ValueSelector(points, self._params, self._practice, reachable=self._reachable)
        except (DatabaseError, SelectionError) as error:
            if str(error) != self._selection_problem:  # retried every period: say it once
                kept = 'keeping the points read before' if self._executive.selector else 'holding the board'
                self.get_logger().error(f'cannot select from {self._database.path}: {error}; {kept}')
            self._selection_problem = str(error)
        else:
            self._executive.selector = selector  # one reference swap: decisions carry on
            self._selection_problem = ''
            self._revision = revision
            self.get_logger().info(f'{len(selector.points)} primitives from {self._database.path} '
                                   f'(revision {selector.revision})')
        finally:
            self._loading = False

    # -- deciding --------------------------------------------------------------------------------
    def _on_game_event(self, event: GameEvent) -> None:
        # Play is on from a start, a resumption (the maze's marble put back) or a serve (hockey's puck put in play)
        # until any other event: a goal, a failure, the puck out of play, the end of the game.
        self._playing = event.kind in (GameEventKind.STARTED, GameEventKind.RESUMED, GameEventKind.SERVED)
        self._publish_idle()
        self._report_ended(event.stamp_ns)

    def _on_status(self, outcome: PrimitiveOutcome) -> None:
        self._executive.on_outcome(outcome)

    def _on_observation(self, obs: Any) -> None:
        executive = self._executive
        if not self._playing:
            return
        started = time.perf_counter()
        try:
            decision = executive.update(obs.stamp_ns, obs.state)
        except SelectionError as error:
            self._selection_problem = str(error)
            self._publish_idle()
            self._report_ended(obs.stamp_ns)
            return
        self._report_ended(obs.stamp_ns)
        if decision is None:
            return
        self._decision_s.append(time.perf_counter() - started)
        self._decisions += 1
        self._idle_published = False
        self._active_pub.publish(codecs.envelope_to_msg(decision))

    def _report_ended(self, stamp_ns: int) -> None:
        """Outcomes of the primitives the selector ended itself (time limit, preemption, end of play).

        The selector is their only reporter: a controller whose primitive is taken away falls
        quiet without reporting, so every primitive gets exactly one outcome.
        """
        for ended, result in self._executive.ended:
            self._status_pub.publish(codecs.envelope_to_msg(PrimitiveOutcome(
                stamp_ns=stamp_ns, sequence=ended.sequence, kind=ended.kind, result=result,
                detail='ended by the selector')))
        self._executive.ended.clear()

    def _publish_idle(self) -> None:
        if self._idle_published:
            self._executive.stop()
            return
        self._active_pub.publish(codecs.envelope_to_msg(self._executive.idle(self.get_clock().now().nanoseconds)))
        self._idle_published = True

    def _health(self) -> Health:
        durations = sorted(self._decision_s)
        values: dict[str, object] = {
            'database': str(self._database.path), 'revision': self._revision, 'decisions': self._decisions,
            'decision_ms_median': f'{durations[len(durations) // 2] * 1e3:.3f}' if durations else '-',
            'decision_ms_max': f'{durations[-1] * 1e3:.3f}' if durations else '-',
            'playing': self._playing,
        }
        selector, active = self._executive.selector, self._executive.active
        values['points'] = len(selector.points) if selector is not None else 0
        values['active'] = f'{active.kind} #{active.sequence}' if active else 'none'
        problem = self._database_problem or self._selection_problem
        if problem and self._executive.selector is None:
            return Health(level=Level.ERROR, message=f'no decisions, board held: {problem}', values=values)
        if problem:
            return Health(level=Level.WARN, message=f'deciding from the points read before: {problem}', values=values)
        return Health(level=Level.OK, message='selecting', values=values)


def main() -> None:
    sys.exit(run_node(PrimitiveSelectorNode, name='primitive_selector'))
