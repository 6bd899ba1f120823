"""Group commit of the journal (issue 17): operations appended by several threads at once share one
transaction; each caller returns only once its operation is committed, and one that fails (a seq
out of order) fails alone."""

from __future__ import annotations

import sqlite3
import threading
import time

import pytest

from owlassembly.service.journal import Journal, JournalError, Operation, now


def _op(task: str, seq: int) -> Operation:
    return Operation(task, seq, "create" if seq == 0 else "next_action", {"n": seq}, {"ok": True},
                     [], 10, f"digest-{task}-{seq}", 1, now())


def test_concurrent_appends_share_a_commit_and_fail_alone(tmp_path):
    path = tmp_path / "j.db"
    j = Journal(path)
    tasks = [f"t{i}" for i in range(8)]
    for t in tasks:
        j.create_task(t, {"product": "car"}, "src", 10, "test", _op(t, 0))
    errors: dict[str, BaseException] = {}
    returned: list[str] = []

    def append(t: str, seq: int) -> None:
        try:
            j.append(_op(t, seq))
            returned.append(t)
        except BaseException as e:
            errors[t] = e

    commits = j.commits
    with j._lock:   # the writer is busy: every append queues behind it
        threads = [threading.Thread(target=append, args=(t, 5 if t == "t3" else 1)) for t in tasks]
        for th in threads:
            th.start()
        deadline = time.monotonic() + 30
        while len(j._queue) < len(tasks):
            assert time.monotonic() < deadline, "the appends did not queue"
            time.sleep(0.01)
        assert not returned   # nobody is answered before the commit
    for th in threads:
        th.join(30)
    assert j.commits == commits + 1          # one transaction (one sync) for the eight operations
    assert set(errors) == {"t3"} and isinstance(errors["t3"], JournalError)
    assert "expected operation #1, got #5" in str(errors["t3"])
    assert sorted(returned) == [t for t in tasks if t != "t3"]
    j.close()
    # durable: a new connection reads every committed operation, and none of the failed one
    j2 = Journal(path)
    for t in tasks:
        seqs = [o.seq for o in j2.operations(t)]
        assert seqs == ([0] if t == "t3" else [0, 1]), t
    assert j2.operations("t1")[1].digest == "digest-t1-1"
    j2.append(_op("t3", 1))   # the failed one left no trace
    assert [o.seq for o in j2.operations("t3")] == [0, 1]


def test_a_failing_commit_fails_its_callers_and_the_journal_goes_on(tmp_path, monkeypatch):
    j = Journal(tmp_path / "j.db")
    j.create_task("a", {"product": "car"}, "src", 10, "test", _op("a", 0))

    class Boom:
        def __init__(self, db):
            self.db = db

        def execute(self, sql, *args):
            if sql == "COMMIT":
                raise sqlite3.OperationalError("disk I/O error")
            return self.db.execute(sql, *args)

    real = j._db
    monkeypatch.setattr(j, "_db", Boom(real))
    with pytest.raises(JournalError, match="disk I/O error"):
        j.append(_op("a", 1))
    monkeypatch.setattr(j, "_db", real)
    assert not real.in_transaction   # rolled back: the journal goes on
    assert [o.seq for o in j.operations("a")] == [0]
    j.append(_op("a", 1))
    assert [o.seq for o in j.operations("a")] == [0, 1]
