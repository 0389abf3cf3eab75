"""The hockey agent learning from its own shots in the live graph: `cell hockey_practice` as it is shipped.

One short game (synchronous time, the robot serving, so it shoots as soon as its controllers are up): the
learner stores each of the robot's shots as practice samples, one transaction a shot; killed with SIGKILL mid-game
(with the tracker, so the puck is lost at that moment too) it is respawned by the cell and goes on, and nothing
stored before is lost or half-written; the controllers take up the models learned from the practice samples.
What is checked is what the database holds and what the nodes printed, counted, never how long it took: the
agent's first commands wait for the arm's workspace map, tens of seconds on a busy machine.
"""

from __future__ import annotations

import os
import signal
import sqlite3
from pathlib import Path

import pytest

from lfo_primitives_ros.framework.database import PrimitiveDatabase
from lfo_primitives_ros.hockey.models import LearnedModels
from support.cells import hockey_cell
from support.devices import free_udp_port
from support.ros_graph import REPO_ROOT, GraphProbe, ProcessRunner, executable

pytestmark = pytest.mark.integration
CELL = executable('lfo_bringup', 'cell')
GAME_S = 120.0
"""Long enough for the shots counted below; the test stops the cell once it has seen them."""


def _practice_rows(database: Path) -> list[tuple[object, ...]]:
    """Every practice sample as stored (a read-only look, beside the nodes writing)."""
    with sqlite3.connect(f'file:{database}?mode=ro', uri=True) as db:
        return db.execute("SELECT id, model, inputs, outputs, game, stamp_ns FROM samples WHERE origin = 'practice' "
                          'ORDER BY id').fetchall()


def _shots(database: Path) -> int:
    """Each shot stored has exactly one paddle_impact sample."""
    return sum(row[1] == 'paddle_impact' for row in _practice_rows(database))


def _node_pid(processes: ProcessRunner, executable_name: str) -> int:
    """The process of one of the cell's nodes, among those this test started (by its command line's executable)."""
    def argv(pid: int) -> list[str]:
        try:
            return Path(f'/proc/{pid}/cmdline').read_bytes().decode(errors='replace').split('\0')
        except OSError:
            return []
    pids = [pid for pid in processes.surviving_pids() if any(a.endswith(f'/{executable_name}') for a in argv(pid)[:2])]
    assert len(pids) == 1, [(pid, argv(pid)[:3]) for pid in processes.surviving_pids()]
    return pids[0]


@pytest.mark.timeout(900)
def test_the_robots_shots_are_learned_live_and_a_kill_9_mid_game_loses_nothing_stored(
        processes: ProcessRunner, probe: GraphProbe, tmp_path: Path) -> None:
    database = tmp_path / 'practice.db'
    code, output = processes.run([executable('lfo_primitives_ros', 'recognize_demonstrations'), '--task', 'hockey',
                                  str(REPO_ROOT / 'bags' / 'hockey' / 'demo_1'), '--database', str(database)],
                                 name='recognize', timeout=300)
    assert code == 0, output
    with PrimitiveDatabase(database) as db:
        observed = db.sample_counts(origin='observed')
    agent = {'database': str(database)}
    sim = {'time_mode': 'synchronous', 'seed': 3, 'first_server': 'robot', 'duration_s': GAME_S + 1.0}
    cell_file = hockey_cell(tmp_path, port=free_udp_port(), cell='hockey_practice', sim=sim,
                            nodes={'referee': {'game_s': GAME_S}, 'game_report': {'games': 1}, 'primitive_selector': agent,
                                   'primitive_controllers': agent, 'practice_learner': agent})
    cell = processes.start([CELL, cell_file], name='cell')

    assert probe.spin_until(lambda: _shots(database) >= 1 or cell.popen.poll() is not None, 700), cell.output()[-4000:]
    assert _shots(database) >= 1, cell.output()[-4000:]
    stored = _practice_rows(database)
    os.kill(_node_pid(processes, 'practice_learner'), signal.SIGKILL)
    os.kill(_node_pid(processes, 'blob_tracker'), signal.SIGKILL)
    with sqlite3.connect(database) as db:
        assert db.execute('PRAGMA integrity_check').fetchone()[0] == 'ok'
    after_kill = _practice_rows(database)
    assert after_kill[:len(stored)] == stored  # nothing stored was lost
    killed_at = _shots(database)

    # Respawned, the learner goes on learning the game: a shot after the kill is stored too.
    assert probe.spin_until(lambda: _shots(database) > killed_at or cell.popen.poll() is not None, 700), \
        cell.output()[-4000:]
    assert _shots(database) > killed_at, cell.output()[-4000:]
    output = cell.output()
    assert output.count('learning the environment models into') >= 2, output[-4000:]  # it was started again
    # The controllers relearnt from the database and plan with what practice added.
    assert probe.spin_until(lambda: any('controller now acts on' in line and 'practice' in line
                                        for line in cell.output().splitlines()), 120), cell.output()[-4000:]
    cell.signal(signal.SIGINT)
    assert cell.wait(60) is not None

    rows = _practice_rows(database)
    assert rows[:len(after_kill)] == after_kill
    with PrimitiveDatabase(database) as db:
        assert db.sample_counts(origin='observed') == observed  # practice adds, the observed data stays
        practice = db.sample_counts(origin='practice')
        assert practice['paddle_impact'] == sum(row[1] == 'paddle_impact' for row in rows) >= 2
        assert LearnedModels.from_database(db).origins['paddle_impact']['practice'] == practice['paddle_impact']
    assert 'Traceback' not in cell.output()
