"""Task templates (issue 17: service throughput): a task created again with the same spec and the
same file bytes starts from a copy of the first one's planned state. The copy must be the task a
fresh creation gives (same journal record, same answers to every operation, resumable by replay),
independent of the template and of other copies, and a changed file must not reuse it."""

from __future__ import annotations

import shutil
import threading
from pathlib import Path

import pytest

from owlassembly.service.journal import Journal
from owlassembly.service.tasks import TaskManager, belief_digest, service_policy

ROOT = Path(__file__).resolve().parents[2]


def _run(tm: TaskManager, tid: str, fail_every: int = 0) -> list:
    """Run a task to its end (every ``fail_every``-th report a grasp slip); the answers, without
    the operation counters."""
    out = []
    for k in range(200):
        a = tm.perform(tid, "next_action", {})
        out.append({x: v for x, v in a.items() if x != "operation"})
        if "id" not in a:
            break
        ok = not (fail_every and k % fail_every == fail_every - 1)
        r = tm.perform(tid, "report", {"action_id": a["id"], "success": ok,
                                      "details": {} if ok else {"reason": "grasp-slip"}})
        out.append({x: v for x, v in r.items() if x != "operation"})
    return out


def _create_record(tm: TaskManager, tid: str) -> tuple:
    op = tm.journal.operations(tid, with_changes=True)[0]
    return op.op, op.args, op.result, op.changes, op.store_size, op.digest, op.timeline_len


@pytest.mark.parametrize("product", ["car", "plane"])
def test_a_copied_task_is_the_task_a_fresh_creation_gives(tmp_path, product):
    fresh = TaskManager(Journal(tmp_path / "fresh.db"), templates=False)
    cached = TaskManager(Journal(tmp_path / "cached.db"))
    f = fresh.create({"product": product})
    first = cached.create({"product": product})
    second = cached.create({"product": product})
    assert cached.templates is not None and (cached.templates.hits, cached.templates.misses) == (1, 1)
    assert second.task is not first.task and second.task.kb is not first.task.kb
    assert second.task.kb.store is not first.task.kb.store
    # the TBox the copies share reads the planned task kept in the template, which nobody operates on
    (tpl,) = cached.templates._by_key.values()
    assert second.task.kb.tbox is first.task.kb.tbox is tpl.tbox
    assert tpl.tbox.store is not first.task.kb.store and tpl.tbox.store is not second.task.kb.store
    pristine = (len(tpl.tbox.store), tpl.tbox.store.version, len(tpl.tbox.terms))
    assert _create_record(cached, second.id) == _create_record(cached, first.id) == _create_record(fresh, f.id)
    assert second.digest == belief_digest(second.task.kb, second.base) == f.digest
    # every operation answers the same, failures included; the copies do not share beliefs
    expected = _run(fresh, f.id, fail_every=4)
    assert _run(cached, second.id, fail_every=4) == expected
    assert _run(cached, first.id, fail_every=4) == expected
    assert (len(tpl.tbox.store), tpl.tbox.store.version, len(tpl.tbox.terms)) == pristine
    third = cached.create({"product": product})
    assert _run(cached, third.id, fail_every=4) == expected
    assert cached.templates.hits == 2
    # a copied task resumes from the journal by replay (as every task: creation planned again)
    again = TaskManager(Journal(tmp_path / "cached.db"), templates=False).get(second.id)
    assert again.digest == second.digest and again.task.done()


def test_concurrent_creations_plan_once(tmp_path):
    tm = TaskManager(Journal(tmp_path / "j.db"))
    lives: list = []
    threads = [threading.Thread(target=lambda: lives.append(tm.create({"product": "car"}))) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(lives) == 4 and tm.templates is not None
    assert (tm.templates.hits, tm.templates.misses) == (3, 1)
    recs = [_create_record(tm, lv.id) for lv in lives]
    assert all(r == recs[0] for r in recs)


def test_a_changed_file_is_not_served_from_the_template(tmp_path):
    product = tmp_path / "table.yaml"
    shutil.copy(ROOT / "docs/examples/table.yaml", product)
    tm = TaskManager(Journal(tmp_path / "j.db"), policy=service_policy([str(tmp_path)]))
    spec = {"files": [str(product)], "target": "http://example.org/products/table#Table"}
    a = tm.create(spec)
    b = tm.create(spec)
    assert tm.templates is not None and (tm.templates.hits, tm.templates.misses) == (1, 1)
    assert a.task.plan.complete and b.task.plan.complete
    # the same path, other bytes (one bolt fewer): another key, planned anew, and incomplete
    shutil.copy(ROOT / "docs/examples/table_three_bolts.yaml", product)
    c = tm.create(spec)
    assert (tm.templates.hits, tm.templates.misses) == (1, 2)
    assert not c.task.plan.complete
    # back to the first bytes: the first template again
    shutil.copy(ROOT / "docs/examples/table.yaml", product)
    d = tm.create(spec)
    assert (tm.templates.hits, tm.templates.misses) == (2, 2) and d.task.plan.complete
    assert _create_record(tm, d.id) == _create_record(tm, a.id)


def test_other_specs_get_other_templates(tmp_path):
    tm = TaskManager(Journal(tmp_path / "j.db"))
    tm.create({"product": "car"})
    tm.create({"product": "car", "max_retries": 1})
    tm.create({"product": "plane"})
    assert tm.templates is not None and (tm.templates.hits, tm.templates.misses) == (0, 3)
    assert len(tm.templates) == 3
