"""Hostile journals: a journal of two tasks, corrupted one way per case. Either the service refuses
to start (a JournalError naming the file and what to do; ``owlassembly serve`` exits 1 without a
traceback; the file is not modified), or it starts, the damaged task answers 409 (quarantined or
not resumable) on every request, the other task still serves, and requests to the damaged task
change nothing in the journal."""

from __future__ import annotations

import hashlib
import shutil
import sqlite3

import pytest
from hostile_support import _svc

from owlassembly.cli import main
from owlassembly.service.journal import Journal, JournalError


@pytest.fixture(scope="module")
def template(tmp_path_factory):
    d = tmp_path_factory.mktemp("journal-template")
    db = d / "j.sqlite3"
    s = _svc.ServerThread(_svc.create_app(db, _svc.TOKEN)).start()
    with s.client() as c:
        ids = [c.post("/tasks", json={"product": "car"}).json()["id"] for _ in range(2)]
        for tid in ids:
            a = c.post(f"/tasks/{tid}/next-action").json()["id"]
            c.post(f"/tasks/{tid}/report", json={"action_id": a, "success": True}).raise_for_status()
            c.post(f"/tasks/{tid}/next-action").raise_for_status()
    s.stop()
    return db, ids


def _copy(template, tmp_path):
    db, ids = template
    out = tmp_path / "j.sqlite3"
    shutil.copy(db, out)
    return out, ids


def _sql(db, *stmts, params=()):
    con = sqlite3.connect(db)
    with con:
        for st in stmts:
            con.execute(st, params) if "?" in st else con.execute(st)
    con.close()


def _rows(db):
    con = sqlite3.connect(db)
    try:
        return (con.execute("SELECT * FROM tasks ORDER BY id").fetchall(),
                con.execute("SELECT * FROM operations ORDER BY task_id, seq").fetchall())
    finally:
        con.close()


V = "?"   # the victim task's id in the statements below
#: name -> (statements on the victim, what the victim's 409 says)
SERVING = {
    "args-not-json": (["UPDATE operations SET args='{nope' WHERE task_id=? AND seq=2"], "quarantined"),
    "result-not-json": (["UPDATE operations SET result='' WHERE task_id=? AND seq=1"], "quarantined"),
    "args-a-list": (["UPDATE operations SET args='[1, 2]' WHERE task_id=? AND seq=2"], "quarantined"),
    "args-deep-json": (["UPDATE operations SET args='" + "[" * 50_000 + "]" * 50_000 + "' WHERE task_id=? AND seq=2"],
                       "quarantined"),
    "args-wrong-content": (["UPDATE operations SET args='{\"action_id\": 5, \"success\": \"x\"}' "
                            "WHERE task_id=? AND seq=2"], "cannot resume"),
    "args-huge-text": (["UPDATE operations SET args='{\"action_id\": \"" + "A" * 2_000_000 + "\", \"success\": true}' "
                        "WHERE task_id=? AND seq=2"], "cannot resume"),
    "result-nan": (["UPDATE operations SET result='{\"accepted\": NaN}' WHERE task_id=? AND seq=2"], "cannot resume"),
    "spec-not-json": (["UPDATE tasks SET spec='garbage' WHERE id=?"], "quarantined"),
    "spec-a-list": (["UPDATE tasks SET spec='[]' WHERE id=?"], "quarantined"),
    "spec-wrong-types": (["UPDATE tasks SET spec='{\"product\": 5, \"files\": 7}' WHERE id=?"], "quarantined"),
    "spec-max-retries-text": (["UPDATE tasks SET spec='{\"product\": \"car\", \"max_retries\": \"lots\"}' WHERE id=?"],
                              "quarantined"),
    "spec-unknown-product": (["UPDATE tasks SET spec='{\"product\": \"submarine\"}' WHERE id=?"], "cannot resume"),
    "spec-file-outside-roots": (["UPDATE tasks SET spec='{\"files\": [\"/etc/passwd\"], \"target\": \"x\"}' WHERE id=?"],
                                "outside the data roots"),
    "digest-changed": (["UPDATE operations SET digest='0000' WHERE task_id=? AND seq=2"], "digest"),
    "store-size-text": (["UPDATE operations SET store_size='abc' WHERE task_id=? AND seq=1"], "cannot resume"),
    "timeline-len-changed": (["UPDATE operations SET timeline_len=timeline_len+7 WHERE task_id=? AND seq=1"],
                             "timeline"),
    "operation-missing": (["DELETE FROM operations WHERE task_id=? AND seq=1"], "missing"),
    "create-missing": (["DELETE FROM operations WHERE task_id=? AND seq=0"], "no create operation"),
    "base-size-changed": (["UPDATE tasks SET base_size=base_size+1 WHERE id=?"], "triples"),
    "sources-digest-changed": (["UPDATE tasks SET sources_digest='x' WHERE id=?"], "changed since"),
}


#: the damages whose refusal replays the most: `make test-slow`
SLOW_SERVING = {"args-a-list", "args-huge-text", "args-wrong-content", "digest-changed", "result-nan",
                "spec-unknown-product", "store-size-text", "timeline-len-changed"}
assert set(SERVING) >= SLOW_SERVING


@pytest.mark.parametrize("case", [pytest.param(c, marks=pytest.mark.slow if c in SLOW_SERVING else ())
                                  for c in sorted(SERVING)])
def test_a_damaged_task_is_refused_and_the_other_serves(case, template, tmp_path):
    db, (victim, other) = _copy(template, tmp_path)
    stmts, says = SERVING[case]
    _sql(db, *stmts, params=(victim,))
    before = _rows(db)
    s = _svc.ServerThread(_svc.create_app(db, _svc.TOKEN)).start()
    try:
        with s.client() as c:
            listed = {t["id"]: t for t in c.get("/tasks").json()["tasks"]}
            assert set(listed) == {victim, other}
            for method, path in [("GET", f"/tasks/{victim}"), ("POST", f"/tasks/{victim}/next-action"),
                                 ("GET", f"/tasks/{victim}/plan"), ("GET", f"/tasks/{victim}/queries/parts")]:
                r = c.request(method, path)
                assert r.status_code == 409, (case, path, r.text[:300])
                assert says in r.json()["error"], (case, r.json()["error"][:300])
                assert "Traceback" not in r.text
            r = c.post(f"/tasks/{victim}/report", json={"action_id": "A2", "success": True})
            assert r.status_code == 409
            assert c.get(f"/tasks/{other}").status_code == 200
            assert c.post(f"/tasks/{other}/next-action").json()["id"] == "A2"   # the open action, again
            assert c.get("/health").status_code == 200
            listed = {t["id"]: t for t in c.get("/tasks").json()["tasks"]}
            if says == "quarantined":
                assert listed[victim]["quarantined"] is True
        assert _rows(db) == before
    finally:
        s.stop()


def _sha(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


#: name -> (how to damage the file, what the refusal says)
REFUSED = {
    "schema-version-text": (lambda db: _sql(db, "UPDATE meta SET value='abc' WHERE key='schema_version'"),
                            "is not a number"),
    "schema-version-future": (lambda db: _sql(db, "UPDATE meta SET value='99' WHERE key='schema_version'"),
                              "schema version 99"),
    "schema-version-missing": (lambda db: _sql(db, "DELETE FROM meta WHERE key='schema_version'"), "no schema_version"),
    "meta-dropped": (lambda db: _sql(db, "DROP TABLE meta"), "not an owlassembly journal"),
    "tasks-dropped": (lambda db: _sql(db, "DROP TABLE operations", "DROP TABLE tasks"), "not an owlassembly journal"),
    "emptied": (lambda db: _sql(db, "DELETE FROM operations", "DELETE FROM tasks"), "records 2 task(s) but holds 0"),
    "one-task-deleted": (lambda db: _sql(db, "DELETE FROM operations WHERE seq >= 0 AND task_id IN "
                                             "(SELECT id FROM tasks LIMIT 1)",
                                         "DELETE FROM tasks WHERE id IN (SELECT id FROM tasks LIMIT 1)"),
                         "records 2 task(s) but holds 1"),
    "task-count-edited": (lambda db: _sql(db, "UPDATE meta SET value='7' WHERE key='task_count'"), "records 7"),
    "zero-bytes": (lambda db: db.write_bytes(b""), "empty (zero bytes)"),
    "random-bytes": (lambda db: db.write_bytes(bytes(range(256)) * 64), "cannot open the journal"),
    "text-file": (lambda db: db.write_text("SQLite format 3? no, just text\n" * 100), "cannot open the journal"),
    "empty-sqlite": (lambda db: (db.unlink(), sqlite3.connect(db).close(), _sql(db, "CREATE TABLE x(a)")),
                     "not an owlassembly journal"),
}


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_a_damaged_journal_is_refused_at_start_and_left_alone(case, template, tmp_path, capsys):
    db, _ids = _copy(template, tmp_path)
    damage, says = REFUSED[case]
    damage(db)
    digest = _sha(db)
    with pytest.raises(JournalError) as info:
        Journal(db)
    assert says in str(info.value) and str(db) in str(info.value)
    assert main(["serve", "--db", str(db), "--token", "t"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: ") and says in err and "Traceback" not in err
    assert _sha(db) == digest                          # the refused file is not modified
    assert not (tmp_path / "j.sqlite3-wal").exists()


def test_init_accepts_an_emptied_journal(template, tmp_path):
    db, _ids = _copy(template, tmp_path)
    REFUSED["emptied"][0](db)
    Journal(db, init=True).close()
    assert Journal(db).tasks() == []
