"""The sub-assemblage look ahead (assembly/hosting.py): a decompose item that builds a required
sub-assemblage around a part from which it cannot be completed is a dead end found before the step
(issue 19: a stack of N identical blocks planned in one attempt, not two), and every plan that
completes in one attempt without it is step for step the same with it."""

from __future__ import annotations

import hashlib
import json
import random
import sys
import threading
from pathlib import Path

import pytest

from owlassembly.agenda.items import Item, ItemKind
from owlassembly.assembly import hosting as H
from owlassembly.assembly.actions import designators_json
from owlassembly.assembly.model import AssemblyModel
from owlassembly.assembly.planning import plan
from owlassembly.classexpr import Named, Some, inv
from owlassembly.kb import KnowledgeBase
from owlassembly.models import generate as G
from owlassembly.models.knowrob_wide import knowrob_wide, load_text
from owlassembly.models.sources import bundled_product, load_source
from owlassembly.reasoning import Reasoner
from owlassembly.validator import validate_final

REPO = Path(__file__).resolve().parents[2]
AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"


def _records(p) -> list:
    kb = p.kb
    return [(s.item, s.cause, s.outcome.value, s.note, [[kb.text(x) for x in t] for t in s.asserted],
             [[kb.text(x) for x in t] for t in s.retracted], [kb.text(x) for x in s.selection]) for s in p.steps]


def step_hash(p) -> str:
    """Every step's item, cause, outcome, note, asserted and retracted triples and selection."""
    return hashlib.sha256(json.dumps(_records(p), default=str).encode()).hexdigest()


@pytest.fixture
def without_look_ahead(monkeypatch):
    """Plan as before the look ahead: no decompose item is ever found a dead end."""
    def off():
        monkeypatch.setattr(H.SubassemblyHosting, "dead_end", lambda self, item: False)
    return off


def _deep(n: int):
    return G.to_knowledge_base(G.deep(n))


# ------------------------------------------------------------------------------ the deep stack
@pytest.mark.parametrize("n", [3, 10, 60])
def test_a_stack_of_identical_blocks_plans_in_one_attempt(n):
    kb, target, strategy = _deep(n)
    p = plan(kb, target, strategy=strategy)
    assert p.complete and p.timing["attempts"] == 1, p.verdict()
    assert len(p.steps) == 3 * n
    # the first sub-assemblage would have been built on the top block's free top; the look
    # ahead saw that its innermost sub-assemblage then finds no free bottom, once
    assert [(kb.name(s), kb.name(~q)) for s, q in p.planner.dead_ends] == [("Block_1_BlockTopF_1", "needsAffordance")]
    data = p.to_json()
    data["actions"] = designators_json(p)
    assert validate_final(p.kb, data).valid


def test_the_way_ruled_out_is_open_again_once_its_requirement_is_met(monkeypatch):
    """The top block's free top is a dead end for the sub-assemblage the target's connection
    links, not for anything else: once that requirement is met (the sub-assemblage built below),
    the way is allowed again."""
    allowed = []
    allow = Reasoner.allow

    def recording(self, s, p):
        allowed.append((self.kb.name(s), self.kb.name(~p)))
        allow(self, s, p)

    monkeypatch.setattr(Reasoner, "allow", recording)
    kb, target, strategy = _deep(6)
    p = plan(kb, target, strategy=strategy)
    assert p.complete and p.timing["attempts"] == 1
    assert allowed == [("Block_1_BlockTopF_1", "needsAffordance")]
    assert not p.planner._dead_open


def test_without_the_look_ahead_the_stack_needs_a_second_attempt(without_look_ahead):
    """What the look ahead saves: the first attempt walks up the stack and fails at its end."""
    without_look_ahead()
    kb, target, strategy = _deep(10)
    p = plan(kb, target, strategy=strategy)
    assert p.complete and p.timing["attempts"] == 2 and len(p.steps) == 30
    assert not p.planner.dead_ends


def test_the_one_attempt_builds_the_stack_down_to_the_base():
    """Each sub-assemblage takes the free bottom of the block below the one before: Block_k sits
    on Block_(k+1), and the last block on the base."""
    kb, target, strategy = _deep(4)
    p = plan(kb, target, strategy=strategy)
    m = p.model
    pairs = []
    for a in m.assemblages():
        c = m.connection(a)
        pairs.append(sorted(kb.name(x) for x in m.consumed(c)))
    assert sorted(pairs) == [
        ["Base_1_BaseM0ChainSocketF_1", "Block_4_BlockBottomM_1"],
        ["Block_1_BlockBottomM_1", "Block_2_BlockTopF_1"],
        ["Block_2_BlockBottomM_1", "Block_3_BlockTopF_1"],
        ["Block_3_BlockBottomM_1", "Block_4_BlockTopF_1"]]


# ------------------------------------------------------------------------------ the look ahead
def _item(kb, subject: str, x: str) -> Item:
    ns = "http://example.org/generated/Deep4#"
    m = AssemblyModel(kb, Reasoner(kb))
    return Item(1, ItemKind.DECOMPOSE, kb.iri(ns + subject), inv(m.needs), Some(inv(m.uses), Named(kb.iri(ns + x))),
                1, 1, None)


def _stack_with_top_connection(kb):
    """The belief state after the first attempt's second step: the target's connection consumes
    Block_1's bottom (Block_1 sits on a block not chosen yet)."""
    ns = "http://example.org/generated/Deep4#"
    r = Reasoner(kb)
    m = AssemblyModel(kb, r)
    st = kb.store
    with st.transaction():
        a, c = kb.terms.iri(ns + "M0Stack4_1"), kb.terms.iri(ns + "BlockOnBlock_2")
        st.add(a, kb.RDF_TYPE, kb.iri(ns + "M0Stack4"))
        st.add(c, kb.RDF_TYPE, kb.iri(ns + "BlockOnBlock"))
        st.add(a, m.uses, c)
        st.add(c, m.consumes, kb.iri(ns + "Block_1_BlockBottomM_1"))
    return H.SubassemblyHosting(m)


def test_a_sub_assemblage_on_the_top_block_is_a_dead_end_and_one_below_is_not():
    kb, _t, _s = _deep(4)
    h = _stack_with_top_connection(kb)
    assert h.enabled()
    assert h.dead_end(_item(kb, "Block_1_BlockTopF_1", "M0Stack3"))
    # a block with both affordances free can hold the sub-assemblage on its bottom or its top
    assert not h.dead_end(_item(kb, "Block_2_BlockBottomM_1", "M0Stack3"))
    assert not h.dead_end(_item(kb, "Block_2_BlockTopF_1", "M0Stack3"))
    # the innermost one, on the base's socket: nothing below it is required
    assert not h.dead_end(_item(kb, "Block_3_BlockBottomM_1", "M0Stack1"))
    assert h.dead == 1


def test_other_items_are_never_dead_ends():
    kb, _t, _s = _deep(4)
    h = _stack_with_top_connection(kb)
    ns = "http://example.org/generated/Deep4#"
    m = h.m
    top = kb.iri(ns + "Block_1_BlockTopF_1")
    x = Named(kb.iri(ns + "M0Stack3"))
    assert not h.dead_end(Item(1, ItemKind.DECOMPOSE, top, inv(m.uses), x, 1, 1, None))       # not needsAffordance⁻
    assert not h.dead_end(Item(1, ItemKind.DECOMPOSE, top, inv(m.needs), x, 1, 1, None))      # not usesConnection⁻ some X
    assert not h.dead_end(Item(1, ItemKind.DECOMPOSE, top, inv(m.needs),
                               Some(inv(m.uses), Named(kb.iri(ns + "Block"))), 1, 1, None))  # X not an assemblage


def test_a_missing_part_is_not_a_structural_dead_end():
    """Without a base in the scene no stack can be finished at all; the look ahead leaves that to
    the agenda, which names the missing part (a role no scene part affords is open). The top
    block stays a dead end: that one is structural, base or no base."""
    spec = G.deep(4)
    del spec["scene"]["parts"]["Base_1"]
    kb, _t, _s = G.to_knowledge_base(spec)
    h = _stack_with_top_connection(kb)
    assert not h.dead_end(_item(kb, "Block_2_BlockBottomM_1", "M0Stack3"))
    assert h.dead_end(_item(kb, "Block_1_BlockTopF_1", "M0Stack3"))


def test_an_assemblage_there_before_the_plan_counts_as_built():
    """Replanning (the executive after a fault) starts from assemblages already built: one the
    chain requires is taken as given, whatever its parts (optimistic: the look ahead then proves
    less, never more)."""
    kb, _t, _s = _deep(4)
    ns = "http://example.org/generated/Deep4#"
    m0 = AssemblyModel(kb, Reasoner(kb))
    with kb.store.transaction():
        a, c = kb.terms.iri(ns + "M0Stack1_9"), kb.terms.iri(ns + "BlockOnBase_9")
        kb.store.add(a, kb.RDF_TYPE, kb.iri(ns + "M0Stack1"))
        kb.store.add(c, kb.RDF_TYPE, kb.iri(ns + "BlockOnBase"))
        kb.store.add(a, m0.uses, c)
        kb.store.add(c, m0.consumes, kb.iri(ns + "Block_4_BlockBottomM_1"))
        kb.store.add(c, m0.consumes, kb.iri(ns + "Base_1_BaseM0ChainSocketF_1"))
    h = _stack_with_top_connection(kb)
    assert h._prior and not h.dead_end(_item(kb, "Block_1_BlockTopF_1", "M0Stack3"))


def test_a_told_links_assemblage_turns_the_look_ahead_off():
    kb, _t, _s = _deep(4)
    h = _stack_with_top_connection(kb)
    ns = "http://example.org/generated/Deep4#"
    with kb.store.transaction():
        kb.store.add(kb.iri(ns + "BlockOnBlock_2"), h.m.links, kb.iri(ns + "M0Stack4_1"))
    h2 = H.SubassemblyHosting(h.m)
    assert not h2.enabled()
    assert not h2.dead_end(_item(kb, "Block_1_BlockTopF_1", "M0Stack3"))


def test_a_connection_that_may_need_more_affordances_is_open():
    """Without ``needsAffordance only (…)`` a connection may need a third affordance, of a part
    that could hold the sub-assemblage: nothing is proven."""
    kb, _t, _s = _deep(4)
    h = _stack_with_top_connection(kb)
    ns = "http://example.org/generated/Deep4#"
    roles = h._roles([kb.iri(ns + "BlockOnBlock")])
    assert roles is not H._OPEN and len(roles) == 2
    assert h._roles([kb.iri(ns + "Block")]) is H._OPEN          # no consumed affordances at all


def test_forbidding_a_way_drops_what_was_derived_while_it_was_open():
    kb, _t, _s = _deep(3)
    r = Reasoner(kb)
    m = AssemblyModel(kb, r)
    ns = "http://example.org/generated/Deep3#"
    top = kb.iri(ns + "Block_1_BlockTopF_1")
    d = Some(inv(m.needs), Named(m.CONNECTION.id))
    assert r.specializable(top, d)
    r.forbid(top, inv(m.needs))
    assert not r.specializable(top, d) and (top, inv(m.needs)) in r.forbidden


# ------------------------------------------------------------------------------ nothing else changes
def _yaml(path: Path):
    loaded = load_source([path])
    target = loaded.kb.text(loaded.target) if isinstance(loaded.target, int) else loaded.target
    return loaded.kb, target, loaded.strategy


def _fast_products():
    yield "plane", lambda: bundled_product("plane")
    yield "car", lambda: bundled_product("car")
    for f in sorted((REPO / "docs" / "examples").glob("*.yaml")) + sorted((REPO / "tests" / "products").glob("*.yaml")):
        yield f"{f.parent.name}/{f.stem}", (lambda f=f: _yaml(f))
    for seed in range(0, 40, 4):
        yield f"random{seed}", (lambda seed=seed: G.to_knowledge_base(
            G.random_product(random.Random(seed), spares=seed % 3, decoys=seed % 2).spec))
    yield "wide10", lambda: G.to_knowledge_base(G.wide(10))


def _slow_products():
    for seed in range(40):
        if seed % 4:
            yield f"random{seed}", (lambda seed=seed: G.to_knowledge_base(
                G.random_product(random.Random(seed), spares=seed % 3, decoys=seed % 2).spec))
    for n in (5, 10, 20):
        yield f"mixed{n}", (lambda n=n: G.to_knowledge_base(G.mixed(n, random.Random(1))))


def _same_with_and_without(load, monkeypatch):
    """Plan with the look ahead and without it (two fresh loads): a plan found in one attempt
    without it is step for step the same; otherwise the look ahead costs no step, no attempt and
    no verdict."""
    kb, target, strategy = load()
    with_it = plan(kb, target, strategy=strategy)
    with monkeypatch.context() as mp:
        mp.setattr(H.SubassemblyHosting, "dead_end", lambda self, item: False)
        kb2, target2, strategy2 = load()
        without = plan(kb2, target2, strategy=strategy2)
    if without.timing["attempts"] == 1:
        assert step_hash(with_it) == step_hash(without)
        assert not with_it.planner.dead_ends
    assert with_it.complete == without.complete
    if without.complete:
        assert len(with_it.steps) <= len(without.steps)
        assert with_it.timing["attempts"] <= without.timing["attempts"]


@pytest.mark.parametrize("name,load", list(_fast_products()), ids=lambda x: x if isinstance(x, str) else "")
def test_plans_are_step_identical_with_the_look_ahead(name, load, monkeypatch):
    _same_with_and_without(load, monkeypatch)


@pytest.mark.slow
@pytest.mark.parametrize("name,load", list(_slow_products()), ids=lambda x: x if isinstance(x, str) else "")
def test_plans_are_step_identical_with_the_look_ahead_slow(name, load, monkeypatch):
    _same_with_and_without(load, monkeypatch)


@pytest.mark.slow
@pytest.mark.parametrize("n", [5, 20])
def test_the_knowrob_wide_product_is_step_identical(knowrob_dir, n, monkeypatch):
    def load():
        text, target, strategy = knowrob_wide(n)
        return load_text(text, f"knowrob_wide_{n}", knowrob=knowrob_dir), target, strategy
    _same_with_and_without(load, monkeypatch)


@pytest.mark.parametrize("seed,steps", [(1, 12), (23, 37), (38, 18)])
def test_random_products_that_needed_a_second_attempt_need_one(seed, steps):
    """Before the look ahead these took two attempts (random 23: 40 steps, its first attempt's
    dead end included in neither); now one, and no longer."""
    kb, target, strategy = G.to_knowledge_base(
        G.random_product(random.Random(seed), spares=seed % 3, decoys=seed % 2).spec)
    p = plan(kb, target, strategy=strategy)
    assert p.complete and p.timing["attempts"] == 1 and len(p.steps) == steps
    assert len(p.planner.dead_ends) == 1


@pytest.mark.parametrize("target,steps", [("bt:BattatPlaneBody", 41), ("bt:BattatPlaneBodyWithoutWindow", 31)])
def test_the_knowrob_plane_is_step_identical(knowrob_dir, target, steps, monkeypatch):
    def load():
        return KnowledgeBase.from_files([knowrob_dir / AIRPLANE], [str(knowrob_dir)]), target, None
    kb, _t, _s = load()
    p = plan(kb, target)
    assert p.complete and len(p.steps) == steps and p.timing["attempts"] == 1
    _same_with_and_without(load, monkeypatch)


def test_a_hub_part_is_not_walked_for_a_sub_assemblage_that_requires_nothing(monkeypatch):
    # a panel with N holes, one screw assemblage per hole, none of them requiring another: the
    # look ahead decides each item from the hole alone (walking the panel's N holes for each of
    # its N screws made planning N²)
    calls = {"walk": 0, "asked": 0}
    walk, ask = H.SubassemblyHosting._consumed_for_good, H.SubassemblyHosting.dead_end

    def counted_walk(self, aff):
        calls["walk"] += 1
        return walk(self, aff)

    def counted_ask(self, item):
        calls["asked"] += 1
        return ask(self, item)

    monkeypatch.setattr(H.SubassemblyHosting, "_consumed_for_good", counted_walk)
    monkeypatch.setattr(H.SubassemblyHosting, "dead_end", counted_ask)
    kb, target, strategy = G.to_knowledge_base(G.wide(40))
    p = plan(kb, target, strategy=strategy)
    assert p.complete and p.timing["attempts"] == 1
    assert calls["asked"] >= 39 and calls["walk"] == 0


def test_the_fresh_parts_of_a_role_are_the_full_scans(monkeypatch):
    # the index of the scene's affordance types only narrows where _matches is asked
    seen = []
    fresh = H.SubassemblyHosting._fresh_parts

    def checked(self, role):
        got = fresh(self, role)
        full: dict = {}
        for ms in self._scene_parts():
            for i, tok in enumerate(ms):
                if self._matches(tok, role):
                    full.setdefault(ms[:i] + ms[i + 1:], None)
        seen.append(role)
        assert got == list(full)
        return got

    monkeypatch.setattr(H.SubassemblyHosting, "_fresh_parts", checked)
    for seed in (3, 8):
        g = G.random_product(random.Random(seed), max_parts=40, min_parts=25)
        kb, target, strategy = G.to_knowledge_base(g.spec)
        plan(kb, target, strategy=strategy)
    kb, target, strategy = G.to_knowledge_base(G.deep(8))
    plan(kb, target, strategy=strategy)
    assert seen


def test_the_look_ahead_leaves_no_generator_suspended_inside_its_recursion():
    # the look ahead recurses once per level of a chain of sub-assemblages; CPython 3.11 closes a
    # generator left suspended (any()/all() that stop early, a for loop left by break) by raising
    # GeneratorExit in it, which walks the whole stack: N levels deep, N² for the chain (0.7 s of
    # one step at N = 5,000). No GeneratorExit is raised while two levels are on the stack.
    raised: list[str] = []

    def trace(frame, event, arg):
        if event == "exception" and arg[0] is GeneratorExit:
            f, levels = frame, 0
            while f is not None:
                levels += f.f_code.co_name == "_via"
                f = f.f_back
            if levels >= 2:
                raised.append(f"{frame.f_code.co_filename}:{frame.f_lineno}")
        return trace

    kb, target, strategy = G.to_knowledge_base(G.deep(12))
    old = sys.gettrace()
    sys.settrace(trace)
    threading.settrace(trace)  # the planner runs in a worker thread (deepstack)
    try:
        p = plan(kb, target, strategy=strategy)
    finally:
        sys.settrace(old)
        threading.settrace(None)  # type: ignore[arg-type]
    assert p.complete and p.timing["attempts"] == 1
    assert raised == []
