"""The service's journal of transactions: an embedded SQLite database (WAL mode, one connection).

A task is one row in ``tasks`` (how its knowledge base was loaded and how the task was created)
and an ordered list of rows in ``operations``: every operation the task performed that changed
something (``create``, ``next_action`` that issued an action, ``report``, ``perceive``,
``switch_strategy``), with its JSON arguments, its result, the triples it changed (for audit),
and the store size and belief digest after it. An operation is written only after it succeeded
in memory, and the HTTP answer is sent only after the write committed; a rejected operation
changes nothing and is not written.

Schema (version 1)::

    meta(key TEXT PRIMARY KEY, value TEXT)              -- schema_version, task_count (the number
                                                       --   of task rows, kept with every create
                                                       --   and delete: a journal whose rows were
                                                       --   removed behind the service's back is
                                                       --   refused)
    tasks(id TEXT PRIMARY KEY,
          created_at TEXT,                             -- UTC, ISO 8601
          spec TEXT,                                   -- JSON: product | files + package_paths
                                                       --   (+ catalog), target, strategy, root,
                                                       --   max_retries
          sources_digest TEXT,                         -- sha256 over the loaded files' bytes
          base_size INTEGER,                           -- triples right after loading
          engine_version TEXT)
    operations(task_id TEXT REFERENCES tasks(id),
               seq INTEGER,                            -- 0 = create, then 1, 2, ... (no gaps)
               op TEXT,                                -- create | next_action | report |
                                                       --   perceive | switch_strategy
               args TEXT,                              -- JSON arguments, replayed as they are
               result TEXT,                            -- JSON result, compared on replay
               changes TEXT,                           -- JSON [["+"|"-", s, p, o], ...] (audit)
               store_size INTEGER,                     -- len(store) after the operation
               digest TEXT,                            -- belief digest after the operation
               timeline_len INTEGER,                   -- timeline entries after the operation
               at TEXT,                                -- UTC, ISO 8601
               PRIMARY KEY (task_id, seq))
"""

from __future__ import annotations

import json
import os
import sqlite3
import threading
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from datetime import UTC, datetime

from ..errors import OwlAssemblyError

SCHEMA_VERSION = 1

OPERATIONS = ("create", "next_action", "report", "perceive", "switch_strategy")

_SCHEMA = f"""
CREATE TABLE IF NOT EXISTS meta (
    key   TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS tasks (
    id             TEXT PRIMARY KEY,
    created_at     TEXT NOT NULL,
    spec           TEXT NOT NULL,
    sources_digest TEXT NOT NULL,
    base_size      INTEGER NOT NULL,
    engine_version TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS operations (
    task_id      TEXT NOT NULL REFERENCES tasks(id) ON DELETE CASCADE,
    seq          INTEGER NOT NULL CHECK (seq >= 0),
    op           TEXT NOT NULL CHECK (op IN ({", ".join(repr(o) for o in OPERATIONS)})),
    args         TEXT NOT NULL,
    result       TEXT NOT NULL,
    changes      TEXT NOT NULL,
    store_size   INTEGER NOT NULL,
    digest       TEXT NOT NULL,
    timeline_len INTEGER NOT NULL,
    at           TEXT NOT NULL,
    PRIMARY KEY (task_id, seq)
) WITHOUT ROWID;
"""


class JournalError(OwlAssemblyError, RuntimeError):
    """The journal could not be read or written (the database file is unusable or was changed by
    someone else)."""


class CorruptRecord(JournalError):
    """One task's rows in the journal cannot be read (a JSON column that is not valid JSON, a spec
    of the wrong shape): that task is quarantined, the others still serve."""

    def __init__(self, task_id: str, message: str) -> None:
        self.task_id = task_id
        super().__init__(message)


def _loads(text, task_id: str, what: str):
    try:
        return json.loads(text)
    except (TypeError, ValueError, RecursionError) as e:
        raise CorruptRecord(task_id, f"task {task_id}: the journal's {what} is not valid JSON ({type(e).__name__})") from None


@dataclass(frozen=True)
class TaskRecord:
    id: str
    created_at: str
    spec: dict
    sources_digest: str
    base_size: int
    engine_version: str
    operations: int          # number of operation rows (create included)
    last_digest: str | None
    last_at: str | None
    problem: str | None = None   # why the row cannot be used (then spec is None)

    def to_json(self) -> dict:
        d = {"id": self.id, "created_at": self.created_at, "spec": self.spec,
             "operations": self.operations, "digest": self.last_digest, "updated_at": self.last_at,
             "engine_version": self.engine_version}
        if self.problem:
            d["quarantined"] = True
            d["error"] = self.problem
        return d


@dataclass(frozen=True)
class Operation:
    task_id: str
    seq: int
    op: str
    args: dict
    result: dict
    changes: list
    store_size: int
    digest: str
    timeline_len: int
    at: str


def now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds")


def _dumps(x) -> str:
    return json.dumps(x, ensure_ascii=False, separators=(",", ":"), sort_keys=True)


@dataclass
class _Pending:
    """An operation waiting in :meth:`Journal.append` for the commit that makes it durable."""

    op: Operation
    done: bool = False
    error: BaseException | None = None


class Journal:
    """One SQLite connection in WAL mode, shared by the service's threads under a lock.

    ``synchronous=FULL``: a committed operation survives a crash of the process or the machine.
    :meth:`append` returns only after the transaction holding its operation committed; operations
    appended by several threads at once share one transaction and so one sync (group commit), each
    in a savepoint of its own (one that fails is taken back alone and fails its caller only).
    """

    def __init__(self, path: str | os.PathLike, *, init: bool = False) -> None:
        """Open the journal at ``path``: a new file is created. An existing file must be a journal
        of this schema whose tasks are all there; a zero-byte file, a database without the journal's
        tables, or a journal whose task rows were removed outside the service is refused (it would
        start an empty service silently) unless ``init`` is given, which (re)initialises it."""
        self.path = os.fspath(path)
        self._lock = threading.RLock()
        self._queue: list[_Pending] = []          # operations waiting for a commit
        self._queue_lock = threading.Lock()
        #: committed transactions of appended operations, and the operations they held
        self.commits = 0
        self.appended = 0
        existing = self.path != ":memory:" and os.path.exists(self.path)
        if existing and not init and os.path.isfile(self.path) and os.path.getsize(self.path) == 0:
            raise JournalError(f"{self.path}: the journal file is empty (zero bytes); refusing to start an "
                               "empty service on it. Pass --init to start a new journal there, or --db a new file")
        try:
            self._db = sqlite3.connect(self.path, check_same_thread=False, isolation_level=None, timeout=10.0)
        except sqlite3.Error as e:
            raise JournalError(f"{self.path}: cannot open the journal: {e}") from e
        try:
            if existing and not init:
                self._check_existing()   # read-only: a refused file is left exactly as it was
            mode = self._db.execute("PRAGMA journal_mode=WAL").fetchone()[0]
            if mode.lower() != "wal" and self.path != ":memory:":
                raise JournalError(f"{self.path}: cannot switch the journal to WAL mode (got {mode!r})")
            self._db.execute("PRAGMA synchronous=FULL")
            self._db.execute("PRAGMA foreign_keys=ON")
            with self._tx():
                for stmt in _SCHEMA.split(";"):
                    if stmt.strip():
                        self._db.execute(stmt)
                row = self._db.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()
                if row is None:
                    self._db.execute("INSERT OR REPLACE INTO meta(key, value) VALUES ('schema_version', ?)",
                                     (str(SCHEMA_VERSION),))
                else:
                    self._version(row[0])
                self._count(self._db)
        except sqlite3.Error as e:
            self._db.close()
            raise JournalError(f"{self.path}: cannot open the journal: {e}") from e
        except BaseException:
            self._db.close()
            raise

    def _version(self, value) -> int:
        try:
            version = int(value)
        except (TypeError, ValueError):
            raise JournalError(f"{self.path}: the journal's schema_version {str(value)[:40]!r} is not a "
                               f"number; this owlassembly reads version {SCHEMA_VERSION}") from None
        if version != SCHEMA_VERSION:
            raise JournalError(f"{self.path}: journal schema version {version}, "
                               f"this owlassembly reads version {SCHEMA_VERSION}")
        return version

    def _check_existing(self) -> None:
        """Refuse (JournalError) an existing file that is not a complete journal of this schema."""
        db = self._db
        tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        if not {"meta", "tasks", "operations"} <= tables:
            what = ("an empty database" if not tables else
                    f"a database without the journal's tables (it has: {', '.join(sorted(tables))[:200]})")
            raise JournalError(f"{self.path}: not an owlassembly journal ({what}); refusing to start an "
                               "empty service on it. Pass --init to initialise it, or --db a new file")
        row = db.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()
        if row is None:
            raise JournalError(f"{self.path}: the journal has no schema_version; refusing to start "
                               "(pass --init to initialise it)")
        self._version(row[0])
        n = db.execute("SELECT COUNT(*) FROM tasks").fetchone()[0]
        row = db.execute("SELECT value FROM meta WHERE key='task_count'").fetchone()
        if row is not None and str(row[0]) != str(n):
            raise JournalError(f"{self.path}: the journal records {str(row[0])[:20]} task(s) but holds {n}: "
                               "its rows were removed or edited outside the service; refusing to start. "
                               "Restore the file, or pass --init to accept it as it is")

    # ------------------------------------------------------------------ plumbing
    @contextmanager
    def _tx(self) -> Iterator[sqlite3.Connection]:
        with self._lock:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                yield self._db
            except BaseException:
                self._db.execute("ROLLBACK")
                raise
            else:
                self._db.execute("COMMIT")

    def close(self) -> None:
        with self._lock, suppress(sqlite3.Error):  # pragma: no cover
            self._db.close()

    # ------------------------------------------------------------------ writing
    def create_task(self, task_id: str, spec: dict, sources_digest: str, base_size: int,
                    engine_version: str, first: Operation) -> None:
        """The task row and its ``create`` operation (seq 0), in one transaction."""
        try:
            with self._tx() as db:
                db.execute("INSERT INTO tasks(id, created_at, spec, sources_digest, base_size, engine_version) "
                           "VALUES (?, ?, ?, ?, ?, ?)",
                           (task_id, first.at, _dumps(spec), sources_digest, base_size, engine_version))
                self._insert(db, first)
                self._count(db)
        except sqlite3.Error as e:
            raise JournalError(f"{self.path}: cannot record task {task_id}: {e}") from e

    @staticmethod
    def _count(db: sqlite3.Connection) -> None:
        db.execute("INSERT OR REPLACE INTO meta(key, value) VALUES ('task_count', "
                   "(SELECT CAST(COUNT(*) AS TEXT) FROM tasks))")

    def delete_task(self, task_id: str) -> bool:
        """Remove a task and its operations (one transaction); False if there was no such task."""
        try:
            with self._tx() as db:
                db.execute("DELETE FROM operations WHERE task_id=?", (task_id,))
                n = db.execute("DELETE FROM tasks WHERE id=?", (task_id,)).rowcount
                self._count(db)
        except sqlite3.Error as e:
            raise JournalError(f"{self.path}: cannot delete task {task_id}: {e}") from e
        return n > 0

    def append(self, op: Operation) -> None:
        """Append one operation; its seq must be the next one (a second writer on the same task
        makes this fail instead of interleaving). Returns when the operation is durable.

        Group commit: the operation is queued; the first caller to get the writer's lock commits
        every queued operation in one transaction (one sync) and the others find theirs done."""
        item = _Pending(op)
        with self._queue_lock:
            self._queue.append(item)
        with self._lock:
            if not item.done:
                with self._queue_lock:
                    batch, self._queue = self._queue, []
                self._commit(batch)
        if item.error is not None:
            raise item.error

    def _commit(self, batch: list[_Pending]) -> None:
        """One transaction for the batch; each operation in a savepoint (a failing one is rolled
        back alone). Every item is marked done, with its error if it was not recorded."""
        try:
            db = self._db
            db.execute("BEGIN IMMEDIATE")
            try:
                for item in batch:
                    db.execute("SAVEPOINT op")
                    try:
                        self._append_one(db, item.op)
                    except BaseException as e:
                        db.execute("ROLLBACK TO op")
                        item.error = self._wrap(item.op, e)
                    db.execute("RELEASE op")
                db.execute("COMMIT")
            except BaseException:
                with suppress(sqlite3.Error):   # a failed COMMIT can leave the transaction open
                    db.execute("ROLLBACK")
                raise
            self.commits += 1
            self.appended += sum(1 for item in batch if item.error is None)
        except BaseException as e:
            for item in batch:
                if item.error is None:
                    item.error = self._wrap(item.op, e)
        finally:
            for item in batch:
                item.done = True

    def _wrap(self, op: Operation, e: BaseException) -> BaseException:
        if isinstance(e, sqlite3.Error):
            err = JournalError(f"{self.path}: cannot record operation #{op.seq} of task {op.task_id}: {e}")
            err.__cause__ = e
            return err
        return e

    def _append_one(self, db: sqlite3.Connection, op: Operation) -> None:
        last = db.execute("SELECT MAX(seq) FROM operations WHERE task_id=?", (op.task_id,)).fetchone()[0]
        if last is None or op.seq != last + 1:
            raise JournalError(f"{self.path}: task {op.task_id}: expected operation #{(last or 0) + 1}, "
                               f"got #{op.seq} (is another service writing this journal?)")
        self._insert(db, op)

    @staticmethod
    def _insert(db: sqlite3.Connection, op: Operation) -> None:
        if op.op not in OPERATIONS:
            raise JournalError(f"unknown operation {op.op!r}")
        db.execute("INSERT INTO operations(task_id, seq, op, args, result, changes, store_size, digest, "
                   "timeline_len, at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                   (op.task_id, op.seq, op.op, _dumps(op.args), _dumps(op.result), _dumps(op.changes),
                    op.store_size, op.digest, op.timeline_len, op.at))

    # ------------------------------------------------------------------ reading
    _TASK_SELECT = ("SELECT t.id, t.created_at, t.spec, t.sources_digest, t.base_size, t.engine_version, "
                    "(SELECT COUNT(*) FROM operations o WHERE o.task_id=t.id), "
                    "(SELECT o.digest FROM operations o WHERE o.task_id=t.id ORDER BY o.seq DESC LIMIT 1), "
                    "(SELECT o.at FROM operations o WHERE o.task_id=t.id ORDER BY o.seq DESC LIMIT 1) "
                    "FROM tasks t")

    @staticmethod
    def _record(row) -> TaskRecord:
        """A task row; a spec that cannot be read gives ``spec=None`` and ``problem`` (the task is
        quarantined by the task manager; listing the others still works)."""
        problem = None
        try:
            spec = _loads(row[2], row[0], "spec")
            if not isinstance(spec, dict):
                raise CorruptRecord(row[0], f"task {row[0]}: the journal's spec is not a JSON object")
        except CorruptRecord as e:
            spec, problem = None, str(e)
        return TaskRecord(row[0], row[1], spec, row[3], row[4], row[5], row[6], row[7], row[8], problem)

    def tasks(self) -> list[TaskRecord]:
        with self._lock:
            try:
                rows = self._db.execute(self._TASK_SELECT + " ORDER BY t.created_at, t.id").fetchall()
            except sqlite3.Error as e:
                raise JournalError(f"{self.path}: cannot read the tasks: {e}") from e
        return [self._record(r) for r in rows]

    def task(self, task_id: str) -> TaskRecord | None:
        with self._lock:
            try:
                row = self._db.execute(self._TASK_SELECT + " WHERE t.id=?", (task_id,)).fetchone()
            except sqlite3.Error as e:
                raise JournalError(f"{self.path}: cannot read task {task_id}: {e}") from e
        return self._record(row) if row else None

    def operations(self, task_id: str, *, with_changes: bool = False) -> list[Operation]:
        """The task's operations in order (``changes`` only if asked: replay does not need them)."""
        cols = "changes" if with_changes else "'[]'"
        with self._lock:
            try:
                rows = self._db.execute(
                    f"SELECT task_id, seq, op, args, result, {cols}, store_size, digest, timeline_len, at "
                    "FROM operations WHERE task_id=? ORDER BY seq", (task_id,)).fetchall()
            except sqlite3.Error as e:
                raise JournalError(f"{self.path}: cannot read the operations of task {task_id}: {e}") from e
        out = []
        for r in rows:
            where = f"operation #{r[1]}"
            out.append(Operation(r[0], r[1], r[2], _loads(r[3], task_id, f"{where} args"),
                                 _loads(r[4], task_id, f"{where} result"), _loads(r[5], task_id, f"{where} changes"),
                                 r[6], r[7], r[8], r[9]))
        return out
