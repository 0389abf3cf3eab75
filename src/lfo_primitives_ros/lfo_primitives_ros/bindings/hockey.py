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
from lfo_msgs_py.ros.params import ParameterError
from lfo_primitives_ros.bindings import TaskBinding
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase
from lfo_primitives_ros.hockey import task
from lfo_primitives_ros.hockey.arm_driver import ArmDriverParams, Workspace
from lfo_primitives_ros.hockey.controllers import CONTROLLER_PARAMS, HockeyController, controller_maker
from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_primitives_ros.hockey.kinematics import ArmKinematics
from lfo_primitives_ros.hockey.models import EnvironmentModels, ExactModels, LearnedModels
from lfo_primitives_ros.hockey.table import Table, TableError, load_table

__all__ = ['BINDING']

PUCK = topics.vision_topic('puck')


def _pending(part: str) -> Any:
    def fail(*_: Any, **__: Any) -> NoReturn:
        raise ParameterError(f'the hockey binding has no {part} yet (issue 13 work in progress)')
    return fail


@functools.cache
def _table(path: str) -> Table:
    try:
        return load_table(resolve_config_path(path))
    except (TableError, ConfigNotFound) as error:
        raise ParameterError(f"parameter 'table': {error}") from None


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
    referee_clock=topics.HOCKEY_JOINT_STATES,              # hockey-cell may choose another
    referee_clock_stamp=_pending('referee clock'),         # PENDING hockey-cell
    referee_params=(),                                     # PENDING hockey-cell
    make_referee=_pending('referee'),                      # PENDING hockey-cell
    tracked_objects=('puck', 'robot_paddle', 'person_paddle'),
    scene_params=(),                                       # PENDING hockey-cell
    make_scene=_pending('scene drawing'),                  # PENDING hockey-cell
)
