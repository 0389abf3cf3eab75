"""Primitive recognition for the maze: observed play cut into instances of the five primitives.

An instance runs from one observable event to the next (see :mod:`lfo_primitives_ros.maze.task`):

- *leave_corner*: from the marble's capture in a corner until it is clear of that corner;
- *roll_to_corner*: from wherever it began until the marble is captured in a corner;
- *roll_off_wall* / *roll_from_wall*: begun on a wall, ended by leaving it past its end / along it;
- *guide*: begun touching no wall, ended by the first lasting touch (or the goal).

Each instance becomes a data point: the state where it began, its kind, and the outcome it reached
(the sub-goal). Recognition is causal, so the same object segments a replayed bag and live play;
confirmed events (a lasting touch, a lasting release) are dated back to when they began, so an
instance's boundary is where the event happened, not where it was confirmed.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque

from lfo_msgs_py.values import BoardTilt, GameEvent, GameEventKind, ObjectState, PrimitiveInstance
from lfo_primitives_ros.framework.database import ModelSample
from lfo_primitives_ros.maze.layout import Layout
from lfo_primitives_ros.maze.task import (
    ContactEvents,
    ContactParams,
    Event,
    EventKind,
    MazeGeometry,
    Observation,
    ObservationAssembler,
)

__all__ = ['MazeRecognizer', 'PlayObserver']

_ENDS_ON_WALL = {EventKind.ROLLED_OFF: 'roll_off_wall', EventKind.RELEASED: 'roll_from_wall'}
_KEPT_FRAMES = 120
"""Observations kept for a start that arrives late: 2 s at 60 Hz."""
_LATE_START_NS = 1_000_000_000
"""The latest a start arrives after the frames it began with (the referee's rest_s, 0.1 s, many times over);
older frames kept are another game's, maybe on another clock (the bag before)."""


def _furthest_from_chord(path: list[tuple[int, float, float]], start: tuple[float, float],
                         end: tuple[float, float]) -> tuple[float, float]:
    """The point of ``path`` furthest from the straight line between its two ends.

    A guide goes to its via point and then to its end in straight lines, so the via point must be where the
    person's way bent. The point reached halfway in time cut the corner of a way that first rose from the
    bottom wall and then ran along the lane: the agent's straight line to it passed within 2 mm of the edge
    of the hole the person went around (4 of the 11 falls in 120 games on the board variants; none after).
    """
    (x0, y0), (x1, y1) = start, end
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy)
    if length < 1e-9:
        _, x, y = max(path, key=lambda p: math.hypot(p[1] - x0, p[2] - y0))
        return x, y
    _, x, y = max(path, key=lambda p: abs((p[1] - x0) * dy - (p[2] - y0) * dx))
    return x, y


class MazeRecognizer:
    """Feeds on observations one game at a time and returns each instance once it has ended."""

    def __init__(self, layout: Layout, params: ContactParams, *, source: str) -> None:
        self.source = source
        self._events = ContactEvents(MazeGeometry(layout, params))
        # Long enough to date a confirmed event back to its beginning at any camera rate up to 240 Hz.
        self._recent: deque[Observation] = deque(maxlen=240)
        self.game = 0
        self._start: Observation | None = None
        self._kind: str | None = None
        self._began_on_wall = False
        self._fresh = False
        self._path: list[tuple[int, float, float]] = []
        """(stamp_ns, x, y) of the instance in progress."""

    def start(self, game: int) -> None:
        """A game starts (or play resumes elsewhere after a failure): the next observation begins an instance."""
        self.game = game
        self.abandon()

    def abandon(self) -> None:
        """Drop the instance in progress: the marble fell or got stuck, so it reached no outcome."""
        self._start = None
        self._fresh = True
        self._recent.clear()

    def feed(self, obs: Observation) -> list[PrimitiveInstance]:
        """One observation; the instances it completed (usually none)."""
        if self._recent and obs.stamp_ns <= self._recent[-1].stamp_ns:
            raise ValueError(f'observation at {obs.stamp_ns} ns is not after the previous one '
                             f'({self._recent[-1].stamp_ns} ns)')
        self._recent.append(obs)
        self._path.append((obs.stamp_ns, obs.x, obs.y))
        if self._fresh:
            self._fresh = False
            self._events.reset()
            self._events.update(obs)
            if self._events.capture_now(obs):
                # Placed at rest: its first velocity estimates still remember where it was before.
                self._begin(dataclasses.replace(obs, vx=0.0, vy=0.0), 'leave_corner')
            else:
                self._begin(obs, None)
            return []
        found = []
        for event in self._events.update(obs):
            found.extend(self._on(event))
        return found

    def finish(self) -> list[PrimitiveInstance]:
        """The game reached its goal: a free roll in progress ends there; anything else never reached its outcome."""
        found = []
        if self._start is not None and self._kind is None and not self._began_on_wall and self._recent:
            found = self._end('guide', self._recent[-1])
        self._start = None
        return found

    def _on(self, event: Event) -> list[PrimitiveInstance]:
        at = self._at(event.stamp_ns)
        if self._kind == 'leave_corner':
            if event.kind is not EventKind.CLEARED:
                return []
            found = self._end('leave_corner', at)
            self._begin(at, None)
        elif event.kind is EventKind.CAPTURED:
            found = self._end('roll_to_corner', at)
            self._begin(at, 'leave_corner')
        elif event.kind is EventKind.TOUCHED and not self._began_on_wall:
            found = self._end('guide', at)
            self._begin(at, None)
        elif event.kind in _ENDS_ON_WALL and self._began_on_wall:
            found = self._end(_ENDS_ON_WALL[event.kind], at)
            self._begin(at, None)
        else:
            return []
        return found

    def _at(self, stamp_ns: int) -> Observation:
        """The observation an event is dated to (never before the instance in progress began)."""
        floor = self._start.stamp_ns if self._start is not None else 0
        for obs in self._recent:
            if obs.stamp_ns >= max(stamp_ns, floor):
                return obs
        return self._recent[-1]

    def _begin(self, obs: Observation, kind: str | None) -> None:
        self._path = [(o.stamp_ns, o.x, o.y) for o in self._recent if o.stamp_ns >= obs.stamp_ns]
        self._start = obs
        self._kind = kind
        self._began_on_wall = bool(self._events.on_wall)

    def _end(self, kind: str, at: Observation) -> list[PrimitiveInstance]:
        start = self._start
        if start is None or at.stamp_ns <= start.stamp_ns:
            return []
        sub_goal = at.sub_goal(kind)
        if kind == 'guide':  # a free roll need not be straight: where it strayed furthest from straight shapes the way
            way = [p for p in self._path if p[0] <= at.stamp_ns] or self._path
            via = _furthest_from_chord(way, (start.x, start.y), (at.x, at.y))
            sub_goal.update(via_x=via[0], via_y=via[1])
        return [PrimitiveInstance(kind=kind, start_state=start.state, sub_goal=sub_goal, source=self.source,
                                  game=self.game, start_ns=start.stamp_ns, end_ns=at.stamp_ns)]


class PlayObserver:
    """Recognition of whole games from the cell's topics, live or replayed from a bag.

    Marble states are paired with the board tilt at their time; games are followed through the
    game events, so an instance cut short by a fall or a stuck marble is dropped, not stored with
    an outcome it never reached, and observations outside a game are ignored. With
    ``follow_games=False`` (a cell where nothing referees games) all play is one game from the
    first observation.

    A game (or play resumed) begins at its event's stamp, not when the event arrives: the referee
    dates a start back to the first sighting at rest, so the frames from then on came before it and
    are played to the recogniser when it does; frames stamped before it that come after it (the
    referee's and this node's subscriptions are not delivered in one order) are not part of the game.
    Fed to it, a frame taken while the marble was still being put down began a bogus 0.18 s
    roll-to-corner into the start corner.
    """

    def __init__(self, recognizer: MazeRecognizer, *, follow_games: bool = True) -> None:
        self.recognizer = recognizer
        self._assembler = ObservationAssembler()
        self._playing = False
        self._follow_games = follow_games
        if not follow_games:
            self.recognizer.start(1)
            self._playing = True
        self._last_ns = -1
        self._recent: deque[Observation] = deque(maxlen=_KEPT_FRAMES)
        """The latest observations, for a game whose start arrives after its first frames."""

    @property
    def game(self) -> int:
        return self.recognizer.game

    @property
    def source(self) -> str:
        return self.recognizer.source

    @source.setter
    def source(self, source: str) -> None:
        """Another source (bag): nothing seen before is of its games."""
        self.recognizer.source = source
        self._recent.clear()

    def take_samples(self) -> list[ModelSample]:
        """The maze learns no environment model from what it observes: none."""
        return []

    def on_tilt(self, tilt: BoardTilt) -> list[PrimitiveInstance]:
        """The board tilt at a stamp, paired with the marble states that follow (it ends no instance)."""
        self._assembler.on_tilt(tilt)
        return []

    def on_marble(self, marble: ObjectState) -> list[PrimitiveInstance]:
        obs = self._assembler.observe(marble)
        return [] if obs is None else self.on_observation(obs)

    def on_observation(self, obs: Observation) -> list[PrimitiveInstance]:
        """An observation already paired with its tilt (a node's own assembler did it)."""
        if self._recent and obs.stamp_ns < self._recent[-1].stamp_ns:
            self._recent.clear()  # another bag, or a restarted simulator, on a clock from zero again
        self._recent.append(obs)
        if not self._playing or obs.stamp_ns <= self._last_ns:
            return []
        self._last_ns = obs.stamp_ns
        return self.recognizer.feed(obs)

    def on_game_event(self, event: GameEvent) -> list[PrimitiveInstance]:
        if not self._follow_games:
            return []
        if event.kind in (GameEventKind.STARTED, GameEventKind.RESUMED):
            self.recognizer.start(event.game)
            self._playing = True
            # Only what was seen from the event on; that may be on a clock from zero again (another bag).
            self._last_ns = event.stamp_ns - 1
            found = []
            for obs in [o for o in self._recent if 0 <= o.stamp_ns - event.stamp_ns <= _LATE_START_NS]:
                self._last_ns = obs.stamp_ns
                found += self.recognizer.feed(obs)
            return found
        if event.kind in (GameEventKind.FELL, GameEventKind.STUCK):
            self.recognizer.abandon()
        elif event.kind is GameEventKind.GOAL and self._playing:
            self._playing = False
            return self.recognizer.finish()
        else:  # ABORTED, or a goal outside a game
            self.recognizer.abandon()
            self._playing = False
        return []
