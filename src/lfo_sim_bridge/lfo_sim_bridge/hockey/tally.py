"""A game's figures for the robot from ground truth: its shots by kind, on target or not, where they crossed, its saves.

The simulator knows every impact of the puck (:class:`~lfo_sim_bridge.hockey.physics.Contact`) and
every goal; this reads a game's shots out of them, the same way for any robot player, so the agent
and the baseline are counted alike:

- A *shot* is a robot paddle impact that sends the puck towards the person's half (``shot_speed``
  along +x at least). Its kind is what the robot was doing then (``kind_at``: the agent's running
  primitive; the baseline's plan).
- Its *crossing* is where the puck's centre reached the person's end before anyone touched it
  again: a goal (the goal event's y), the end rim beside the goal (the rim contact's y), or, when
  the person touched it first, where the puck was going to cross by the exact puck model from the
  person's contact (the impact's incoming velocity): then the person *saved* it if that is inside
  the goal's mouth, and *intercepted* it otherwise.
- *On target*: a goal or a shot the person saved.
- A robot *save*: a robot paddle impact with a puck whose path (exact model, from its incoming
  velocity) would have crossed the robot's goal line inside the mouth.

Through the node graph the impacts stay inside the simulator; what it publishes is the true puck at every
camera frame and its goals. :class:`EndCrossing` finds a shot's crossing from those the way the tally does
from impacts, so a shot through the live graph is measured as the same shot in one process.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.hockey.puck_model import PuckBelief, PuckModel, crossing
from lfo_primitives_ros.hockey.table import Table
from lfo_sim_bridge.hockey.physics import PERSON_PADDLE, RIM, ROBOT_PADDLE, Contact

__all__ = ['EndCrossing', 'RobotShot', 'RobotTally', 'first_shot_settled', 'tally_robot']


@dataclass(frozen=True, slots=True, kw_only=True)
class RobotShot:
    time_s: float
    kind: str
    target_y: float | None
    """Where the shot was aimed on the person's goal line (m; None: the player gave no aim)."""
    crossed_y: float | None
    """Where the puck crossed the person's goal line (m); None if it never got there."""
    outcome: str
    """``goal``, ``saved``, ``wide`` (the end rim), ``intercepted`` (the person touched it off target),
    ``short`` (it stopped, came back, or the robot touched it again)."""
    speed: float
    """The puck's speed off the paddle (m/s)."""

    @property
    def on_target(self) -> bool:
        return self.outcome in ('goal', 'saved')

    @property
    def error_m(self) -> float | None:
        """Crossing minus target (m), when both are known."""
        return None if self.crossed_y is None or self.target_y is None else self.crossed_y - self.target_y


@dataclass(frozen=True, kw_only=True)
class RobotTally:
    goals_for: int
    goals_against: int
    shots: tuple[RobotShot, ...]
    saves: int
    kinds: Counter[str] = field(default_factory=Counter)
    """Shots by kind."""

    @property
    def on_target(self) -> int:
        return sum(shot.on_target for shot in self.shots)


def tally_robot(table: Table, contacts: Sequence[Contact], events: Sequence[GameEvent], *,
                kind_at: Callable[[float], tuple[str, float | None]], shot_speed: float = 0.3) -> RobotTally:
    """The robot's figures of one game; ``kind_at(t)`` is (what the robot was doing at t, where it aimed or None)."""
    rules = _Rules.of(table)
    goals = [e for e in events if e.kind is GameEventKind.GOAL]
    timeline = _timeline(contacts, events)
    shots: list[RobotShot] = []
    saves = 0
    for i, (time_s, _, item) in enumerate(timeline):
        if not isinstance(item, Contact) or item.kind != ROBOT_PADDLE:
            continue
        incoming = PuckBelief(item.x, item.y, *item.velocity_in)
        if incoming.vx < -0.2:
            arrival = crossing(rules.model, incoming, -table.length / 2, horizon_s=3.0)
            if arrival is not None and abs(arrival[1].y) <= rules.mouth:
                saves += 1
        if item.velocity_out[0] < shot_speed:
            continue
        kind, target = kind_at(time_s)
        crossed, outcome = _follow(timeline[i + 1:], rules) or (None, 'short')
        shots.append(RobotShot(time_s=time_s, kind=kind, target_y=target, crossed_y=crossed, outcome=outcome,
                               speed=math.hypot(*item.velocity_out)))
    return RobotTally(goals_for=sum(1 for g in goals if g.x > 0), goals_against=sum(1 for g in goals if g.x < 0),
                      shots=tuple(shots), saves=saves, kinds=Counter(shot.kind for shot in shots))


def first_shot_settled(table: Table, contacts: Sequence[Contact], events: Sequence[GameEvent], *,
                       shot_speed: float = 0.3) -> bool:
    """Whether the first shot among these impacts is settled by what came after it (a goal, the person's end rim, a
    touch of either paddle, the puck out of play): no more play changes how :func:`tally_robot` counts it.

    A drill can end there instead of following a puck that no longer matters. Every impact that has begun must
    be among ``contacts`` (none still going on), or one that began before the settling one is missing.
    """
    timeline = _timeline(contacts, events)
    for i, (_, _, item) in enumerate(timeline):
        if isinstance(item, Contact) and item.kind == ROBOT_PADDLE and item.velocity_out[0] >= shot_speed:
            return _follow(timeline[i + 1:], _Rules.of(table)) is not None
    return False


@dataclass(frozen=True, slots=True)
class _Rules:
    """What following a shot needs of the table: the exact puck model, the goal's mouth, the person's goal line and end."""

    model: PuckModel
    mouth: float
    goal_x: float
    end_x: float

    @classmethod
    def of(cls, table: Table) -> _Rules:
        model = PuckModel(half_width=table.width / 2 - table.puck_radius, damping=table.puck_decay_per_s,
                          restitution_normal=table.rim_restitution, restitution_tangential=table.rim_tangential_retention)
        return cls(model=model, mouth=table.goal_width / 2 - table.puck_radius, goal_x=table.length / 2,
                   end_x=table.length / 2 - table.puck_radius - 0.01)


def _timeline(contacts: Sequence[Contact], events: Sequence[GameEvent]) -> list[tuple[float, int, Contact | GameEvent]]:
    """Impacts (by when they began) and the events that take the puck out of play, in order."""
    timeline: list[tuple[float, int, Contact | GameEvent]] = [(c.time_s, 0, c) for c in contacts]
    timeline += [(e.stamp_ns / 1e9, 1, e) for e in events if e.kind in (GameEventKind.GOAL, GameEventKind.OFF_TABLE,
                                                                             GameEventKind.STUCK)]
    timeline.sort(key=lambda item: (item[0], item[1]))
    return timeline


def _follow(after: Sequence[tuple[float, int, Contact | GameEvent]], rules: _Rules) -> tuple[float | None, str] | None:
    """Where a shot crossed the person's goal line and how it ended, from what happened after it; None if nothing
    after it settles that yet (a shot that nothing settles by the end of play is ``short``)."""
    for _, _, item in after:
        if isinstance(item, GameEvent):
            if item.kind is GameEventKind.GOAL and item.x > 0:
                return item.y, 'goal'
            return None, 'short'
        if item.kind == RIM:
            if item.x >= rules.end_x and item.normal[0] < -0.5:
                return item.y, 'wide'
            continue
        if item.kind == PERSON_PADDLE:
            arrival = crossing(rules.model, PuckBelief(item.x, item.y, *item.velocity_in), rules.goal_x, horizon_s=3.0)
            if arrival is None:
                return None, 'short'
            y = arrival[1].y
            return y, 'saved' if abs(y) <= rules.mouth else 'intercepted'
        return None, 'short'
    return None


class EndCrossing:
    """Where a shot met the person's end rim beside the goal, from the true puck at each camera frame.

    A goal's crossing is its GOAL event's y, as the tally's. A shot that meets the end rim (beside the mouth,
    or a post) has an impact between two frames, the first of them just short of the rim: its crossing is where
    that frame's path, carried on straight, meets the rim (the puck's centre at ``length/2 - radius``), which is
    where the tally's rim contact is (within 2 mm: between impacts the puck slows by 0.5 % a frame; a post's
    corner is met a few millimetres before the rim's line).
    """

    IMPACT = 0.1
    """A change of velocity between two frames larger than this (m/s) is an impact (decay and noise: < 0.01)."""

    def __init__(self, table: Table, *, frame_s: float = 1.0 / 60.0) -> None:
        self._rim_x = table.length / 2 - table.puck_radius
        self._frame_s = frame_s
        self._last: tuple[float, float, float, float] | None = None

    def update(self, x: float, y: float, vx: float, vy: float) -> float | None:
        """The next frame's true puck (m, m/s); the crossing's y if it met the end rim since the last frame."""
        last, self._last = self._last, (x, y, vx, vy)
        if last is None or last[2] <= 0.0 or math.hypot(vx - last[2], vy - last[3]) <= self.IMPACT:
            return None
        lx, ly, lvx, lvy = last
        if (self._rim_x - lx) / lvx > 2.0 * self._frame_s:  # an impact short of the end: a side rim, a paddle
            return None
        return ly + lvy * (self._rim_x - lx) / lvx
