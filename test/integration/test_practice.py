"""Learning from practice as separate processes: the learner's lessons survive kill -9; the cell learns as it plays."""

from __future__ import annotations

import signal
import sqlite3
import time
from pathlib import Path

import pytest

from lfo_msgs_py import codecs, topics
from lfo_msgs_py.ros.endpoints import publisher
from lfo_msgs_py.values import ActivePrimitive, GameEvent, GameEventKind
from lfo_primitives_ros.framework.database import PrimitiveDatabase
from support.cells import maze_cell
from support.primitives import write_observed
from support.ros_graph import GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
CELL = executable('lfo_bringup', 'cell')
LEARNER = executable('lfo_primitives_ros', 'practice_learner')


def _practice_points(database: Path) -> dict[int, float]:
    with PrimitiveDatabase(database) as db:
        points = db.snapshot()
    return {int(i): float(v) for i, v, o in zip(points.ids, points.values, points.origins, strict=True) if o == 'practice'}


class Teacher:
    """Plays the selector and the referee towards the learner: decisions and game events, wall-clock stamped."""

    def __init__(self, probe: GraphProbe, basis: int) -> None:
        self.probe, self.basis = probe, basis
        self.active = publisher(probe.node, topics.PRIMITIVE_ACTIVE)
        self.events = publisher(probe.node, topics.MAZE_GAME_EVENTS)
        self.sequence = 0

    def connected(self) -> bool:
        return self.probe.spin_until(lambda: self.active.get_subscription_count() > 0
                                     and self.events.get_subscription_count() > 0, 20)

    def event(self, game: int, kind: GameEventKind) -> None:
        self.events.publish(codecs.envelope_to_msg(GameEvent(stamp_ns=time.time_ns(), game=game, kind=kind, x=0.0,
                                                             y=0.0)))
        self.probe.spin_until(lambda: False, 0.1)

    def decide(self, x: float) -> None:
        self.sequence += 1
        self.active.publish(codecs.envelope_to_msg(ActivePrimitive(
            stamp_ns=time.time_ns(), sequence=self.sequence, kind='guide', sub_goal={'x': x, 'y': 0.0, 'vx': 0.0, 'vy': 0.0},
            state=(x, 0.0, 0.0, 0.0, 0.0, 0.0), basis=(self.basis,), basis_weights=(1.0,), basis_distances=(0.05,),
            expected_cost_s=20.0)))
        self.probe.spin_until(lambda: False, 0.25)

    def learner_game(self, timeout: float = 5.0) -> str | None:
        """The game the learner's diagnostics say it is in (it tells the events have reached it); None if it has
        said nothing within ``timeout`` (a learner just restarted on a busy machine may not have been discovered yet)."""
        try:
            return self.probe.diagnostic('practice_learner: practice', timeout=timeout)['game']
        except AssertionError:
            return None

    def game(self, game: int, decisions: int, *, finish: bool = True) -> None:
        self.event(game, GameEventKind.STARTED)
        for i in range(decisions):
            self.decide(0.01 * (game * 10 + i))
        if finish:
            self.event(game, GameEventKind.GOAL)


def test_a_learner_killed_mid_game_and_restarted_goes_on_from_every_committed_lesson(
        processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    database = tmp_path / 'practice.db'
    write_observed(database)
    with PrimitiveDatabase(database) as db:
        basis = int(db.snapshot().ids[0])
    args = [LEARNER, '--ros-args', '-p', f'database:={database}', '-p', 'settle_s:=0.2']
    learner = processes.start(args, name='learner')
    teacher = Teacher(probe, basis)
    assert teacher.connected()
    teacher.game(1, 3)
    assert probe.spin_until(lambda: len(_practice_points(database)) == 3, 10), learner.output()[-2000:]
    committed = _practice_points(database)
    with PrimitiveDatabase(database) as db:
        basis_value = float(db.snapshot().values[0])
    teacher.game(2, 2, finish=False)  # killed before this game reaches its goal
    learner.signal(signal.SIGKILL)
    learner.wait(10)
    assert _practice_points(database) == committed  # every committed lesson is there, nothing half-written
    assert sqlite3.connect(database).execute('PRAGMA integrity_check').fetchone()[0] == 'ok'

    restarted = processes.start([*args, '-p', 'settle_s:=1.0'], name='learner-restarted')
    # A new subscriber may miss what is published before discovery has matched it (the killed one still counts
    # as a subscriber for a while): go on once it has seen game 3 start.
    for _ in range(20):  # each try a new start, stamped now: one that reached it late would be dropped as stale
        teacher.event(3, GameEventKind.STARTED)
        if probe.spin_until(lambda: teacher.learner_game() == '3', 2.0):
            break
    assert teacher.learner_game(timeout=15.0) == '3', restarted.output()[-2000:]
    for i in range(2):
        teacher.decide(0.3 + 0.01 * i)
    teacher.event(3, GameEventKind.GOAL)
    assert probe.spin_until(lambda: len(_practice_points(database)) == 5, 15), restarted.output()[-2000:]
    after = _practice_points(database)
    assert {i: after[i] for i in committed} == committed and min(set(after) - set(committed)) > max(committed)
    with PrimitiveDatabase(database) as db:
        value = float(db.snapshot().values[0])
    expected = basis_value  # game 3 moved the point on from where game 1 left it, lesson by lesson
    for new in sorted(set(after) - set(committed)):
        expected += 0.5 * (after[new] - expected)
    assert value == pytest.approx(expected)

    # Stopped (SIGTERM, as a cell stops it) right after a goal, before the lesson settled: it is still learned.
    teacher.game(4, 1)  # its goal is 0.1 s old when the signal comes, 1 s before it would have settled
    restarted.signal(signal.SIGTERM)
    assert restarted.wait(10) == 0 and len(_practice_points(database)) == 6, restarted.output()[-2000:]


# A whole agent cell playing games in simulated time: 71 s when quiet; beside busy processes the simulator runs at
# half real time, and a game with a stuck marble or a fall takes longer (one in CI went past 200 s).
@pytest.mark.timeout(600)
def test_the_cell_learns_while_it_plays_and_the_selector_picks_it_up(processes: ProcessRunner, tmp_path: Path) -> None:
    database = tmp_path / 'practice.db'
    write_observed(database)
    cell = processes.start([CELL, maze_cell(tmp_path, cell='maze_practice', sim={'games': 2, 'start_delay_s': 2.0},
                                            nodes={'primitive_selector': {'database': str(database)},
                                                   'practice_learner': {'database': str(database)},
                                                   'game_report': {'games': 2}})], name='cell')
    assert cell.wait(540) == 0, cell.output()[-3000:]
    output = cell.output()
    games = [line.split() for line in output.splitlines() if line.startswith('[game_report]')]
    assert [row[-1] for row in games if row[1] in ('1', '2')] == ['yes', 'yes'], games
    learned = _practice_points(database)
    assert learned, 'the learner wrote no practice point'
    # The selector reread the database after the first game's lessons, while the cell ran.
    loads = [line for line in output.splitlines() if '[primitive_selector]' in line and 'primitives from' in line]
    assert len(loads) >= 2, loads
