"""The rules of play at the air hockey table: serves, goals, the puck off the table or kept on one side, the score.

The simulator judges from the true puck (the maze's referee judges from vision; here the rules decide where
the simulator puts the puck, so they must see what really happened). :meth:`HockeyRules.update` takes the
puck's state (anything with ``x`` and ``y``) at each physics tick and returns :class:`~lfo_msgs_py.values.GameEvent` values:

- STARTED at the first update, then SERVED: the first serve, by ``first_server``.
- GOAL when the puck's centre crosses a goal line (x = -length/2 is the robot's, +length/2 the person's)
  inside the goal opening; the side scored on serves next. ``detail`` names the scorer and the score.
- OFF_TABLE when the puck's centre is outside the rims other than through a goal (a physics failure or a
  puck knocked out: it should not happen); the side it left from serves.
- STUCK when the puck has stayed on one half (x < 0 the robot's, x > 0 the person's) for longer than
  ``side_limit_s`` (15 s), moving or not; as in air hockey, the other side serves.

After a goal, OFF_TABLE or STUCK the puck is out of play for ``serve_delay_s``, then a SERVED event says
where the server's puck is put, at rest: ``serve_from_goal_m`` in front of the server's goal, on the centre
line. The caller places the puck there (``HockeyPhysics.place_puck``); nothing else is judged meanwhile.

Drills (``serves=False``): nobody serves. The puck stays out of play until :meth:`HockeyRules.put` puts it
down where a drill wants it (a SERVED event by the robot there), and goes out of play again after a goal,
off the table or kept on one half, until the next put; the score is kept as in a game.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.hockey.table import Table

__all__ = ['PERSON', 'ROBOT', 'HockeyRules', 'RulesParams']

ROBOT = 'robot'
PERSON = 'person'


@dataclass(frozen=True, slots=True, kw_only=True)
class RulesParams:
    side_limit_s: float = 15.0
    serve_delay_s: float = 1.0
    serve_from_goal_m: float = 0.35
    """The serve point's distance from the server's goal line (the robot's arm reaches 0.35 m in front of its goal)."""
    first_server: str = PERSON
    serves: bool = True
    """False (drills): the puck is out of play until :meth:`HockeyRules.put` puts it down."""

    def __post_init__(self) -> None:
        if self.first_server not in (ROBOT, PERSON):
            raise ValueError(f'first_server must be {ROBOT!r} or {PERSON!r}, not {self.first_server!r}')
        if not (self.side_limit_s > 0 and self.serve_delay_s >= 0 and self.serve_from_goal_m > 0):
            raise ValueError('side_limit_s and serve_from_goal_m must be positive, serve_delay_s not negative')


class PuckPosition(Protocol):
    """Anything with the puck's position (m, table frame): ``PuckState``, ``ObjectState``."""

    @property
    def x(self) -> float: ...

    @property
    def y(self) -> float: ...


class HockeyRules:
    """The score and the state of play, from the true puck; deterministic (no randomness of its own)."""

    def __init__(self, table: Table, params: RulesParams | None = None, *, game: int = 1) -> None:
        self.table = table
        self.params = params or RulesParams()
        if self.params.serve_from_goal_m >= table.length / 2 - table.puck_radius:
            raise ValueError(f'serve_from_goal_m {self.params.serve_from_goal_m} m is not on the server\'s half of the table')
        self.game = game
        self.score: dict[str, int] = {ROBOT: 0, PERSON: 0}
        self._started = False
        self._server: str | None = self.params.first_server
        self._serve_at_s = 0.0
        self._side: str | None = None
        self._side_since_s = 0.0

    @property
    def in_play(self) -> bool:
        return self._started and self._server is None

    def serve_point(self, side: str) -> tuple[float, float]:
        goal_x = self.table.robot_goal_x if side == ROBOT else self.table.person_goal_x
        return (goal_x + self.params.serve_from_goal_m if side == ROBOT else goal_x - self.params.serve_from_goal_m, 0.0)

    def update(self, time_s: float, puck: PuckPosition) -> list[GameEvent]:
        """The events the puck makes at ``time_s`` (non-decreasing)."""
        x, y = puck.x, puck.y
        events = self._start(time_s, x, y)
        if self._server is not None:
            if self.params.serves and time_s >= self._serve_at_s:
                events.append(self._serve(time_s))
            return events
        t = self.table
        if abs(x) > t.length / 2 and abs(y) < t.goal_width / 2:
            scorer = PERSON if x < 0 else ROBOT
            self.score[scorer] += 1
            conceded = ROBOT if scorer == PERSON else PERSON
            detail = f'{scorer} scored: robot {self.score[ROBOT]} - person {self.score[PERSON]}'
            events.append(self._out_of_play(time_s, GameEventKind.GOAL, x, y, detail, conceded))
        elif not t.on_table(x, y):
            side = ROBOT if x < 0 else PERSON
            events.append(self._out_of_play(time_s, GameEventKind.OFF_TABLE, x, y, f'left the {side}\'s half', side))
        else:
            side = ROBOT if x < 0 else PERSON
            if side != self._side:
                self._side, self._side_since_s = side, time_s
            elif time_s - self._side_since_s > self.params.side_limit_s:
                other = PERSON if side == ROBOT else ROBOT
                events.append(self._out_of_play(time_s, GameEventKind.STUCK, x, y,
                                                f'on the {side}\'s half for {self.params.side_limit_s:g} s', other))
        return events

    def put(self, time_s: float, x: float, y: float) -> list[GameEvent]:
        """The puck put down at rest at (x, y) for a drill, in play from now (whether it was or not): the robot's serve.

        The caller has checked the place (on the table, clear of the rims and the paddles) and puts the puck there.
        """
        events = self._start(time_s, x, y)
        self._server = None
        self._side, self._side_since_s = ROBOT if x < 0 else PERSON, time_s
        events.append(self._event(time_s, GameEventKind.SERVED, x, y, 'put down at rest for a drill; robot serves'))
        return events

    def _start(self, time_s: float, x: float, y: float) -> list[GameEvent]:
        if self._started:
            return []
        self._started = True
        detail = f'{self._server} serves first' if self.params.serves else 'drills: the puck is put down for each'
        return [self._event(time_s, GameEventKind.STARTED, x, y, detail)]

    def quiet(self, puck: PuckPosition, reach_m: float, until_s: float) -> bool:
        """Whether :meth:`update` would find nothing (no event, no change of side) for any puck within ``reach_m`` of
        ``puck`` at any time up to ``until_s``: a caller that knows the puck stays that near may judge only then."""
        x, y = puck.x, puck.y
        t = self.table
        return (self.in_play and self._side == (ROBOT if x < 0 else PERSON)
                and (x + reach_m < 0.0 if x < 0 else x - reach_m >= 0.0)
                and abs(x) + reach_m <= t.length / 2 and abs(y) + reach_m <= t.width / 2
                and until_s - self._side_since_s <= self.params.side_limit_s)

    def end(self, time_s: float) -> GameEvent:
        """The game played to time is over at ``time_s``: the final score."""
        return self._event(time_s, GameEventKind.ENDED, 0.0, 0.0,
                           f'full time: robot {self.score[ROBOT]} - person {self.score[PERSON]}')

    def _out_of_play(self, time_s: float, kind: GameEventKind, x: float, y: float, detail: str, server: str) -> GameEvent:
        self._server, self._serve_at_s = server, time_s + self.params.serve_delay_s
        then = f'{server} serves' if self.params.serves else 'off the table until put down again'
        return self._event(time_s, kind, x, y, f'{detail}; {then}')

    def _serve(self, time_s: float) -> GameEvent:
        server, self._server = self._server, None
        assert server is not None
        x, y = self.serve_point(server)
        self._side, self._side_since_s = server, time_s
        return self._event(time_s, GameEventKind.SERVED, x, y, f'{server} serves')

    def _event(self, time_s: float, kind: GameEventKind, x: float, y: float, detail: str) -> GameEvent:
        return GameEvent(stamp_ns=round(time_s * 1e9), game=self.game, kind=kind, x=float(x), y=float(y), detail=detail)
