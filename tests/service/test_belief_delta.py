"""The belief digest a live task keeps from its operations' change logs (:class:`BeliefDelta`)
equals the digest computed from the whole store, after random operations (issue 17)."""

from __future__ import annotations

import random

import pytest

from owlassembly.errors import OwlAssemblyError
from owlassembly.kb import KnowledgeBase
from owlassembly.loop import AssemblyTask
from owlassembly.models.sources import bundled_product
from owlassembly.service.journal import Journal
from owlassembly.service.tasks import BeliefDelta, TaskManager, belief_digest


def _random_events(rnd: random.Random, live, k: int) -> dict:
    task = live.task
    kb, m = task.kb, task.model
    parts = sorted({kb.text(p) for a in task.scope for p in m.parts(a)})
    types = sorted({kb.text(t) for t in (task._type_id(kb.iri(p)) for p in parts) if t is not None})
    kind = rnd.choice(["part-appeared", "part-vanished", "pose-changed", "part-defective"])
    if kind == "part-appeared" and types:
        return {"kind": kind, "part": f"Spare{k}", "type": rnd.choice(types)}
    if parts:
        p = rnd.choice(parts)
        if kind == "pose-changed":
            return {"kind": kind, "part": p, "pose": {"translation": [rnd.random(), 0.0, 0.0]}}
        return {"kind": kind, "part": p} if kind == "part-vanished" else {"kind": kind, "part": p, "reason": "test"}
    return {"kind": "part-appeared", "part": f"Spare{k}", "type": "nowhere"}


@pytest.mark.parametrize(("product", "seed"), [pytest.param("plane", 1, marks=pytest.mark.slow), ("car", 2), pytest.param("car", 3, marks=pytest.mark.slow)])
def test_kept_digest_equals_the_full_digest_after_random_operations(tmp_path, product, seed):
    rnd = random.Random(seed)
    tm = TaskManager(Journal(tmp_path / "j.db"))
    live = tm.create({"product": product})
    kb = live.task.kb
    assert live.digest == belief_digest(kb, live.base)
    journalled = perceived = 0
    for k in range(30):
        op = rnd.choices(["cycle", "fail", "perceive"], weights=[6, 2, 3])[0]
        try:
            if op in ("cycle", "fail"):
                a = tm.perform(live.id, "next_action", {})
                if "id" in a:
                    details = {} if op == "cycle" else {"reason": rnd.choice(["grasp-slip", "blocked", "part-missing"])}
                    tm.perform(live.id, "report", {"action_id": a["id"], "success": op == "cycle", "details": details})
            else:
                tm.perform(live.id, "perceive", {"event": _random_events(rnd, live, k)})
                perceived += 1
        except OwlAssemblyError:
            pass   # rejected: nothing changed, nothing journalled
        assert live.digest == belief_digest(kb, live.base), f"after operation {k} ({op})"
        journalled = live.seq
    assert journalled > 5 and perceived > 3
    # the logs were enough: the store was never walked for this task (it is a copy of the task
    # template, whose delta was kept when the planned task was walked once, at creation)
    assert tm.templates is not None and live.beliefs.rebuilds == 0
    # a resumed task comes back with the same digest
    tm2 = TaskManager(Journal(tmp_path / "j.db"))
    again = tm2.get(live.id)
    assert again.digest == live.digest == again.beliefs.digest()


def test_delta_follows_the_log_and_rebuilds_when_the_log_is_incomplete():
    loaded = bundled_product("car")
    kb: KnowledgeBase = loaded.kb
    base = frozenset(kb.store.match())
    task = AssemblyTask(kb, loaded.target, strategy=loaded.strategy)   # outside any transaction
    d = BeliefDelta(kb, base)
    assert d.digest() == belief_digest(kb, base)
    rnd = random.Random(5)
    st = kb.store
    triples = sorted(st.match())
    ids = sorted({x for t in triples for x in t})
    outside = 0
    for i in range(200):
        v0 = st.version
        with st.transaction() as ch:
            for _ in range(rnd.randint(1, 6)):
                if rnd.random() < 0.5:
                    st.remove(*rnd.choice(triples))
                else:
                    st.add(rnd.choice(ids), rnd.choice(ids), rnd.choice(ids))
            if rnd.random() < 0.2:   # an inner transaction taken back
                try:
                    with st.transaction():
                        st.add(*rnd.choice(triples))
                        st.remove(*rnd.choice(triples))
                        raise RuntimeError
                except RuntimeError:
                    pass
        d.update(ch, v0)
        if rnd.random() < 0.1:   # a change outside any transaction: in no log
            outside += st.remove(*rnd.choice(triples))
        assert d.digest() == belief_digest(kb, base), i
        triples = sorted(st.match()) if i % 20 == 0 else triples
    assert outside > 3 and d.rebuilds == 1 + outside   # walked again after each change outside
    assert task.plan.complete
