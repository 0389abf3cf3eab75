"""The typed values that nodes exchange, independent of how they travel.

Cores and nodes work with these, never with raw ROS messages, so the algorithms are testable
without ROS and a change of wire format touches only :mod:`lfo_msgs_py.codecs`. Times are integer
nanoseconds (``stamp_ns``) of whichever clock the graph runs on (sim time under ``use_sim_time``),
lengths metres, angles radians, as REP 103 asks.

The first six travel as standard messages. The last four have no standard type that means the
same thing; they travel as versioned JSON envelopes (:mod:`lfo_msgs_py.envelope`) and declare
their schema name and version here.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import ClassVar

__all__ = [
    'ActivePrimitive',
    'BoardTilt',
    'GameEvent',
    'GameEventKind',
    'IntentLabel',
    'KnobAngles',
    'ObjectState',
    'OutcomeResult',
    'PaddlePoint',
    'PaddleTrajectory',
    'PrimitiveInstance',
    'PrimitiveOutcome',
    'TiltCommand',
]


@dataclass(frozen=True, slots=True, kw_only=True)
class ObjectState:
    """A tracked object on a planar surface: position, velocity and their uncertainty.

    Covariances are 2x2, row-major. Position and velocity blocks are kept apart because
    nav_msgs/Odometry, the standard carrier, has no place for their cross terms.
    """

    stamp_ns: int
    frame_id: str
    object_name: str
    x: float
    y: float
    vx: float
    vy: float
    position_covariance: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    velocity_covariance: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True, kw_only=True)
class BoardTilt:
    """The maze board's measured tilt about its x and y axes (rad) and its rates (rad/s)."""

    stamp_ns: int
    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0


@dataclass(frozen=True, slots=True, kw_only=True)
class KnobAngles:
    """The person's two knobs (rad), which in teleop mode become the board's tilt set-point."""

    stamp_ns: int
    x: float
    y: float


@dataclass(frozen=True, slots=True, kw_only=True)
class TiltCommand:
    """A board tilt set-point (rad). Unstamped, as ros2_control forward commands are."""

    x: float
    y: float


@dataclass(frozen=True, slots=True, kw_only=True)
class PaddlePoint:
    """Where the robot's paddle should be (m, table frame) ``time_s`` after the trajectory's stamp, moving at (vx, vy) (m/s)."""

    time_s: float
    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0


@dataclass(frozen=True, slots=True, kw_only=True)
class PaddleTrajectory:
    """Paddle points on the table from ``stamp_ns`` on, in ``frame_id`` (the table frame); times increase."""

    stamp_ns: int
    frame_id: str
    points: tuple[PaddlePoint, ...]


class OutcomeResult(enum.Enum):
    """How an executed primitive ended, as its controller saw it."""

    COMPLETED = 'completed'
    FAILED = 'failed'
    PREEMPTED = 'preempted'
    TIMED_OUT = 'timed_out'


class GameEventKind(enum.Enum):
    """What happened in a game. Play continues after FELL and STUCK, as in the paper.

    Air hockey adds SERVED (the puck put in play, at rest, at the event's position: after the start, a
    goal, a puck gone off the table, or one kept on a side too long, which is STUCK), OFF_TABLE, and
    ENDED (a game played to time is over; its detail gives the final score).
    """

    STARTED = 'started'
    GOAL = 'goal'
    FELL = 'fell'
    STUCK = 'stuck'
    RESUMED = 'resumed'
    ABORTED = 'aborted'
    SERVED = 'served'
    OFF_TABLE = 'off_table'
    ENDED = 'ended'


@dataclass(frozen=True, slots=True, kw_only=True)
class ActivePrimitive:
    """The selector's decision: which primitive runs now, towards which sub-goal.

    ``sequence`` increases with every decision so controllers and learners can tell a new
    decision from a repeat of the same one. ``kind`` names a primitive of the task
    (``roll_off_wall``); the sub-goal's keys are that kind's own outputs and are never mixed
    across kinds. ``time_limit_s`` is the longest the primitive may run before it is ended.

    The rest is what learning from practice needs to credit the outcome without redoing the
    selection: the state decided at, the database points the sub-goal was made from with their
    shares (largest 1) and their distances from that state (the selector's weighted distance),
    and the selector's estimate of the state's cost-to-go (s; negative when the selector does not
    estimate values, as an observation-only one does not).
    """

    SCHEMA: ClassVar[str] = 'lfo/ActivePrimitive'
    VERSION: ClassVar[int] = 2

    stamp_ns: int
    sequence: int
    kind: str
    sub_goal: dict[str, float] = field(default_factory=dict)
    time_limit_s: float = 0.0
    state: tuple[float, ...] = ()
    basis: tuple[int, ...] = ()
    basis_weights: tuple[float, ...] = ()
    basis_distances: tuple[float, ...] = ()
    expected_cost_s: float = -1.0


@dataclass(frozen=True, slots=True, kw_only=True)
class PrimitiveOutcome:
    """A controller's report on the primitive of decision ``sequence``."""

    SCHEMA: ClassVar[str] = 'lfo/PrimitiveOutcome'
    VERSION: ClassVar[int] = 1

    stamp_ns: int
    sequence: int
    kind: str
    result: OutcomeResult
    detail: str = ''


@dataclass(frozen=True, slots=True, kw_only=True)
class PrimitiveInstance:
    """One recognised execution of a primitive: a data point of the primitive database.

    ``start_state`` is the task's selection state where it began (for the maze
    ``(Mx, My, dMx, dMy, Bx, By)``); ``sub_goal`` is the outcome it reached; ``source`` says
    where it was observed (a bag path, ``live``, ``practice``).
    """

    SCHEMA: ClassVar[str] = 'lfo/PrimitiveInstance'
    VERSION: ClassVar[int] = 1

    kind: str
    start_state: tuple[float, ...]
    sub_goal: dict[str, float]
    source: str
    game: int
    start_ns: int
    end_ns: int


@dataclass(frozen=True, slots=True, kw_only=True)
class GameEvent:
    """A game's progress, with the marble's (or puck's) position where it happened (m)."""

    SCHEMA: ClassVar[str] = 'lfo/GameEvent'
    VERSION: ClassVar[int] = 1

    stamp_ns: int
    game: int
    kind: GameEventKind
    x: float = 0.0
    y: float = 0.0
    detail: str = ''


@dataclass(frozen=True, slots=True, kw_only=True)
class IntentLabel:
    """From ``stamp_ns`` on, the scripted demonstrator intends a primitive of ``kind``.

    Simulation only: the labels primitive recognition is checked against. ``step`` is the index
    of the manoeuvre in the demonstrator's plan. The maze's demonstrator gives a label as its
    manoeuvre begins; the hockey person once its instance has ended (it is labelled with what the
    person did at the touch that ended it), so a label of theirs arrives up to seconds after its stamp.
    """

    SCHEMA: ClassVar[str] = 'lfo/IntentLabel'
    VERSION: ClassVar[int] = 1

    stamp_ns: int
    game: int
    step: int
    kind: str
