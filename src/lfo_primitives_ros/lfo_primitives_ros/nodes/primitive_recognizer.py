"""``primitive_recognizer``: recognises primitives in play as it happens and stores them.

Watches the marble (``/vision/marble``), the board tilt (``/maze/joint_states``) and the games
(``/maze/game_events``), live or from ``bag_play``, and cuts play into the task's primitives
(:mod:`lfo_primitives_ros.maze.recognition`). Every instance is committed to the primitive database
in its own transaction the moment it ends, then published on ``/primitives/instances``; a crash
loses nothing already published, and a running selector picks the new points up by itself.

    ros2 run lfo_primitives_ros primitive_recognizer --ros-args -p database:=var/maze/observed.db
    ros2 run lfo_primitives_ros bag_play --ros-args -p bag:=bags/maze/demo_1

For recorded demonstrations ``recognize_demonstrations`` does the same without a running graph.
"""

from __future__ import annotations

import sys
from collections import Counter

from rclpy.node import Node

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.diagnostics import DiagnosticsPublisher, Health, Level
from lfo_msgs_py.ros.endpoints import envelope_subscription, publisher
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.ros.runner import run_node
from lfo_msgs_py.values import GameEvent, PrimitiveInstance
from lfo_primitives_ros.bringup.description import resolve_config_path
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase
from lfo_primitives_ros.maze.layout import LayoutError, load_layout
from lfo_primitives_ros.maze.recognition import MazeRecognizer, PlayObserver
from lfo_primitives_ros.maze.task import ContactParams, Observation
from lfo_primitives_ros.nodes.observing import MazeObservations

PARAMS = (
    Param(name='database', type=str, description='The primitive database file; created if it does not exist.'),
    Param(name='layout', type=str, default='maze/layouts/serpentine.yaml',
          description='Layout file; a relative path is looked up in the installed config directory.'),
    Param(name='source', type=str, default='live',
          description='What the instances are recorded as coming from (a bag name, live).'),
    Param(name='follow_games', type=bool, default=True,
          description='Recognise only within games (/maze/game_events); false: all play is one game.'),
)


class PrimitiveRecognizerNode(Node):
    def __init__(self) -> None:
        super().__init__('primitive_recognizer')
        config = declare_parameters(self, PARAMS)
        try:
            layout = load_layout(resolve_config_path(config['layout']))
            self._database = PrimitiveDatabase(config['database'], create=True)
        except (LayoutError, DatabaseError) as error:
            raise ParameterError(str(error)) from None
        self._observer = PlayObserver(MazeRecognizer(layout, ContactParams(), source=config['source']),
                                      follow_games=config['follow_games'])
        self._stored: Counter[str] = Counter()
        self._problem = ''
        self._instances_pub = publisher(self, topics.PRIMITIVE_INSTANCES)
        envelope_subscription(self, topics.MAZE_GAME_EVENTS, GameEvent, self._on_game_event)
        self._observations = MazeObservations(self, self._on_observation)
        self._diagnostics = DiagnosticsPublisher(self, hardware_id='primitive_database', tasks={'recognition': self._health})
        self.get_logger().info(f'recognising into {self._database.path} ({self._database.count()} instances so far)')

    def _on_observation(self, obs: Observation) -> None:
        self._store(self._observer.on_observation(obs))

    def _on_game_event(self, event: GameEvent) -> None:
        self._store(self._observer.on_game_event(event))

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
        values = {'database': str(self._database.path), 'game': self._observer.recognizer.game,
                  **{f'stored {kind}': n for kind, n in sorted(self._stored.items())},
                  **{f'rejected {topic}': n for topic, n in self._observations.rejected.items()}}
        if self._problem:
            return Health(level=Level.ERROR, message=self._problem, values=values)
        return Health(level=Level.OK, message=f'{sum(self._stored.values())} instances stored', values=values)


def main() -> None:
    sys.exit(run_node(PrimitiveRecognizerNode, name='primitive_recognizer'))
