"""The air hockey task's binding: what the framework's shared nodes need to serve the hockey cell.

ISSUE-13 SKELETON (branch h13-base): every field marked PENDING is filled by the helper named beside
it; nothing marked PENDING may reach main.
"""

from __future__ import annotations

import functools
import math
from collections import Counter
from collections.abc import Callable, Mapping
from typing import Any, NoReturn

from nav_msgs.msg import Odometry
from rclpy.node import Node

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.config import ConfigNotFound, resolve_config_path
from lfo_msgs_py.ros.endpoints import subscription
from lfo_msgs_py.ros.params import Param, ParameterError
from lfo_msgs_py.values import ObjectState
from lfo_primitives_ros.bindings import RecognizerInput, TaskBinding
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase
from lfo_primitives_ros.hockey import task
from lfo_primitives_ros.hockey.arm_driver import ArmDriverParams, Workspace
from lfo_primitives_ros.hockey.controllers import CONTROLLER_PARAMS, HockeyController, controller_maker
from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_primitives_ros.hockey.kinematics import ArmKinematics
from lfo_primitives_ros.hockey.models import EnvironmentModels, ExactModels, LearnedModels
from lfo_primitives_ros.hockey.recognition import HockeyRecognizer
from lfo_primitives_ros.hockey.table import Table, TableError, load_table

__all__ = ['BINDING', 'HockeyObservations']

PUCK = topics.vision_topic('puck')
PERSON_PADDLE = topics.vision_topic('person_paddle')


def _pending(part: str) -> Any:
    def fail(*_: Any, **__: Any) -> NoReturn:
        raise ParameterError(f'the hockey binding has no {part} yet (issue 13 work in progress)')
    return fail


_TABLE_PARAM = Param(name='table', type=str, default='hockey/table.yaml',
                     description='The table file; a relative path is looked up in the installed config directory.')


def _table(config: Mapping[str, Any]) -> Table:
    try:
        return load_table(resolve_config_path(config['table']))
    except (TableError, ConfigNotFound) as error:
        raise ParameterError(f"parameter 'table': {error}") from None


class HockeyObservations:
    """The agent's view: the puck per /vision/puck sighting, paired with its own paddle from /hockey/paddle_state.

    The robot's paddle is the arm driver's forward kinematics of the measured joints (100 Hz): the head
    camera mostly cannot see it under the hand, and the driver's is what the arm's commands are made
    against. Until a paddle state has come the paddle is NaN (no state to decide in). A message that does
    not decode, or in another frame than the table's, is counted and logged once, never acted on.
    """

    def __init__(self, node: Node, on_observation: Callable[[task.Observation], None]) -> None:
        self._node = node
        self._on_observation = on_observation
        self.rejected: Counter[str] = Counter()
        self.latest: task.Observation | None = None
        self._paddle = (math.nan, math.nan)
        subscription(node, PUCK, self._puck)
        subscription(node, topics.HOCKEY_PADDLE_STATE, self._paddle_state)

    def _decode(self, topic: str, msg: Odometry) -> ObjectState | None:
        try:
            state = codecs.object_state_from_msg(msg)
            if state.frame_id != frames.TABLE:
                raise codecs.EncodingError(f"frame {state.frame_id!r} is not the table's ({frames.TABLE!r})")
        except codecs.EncodingError as error:
            if not self.rejected[topic]:
                self._node.get_logger().warn(f'ignoring malformed {topic} messages: {error} (logged once; counted)')
            self.rejected[topic] += 1
            return None
        return state

    def _paddle_state(self, msg: Odometry) -> None:
        state = self._decode(topics.HOCKEY_PADDLE_STATE.name, msg)
        if state is not None:
            self._paddle = (state.x, state.y)

    def _puck(self, msg: Odometry) -> None:
        puck = self._decode(PUCK.name, msg)
        if puck is None:
            return
        self.latest = obs = task.Observation(stamp_ns=puck.stamp_ns, puck_x=puck.x, puck_y=puck.y, puck_vx=puck.vx,
                                             puck_vy=puck.vy, paddle_x=self._paddle[0], paddle_y=self._paddle[1])
        self._on_observation(obs)


def _recognizer(config: Mapping[str, Any], follow_games: bool) -> HockeyRecognizer:
    return HockeyRecognizer(_table(config), follow_games=follow_games)


@functools.cache
def _reach(urdf: str, table: Table) -> Workspace:
    """The arm driver's workspace on this table (mapped by inverse kinematics: seconds, so once per process)."""
    try:
        kinematics = ArmKinematics(Humanoid(resolve_config_path(urdf)))
    except (ConfigNotFound, OSError, ValueError) as error:
        raise ParameterError(f"parameter 'urdf': {error}") from None
    return Workspace(ArmDriverParams(table_length_m=table.length, table_width_m=table.width,
                                     paddle_radius_m=table.mallet_radius), kinematics)


@functools.cache
def _models(kind: str, database: str, table: Table) -> EnvironmentModels:
    if kind == 'exact':
        return ExactModels(table)
    try:
        with PrimitiveDatabase(database, task='hockey') as db:
            return LearnedModels.from_database(db)
    except (DatabaseError, OSError, ValueError) as error:
        raise ParameterError(f"parameter 'database': the learned models cannot be made from {database}: {error}") from None


def _controller(kind: str, config: Mapping[str, Any]) -> HockeyController:
    table = _table(config)
    maker = controller_maker(table, _models(config['models'], config['database'], table), _reach(config['urdf'], table))
    try:
        return maker(kind, config)
    except ValueError as error:
        raise ParameterError(str(error)) from None


def _robot_paddle(recognizer: HockeyRecognizer, msg: Odometry) -> list[Any]:
    paddle = codecs.object_state_from_msg(msg)
    return recognizer.on_robot_paddle(paddle.stamp_ns, paddle.x, paddle.y, paddle.vx, paddle.vy)


BINDING = TaskBinding(
    name='hockey',
    kinds=task.KINDS,
    state_names=task.STATE_NAMES,
    game_events=topics.HOCKEY_GAME_EVENTS,
    # The robot's paddle is mostly below the head camera's view: where it was comes from the arm (its joints and
    # their forward kinematics, /hockey/paddle_state), the tracker's rare sightings of it are kept too.
    demonstration_topics=(PUCK.name, topics.vision_topic('robot_paddle').name, topics.vision_topic('person_paddle').name,
                          topics.HOCKEY_JOINT_STATES.name, topics.HOCKEY_PADDLE_STATE.name, topics.HOCKEY_GAME_EVENTS.name),
    observe=lambda node, callback, full_state: HockeyObservations(node, callback),
    command_topic=topics.HOCKEY_PADDLE_TRAJECTORY,
    command_to_msg=codecs.paddle_trajectory_to_msg,
    controller_params=CONTROLLER_PARAMS,
    make_controller=_controller,
    recognizer_params=(_TABLE_PARAM,),
    make_recognizer=_recognizer,
    # The person's play from what the cell sees of it; the robot's paddle (for its impacts' samples) from its arm.
    recognizer_inputs=(
        RecognizerInput(topic=PUCK, feed=lambda recognizer, msg: recognizer.on_puck(codecs.object_state_from_msg(msg))),
        RecognizerInput(topic=PERSON_PADDLE,
                        feed=lambda recognizer, msg: recognizer.on_person_paddle(codecs.object_state_from_msg(msg))),
        RecognizerInput(topic=topics.HOCKEY_PADDLE_STATE, feed=_robot_paddle, required=False),
    ),
    recognition_tolerance_s=0.1,
    referee_object='puck',
    referee_clock=topics.HOCKEY_JOINT_STATES,              # hockey-cell may choose another
    referee_clock_stamp=_pending('referee clock'),         # PENDING hockey-cell
    referee_params=(),                                     # PENDING hockey-cell
    make_referee=_pending('referee'),                      # PENDING hockey-cell
    tracked_objects=('puck', 'robot_paddle', 'person_paddle'),
    scene_params=(),                                       # PENDING hockey-cell
    make_scene=_pending('scene drawing'),                  # PENDING hockey-cell
)
