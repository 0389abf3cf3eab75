"""The maze referee that judges games from what a cell observes: the marble as vision saw it, the layout, time.

The simulator's referee (``lfo_sim_bridge.maze.game``) knows where the marble is at every instant
and whether it fell. A real cell knows only what its camera saw, and a hand sometimes takes the
marble off the board. :class:`MazeReferee` turns sightings of the marble (vision's estimates, in
the ``board`` frame) and the passing of time (the board's joint states, which keep coming whether
the marble is seen or not) into the same game events:

- STARTED: no game is running and the marble rests at the layout's start (seen within
  ``start_radius_m`` of it for ``rest_s``).
- GOAL: the marble is seen inside the goal, or vanishes inside its footprint (a goal that is a
  hole swallows it, as the simulator's hand takes it out).
- FELL: the marble vanishes inside a hole's footprint (its radius plus ``footprint_margin_m``)
  and stays unseen for ``vanish_s``.
- STUCK: no progress along the reference path for ``stuck_timeout_s``: the simulator's rule,
  the same :class:`PathProgress`.
- RESUMED: after a failure, a hand put the marble back: it rests (``rest_s``) having been off the
  board, or at least ``resume_distance_m`` from where it failed; the game goes on from where it
  reappeared, as the paper's person went on.
- ABORTED: no goal within ``max_game_s``; or, during a game, the marble comes back to rest at the
  start after it was off the board: the person starts over (that game is aborted, the next starts).

What is not a fall: a marble unseen anywhere else (occluded by a hand, frames missed) is a dropout
and nothing is judged. One unseen for longer than ``lost_after_s`` (picked up, a vision node
restarting) is looked for anew along the whole path where it reappears, and its stuck clock
starts again there: time it was not seen is not time without progress. Sightings in another
frame, with non-finite values or older than the last one are counted in :attr:`rejected` and never
judged.

Each event carries the time it happened (a fall: the marble's last sighting; a start or a
resumption: the first sighting of the rest), which the referee knows only later, by up to
``vanish_s`` or ``rest_s``. Nothing here imports rclpy: the ``referee`` node and the in-process
agreement check (``lfo_sim_bridge.maze.referee_agreement``) run this same object.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from lfo_msgs_py import frames
from lfo_msgs_py.values import GameEvent, GameEventKind, ObjectState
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
    """A marble seen this long within ``rest_tolerance_m`` of where it was first seen is at rest."""
    rest_tolerance_m: float = 0.002
    start_radius_m: float = 0.005
    """A marble at rest this near the layout's start is at the start."""
    footprint_margin_m: float = 0.004
    """A hole's footprint is its radius plus this: the last camera frame sees a falling marble just short of it."""
    vanish_s: float = 0.3
    """A marble unseen this long since it was last seen inside a footprint fell in (or reached a goal hole)."""
    lost_after_s: float = 0.5
    """A marble unseen this long was off the board: where it reappears, its progress is looked for anew."""
    resume_distance_m: float = 0.01
    """After a stuck marble, one at rest this far from where it stuck was moved on by a hand."""

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            if item.name != 'frame_id' and not (math.isfinite(value) and value > 0):
                raise ValueError(f'{item.name} ({value}) must be a positive number')
        if not self.frame_id:
            raise ValueError('frame_id must name a frame')
        if self.vanish_s > self.lost_after_s:
            raise ValueError(f'vanish_s ({self.vanish_s}) must not exceed lost_after_s ({self.lost_after_s}): '
                             'a marble must be judged fallen before it counts as taken off the board')


def referee_params(values: Mapping[str, Any]) -> RefereeParams:
    """The referee's parameters (a node's or a file's values, by field name) as RefereeParams."""
    return RefereeParams(**{item.name: values[item.name] for item in fields(RefereeParams) if item.name in values})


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

    def update(self, now_s: float, x: float, y: float) -> None:
        self.progress = self.path.progress(x, y, near=self.progress)
        if self.progress > self.best + self.STEP_M:
            self.best = self.progress
            self.since_s = now_s

    def stalled(self, now_s: float, timeout_s: float) -> bool:
        return now_s - self.since_s > timeout_s


class Phase(enum.Enum):
    WAITING = 'waiting'
    """No game: waiting for the marble to rest at the start."""
    PLAYING = 'playing'
    INTERRUPTED = 'interrupted'
    """After a fall or a stuck marble, until a hand has put the marble back and it rests."""


@dataclass(frozen=True, slots=True)
class _Rest:
    """A run of sightings all within the rest tolerance of its first one."""

    first_ns: int
    x: float
    y: float
    last_ns: int
    after_loss: bool
    """The run began where the marble reappeared after it was off the board."""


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
        self._rest: _Rest | None = None
        self._vanishing: Hole | None = None
        """The footprint (a hole or the goal) the last sighting was in, while a game is played."""
        self._started_ns = 0
        self._falls = self._stuck = 0
        self._failed_at = (0.0, 0.0)
        self._gone = False
        """Since the failure, the marble was off the board (a hand took it)."""
        self._lost_ns = round(params.lost_after_s * _NS)
        self._vanish_ns = round(params.vanish_s * _NS)
        self._rest_ns = round(params.rest_s * _NS)

    # -- input ------------------------------------------------------------------------------------
    def on_time(self, stamp_ns: int) -> list[GameEvent]:
        """Time has passed (the board's joint states): falls, stuck marbles and aborts need no sighting."""
        if stamp_ns <= self._now_ns:
            return []
        self._now_ns = stamp_ns
        last = self._last
        if self.phase is Phase.WAITING or last is None:
            return []
        unseen_ns = stamp_ns - last.stamp_ns
        if unseen_ns > self._lost_ns:
            self._gone = True
        if stamp_ns - self._started_ns > self.params.max_game_s * _NS:
            return [self._end(stamp_ns, GameEventKind.ABORTED, last.x, last.y, f'no goal within {self.params.max_game_s:g} s')]
        if self.phase is not Phase.PLAYING:
            return []
        if self._vanishing is not None:
            if unseen_ns < self._vanish_ns:
                return []  # falling, or a dropout over a hole: no other judgement until it is known which
            hole = self._vanishing
            if hole is self.layout.goal:
                return [self._goal(last)]
            self._falls += 1
            return [self._fail(last.stamp_ns, GameEventKind.FELL, last, f'hole at ({hole.x:.3f}, {hole.y:.3f})')]
        if unseen_ns <= self._lost_ns and self.progress.stalled(stamp_ns / _NS, self.params.stuck_timeout_s):
            self._stuck += 1
            return [self._fail(stamp_ns, GameEventKind.STUCK, last, f'no progress for {self.params.stuck_timeout_s:g} s')]
        return []

    def on_sighting(self, state: ObjectState) -> list[GameEvent]:
        """The marble as vision saw it; the events it completes (time up to its stamp first)."""
        cause = self._invalid(state)
        if cause:
            self.rejected[cause] += 1
            return []
        self.sightings += 1
        events = self.on_time(state.stamp_ns)
        last, self._last = self._last, state
        lost = last is None or state.stamp_ns - last.stamp_ns > self._lost_ns
        rest = self._rest
        if rest is None or lost or math.hypot(state.x - rest.x, state.y - rest.y) > self.params.rest_tolerance_m:
            rest = _Rest(state.stamp_ns, state.x, state.y, state.stamp_ns, lost)
        else:
            rest = _Rest(rest.first_ns, rest.x, rest.y, state.stamp_ns, rest.after_loss)
        self._rest = rest
        resting = rest.last_ns - rest.first_ns >= self._rest_ns
        at_start = resting and math.dist((rest.x, rest.y), self.layout.start) <= self.params.start_radius_m
        if self.phase is Phase.WAITING:
            if at_start:
                events.append(self._start(rest))
        elif self.phase is Phase.INTERRUPTED:
            self._gone = self._gone or lost
            if at_start and self._gone:
                events += self._start_over(rest)
            elif resting and (self._gone or math.dist((rest.x, rest.y), self._failed_at) >= self.params.resume_distance_m):
                events.append(self._resume(rest, state))
        elif at_start and rest.after_loss:
            events += self._start_over(rest)
        else:
            self._play(state, lost)
            goal = self.layout.goal
            if math.hypot(state.x - goal.x, state.y - goal.y) < goal.radius:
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
        now_s = state.stamp_ns / _NS
        if lost:  # off the board a while: wherever it is back, progress is measured from there
            self.progress.restart(now_s, self.layout.path.progress(state.x, state.y))
        else:
            self.progress.update(now_s, state.x, state.y)
        self._vanishing = self._footprint(state.x, state.y)

    def _footprint(self, x: float, y: float) -> Hole | None:
        margin = self.params.footprint_margin_m
        for hole in (*self.layout.holes, self.layout.goal):
            if math.hypot(x - hole.x, y - hole.y) < hole.radius + margin:
                return hole
        return None

    def _event(self, stamp_ns: int, kind: GameEventKind, x: float, y: float, detail: str = '') -> GameEvent:
        return GameEvent(stamp_ns=stamp_ns, game=self.game, kind=kind, x=x, y=y, detail=detail)

    def _start(self, rest: _Rest) -> GameEvent:
        self.game += 1
        self.phase = Phase.PLAYING
        self._started_ns = rest.first_ns
        self._falls = self._stuck = 0
        self._vanishing = None
        self._rest = dataclasses.replace(rest, after_loss=False)  # this rest started the game: not a start over
        self.progress.restart(rest.first_ns / _NS, 0.0)
        return self._event(rest.first_ns, GameEventKind.STARTED, rest.x, rest.y)

    def _resume(self, rest: _Rest, now: ObjectState) -> GameEvent:
        self.phase = Phase.PLAYING
        self._rest = dataclasses.replace(rest, after_loss=False)  # its return is judged: no start over
        self.progress.restart(rest.first_ns / _NS, self.layout.path.progress(rest.x, rest.y))
        self._vanishing = self._footprint(now.x, now.y)
        return self._event(rest.first_ns, GameEventKind.RESUMED, rest.x, rest.y)

    def _start_over(self, rest: _Rest) -> list[GameEvent]:
        aborted = self._end(rest.first_ns, GameEventKind.ABORTED, rest.x, rest.y, 'put back at the start')
        return [aborted, self._start(rest)]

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
        seen = f'{(self._now_ns - last.stamp_ns) / _NS:.2f} s ago' if last is not None else 'never'
        return {'phase': self.phase.value, 'game': self.game, 'progress_m': f'{self.progress.progress:.3f}',
                'since_progress_s': f'{max(0.0, self._now_ns / _NS - self.progress.since_s):.1f}'
                if self.phase is Phase.PLAYING else '-', 'marble last seen': seen, 'sightings': self.sightings}
