"""The air hockey task's binding: what the framework's shared nodes need to serve the hockey cell.

The agent's observations (the puck with its own paddle), the recogniser of the person's play, the
controllers with their environment models and reach, the learning from the robot's own shots, the
referee judging from the camera, the drawing of the table and the table of games, each from the table
file (``table``) every node reads.
"""

from __future__ import annotations

import functools
import math
from collections import Counter
from collections.abc import Callable, Mapping
from typing import Any

from nav_msgs.msg import Odometry
from rclpy.node import Node

from lfo_msgs_py import codecs, frames, topics
from lfo_msgs_py.config import ConfigNotFound, resolve_config_path
from lfo_msgs_py.ros.diagnostics import Health, Level
from lfo_msgs_py.ros.endpoints import envelope_subscription, subscription
from lfo_msgs_py.ros.params import Param, ParameterError
from lfo_msgs_py.values import GameEvent, ObjectState
from lfo_primitives_ros.bindings import RecognizerInput, TaskBinding, reject_message
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase
from lfo_primitives_ros.hockey import task
from lfo_primitives_ros.hockey.arm_driver import ArmDriverParams, Workspace
from lfo_primitives_ros.hockey.controllers import DESCRIPTIONS, ControllerParams, HockeyController, controller_maker
from lfo_primitives_ros.hockey.humanoid import Humanoid
from lfo_primitives_ros.hockey.kinematics import ArmKinematics
from lfo_primitives_ros.hockey.models import EnvironmentModels, ExactModels
from lfo_primitives_ros.hockey.practice import FollowedModels, ShotLearning, ShotSamples
from lfo_primitives_ros.hockey.recognition import HockeyRecognizer
from lfo_primitives_ros.hockey.referee import HockeyReferee, RefereeParams, referee_params
from lfo_primitives_ros.hockey.report import HockeyReport
from lfo_primitives_ros.hockey.scene import HockeyScene
from lfo_primitives_ros.hockey.table import Table, TableError, load_table

__all__ = ['BINDING', 'HockeyObservations', 'HockeyPractice']

PUCK = topics.vision_topic('puck')
PERSON_PADDLE = topics.vision_topic('person_paddle')


_GAINS = ControllerParams()
CONTROLLER_PARAMS: tuple[Param, ...] = (
    Param(name='table', type=str, default='hockey/table.yaml',
          description="The table file (the simulator's too); a relative path is looked up in the installed config directory."),
    Param(name='urdf', type=str, default='hockey/humanoid.urdf',
          description="The humanoid's model, the arm driver's: the controllers plan inside the same reach."),
    Param(name='models', type=str, default='exact', choices=('exact', 'learned'),
          description="The environment models the controllers plan with: the simulator's exact ones, or learned "
                      "from the database's samples."),
    Param(name='database', type=str, default='var/hockey/observed.db',
          description='The primitive database whose model samples the learned models are made from.'),
    Param(name='models_reload_period_s', type=float, default=1.0, low=0.05, high=3600.0,
          description='How often (wall s) the database revision is checked; the learned models are learnt again, in '
                      'the background, when it has changed (practice added samples), and used from the next primitive on.'),
    *(Param(name=name, type=float, default=getattr(_GAINS, name), low=-1.0 if name == 'guard_x' else 0.01,
            high=0.0 if name == 'guard_x' else 10.0, description=description)
      for name, description in DESCRIPTIONS.items()),
)
"""The controllers' parameters (the agent's parameter file gives them under ``/**``)."""

_TABLE_PARAM = CONTROLLER_PARAMS[0]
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
def _models(kind: str, database: str, period_s: float,
            table: Table) -> tuple[EnvironmentModels, Callable[[], EnvironmentModels] | None]:
    """The models to plan with, and for learned ones how to get the newest: one per process (the controllers of a
    ``primitive_controllers`` process share one relearning)."""
    if kind == 'exact':
        return ExactModels(table), None
    try:
        followed = FollowedModels(database, period_s=period_s)
    except (DatabaseError, OSError, ValueError) as error:
        raise ParameterError(f"parameter 'database': the learned models cannot be made from {database}: {error}") from None
    return followed.current, lambda: followed.current


def _controller(kind: str, config: Mapping[str, Any]) -> HockeyController:
    table = _table(config['table'])
    models, follow = _models(config['models'], config['database'], config['models_reload_period_s'], table)
    maker = controller_maker(table, models, _reach(config['urdf'], table), follow=follow)
    try:
        return maker(kind, config)
    except ValueError as error:
        raise ParameterError(str(error)) from None


def _on_table(node: Node, rejected: Counter[str], topic: str, msg: Odometry) -> ObjectState | None:
    """An object's state in the table frame; one that does not decode, or in another frame, is counted and logged once."""
    try:
        state = codecs.object_state_from_msg(msg)
        if state.frame_id != frames.TABLE:
            raise codecs.EncodingError(f"frame {state.frame_id!r} is not the table's ({frames.TABLE!r})")
    except codecs.EncodingError as error:
        reject_message(node, rejected, topic, error)
        return None
    return state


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

    def _paddle_state(self, msg: Odometry) -> None:
        state = _on_table(self._node, self.rejected, topics.HOCKEY_PADDLE_STATE.name, msg)
        if state is not None:
            self._paddle = (state.x, state.y)

    def _puck(self, msg: Odometry) -> None:
        puck = _on_table(self._node, self.rejected, PUCK.name, msg)
        if puck is None:
            return
        self.latest = obs = task.Observation(stamp_ns=puck.stamp_ns, puck_x=puck.x, puck_y=puck.y, puck_vx=puck.vx,
                                             puck_vy=puck.vy, paddle_x=self._paddle[0], paddle_y=self._paddle[1])
        self._on_observation(obs)


class HockeyPractice:
    """Learning from the robot's own shots in the graph: each impact of its paddle and the puck's flight after it
    (:class:`~lfo_primitives_ros.hockey.practice.ShotLearning`, from ``/vision/puck``, the person's paddle,
    ``/hockey/paddle_state`` and ``/hockey/game_events``) become environment-model samples marked practice,
    one transaction per shot. The person's shots are already in the observed data and teach nothing here.
    """

    def __init__(self, node: Node, database: PrimitiveDatabase, config: Mapping[str, Any]) -> None:
        self._database = database
        self._learning = ShotLearning(_table(config['table']), source=config['source'])
        self._node = node
        self._done: list[ShotSamples] = []
        self.lessons = 0
        self._samples = 0
        self._seen: Counter[str] = Counter()
        self.rejected: Counter[str] = Counter()
        learning = self._learning
        for topic, feed in ((PUCK, learning.on_puck), (PERSON_PADDLE, learning.on_person_paddle),
                            (topics.HOCKEY_PADDLE_STATE, lambda s: learning.on_robot_paddle(s.stamp_ns, s.x, s.y, s.vx, s.vy))):
            subscription(node, topic, functools.partial(self._on_state, topic.name, feed))
        envelope_subscription(node, topics.HOCKEY_GAME_EVENTS, GameEvent, lambda e: self._done.extend(learning.on_game_event(e)))
        node.get_logger().info(f"learning the environment models into {database.path} from the robot's shots "
                               f'({self._known()})')

    def _on_state(self, topic: str, feed: Callable[[ObjectState], list[ShotSamples]], msg: Odometry) -> None:
        state = _on_table(self._node, self.rejected, topic, msg)
        if state is not None:
            self._seen[topic] += 1
            self._done.extend(feed(state))

    def commit(self, now_ns: int) -> int:
        """Every shot complete (as it completes, the clock says nothing more), each its own transaction."""
        stored = 0
        while self._done:
            shot = self._done.pop(0)
            self._database.add_samples(shot.samples)  # raises: this shot is lost, the next are kept for the next call
            self.lessons += 1
            self._samples += len(shot.samples)
            stored += 1
        return stored

    def flush(self) -> int:
        self._done.extend(self._learning.finish())
        return self.commit(0)

    def _known(self) -> str:
        return '; '.join(f'{origin}: ' + (', '.join(f'{model} {n}' for model, n in sorted(counts.items())) or 'none')
                         for origin in ('observed', 'practice')
                         for counts in (self._database.sample_counts(origin=origin),))

    def health(self) -> Health:
        values = {'shots learned': self.lessons, 'samples learned': self._samples, 'game': self._learning.recognizer.game,
                  'samples in the database': self._known(), 'inputs too late': self._learning.recognizer.rejected,
                  **{f'seen {topic}': n for topic, n in self._seen.items()},
                  **{f'rejected {topic}': n for topic, n in self.rejected.items()}}
        if self._seen[PUCK.name] >= 600 and not self._seen[topics.HOCKEY_PADDLE_STATE.name]:
            return Health(level=Level.WARN, values=values,
                          message="no /hockey/paddle_state: the robot's impacts cannot be told from the person's")
        return Health(level=Level.OK, message=f"{self.lessons} of the robot's shots learned", values=values)


def _recognizer(config: Mapping[str, Any], follow_games: bool) -> HockeyRecognizer:
    return HockeyRecognizer(_table(config['table']), follow_games=follow_games)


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
        Param(name='motion_gap_s', type=float, default=_REFEREE.motion_gap_s, low=0.001, high=1.0,
              description='Two sightings at most this far apart say how the puck moved between them.'),
        Param(name='outside_s', type=float, default=_REFEREE.outside_s, low=0.001, high=5.0,
              description='A puck seen beyond a goal line or off the table this long (or gone from there) is judged there.'),
    ),
    make_referee=_referee,
    tracked_objects=('puck', 'robot_paddle', 'person_paddle'),
    scene_params=(_TABLE_PARAM,),
    make_scene=lambda config: HockeyScene(_table(config['table'])),
    report_params=(_TABLE_PARAM,),
    make_report=lambda config: HockeyReport(_table(config['table'])),
    practice_params=(_TABLE_PARAM, Param(name='source', type=str, default='practice',
                                         description="The source the robot's shots' samples are marked with.")),
    make_practice=HockeyPractice,
    environment_param=_TABLE_PARAM,
)
