"""The hockey cell's results table: per game, goals for and against, the robot's shots by kind, shots on target, saves.

A game is what the referee judges one to be (:mod:`lfo_primitives_ros.hockey.referee`): play to time,
from STARTED to ENDED, its goals the GOAL events (the robot's goals are "for"). The rest is read from
what the cell sees, as a person keeping the score sheet would:

- A *run* is the puck seen moving one way along the table faster than ``run_speed`` (m/s): it begins
  when the puck turns that way (a paddle hit it, or it left an end rim) or gains more than
  ``hit_speed`` between sightings (only a paddle gives it speed), and ends when it turns back, slows
  down, or goes out of play.
- The robot's *shots* are the runs towards the person that begin on the robot's half while the agent's
  decision (``/primitives/active``) is a shot (straight_shot or bank_shot) and that reach the person's
  half (or score), counted by that kind: what the robot meant to do. One decision makes one shot at
  most (the puck jostled under the paddle is not a volley of them); a hit while it defends or returns a
  slow puck is no shot. (A cell with no agent, the baseline's, has no shots by kind.)
- *On target*: a shot whose puck, as the players' model predicts its way (sliding with decay, off the
  side rims: :class:`~lfo_primitives_ros.hockey.puck_model.PuckModel`) from where it is first seen on
  the person's half, crosses the person's goal line inside the opening; or that scored.
- *Saves* (the robot's): the person's runs towards the robot that were on target (the same rule, on
  the robot's half) and that the robot turned back on its half instead of conceding.

The same records and table serve the live graph (``game_report``, through the task binding) and the
in-process harness (``hockey_experiment``), so both print the same columns.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field

from lfo_msgs_py.values import ActivePrimitive, GameEvent, GameEventKind, ObjectState
from lfo_primitives_ros.hockey.puck_model import PuckBelief, PuckModel, crossing
from lfo_primitives_ros.hockey.referee import PERSON, ROBOT, scorer_of
from lfo_primitives_ros.hockey.table import Table
from lfo_primitives_ros.hockey.task import SHOT_KINDS

__all__ = ['HockeyGameRecord', 'HockeyReport', 'ShotWatch', 'format_hockey_table']

_NS = 1_000_000_000


@dataclass(frozen=True, kw_only=True)
class HockeyGameRecord:
    game: int
    time_s: float
    goals_for: int
    """The robot's goals."""
    goals_against: int
    shots: Counter[str] = field(default_factory=Counter)
    """The robot's shots by kind (``straight_shot``, ``bank_shot``)."""
    on_target: int = 0
    saves: int = 0

    @property
    def goal_difference(self) -> int:
        return self.goals_for - self.goals_against


_HEADER = (f'{"game":>5} {"time (s)":>9} {"for":>4} {"against":>8} {"straight":>9} {"bank":>5} {"on target":>10} '
           f'{"saves":>6}')


def _row(label: str, r: HockeyGameRecord) -> str:
    return (f'{label:>5} {r.time_s:9.2f} {r.goals_for:4d} {r.goals_against:8d} {r.shots["straight_shot"]:9d} '
            f'{r.shots["bank_shot"]:5d} {r.on_target:10d} {r.saves:6d}')


def format_hockey_table(records: Sequence[HockeyGameRecord], *, header: bool = True, rows: bool = True,
                        total: bool = True) -> str:
    """The per-game table (``rows``) and, with ``total``, the sums and the goal difference over the games."""
    lines = [_HEADER] if header else []
    if rows:
        lines += [_row(str(r.game), r) for r in records]
    if total and records:
        shots: Counter[str] = Counter()
        for r in records:
            shots.update(r.shots)
        summed = HockeyGameRecord(game=0, time_s=sum(r.time_s for r in records), goals_for=sum(r.goals_for for r in records),
                                  goals_against=sum(r.goals_against for r in records), shots=shots,
                                  on_target=sum(r.on_target for r in records), saves=sum(r.saves for r in records))
        lines.append(_row('total', summed) + f'   goal difference {summed.goal_difference:+d} in {len(records)} games')
    return '\n'.join(lines)


@dataclass
class _Run:
    towards: str
    """``robot`` or ``person``: whose goal the puck is moving to."""
    started: ObjectState
    kind: str
    """The agent's decision when the run began (empty: none)."""
    sequence: int
    """That decision's sequence number."""
    on_target: bool | None = None
    """Judged once the puck is first seen on the defender's half."""
    counted: bool = False
    """Counted as one of the robot's shots."""


class ShotWatch:
    """Runs of the puck from its sightings: the robot's shots by kind, their accuracy, and the robot's saves."""

    def __init__(self, table: Table, *, run_speed: float = 0.3, hit_speed: float = 0.3) -> None:
        self.table = table
        self.run_speed, self.hit_speed = run_speed, hit_speed
        self._speed = 0.0
        self.model = PuckModel(half_width=table.width / 2 - table.puck_radius, damping=table.puck_decay_per_s,
                               restitution_normal=table.rim_restitution,
                               restitution_tangential=table.rim_tangential_retention)
        self.shots: Counter[str] = Counter()
        self.on_target = 0
        self.saves = 0
        self._run: _Run | None = None
        self._kind = ''
        self._sequence = -1
        self._shot_sequence = -1
        """The decision the last shot counted was made in."""

    def reset(self) -> None:
        self.shots, self.on_target, self.saves = Counter(), 0, 0
        self._run = None

    def on_decision(self, decision: ActivePrimitive) -> None:
        self._kind, self._sequence = decision.kind, decision.sequence

    def on_out_of_play(self, goal: GameEvent | None) -> None:
        """The puck went out of play (a goal, when ``goal`` is given): the run it was on ends there."""
        run = self._run
        if goal is not None and scorer_of(goal) == ROBOT and run is not None and run.towards == PERSON:
            self._shot(run)  # a shot that scored was one, and on target, whatever the prediction said
            if run.counted and not run.on_target:
                self.on_target += 1
        self._run = None

    def _shot(self, run: _Run) -> None:
        """Count the run as a shot if it is one and its decision has made none yet."""
        if run.kind in SHOT_KINDS and not run.counted and run.sequence != self._shot_sequence:
            self._shot_sequence, run.counted = run.sequence, True
            self.shots[run.kind] += 1

    def on_sighting(self, state: ObjectState) -> None:
        towards = PERSON if state.vx > self.run_speed else ROBOT if state.vx < -self.run_speed else ''
        run = self._run
        speed, self._speed = self._speed, math.hypot(state.vx, state.vy)
        if run is not None and towards == run.towards and self._speed - speed > self.hit_speed:
            self._run = run = None  # hit on: a new run the same way
        elif run is not None and towards != run.towards:
            if towards and run.towards == ROBOT and run.on_target and state.x < 0:
                self.saves += 1  # turned back on the robot's half: the robot's paddle stopped it
            self._run = run = None
        if not towards:
            return
        if run is None:
            kind = self._kind if towards == PERSON and state.x < 0 else ''
            self._run = run = _Run(towards=towards, started=state, kind=kind, sequence=self._sequence)
        defending_half = state.x > 0 if run.towards == PERSON else state.x < 0
        if run.on_target is None and defending_half:
            if run.towards == PERSON:
                self._shot(run)
            run.on_target = self._on_target(state, run.towards)
            if run.on_target and run.counted:
                self.on_target += 1

    def _on_target(self, state: ObjectState, towards: str) -> bool:
        line = self.table.length / 2 if towards == PERSON else -self.table.length / 2
        ahead = crossing(self.model, PuckBelief(state.x, state.y, state.vx, state.vy), line, horizon_s=3.0)
        return ahead is not None and self.table.in_goal_mouth(ahead[1].y)


class HockeyReport:
    """The cell's report (the task binding's ``make_report``): a row per game as the referee ends it."""

    watches_object = True

    def __init__(self, table: Table) -> None:
        self.records: list[HockeyGameRecord] = []
        self._watch = ShotWatch(table)
        self._started: GameEvent | None = None
        self._goals: Counter[str] = Counter()

    @property
    def finished(self) -> int:
        return len(self.records)

    def on_decision(self, decision: ActivePrimitive) -> None:
        self._watch.on_decision(decision)

    def on_sighting(self, state: ObjectState) -> None:
        if self._started is not None:
            self._watch.on_sighting(state)

    def on_event(self, event: GameEvent) -> str | None:
        """The row of the game this event ended (the header before the first), if it ended one."""
        kind = event.kind
        if kind is GameEventKind.STARTED:
            self._started, self._goals = event, Counter()
            self._watch.reset()
            return None
        started = self._started
        if started is None or event.game != started.game:
            return None  # a game that began before we were watching
        if kind is GameEventKind.GOAL:
            self._goals[scorer_of(event)] += 1
            self._watch.on_out_of_play(event)
        elif kind in (GameEventKind.OFF_TABLE, GameEventKind.STUCK):
            self._watch.on_out_of_play(None)
        elif kind is GameEventKind.ENDED:
            watch = self._watch
            record = HockeyGameRecord(game=event.game, time_s=(event.stamp_ns - started.stamp_ns) / _NS,
                                      goals_for=self._goals[ROBOT], goals_against=self._goals[PERSON],
                                      shots=Counter(watch.shots), on_target=watch.on_target, saves=watch.saves)
            self.records.append(record)
            self._started = None
            return format_hockey_table([record], header=len(self.records) == 1, total=False)
        return None

    def totals(self) -> str:
        return format_hockey_table(self.records, header=False, rows=False)

    def table(self) -> str:
        return format_hockey_table(self.records)
