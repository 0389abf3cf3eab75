"""The maze task's binding: what the framework's shared nodes need to serve the marble maze.

Every maze node acts on :class:`~lfo_primitives_ros.maze.task.Observation` values: the marble from
``/vision/marble`` paired with the board tilt from ``/maze/joint_states`` at its time. A message
that does not decode is counted and logged once, never acted on. Controllers steer by the marble
alone (``full_state=False``): their observations carry NaN for the tilt, and they are spared
decoding the joint states at 240 Hz, once per controller node.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Mapping
from typing import Any

from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.config import ConfigNotFound, resolve_config_path
from lfo_msgs_py.ros.endpoints import subscription
from lfo_msgs_py.ros.params import Param, ParameterError
from lfo_msgs_py.values import BoardTilt
from lfo_primitives_ros.bindings import RecognizerInput, TaskBinding
from lfo_primitives_ros.maze import task
from lfo_primitives_ros.maze.controllers import ControllerParams, controller_maker
from lfo_primitives_ros.maze.layout import Layout, LayoutError, load_layout
from lfo_primitives_ros.maze.recognition import MazeRecognizer, PlayObserver
from lfo_primitives_ros.maze.scene import MazeScene
from lfo_primitives_ros.maze.task import ContactParams, Observation, ObservationAssembler

__all__ = ['BINDING', 'MazeObservations']

MARBLE = topics.vision_topic('marble')


class MazeObservations:
    def __init__(self, node: Node, on_observation: Callable[[Observation], None], *, with_tilt: bool = True) -> None:
        self._node = node
        self._assembler = ObservationAssembler()
        self._on_observation = on_observation
        self.rejected: Counter[str] = Counter()
        self.latest: Observation | None = None
        subscription(node, MARBLE, self._marble)
        if with_tilt:
            subscription(node, topics.MAZE_JOINT_STATES, self._tilt)
        else:
            self._assembler.on_tilt(BoardTilt(stamp_ns=0, x=math.nan, y=math.nan))

    def _reject(self, topic: str, error: Exception) -> None:
        if not self.rejected[topic]:
            self._node.get_logger().warn(f'ignoring malformed {topic} messages: {error} (logged once; counted)')
        self.rejected[topic] += 1

    def _tilt(self, msg: JointState) -> None:
        try:
            tilt = codecs.board_tilt_from_msg(msg)
        except codecs.EncodingError as error:
            self._reject(topics.MAZE_JOINT_STATES.name, error)
            return
        self._assembler.on_tilt(tilt)

    def _marble(self, msg: Odometry) -> None:
        try:
            marble = codecs.object_state_from_msg(msg)
        except codecs.EncodingError as error:
            self._reject(MARBLE.name, error)
            return
        obs = self._assembler.observe(marble)
        if obs is not None:
            self.latest = obs
            self._on_observation(obs)


_LAYOUT_PARAM = Param(name='layout', type=str, default='maze/layouts/serpentine.yaml',
                      description='Layout file; a relative path is looked up in the installed config directory.')


def _layout(config: Mapping[str, Any]) -> Layout:
    try:
        return load_layout(resolve_config_path(config['layout']))
    except (LayoutError, ConfigNotFound) as error:
        raise ParameterError(f"parameter 'layout': {error}") from None


def _recognizer(config: Mapping[str, Any], follow_games: bool) -> PlayObserver:
    return PlayObserver(MazeRecognizer(_layout(config), ContactParams(), source='live'), follow_games=follow_games)


_DEFAULTS = ControllerParams()

BINDING = TaskBinding(
    name='maze',
    kinds=task.KINDS,
    state_names=task.STATE_NAMES,
    game_events=topics.MAZE_GAME_EVENTS,
    demonstration_topics=(MARBLE.name, topics.MAZE_JOINT_STATES.name, topics.MAZE_KNOBS.name,
                          topics.MAZE_GAME_EVENTS.name, topics.SCENE_MARKERS.name),
    observe=lambda node, callback, full_state: MazeObservations(node, callback, with_tilt=full_state),
    command_topic=topics.MAZE_TILT_COMMANDS,
    command_to_msg=codecs.tilt_command_to_msg,
    controller_params=(
        _LAYOUT_PARAM,
        Param(name='max_tilt', type=float, default=_DEFAULTS.max_tilt, low=0.001, high=0.1,
              description="The largest tilt (rad) commanded; keep it below the driver's max_tilt."),
        Param(name='velocity_gain', type=float, default=_DEFAULTS.velocity_gain, low=0.0, high=100.0,
              description='Acceleration asked per m/s of velocity error (1/s).'),
        Param(name='press', type=float, default=_DEFAULTS.press, low=0.0, high=1.0,
              description='Acceleration (m/s^2) pressing the marble onto the wall it rolls on.'),
    ),
    make_controller=lambda kind, config: controller_maker(_layout(config))(kind, config),
    recognizer_params=(_LAYOUT_PARAM,),
    make_recognizer=_recognizer,
    recognizer_inputs=(
        RecognizerInput(topic=MARBLE, feed=lambda observer, msg: observer.on_marble(codecs.object_state_from_msg(msg))),
        RecognizerInput(topic=topics.MAZE_JOINT_STATES,
                        feed=lambda observer, msg: observer.on_tilt(codecs.board_tilt_from_msg(msg))),
    ),
    tracked_objects=('marble',),
    scene_params=(_LAYOUT_PARAM,),
    make_scene=lambda config: MazeScene(_layout(config)),
)
