"""Games as the paper plays them, judged from ground truth: start, goal, falls, stuck marbles, play resumed past them.

The simulator's referee follows the marble's true progress along the layout's reference path, by
the rule the referee of a real cell uses (:class:`~lfo_primitives_ros.maze.referee.PathProgress`,
the same :class:`~lfo_primitives_ros.maze.referee.RefereeParams`). A fall into a hole, or no
progress for ``stuck_timeout_s``, is a failure: it is reported, and the simulated person's hand
(:class:`HandParams`) puts the marble back on the path ``resume_offset_m`` beyond the failure point
(clear of every hole), at rest, so play goes on (the task criterion charges each failure 10 s).
Reaching the goal ends the game. These events are the reference the observing referee is measured
against (``lfo_sim_bridge.maze.referee_agreement``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.maze.layout import Hole, Layout
from lfo_primitives_ros.maze.referee import PathProgress, RefereeParams

__all__ = ['GameReferee', 'HandParams']


@dataclass(frozen=True, kw_only=True)
class HandParams:
    """The simulated person's hand, which puts the marble back after a fall or a stuck marble."""

    time_s: float = 0.0
    """How long the marble is off the board, in the hand, before it is put back. 0 puts it back at once:
    the in-process harness, which judges from ground truth; a cell judged from its camera needs time
    to see the marble gone (``maze_sim``'s ``hand_time_s``)."""
    resume_offset_m: float = 0.02
    """How far along the path past the failure point the marble is put back."""
    short_of_goal: bool = False
    """Where past the failure is the goal, put the marble back just short of it, as a person would (a marble
    put into the goal is gone at once: no camera sees it back). False, the in-process harness's hand, puts it
    into the goal, as that harness always has (its figures stay comparable)."""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.time_s) and self.time_s >= 0):
            raise ValueError(f'the hand time ({self.time_s} s) must be finite and non-negative')


class GameReferee:
    """Turns true marble positions into game events; tells the simulator where the hand puts the marble back."""

    def __init__(self, layout: Layout, params: RefereeParams, hand: HandParams) -> None:
        self.layout = layout
        self.params = params
        self.hand = hand
        self.game = 0
        self.running = False
        self._progress = PathProgress(layout.path)
        self._resume_progress = 0.0
        self.started_s = 0.0
        self.falls = 0
        self.stuck = 0

    @property
    def progress(self) -> float:
        return self._progress.progress

    def start(self, now_s: float) -> GameEvent:
        self.game += 1
        self.running = True
        self._progress.restart(now_s, 0.0)
        self.started_s = now_s
        self.falls = self.stuck = 0
        x, y = self.layout.start
        return self._event(now_s, GameEventKind.STARTED, x, y)

    def _event(self, now_s: float, kind: GameEventKind, x: float, y: float, detail: str = '') -> GameEvent:
        return GameEvent(stamp_ns=round(now_s * 1e9), game=self.game, kind=kind, x=x, y=y, detail=detail)

    def resume_point(self, progress: float) -> tuple[float, float, float]:
        """The first path point past ``progress + resume_offset`` where a marble rests clear of holes.

        Past the path's end it is the goal, or with ``short_of_goal`` the last such point before the goal.
        """
        layout, goal = self.layout, self.layout.goal
        clear = layout.marble_radius + 0.002

        def rests(x: float, y: float) -> bool:
            return layout.free(x, y) and all(math.hypot(x - h.x, y - h.y) > h.radius + clear for h in layout.holes)

        def in_goal(x: float, y: float) -> bool:
            return self.hand.short_of_goal and math.hypot(x - goal.x, y - goal.y) < goal.radius + clear

        s = progress + self.hand.resume_offset_m
        while s < layout.path.length and not in_goal(*layout.path.point_at(s)):
            x, y = layout.path.point_at(s)
            if rests(x, y):
                return x, y, s
            s += 0.002
        if self.hand.short_of_goal:
            while s > 0.0:
                s -= 0.002
                x, y = layout.path.point_at(s)
                if rests(x, y) and not in_goal(x, y):
                    return x, y, s
        x, y = layout.path.points[-1]
        return x, y, layout.path.length

    def update(
        self, now_s: float, x: float, y: float, fell_into: Hole | None
    ) -> tuple[list[GameEvent], tuple[float, float] | None]:
        """Events since the last update, and where the hand is to put the marble back after a failure.

        After a failure the game waits for :meth:`resume`; it is not updated meanwhile.
        """
        if not self.running:
            return [], None
        progress = self._progress
        progress.update(now_s, x, y)
        goal = self.layout.goal
        if math.hypot(x - goal.x, y - goal.y) < goal.radius:
            self.running = False
            return [self._event(now_s, GameEventKind.GOAL, x, y,
                                f'{now_s - self.started_s:.2f} s, {self.falls} falls, {self.stuck} stuck')], None
        if now_s - self.started_s > self.params.max_game_s:
            self.running = False
            return [self._event(now_s, GameEventKind.ABORTED, x, y, f'no goal within {self.params.max_game_s:g} s')], None
        if fell_into is not None:
            self.falls += 1
            failure = self._event(now_s, GameEventKind.FELL, x, y, f'hole at ({fell_into.x:.3f}, {fell_into.y:.3f})')
        elif progress.stalled(now_s, self.params.stuck_timeout_s):
            self.stuck += 1
            failure = self._event(now_s, GameEventKind.STUCK, x, y,
                                  f'no progress for {self.params.stuck_timeout_s:g} s')
        else:
            return [], None
        rx, ry, self._resume_progress = self.resume_point(max(progress.progress, progress.best))
        return [failure], (rx, ry)

    def resume(self, now_s: float, x: float, y: float) -> GameEvent:
        """The hand has put the marble back at (x, y), the point :meth:`update` gave: play goes on from there."""
        self._progress.restart(now_s, self._resume_progress)
        return self._event(now_s, GameEventKind.RESUMED, x, y)
