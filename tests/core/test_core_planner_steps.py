"""The planning loop's steps record by record (paper §5.3): every field of every step — kind,
outcome, subject, property, domain, what it asserted and retracted, the values it selected, its
note — of plans of the tiny block stack (tests/core/test_core_planner.py), including the steps that
find no value, the give-up, values detached from connections outside the focus, and the planner's
later-attempt variant (integrate items first). Each plan takes milliseconds. Part of the fast test
set of ``make mutate``."""

from __future__ import annotations

import dataclasses

import pytest

from owlassembly.agenda import Criterion, CriterionKind, ItemKind, load_owlassembly_strategy
from owlassembly.agenda.planner import Outcome, Planner
from owlassembly.assembly.model import AssemblyModel
from owlassembly.assembly.planning import PlanStatus, plan
from owlassembly.classexpr import Named
from owlassembly.models import ontology_catalog
from owlassembly.reasoning.core import Reasoner
from owlassembly.reasoning.explain import Individual, Individuals
from owlassembly.reasoning.notation import expr_str

from .test_core_model import OA_NS
from .test_core_planner import NO_PLATE, blocks


@pytest.fixture
def kb_of(small_kb):
    def make(extra: str, base: str = NO_PLATE):
        return small_kb(base + extra, catalog=ontology_catalog())
    return make


def _prop(kb, p: int) -> str:
    return kb.name(p) if p >= 0 else kb.name(~p) + "⁻"


def _dom(kb, d) -> str:
    if type(d) is Individual:
        return kb.name(d.id)
    if type(d) is Individuals:
        return "{" + ", ".join(kb.name(i) for i in d.ids) + "}"
    return expr_str(kb, d)


def trace(kb, steps) -> list[tuple]:
    """Every field of every step, with names for ids."""
    return [(s.index, s.kind.name, s.outcome.name, kb.name(s.subject), _prop(kb, s.prop), _dom(kb, s.domain),
             [" ".join(kb.name(x) for x in t) for t in s.asserted],
             [" ".join(kb.name(x) for x in t) for t in s.retracted],
             [kb.name(x) for x in s.selection], s.note) for s in steps]


CONN2 = ["AssemblyConnection_2 type AssemblyConnection", "Three_1 usesConnection AssemblyConnection_2"]
USES = "needsAffordance min 2 (hasAffordance⁻ some Block)"

THREE = [
    (1, "DECOMPOSE", "STEP", "Three_1", "usesConnection", USES, CONN2, [], ["AssemblyConnection_2"], ""),
    (2, "CLASSIFY", "STEP", "AssemblyConnection_2", "type", "OnBlock", ["AssemblyConnection_2 type OnBlock"], [],
     ["OnBlock"], ""),
    (3, "INTEGRATE", "STEP", "AssemblyConnection_2", "consumesAffordance", "Bottom",
     ["AssemblyConnection_2 consumesAffordance b0_bottom"], [], ["b0_bottom"], ""),
    (4, "DECOMPOSE", "STEP", "b0_top", "needsAffordance⁻", "usesConnection⁻ some Two",
     ["OnBlock_3 type OnBlock", "OnBlock_3 consumesAffordance b0_top"], [], ["OnBlock_3"], ""),
    (5, "DECOMPOSE", "STEP", "OnBlock_3", "usesConnection⁻", "Two", ["Two_4 type Two", "Two_4 usesConnection OnBlock_3"],
     [], ["Two_4"], ""),
    (6, "INTEGRATE", "STEP", "AssemblyConnection_2", "consumesAffordance", "Top",
     ["AssemblyConnection_2 consumesAffordance b1_top"], [], ["b1_top"], ""),
    (7, "INTEGRATE", "STEP", "OnBlock_3", "consumesAffordance", "Bottom", ["OnBlock_3 consumesAffordance b2_bottom"],
     [], ["b2_bottom"], ""),
]


def test_every_field_of_every_step_of_the_three_block_plan(kb_of):
    kb = kb_of(blocks(3))
    p = plan(kb, "ex:Three")
    assert p.status is PlanStatus.COMPLETE
    assert trace(kb, p.steps) == THREE
    assert [kb.name(x) for x in p.created] == ["Three_1", "AssemblyConnection_2", "OnBlock_3", "Two_4"]
    pl = p.planner
    assert not pl.agenda and pl.gave_up is None and pl.gave_up_item is None and not pl.failing
    # the individuals the plan visited: the root, the values it created or chose
    assert {"Three_1", "AssemblyConnection_2", "OnBlock_3", "Two_4", "b0_bottom", "b1_top", "b2_bottom"} <= \
        {kb.name(x) for x in pl.touched}


NO_TOP = "giving up on `integrate OnBlock_2 −consumesAffordance→ Top`: no free Top is present " \
         "(every candidate is missing, used elsewhere or inconsistent)"


def test_a_requirement_no_value_meets_is_tried_once_more_then_given_up(kb_of):
    """One block for a Two: the connection gets its bottom, finds no free top (no value, no
    candidate to detach), is tried again after the other item and then given up."""
    kb = kb_of(blocks(1))
    p = plan(kb, "ex:Two")
    start = [
        (1, "DECOMPOSE", "STEP", "Two_1", "usesConnection", USES,
         ["OnBlock_2 type OnBlock", "Two_1 usesConnection OnBlock_2"], [], ["OnBlock_2"], ""),
        (2, "INTEGRATE", "STEP", "OnBlock_2", "consumesAffordance", "Bottom",
         ["OnBlock_2 consumesAffordance b0_bottom"], [], ["b0_bottom"], ""),
        (3, "INTEGRATE", "NO_VALUE", "OnBlock_2", "consumesAffordance", "Top", [], [], [],
         "no consistent value; no candidate value"),
        (4, "INTEGRATE", "NO_VALUE", "OnBlock_2", "needsAffordance", "hasAffordance⁻ some Block", [], [], [],
         "no consistent value; no candidate value"),
        (5, "INTEGRATE", "NO_VALUE", "OnBlock_2", "consumesAffordance", "Top", [], [], [], NO_TOP),
    ]
    assert trace(kb, p.steps) == start
    assert [s.item for s in p.steps] == [
        "decompose Two_1 −usesConnection→ needsAffordance min 2 (hasAffordance⁻ some Block)",
        "integrate OnBlock_2 −consumesAffordance→ Bottom", "integrate OnBlock_2 −consumesAffordance→ Top",
        "integrate OnBlock_2 −needsAffordance→ hasAffordance⁻ some Block",
        "integrate OnBlock_2 −consumesAffordance→ Top"]
    assert p.status is PlanStatus.GAVE_UP and not p.complete
    assert p.steps[2].cause == p.steps[4].cause == "OnBlock_2 ⊑ consumesAffordance exactly 1 Top"
    assert p.steps[1].cause == "OnBlock_2 ⊑ consumesAffordance exactly 1 Bottom"
    assert p.steps[3].cause == "Two_1 ⊑ hasAtomicPart exactly 2 Block"
    pl = p.planner
    assert pl.gave_up == NO_TOP
    gu = pl.gave_up_item
    assert gu is not None and gu.kind is ItemKind.INTEGRATE and kb.name(gu.subject) == "OnBlock_2"
    assert gu.describe(kb) == "integrate OnBlock_2 −consumesAffordance→ Top"
    # the verdict names the requirement given up, and what it left unreached
    text = p.verdict()
    assert text.startswith("INCOMPLETE: Two_1 (Two) is not fully specified")
    assert "OnBlock_2 does not satisfy consumesAffordance exactly 1 Top: " + NO_TOP in text
    assert ("Two_1 does not satisfy hasAtomicPart exactly 2 Block: not reached: planning stopped when another "
            "requirement was given up (integrate OnBlock_2 −consumesAffordance→ Top)") in text
    # a planner that has given up takes no further step
    assert pl.step() is None and len(pl.steps) == 5


DETACH = [
    (1, "DECOMPOSE", "STEP", "Two_1", "usesConnection", USES,
     ["OnBlock_2 type OnBlock", "Two_1 usesConnection OnBlock_2"], [], ["OnBlock_2"], ""),
    (2, "INTEGRATE", "STEP", "OnBlock_2", "consumesAffordance", "Bottom",
     ["OnBlock_2 consumesAffordance b0_bottom"], [], ["b0_bottom"], ""),
    (3, "INTEGRATE", "NO_VALUE", "OnBlock_2", "consumesAffordance", "Top", [], [], [],
     "no consistent value; 2 detach item(s) added"),
    (4, "DETACH", "STEP", "Z1", "consumesAffordance", "b0_top", [], ["Z1 consumesAffordance b0_top"], ["b0_top"], ""),
    (5, "INTEGRATE", "NO_VALUE", "OnBlock_2", "needsAffordance", "hasAffordance⁻ some Block", [], [], [],
     "no consistent value; 1 detach item(s) added"),
    (6, "DETACH", "STEP", "Z2", "consumesAffordance", "b1_top", [], ["Z2 consumesAffordance b1_top"], ["b1_top"], ""),
    (7, "INTEGRATE", "STEP", "OnBlock_2", "consumesAffordance", "Top", ["OnBlock_2 consumesAffordance b1_top"], [],
     ["b1_top"], ""),
]

HELD = ("ex:Z1 a oa:HolderConnection ; oa:consumesAffordance ex:b0_top .\n"
        "ex:Z2 a oa:HolderConnection ; oa:consumesAffordance ex:b1_top .\n")


def test_values_held_outside_the_focus_are_detached(kb_of):
    """Both tops are consumed by holder connections, which are outside the strategy's focus (its
    needsAffordance pattern is about part connections): consumesAffordance is inverse-functional,
    so the connection finds no free top, and detach items free the held ones."""
    kb = kb_of(blocks(2) + HELD)
    p = plan(kb, "ex:Two")
    assert p.status is PlanStatus.COMPLETE
    assert trace(kb, p.steps) == DETACH
    assert p.steps[3].cause == "item #6: integrate OnBlock_2 −consumesAffordance→ Top"
    assert p.steps[5].cause == "item #4: integrate OnBlock_2 −needsAffordance→ hasAffordance⁻ some Block"
    assert [s.item for s in p.steps][2:6] == [
        "integrate OnBlock_2 −consumesAffordance→ Top", "detach Z1 −consumesAffordance→ b0_top",
        "integrate OnBlock_2 −needsAffordance→ hasAffordance⁻ some Block", "detach Z2 −consumesAffordance→ b1_top"]


def test_values_held_inside_the_focus_are_not_detached(kb_of):
    """The same tops held by part connections (in focus) stay where they are: nothing to detach."""
    kb = kb_of(blocks(2) + HELD.replace("oa:HolderConnection", "ex:OnBlock"))
    p = plan(kb, "ex:Two")
    assert not p.complete
    assert all(s.kind is not ItemKind.DETACH for s in p.steps)
    notes = [s.note for s in p.steps if s.outcome is Outcome.NO_VALUE]
    assert notes[0] == "no consistent value; no candidate value"


def _planner(kb, reverse: bool) -> tuple[Planner, AssemblyModel]:
    """A planner with the assembly model's hooks, as one planning attempt sets it up
    (assembly/planning.py); ``reverse`` is the later attempts' variant."""
    r = Reasoner(kb)
    m = AssemblyModel(kb, r)
    r.reverse_alternatives = reverse
    pl = Planner(kb, load_owlassembly_strategy(kb), r)
    pl.value_filter = m.distinct_part_filter
    pl.value_preference = m.preferred_affordances
    pl.value_defer = m.joined_alike
    pl.integrate_first = reverse
    return pl, m


def _run(kb, target: str, reverse: bool):
    pl, m = _planner(kb, reverse)
    with kb.store.transaction():
        root = pl.create_value([Named(kb.iri(target))])
    pl.start(root)
    pl.run()
    return pl, m, root


def test_the_planner_directly_plans_what_plan_plans(kb_of):
    kb = kb_of(blocks(3))
    pl, m, root = _run(kb, "ex:Three", reverse=False)
    assert trace(kb, pl.steps) == THREE and m.specified(root)


def test_integrate_items_first(kb_of):
    """The later attempts' variant: the connection's integrate items go before the decompositions
    (right after inhibition), and its needed affordances are chosen before it is classified."""
    kb = kb_of(blocks(3))
    pl, m, root = _run(kb, "ex:Three", reverse=True)
    assert m.specified(root)
    assert trace(kb, pl.steps) == [
        (1, "DECOMPOSE", "STEP", "Three_1", "usesConnection", USES, CONN2, [], ["AssemblyConnection_2"], ""),
        (2, "INTEGRATE", "STEP", "AssemblyConnection_2", "needsAffordance", "hasAffordance⁻ some Block",
         ["AssemblyConnection_2 needsAffordance b0_bottom", "AssemblyConnection_2 needsAffordance b1_bottom"], [],
         ["b0_bottom", "b1_bottom"], ""),
        (3, "CLASSIFY", "STEP", "AssemblyConnection_2", "type", "OnBlock", ["AssemblyConnection_2 type OnBlock"], [],
         ["OnBlock"], ""),
        (4, "INTEGRATE", "STEP", "AssemblyConnection_2", "consumesAffordance", "Bottom",
         ["AssemblyConnection_2 consumesAffordance b0_bottom"], [], ["b0_bottom"], ""),
        (5, "INTEGRATE", "STEP", "AssemblyConnection_2", "consumesAffordance", "Top",
         ["AssemblyConnection_2 consumesAffordance b1_top"], [], ["b1_top"], ""),
        (6, "DECOMPOSE", "STEP", "b1_bottom", "needsAffordance⁻", "usesConnection⁻ some Two",
         ["OnBlock_3 type OnBlock", "OnBlock_3 consumesAffordance b1_bottom"], [], ["OnBlock_3"], ""),
        (7, "INTEGRATE", "STEP", "OnBlock_3", "consumesAffordance", "Top", ["OnBlock_3 consumesAffordance b2_top"], [],
         ["b2_top"], ""),
        (8, "DECOMPOSE", "STEP", "OnBlock_3", "usesConnection⁻", "Two", ["Two_4 type Two", "Two_4 usesConnection OnBlock_3"],
         [], ["Two_4"], ""),
    ]


def recording(kb):
    """The default strategy with a last criterion that records every item as it is inserted
    (the selection vector is computed once, on insertion) and ranks nothing."""
    s = load_owlassembly_strategy(kb)
    seen: list[tuple] = []

    def record(planner, item):
        c = item.cause
        cause = f"#{c.serial}" if not isinstance(c, tuple) else f"{kb.name(c[0])} ⊑ {expr_str(kb, c[1])}"
        seen.append((item.serial, item.kind.name, kb.name(item.subject), _prop(kb, item.prop), _dom(kb, item.domain),
                     item.card, item.depth, cause, item.inhibition))
        return 0
    return dataclasses.replace(s, selection=(*s.selection, Criterion(CriterionKind.CUSTOM, 0, func=record))), seen


ATOMIC = "Two_1 ⊑ hasAtomicPart exactly 2 Block"


def test_the_items_inserted_while_values_are_detached(kb_of):
    """Serial, kind, subject, property, domain, cardinality, depth, cause and inhibition of every
    item inserted: the detach items are one level deeper than the item that failed and name it as
    their cause; an item that found no value goes back with its inhibition raised."""
    kb = kb_of(blocks(2) + HELD)
    strategy, seen = recording(kb)
    p = plan(kb, "ex:Two", strategy=strategy)
    assert trace(kb, p.steps) == DETACH
    top, bottom = "OnBlock_2 ⊑ consumesAffordance exactly 1 Top", "OnBlock_2 ⊑ consumesAffordance exactly 1 Bottom"
    assert seen == [
        (1, "DECOMPOSE", "Two_1", "usesConnection", USES, 1, 0, ATOMIC, 0),
        (2, "DECOMPOSE", "Two_1", "usesConnection", "OnBlock", 1, 0, "Two_1 ⊑ usesConnection exactly 1 OnBlock", 0),
        (3, "DECOMPOSE", "Two_1", "usesConnection", "AssemblyConnection", 1, 0,
         "Two_1 ⊑ usesConnection exactly 1 AssemblyConnection", 0),
        (4, "INTEGRATE", "OnBlock_2", "needsAffordance", "hasAffordance⁻ some Block", 2, 0, ATOMIC, 0),
        (5, "INTEGRATE", "OnBlock_2", "consumesAffordance", "Bottom", 1, 1, bottom, 0),
        (6, "INTEGRATE", "OnBlock_2", "consumesAffordance", "Top", 1, 1, top, 0),
        (7, "DETACH", "Z1", "consumesAffordance", "b0_top", 1, 2, "#6", 0),
        (8, "DETACH", "Z2", "consumesAffordance", "b1_top", 1, 2, "#6", 0),
        (6, "INTEGRATE", "OnBlock_2", "consumesAffordance", "Top", 1, 1, top, 1),
        (9, "DETACH", "Z2", "consumesAffordance", "b1_top", 1, 1, "#4", 0),
        (4, "INTEGRATE", "OnBlock_2", "needsAffordance", "hasAffordance⁻ some Block", 1, 0, ATOMIC, 1),
    ]
    assert p.planner.serial == 9 and not p.planner.agenda


def test_the_items_inserted_for_the_three_block_stack(kb_of):
    kb = kb_of(blocks(3))
    strategy, seen = recording(kb)
    p = plan(kb, "ex:Three", strategy=strategy)
    assert trace(kb, p.steps) == THREE
    linking = "Three_1 ⊑ usesConnection exactly 1 (OnBlock and (linksAssemblage some Two))"
    assert seen == [
        (1, "DECOMPOSE", "Three_1", "usesConnection", USES, 1, 0, "Three_1 ⊑ hasAtomicPart exactly 2 Block", 0),
        (2, "DECOMPOSE", "Three_1", "usesConnection", "OnBlock and (linksAssemblage some Two)", 1, 0, linking, 0),
        (3, "DECOMPOSE", "Three_1", "usesConnection", "AssemblyConnection", 1, 0,
         "Three_1 ⊑ usesConnection exactly 1 AssemblyConnection", 0),
        (4, "INTEGRATE", "AssemblyConnection_2", "needsAffordance", "hasAffordance⁻ some Block", 2, 0,
         "Three_1 ⊑ hasAtomicPart exactly 2 Block", 0),
        (5, "CLASSIFY", "AssemblyConnection_2", "type", "OnBlock", 1, 0, linking, 0),
        (6, "INTEGRATE", "AssemblyConnection_2", "needsAffordance",
         "hasAffordance⁻ some (hasAffordance some (needsAffordance⁻ some (usesConnection⁻ some Two)))", 1, 0, linking, 0),
        (7, "INTEGRATE", "AssemblyConnection_2", "consumesAffordance", "Bottom", 1, 1,
         "AssemblyConnection_2 ⊑ consumesAffordance exactly 1 Bottom", 0),
        (8, "INTEGRATE", "AssemblyConnection_2", "consumesAffordance", "Top", 1, 1,
         "AssemblyConnection_2 ⊑ consumesAffordance exactly 1 Top", 0),
        (9, "DECOMPOSE", "b0_top", "needsAffordance⁻", "usesConnection⁻ some Two", 1, 0, linking, 0),
        (10, "DECOMPOSE", "OnBlock_3", "usesConnection⁻", "Two", 1, 0, linking, 0),
        (11, "INTEGRATE", "OnBlock_3", "consumesAffordance", "Bottom", 1, 1, "OnBlock_3 ⊑ consumesAffordance exactly 1 Bottom", 0),
        (12, "INTEGRATE", "OnBlock_3", "needsAffordance", "hasAffordance⁻ some Block", 1, 1,
         "Two_4 ⊑ hasAtomicPart exactly 2 Block", 0),
    ]


def test_only_the_values_held_outside_the_focus_are_detached(kb_of):
    """b0's top is held by a part connection (in focus), b1's by a holder connection: only the
    latter is detached, although b0's top comes first."""
    kb = kb_of(blocks(2) + HELD.replace("ex:Z1 a oa:HolderConnection", "ex:Z1 a ex:OnBlock"))
    p = plan(kb, "ex:Two")
    detached = [(kb.name(s.subject), [kb.name(x) for x in s.selection]) for s in p.steps if s.kind is ItemKind.DETACH]
    assert detached == [("Z2", ["b1_top"])]
    consumes = kb.iri("http://owlassembly.org/ontology/assembly#consumesAffordance")
    assert (kb.iri("ex:Z1"), consumes, kb.iri("ex:b0_top")) in kb.store
    assert (kb.iri("ex:Z2"), consumes, kb.iri("ex:b1_top")) not in kb.store


# ----------------------------------------------------------------------------- the indexes
def check_indexes(pl: Planner) -> None:
    """The planner's indexes are what the agenda holds (Planner.__init__): the keys with their
    multiplicity, the reserved subjects, the open items by (cause, property) and all items by
    subject, each the version on the agenda; the buckets file the open items of their group."""
    from collections import Counter

    from owlassembly.agenda.items import is_individual_domain
    from owlassembly.agenda.planner import _cause_key, _reserves

    items = list(pl.agenda)
    assert all(pl.agenda.current(it.serial) is it for it in items)
    assert +pl._keys == Counter(it.key() for it in items)
    assert all(v >= 0 for v in pl._keys.values())
    assert +pl._reserved == Counter(it.subject for it in items if _reserves(it))
    by_cause: dict = {}
    by_subject: dict = {}
    for it in items:
        if not is_individual_domain(it.domain):
            by_cause.setdefault((_cause_key(it.cause), it.prop), {})[it.serial] = it
        by_subject.setdefault(it.subject, {})[it.serial] = it
    assert {k: v for k, v in pl._by_cause.items() if v} == by_cause
    assert {k: v for k, v in pl._by_subject.items() if v} == by_subject
    for it in items:
        if it.serial in pl._versions:
            assert pl._versions[it.serial] is it
    st = pl.kb.store
    for gkey, b in pl._buckets.items():
        group = by_cause.get(gkey, {})
        assert set(b.where) <= set(group)
        assert {s for bucket in b.by_types.values() for s in bucket} == set(b.where)
        assert all(bucket for bucket in b.by_types.values())
        for types, bucket in b.by_types.items():
            for serial, it in bucket.items():
                assert b.where[serial] == types and group[serial] is it
                if pl._buckets_at == (st.version, st.epoch):
                    assert types == pl.r.types(it.subject)


def run_checked(kb, pl: Planner, target: str) -> int:
    """Create the root of ``target``, run the planner to the end and check its indexes against
    its agenda after every step; the root."""
    with kb.store.transaction():
        root = pl.create_value([Named(kb.iri(target))])
    pl.start(root)
    check_indexes(pl)
    while pl.step() is not None:
        check_indexes(pl)
    return root


def _stepwise(kb, target: str, reverse: bool) -> Planner:
    pl, _m = _planner(kb, reverse)
    run_checked(kb, pl, target)
    return pl


@pytest.mark.parametrize("reverse", [False, True], ids=["default", "integrate-first"])
@pytest.mark.parametrize("n, target, extra", [
    (3, "ex:Three", ""), (4, "ex:Four", ""), (1, "ex:Two", ""), (2, "ex:Two", HELD), (5, "ex:Four", "")])
def test_the_indexes_follow_the_agenda_at_every_step(kb_of, n, target, extra, reverse):
    pl = _stepwise(kb_of(blocks(n) + extra), target, reverse)
    assert pl.steps


def test_a_deferred_item_is_a_step_and_goes_back_on_the_agenda(kb_of):
    from owlassembly.agenda import SPECIFICATION_METHODS, Defer, Pattern, register_specification_method

    from .test_core_model import OA_NS
    kb = kb_of(blocks(3))
    calls = []

    def defer_first(planner, item, prop, domain, taken):
        calls.append((item.serial, kb.name(item.subject), _dom(kb, domain)))
        return Defer("later") if len(calls) == 1 else None
    register_specification_method("test_core_defer_first", defer_first)
    try:
        s = load_owlassembly_strategy(kb)
        pattern = Pattern("integrate-any", (ItemKind.INTEGRATE,), prop=kb.iri(OA_NS + "needsAffordance"))
        p = plan(kb, "ex:Three", strategy=dataclasses.replace(s, perform=(*s.perform, (pattern, "test_core_defer_first"))))
    finally:
        SPECIFICATION_METHODS.pop("test_core_defer_first", None)
    assert p.complete and [s.index for s in p.steps] == list(range(1, len(p.steps) + 1))
    deferred = [s for s in p.steps if s.outcome is Outcome.DEFERRED]
    assert len(deferred) == 1
    d = deferred[0]
    assert (d.kind, kb.name(d.subject), d.asserted, d.retracted, d.selection, d.note) == \
        (ItemKind.INTEGRATE, "AssemblyConnection_2", (), (), (), "deferred: later")
    assert calls[0][1] == "AssemblyConnection_2" and len(calls) > 1


def test_the_initial_agenda_covers_what_is_linked_to_a_given_root(kb_of):
    """Planning from an existing Three whose connection C1 has b1's bottom already (reference
    defect #1 fixed, PlannerOptions.traverse_initial): C1 is linked to the root, so its own
    restrictions are on the first agenda, one level deeper, and it gets its top. Without the
    traversal no consumesAffordance item of C1 asks for its top: only A1's needsAffordance item
    does, and C1, whose Bottom is full, takes a Top through it (until issue 20's sibling fix the
    value was specialised to a second consumed Bottom, and the plan was incomplete)."""
    from owlassembly.agenda.planner import PlannerOptions

    from .test_core_model import _on
    extra = blocks(3) + _on("A1", "Three", "C1", 1, None)
    kb = kb_of(extra)
    strategy, seen = recording(kb)
    p = plan(kb, "ex:Three", root="ex:A1", strategy=strategy)
    assert p.status is PlanStatus.COMPLETE and kb.name(p.root) == "A1"
    linking = "A1 ⊑ usesConnection exactly 1 (OnBlock and (linksAssemblage some Two))"
    assert seen[:3] == [
        (1, "INTEGRATE", "C1", "needsAffordance", "hasAffordance⁻ some Block", 1, 0, "A1 ⊑ hasAtomicPart exactly 2 Block", 0),
        (2, "DECOMPOSE", "b1_top", "needsAffordance⁻", "usesConnection⁻ some Two", 1, 0, linking, 0),
        (3, "INTEGRATE", "C1", "consumesAffordance", "Top", 1, 1, "C1 ⊑ consumesAffordance exactly 1 Top", 0)]
    assert trace(kb, p.steps) == [
        (1, "DECOMPOSE", "STEP", "b1_top", "needsAffordance⁻", "usesConnection⁻ some Two",
         ["OnBlock_1 type OnBlock", "OnBlock_1 consumesAffordance b1_top"], [], ["OnBlock_1"], ""),
        (2, "DECOMPOSE", "STEP", "OnBlock_1", "usesConnection⁻", "Two", ["Two_2 type Two", "Two_2 usesConnection OnBlock_1"],
         [], ["Two_2"], ""),
        (3, "INTEGRATE", "STEP", "C1", "consumesAffordance", "Top", ["C1 consumesAffordance b0_top"], [], ["b0_top"], ""),
        (4, "INTEGRATE", "STEP", "OnBlock_1", "consumesAffordance", "Bottom", ["OnBlock_1 consumesAffordance b2_bottom"],
         [], ["b2_bottom"], "")]
    assert kb.name(p.planner.root) == "A1"
    kb = kb_of(extra)
    p = plan(kb, "ex:Three", root="ex:A1", planner_options=PlannerOptions(traverse_initial=False))
    assert p.complete
    c1, consumes = kb.iri("ex:C1"), kb.iri(OA_NS + "consumesAffordance")
    assert sorted(kb.name(o) for o in kb.store.objects(c1, consumes)) == ["b1_bottom", "b2_top"]
    assert all(kb.name(s.subject) != "C1" or s.prop != kb.iri(OA_NS + "consumesAffordance") for s in p.steps)


def test_a_stray_connection_on_one_block_leaves_the_other_way_open(kb_of):
    """b0 is joined by a stray OnBlock Z1 (it consumes b0's top), so the model's joined_alike
    defers b0 and the first attempt's connection takes b1's bottom; b1's top is then the only free
    top, on the same part, and that attempt gives up. The deferral is a recorded choice: the next
    attempt forbids b1's bottom and builds b0 on b1 (issue 20 report)."""
    kb = kb_of(blocks(2) + "ex:Z1 a ex:OnBlock ; oa:consumesAffordance ex:b0_top .\n")
    p = plan(kb, "ex:Two")
    assert p.complete
    consumed = {kb.name(x) for x in p.model.consumed(p.model.connection(p.root))}
    assert consumed == {"b0_bottom", "b1_top"}
    assert p.timing["attempts"] == 2


def test_planning_continues_after_the_beliefs_change_under_it(kb_of):
    """Open world (paper §1, the perception–action loop): the agenda ran empty with the Two
    specified; then a perception takes back one consumed affordance. The next step re-derives
    the items of the individuals the plan touched from the new beliefs (Planner.refresh), and
    planning continues until the Two is specified again — with another affordance of the same
    kind, as the plan's own steps would choose it."""
    kb = kb_of(blocks(3), base=NO_PLATE)
    pl, m, root = _run(kb, "ex:Two", reverse=False)
    assert m.specified(root) and pl.step() is None  # nothing left to do
    conn = m.connection(root)
    consumes = kb.iri(OA_NS + "consumesAffordance")
    lost = next(a for a in m.consumed(conn) if kb.name(a).endswith("_bottom"))
    with kb.store.transaction():
        kb.store.remove(conn, consumes, lost)
    assert not m.specified(root)
    n = len(pl.steps)
    st = pl.step()
    assert st is not None and st.outcome is Outcome.STEP, "refresh found the open restriction"
    # the connection needs a Block's affordance again (hasAtomicPart exactly 2 Block)
    assert st.subject == conn and st.kind is ItemKind.INTEGRATE, st.item
    assert st.item.startswith(f"integrate {kb.name(conn)} −needsAffordance→"), st.item
    pl.run()
    assert m.specified(root), [s.item for s in pl.steps[n:]]
    assert len(m.consumed(conn)) == 2 and len(m.connection_parts(conn)) == 2
    # refreshing again at the same belief state finds nothing more
    assert pl.step() is None and not pl.refresh()
