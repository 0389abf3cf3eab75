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
from lfo_primitives_ros.framework.database import DatabaseError, Environment, ModelSample, PrimitiveDatabase, check_environment


def instance(i: int, kind: str = 'guide') -> PrimitiveInstance:
    return PrimitiveInstance(kind=kind, start_state=(0.01 * i, 0.0, 0.0, 0.0, 0.0, 0.0), sub_goal={'vx': 0.01 * i},
                             source='bags/maze/demo_1', game=1, start_ns=i, end_ns=i + 1)


def test_instances_come_back_as_a_snapshot(tmp_path: Path) -> None:
    with PrimitiveDatabase(tmp_path / 'p.db', create=True, task='maze') as db:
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
    with PrimitiveDatabase(tmp_path / 'p.db', create=True, task='maze') as db:
        for start_s, end_s, game in ((0.5, 3.0, 1), (3.0, 10.0, 1), (1.0, 4.0, 2)):
            db.add(PrimitiveInstance(kind='guide', start_state=(0.0,) * 6, sub_goal={}, source='bags/maze/demo_1',
                                     game=game, start_ns=round(start_s * 1e9), end_ns=round(end_s * 1e9)))
        db.add(instance(1), origin='practice', value=4.5)
        values = db.snapshot().values
    assert values == pytest.approx([9.5, 7.0, 3.0, 4.5])


def test_a_database_records_its_layout_and_refuses_another_naming_both(tmp_path: Path) -> None:
    layout, narrow = tmp_path / 'serpentine.yaml', tmp_path / 'narrow.yaml'
    layout.write_text('name: serpentine\n')
    narrow.write_text('name: narrow\n')
    built_for = Environment.of_file(layout)
    with PrimitiveDatabase(tmp_path / 'p.db', create=True, task='maze', environment=built_for) as db:
        db.add(instance(1))
        assert db.environment == built_for and built_for.name == 'serpentine.yaml' and len(built_for.sha256) == 64
    with PrimitiveDatabase(tmp_path / 'p.db', create=True, task='maze', environment=built_for) as db:  # added to
        assert db.count() == 1
    copy = tmp_path / 'copy_of_serpentine.yaml'  # the same content under another name is the same board
    copy.write_bytes(layout.read_bytes())
    PrimitiveDatabase(tmp_path / 'p.db', task='maze', environment=Environment.of_file(copy)).close()
    other = Environment.of_file(narrow)
    with pytest.raises(DatabaseError, match=rf"p\.db was built for 'serpentine\.yaml' \(sha256 {built_for.sha256[:12]}\), "
                                            rf"not for 'narrow\.yaml' \(sha256 {other.sha256[:12]}\).*--replace"):
        PrimitiveDatabase(tmp_path / 'p.db', task='maze', environment=other)
    with PrimitiveDatabase(tmp_path / 'p.db') as db:  # a tool that serves no layout reads it
        with pytest.raises(DatabaseError, match='not for'):
            check_environment(db, other)


def test_a_database_recording_no_layout_is_refused_saying_to_recognise_again(tmp_path: Path) -> None:
    PrimitiveDatabase(tmp_path / 'old.db', create=True, task='maze').close()
    with PrimitiveDatabase(tmp_path / 'old.db') as db:
        assert db.environment is None
    expected = Environment(name='serpentine.yaml', sha256='ab' * 32)
    with pytest.raises(DatabaseError, match=r"old\.db records no layout or table it was built for .*recognise the "
                                            r"demonstrations again for serpentine\.yaml \(recognize_demonstrations"):
        PrimitiveDatabase(tmp_path / 'old.db', task='maze', environment=expected)


def sample(i: int, model: str = 'rim_impact', *, origin: str = 'observed') -> ModelSample:
    return ModelSample(model=model, inputs=(1.0 + i, 0.1 * i), outputs=(0.8 * i, -0.1 * i), source='bags/hockey/demo_1',
                       game=1, stamp_ns=i, origin=origin)


# What versions 1 and 2 wrote, made from a version 3 file: version 2 had no task and no samples, version 1 no values.
TO_VERSION_2 = ("DROP INDEX samples_by_model; DROP TABLE samples; DELETE FROM meta WHERE key = 'task'; "
                "UPDATE meta SET value = '2' WHERE key = 'schema_version';")
TO_VERSION_1 = ("DROP INDEX instances_by_game; ALTER TABLE instances DROP COLUMN value; "
                "UPDATE meta SET value = '1' WHERE key = 'schema_version';")


@pytest.mark.parametrize('older', ([TO_VERSION_2], [TO_VERSION_2, TO_VERSION_1]), ids=('version 2', 'version 1'))
def test_an_older_file_is_brought_to_version_3_as_a_maze_database_losing_nothing(tmp_path: Path, older: list[str]) -> None:
    path = tmp_path / 'old.db'
    with PrimitiveDatabase(path, create=True, task='maze') as db:
        for i in range(3):
            db.add(instance(i))
        db.add(instance(7), origin='practice', value=None if TO_VERSION_1 in older else 2.5)  # version 1 had no values
        before = db.snapshot()
        db._db.executescript(f"BEGIN; {' '.join(older)} COMMIT;")
    with PrimitiveDatabase(path, task='maze') as db:
        after = db.snapshot()
        assert db._meta('schema_version') == '3' and db.task == 'maze'
        assert len(db.samples('rim_impact')) == 0
        db.add_samples([sample(1)])  # and the new table works
        assert len(db.samples('rim_impact')) == 1
    assert list(after.ids) == list(before.ids) and after.sub_goals == before.sub_goals
    assert after.origins == before.origins and after.revision == before.revision
    assert after.values == pytest.approx(before.values)


def test_a_database_of_another_task_is_refused_naming_both(tmp_path: Path) -> None:
    with PrimitiveDatabase(tmp_path / 'hockey.db', create=True, task='hockey') as db:
        db.add(instance(1, 'bank_shot'))
    with pytest.raises(DatabaseError, match=r"hockey\.db is a primitive database of the task 'hockey', not of 'maze'"):
        PrimitiveDatabase(tmp_path / 'hockey.db', task='maze')
    with PrimitiveDatabase(tmp_path / 'hockey.db', create=True, task='hockey') as db:  # reopened as what it is
        assert db.task == 'hockey' and db.count() == 1
    with PrimitiveDatabase(tmp_path / 'hockey.db') as db:  # a tool that serves no task reads any
        assert db.task == 'hockey'
    # An old file is the maze's: refused for hockey, and left as it was (not upgraded by the refusal).
    with PrimitiveDatabase(tmp_path / 'maze.db', create=True, task='maze') as db:
        db._db.executescript(f'BEGIN; {TO_VERSION_2} COMMIT;')
    with pytest.raises(DatabaseError, match=r"maze\.db is a primitive database of the task 'maze', not of 'hockey'"):
        PrimitiveDatabase(tmp_path / 'maze.db', task='hockey')
    assert sqlite3.connect(tmp_path / 'maze.db').execute(
        "SELECT value FROM meta WHERE key = 'schema_version'").fetchone() == ('2',)
    with pytest.raises(DatabaseError, match='needs the task it is for'):
        PrimitiveDatabase(tmp_path / 'new.db', create=True)


def test_model_samples_come_back_as_arrays_per_model(tmp_path: Path) -> None:
    with PrimitiveDatabase(tmp_path / 'p.db', create=True, task='hockey') as db:
        revision = db.revision
        assert db.add_samples([sample(i) for i in range(3)]) == 3
        assert db.revision == revision + 1  # one call, one transaction, one revision
        db.add_samples([ModelSample(model='free_motion', inputs=(2.0,), outputs=(0.3,), source='live', game=0,
                                    stamp_ns=5), sample(3, origin='practice')])
        rims, free = db.samples('rim_impact'), db.samples('free_motion')
        assert db.sample_counts() == {'rim_impact': 4, 'free_motion': 1}
        assert db.sample_counts(origin='observed') == {'rim_impact': 3, 'free_motion': 1}
        assert db.sample_counts(origin='practice') == {'rim_impact': 1}
        with pytest.raises(ValueError, match="origin 'dreamt' is not one of observed, practice"):
            db.sample_counts(origin='dreamt')
        assert db.samples('paddle_impact').inputs.shape == (0, 0)
    assert rims.inputs.shape == (4, 2) and rims.outputs.shape == (4, 2)
    assert rims.inputs[2] == pytest.approx([3.0, 0.2]) and rims.outputs[3] == pytest.approx([2.4, -0.3])
    assert rims.origins == ('observed',) * 3 + ('practice',) and rims.revision == revision + 2
    assert free.inputs.tolist() == [[2.0]] and free.outputs.tolist() == [[0.3]]


def test_samples_that_are_not_finite_or_do_not_fit_their_model_write_nothing(tmp_path: Path) -> None:
    with PrimitiveDatabase(tmp_path / 'p.db', create=True, task='hockey') as db:
        db.add_samples([sample(1)])
        revision = db.revision
        nan = ModelSample(model='rim_impact', inputs=(float('nan'), 1.0), outputs=(1.0, 1.0), source='x', game=0,
                          stamp_ns=0)
        longer = ModelSample(model='rim_impact', inputs=(1.0, 2.0, 3.0), outputs=(1.0, 1.0), source='x', game=0,
                             stamp_ns=0)
        for bad, reason in (([sample(2), nan], 'not finite'), ([longer], '2 inputs and 2 outputs, not 3'),
                            ([sample(2), sample(3, origin='dreamt')], 'origin'),
                            ([sample(2, 'free_motion'), ModelSample(model='free_motion', inputs=(1.0,), outputs=(1.0,),
                                                                    source='x', game=0, stamp_ns=0)], 'among samples')):
            with pytest.raises(ValueError, match=reason):
                db.add_samples(bad)
        assert len(db.samples('rim_impact')) == 1 and len(db.samples('free_motion')) == 0
        assert db.revision == revision


def test_a_lesson_moves_values_and_adds_its_point_in_one_transaction(tmp_path: Path) -> None:
    with PrimitiveDatabase(tmp_path / 'p.db', create=True, task='maze') as db:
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
    writer = PrimitiveDatabase(tmp_path / 'p.db', create=True, task='maze')
    reader = PrimitiveDatabase(tmp_path / 'p.db')
    before = reader.revision
    writer.add(instance(1))
    assert reader.revision == before + 1 and len(reader.snapshot()) == 1


def test_non_finite_states_are_refused(tmp_path: Path) -> None:
    with PrimitiveDatabase(tmp_path / 'p.db', create=True, task='maze') as db:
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
    with PrimitiveDatabase(tmp_path / 'old.db', create=True, task='maze') as db:
        db._db.execute("UPDATE meta SET value = '0' WHERE key = 'schema_version'")
    with pytest.raises(DatabaseError, match='has schema version 0; this software reads version 3'):
        PrimitiveDatabase(tmp_path / 'old.db')


WRITER = '''
import sys
from lfo_msgs_py.values import PrimitiveInstance
from lfo_primitives_ros.framework.database import PrimitiveDatabase
db = PrimitiveDatabase(sys.argv[1], create=True, task='maze')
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
