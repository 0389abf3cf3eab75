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
from lfo_msgs_py.ros.diagnostics import Health, Level
from lfo_msgs_py.ros.endpoints import envelope_subscription, subscription
from lfo_msgs_py.ros.params import Param, ParameterError
from lfo_msgs_py.values import ActivePrimitive, BoardTilt, GameEvent
from lfo_primitives_ros.bindings import RecognizerInput, TaskBinding, reject_message
from lfo_primitives_ros.framework.database import PrimitiveDatabase
from lfo_primitives_ros.framework.games import GameTable
from lfo_primitives_ros.framework.practice import Learner, LearningParams, learning_params
from lfo_primitives_ros.maze import task
from lfo_primitives_ros.maze.controllers import ControllerParams, controller_maker
from lfo_primitives_ros.maze.layout import Layout, LayoutError, load_layout
from lfo_primitives_ros.maze.recognition import MazeRecognizer, PlayObserver
from lfo_primitives_ros.maze.referee import MazeReferee, RefereeParams, referee_params
from lfo_primitives_ros.maze.scene import MazeScene
from lfo_primitives_ros.maze.task import BoardSight, ContactParams, Observation, ObservationAssembler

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

    def _tilt(self, msg: JointState) -> None:
        try:
            tilt = codecs.board_tilt_from_msg(msg)
        except codecs.EncodingError as error:
            reject_message(self._node, self.rejected, topics.MAZE_JOINT_STATES.name, error)
            return
        self._assembler.on_tilt(tilt)

    def _marble(self, msg: Odometry) -> None:
        try:
            marble = codecs.object_state_from_msg(msg)
        except codecs.EncodingError as error:
            reject_message(self._node, self.rejected, MARBLE.name, error)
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


def _referee(config: Mapping[str, Any]) -> MazeReferee:
    layout = _layout(config)
    try:
        return MazeReferee(layout, referee_params(config))
    except ValueError as error:
        raise ParameterError(str(error)) from None


class MazePractice:
    """Learning from practice in the graph: the selector's decisions (``/primitives/active``, which carry the state,
    the points the sub-goal was made from and the selector's value of the state) and the games
    (``/maze/game_events``). When a primitive is over (the next decision, or the goal) its cost (time + 10 s
    per failure) and the next state's value update the points it was made from, and the execution becomes a
    new point marked practice (:mod:`lfo_primitives_ros.framework.practice`), one transaction per lesson.

    The selector must select by value (``practice.enabled: true``); decisions of an observation-only selector
    carry no values and teach nothing (a warning on ``/diagnostics``).
    """

    def __init__(self, node: Node, database: PrimitiveDatabase, config: Mapping[str, Any]) -> None:
        try:
            params = learning_params(config)
        except ValueError as error:
            raise ParameterError(str(error)) from None
        self._learner = Learner(database, params, settle_ns=round(config['settle_s'] * 1e9))
        self._decisions = self._valueless = 0
        envelope_subscription(node, topics.PRIMITIVE_ACTIVE, ActivePrimitive, self._on_decision)
        envelope_subscription(node, topics.MAZE_GAME_EVENTS, GameEvent, self._learner.add)
        node.get_logger().info(f'learning into {database.path} ({database.count()} points so far)')

    @property
    def lessons(self) -> int:
        return self._learner.lessons

    def _on_decision(self, decision: ActivePrimitive) -> None:
        if decision.kind:
            self._decisions += 1
            self._valueless += decision.expected_cost_s < 0
        self._learner.add(decision)

    def commit(self, now_ns: int) -> int:
        return len(self._learner.commit(now_ns))

    def flush(self) -> int:
        return len(self._learner.flush())

    def health(self) -> Health:
        values = {'lessons': self._learner.lessons, 'game': self._learner.tracker.game, 'decisions seen': self._decisions,
                  'decisions without values': self._valueless, 'late items dropped': self._learner.tracker.late}
        if self._valueless:
            return Health(level=Level.WARN, values=values,
                          message='decisions without values: is the selector practising (practice.enabled)?')
        return Health(level=Level.OK, message=f'{self._learner.lessons} lessons learned', values=values)


_DEFAULTS = ControllerParams()
_REFEREE = RefereeParams()
_LEARNING = LearningParams()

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
    recognition_tolerance_s=0.2,
    tracked_objects=('marble',),
    scene_params=(_LAYOUT_PARAM,),
    make_scene=lambda config: MazeScene(_layout(config)),
    referee_object='marble',
    referee_clock=topics.MAZE_JOINT_STATES,
    referee_clock_stamp=lambda msg: codecs.board_tilt_from_msg(msg).stamp_ns,
    referee_params=(
        _LAYOUT_PARAM,
        Param(name='stuck_timeout_s', type=float, default=_REFEREE.stuck_timeout_s, low=0.5, high=600.0,
              description='No progress along the reference path for this long is a stuck marble.'),
        Param(name='max_game_s', type=float, default=_REFEREE.max_game_s, low=1.0, high=86400.0,
              description='A game without a goal for this long is aborted.'),
        Param(name='frame_id', type=str, default=_REFEREE.frame_id,
              description='The frame marble sightings must be in; others are rejected.'),
        Param(name='rest_s', type=float, default=_REFEREE.rest_s, low=0.01, high=10.0,
              description='How long the marble must be seen where it was put (the start, back on the board).'),
        Param(name='rest_tolerance_m', type=float, default=_REFEREE.rest_tolerance_m, low=1e-4, high=0.05,
              description='How far a marble at rest may seem to move (vision noise, a rocking marble).'),
        Param(name='start_radius_m', type=float, default=_REFEREE.start_radius_m, low=1e-3, high=0.1,
              description='A marble seen this near the start for rest_s begins a game.'),
        Param(name='goal_margin_m', type=float, default=_REFEREE.goal_margin_m, low=1e-4, high=0.01,
              description="A marble seen this far inside the goal's edge is in the goal."),
        Param(name='footprint_margin_m', type=float, default=_REFEREE.footprint_margin_m, low=1e-4, high=0.05,
              description="Added to a hole's radius: where a marble that vanishes has fallen in."),
        Param(name='carry_s', type=float, default=_REFEREE.carry_s, low=0.001, high=1.0,
              description="A vanished marble's last sighting is carried on by its velocity this long (lost frames)."),
        Param(name='vanish_s', type=float, default=_REFEREE.vanish_s, low=0.02, high=10.0,
              description="A marble unseen this long since it was seen in a hole's footprint fell in."),
        Param(name='lost_after_s', type=float, default=_REFEREE.lost_after_s, low=0.02, high=60.0,
              description='A marble unseen this long was taken off the board; its progress is looked for anew.'),
        Param(name='resume_distance_m', type=float, default=_REFEREE.resume_distance_m, low=1e-3, high=0.5,
              description='A stuck marble at rest this far from where it stuck was moved on: play resumes.'),
    ),
    make_referee=_referee,
    report_params=(),
    make_report=lambda config: GameTable(),
    practice_params=(
        Param(name='learning_rate', type=float, default=_LEARNING.learning_rate, low=0.001, high=1.0,
              description='How far one experience moves a value towards its target.'),
        Param(name='merge_distance', type=float, default=_LEARNING.merge_distance, low=0.0, high=1e3,
              description='An execution this near (weighted distance) a point it was made from adds no new point.'),
        Param(name='source', type=str, default=_LEARNING.source, description='The source the practice points are marked with.'),
        Param(name='settle_s', type=float, default=1.0, low=0.0, high=10.0,
              description='How long (s, node clock) decisions and game events wait for each other before learning; '
                          "more than the referee's vanish_s, which it stamps a fall with before it publishes it."),
    ),
    make_practice=MazePractice,
    environment_param=_LAYOUT_PARAM,
    make_reachability=lambda config: BoardSight(_layout(config)),
)
