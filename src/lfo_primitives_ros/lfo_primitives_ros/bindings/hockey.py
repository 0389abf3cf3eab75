"""The air hockey task's binding: what the framework's shared nodes need to serve the hockey cell.

ISSUE-13 SKELETON (branch h13-base): every field marked PENDING is filled by the helper named beside
it; nothing marked PENDING may reach main.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from typing import Any, NoReturn

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.config import ConfigNotFound, resolve_config_path
from lfo_msgs_py.ros.params import Param, ParameterError
from lfo_primitives_ros.bindings import TaskBinding
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase
from lfo_primitives_ros.hockey import task
from lfo_primitives_ros.hockey.arm_driver import ArmDriverParams, Workspace
from lfo_primitives_ros.hockey.controllers import CONTROLLER_PARAMS, HockeyController, controller_maker
from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_primitives_ros.hockey.kinematics import ArmKinematics
from lfo_primitives_ros.hockey.models import EnvironmentModels, ExactModels, LearnedModels
from lfo_primitives_ros.hockey.referee import HockeyReferee, RefereeParams, referee_params
from lfo_primitives_ros.hockey.report import HockeyReport
from lfo_primitives_ros.hockey.scene import HockeyScene
from lfo_primitives_ros.hockey.table import Table, TableError, load_table

__all__ = ['BINDING']

PUCK = topics.vision_topic('puck')


def _pending(part: str) -> Any:
    def fail(*_: Any, **__: Any) -> NoReturn:
        raise ParameterError(f'the hockey binding has no {part} yet (issue 13 work in progress)')
    return fail


_TABLE_PARAM = next(param for param in CONTROLLER_PARAMS if param.name == 'table')
"""The table file, as the controllers take it: the referee, the scene and the report read the same one."""


@functools.cache
def _table(path: str) -> Table:
    try:
        return load_table(resolve_config_path(path))
    except (TableError, ConfigNotFound) as error:
        raise ParameterError(f"parameter 'table': {error}") from None


def _referee(config: Mapping[str, Any]) -> HockeyReferee:
    table = _table(config['table'])
    try:
        return HockeyReferee(table, referee_params(config))
    except ValueError as error:
        raise ParameterError(str(error)) from None


_REFEREE = RefereeParams()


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
        with PrimitiveDatabase(database) as db:
            return LearnedModels.from_database(db)
    except (DatabaseError, OSError, ValueError) as error:
        raise ParameterError(f"parameter 'database': the learned models cannot be made from {database}: {error}") from None


def _controller(kind: str, config: Mapping[str, Any]) -> HockeyController:
    table = _table(config['table'])
    maker = controller_maker(table, _models(config['models'], config['database'], table), _reach(config['urdf'], table))
    try:
        return maker(kind, config)
    except ValueError as error:
        raise ParameterError(str(error)) from None


BINDING = TaskBinding(
    name='hockey',
    kinds=task.KINDS,
    state_names=task.STATE_NAMES,
    game_events=topics.HOCKEY_GAME_EVENTS,
    # The robot's paddle is mostly below the head camera's view: where it was comes from the arm (its joints and
    # their forward kinematics, /hockey/paddle_state), the tracker's rare sightings of it are kept too.
    demonstration_topics=(PUCK.name, topics.vision_topic('robot_paddle').name, topics.vision_topic('person_paddle').name,
                          topics.HOCKEY_JOINT_STATES.name, topics.HOCKEY_PADDLE_STATE.name, topics.HOCKEY_GAME_EVENTS.name),
    observe=_pending('observations'),                      # PENDING hockey-recognition
    command_topic=topics.HOCKEY_PADDLE_TRAJECTORY,
    command_to_msg=codecs.paddle_trajectory_to_msg,
    controller_params=CONTROLLER_PARAMS,
    make_controller=_controller,
    recognizer_params=(),                                  # PENDING hockey-recognition
    make_recognizer=_pending('recogniser'),                # PENDING hockey-recognition
    recognizer_inputs=(),                                  # PENDING hockey-recognition
    referee_object='puck',
    # The camera's frames: they come whether the puck is seen or not, stamped as the images the sightings
    # are made from (one clock, no skew), at 60 Hz, from the camera alone (the joint states come at 100-500 Hz
    # and only while arm_driver runs).
    referee_clock=topics.CAMERA_INFO,
    referee_clock_stamp=lambda msg: codecs.stamp_from_msg(msg.header.stamp),
    referee_params=(
        _TABLE_PARAM,
        Param(name='game_s', type=float, default=_REFEREE.game_s, low=1.0, high=86400.0,
              description="A game is this much time from its first serve; it ends with the score (the 'ended' event)."),
        Param(name='side_limit_s', type=float, default=_REFEREE.side_limit_s, low=0.5, high=600.0,
              description='A puck on one half for longer than this is re-served by the other player (the rules).'),
        Param(name='frame_id', type=str, default=_REFEREE.frame_id,
              description='The frame puck sightings must be in; others are rejected.'),
        Param(name='rest_s', type=float, default=_REFEREE.rest_s, low=0.01, high=5.0,
              description='How long a puck put down must be seen at rest to be served.'),
        Param(name='rest_tolerance_m', type=float, default=_REFEREE.rest_tolerance_m, low=1e-4, high=0.1,
              description='How far a puck at rest may seem to move (vision noise).'),
        Param(name='carry_s', type=float, default=_REFEREE.carry_s, low=0.001, high=1.0,
              description="A vanished puck's last sighting is carried on by its velocity this long to find the goal it went in."),
        Param(name='carry_m', type=float, default=_REFEREE.carry_m, low=0.001, high=0.5,
              description='... or this far: a slow puck last seen just short of the goal line.'),
        Param(name='late_carry_s', type=float, default=_REFEREE.late_carry_s, low=0.001, high=5.0,
              description='A puck put back in play went in if its last sighting, carried on this long, crossed a goal mouth.'),
        Param(name='vanish_s', type=float, default=_REFEREE.vanish_s, low=0.02, high=5.0,
              description='A puck unseen this long since it was heading through a goal mouth went in.'),
        Param(name='out_s', type=float, default=_REFEREE.out_s, low=0.02, high=60.0,
              description='A puck unseen this long was taken off the table: it may be served again.'),
        Param(name='moved_m', type=float, default=_REFEREE.moved_m, low=0.001, high=2.0,
              description='A puck gone for out_s that comes back at rest this far from where it vanished was put in play again.'),
        Param(name='off_margin_m', type=float, default=_REFEREE.off_margin_m, low=0.001, high=0.5,
              description='A puck seen this far outside the rims (not in a goal opening) is off the table.'),
    ),
    make_referee=_referee,
    tracked_objects=('puck', 'robot_paddle', 'person_paddle'),
    scene_params=(_TABLE_PARAM,),
    make_scene=lambda config: HockeyScene(_table(config['table'])),
    report_params=(_TABLE_PARAM,),
    make_report=lambda config: HockeyReport(_table(config['table'])),
)
