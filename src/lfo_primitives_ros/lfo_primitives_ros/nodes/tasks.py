"""The tasks the framework's nodes serve, and what each task brings to them.

``primitive_selector`` and ``primitive_controller`` are task-generic: the selection loop, the
termination rules and the gating of controllers know nothing of marbles. What differs per task is
bound here: the primitive kinds, the names of the selection state, how the node watches the task
(the topics it decodes into observations with a ``state`` and a ``stamp_ns``), where controllers
send commands, and how a controller of a kind is made from its parameters. The air hockey cell adds
its entry next to the maze's.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from rclpy.node import Node

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.topics import TopicSpec
from lfo_msgs_py.values import OutcomeResult
from lfo_primitives_ros.bringup.description import resolve_config_path
from lfo_primitives_ros.maze import task as maze
from lfo_primitives_ros.maze.controllers import ControllerParams, PrimitiveController, controller_params
from lfo_primitives_ros.maze.layout import LayoutError, load_layout
from lfo_primitives_ros.nodes.observing import MazeObservations

__all__ = ['TASKS', 'TASK_PARAM', 'Controller', 'TaskBinding', 'declare_task']


class Controller(Protocol):
    """A primitive's action controller: begun with a sub-goal, then stepped at every observation."""

    kind: str

    def begin(self, obs: Any, sub_goal: dict[str, float]) -> None: ...

    def step(self, obs: Any) -> tuple[Any, OutcomeResult | None, str]:
        """The command to send now, and the primitive's result once it has ended (with why)."""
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


def _maze_controller(kind: str, config: Mapping[str, Any]) -> Controller:
    try:
        layout = load_layout(resolve_config_path(config['layout']))
    except LayoutError as error:
        raise ParameterError(f"parameter 'layout': {error}") from None
    return PrimitiveController(kind, layout, controller_params(config), maze.ContactParams())


_MAZE_DEFAULTS = ControllerParams()

TASKS: dict[str, TaskBinding] = {
    'maze': TaskBinding(
        kinds=maze.KINDS,
        state_names=maze.STATE_NAMES,
        observe=lambda node, callback, full_state=True: MazeObservations(node, callback, with_tilt=full_state),
        command_topic=topics.MAZE_TILT_COMMANDS,
        command_to_msg=codecs.tilt_command_to_msg,
        controller_params=(
            Param(name='layout', type=str, default='maze/layouts/serpentine.yaml',
                  description='Layout file; a relative path is looked up in the installed config directory.'),
            Param(name='max_tilt', type=float, default=_MAZE_DEFAULTS.max_tilt, low=0.001, high=0.1,
                  description="The largest tilt (rad) commanded; keep it below the driver's max_tilt."),
            Param(name='velocity_gain', type=float, default=_MAZE_DEFAULTS.velocity_gain, low=0.0, high=100.0,
                  description='Acceleration asked per m/s of velocity error (1/s).'),
            Param(name='press', type=float, default=_MAZE_DEFAULTS.press, low=0.0, high=1.0,
                  description='Acceleration (m/s^2) pressing the marble onto the wall it rolls on.'),
        ),
        make_controller=_maze_controller,
    ),
}

TASK_PARAM = Param(name='task', type=str, default='maze', choices=tuple(TASKS),
                   description='The task this node serves; it brings the kinds, the state and the topics.')


def declare_task(node: Node) -> TaskBinding:
    """Declare ``task`` on the node and return its binding (the node's other parameters depend on it)."""
    return TASKS[declare_parameters(node, (TASK_PARAM,))['task']]
