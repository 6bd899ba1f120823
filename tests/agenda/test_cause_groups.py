"""The planner files the open items of one cause by their subject's asserted types (issue 19: a
step's cost must not grow with the number of same-cause items, e.g. a panel's N holes). The filing
is kept up to date incrementally; these tests check it against a fresh filing after every step,
through steps that change a group subject's types and changes made outside a step, and that
plans do not depend on it."""

from __future__ import annotations

import random

import pytest

from owlassembly.agenda import planner as P
from owlassembly.assembly.planning import plan
from owlassembly.models import generate as G
from owlassembly.models.generate import random_product, to_knowledge_base


def _fresh(planner: P.Planner, gkey) -> dict:
    types = planner.r.types
    out: dict = {}
    for it in planner._by_cause.get(gkey, {}).values():
        out.setdefault(types(it.subject), set()).add(it.serial)
    return out


def _check_filing(planner: P.Planner) -> int:
    """Every filed group equals a fresh filing (when the filing is current); returns how many
    groups were checked."""
    st = planner.kb.store
    if planner._buckets_at != (st.version, st.epoch):
        return 0  # stale filings are dropped at their next use
    n = 0
    for gkey, b in planner._buckets.items():
        filed = {t: set(items) for t, items in b.by_types.items()}
        assert filed == _fresh(planner, gkey), f"group {gkey} filed wrongly"
        assert {s for items in filed.values() for s in items} == set(b.where)
        for t, items in b.by_types.items():
            for serial, it in items.items():
                assert planner._by_cause[gkey][serial] is it, "a filed item is not the group's version"
                assert b.where[serial] == t
        n += 1
    return n


@pytest.fixture
def checked(monkeypatch):
    """Check the filing after every planner step; yields the number of groups checked."""
    seen = {"groups": 0}
    step = P.Planner.step

    def checked_step(self):
        out = step(self)
        seen["groups"] += _check_filing(self)
        return out

    monkeypatch.setattr(P.Planner, "step", checked_step)
    return seen


def _products():
    yield "wide", G.wide(12)
    yield "deep", G.deep(6)
    for seed in range(8):
        yield f"random{seed}", random_product(random.Random(seed), spares=seed % 3, decoys=seed % 2).spec


@pytest.mark.parametrize("name,spec", list(_products()), ids=lambda x: x if isinstance(x, str) else "")
def test_the_filing_matches_a_fresh_one_after_every_step(checked, name, spec):
    kb, target, strategy = to_knowledge_base(spec)
    p = plan(kb, target, strategy=strategy)
    assert p.steps
    if name == "wide":
        assert checked["groups"] > 0  # the 11 holes' items of the target's cause form a group


def test_a_step_that_retypes_a_group_subject_refiles_its_items(checked, monkeypatch):
    """A step whose changes add an rdf:type to the subject of a filed item (a classify step on a
    hole, say) moves that item to its new types."""
    refiled = {"n": 0}
    put = P._Buckets.put

    def counting_put(self, item, types):
        old = self.where.get(item.serial)
        if old is not None and old != types:
            refiled["n"] += 1
        put(self, item, types)

    monkeypatch.setattr(P._Buckets, "put", counting_put)
    specify_one = P.Planner._specify_one

    def retyping_specify_one(self, item, p, dom, taken):
        out = specify_one(self, item, p, dom, taken)
        # inside the step's transaction: give one filed subject one more asserted type
        for b in self._buckets.values():
            for types, items in b.by_types.items():
                for it in items.values():
                    extra = next((c for c in sorted(self.tb.named_classes)
                                  if self.tb.expr(c) not in types and c != self.tb.THING_ID), None)
                    if extra is not None and extra not in self.kb.store.objects(it.subject, self.RDF_TYPE):
                        self.kb.store.add(it.subject, self.RDF_TYPE, extra)
                        return out
        return out

    monkeypatch.setattr(P.Planner, "_specify_one", retyping_specify_one)
    kb, target, strategy = to_knowledge_base(G.wide(6))
    plan(kb, target, strategy=strategy)
    assert refiled["n"] > 0
    assert checked["groups"] > 0


def test_a_change_outside_a_step_drops_the_filing():
    kb, target, strategy = to_knowledge_base(G.wide(5))
    p = plan(kb, target, strategy=strategy)
    planner = p.planner
    st = kb.store
    assert planner._buckets_at == (st.version, st.epoch)
    planner._buckets[("stale",)] = P._Buckets()
    with st.transaction():
        st.add(p.root, kb.RDF_TYPE, kb.tbox.THING_ID)
    planner._group_buckets(("probe",), {})
    assert ("stale",) not in planner._buckets and ("probe",) in planner._buckets
    assert planner._buckets_at == (st.version, st.epoch)


@pytest.mark.parametrize("seed", range(6))
def test_plans_do_not_depend_on_the_filing(monkeypatch, seed):
    """The same plan when every group is filed afresh at every use."""
    spec = random_product(random.Random(100 + seed), spares=1, decoys=1, max_parts=14).spec

    def steps_of():
        kb, target, strategy = to_knowledge_base(spec)
        p = plan(kb, target, strategy=strategy)
        return [(s.item, s.cause, s.outcome, s.note) for s in p.steps], p.status

    incremental = steps_of()
    group_buckets = P.Planner._group_buckets

    def afresh(self, gkey, group):
        self._buckets.pop(gkey, None)
        return group_buckets(self, gkey, group)

    monkeypatch.setattr(P.Planner, "_group_buckets", afresh)
    assert steps_of() == incremental
