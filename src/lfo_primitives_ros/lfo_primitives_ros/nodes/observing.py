"""What every maze agent node watches: the marble from vision paired with the board tilt at its time.

The selector, the controllers and the recogniser all act on
:class:`~lfo_primitives_ros.maze.task.Observation` values from ``/vision/marble`` and
``/maze/joint_states``; a message that does not decode is counted and logged once, never acted on.
Controllers steer by the marble alone and pass ``with_tilt=False``: their observations carry NaN
for the tilt, and they are spared decoding the joint states at 240 Hz, once per controller node.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable

from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.endpoints import subscription
from lfo_msgs_py.values import BoardTilt
from lfo_primitives_ros.maze.task import Observation, ObservationAssembler

__all__ = ['MazeObservations']


class MazeObservations:
    def __init__(self, node: Node, on_observation: Callable[[Observation], None], *, with_tilt: bool = True) -> None:
        self._node = node
        self._assembler = ObservationAssembler()
        self._on_observation = on_observation
        self.rejected: Counter[str] = Counter()
        self.latest: Observation | None = None
        subscription(node, topics.vision_topic('marble'), self._marble)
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
            self._reject('/vision/marble', error)
            return
        obs = self._assembler.observe(marble)
        if obs is not None:
            self.latest = obs
            self._on_observation(obs)
