"""The maze referee that judges games from what a cell observes: the marble as vision saw it, the layout, time.

The simulator's referee (``lfo_sim_bridge.maze.game``) knows where the marble is at every instant
and whether it fell. A real cell knows only what its camera saw, and a hand sometimes takes the
marble off the board. :class:`MazeReferee` turns sightings of the marble (vision's estimates, in
the ``board`` frame) and the passing of time (the board's joint states, which keep coming whether
the marble is seen or not) into the same game events:

- STARTED: no game is running and the marble is put at the layout's start: seen within
  ``start_radius_m`` of it for ``rest_s``.
- GOAL: the marble is seen inside the goal, ``goal_margin_m`` past its edge (a marble grazing the
  edge is in or out by less than vision's error), or vanishes inside its footprint (a goal that is
  a hole swallows it).
- FELL: the marble vanishes inside a hole's footprint (its radius plus ``footprint_margin_m``)
  and stays unseen for ``vanish_s``.
- STUCK: no progress along the reference path for ``stuck_timeout_s``: the simulator's rule,
  the same :class:`PathProgress`. A marble that vanishes at that moment (a hand takes it) was stuck.
- RESUMED: after a fall, or a stuck marble a hand took, the marble is seen back for ``rest_s``;
  after a stuck marble that stayed in view, it rests (within ``rest_tolerance_m`` for ``rest_s``)
  at least ``resume_distance_m`` from where it stuck. The game goes on from where it came back
  (the event's place and time), as the paper's person went on.
- ABORTED: no goal within ``max_game_s``; or, during a game, the marble comes back to the start
  after it was gone and stays there ``rest_s``: the person starts over (that game is aborted, the
  next starts).

What is not a fall: a marble unseen anywhere else (occluded by a hand, frames missed) is a dropout
and nothing is judged. One unseen for longer than ``lost_after_s`` (picked up, a vision node
restarting) is looked for anew along the whole path where it reappears: it made progress if it is
back further on. Sightings in another frame, with non-finite values or older than the last one are
counted in :attr:`rejected` and never judged.

Vision is late and, on a busy computer, drops frames. So how long the marble has been unseen is
counted on the clock from when its last sighting arrived, not from when it was taken (a sighting
0.5 s late is no fall), and where a vanished marble went is its last sighting carried on by its
velocity for ``carry_s`` (the frames that would have shown it at the hole may be the lost ones).

Each event carries the time it happened (a fall: the marble's last sighting; a start or a
resumption: the first sighting there), which the referee knows only later, by up to ``vanish_s``
or ``rest_s``. Nothing here imports rclpy: the ``referee`` node and the in-process
agreement check (``lfo_sim_bridge.maze.referee_agreement``) run this same object.
"""

from __future__ import annotations

import enum
import math
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from lfo_msgs_py import frames
from lfo_msgs_py.values import GameEvent, GameEventKind, ObjectState
from lfo_primitives_ros.framework.refereeing import Dwell, check_positive, params_from_values
from lfo_primitives_ros.maze.layout import Hole, Layout, ReferencePath

__all__ = ['MazeReferee', 'PathProgress', 'Phase', 'RefereeParams', 'referee_params']

_NS = 1_000_000_000


@dataclass(frozen=True, kw_only=True)
class RefereeParams:
    """What a game is (``stuck_timeout_s``, ``max_game_s``, shared with the simulator's referee) and how it is seen."""

    stuck_timeout_s: float = 10.0
    """No progress along the reference path for this long is a stuck marble."""
    max_game_s: float = 300.0
    """A game without a goal for this long is aborted."""
    frame_id: str = frames.BOARD
    """The frame sightings must be in."""
    rest_s: float = 0.1
    """How long the marble must be seen where it was put (the start, back on the board) or came to rest."""
    rest_tolerance_m: float = 0.002
    """A marble seen within this of where it was first seen is at rest there."""
    start_radius_m: float = 0.005
    """A marble this near the layout's start is at the start."""
    goal_margin_m: float = 0.001
    """A marble seen this far inside the goal's edge is in the goal: more than vision's error, a few tenths of a mm."""
    footprint_margin_m: float = 0.004
    """A hole's footprint is its radius plus this: the last camera frame sees a falling marble just short of it."""
    carry_s: float = 0.1
    """A vanished marble's last sighting is carried on by its velocity this long to find the footprint it went into."""
    vanish_s: float = 0.3
    """A marble unseen this long since it was last seen inside a footprint fell in (or reached a goal hole)."""
    lost_after_s: float = 0.5
    """A marble unseen this long was off the board: where it reappears, its progress is looked for anew."""
    resume_distance_m: float = 0.01
    """After a stuck marble, one at rest this far from where it stuck was moved on by a hand."""

    def __post_init__(self) -> None:
        check_positive(self)
        if self.vanish_s > self.lost_after_s:
            raise ValueError(f'vanish_s ({self.vanish_s}) must not exceed lost_after_s ({self.lost_after_s}): '
                             'a marble must be judged fallen before it counts as taken off the board')


def referee_params(values: Mapping[str, Any]) -> RefereeParams:
    """The referee's parameters (a node's or a file's values, by field name) as RefereeParams."""
    return params_from_values(RefereeParams, values)


class PathProgress:
    """Progress along the reference path, and when it last grew: the stuck-marble rule, one definition.

    Progress is the arc length of the nearest path point, searched near the last value so a marble
    beside a wall is not credited with the lane behind it; it counts as grown only by more than
    ``STEP_M``, so noise and a marble rocking in a corner never reset the clock.
    """

    STEP_M = 0.005

    def __init__(self, path: ReferencePath) -> None:
        self.path = path
        self.progress = 0.0
        self.best = 0.0
        self.since_s = 0.0

    def restart(self, now_s: float, progress: float) -> None:
        self.progress = self.best = progress
        self.since_s = now_s

    def update(self, now_s: float, x: float, y: float, *, anywhere: bool = False) -> None:
        """Progress at (x, y), near the last unless ``anywhere`` (the marble is back after it was gone)."""
        self.progress = self.path.progress(x, y, near=None if anywhere else self.progress)
        if self.progress > self.best + self.STEP_M:
            self.best = self.progress
            self.since_s = now_s

    def stalled(self, now_s: float, timeout_s: float) -> bool:
        return now_s - self.since_s > timeout_s


class Phase(enum.Enum):
    WAITING = 'waiting'
    """No game: waiting for the marble to be put at the start."""
    PLAYING = 'playing'
    INTERRUPTED = 'interrupted'
    """After a fall or a stuck marble, until a hand has put the marble back."""


class MazeReferee:
    """Game events from sightings of the marble (:meth:`on_sighting`) and the passing of time (:meth:`on_time`)."""

    def __init__(self, layout: Layout, params: RefereeParams) -> None:
        self.layout = layout
        self.params = params
        self.phase = Phase.WAITING
        self.game = 0
        self.progress = PathProgress(layout.path)
        self.rejected: Counter[str] = Counter()
        self.sightings = 0
        self._now_ns = -1
        self._last: ObjectState | None = None
        self._arrived_ns = -1
        """The clock when the last sighting arrived: vision's latency is not time unseen."""
        self._rest_ns = round(params.rest_s * _NS)
        self._lost_ns = round(params.lost_after_s * _NS)
        self._vanish_ns = round(params.vanish_s * _NS)
        self._at_start = Dwell(params.start_radius_m, self._rest_ns, centre=layout.start)
        self._still = Dwell(params.rest_tolerance_m, self._rest_ns)
        self._seen = Dwell(math.inf, self._rest_ns)
        self._vanishing: Hole | None = None
        """The footprint (a hole or the goal) the last sighting was in, while a game is played."""
        self._started_ns = 0
        self._falls = self._stuck = 0
        self._failed_at = (0.0, 0.0)
        self._gone = False
        """Since the failure, the marble was off the board (fallen, or a hand took it)."""

    # -- input ------------------------------------------------------------------------------------
    def on_time(self, stamp_ns: int) -> list[GameEvent]:
        """Time has passed (the board's joint states): falls, stuck marbles and aborts need no sighting."""
        if stamp_ns <= self._now_ns:
            return []
        self._now_ns = stamp_ns
        last = self._last
        if self.phase is Phase.WAITING or last is None:
            return []
        unseen_ns = stamp_ns - self._arrived_ns
        if unseen_ns > self._lost_ns:
            self._gone = True
        if stamp_ns - self._started_ns > self.params.max_game_s * _NS:
            return [self._end(stamp_ns, GameEventKind.ABORTED, last.x, last.y, f'no goal within {self.params.max_game_s:g} s')]
        if self.phase is not Phase.PLAYING:
            return []
        timeout_s = self.params.stuck_timeout_s
        # A marble unseen a moment may be falling, or occluded, or taken by a hand: a stuck one is still stuck.
        seen_ns = last.stamp_ns + unseen_ns  # now, on the clock the sightings are stamped by
        if unseen_ns <= self._lost_ns and self.progress.stalled(seen_ns / _NS, timeout_s):
            self._stuck += 1
            return [self._fail(seen_ns, GameEventKind.STUCK, last, f'no progress for {timeout_s:g} s')]
        hole = self._vanishing
        if hole is None or unseen_ns < self._vanish_ns:
            return []
        if hole is self.layout.goal:
            return [self._goal(last)]
        self._falls += 1
        return [self._fail(last.stamp_ns, GameEventKind.FELL, last, f'hole at ({hole.x:.3f}, {hole.y:.3f})')]

    def on_sighting(self, state: ObjectState) -> list[GameEvent]:
        """The marble as vision saw it; the events it completes (time up to its stamp first)."""
        cause = self._invalid(state)
        if cause:
            self.rejected[cause] += 1
            return []
        self.sightings += 1
        events = self.on_time(state.stamp_ns)
        last, self._last = self._last, state
        self._arrived_ns = self._now_ns
        lost = last is None or state.stamp_ns - last.stamp_ns > self._lost_ns
        for dwell in (self._at_start, self._still, self._seen):
            dwell.update(state, lost=lost)
        rest_ns = self._rest_ns
        if self.phase is Phase.WAITING:
            if self._at_start.lasted(rest_ns):
                events.append(self._start())
            return events
        if self.phase is Phase.INTERRUPTED:
            self._gone = self._gone or lost
            if self._gone and self._at_start.lasted(rest_ns):
                return events + self._start_over()
            if self._gone and (self._seen.lasted(rest_ns) or self._in_goal(state)):
                events.append(self._resume(self._seen, state))  # where the hand put it back
            elif not self._gone and self._still.lasted(rest_ns) and self._moved_on():
                events.append(self._resume(self._still, state))  # nudged on, and at rest again
            else:
                return events
        elif self._at_start.after_loss and self._at_start.lasted(rest_ns):
            return events + self._start_over()
        else:
            self._play(state, lost)
        if self._in_goal(state):
            events.append(self._goal(state))
        return events

    def _invalid(self, state: ObjectState) -> str:
        if state.frame_id != self.params.frame_id:
            return 'wrong_frame'
        if not all(math.isfinite(v) for v in (state.x, state.y, state.vx, state.vy)):
            return 'not_finite'
        if self._last is not None and state.stamp_ns <= self._last.stamp_ns:
            return 'out_of_order'
        return ''

    # -- judging ----------------------------------------------------------------------------------
    def _play(self, state: ObjectState, lost: bool) -> None:
        self.progress.update(state.stamp_ns / _NS, state.x, state.y, anywhere=lost)  # off a while: anywhere now
        self._vanishing = self._footprint(state)

    def _footprint(self, state: ObjectState) -> Hole | None:
        """The hole (or the goal) the marble would go into first if it vanished now, if any.

        Along its way for ``carry_s``: the first footprint the segment enters, at its fraction ``t``.
        """
        x, y = state.x, state.y
        dx, dy = state.vx * self.params.carry_s, state.vy * self.params.carry_s
        reach2 = dx * dx + dy * dy
        first: tuple[float, Hole] | None = None
        for hole in (*self.layout.holes, self.layout.goal):
            r = hole.radius + self.params.footprint_margin_m
            ox, oy = x - hole.x, y - hole.y
            c = ox * ox + oy * oy - r * r
            if c < 0:
                t = 0.0
            elif reach2 == 0.0:
                continue
            else:  # |o + t d| = r: the smaller root, if it lies on the segment
                b = ox * dx + oy * dy
                disc = b * b - reach2 * c
                if b >= 0 or disc < 0:
                    continue
                t = (-b - math.sqrt(disc)) / reach2
                if t > 1.0:
                    continue
            if first is None or t < first[0]:
                first = (t, hole)
        return first[1] if first is not None else None

    def _in_goal(self, state: ObjectState) -> bool:
        goal = self.layout.goal
        return math.hypot(state.x - goal.x, state.y - goal.y) < goal.radius - self.params.goal_margin_m

    def _moved_on(self) -> bool:
        first = self._still.first
        return first is not None and math.dist((first.x, first.y), self._failed_at) >= self.params.resume_distance_m

    def _event(self, stamp_ns: int, kind: GameEventKind, x: float, y: float, detail: str = '') -> GameEvent:
        return GameEvent(stamp_ns=stamp_ns, game=self.game, kind=kind, x=x, y=y, detail=detail)

    def _start(self) -> GameEvent:
        at = self._at_start.first
        assert at is not None
        self.game += 1
        self.phase = Phase.PLAYING
        self._started_ns = at.stamp_ns
        self._falls = self._stuck = 0
        self._vanishing = None
        self._at_start.after_loss = False  # this return started the game: it is no start over
        self.progress.restart(at.stamp_ns / _NS, 0.0)
        return self._event(at.stamp_ns, GameEventKind.STARTED, at.x, at.y)

    def _resume(self, dwell: Dwell, now: ObjectState) -> GameEvent:
        at = dwell.first
        assert at is not None
        self.phase = Phase.PLAYING
        self._at_start.after_loss = False
        self.progress.restart(at.stamp_ns / _NS, self.layout.path.progress(at.x, at.y))
        self.progress.update(now.stamp_ns / _NS, now.x, now.y)
        self._vanishing = self._footprint(now)
        return self._event(at.stamp_ns, GameEventKind.RESUMED, at.x, at.y)

    def _start_over(self) -> list[GameEvent]:
        at = self._at_start.first
        assert at is not None
        aborted = self._end(at.stamp_ns, GameEventKind.ABORTED, at.x, at.y, 'put back at the start')
        return [aborted, self._start()]

    def _end(self, stamp_ns: int, kind: GameEventKind, x: float, y: float, detail: str) -> GameEvent:
        self.phase = Phase.WAITING
        self._vanishing = None
        return self._event(stamp_ns, kind, x, y, detail)

    def _goal(self, at: ObjectState) -> GameEvent:
        seconds = (at.stamp_ns - self._started_ns) / _NS
        return self._end(at.stamp_ns, GameEventKind.GOAL, at.x, at.y,
                         f'{seconds:.2f} s, {self._falls} falls, {self._stuck} stuck')

    def _fail(self, stamp_ns: int, kind: GameEventKind, at: ObjectState, detail: str) -> GameEvent:
        self.phase = Phase.INTERRUPTED
        self._vanishing = None
        self._failed_at = (at.x, at.y)
        self._gone = kind is GameEventKind.FELL
        return self._event(stamp_ns, kind, at.x, at.y, detail)

    # -- reporting --------------------------------------------------------------------------------
    def summary(self) -> dict[str, object]:
        """What the referee is judging now, for diagnostics."""
        last = self._last
        seen = f'{(self._now_ns - self._arrived_ns) / _NS:.2f} s ago' if last is not None else 'never'
        return {'phase': self.phase.value, 'game': self.game, 'progress_m': f'{self.progress.progress:.3f}',
                'since_progress_s': f'{max(0.0, self._now_ns / _NS - self.progress.since_s):.1f}'
                if self.phase is Phase.PLAYING else '-', 'marble last seen': seen, 'sightings': self.sightings}
