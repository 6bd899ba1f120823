"""A perception that cannot change a complete plan leaves it as it is (issue 17: replanning
latency): a part that appears (a spare), or a part the plan does not use that vanishes, is entered
in the beliefs and the next action is the one before; a perception that touches the plan still
replans."""

from __future__ import annotations

import dataclasses

from owlassembly.loop import ActionRequest, AssemblyTask, simulate
from owlassembly.models.sources import bundled_product


def _task(product="plane"):
    kb, target, strategy = bundled_product(product)
    return AssemblyTask(kb, target, strategy=strategy)


def _action(t):
    """The next action designator, without its running number (each request counts up)."""
    req = t.next_action()
    assert isinstance(req, ActionRequest)
    return dataclasses.replace(req.action, index=0)


def test_a_spare_that_appears_and_vanishes_leaves_the_plan_alone():
    t = _task()
    before, first = t.plan, _action(t)
    replans = t.replans
    res = t.perceive({"kind": "part-appeared", "part": "SpareBolt", "type": "plane:Bolt"})
    assert res.accepted and not res.replanned and "the plan still holds" in res.message
    spare = t.kb.iri("plane:SpareBolt")
    assert t.kb.store.objects(spare, t.kb.RDF_TYPE) and res.changes
    assert t.plan is before and t.replans == replans and _action(t) == first
    res = t.perceive({"kind": "part-vanished", "part": "plane:SpareBolt"})
    assert res.accepted and not res.replanned and "the plan did not use it" in res.message
    assert not list(t.kb.store.match(spare, None, None))
    assert t.plan is before and t.replans == replans and _action(t) == first
    ok, lines = simulate(t, None, seed=0)
    assert ok, "\n".join(lines)


def test_a_used_part_that_vanishes_still_replans():
    t = _task()
    act = _action(t)
    t.perceive({"kind": "part-appeared", "part": "SpareBolt", "type": "plane:Bolt"})
    used = next(p for a in t.scope for p in t.model.parts(a) if t.kb.name(p).startswith("Bolt_"))
    res = t.perceive({"kind": "part-vanished", "part": t.kb.text(used)})
    assert res.replanned and "did not use" not in res.message
    parts = {p for a in t.scope for p in t.model.parts(a)}
    assert used not in parts and t.kb.iri("plane:SpareBolt") in parts
    assert act is not None
    ok, lines = simulate(t, None, seed=0)
    assert ok, "\n".join(lines)


def test_a_part_that_appears_while_the_plan_is_incomplete_replans():
    kb, target, strategy = bundled_product("plane")
    bolt = kb.iri("plane:Bolt_1")
    has_affordance = kb.iri("http://owlassembly.org/ontology/assembly#hasAffordance")
    for x in [bolt, *kb.store.objects(bolt, has_affordance)]:  # one bolt short, with its affordances
        for s, p, o in [*kb.store.match(x, None, None), *kb.store.match(None, None, x)]:
            kb.store.remove(s, p, o)
    t = AssemblyTask(kb, target, strategy=strategy)
    assert not t.plan.complete
    res = t.perceive({"kind": "part-appeared", "part": "NewBolt", "type": "plane:Bolt"})
    assert res.replanned and t.plan.complete
