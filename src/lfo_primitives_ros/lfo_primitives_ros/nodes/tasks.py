"""The tasks the framework's nodes serve, and what each task brings to them.

``primitive_selector`` and ``primitive_controller`` are task-generic: the selection loop, the
termination rules and the gating of controllers know nothing of marbles. What differs per task is
bound here: the primitive kinds, the names of the selection state, how the node watches the task
(the topics it decodes into observations with a ``state`` and a ``stamp_ns``), where controllers
send commands, how a controller of a kind is made from its parameters, and how the ``referee``
judges the task's games from what the cell observes. The air hockey cell adds its entry next to
the maze's.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from rclpy.node import Node

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.topics import TopicSpec
from lfo_msgs_py.values import GameEvent, ObjectState, OutcomeResult
from lfo_primitives_ros.bringup.description import resolve_config_path
from lfo_primitives_ros.maze import task as maze
from lfo_primitives_ros.maze.controllers import ControllerParams, PrimitiveController, controller_params
from lfo_primitives_ros.maze.layout import Layout, LayoutError, load_layout
from lfo_primitives_ros.maze.referee import MazeReferee, RefereeParams, referee_params
from lfo_primitives_ros.nodes.observing import MazeObservations

__all__ = ['TASKS', 'TASK_PARAM', 'Controller', 'Referee', 'TaskBinding', 'declare_task']


class Controller(Protocol):
    """A primitive's action controller: begun with a sub-goal, then stepped at every observation."""

    kind: str

    def begin(self, obs: Any, sub_goal: dict[str, float]) -> None: ...

    def step(self, obs: Any) -> tuple[Any, OutcomeResult | None, str]:
        """The command to send now, and the primitive's result once it has ended (with why)."""
        ...


class Referee(Protocol):
    """A task's referee: game events from sightings of the object the game is about and from time passing."""

    rejected: Mapping[str, int]
    """Inputs it refused to judge, by cause."""

    def on_sighting(self, state: ObjectState) -> list[GameEvent]: ...

    def on_time(self, stamp_ns: int) -> list[GameEvent]: ...

    def summary(self) -> Mapping[str, object]:
        """What it is judging now, for diagnostics."""
        ...


class Observations(Protocol):
    latest: Any
    rejected: Mapping[str, int]


@dataclass(frozen=True, kw_only=True)
class TaskBinding:
    kinds: tuple[str, ...]
    state_names: tuple[str, ...]
    observe: Callable[..., Observations]
    """``observe(node, callback, full_state=...)`` subscribes the node; ``callback(obs)`` per observation.
    Controllers pass ``full_state=False`` when they steer by less than the whole selection state."""
    command_topic: TopicSpec
    command_to_msg: Callable[[Any], Any]
    controller_params: tuple[Param, ...]
    make_controller: Callable[[str, Mapping[str, Any]], Controller]
    """A controller of a kind from the node's values of ``controller_params``; raises ParameterError."""
    game_events: TopicSpec
    """Where the task's games are told (started, goal, failures, resumed)."""
    referee_object: str
    """The object whose vision topic (``/vision/<object>``) the referee judges from."""
    referee_clock: TopicSpec
    """A topic that keeps coming whether the object is seen or not: the referee's sense of time passing."""
    referee_clock_stamp: Callable[[Any], int]
    """The stamp (ns) of a ``referee_clock`` message; raises EncodingError for one that does not decode."""
    referee_params: tuple[Param, ...]
    make_referee: Callable[[Mapping[str, Any]], Referee]
    """The referee from the node's values of ``referee_params``; raises ParameterError."""


def _maze_controller(kind: str, config: Mapping[str, Any]) -> Controller:
    return PrimitiveController(kind, _layout(config), controller_params(config), maze.ContactParams())


def _layout(config: Mapping[str, Any]) -> Layout:
    try:
        return load_layout(resolve_config_path(config['layout']))
    except LayoutError as error:
        raise ParameterError(f"parameter 'layout': {error}") from None


def _maze_referee(config: Mapping[str, Any]) -> Referee:
    layout = _layout(config)
    try:
        return MazeReferee(layout, referee_params(config))
    except ValueError as error:
        raise ParameterError(str(error)) from None


_MAZE_DEFAULTS = ControllerParams()
_MAZE_REFEREE = RefereeParams()
_LAYOUT_PARAM = Param(name='layout', type=str, default='maze/layouts/serpentine.yaml',
                      description='Layout file; a relative path is looked up in the installed config directory.')

TASKS: dict[str, TaskBinding] = {
    'maze': TaskBinding(
        kinds=maze.KINDS,
        state_names=maze.STATE_NAMES,
        observe=lambda node, callback, full_state=True: MazeObservations(node, callback, with_tilt=full_state),
        command_topic=topics.MAZE_TILT_COMMANDS,
        command_to_msg=codecs.tilt_command_to_msg,
        controller_params=(
            _LAYOUT_PARAM,
            Param(name='max_tilt', type=float, default=_MAZE_DEFAULTS.max_tilt, low=0.001, high=0.1,
                  description="The largest tilt (rad) commanded; keep it below the driver's max_tilt."),
            Param(name='velocity_gain', type=float, default=_MAZE_DEFAULTS.velocity_gain, low=0.0, high=100.0,
                  description='Acceleration asked per m/s of velocity error (1/s).'),
            Param(name='press', type=float, default=_MAZE_DEFAULTS.press, low=0.0, high=1.0,
                  description='Acceleration (m/s^2) pressing the marble onto the wall it rolls on.'),
        ),
        make_controller=_maze_controller,
        game_events=topics.MAZE_GAME_EVENTS,
        referee_object='marble',
        referee_clock=topics.MAZE_JOINT_STATES,
        referee_clock_stamp=lambda msg: codecs.board_tilt_from_msg(msg).stamp_ns,
        referee_params=(
            _LAYOUT_PARAM,
            Param(name='stuck_timeout_s', type=float, default=_MAZE_REFEREE.stuck_timeout_s, low=0.5, high=600.0,
                  description='No progress along the reference path for this long is a stuck marble.'),
            Param(name='max_game_s', type=float, default=_MAZE_REFEREE.max_game_s, low=1.0, high=86400.0,
                  description='A game without a goal for this long is aborted.'),
            Param(name='frame_id', type=str, default=_MAZE_REFEREE.frame_id,
                  description='The frame marble sightings must be in; others are rejected.'),
            Param(name='rest_s', type=float, default=_MAZE_REFEREE.rest_s, low=0.01, high=10.0,
                  description='How long the marble must be seen where it was put (the start, back on the board).'),
            Param(name='rest_tolerance_m', type=float, default=_MAZE_REFEREE.rest_tolerance_m, low=1e-4, high=0.05,
                  description='How far a marble at rest may seem to move (vision noise, a rocking marble).'),
            Param(name='start_radius_m', type=float, default=_MAZE_REFEREE.start_radius_m, low=1e-3, high=0.1,
                  description='A marble seen this near the start for rest_s begins a game.'),
            Param(name='goal_margin_m', type=float, default=_MAZE_REFEREE.goal_margin_m, low=1e-4, high=0.01,
                  description="A marble seen this far inside the goal's edge is in the goal."),
            Param(name='footprint_margin_m', type=float, default=_MAZE_REFEREE.footprint_margin_m, low=1e-4, high=0.05,
                  description="Added to a hole's radius: where a marble that vanishes has fallen in."),
            Param(name='carry_s', type=float, default=_MAZE_REFEREE.carry_s, low=0.001, high=1.0,
                  description="A vanished marble's last sighting is carried on by its velocity this long (lost frames)."),
            Param(name='vanish_s', type=float, default=_MAZE_REFEREE.vanish_s, low=0.02, high=10.0,
                  description="A marble unseen this long since it was seen in a hole's footprint fell in."),
            Param(name='lost_after_s', type=float, default=_MAZE_REFEREE.lost_after_s, low=0.02, high=60.0,
                  description='A marble unseen this long was taken off the board; its progress is looked for anew.'),
            Param(name='resume_distance_m', type=float, default=_MAZE_REFEREE.resume_distance_m, low=1e-3, high=0.5,
                  description='A stuck marble at rest this far from where it stuck was moved on: play resumes.'),
        ),
        make_referee=_maze_referee,
    ),
}

TASK_PARAM = Param(name='task', type=str, default='maze', choices=tuple(TASKS),
                   description='The task this node serves; it brings the kinds, the state and the topics.')


def declare_task(node: Node) -> TaskBinding:
    """Declare ``task`` on the node and return its binding (the node's other parameters depend on it)."""
    return TASKS[declare_parameters(node, (TASK_PARAM,))['task']]
