"""Game records as the task criterion counts them, and the results table."""

from __future__ import annotations

from lfo_msgs_py.values import GameEvent, GameEventKind
from lfo_primitives_ros.framework.games import GameTable, GameTally, format_table

S = 1_000_000_000


def _event(t: float, kind: GameEventKind, game: int = 1) -> GameEvent:
    return GameEvent(stamp_ns=round(t * S), game=game, kind=kind)


def test_falls_and_stuck_marbles_cost_ten_seconds_each() -> None:
    tally = GameTally()
    for event in [_event(1, GameEventKind.STARTED), _event(5, GameEventKind.FELL), _event(5, GameEventKind.RESUMED),
                  _event(20, GameEventKind.STUCK), _event(20, GameEventKind.RESUMED)]:
        assert tally.on_event(event) is None
    record = tally.on_event(_event(31, GameEventKind.GOAL))
    assert record is not None and record.completed
    assert (record.time_s, record.falls, record.stuck, record.penalties_s, record.cost_s) == (30.0, 1, 1, 20.0, 50.0)


def test_the_time_a_hand_holds_the_marble_is_not_the_players() -> None:
    tally = GameTally()
    for event in [_event(1, GameEventKind.STARTED), _event(5, GameEventKind.FELL), _event(7, GameEventKind.RESUMED),
                  _event(20, GameEventKind.STUCK), _event(23, GameEventKind.RESUMED), _event(40, GameEventKind.FELL)]:
        tally.on_event(event)
    record = tally.on_event(_event(42, GameEventKind.ABORTED))  # aborted with the marble still in the hand
    assert record is not None and (record.time_s, record.falls, record.stuck) == (41.0 - 2.0 - 3.0 - 2.0, 2, 1)


def test_a_game_that_began_before_watching_is_not_counted() -> None:
    tally = GameTally()
    assert tally.on_event(_event(3, GameEventKind.FELL, game=4)) is None
    assert tally.on_event(_event(9, GameEventKind.GOAL, game=4)) is None
    tally.on_event(_event(10, GameEventKind.STARTED, game=5))
    record = tally.on_event(_event(50, GameEventKind.ABORTED, game=5))
    assert record is not None and not record.completed and tally.records == [record]


def test_the_table_has_a_row_per_game_and_the_totals() -> None:
    tally = GameTally()
    for game, length in ((1, 20.0), (2, 30.0)):
        tally.on_event(_event(100 * game, GameEventKind.STARTED, game))
        tally.on_event(_event(100 * game + length, GameEventKind.GOAL, game))
    lines = format_table(tally.records).splitlines()
    assert lines[0].split()[:3] == ['game', 'time', '(s)']
    assert lines[1].split()[:2] == ['1', '20.00'] and lines[2].split()[:2] == ['2', '30.00']
    assert lines[3].split()[:2] == ['total', '50.00'] and lines[3].split()[-1] == '2/2'
    assert lines[4].split()[:2] == ['mean', '25.00']
    assert format_table(tally.records, header=False, rows=False).splitlines()[0].split()[0] == 'total'


def test_as_a_cells_report_it_prints_a_row_as_each_game_ends_the_header_first_then_the_totals() -> None:
    report = GameTable()
    rows = [report.on_event(e) for e in (_event(1, GameEventKind.STARTED), _event(21, GameEventKind.GOAL),
                                         _event(30, GameEventKind.STARTED, 2), _event(60, GameEventKind.GOAL, 2))]
    assert rows[0] is None and rows[2] is None
    first, second = rows[1], rows[3]
    assert first is not None and second is not None
    assert first.splitlines()[0].split()[0] == 'game' and first.splitlines()[1].split()[:2] == ['1', '20.00']
    assert second.split()[:2] == ['2', '30.00']  # no header again
    assert report.finished == 2 and report.totals().split()[:2] == ['total', '50.00']
    assert report.table() == format_table(report.tally.records)
