"""The primitive database: durable, consistent, and clear about files it cannot use."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lfo_msgs_py.values import PrimitiveInstance
from lfo_primitives_ros.framework.database import DatabaseError, PrimitiveDatabase


def instance(i: int, kind: str = 'guide') -> PrimitiveInstance:
    return PrimitiveInstance(kind=kind, start_state=(0.01 * i, 0.0, 0.0, 0.0, 0.0, 0.0), sub_goal={'vx': 0.01 * i},
                             source='bags/maze/demo_1', game=1, start_ns=i, end_ns=i + 1)


def test_instances_come_back_as_a_snapshot(tmp_path: Path) -> None:
    with PrimitiveDatabase(tmp_path / 'p.db', create=True) as db:
        ids = [db.add(instance(i, 'guide' if i % 2 else 'roll_off_wall')) for i in range(5)]
        db.add(instance(9), origin='practice')
        points = db.snapshot()
    assert list(points.ids) == [*ids, 6]
    assert points.states.shape == (6, 6) and points.states[3, 0] == pytest.approx(0.03)
    assert points.kind_names == ('guide', 'roll_off_wall')
    assert [points.kind_names[k] for k in points.kinds[:2]] == ['roll_off_wall', 'guide']
    assert points.sub_goals[1] == {'vx': 0.01}
    assert points.origins[-1] == 'practice'
    assert points.revision == 6


def test_an_observed_point_is_worth_the_time_its_game_still_took(tmp_path: Path) -> None:
    with PrimitiveDatabase(tmp_path / 'p.db', create=True) as db:
        for start_s, end_s, game in ((0.5, 3.0, 1), (3.0, 10.0, 1), (1.0, 4.0, 2)):
            db.add(PrimitiveInstance(kind='guide', start_state=(0.0,) * 6, sub_goal={}, source='bags/maze/demo_1',
                                     game=game, start_ns=round(start_s * 1e9), end_ns=round(end_s * 1e9)))
        db.add(instance(1), origin='practice', value=4.5)
        values = db.snapshot().values
    assert values == pytest.approx([9.5, 7.0, 3.0, 4.5])


def test_a_version_1_file_is_brought_to_version_2_losing_nothing(tmp_path: Path) -> None:
    path = tmp_path / 'v1.db'
    with PrimitiveDatabase(path, create=True) as db:
        for i in range(3):
            db.add(instance(i))
        before = db.snapshot()
        # Make it what version 1 wrote: no value column.
        db._db.executescript("BEGIN; DROP INDEX instances_by_game; ALTER TABLE instances DROP COLUMN value; "
                             "UPDATE meta SET value = '1' WHERE key = 'schema_version'; COMMIT;")
    with PrimitiveDatabase(path) as db:
        after = db.snapshot()
        assert db._meta('schema_version') == '2'
    assert list(after.ids) == list(before.ids) and after.sub_goals == before.sub_goals
    assert after.values == pytest.approx(before.values)


def test_a_lesson_moves_values_and_adds_its_point_in_one_transaction(tmp_path: Path) -> None:
    with PrimitiveDatabase(tmp_path / 'p.db', create=True) as db:
        first, second = db.add(instance(1), value=10.0), db.add(instance(2), value=20.0)
        revision = db.revision
        new = db.learn(rates={first: 0.5, second: 0.25}, target=4.0, instance=instance(3))
        points = db.snapshot()
        assert points.values == pytest.approx([7.0, 16.0, 4.0])
        assert points.origins[-1] == 'practice' and int(points.ids[-1]) == new
        assert db.revision == revision + 1
        for bad, reason in (({'rates': {first: 0.5}, 'target': float('nan')}, 'not finite'),
                            ({'rates': {first: 1.5}, 'target': 1.0}, 'within'),
                            ({'rates': {first: 0.5}, 'target': 1.0, 'instance': PrimitiveInstance(
                                kind='guide', start_state=(float('inf'),) * 6, sub_goal={}, source='x', game=0,
                                start_ns=0, end_ns=0)}, 'not finite')):
            with pytest.raises(ValueError, match=reason):
                db.learn(**{'instance': instance(4), **bad})
        assert db.snapshot().values == pytest.approx(points.values) and db.revision == revision + 1


def test_a_reader_sees_new_instances_by_the_revision(tmp_path: Path) -> None:
    writer = PrimitiveDatabase(tmp_path / 'p.db', create=True)
    reader = PrimitiveDatabase(tmp_path / 'p.db')
    before = reader.revision
    writer.add(instance(1))
    assert reader.revision == before + 1 and len(reader.snapshot()) == 1


def test_non_finite_states_are_refused(tmp_path: Path) -> None:
    with PrimitiveDatabase(tmp_path / 'p.db', create=True) as db:
        bad = PrimitiveInstance(kind='guide', start_state=(float('nan'),) * 6, sub_goal={}, source='x', game=0,
                                start_ns=0, end_ns=0)
        with pytest.raises(ValueError, match='not finite'):
            db.add(bad)
        assert db.count() == 0


def test_files_that_are_not_this_database_are_named(tmp_path: Path) -> None:
    with pytest.raises(DatabaseError, match='no primitive database at'):
        PrimitiveDatabase(tmp_path / 'missing.db')
    text = tmp_path / 'notes.db'
    text.write_text('not a database at all, just some text that is long enough to have a header' * 10)
    with pytest.raises(DatabaseError, match='is not a primitive database'):
        PrimitiveDatabase(text)
    other = tmp_path / 'other.db'
    sqlite3.connect(other).execute('CREATE TABLE t (x)').connection.commit()
    with pytest.raises(DatabaseError, match='an SQLite file but not a primitive database'):
        PrimitiveDatabase(other)
    with PrimitiveDatabase(tmp_path / 'old.db', create=True) as db:
        db._db.execute("UPDATE meta SET value = '0' WHERE key = 'schema_version'")
    with pytest.raises(DatabaseError, match='has schema version 0; this software reads version 2'):
        PrimitiveDatabase(tmp_path / 'old.db')


WRITER = '''
import sys
from lfo_msgs_py.values import PrimitiveInstance
from lfo_primitives_ros.framework.database import PrimitiveDatabase
db = PrimitiveDatabase(sys.argv[1], create=True)
i = 0
while True:
    db.add(PrimitiveInstance(kind='guide', start_state=(float(i),) * 6, sub_goal={'i': float(i)}, source='kill',
                             game=0, start_ns=i, end_ns=i))
    print(i, flush=True)  # reported only once committed
    i += 1
'''


def test_a_writer_killed_mid_write_loses_no_committed_instance(tmp_path: Path) -> None:
    path = tmp_path / 'p.db'
    writer = subprocess.Popen([sys.executable, '-c', WRITER, str(path)], stdout=subprocess.PIPE, text=True)
    assert writer.stdout is not None
    reported = -1
    deadline = time.monotonic() + 20
    while reported < 200 and time.monotonic() < deadline:
        reported = int(writer.stdout.readline())
    os.kill(writer.pid, signal.SIGKILL)
    writer.wait()
    with PrimitiveDatabase(path) as db:
        points = db.snapshot()
    assert len(points) >= reported + 1  # every instance reported as committed is there
    assert [g['i'] for g in points.sub_goals] == [float(i) for i in range(len(points))]  # and nothing torn
