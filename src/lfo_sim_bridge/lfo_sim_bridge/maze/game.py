"""Games as the paper plays them: start, goal, falls and stuck marbles, and play resumed past them.

The referee follows the marble's progress along the layout's reference path. A fall into a hole,
or no progress for ``stuck_timeout_s``, is a failure: it is reported, and the marble is put back on
the path ``resume_offset_m`` beyond the failure point (clear of every hole), at rest, so play goes
on (the task criterion charges each failure 10 s). Reaching the goal ends the game.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.maze.layout import Hole, Layout

__all__ = ['GameReferee', 'RefereeParams']

_PROGRESS_STEP_M = 0.005


@dataclass(frozen=True, kw_only=True)
class RefereeParams:
    stuck_timeout_s: float = 10.0
    resume_offset_m: float = 0.02
    max_game_s: float = 300.0


class GameReferee:
    """Turns marble positions into game events; tells the simulator where to resume the marble."""

    def __init__(self, layout: Layout, params: RefereeParams) -> None:
        self.layout = layout
        self.params = params
        self.game = 0
        self.running = False
        self.progress = 0.0
        self._best_progress = 0.0
        self._progress_time_s = 0.0
        self.started_s = 0.0
        self.falls = 0
        self.stuck = 0

    def start(self, now_s: float) -> GameEvent:
        self.game += 1
        self.running = True
        self.progress = self._best_progress = 0.0
        self._progress_time_s = self.started_s = now_s
        self.falls = self.stuck = 0
        x, y = self.layout.start
        return self._event(now_s, GameEventKind.STARTED, x, y)

    def _event(self, now_s: float, kind: GameEventKind, x: float, y: float, detail: str = '') -> GameEvent:
        return GameEvent(stamp_ns=round(now_s * 1e9), game=self.game, kind=kind, x=x, y=y, detail=detail)

    def resume_point(self, progress: float) -> tuple[float, float, float]:
        """The first path point past ``progress + resume_offset`` where a marble rests clear of holes."""
        layout = self.layout
        clear = layout.marble_radius + 0.002
        s = progress + self.params.resume_offset_m
        while s < layout.path.length:
            x, y = layout.path.point_at(s)
            if layout.free(x, y) and all(math.hypot(x - h.x, y - h.y) > h.radius + clear for h in layout.holes):
                return x, y, s
            s += 0.002
        x, y = layout.path.points[-1]
        return x, y, layout.path.length

    def update(
        self, now_s: float, x: float, y: float, fell_into: Hole | None
    ) -> tuple[list[GameEvent], tuple[float, float] | None]:
        """Events since the last update, and where to put the marble if play resumes elsewhere."""
        if not self.running:
            return [], None
        self.progress = self.layout.path.progress(x, y, near=self.progress)
        if self.progress > self._best_progress + _PROGRESS_STEP_M:
            self._best_progress = self.progress
            self._progress_time_s = now_s
        goal = self.layout.goal
        if math.hypot(x - goal.x, y - goal.y) < goal.radius:
            self.running = False
            return [self._event(now_s, GameEventKind.GOAL, x, y,
                                f'{now_s - self.started_s:.2f} s, {self.falls} falls, {self.stuck} stuck')], None
        if now_s - self.started_s > self.params.max_game_s:
            self.running = False
            return [self._event(now_s, GameEventKind.ABORTED, x, y, f'no goal within {self.params.max_game_s:g} s')], None
        failure = None
        if fell_into is not None:
            self.falls += 1
            failure = self._event(now_s, GameEventKind.FELL, x, y, f'hole at ({fell_into.x:.3f}, {fell_into.y:.3f})')
        elif now_s - self._progress_time_s > self.params.stuck_timeout_s:
            self.stuck += 1
            failure = self._event(now_s, GameEventKind.STUCK, x, y,
                                  f'no progress for {self.params.stuck_timeout_s:g} s')
        if failure is None:
            return [], None
        rx, ry, s = self.resume_point(max(self.progress, self._best_progress))
        self.progress = self._best_progress = s
        self._progress_time_s = now_s
        return [failure, self._event(now_s, GameEventKind.RESUMED, rx, ry)], (rx, ry)
