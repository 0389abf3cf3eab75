"""``primitive_recognizer``: recognises primitives in play as it happens and stores them.

Task-generic: the task (``task:=maze``, see :mod:`lfo_primitives_ros.bindings`) brings its
recogniser and the topics it watches (the maze: the marble on ``/vision/marble`` and the board
tilt on ``/maze/joint_states``), and the topic its games are judged on (``/maze/game_events``).
Live or from ``bag_play``, play is cut into the task's primitives; every instance is committed to
the primitive database in its own transaction the moment it ends, then published on
``/primitives/instances``; a crash loses nothing already published, and a running selector picks
the new points up by itself. A new database records the task's environment file (the maze's layout, the
hockey's table); one built for another, or recording none, stops the node at start (exit code 2) with
both named. The environment-model samples the recogniser observes (the hockey's
impacts: paddles, rims, the puck's slowing) are committed as they come, one transaction per message.

    ros2 run lfo_primitives_ros primitive_recognizer --ros-args -p database:=var/maze/observed.db
    ros2 run lfo_primitives_ros bag_play --ros-args -p bag:=bags/maze/demo_1

For recorded demonstrations ``recognize_demonstrations`` does the same without a running graph,
through the same inputs of the binding, so a bag gives the same instances either way.
"""

from __future__ import annotations

import sys
from collections import Counter
from typing import Any

from rclpy.node import Node

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import envelope_subscription, publisher, subscription
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.values import GameEvent, PrimitiveInstance
from lfo_primitives_ros.bindings import RecognizerInput, declare_task, task_environment
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase

PARAMS = (
    Param(name='database', type=str, description='The primitive database file; created if it does not exist.'),
    Param(name='source', type=str, default='live',
          description='What the instances are recorded as coming from (a bag name, live).'),
    Param(name='follow_games', type=bool, default=True,
          description="Recognise only within games (the task's game events); false: all play is one game."),
)

RECORDING_DEPTH = 1000
"""Messages of each input held for the node while it is held up (10 s of the hockey paddle's 100 Hz): its
inputs keep 10, and a recogniser beside busy processes, its disk slow to commit, lost a sighting that way and cut
a replayed demonstration into fewer instances than the file gives. A recorder must lose nothing it was sent."""


class PrimitiveRecognizerNode(Node):
    def __init__(self) -> None:
        super().__init__('primitive_recognizer')
        task = declare_task(self)
        config = declare_parameters(self, (*PARAMS, *task.recognizer_params))
        self._recognition = task.make_recognizer(config, config['follow_games'])
        self._recognition.source = config['source']
        environment = task_environment(task, config)
        try:
            self._database = PrimitiveDatabase(config['database'], create=True, task=task.name, environment=environment)
        except DatabaseError as error:
            raise ParameterError(str(error)) from None
        self._stored: Counter[str] = Counter()
        self._samples: Counter[str] = Counter()
        self.rejected: Counter[str] = Counter()
        self._problem = ''
        self._instances_pub = publisher(self, topics.PRIMITIVE_INSTANCES)
        envelope_subscription(self, task.game_events, GameEvent, self._on_game_event)
        for feed in task.recognizer_inputs:
            subscription(self, feed.topic, lambda msg, feed=feed: self._on_input(feed, msg), depth=RECORDING_DEPTH)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id='primitive_database', tasks={'recognition': self._health})
        self.get_logger().info(f'recognising {task.name} play into {self._database.path} '
                               f'({self._database.count()} instances so far)')

    def _on_input(self, feed: RecognizerInput, msg: Any) -> None:
        try:
            instances = feed.feed(self._recognition, msg)
        except codecs.EncodingError as error:
            if not self.rejected[feed.topic.name]:
                self.get_logger().warn(f'ignoring malformed {feed.topic.name} messages: {error} (logged once; counted)')
            self.rejected[feed.topic.name] += 1
            return
        self._store(instances)
        self._store_samples()

    def _on_game_event(self, event: GameEvent) -> None:
        self._store(self._recognition.on_game_event(event))
        self._store_samples()

    def _store_samples(self) -> None:
        samples = self._recognition.take_samples()
        if not samples:
            return
        try:
            self._database.add_samples(samples)  # one transaction: a few per impact, so at most a few per frame
        except (DatabaseError, ValueError, OSError) as error:
            self._problem = f'cannot store {len(samples)} environment-model samples: {error}'
            self.get_logger().error(self._problem)
            return
        self._samples.update(sample.model for sample in samples)

    def _store(self, instances: list[PrimitiveInstance]) -> None:
        for instance in instances:
            try:
                self._database.add(instance)
            except (DatabaseError, ValueError, OSError) as error:
                self._problem = f'cannot store a {instance.kind} instance: {error}'
                self.get_logger().error(self._problem)
                continue
            self._stored[instance.kind] += 1
            self._instances_pub.publish(codecs.envelope_to_msg(instance))

    def destroy_node(self) -> None:
        self._database.close()
        super().destroy_node()

    def _health(self) -> Health:
        values = {'database': str(self._database.path), 'game': self._recognition.game,
                  **{f'stored {kind}': n for kind, n in sorted(self._stored.items())},
                  **{f'samples {model}': n for model, n in sorted(self._samples.items())},
                  **{f'rejected {topic}': n for topic, n in self.rejected.items()}}
        if self._problem:
            return Health(level=Level.ERROR, message=self._problem, values=values)
        return Health(level=Level.OK, message=f'{sum(self._stored.values())} instances stored', values=values)


def main() -> None:
    sys.exit(run_node(PrimitiveRecognizerNode, name='primitive_recognizer'))
