"""The air hockey referee that judges games from what a cell observes: the puck as vision saw it, the table, time.

The simulator's rules (``lfo_sim_bridge.hockey.rules``) see the true puck at every millisecond and
decide where it is put. A real cell knows only what its head camera saw: the puck is hidden under
the robot's arm now and then, and a puck that went into a goal is simply gone until someone puts
it down again. :class:`HockeyReferee` turns sightings of the puck (vision's estimates, ``table``
frame) and the passing of time (the camera's frames, which keep coming whether the puck is seen or
not) into the same game events as the rules:

- SERVED: the puck, out of play, is seen at rest on the table (within ``rest_tolerance_m`` for
  ``rest_s``): it was put down to be served, by the player whose half it is on. Out of play means:
  never seen yet, or after a goal, a puck off the table or a re-serve (a hand may put it back
  without it ever vanishing), or gone for ``out_s`` after a game ended (the puck of the last game,
  still in play, serves nothing). A puck in play that is gone for ``out_s`` and comes back at rest
  at least ``moved_m`` from where it vanished was put in play again too (the referee missed why it
  went out; its detail says so). No game running: STARTED comes first, stamped as the serve.
- GOAL: the puck vanishes while heading through a goal mouth (its last sighting, carried on by its
  velocity for ``carry_s`` or ``carry_m``, crosses a goal line with the centre inside the opening)
  and stays gone for ``vanish_s``; or it is seen beyond a goal line inside the opening (for ``outside_s``,
  or gone from there for ``vanish_s``); or, judged
  late, it is put back in play (above) after vanishing on its way through a goal mouth within
  ``late_carry_s`` (slow, and hidden by the arm over the last centimetres). The scorer is the player
  whose goal it is not. It is stamped with when the puck crossed the line (the carried sighting's
  time there), which the referee knows ``vanish_s`` later.
- OFF_TABLE: the puck is seen more than ``off_margin_m`` outside the rims, not through a goal
  opening, for ``outside_s`` (a single sighting there may be vision's mistake); the player whose half
  it left serves.
- STUCK: the puck has been on one half (x < 0 the robot's) for longer than ``side_limit_s`` (the
  rules' 15 s), seen or not; the other player serves. The half's clock starts where the puck
  crossed the centre line, between the sightings either side of it.
- ENDED: ``game_s`` of time since the game's first serve; its detail gives the final score. A game
  is play to time, as ``hockey_sim``'s ``duration_s`` plays one: the next starts with the next serve.

Where the puck is heading is judged by its sighting's velocity and by the way it moved since the
sighting before (within ``motion_gap_s``): a tracker that found the puck again after the arm hid it
reports it at rest for its first frames, which the puck sliding into the goal behind the arm is not.

What is not a goal: a puck unseen anywhere else (under the arm, frames missed) is a dropout and
nothing is judged; one that comes back within ``vanish_s`` never went in. As in the maze's referee,
how long the puck has been unseen is counted on the clock from when its last sighting arrived (a
sighting late by vision's latency is no vanishing), and sightings in another frame, with non-finite
values or older than the last are counted in :attr:`rejected` and never judged. Nothing here imports
rclpy: the ``referee`` node runs this object, and the tests run it on the simulator's play.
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
from lfo_primitives_ros.hockey.table import Table

__all__ = ['PERSON', 'ROBOT', 'HockeyReferee', 'Phase', 'RefereeParams', 'final_score', 'referee_params', 'scorer_of']

ROBOT = 'robot'
PERSON = 'person'
_NS = 1_000_000_000


@dataclass(frozen=True, kw_only=True)
class RefereeParams:
    """What a game is (``game_s``, ``side_limit_s``, the rules') and how the puck is seen."""

    game_s: float = 60.0
    """A game is this much time from its first serve; it ends with the score (ENDED)."""
    side_limit_s: float = 15.0
    """A puck on one half for longer than this is re-served by the other player."""
    frame_id: str = frames.TABLE
    """The frame sightings must be in."""
    rest_s: float = 0.05
    """How long a puck put down must be seen at rest to be served (3 frames at 60 Hz; a person reacts in 0.15 s)."""
    rest_tolerance_m: float = 0.01
    """A puck seen within this of where it was first seen is at rest there (vision's noise is a few mm)."""
    carry_s: float = 0.15
    """A vanished puck's last sighting is carried on by its velocity this long to find the goal mouth it went through."""
    carry_m: float = 0.05
    """... or this far, for a slow puck last seen just short of the line (the arm hides the goal mouth's corners)."""
    late_carry_s: float = 1.0
    """A puck gone for ``out_s`` and put back in play went in if its last sighting, carried on this long, did."""
    vanish_s: float = 0.3
    """A puck unseen this long since it was heading through a goal mouth went in (a served puck is gone for 1 s)."""
    out_s: float = 0.5
    """A puck unseen this long was taken off the table (or the referee missed it leaving): it may be served again."""
    moved_m: float = 0.1
    """A puck gone for ``out_s`` that comes back at rest this far from where it vanished was put in play again."""
    off_margin_m: float = 0.03
    """A puck seen this far outside the rims (not in a goal opening) is off the table."""
    motion_gap_s: float = 0.05
    """Two sightings at most this far apart say how the puck moved between them (3 frames at 60 Hz)."""
    outside_s: float = 0.05
    """A puck seen beyond a goal line or off the table is judged there once seen there this long (or gone from there):
    a single sighting out there may be vision's mistake (a blob beside the table)."""

    def __post_init__(self) -> None:
        check_positive(self)
        if self.vanish_s > self.out_s:
            raise ValueError(f'vanish_s ({self.vanish_s}) must not exceed out_s ({self.out_s}): '
                             'a puck must be judged in the goal before it counts as taken off the table')


def referee_params(values: Mapping[str, Any]) -> RefereeParams:
    """The referee's parameters (a node's or a file's values, by field name) as RefereeParams."""
    return params_from_values(RefereeParams, values)


def scorer_of(goal: GameEvent) -> str:
    """Who scored a GOAL: the player whose goal it is not (the robot's goal is at x < 0)."""
    return PERSON if goal.x < 0 else ROBOT


def final_score(score: Mapping[str, int]) -> str:
    return f'robot {score[ROBOT]} - person {score[PERSON]}'


class Phase(enum.Enum):
    WAITING = 'waiting'
    """No game: waiting for a serve."""
    OUT = 'out of play'
    """A game runs; the puck went out (goal, off the table, re-serve) and is waiting to be served."""
    PLAYING = 'playing'


@dataclass(frozen=True, slots=True)
class _Crossing:
    """Where and when the carried last sighting crosses a goal line inside the opening."""

    goal: str
    stamp_ns: int
    x: float
    y: float


def _half(x: float) -> str:
    return ROBOT if x < 0 else PERSON


def _other(player: str) -> str:
    return PERSON if player == ROBOT else ROBOT


class HockeyReferee:
    """Game events from sightings of the puck (:meth:`on_sighting`) and the passing of time (:meth:`on_time`)."""

    def __init__(self, table: Table, params: RefereeParams) -> None:
        self.table = table
        self.params = params
        self.phase = Phase.WAITING
        self.game = 0
        self.score: dict[str, int] = {ROBOT: 0, PERSON: 0}
        self.rejected: Counter[str] = Counter()
        self.sightings = 0
        self._now_ns = -1
        self._last: ObjectState | None = None
        self._arrived_ns = -1
        """The clock when the last sighting arrived: vision's latency is not time unseen."""
        self._rest_ns = round(params.rest_s * _NS)
        self._vanish_ns = round(params.vanish_s * _NS)
        self._out_ns = round(params.out_s * _NS)
        self._side_ns = round(params.side_limit_s * _NS)
        self._rest = Dwell(params.rest_tolerance_m, self._rest_ns)
        self._may_serve = True
        """Whether a puck put down at rest now is a serve (see the module's SERVED)."""
        self._started_ns = 0
        self._side = ''
        self._side_since_ns = 0
        self._heading: _Crossing | None = None
        self._moved = (0.0, 0.0)
        """How the puck moved from the sighting before the last to the last (m/s), if they were close enough in time."""
        self._outside: tuple[str, ObjectState] | None = None
        """Where outside the table (``goal``, ``off``) the puck has been seen since which sighting."""
        self._outside_last_ns = 0
        self._outside_ns = round(params.outside_s * _NS)
        self._gap_ns = round(params.motion_gap_s * _NS)
        self._vanished: ObjectState | None = None
        """The puck's last sighting before it was gone for ``out_s``, while in play."""

    # -- input ------------------------------------------------------------------------------------
    def on_time(self, stamp_ns: int) -> list[GameEvent]:
        """Time has passed (a camera frame): goals, re-serves and the final whistle need no sighting."""
        if stamp_ns <= self._now_ns:
            return []
        self._now_ns = stamp_ns
        events: list[GameEvent] = []
        last = self._last
        if self.phase is Phase.PLAYING and last is not None:
            unseen_ns = stamp_ns - self._arrived_ns
            seen_ns = last.stamp_ns + unseen_ns  # now, on the clock the sightings are stamped by
            if self._heading is not None and unseen_ns >= self._vanish_ns:
                events.append(self._goal(self._heading))
            elif seen_ns - self._side_since_ns > self._side_ns:
                stuck_ns = self._side_since_ns + self._side_ns
                events.append(self._out(stuck_ns, GameEventKind.STUCK, last.x, last.y,
                                        f"on the {self._side}'s half for {self.params.side_limit_s:g} s", _other(self._side)))
            elif unseen_ns >= self._out_ns and self._vanished is None:
                self._vanished = last
        if self.phase is not Phase.WAITING and stamp_ns - self._started_ns >= self.params.game_s * _NS:
            events.append(self._end(self._started_ns + round(self.params.game_s * _NS)))
        return events

    def on_sighting(self, state: ObjectState) -> list[GameEvent]:
        """The puck as vision saw it; the events it completes (time up to its stamp first)."""
        cause = self._invalid(state)
        if cause:
            self.rejected[cause] += 1
            return []
        self.sightings += 1
        events = self.on_time(state.stamp_ns)
        last, self._last = self._last, state
        self._arrived_ns = self._now_ns
        gone = last is None or state.stamp_ns - last.stamp_ns >= self._out_ns
        if gone and self.phase is Phase.WAITING:
            self._may_serve = True  # the last game's puck was taken away
        self._rest.update(state, lost=gone)
        at_rest = self._rest.lasted(self._rest_ns) and self.table.on_table(state.x, state.y)
        if self.phase is not Phase.PLAYING:
            if self._may_serve and at_rest:
                events += self._serve(detail='')
            return events
        vanished, first = self._vanished, self._rest.first
        if vanished is not None:
            if not self._rest.after_loss or first is None or \
                    math.dist((first.x, first.y), (vanished.x, vanished.y)) < self.params.moved_m:
                self._vanished = None  # moving on, or back where it went: it was hidden, not taken
            elif at_rest:
                went_in = self._crossing(vanished, self._moved, horizon_s=self.params.late_carry_s, horizon_m=0.0)
                if went_in is not None:
                    events.append(self._goal(went_in, late=True))
                return events + self._serve(detail='' if went_in else '; put back in play')
        return events + self._play(last, state)

    def _invalid(self, state: ObjectState) -> str:
        if state.frame_id != self.params.frame_id:
            return 'wrong_frame'
        if not all(math.isfinite(v) for v in (state.x, state.y, state.vx, state.vy)):
            return 'not_finite'
        if self._last is not None and state.stamp_ns <= self._last.stamp_ns:
            return 'out_of_order'
        return ''

    # -- judging ----------------------------------------------------------------------------------
    def _play(self, last: ObjectState | None, state: ObjectState) -> list[GameEvent]:
        t, x, y = self.table, state.x, state.y
        beyond = abs(x) - t.length / 2
        where = 'goal' if beyond > 0 and abs(y) < t.goal_width / 2 else 'off' if \
            beyond > self.params.off_margin_m or abs(y) - t.width / 2 > self.params.off_margin_m else ''
        outside = self._outside
        if not where or outside is None or outside[0] != where or state.stamp_ns - self._outside_last_ns > self._gap_ns:
            self._outside = outside = (where, state) if where else None
        self._outside_last_ns = state.stamp_ns
        if outside is not None:  # one sighting out there may be vision's mistake: seen there a while, or gone from there
            first = outside[1]
            if where == 'goal':
                self._heading = _Crossing(_half(first.x), first.stamp_ns, math.copysign(t.length / 2, first.x), first.y)
            else:
                self._heading = None
            if state.stamp_ns - first.stamp_ns < self._outside_ns:
                return []
            if where == 'goal':
                return [self._goal(self._heading)] if self._heading is not None else []
            side = _half(first.x)
            return [self._out(first.stamp_ns, GameEventKind.OFF_TABLE, first.x, first.y, f"left the {side}'s half", side)]
        side = _half(x)
        if side != self._side:
            crossed_ns = state.stamp_ns
            if last is not None and last.x != x and _half(last.x) != side:  # between the sightings either side
                crossed_ns = round(last.stamp_ns + (state.stamp_ns - last.stamp_ns) * (0.0 - last.x) / (x - last.x))
            self._side, self._side_since_ns = side, crossed_ns
        self._moved = (0.0, 0.0)
        if last is not None and 0 < state.stamp_ns - last.stamp_ns <= self.params.motion_gap_s * _NS:
            dt = (state.stamp_ns - last.stamp_ns) / _NS
            self._moved = ((x - last.x) / dt, (y - last.y) / dt)
        self._heading = self._crossing(state, self._moved, horizon_s=self.params.carry_s, horizon_m=self.params.carry_m)
        return []

    def _crossing(self, state: ObjectState, moved: tuple[float, float], *, horizon_s: float,
                  horizon_m: float) -> _Crossing | None:
        """The goal line the puck's way for ``horizon_s`` (or ``horizon_m``) crosses inside the opening, if any.

        Its way by its velocity, or else by how it ``moved`` since the sighting before.
        """
        for vx, vy in ((state.vx, state.vy), moved):
            if vx == 0.0:
                continue
            line = math.copysign(self.table.length / 2, vx)
            dt = (line - state.x) / vx
            if dt < 0.0 or (dt > horizon_s and abs(line - state.x) > horizon_m):
                continue
            y = state.y + vy * dt
            if abs(y) < self.table.goal_width / 2:
                return _Crossing(_half(line), state.stamp_ns + round(dt * _NS), line, y)
        return None

    def _event(self, stamp_ns: int, kind: GameEventKind, x: float, y: float, detail: str = '') -> GameEvent:
        return GameEvent(stamp_ns=stamp_ns, game=self.game, kind=kind, x=x, y=y, detail=detail)

    def _serve(self, *, detail: str) -> list[GameEvent]:
        at = self._rest.first
        assert at is not None
        server = _half(at.x)
        events = []
        if self.phase is Phase.WAITING:
            self.game += 1
            self.score = {ROBOT: 0, PERSON: 0}
            self._started_ns = at.stamp_ns
            events.append(self._event(at.stamp_ns, GameEventKind.STARTED, at.x, at.y, f'{server} serves first'))
        self.phase = Phase.PLAYING
        self._may_serve = False
        self._heading = self._vanished = None
        self._outside = None
        self._side, self._side_since_ns = server, at.stamp_ns
        return [*events, self._event(at.stamp_ns, GameEventKind.SERVED, at.x, at.y, f'{server} serves{detail}')]

    def _goal(self, crossing: _Crossing, *, late: bool = False) -> GameEvent:
        scorer = _other(crossing.goal)
        self.score[scorer] += 1
        return self._out(crossing.stamp_ns, GameEventKind.GOAL, crossing.x, crossing.y,
                         f"{scorer} scored: {final_score(self.score)}{' (seen when put back)' if late else ''}", crossing.goal)

    def _out(self, stamp_ns: int, kind: GameEventKind, x: float, y: float, detail: str, server: str) -> GameEvent:
        self.phase = Phase.OUT
        self._may_serve = True
        self._heading = self._vanished = None
        self._outside = None
        return self._event(stamp_ns, kind, x, y, f'{detail}; {server} serves')

    def _end(self, stamp_ns: int) -> GameEvent:
        self.phase = Phase.WAITING
        self._may_serve = False  # the puck still in play is no serve: it must be taken away first
        self._heading = self._vanished = None
        return self._event(stamp_ns, GameEventKind.ENDED, 0.0, 0.0, f'full time: {final_score(self.score)}')

    # -- reporting --------------------------------------------------------------------------------
    def summary(self) -> dict[str, object]:
        """What the referee is judging now, for diagnostics."""
        last = self._last
        seen = f'{(self._now_ns - self._arrived_ns) / _NS:.2f} s ago' if last is not None else 'never'
        on_half = f'{self._side} {(self._now_ns - self._side_since_ns) / _NS:.1f} s' \
            if self.phase is Phase.PLAYING else '-'
        return {'phase': self.phase.value, 'game': self.game, 'score': final_score(self.score),
                'game_time_s': f'{max(0, self._now_ns - self._started_ns) / _NS:.1f}' if self.game else '-',
                'puck on half': on_half, 'puck last seen': seen, 'sightings': self.sightings}
