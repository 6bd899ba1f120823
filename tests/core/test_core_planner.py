"""The planning loop (paper §5.3) on a tiny block stack written in the test: agenda items are
selected by the strategy's criteria, decomposed, integrated and specified until the target
assemblage and everything it requires are fully specified. Each plan takes a few milliseconds.
Part of the fast test set of ``make mutate``.

The stack (tests/core/test_core_model.py): a ``Two`` puts one block on another, a ``Three`` puts a
block on the top block of a ``Two``, a ``Four`` one on a ``Three``; a fixed plate offers a top."""

from __future__ import annotations

import dataclasses

import pytest

from owlassembly.agenda import (
    SPECIFICATION_METHODS,
    Criterion,
    CriterionKind,
    Defer,
    ItemKind,
    Pattern,
    Pick,
    Restrict,
    load_owlassembly_strategy,
    register_specification_method,
)
from owlassembly.agenda.planner import Outcome, PlannerOptions
from owlassembly.assembly.actions import designators_json
from owlassembly.assembly.planning import PlanStatus, plan
from owlassembly.classexpr import Named
from owlassembly.errors import PlanningError
from owlassembly.models import ontology_catalog
from owlassembly.validator import validate_final

from .test_core_model import OA_NS, TBOX, _block, _on

_HEAD = TBOX.replace("owl:imports <http://owlassembly.org/ontology/assembly> .",
                    "owl:imports <http://owlassembly.org/ontology/assembly>, <http://owlassembly.org/ontology/agenda> .")
# the model tests' affordance of no part is left out: a Top to integrate that joins nothing
HEAD = "\n".join(line for line in _HEAD.splitlines() if not line.startswith("ex:loose_aff")) + "\n"
NO_PLATE = "\n".join(line for line in HEAD.splitlines() if not line.startswith(("ex:plate", "ex:Plate"))) + "\n"


def blocks(n: int) -> str:
    return "".join(_block(k) for k in range(n))


@pytest.fixture
def kb_of(small_kb):
    def make(extra: str, base: str = HEAD):
        return small_kb(base + extra, catalog=ontology_catalog())
    return make


def _structure(p) -> list[tuple[str, str, list[str], list[str]]]:
    """(assemblage, its class, the affordances its connection consumes, its sub-assemblages) for
    the root and every assemblage it requires."""
    kb, m = p.kb, p.model
    out = []
    for a in m.closure(p.root):
        c = m.connection(a)
        cls = [kb.name(t.id) for t in m.r.most_specific_types(a)]
        out.append((kb.name(a), ",".join(cls), sorted(kb.name(x) for x in m.consumed(c)),
                    [kb.name(b) for b in m.subassemblages(a)]))
    return out


def _sound(p) -> None:
    """What every complete plan of the stack must be: the root and all it requires specified, no
    affordance consumed twice, every connection joining two distinct parts."""
    m = p.model
    assert p.complete and m.specified(p.root)
    used: list[int] = []
    for a in m.closure(p.root):
        c = m.connection(a)
        used.extend(m.consumed(c))
        assert len(m.parts(a)) == 2
    assert len(used) == len(set(used)), "an affordance consumed twice"


# ------------------------------------------------------------------------------------ complete
def test_a_three_block_stack_is_planned(kb_of):
    kb = kb_of(blocks(3), base=NO_PLATE)
    p = plan(kb, "ex:Three")
    assert p.status is PlanStatus.COMPLETE and p.complete and not p.reused and not p.step_limit
    _sound(p)
    # the Three's restrictions are read in the defined order of the load (ontology/order.py):
    # hasAtomicPart exactly 2 Block decides first, through the connection's range
    assert [(s.kind, s.item.split(" −")[0]) for s in p.steps] == [
        (ItemKind.DECOMPOSE, "decompose Three_1"), (ItemKind.CLASSIFY, "classify AssemblyConnection_2 OnBlock"),
        (ItemKind.INTEGRATE, "integrate AssemblyConnection_2"), (ItemKind.DECOMPOSE, "decompose b0_top"),
        (ItemKind.DECOMPOSE, "decompose OnBlock_3"), (ItemKind.INTEGRATE, "integrate AssemblyConnection_2"),
        (ItemKind.INTEGRATE, "integrate OnBlock_3")]
    assert all(s.outcome is Outcome.STEP for s in p.steps)
    assert [s.index for s in p.steps] == [1, 2, 3, 4, 5, 6, 7]
    # b0 on b1 (the Three), b2 on b0 (its Two)
    assert _structure(p) == [("Three_1", "Three", ["b0_bottom", "b1_top"], ["Two_4"]),
                             ("Two_4", "Two", ["b0_top", "b2_bottom"], [])]
    assert sorted(kb.name(x) for x in p.model.all_parts(p.root)) == ["b0", "b1", "b2"]
    assert p.steps[0].item == "decompose Three_1 −usesConnection→ needsAffordance min 2 (hasAffordance⁻ some Block)"
    assert p.steps[0].cause == "Three_1 ⊑ hasAtomicPart exactly 2 Block"
    assert p.steps[1].cause == "Three_1 ⊑ usesConnection exactly 1 (OnBlock and (linksAssemblage some Two))"
    assert p.verdict().startswith("complete: Three_1 (Three) is fully specified after 7 steps")


def test_every_step_asserts_what_it_decided(kb_of):
    kb = kb_of(blocks(3), base=NO_PLATE)
    p = plan(kb, "ex:Three")
    st = kb.store
    for s in p.steps:
        assert s.asserted and all(tuple(t) in st for t in s.asserted) and s.retracted == ()
        assert s.selection
    consumes = kb.iri(OA_NS + "consumesAffordance")
    integrated = [s for s in p.steps if s.kind is ItemKind.INTEGRATE]
    assert all(t[1] == consumes for s in integrated for t in s.asserted)
    assert p.transactions >= len(p.steps)
    assert len(p.created) == 4      # the root, its connection, the sub-assemblage and its connection


@pytest.mark.xfail(strict=True, reason="planner gap (issue 20 report): no attempt finds the four-block stack; "
                   "the Three's connection is created as a plain AssemblyConnection that needs b0's affordance "
                   "and consumes nothing. The verdict is honest since the model counts assemblages linked "
                   "through needed affordances (INCOMPLETE, see the next test and test_core_model.py)")
def test_a_four_block_stack_needs_four_blocks(kb_of):
    p = plan(kb_of(blocks(4), base=NO_PLATE), "ex:Four")
    m = p.model
    linked = [b for b in m.r.values(m.connection(p.root), m.links) if b != p.root]
    assert all(not m.underspecified(b) for b in linked) or not p.complete
    _sound(p)
    assert [c for _a, c, _x, _s in _structure(p)] == ["Four", "Three", "Two"]


def test_a_four_block_stack_is_complete_only_when_the_validator_agrees(kb_of):
    """Whatever the planner finds for the four-block stack (see the xfail above), its verdict is
    the independent validator's."""
    p = plan(kb_of(blocks(4), base=NO_PLATE), "ex:Four")
    m = p.model
    data = p.to_json()
    data["actions"] = designators_json(p)
    report = validate_final(p.kb, data)
    assert report.valid, report.lines()
    if p.complete:
        linked = [b for b in m.r.values(m.connection(p.root), m.links) if b != p.root]
        assert all(not m.underspecified(b) for b in linked)


def test_a_three_needs_three_blocks(kb_of):
    short = plan(kb_of(blocks(2), base=NO_PLATE), "ex:Three")
    assert not short.complete and short.status is not PlanStatus.COMPLETE
    assert short.verdict().startswith("INCOMPLETE: Three_1 (Three) is not fully specified")


def test_too_few_parts_is_incomplete_with_the_reason(kb_of):
    p = plan(kb_of(blocks(1), base=NO_PLATE), "ex:Two")
    assert not p.complete and p.unsatisfied
    assert any(s.outcome is Outcome.NO_VALUE for s in p.steps)
    assert "INCOMPLETE" in p.verdict()


def test_the_step_limit_is_reported(kb_of):
    p = plan(kb_of(blocks(3), base=NO_PLATE), "ex:Three", max_steps=3)
    assert p.status is PlanStatus.STEP_LIMIT and p.step_limit and not p.complete and len(p.steps) == 3
    assert "step limit of 3 steps reached" in p.verdict()


# -------------------------------------------------------------------------------- existing ones
def test_an_established_assemblage_is_reused(kb_of):
    kb = kb_of(blocks(2) + _on("A1", "Two", "C1", 1, 0) + "ex:A1 oa:assemblageEstablished true .\n", base=NO_PLATE)
    p = plan(kb, "ex:Two")
    assert p.reused and p.status is PlanStatus.REUSED and kb.name(p.root) == "A1" and p.steps == []
    p = plan(kb, "ex:Two", planner_options=PlannerOptions(reuse_existing=False))
    assert not p.reused


def test_planning_from_a_given_root(kb_of):
    kb = kb_of(blocks(3) + "ex:R a ex:Three, owl:NamedIndividual .\n", base=NO_PLATE)
    p = plan(kb, "ex:Three", root="ex:R")
    _sound(p)
    assert kb.name(p.root) == "R"


# ------------------------------------------------------------------------------------ strategy
def default_of(kb_of):
    return plan(kb_of(blocks(3), base=NO_PLATE), "ex:Three")


def _head(p, n=3):
    return [(x.kind, x.item.split(" −")[0]) for x in p.steps[:n]]


def test_the_selection_criteria_decide_the_order(kb_of):
    """The default strategy decomposes the sub-assemblage's connection fourth (pattern criteria);
    with depth first, the deeper item (the Three's connection's top) comes first."""
    kb = kb_of(blocks(3), base=NO_PLATE)
    s = load_owlassembly_strategy(kb)
    default = plan(kb, "ex:Three", strategy=s)
    assert _head(default, 4)[3] == (ItemKind.DECOMPOSE, "decompose b0_top")
    deep = dataclasses.replace(s, selection=(Criterion(CriterionKind.DEPTH, 500), *s.selection))
    p = plan(kb_of(blocks(3), base=NO_PLATE), "ex:Three", strategy=deep)
    assert _head(p, 4)[3] == (ItemKind.INTEGRATE, "integrate AssemblyConnection_2")
    assert p.steps[3].item == "integrate AssemblyConnection_2 −consumesAffordance→ Top"


def test_a_custom_criterion_is_applied(kb_of):
    kb = kb_of(blocks(3), base=NO_PLATE)
    s = load_owlassembly_strategy(kb)
    seen = []

    def integrate_first(planner, item):
        seen.append(item.serial)
        return 1 if item.kind is ItemKind.INTEGRATE else 0
    strat = dataclasses.replace(s, selection=(Criterion(CriterionKind.CUSTOM, 100, func=integrate_first), *s.selection))
    p = plan(kb, "ex:Three", strategy=strat)
    assert seen
    # the connection's integrate item goes before the classification the default takes second
    assert _head(default_of(kb_of), 2)[1][0] is ItemKind.CLASSIFY
    assert _head(p, 2)[1] == (ItemKind.INTEGRATE, "integrate AssemblyConnection_2")
    assert p.steps[1].item == "integrate AssemblyConnection_2 −needsAffordance→ hasAffordance⁻ some Block ×2"


def _with_method(kb, name):
    s = load_owlassembly_strategy(kb)
    integrate = Pattern("integrate-any", (ItemKind.INTEGRATE,), prop=kb.iri(OA_NS + "needsAffordance"))
    return dataclasses.replace(s, perform=(*s.perform, (integrate, name)))


@pytest.fixture
def method():
    """``method(name, fn)`` registers a specification method for the test."""
    names = []

    def register(name, fn):
        names.append(name)
        register_specification_method(name, fn)
    yield register
    for name in names:
        SPECIFICATION_METHODS.pop(name, None)


def test_a_specification_method_may_pick_the_value(kb_of, method):
    kb = kb_of(blocks(4), base=NO_PLATE)
    b3_bottom = kb.iri("ex:b3_bottom")
    calls = []

    def pick_b3(planner, item, prop, domain, taken):
        calls.append(item.serial)
        if b3_bottom not in taken and planner.r.is_instance(b3_bottom, domain):
            return Pick(b3_bottom)
        return None
    method("test_core_pick", pick_b3)
    p = plan(kb, "ex:Three", strategy=_with_method(kb, "test_core_pick"))
    _sound(p)
    assert calls and "b3" in {kb.name(x) for x in p.model.all_parts(p.root)}
    default = plan(kb_of(blocks(4), base=NO_PLATE), "ex:Three")
    assert "b3" not in {kb.name(x) for x in default.model.all_parts(default.root)}


def test_a_specification_method_may_defer_an_item(kb_of, method):
    kb = kb_of(blocks(3), base=NO_PLATE)
    deferred = []

    def defer_once(planner, item, prop, domain, taken):
        if not deferred:
            deferred.append(item.serial)
            return Defer("not reachable yet")
        return None
    method("test_core_defer", defer_once)
    p = plan(kb, "ex:Three", strategy=_with_method(kb, "test_core_defer"))
    assert deferred
    assert [x.outcome for x in p.steps].count(Outcome.DEFERRED) == 1
    assert "deferred: not reachable yet" in [x.note for x in p.steps]


def test_a_specification_method_may_restrict_the_domain(kb_of, method):
    kb = kb_of(blocks(3), base=NO_PLATE)
    seen = []

    def restrict(planner, item, prop, domain, taken):
        seen.append(domain)
        return Restrict(domain) if type(domain) is Named else None
    method("test_core_restrict", restrict)
    p = plan(kb, "ex:Three", strategy=_with_method(kb, "test_core_restrict"))
    _sound(p)
    assert seen


def test_an_unknown_specification_method_is_a_clear_error(kb_of):
    kb = kb_of(blocks(3), base=NO_PLATE)
    with pytest.raises(PlanningError, match=r"^unknown specification method 'NoSuch'"):
        plan(kb, "ex:Three", strategy=_with_method(kb, "NoSuch"))


def test_plans_are_deterministic(kb_of):
    a = plan(kb_of(blocks(4), base=NO_PLATE), "ex:Four")
    b = plan(kb_of(blocks(4), base=NO_PLATE), "ex:Four")
    assert [(s.item, s.cause, s.asserted) for s in a.steps] == [(s.item, s.cause, s.asserted) for s in b.steps]
