"""Gaps that mutation testing found in the loop (issue 20): a part of an *established* assemblage
vanishes, and a service task is restarted after a strategy switch."""

from __future__ import annotations

from pathlib import Path

from owlassembly.loop import AssemblyTask, simulate
from owlassembly.models.sources import bundled_product


def _car_task():
    kb, target, strategy = bundled_product("car")
    return AssemblyTask(kb, target, strategy=strategy)


def test_vanished_part_of_an_established_assemblage_is_no_longer_established():
    """Paper §5.3: beliefs change, planning continues from them. The first action establishes an
    assemblage; then its mobile part vanishes. The assemblage is not established any more, is
    pending again, the message says so, and the task still finishes with the spare part."""
    t = _car_task()
    kb = t.kb
    t.perceive({"kind": "part-appeared", "part": "SpareAxle", "type": "car:Axle"})
    req = t.next_action()
    a, gone = req.action.assemblage, req.action.mobile
    assert t.report(req.id, True).message == f"{kb.name(a)} established"
    assert t.model.established(a) and a in t.established_order and a not in t.pending()

    res = t.perceive({"kind": "part-vanished", "part": kb.text(gone)})

    m = t.model
    assert res.accepted and res.replanned
    assert f"{kb.name(gone)} vanished" in res.message
    assert f"no longer established: {kb.name(a)}" in res.message
    assert not m.established(a)
    assert a in t.pending()
    assert a not in t.established_order
    assert gone not in m.parts(a)
    assert not t.done()
    # the assemblage is built again (with the part that took the vanished one's place)
    ok, lines = simulate(t, None, seed=0)
    assert ok, "\n".join(lines)
    assert t.model.established(a) and gone not in t.model.parts(a)


def test_vanished_part_of_a_later_established_assemblage_takes_it_apart_in_the_account():
    """The same for an assemblage deeper in the order: after two actions the fixed part of the
    second one vanishes; only the assemblages that used it stop being established."""
    t = _car_task()
    kb = t.kb
    t.perceive({"kind": "part-appeared", "part": "SpareWheel", "type": "car:Wheel"})
    first = t.next_action()
    t.report(first.id, True)
    second = t.next_action()
    t.report(second.id, True)
    a1, a2 = first.action.assemblage, second.action.assemblage
    wheel = next(p for p in t.model.parts(a2) if kb.name(p).startswith("Wheel_") and p not in t.model.parts(a1))
    res = t.perceive({"kind": "part-vanished", "part": kb.text(wheel)})
    m = t.model
    assert f"no longer established: {kb.name(a2)}" in res.message
    assert not m.established(a2) and a2 in t.pending()
    assert m.established(a1) and a1 in t.established_order   # it did not use the wheel
    assert kb.name(a1) not in res.message.split("no longer established: ", 1)[1].split(";")[0].split(", ")


# ====================================================================================== restart
STRATEGY_TTL = """\
@prefix oag: <http://owlassembly.org/ontology/agenda#> .
@prefix oa: <http://owlassembly.org/ontology/assembly#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix ex: <http://example.org/strategies#> .

ex:DepthFirst a oag:Strategy, owl:NamedIndividual ;
    oag:focus oag:Focus_needsAffordance, oag:Focus_usesConnection ;
    oag:selection oag:Selection_inhibition, oag:Selection_classify, oag:Selection_depth ;
    oag:specification oag:Specification_needsAffordance, oag:Specification_usesConnection ;
    oag:decomposable oa:usesConnection, oa:linksAssemblage, oa:usedByAssemblage, oa:neededByConnection .
"""
DEFAULT = "http://owlassembly.org/ontology/agenda#DefaultAssemblyStrategy"
OTHER = "http://example.org/strategies#DepthFirst"


def _manager(db: Path, root: Path):
    from owlassembly.service import Journal, TaskManager
    from owlassembly.service.tasks import service_policy
    return TaskManager(Journal(db), policy=service_policy([str(root)]))


def test_restart_after_a_strategy_switch_keeps_the_strategy(tmp_path):
    """A service task switches strategy mid-task (paper §5.2), runs on, and the service restarts:
    the replayed task has the same strategy, the same timeline and the same operation count, and
    its next action is the one the first process would have issued."""
    from owlassembly.models import ontology_catalog, ontology_path, product_path

    (tmp_path / "strategy.ttl").write_text(STRATEGY_TTL, encoding="utf-8")
    (tmp_path / "catalog.txt").write_text("".join(f"{k} {v}\n" for k, v in ontology_catalog().items()),
                                          encoding="utf-8")
    db = tmp_path / "tasks.sqlite3"
    m = _manager(db, tmp_path)
    live = m.create({"files": [str(product_path("car")), str(ontology_path("agenda")), str(tmp_path / "strategy.ttl")],
                     "catalog": str(tmp_path / "catalog.txt"),
                     "target": "http://owlassembly.org/products/car#ToyCar", "strategy": DEFAULT})
    tid = live.id
    assert live.task.strategy.name == "DefaultAssemblyStrategy"
    x = m.perform(tid, "next_action", {})
    m.perform(tid, "report", {"action_id": x["id"], "success": True})
    sw = m.perform(tid, "switch_strategy", {"iri": OTHER})
    assert sw["strategy"] == "DepthFirst" and sw["complete"]
    y = m.perform(tid, "next_action", {})
    m.perform(tid, "report", {"action_id": y["id"], "success": True})
    before = m.read(tid, lambda live: live.state())
    assert before["strategy"] == "DepthFirst"
    assert any(e["kind"] == "strategy" and "DepthFirst" in e["text"] for e in before["timeline"])
    # what the first process would issue next (asked of its memory only: nothing is journalled)
    ref = m.peek(tid).task.next_action()
    ref = (ref.id, m.peek(tid).kb.text(ref.action.assemblage))
    m.journal.close()

    m2 = _manager(db, tmp_path)
    after = m2.read(tid, lambda live: live.state())
    assert after["resumed"] is True
    assert after["strategy"] == "DepthFirst"
    assert after["operations"] == before["operations"] == 6   # create, next, report, switch, next, report
    assert after["timeline"] == before["timeline"]
    for k in ("digest", "store_size", "pending", "assemblages", "issued", "account"):
        assert after[k] == before[k], k
    assert m2.peek(tid).task.strategy.name == "DepthFirst"
    # the restarted task goes on under the switched strategy to the same next action
    nxt = m2.perform(tid, "next_action", {})
    assert (nxt["id"], nxt["assemblage"]) == ref
    m2.journal.close()

