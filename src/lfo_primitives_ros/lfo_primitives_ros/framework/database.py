"""The primitive database: every observed (and later practised) primitive instance, in SQLite.

One row per instance: its kind, the task state where it started, the sub-goal it reached, where
it came from (a bag and game, live observation, practice), when, and its value: the expected
cost-to-go (s, penalties included) after doing what it did near its start state, which learning
from practice revises. An observed instance's value starts as the time its game still took to
reach the goal (its game's last end minus its start) and is stored only once practice changes it,
so an observed game's values are right as soon as the game's last instance is in. SQLite in WAL mode with one
transaction per instance means a crash (even ``kill -9``) loses nothing already reported, and
readers (the selector) see a consistent snapshot while the recogniser or the learner writes.

Besides the instances, the environment-model samples (paper section 5.1: what action generation
learns the task's physics from, e.g. a puck's velocity before and after an impact): one row per sample
of a named model, its input and output vectors, where and when it was observed. The framework knows no
model; a task names its own (``hockey.task.MODELS``) and :meth:`PrimitiveDatabase.samples` gives one
model's samples as arrays.

A file belongs to one task (meta ``task``): its states and sub-goals mean nothing to another, so a
node that opens it for a task (``task=``) is refused a database of another with :class:`DatabaseError`
naming both, rather than selecting a hockey action from a maze state.

A file also records the environment its points were observed in (:class:`Environment`: the name and the
SHA-256 of the maze's layout file, the hockey's table file): a state means a place on that board, so a
database played on another layout selects actions across walls that are not there. Whoever builds on a
database for an environment (``environment=``) is refused one recorded for another, naming both, and one
that records none (built before files recorded it), told to build it again from its demonstrations.

The file carries a schema version; an older file is brought to version 3 in one transaction when it
is opened, losing nothing: version 1 (no values) gains the value column, and versions 1 and 2 (only
the maze had them) gain the task ``maze`` and an empty sample table. A file of another version, or one
that is not a primitive database, is refused with :class:`DatabaseError` naming the file and the
problem, never half-read. ``revision`` changes with every committed write, so a reader knows when to
reload.
"""

from __future__ import annotations

import hashlib
import json
import math
import sqlite3
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from lfo_msgs_py.values import PrimitiveInstance

__all__ = ['ORIGINS', 'SCHEMA_VERSION', 'DatabaseError', 'Environment', 'ModelData', 'ModelSample', 'PointSet',
           'PrimitiveDatabase', 'check_environment']

SCHEMA_VERSION = 3
ORIGINS = ('observed', 'practice')
_APPLICATION_ID = 0x4C464F31  # 'LFO1'
_OLD_TASK = 'maze'
"""The task of every version 1 and 2 file: only the maze cell existed then."""

_GAME_INDEX = 'CREATE INDEX instances_by_game ON instances (source, game, end_ns);'
_SAMPLES = """
CREATE TABLE samples (
    id INTEGER PRIMARY KEY,
    model TEXT NOT NULL,
    inputs BLOB NOT NULL,           -- float64 little-endian, the model's inputs
    outputs BLOB NOT NULL,          -- float64 little-endian, the model's outputs
    source TEXT NOT NULL,
    game INTEGER NOT NULL,
    stamp_ns INTEGER NOT NULL,
    origin TEXT NOT NULL CHECK (origin IN ('observed', 'practice'))
);
CREATE INDEX samples_by_model ON samples (model, id);
"""
_UPGRADES = {
    '1': "ALTER TABLE instances ADD COLUMN value REAL; " + _GAME_INDEX,
    '2': _SAMPLES + f"INSERT INTO meta VALUES ('task', '{_OLD_TASK}');",
}
"""From each old version to the next; run in order, in one transaction, from a file's version to the current."""
_VALUE = """COALESCE(value, ((SELECT MAX(g.end_ns) FROM instances g WHERE g.source = instances.source
                               AND g.game = instances.game) - start_ns) / 1e9)"""
_SCHEMA = """
CREATE TABLE instances (
    id INTEGER PRIMARY KEY,
    kind TEXT NOT NULL,
    state BLOB NOT NULL,            -- float64 little-endian, the task's selection state
    sub_goal TEXT NOT NULL,         -- JSON object of the kind's outputs
    source TEXT NOT NULL,
    game INTEGER NOT NULL,
    start_ns INTEGER NOT NULL,
    end_ns INTEGER NOT NULL,
    origin TEXT NOT NULL CHECK (origin IN ('observed', 'practice')),
    value REAL                      -- cost-to-go (s); NULL: the time its game still took
);
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
""" + _GAME_INDEX + _SAMPLES


class DatabaseError(RuntimeError):
    """A database file that cannot be used as it is."""


@dataclass(frozen=True, kw_only=True)
class Environment:
    """The file describing the world a database's states are in (a maze layout, a hockey table), by content.

    Two files are the same environment when their contents hash alike, whatever they are called: the name
    is only for people reading an error, the hash is what is compared.
    """

    name: str
    sha256: str

    @classmethod
    def of_file(cls, path: str | Path) -> Environment:
        """The environment a file describes, named by its file name; OSError if it cannot be read."""
        path = Path(path)
        return cls(name=path.name, sha256=hashlib.sha256(path.read_bytes()).hexdigest())

    def __str__(self) -> str:
        return f"'{self.name}' (sha256 {self.sha256[:12]})"


@dataclass(frozen=True, kw_only=True)
class PointSet:
    """A snapshot of the database as arrays, for nearest-neighbour queries."""

    ids: NDArray[np.int64]
    states: NDArray[np.float64]
    """N x D float64."""
    kinds: NDArray[np.int32]
    """N int codes into ``kind_names``."""
    kind_names: tuple[str, ...]
    sub_goals: tuple[dict[str, float], ...]
    origins: tuple[str, ...]
    values: NDArray[np.float64]
    """N float64: each point's cost-to-go (s)."""
    revision: int

    def __len__(self) -> int:
        return len(self.ids)


@dataclass(frozen=True, kw_only=True)
class ModelSample:
    """One observation of an environment model: what went in, what came out, where and when it was seen."""

    model: str
    inputs: tuple[float, ...]
    outputs: tuple[float, ...]
    source: str
    game: int
    stamp_ns: int
    origin: str = 'observed'
    """``observed`` (a person's play, the robot's watched) or ``practice`` (the agent's own)."""


@dataclass(frozen=True, kw_only=True)
class ModelData:
    """One model's samples as arrays, read in one transaction."""

    inputs: NDArray[np.float64]
    """N x I float64 (N = 0: shape (0, 0), the model has no samples yet)."""
    outputs: NDArray[np.float64]
    """N x O float64."""
    origins: tuple[str, ...]
    revision: int

    def __len__(self) -> int:
        return len(self.inputs)


class PrimitiveDatabase:
    def __init__(self, path: str | Path, *, create: bool = False, task: str | None = None,
                 environment: Environment | None = None) -> None:
        """Open (``create``: or create) the database at ``path``.

        ``task`` is the task the caller serves: a new file records it (creating needs one), and a file
        of another task is refused. Without it any task's file opens (tools that only read values).
        ``environment`` likewise: a new file records it, an existing one must record the same
        (:func:`check_environment`).
        """
        self.path = Path(path)
        if not create and not self.path.exists():
            raise DatabaseError(f'no primitive database at {self.path}')
        try:
            self._db = sqlite3.connect(self.path, isolation_level=None, timeout=5.0)
            self._db.execute('PRAGMA journal_mode=WAL')
            self._db.execute('PRAGMA synchronous=FULL')
            application_id = self._db.execute('PRAGMA application_id').fetchone()[0]
            tables = {row[0] for row in self._db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        except sqlite3.DatabaseError as error:
            raise DatabaseError(f'{self.path} is not a primitive database: {error}') from None
        if not tables and create:
            if task is None:
                raise DatabaseError(f'creating {self.path} needs the task it is for')
            # One script, one transaction: a crash while creating leaves no half-made schema.
            recorded = '' if environment is None else (
                f" INSERT INTO meta VALUES ('environment_name', {_quoted(environment.name)});"
                f" INSERT INTO meta VALUES ('environment_sha256', {_quoted(environment.sha256)});")
            self._db.executescript(
                f"BEGIN IMMEDIATE; {_SCHEMA} INSERT INTO meta VALUES ('schema_version', '{SCHEMA_VERSION}');"
                " INSERT INTO meta VALUES ('revision', '0'); INSERT INTO meta VALUES ('task', " + _quoted(task) + ");"
                f"{recorded} PRAGMA application_id={_APPLICATION_ID}; COMMIT;")
            return
        if application_id != _APPLICATION_ID or not {'instances', 'meta'} <= tables:
            raise DatabaseError(f'{self.path} is an SQLite file but not a primitive database')
        version = self._meta('schema_version')
        if version in _UPGRADES:
            # Refused before it is upgraded: opening another task's file for a task changes nothing in it.
            self._check_task(_OLD_TASK, task)
            self._upgrade(version)
            version = self._meta('schema_version')
        if version != str(SCHEMA_VERSION):
            raise DatabaseError(f'{self.path} has schema version {version}; this software reads version {SCHEMA_VERSION}')
        self._check_task(self.task, task)
        if environment is not None:
            check_environment(self, environment)

    def _upgrade(self, version: str) -> None:
        steps = [script for old, script in _UPGRADES.items() if int(old) >= int(version)]
        try:
            self._db.executescript(f"BEGIN IMMEDIATE; {' '.join(steps)} "
                                   f"UPDATE meta SET value = '{SCHEMA_VERSION}' WHERE key = 'schema_version'; COMMIT;")
        except sqlite3.Error as error:
            if self._db.in_transaction:
                self._db.execute('ROLLBACK')
            raise DatabaseError(f'{self.path} has schema version {version} and cannot be brought to version '
                                f'{SCHEMA_VERSION}: {error}') from None

    def _check_task(self, stored: str, wanted: str | None) -> None:
        if wanted is not None and stored != wanted:
            raise DatabaseError(f"{self.path} is a primitive database of the task '{stored}', not of '{wanted}'")

    @property
    def task(self) -> str:
        """The task whose primitives and models the file holds."""
        task = self._meta('task')
        if task is None:
            raise DatabaseError(f'{self.path} names no task')
        return task

    @property
    def environment(self) -> Environment | None:
        """The environment the points were observed in; None for a file made before databases recorded it."""
        name, sha256 = self._meta('environment_name'), self._meta('environment_sha256')
        return None if name is None or sha256 is None else Environment(name=name, sha256=sha256)

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> PrimitiveDatabase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _meta(self, key: str) -> str | None:
        row = self._db.execute('SELECT value FROM meta WHERE key = ?', (key,)).fetchone()
        return None if row is None else row[0]

    def _transaction(self, mode: str = 'IMMEDIATE') -> _Transaction:
        return _Transaction(self._db, mode)

    @property
    def revision(self) -> int:
        try:
            return int(self._meta('revision') or 0)
        except sqlite3.Error as error:
            raise DatabaseError(f'cannot read {self.path}: {error}') from None

    def add(self, instance: PrimitiveInstance, *, origin: str = 'observed', value: float | None = None) -> int:
        """Store one instance in its own transaction; returns its id once it is durable.

        ``value`` is its cost-to-go (s); without one, an observed instance's is the time its game
        still took. Raises ValueError, storing nothing, for a state or value that is not finite.
        """
        if value is not None and not math.isfinite(value):
            raise ValueError(f'instance value {value} is not finite')
        state = _state(instance)
        with self._transaction():
            new_id = self._insert(instance, state, origin, value)
            self._bump_revision()
        return new_id

    def _insert(self, instance: PrimitiveInstance, state: NDArray[np.float64], origin: str, value: float | None) -> int:
        cursor = self._db.execute(
            'INSERT INTO instances (kind, state, sub_goal, source, game, start_ns, end_ns, origin, value) '
            'VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)',
            (instance.kind, state.tobytes(), json.dumps(instance.sub_goal, allow_nan=False), instance.source,
             instance.game, instance.start_ns, instance.end_ns, origin, value))
        return int(cursor.lastrowid)  # type: ignore[arg-type]  # typeshed: int | None; an INSERT always sets it

    def _bump_revision(self) -> None:
        self._db.execute("UPDATE meta SET value = CAST(value AS INTEGER) + 1 WHERE key = 'revision'")

    def learn(self, *, rates: Mapping[int, float], target: float, instance: PrimitiveInstance | None) -> int | None:
        """One lesson of practice in one transaction: values moved towards ``target``, and a new point.

        Each listed point's value moves ``value += rate * (target - value)`` from its value as
        committed (another learner may have moved it since it was read), and ``instance`` (if any) is
        stored as a practice point whose value is ``target``. All of it or nothing is committed, so a
        learner killed at any moment leaves the database as its last complete lesson left it. Returns
        the new point's id (None without one); raises ValueError, writing nothing, for a non-finite
        target or state, or a rate outside [0, 1].
        """
        if not math.isfinite(target):
            raise ValueError(f'target {target} is not finite')
        if not all(0.0 <= r <= 1.0 for r in rates.values()):
            raise ValueError(f'learning rates {dict(rates)} must be within [0, 1]')
        with self._transaction():  # a bad state raises in it: rolled back, nothing written
            self._db.executemany(f'UPDATE instances SET value = {_VALUE} + ? * (? - {_VALUE}) WHERE id = ?',
                                 [(float(r), float(target), int(i)) for i, r in rates.items()])
            new_id = None if instance is None else self._insert(instance, _state(instance), 'practice', target)
            self._bump_revision()
        return new_id

    def add_samples(self, samples: Iterable[ModelSample]) -> int:
        """Store environment-model samples, all in one transaction; returns how many.

        Raises ValueError, storing none of them, for a value that is not finite, an unknown origin, or
        a sample whose input or output length differs from its model's other samples (stored or in
        this call): a model's data is one matrix.
        """
        rows = []
        shapes: dict[str, tuple[int, int]] = {}
        for sample in samples:
            inputs, outputs = _vector(sample, 'inputs'), _vector(sample, 'outputs')
            if sample.origin not in ORIGINS:
                raise ValueError(f'sample origin {sample.origin!r} is not one of {", ".join(ORIGINS)}')
            shape = shapes.setdefault(sample.model, (len(inputs), len(outputs)))
            if shape != (len(inputs), len(outputs)):
                raise ValueError(f'model {sample.model!r}: a sample of {len(inputs)} inputs and {len(outputs)} '
                                 f'outputs among samples of {shape[0]} and {shape[1]}')
            rows.append((sample.model, inputs.tobytes(), outputs.tobytes(), sample.source, sample.game,
                         sample.stamp_ns, sample.origin))
        if not rows:
            return 0
        with self._transaction():
            for model, (n_in, n_out) in shapes.items():
                stored = self._db.execute('SELECT length(inputs) / 8, length(outputs) / 8 FROM samples WHERE model = ? '
                                          'LIMIT 1', (model,)).fetchone()
                if stored is not None and tuple(stored) != (n_in, n_out):
                    raise ValueError(f'model {model!r} has samples of {stored[0]} inputs and {stored[1]} outputs, '
                                     f'not {n_in} and {n_out}')
            self._db.executemany('INSERT INTO samples (model, inputs, outputs, source, game, stamp_ns, origin) '
                                 'VALUES (?, ?, ?, ?, ?, ?, ?)', rows)
            self._bump_revision()
        return len(rows)

    def samples(self, model: str) -> ModelData:
        """Every sample of ``model`` in the order stored, read in one transaction."""
        try:
            with self._transaction('DEFERRED'):
                revision = self.revision
                rows = self._db.execute('SELECT inputs, outputs, origin FROM samples WHERE model = ? ORDER BY id',
                                        (model,)).fetchall()
        except sqlite3.Error as error:
            raise DatabaseError(f'cannot read {self.path}: {error}') from None

        def matrix(column: int) -> NDArray[np.float64]:
            if not rows:
                return np.empty((0, 0))
            return np.frombuffer(b''.join(row[column] for row in rows), dtype='<f8').reshape(len(rows), -1).astype(float)
        return ModelData(inputs=matrix(0), outputs=matrix(1), origins=tuple(row[2] for row in rows), revision=revision)

    def sample_counts(self, *, origin: str | None = None) -> dict[str, int]:
        """How many samples each model has, or only those of ``origin``: what the models know from whom (a model
        without samples of that origin is left out). ValueError for an origin that is not one of ``ORIGINS``."""
        if origin is None:
            rows = self._db.execute('SELECT model, COUNT(*) FROM samples GROUP BY model')
        elif origin in ORIGINS:
            rows = self._db.execute('SELECT model, COUNT(*) FROM samples WHERE origin = ? GROUP BY model', (origin,))
        else:
            raise ValueError(f'sample origin {origin!r} is not one of {", ".join(ORIGINS)}')
        return {row[0]: int(row[1]) for row in rows}

    def sources(self, *, origin: str) -> list[str]:
        """Where the points of ``origin`` came from (bag paths, ``live``), in the order first stored."""
        return [row[0] for row in self._db.execute(
            'SELECT source FROM instances WHERE origin = ? GROUP BY source ORDER BY MIN(id)', (origin,))]

    def count(self) -> int:
        return int(self._db.execute('SELECT COUNT(*) FROM instances').fetchone()[0])

    def snapshot(self) -> PointSet:
        """Every instance, read in one transaction: a consistent view while others write."""
        try:
            with self._transaction('DEFERRED'):
                revision = self.revision
                rows = self._db.execute(
                    f'SELECT id, kind, state, sub_goal, origin, {_VALUE} FROM instances ORDER BY id').fetchall()
        except sqlite3.Error as error:
            raise DatabaseError(f'cannot read {self.path}: {error}') from None
        names = tuple(sorted({row[1] for row in rows}))
        code = {name: i for i, name in enumerate(names)}
        dims = {len(row[2]) for row in rows}
        if len(dims) > 1:
            raise DatabaseError(f'{self.path} mixes states of {sorted(d // 8 for d in dims)} dimensions')
        states = np.frombuffer(b''.join(row[2] for row in rows), dtype='<f8').reshape(len(rows), -1) if rows \
            else np.empty((0, 0))
        return PointSet(ids=np.array([row[0] for row in rows], dtype=np.int64), states=states,
                        kinds=np.array([code[row[1]] for row in rows], dtype=np.int32), kind_names=names,
                        sub_goals=tuple(json.loads(row[3]) for row in rows), origins=tuple(row[4] for row in rows),
                        values=np.array([row[5] for row in rows], dtype=float), revision=revision)


def check_environment(database: PrimitiveDatabase, expected: Environment) -> None:
    """Raise DatabaseError unless ``database`` was built for ``expected`` (the same file content), naming both.

    A database recording no environment is refused too: nothing says which board its states are on, and
    the remedy is the same as for a mismatch, recognising the demonstrations again with the right file.
    """
    recorded = database.environment
    again = f'recognise the demonstrations again for {expected.name} (recognize_demonstrations ... --replace)'
    if recorded is None:
        raise DatabaseError(f'{database.path} records no layout or table it was built for (it was made before databases '
                            f'recorded them): {again}')
    if recorded.sha256 != expected.sha256:
        raise DatabaseError(f'{database.path} was built for {recorded}, not for {expected}: its states are places on '
                            f'another board; use the database built for it or {again}')


def _state(instance: PrimitiveInstance) -> NDArray[np.float64]:
    """The instance's start state as stored; ValueError for one that is not finite."""
    state = np.asarray(instance.start_state, dtype='<f8')
    if not np.all(np.isfinite(state)):
        raise ValueError(f'instance start state {instance.start_state} is not finite')
    return state


def _vector(sample: ModelSample, name: str) -> NDArray[np.float64]:
    """A sample's inputs or outputs as stored; ValueError for an empty or non-finite one."""
    vector = np.asarray(getattr(sample, name), dtype='<f8').reshape(-1)
    if len(vector) == 0 or not np.all(np.isfinite(vector)):
        raise ValueError(f'{sample.model} sample {name} {getattr(sample, name)} are not finite numbers')
    return vector


def _quoted(text: str) -> str:
    """An SQL string literal (for the one script that creates a file; parameters cannot go in a script)."""
    return "'" + text.replace("'", "''") + "'"


class _Transaction:
    """BEGIN ... COMMIT, rolled back on error: each write all or nothing, each read one snapshot."""

    def __init__(self, db: sqlite3.Connection, mode: str) -> None:
        self._db = db
        self._mode = mode

    def __enter__(self) -> None:
        self._db.execute(f'BEGIN {self._mode}')

    def __exit__(self, exc_type: object, *exc: object) -> None:
        self._db.execute('ROLLBACK' if exc_type else 'COMMIT')
