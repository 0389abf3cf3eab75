"""The primitive database: every observed (and later practised) primitive instance, in SQLite.

One row per instance: its kind, the task state where it started, the sub-goal it reached, where
it came from (a bag and game, live observation, practice), when, and its value: the expected
cost-to-go (s, penalties included) after doing what it did near its start state, which learning
from practice revises. An observed instance's value starts as the time its game still took to
reach the goal (its game's last end minus its start) and is stored only once practice changes it,
so an observed game's values are right as soon as the game's last instance is in. SQLite in WAL mode with one
transaction per instance means a crash (even ``kill -9``) loses nothing already reported, and
readers (the selector) see a consistent snapshot while the recogniser or the learner writes.

The file carries a schema version; a version 1 file (no values) is brought to version 2 in one
transaction when it is opened, losing nothing. A file of another version, or one that is not a
primitive database, is refused with :class:`DatabaseError` naming the file and the problem, never
half-read. ``revision`` changes with every committed write, so a reader knows when to reload.
"""

from __future__ import annotations

import json
import math
import sqlite3
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from lfo_msgs_py.values import PrimitiveInstance

__all__ = ['SCHEMA_VERSION', 'DatabaseError', 'PointSet', 'PrimitiveDatabase']

SCHEMA_VERSION = 2
_APPLICATION_ID = 0x4C464F31  # 'LFO1'

_GAME_INDEX = 'CREATE INDEX instances_by_game ON instances (source, game, end_ns);'
_FROM_VERSION_1 = ("ALTER TABLE instances ADD COLUMN value REAL; UPDATE meta SET value = '2' WHERE key = 'schema_version'; "
                   + _GAME_INDEX)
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
""" + _GAME_INDEX


class DatabaseError(RuntimeError):
    """A database file that cannot be used as it is."""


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


class PrimitiveDatabase:
    def __init__(self, path: str | Path, *, create: bool = False) -> None:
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
            # One script, one transaction: a crash while creating leaves no half-made schema.
            self._db.executescript(
                f"BEGIN IMMEDIATE; {_SCHEMA} INSERT INTO meta VALUES ('schema_version', '{SCHEMA_VERSION}');"
                f" INSERT INTO meta VALUES ('revision', '0'); PRAGMA application_id={_APPLICATION_ID}; COMMIT;")
            return
        if application_id != _APPLICATION_ID or not {'instances', 'meta'} <= tables:
            raise DatabaseError(f'{self.path} is an SQLite file but not a primitive database')
        version = self._meta('schema_version')
        if version == '1':
            try:
                self._db.executescript(f'BEGIN IMMEDIATE; {_FROM_VERSION_1} COMMIT;')
            except sqlite3.Error as error:
                raise DatabaseError(f'{self.path} has schema version 1 and cannot be brought to version 2: {error}') \
                    from None
            version = self._meta('schema_version')
        if version != str(SCHEMA_VERSION):
            raise DatabaseError(f'{self.path} has schema version {version}; this software reads version {SCHEMA_VERSION}')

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


def _state(instance: PrimitiveInstance) -> NDArray[np.float64]:
    """The instance's start state as stored; ValueError for one that is not finite."""
    state = np.asarray(instance.start_state, dtype='<f8')
    if not np.all(np.isfinite(state)):
        raise ValueError(f'instance start state {instance.start_state} is not finite')
    return state


class _Transaction:
    """BEGIN ... COMMIT, rolled back on error: each write all or nothing, each read one snapshot."""

    def __init__(self, db: sqlite3.Connection, mode: str) -> None:
        self._db = db
        self._mode = mode

    def __enter__(self) -> None:
        self._db.execute(f'BEGIN {self._mode}')

    def __exit__(self, exc_type: object, *exc: object) -> None:
        self._db.execute('ROLLBACK' if exc_type else 'COMMIT')
