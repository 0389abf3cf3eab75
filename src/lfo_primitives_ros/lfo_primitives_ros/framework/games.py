"""Games as the task criterion counts them: time to the goal, falls, stuck events, 10 s penalties.

Task-generic: built from the game events a cell publishes (:class:`~lfo_msgs_py.values.GameEvent`).
The paper charges every failure (a fall into a hole, no progress for a while) 10 s and lets play
continue just past the failure point, so a game's cost is its time plus its penalties. The time a
hand holds the marble after a failure (from the failure to RESUMED) is not the player's: it is not
counted, so a cell whose hand takes seconds and one that puts the marble back at once compare.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from lfo_msgs_py.values import ActivePrimitive, GameEvent, GameEventKind, ObjectState

__all__ = ['PENALTY_S', 'GameRecord', 'GameTable', 'GameTally', 'format_table']

PENALTY_S = 10.0


@dataclass(frozen=True, kw_only=True)
class GameRecord:
    game: int
    time_s: float
    falls: int
    stuck: int
    completed: bool

    @property
    def penalties_s(self) -> float:
        return PENALTY_S * (self.falls + self.stuck)

    @property
    def cost_s(self) -> float:
        return self.time_s + self.penalties_s


class GameTally:
    """Follows game events; each finished game (goal or abort) becomes a record."""

    def __init__(self) -> None:
        self.records: list[GameRecord] = []
        self._started: GameEvent | None = None
        self._falls = self._stuck = 0
        self._failed_ns: int | None = None
        self._held_ns = 0

    def on_event(self, event: GameEvent) -> GameRecord | None:
        """The record of the game this event finished, if it finished one."""
        if event.kind is GameEventKind.STARTED:
            self._started, self._falls, self._stuck = event, 0, 0
            self._failed_ns, self._held_ns = None, 0
        elif self._started is None or event.game != self._started.game:
            return None  # a game that began before we were watching
        elif event.kind in (GameEventKind.FELL, GameEventKind.STUCK):
            if event.kind is GameEventKind.FELL:
                self._falls += 1
            else:
                self._stuck += 1
            self._failed_ns = event.stamp_ns
        elif event.kind is GameEventKind.RESUMED and self._failed_ns is not None:
            self._held_ns += event.stamp_ns - self._failed_ns
            self._failed_ns = None
        elif event.kind in (GameEventKind.GOAL, GameEventKind.ABORTED):
            played_ns = event.stamp_ns - self._started.stamp_ns - self._held_ns
            if self._failed_ns is not None:  # aborted while the marble was still off the board
                played_ns -= event.stamp_ns - self._failed_ns
            record = GameRecord(game=event.game, time_s=played_ns / 1e9,
                                falls=self._falls, stuck=self._stuck, completed=event.kind is GameEventKind.GOAL)
            self.records.append(record)
            self._started = None
            return record
        return None


_HEADER = f'{"game":>5} {"time (s)":>9} {"falls":>6} {"stuck":>6} {"penalties (s)":>14} {"cost (s)":>9} {"completed":>10}'


def _row(label: str, time_s: float, falls: int, stuck: int, penalties_s: float, cost_s: float, completed: str) -> str:
    return f'{label:>5} {time_s:9.2f} {falls:6d} {stuck:6d} {penalties_s:14.1f} {cost_s:9.2f} {completed:>10}'


def format_table(records: Sequence[GameRecord], *, header: bool = True, rows: bool = True, total: bool = True) -> str:
    """The per-game table (``rows``) and, with ``total``, the sums (and mean time) over the games.

    Printed a game at a time as games end (``total=False``), then the totals alone (``rows=False``).
    """
    lines = [_HEADER] if header else []
    if rows:
        lines += [_row(str(r.game), r.time_s, r.falls, r.stuck, r.penalties_s, r.cost_s, 'yes' if r.completed else 'NO')
                  for r in records]
    if total and records:
        n = len(records)
        lines.append(_row('total', sum(r.time_s for r in records), sum(r.falls for r in records),
                          sum(r.stuck for r in records), sum(r.penalties_s for r in records),
                          sum(r.cost_s for r in records), f'{sum(r.completed for r in records)}/{n}'))
        mean_time, mean_cost = sum(r.time_s for r in records) / n, sum(r.cost_s for r in records) / n
        lines.append(f'{"mean":>5} {mean_time:9.2f} {"":6} {"":6} {"":14} {mean_cost:9.2f}')
    return '\n'.join(lines)


class GameTable:
    """The task criterion's table as a cell's game report (the maze binding's): a row as each game ends.

    It is made from the game events alone, so it reports a person's games, the agent's, or a
    replayed bag's the same way.
    """

    watches_object = False

    def __init__(self) -> None:
        self.tally = GameTally()

    @property
    def finished(self) -> int:
        return len(self.tally.records)

    def on_event(self, event: GameEvent) -> str | None:
        record = self.tally.on_event(event)
        if record is None:
            return None
        return format_table([record], header=self.finished == 1, total=False)

    def on_decision(self, decision: ActivePrimitive) -> None:
        """The criterion is the games' time and failures, whoever plays them."""

    def on_sighting(self, state: ObjectState) -> None:
        """Not watched (``watches_object`` is False)."""

    def totals(self) -> str:
        return format_table(self.tally.records, header=False, rows=False)

    def table(self) -> str:
        return format_table(self.tally.records)
