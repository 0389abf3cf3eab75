"""Task bindings: everything task-specific that the framework's shared nodes need, one module per task.

``primitive_selector``, the controller nodes, ``primitive_recognizer``, ``recognize_demonstrations``,
``practice_learner``, ``game_report`` and ``bag_record`` know no task. Each takes the ``task``
parameter and finds here what differs: the primitive kinds and the selection state, the topic the
task's games are judged on, how the task is observed (topics decoded into observations with a
``state`` and a ``stamp_ns``), its recogniser and what it is fed from, its controllers and the
topic they command, how it learns from the agent's own play (what it watches, what a lesson is), what a
demonstration records, how ``scene_markers`` draws it for a person
(its surface, its tracked objects, a decision), and what ``game_report``'s table of games counts.
Also the file that describes the task's world (the maze's layout, the hockey's table), which a primitive
database records it was built for (:func:`task_environment`), and which data points selection may use
from a state (the maze: not one across a wall, nor one whose way passes over a hole).

A task is a module of this package (``maze.py``; the air hockey cell adds ``hockey.py``) defining
``BINDING``; nodes load it by name through :func:`load_task`, so no node imports a task's modules
and adding a task touches no node.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from rclpy.node import Node

from lfo_msgs_py.config import resolve_config_path
from lfo_msgs_py.ros.diagnostics import Health
from lfo_msgs_py.ros.params import Param, ParameterError, declare_parameters
from lfo_msgs_py.shapes import Shape
from lfo_msgs_py.topics import TopicSpec
from lfo_msgs_py.values import ActivePrimitive, GameEvent, ObjectState, PrimitiveInstance
from lfo_primitives_ros.framework.database import Environment, ModelSample, PrimitiveDatabase
from lfo_primitives_ros.framework.selection import Reachability
from lfo_primitives_ros.framework.stepping import Controller, Observation

__all__ = ['TASK_NAMES', 'GameReport', 'Observations', 'Practice', 'Recognition', 'RecognizerInput', 'Referee',
           'SceneDrawing', 'TaskBinding', 'declare_task', 'load_task', 'reject_message', 'task_environment', 'task_param']


class Observations(Protocol):
    """A node's subscription to the task's observation topics."""

    @property
    def latest(self) -> Observation | None: ...

    @property
    def rejected(self) -> Mapping[str, int]:
        """Malformed messages per topic, never acted on."""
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


class Recognition(Protocol):
    """A task's recogniser following games: observed play in, primitive instances out as they end."""

    source: str
    """What the instances are recorded as coming from (a bag's path, ``live``)."""

    @property
    def game(self) -> int: ...

    def on_game_event(self, event: GameEvent) -> list[PrimitiveInstance]: ...

    def take_samples(self) -> list[ModelSample]:
        """The environment-model samples observed since the last call (a task without models has none)."""
        ...


class Practice(Protocol):
    """A task's learning from the agent's own play (``practice_learner``): subscribed to what it learns from, it
    holds each lesson until :meth:`commit` stores it, one transaction per lesson, so a ``kill -9`` loses none
    that was stored and leaves no lesson half-written."""

    lessons: int
    """Lessons stored so far."""

    def commit(self, now_ns: int) -> int:
        """Store the lessons complete by ``now_ns`` (the node's clock); how many. Raises DatabaseError, ValueError
        or OSError for one that cannot be stored: that one is lost, the others are stored or kept for the next call."""
        ...

    def flush(self) -> int:
        """Store every lesson held, complete or not as far as it was seen: the node is stopping."""
        ...

    def health(self) -> Health:
        """What it has learned and seen, for ``/diagnostics`` (the node reports a failed store above it)."""
        ...


class SceneDrawing(Protocol):
    """What a person is shown of the task, as shapes in the task's surface frame (``board``, ``table``)."""

    @property
    def frame_id(self) -> str: ...

    def static_shapes(self) -> tuple[Shape, ...]:
        """The surface and what never moves on it (walls, holes, goals, reference paths)."""
        ...

    def object_shapes(self, state: ObjectState) -> tuple[Shape, ...]: ...

    def decision_shapes(self, decision: ActivePrimitive) -> tuple[Shape, ...]:
        """The primitive a decision runs and its sub-goal, by kind; a kind it does not know is named, not drawn."""
        ...


class GameReport(Protocol):
    """A task's table of the games a cell plays, a row per game as it ends and the totals (``game_report`` prints it)."""

    watches_object: bool
    """Whether it is fed the sightings of the referee's object (hockey's shots); else events and decisions only."""

    @property
    def finished(self) -> int:
        """How many games it has a row of."""
        ...

    def on_event(self, event: GameEvent) -> str | None:
        """The row of the game this event ended (the header before the first row), if it ended one."""
        ...

    def on_decision(self, decision: ActivePrimitive) -> None:
        """The agent's decision (``/primitives/active``): what it meant to do."""
        ...

    def on_sighting(self, state: ObjectState) -> None: ...

    def totals(self) -> str: ...

    def table(self) -> str:
        """Every row and the totals: what was played, when a run is stopped early."""
        ...


@dataclass(frozen=True, kw_only=True)
class RecognizerInput:
    """One topic the recogniser watches, and how a message of it is fed in (live and from bags alike)."""

    topic: TopicSpec
    feed: Callable[[Any, Any], list[PrimitiveInstance]]
    """``feed(recognition, msg)``; raises lfo_msgs_py.codecs.EncodingError for a malformed message."""
    required: bool = True
    """False: recognition goes on without it (it adds to what is learned), so a recording lacking it is still read."""


@dataclass(frozen=True, kw_only=True)
class TaskBinding:
    name: str
    kinds: tuple[str, ...]
    state_names: tuple[str, ...]
    game_events: TopicSpec
    """Where the task's games are judged (started, goals, failures), by its referee."""
    demonstration_topics: tuple[str, ...]
    """What a recording of a person playing keeps: enough to recognise and to draw the play."""
    observe: Callable[[Node, Callable[[Any], None], bool], Observations]
    """``observe(node, callback, full_state)`` subscribes the node; ``callback(obs)`` per observation.
    Controllers pass ``full_state=False`` when they steer by less than the whole selection state."""
    command_topic: TopicSpec
    command_to_msg: Callable[[Any], Any]
    controller_params: tuple[Param, ...]
    make_controller: Callable[[str, Mapping[str, Any]], Controller]
    """A controller of a kind from the node's values of ``controller_params``; raises ParameterError."""
    recognizer_params: tuple[Param, ...]
    make_recognizer: Callable[[Mapping[str, Any], bool], Recognition]
    """``make_recognizer(values, follow_games)`` from the values of ``recognizer_params``; raises ParameterError.
    With ``follow_games=False`` (a cell where nothing referees games) all play is one game."""
    recognizer_inputs: tuple[RecognizerInput, ...]
    recognition_tolerance_s: float
    """How far (s) a recognised instance's boundaries may be from a label's and still agree: what the task's
    events can be dated to from what is observed of them."""
    referee_object: str
    """The object whose vision topic (``/vision/<object>``) the referee judges from."""
    referee_clock: TopicSpec
    """A topic that keeps coming whether the object is seen or not: the referee's sense of time passing."""
    referee_clock_stamp: Callable[[Any], int]
    """The stamp (ns) of a ``referee_clock`` message; raises EncodingError for one that does not decode."""
    referee_params: tuple[Param, ...]
    make_referee: Callable[[Mapping[str, Any]], Referee]
    """The referee from the node's values of ``referee_params``; raises ParameterError."""
    tracked_objects: tuple[str, ...]
    """The objects vision tracks for the task (``/vision/<name>``)."""
    scene_params: tuple[Param, ...]
    make_scene: Callable[[Mapping[str, Any]], SceneDrawing]
    """The task's drawing from the node's values of ``scene_params``; raises ParameterError."""
    report_params: tuple[Param, ...]
    make_report: Callable[[Mapping[str, Any]], GameReport]
    """The task's table of games (the maze: time, falls, stuck, cost; hockey: goals, shots, saves) from the
    node's values of ``report_params``; raises ParameterError."""
    practice_params: tuple[Param, ...]
    make_practice: Callable[[Node, PrimitiveDatabase, Mapping[str, Any]], Practice]
    """``make_practice(node, database, values)``: the task's learning from practice into ``database``, subscribed on
    ``node``, from the node's values of ``practice_params`` (the maze: the values of the points a decision was made
    from, from decisions and games; hockey: the environment models, from the robot's own shots); raises
    ParameterError."""
    environment_param: Param
    """The file describing the task's world (the maze's layout, the hockey's table), the recogniser's too: what a
    primitive database records it was built for, and what the selector checks it is given."""
    make_reachability: Callable[[Mapping[str, Any]], Reachability] | None = None
    """From the node's values of ``environment_param``: which data points a state may select from (the maze: not
    one across a wall, or whose way passes over a hole); raises ParameterError. None: every point, wherever it is."""


def task_environment(task: TaskBinding, config: Mapping[str, Any]) -> Environment:
    """The environment file the node's values name, by content; ParameterError naming the parameter if it cannot be read."""
    name = task.environment_param.name
    try:
        return Environment.of_file(resolve_config_path(config[name]))
    except OSError as error:  # ConfigNotFound too
        raise ParameterError(f"parameter '{name}': {error}") from None


def reject_message(node: Node, rejected: Counter[str], topic: str, error: Exception) -> None:
    """Count a message of ``topic`` that does not decode, logging only the first: a stream of bad messages at
    camera rate must not flood the log, and the count on ``rejected`` (a task's ``Observations``) tells how many."""
    if not rejected[topic]:
        node.get_logger().warn(f'ignoring malformed {topic} messages: {error} (logged once; counted)')
    rejected[topic] += 1


def _task_names() -> tuple[str, ...]:
    return tuple(sorted(module.name for module in pkgutil.iter_modules(__path__) if not module.name.startswith('_')))


TASK_NAMES = _task_names()
"""Every task with a binding module here."""


def task_param() -> Param:
    return Param(name='task', type=str, default='maze', choices=TASK_NAMES,
                 description='The task this node serves; its binding brings the kinds, the state and the topics.')


def load_task(name: str) -> TaskBinding:
    """The binding of the task called ``name``; ParameterError naming the known tasks for any other."""
    if name not in TASK_NAMES:
        raise ParameterError(f"parameter 'task': {name!r} is not one of {', '.join(TASK_NAMES)}")
    binding = importlib.import_module(f'{__name__}.{name}').BINDING
    assert isinstance(binding, TaskBinding)
    return binding


def declare_task(node: Node) -> TaskBinding:
    """Declare ``task`` on the node and return its binding (the node's other parameters depend on it)."""
    return load_task(declare_parameters(node, (task_param(),))['task'])
