"""The planner on requirements that reach through other individuals (paper §4.3, §5.3), each on
a tiny TBox written in the test: items derived through nested existentials and when they stop
being valid, a decision shared with the same-cause items of other subjects (a panel's N holes),
values detached from facts outside the focus, the later attempts' freshest alternative, and the
agenda's book-keeping. Each test takes milliseconds. Part of the fast test set of ``make mutate``
(issue 20: these are the planner's surviving mutants of docs/mutation.md)."""

from __future__ import annotations

import pytest

from owlassembly.agenda import Criterion, CriterionKind, ItemKind, Pattern, register_specification_method
from owlassembly.agenda.items import Item
from owlassembly.agenda.planner import Outcome, Planner
from owlassembly.agenda.specification import SPECIFICATION_METHODS, Defer, Restrict
from owlassembly.agenda.strategy import Strategy
from owlassembly.classexpr import Named, Some, inv
from owlassembly.reasoning.explain import Individual, Individuals

from .test_core_planner_steps import check_indexes
from .test_core_planner_units import TBOX as CAR

PROPS = "".join(f"ex:{p} a owl:ObjectProperty .\n" for p in ("p", "q", "q2", "r", "s"))
CLASSES = "".join(f"ex:{c} a owl:Class .\n" for c in ("B", "B1", "B2", "C", "D", "E", "F"))


def some(p: str, filler: str) -> str:
    return f"[ a owl:Restriction ; owl:onProperty ex:{p} ; owl:someValuesFrom {filler} ]"


def both(*members: str) -> str:
    return f"[ a owl:Class ; owl:intersectionOf ( {' '.join(members)} ) ]"


def either(*members: str) -> str:
    return f"[ a owl:Class ; owl:unionOf ( {' '.join(members)} ) ]"


@pytest.fixture
def nested(small_kb):
    """``nested(axioms, facts, decomposable=(), focus=()) -> (kb, planner, name -> id)``; the
    decomposable properties by name, ``"q⁻"`` for an inverse."""
    def make(axioms: str, facts: str, decomposable=(), focus=()):
        kb = small_kb(PROPS + CLASSES + axioms + facts)
        roots = tuple(inv(kb.iri(f"ex:{p[:-1]}")) if p.endswith("⁻") else kb.iri(f"ex:{p}") for p in decomposable)
        strat = Strategy("test", roots, tuple(focus), ())
        return kb, Planner(kb, strat), (lambda n: kb.iri(f"ex:{n}"))
    return make


def _items(kb, pl) -> list[str]:
    return [it.describe(kb) for it in pl.agenda]


def _run(pl, root: int) -> None:
    """Plan from root step by step, the planner's indexes checked against its agenda each time."""
    pl.start(root)
    check_indexes(pl)
    while pl.step() is not None:
        check_indexes(pl)


def _steps(kb, pl) -> list[tuple]:
    return [(s.item, s.outcome.name, sorted(" ".join(kb.name(x) for x in t) for t in s.asserted)) for s in pl.steps]


# ------------------------------------------------------------------ nested existentials
# x : A, A ⊑ p some (B ⊓ q some (r some C)): x's value b1 is a B, and b1's q values c1, c2 are
# alternatives: the first, c1, stands for both, so the one item is "c1 −r→ C", answering the
# conjunct b1 : q some (r some C) by way of c1.
ROUTE = f"ex:A rdfs:subClassOf {some('p', both('ex:B', some('q', some('r', 'ex:C'))))} .\n"
ROUTE_FACTS = "ex:x a ex:A ; ex:p ex:b1 . ex:b1 a ex:B ; ex:q ex:c1, ex:c2 .\n"


def test_an_item_through_nested_existentials_records_its_conjunct_and_route(nested):
    kb, pl, i = nested(ROUTE, ROUTE_FACTS)
    pl.start(i("x"))
    (it,) = list(pl.agenda)
    assert it.describe(kb) == "integrate c1 −r→ C"
    assert isinstance(it.cause, tuple) and it.cause[0] == i("x")
    # the conjunct it answers (b1's), not the cause's restriction; and its route, by c1
    assert it.local is not None and it.local[0] == i("b1") and it.local != it.cause
    assert it.inner is not None and it.inner[0] == i("c1")
    assert pl.valid(it)


def test_an_item_keeps_its_route_while_the_route_still_needs_it(nested):
    """b1's q values are listed in another order (c1's triple taken back and told again): the
    conjunct would now go by way of c2, but c1 still needs an r value, and the item about it
    stays (the route decides, not the first alternative as it is now)."""
    kb, pl, i = nested(ROUTE, ROUTE_FACTS)
    pl.start(i("x"))
    st, b1, q, c1 = kb.store, i("b1"), i("q"), i("c1")
    with st.transaction():
        st.remove(b1, q, c1)
        st.add(b1, q, c1)
    assert [kb.name(o) for o in st.objects(b1, q)] == ["c2", "c1"]
    got = pl.pop()
    assert got is not None and got.describe(kb) == "integrate c1 −r→ C"


def test_an_item_whose_route_is_met_or_closed_is_dropped(nested):
    """The conjunct met through the other alternative (c2 gets its r value): the item about c1 is
    no longer valid. And a route whose value can take no new value (the domain says so): not
    valid either, and nothing replaces it."""
    kb, pl, i = nested(ROUTE, ROUTE_FACTS + "ex:d a ex:C .\n")
    pl.start(i("x"))
    (it,) = list(pl.agenda)
    with kb.store.transaction():
        kb.store.add(i("c2"), i("r"), i("d"))
    assert not pl.valid(it)
    assert pl.pop() is None and not pl.agenda

    kb, pl, i = nested(ROUTE, ROUTE_FACTS)
    pl.start(i("x"))
    (it,) = list(pl.agenda)
    full: set = set()
    pl.r.no_new_value = lambda s, p: (s, p) in full
    assert pl.valid(it)
    full.add((i("c1"), i("r")))
    kb.store.add(i("c2"), i("s"), i("c1"))  # a new belief state (the reasoner's answers are per state)
    assert not pl.valid(it)


def test_an_item_of_a_conjunct_without_a_route(nested):
    """A ⊑ p some (B ⊓ q some C): the item "b1 −q→ C" answers the conjunct b1 : q some C and has no
    route; it is valid while b1 can take a q value, and not once the domain says it cannot."""
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('p', both('ex:B', some('q', 'ex:C')))} .\n",
                       "ex:x a ex:A ; ex:p ex:b1 . ex:b1 a ex:B .\n")
    pl.start(i("x"))
    (it,) = list(pl.agenda)
    assert it.describe(kb) == "integrate b1 −q→ C"
    assert it.local == (i("b1"), it.local[1]) and it.inner is None
    full: set = set()
    pl.r.no_new_value = lambda s, p: (s, p) in full
    assert pl.valid(it)
    full.add((i("b1"), i("q")))
    kb.store.add(i("b1"), i("s"), i("x"))  # a new belief state
    assert not pl.valid(it)


def test_each_value_at_the_top_level_gets_its_item_and_stays_valid(nested):
    """At the top level every value of an existential is a way (the reference's rule, §2.3): x's
    b1 and b2 each get an item, and the later one is valid as well as the first."""
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('p', some('q', 'ex:C'))} .\n",
                       "ex:x a ex:A ; ex:p ex:b1, ex:b2 .\n")
    pl.start(i("x"))
    assert _items(kb, pl) == ["integrate b1 −q→ C", "integrate b2 −q→ C"]
    assert all(pl.valid(it) for it in pl.agenda)
    assert [it.local for it in pl.agenda] == [None, None]


# an existential of a union: b1 may become a D or get a q value in C (or a q2 value)
UNION = f"ex:A rdfs:subClassOf {some('p', either('ex:D', some('q', 'ex:C'), some('q2', 'ex:C')))} .\n" \
        "ex:D rdfs:subClassOf ex:F .\n" \
        "ex:G a owl:Class .\nex:NoQ2 a owl:Class ; rdfs:subClassOf " \
        "[ a owl:Restriction ; owl:onProperty ex:q2 ; owl:allValuesFrom ex:G ] .\n"


def test_the_ways_of_a_union_are_valid_while_each_is_open(nested):
    kb, pl, i = nested(UNION, "ex:x a ex:A ; ex:p ex:b1 . ex:b1 a ex:F .\n")
    pl.start(i("x"))
    assert _items(kb, pl) == ["classify b1 D", "integrate b1 −q→ C", "integrate b1 −q2→ C"]
    assert all(pl.valid(it) for it in pl.agenda)
    cls, q, q2 = list(pl.agenda)
    # b1 is told a NoQ2 (its q2 values are Gs, not Cs): the q2 way is closed, the other two stay open
    with kb.store.transaction():
        kb.store.add(i("b1"), kb.RDF_TYPE, i("NoQ2"))
    assert [pl.valid(it) for it in (cls, q, q2)] == [True, True, False]


def test_a_classification_is_valid_only_for_its_own_class(nested):
    """b1, an F, may become a D or an E; then it is told a B (D ⊑ B ⊑ F, E ⋢ B): D is still open,
    E is not (b1 can no longer become an E)."""
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('p', either('ex:D', 'ex:E'))} .\n"
                       "ex:D rdfs:subClassOf ex:B . ex:B rdfs:subClassOf ex:F . ex:E rdfs:subClassOf ex:F .\n",
                       "ex:x a ex:A ; ex:p ex:b1 . ex:b1 a ex:F .\n")
    pl.start(i("x"))
    assert _items(kb, pl) == ["classify b1 D", "classify b1 E"]
    d, e = list(pl.agenda)
    assert pl.valid(d) and pl.valid(e)
    with kb.store.transaction():
        kb.store.add(i("b1"), kb.RDF_TYPE, i("B"))
    assert pl.valid(d) and not pl.valid(e)


def test_an_item_caused_by_items_in_a_circle_is_not_valid(nested):
    """The validity of an item caused by an item is its cause's (a detach item's): a chain of
    causes that runs in a circle ends, and the item is not valid."""
    kb, pl, i = nested(ROUTE, ROUTE_FACTS)
    pl.start(i("x"))
    (it,) = list(pl.agenda)
    a = Item(90, ItemKind.DETACH, i("b1"), i("q"), Individual(i("c2")), 1, 1, it)
    b = Item(91, ItemKind.DETACH, i("b1"), i("q"), Individual(i("c1")), 1, 1, a)
    assert pl.valid(b) and pl.valid(a)
    pl._evolve(a, cause=b)  # a's latest version is caused by b: a circle
    assert not pl.valid(b) and not pl.valid(pl.latest(a))


# ------------------------------------------------------------------ adding items
THREE = f"ex:A rdfs:subClassOf {some('q', 'ex:C')}, {some('r', 'ex:C')}, {some('s', 'ex:C')} .\n"


def test_items_are_added_once_and_only_in_focus(small_kb):
    kb = small_kb(PROPS + CLASSES + THREE + "ex:x a ex:A .\n")
    x = kb.iri("ex:x")
    # the focus is on r and s (q is not in it): q's item is not added
    focus = (Pattern("r", prop=kb.iri("ex:r")), Pattern("s", prop=kb.iri("ex:s")))
    pl = Planner(kb, Strategy("rs", (), focus, ()))
    pl.add_object(x, 0)
    assert _items(kb, pl) == ["integrate x −r→ C", "integrate x −s→ C"]
    pl.add_object(x, 0)  # the same again: nothing new
    assert _items(kb, pl) == ["integrate x −r→ C", "integrate x −s→ C"]
    # pairs out of focus or already present are skipped, the ones after them still added
    pl = Planner(kb, Strategy("rs", (), focus, ()))
    pairs = [pair for res in pl.r.unsatisfied_restrictions(x) for pair in pl.r.up_to_routes(x, res)]
    assert [kb.name(e.prop) for e, _loc, _inner in pairs] == ["q", "r", "s"]
    assert pl.add_local(pairs[:2], (x, "cause"), 0) == 1            # q: out of focus; r added
    assert pl.add_local(pairs[1:], (x, "cause"), 0) == 1            # r: present; s added
    assert _items(kb, pl) == ["integrate x −r→ C", "integrate x −s→ C"]
    # without the focus check (items re-derived for an item already on its way): q too
    assert pl.add_local(pairs, (x, "cause"), 0, focus_check=False) == 1
    assert _items(kb, pl) == ["integrate x −r→ C", "integrate x −s→ C", "integrate x −q→ C"]


def test_added_items_keep_their_conjunct_and_route(nested):
    """add_local records a pair's local restriction when it is not the cause's own, and its
    route; an item of the cause's own restriction records neither."""
    kb, pl, i = nested(ROUTE, ROUTE_FACTS)
    x = i("x")
    (res,) = pl.r.unsatisfied_restrictions(x)
    routes = pl.r.up_to_routes(x, res)
    (e, loc, inner), = routes
    assert pl.add_local(routes, (x, res), 0) == 1
    (it,) = list(pl.agenda)
    assert (it.local, it.inner) == (loc, inner) and loc != (x, res) and inner is not None
    # the cause's own restriction as the local one: not recorded; no route: none
    pl = Planner(kb, pl.strategy)
    assert pl.add_local([(e, (x, res))], (x, res), 0) == 1
    (other,) = list(pl.agenda)
    assert other.local is None and other.inner is None
    assert pl.add_local([(e, (x, res))], (x, res), 0) == 0


# ------------------------------------------------------------------ a decision shared
# x's values b1, b2, b3 each need a q value in C (the top level's rule: every value is a way);
# q decomposes: the first item creates a C, and the same-cause items of the other subjects take it
SHARE = f"ex:A rdfs:subClassOf {some('p', some('q', 'ex:C'))} .\n"
SHARE_FACTS = "ex:x a ex:A ; ex:p ex:b1, ex:b2, ex:b3 .\n"


def test_a_created_value_is_shared_with_the_same_cause_items_of_other_subjects(nested):
    kb, pl, i = nested(SHARE, SHARE_FACTS, decomposable=("q",))
    _run(pl, i("x"))
    assert _steps(kb, pl) == [
        ("decompose b1 −q→ C", "STEP", ["C_1 type C", "b1 q C_1"]),
        ("decompose b2 −q→ C_1", "STEP", ["b2 q C_1"]),
        ("decompose b3 −q→ C_1", "STEP", ["b3 q C_1"]),
    ]
    assert [kb.name(x) for x in pl.created] == ["C_1"]


TWO_C = '[ a owl:Restriction ; owl:onProperty ex:q ; owl:qualifiedCardinality "2"^^xsd:nonNegativeInteger ; ' \
    'owl:onClass ex:C ]'


def test_a_shared_decision_of_several_values(nested):
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('p', TWO_C)} .\n", "ex:x a ex:A ; ex:p ex:b1, ex:b2 .\n",
                       decomposable=("q",))
    _run(pl, i("x"))
    assert _steps(kb, pl) == [
        ("decompose b1 −q→ C ×2", "STEP", ["C_1 type C", "C_2 type C", "b1 q C_1", "b1 q C_2"]),
        ("decompose b2 −q→ [C_1, C_2] ×2", "STEP", ["b2 q C_1", "b2 q C_2"]),
    ]
    assert pl.steps[1].domain == Individuals((i("C_1"), i("C_2")))


def test_a_value_with_no_room_for_another_subject_is_not_shared(nested):
    """C takes at most one q⁻ value (a hole one screw fills): each subject gets its own."""
    room = "ex:C rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:q ] ; " \
           "owl:maxCardinality \"1\"^^xsd:nonNegativeInteger ] .\n"
    kb, pl, i = nested(SHARE + room, SHARE_FACTS, decomposable=("q",))
    _run(pl, i("x"))
    assert [s.item for s in pl.steps] == ["decompose b1 −q→ C", "decompose b2 −q→ C", "decompose b3 −q→ C"]
    assert [kb.name(x) for x in pl.created] == ["C_1", "C_2", "C_3"]


def test_a_value_is_shared_only_as_far_as_it_has_room(nested):
    """C takes at most two q⁻ values: C_1 goes to b1 and b2, and C_2 to b3 and b4 (issue 20: the
    decision was shared with every subject of the cause, four q⁻ values for C_1)."""
    room = "ex:C rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:q ] ; " \
           "owl:maxCardinality \"2\"^^xsd:nonNegativeInteger ] .\n"
    kb, pl, i = nested(SHARE + room, SHARE_FACTS + "ex:x ex:p ex:b4 .\n", decomposable=("q",))
    _run(pl, i("x"))
    assert _steps(kb, pl) == [
        ("decompose b1 −q→ C", "STEP", ["C_1 type C", "b1 q C_1"]),
        ("decompose b2 −q→ C_1", "STEP", ["b2 q C_1"]),
        ("decompose b3 −q→ C", "STEP", ["C_2 type C", "b3 q C_2"]),
        ("decompose b4 −q→ C_2", "STEP", ["b4 q C_2"]),
    ]
    q = i("q")
    assert all(len(kb.store.subjects(q, c)) <= 2 for c in pl.created)


def test_a_value_that_takes_nothing_more_is_not_shared(nested):
    """The domain says the created value takes no further q⁻ value (Reasoner.no_new_value)."""
    kb, pl, i = nested(SHARE, SHARE_FACTS, decomposable=("q",))
    pl.r.no_new_value = lambda s, p: p == inv(i("q")) and kb.store.objects(s, kb.RDF_TYPE) and \
        bool(list(kb.store.subjects(i("q"), s)))
    _run(pl, i("x"))
    assert [kb.name(x) for x in pl.created] == ["C_1", "C_2", "C_3"]


def test_a_subject_that_cannot_take_the_value_decides_alone(nested):
    """b2 is a D, and a D's q values are Es: C_1 is no value for it (b2 ⊭ q value C_1), so b2
    decides alone; b3 shares b1's."""
    only = "ex:D rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:q ; owl:allValuesFrom ex:E ] .\n"
    kb, pl, i = nested(SHARE + only, SHARE_FACTS + "ex:b2 a ex:D .\n", decomposable=("q",))
    _run(pl, i("x"))
    items = [s.item for s in pl.steps]
    assert items[0] == "decompose b1 −q→ C" and "decompose b3 −q→ C_1" in items
    assert not any(it.startswith("decompose b2 −q→ C_1") for it in items)


def test_a_value_without_room_for_subjects_of_one_type_is_shared_with_the_others(nested):
    """C ⊑ q⁻ exactly 0 F: a C takes no F as its q⁻ value. b2 is an F and decides alone; b3, of no
    type, shares b1's C_1, whichever of them is looked at first."""
    no_f = "ex:C rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:q ] ; " \
           "owl:qualifiedCardinality \"0\"^^xsd:nonNegativeInteger ; owl:onClass ex:F ] .\n"
    for typed in ("b2", "b3"):
        kb, pl, i = nested(SHARE + no_f, SHARE_FACTS + f"ex:{typed} a ex:F .\n", decomposable=("q",))
        _run(pl, i("x"))
        other = "b3" if typed == "b2" else "b2"
        items = [s.item for s in pl.steps]
        assert items[0] == "decompose b1 −q→ C" and f"decompose {other} −q→ C_1" in items, items
        assert f"decompose {typed} −q→ C" in items and kb.name(pl.created[0]) == "C_1" and len(pl.created) == 2


def test_a_value_is_shared_only_as_far_as_it_has_room_for_subjects_of_their_type(nested):
    """C ⊑ q⁻ exactly 2 F, x's values four Fs: C_1 takes b1 and b2, C_2 b3 and b4 (the room of the
    subjects' own types, counted over the subjects decided)."""
    two_f = "ex:C rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:q ] ; " \
            "owl:qualifiedCardinality \"2\"^^xsd:nonNegativeInteger ; owl:onClass ex:F ] .\n"
    kb, pl, i = nested(SHARE + two_f, SHARE_FACTS + "ex:x ex:p ex:b4 .\n"
                       + "".join(f"ex:b{k} a ex:F .\n" for k in range(1, 5)), decomposable=("q",))
    _run(pl, i("x"))
    q = i("q")
    assert [sorted(kb.name(b) for b in kb.store.subjects(q, c)) for c in pl.created] == [["b1", "b2"], ["b3", "b4"]], \
        _steps(kb, pl)


def test_only_items_of_one_cardinality_share(nested):
    """x's values need two q values in C each; b1 has one already, so its item asks for one and
    b2's for two: b1's decision is not b2's."""
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('p', TWO_C)} .\n",
                       "ex:x a ex:A ; ex:p ex:b1, ex:b2 . ex:b1 ex:q ex:c0 . ex:c0 a ex:C .\n", decomposable=("q",))
    _run(pl, i("x"))
    assert _steps(kb, pl) == [
        ("decompose b1 −q→ C", "STEP", ["C_1 type C", "b1 q C_1"]),
        ("decompose b2 −q→ C ×2", "STEP", ["C_2 type C", "C_3 type C", "b2 q C_2", "b2 q C_3"]),
    ]


# ------------------------------------------------------------------ values detached
# the car TBox of the unit tests: mounts is inverse-functional; the focus is on integrate items
# of mounts, so the facts that hold wheels elsewhere (detach items) are outside it
HOLDERS = "ex:w3 a ex:Wheel . ex:w5 a ex:Wheel .\nex:racer ex:mounts ex:w3 .\n" \
          "ex:car ex:mounts ex:w5 .\nex:racer ex:mounts ex:w5 .\nex:truck a owl:NamedIndividual .\n"


@pytest.fixture
def car(small_kb):
    """``car(extra="") -> (kb, planner, name -> id, name -> Named)`` on the unit tests' car TBox."""
    def make(extra: str = ""):
        kb = small_kb(CAR + extra)
        pl = Planner(kb, Strategy("car", (kb.iri("ex:hasPart"),), (), ()))
        return kb, pl, (lambda n: kb.iri(f"ex:{n}")), (lambda n: Named(kb.iri(f"ex:{n}")))
    return make


def _detach_planner(car, extra: str = ""):
    assert "ex:mounts a owl:ObjectProperty, owl:InverseFunctionalProperty" in CAR
    kb, pl, i, N = car(extra=HOLDERS + extra)
    pl.strategy = Strategy("mounts", (), (Pattern("mounting", (ItemKind.INTEGRATE,), prop=i("mounts")),), ())
    item = Item(1, ItemKind.INTEGRATE, i("car"), i("mounts"), N("Wheel"), 1, 0, (i("car"), "cause"))
    pl.serial = 1  # the planner's next item is #2
    return kb, pl, i, N, item


def test_values_held_elsewhere_become_detach_items_once(car):
    kb, pl, i, N, item = _detach_planner(car)
    assert pl._add_candidates(item, i("mounts"), N("Wheel")) == 2
    # w3 and w5 are mounted by the racer (w5 by the car too: the item's own subject keeps it)
    assert _items(kb, pl) == ["detach racer −mounts→ w3", "detach racer −mounts→ w5"]
    assert all(it.cause is item and it.depth == 1 for it in pl.agenda)
    # again: both are on the agenda already; a new holder of w5 after them is still found
    assert pl._add_candidates(item, i("mounts"), N("Wheel")) == 0
    kb.store.add(i("truck"), i("mounts"), i("w5"))
    assert pl._add_candidates(item, i("mounts"), N("Wheel")) == 1
    assert _items(kb, pl) == ["detach racer −mounts→ w3", "detach racer −mounts→ w5", "detach truck −mounts→ w5"]


def test_only_integrate_items_of_an_inverse_functional_property_detach(car):
    kb, pl, i, N, item = _detach_planner(car, "ex:racer ex:hasWheel ex:w3 .\n")
    m = i("mounts")
    assert pl._add_candidates(item.evolve(kind=ItemKind.DECOMPOSE), m, N("Wheel")) == 0
    assert pl._add_candidates(item, m, Individual(i("w3"))) == 0
    assert pl._add_candidates(item, m, Individuals((i("w3"), i("w5")))) == 0
    assert pl._add_candidates(item.evolve(prop=inv(m)), inv(m), N("Wheel")) == 0
    assert pl._add_candidates(item.evolve(prop=i("hasWheel")), i("hasWheel"), N("Wheel")) == 0
    assert not pl.agenda


def test_a_step_caused_by_an_item_names_the_item_as_it_is_now(car):
    kb, pl, i, N, item = _detach_planner(car)
    two = item.evolve(card=2)
    pl.insert(two)
    pl._add_candidates(two, i("mounts"), N("Wheel"))
    pl._evolve(two, card=1)  # the cause has changed since (a sibling took one value)
    det = next(it for it in pl.agenda if it.kind is ItemKind.DETACH and it.domain == Individual(i("w3")))
    pl._remove(det)
    st = pl.perform(det)
    assert st.outcome is Outcome.STEP and st.retracted == ((i("racer"), i("mounts"), i("w3")),)
    assert st.cause == "item #1: integrate car −mounts→ Wheel"


def test_a_decomposition_that_would_take_a_held_affordance_finds_no_value(nested):
    """takes ⊑ holds is inverse-functional and g takes s already: a new value s −holds⁻→ C would
    be a second inverse-functional holder of s, and no new value can fix that."""
    axioms = "ex:holds a owl:ObjectProperty . ex:takes a owl:ObjectProperty, owl:InverseFunctionalProperty ; " \
             "rdfs:subPropertyOf ex:holds .\n" \
             "ex:A rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:holds ] ; " \
             "owl:someValuesFrom ex:C ] .\n"
    kb, pl, i = nested(axioms, "ex:s a ex:A .\nex:g ex:takes ex:s .\n", decomposable=("holds⁻",))
    assert next(iter(kb.tbox.subprops(i("holds")))) == i("holds")  # the one that is not inverse-functional first
    pl.start(i("s"))
    st = pl.step()
    assert st is not None and st.item == "decompose s −holds⁻→ C" and st.outcome is Outcome.NO_VALUE
    assert not pl.created


def test_many_held_candidates_are_left_out_for_good(car):
    """70 wheels mounted elsewhere: each is tested once, and the list is compacted."""
    held = "".join(f"ex:h{k} a ex:Wheel .\nex:holder{k} ex:mounts ex:h{k} .\n" for k in range(70))
    kb, pl, i, N = car(extra=held)

    def cands():
        return [kb.name(x) for x in pl._integrate_candidates(i("car"), i("mounts"), N("Wheel"))]
    assert cands() == ["w1", "w2", "w9"]
    assert cands() == ["w1", "w2", "w9"]
    kb.store.add(i("car"), i("hasPart"), i("w1"))  # no removal, no new instance: the same list
    assert cands() == ["w1", "w2", "w9"]


# ------------------------------------------------------------------ later attempts
# x's b1 (a B1) needs a q value in C; b2 and b3 (B2s) one in D
ALT = f"ex:A rdfs:subClassOf {some('p', either(both('ex:B1', some('q', 'ex:C')), both('ex:B2', some('q', 'ex:D'))))} .\n"
ALT_FACTS = "ex:x a ex:A ; ex:p ex:b1, ex:b2, ex:b3 . ex:b1 a ex:B1 . ex:b2 a ex:B2 . ex:b3 a ex:B2 .\n"


def _subjects(kb, items) -> list[str]:
    return [it.describe(kb) for it in items]


def test_later_attempts_take_the_freshest_alternative(nested):
    kb, pl, i = nested(ALT, ALT_FACTS, decomposable=("q",))
    pl.start(i("x"))
    assert _items(kb, pl) == ["decompose b1 −q→ C", "decompose b2 −q→ D", "decompose b3 −q→ D"]
    pl.integrate_first = True
    # b1's and b2's are the first alternatives of their kind; b3's item, popped when b2's is no
    # longer on the agenda, becomes b2's (the first alternative as the requirement is now)
    got = [pl.pop(), pl.pop(), pl.pop()]
    assert _subjects(kb, got) == ["decompose b1 −q→ C", "decompose b2 −q→ D", "decompose b2 −q→ D"]
    assert pl.pop() is None


def test_an_alternative_already_on_the_agenda_is_not_taken(nested):
    kb, pl, i = nested(ALT, ALT_FACTS, decomposable=("q",))
    x = i("x")
    (res,) = pl.r.unsatisfied_restrictions(x)
    pairs = pl.r.up_to_routes(x, res)
    pl.add_local(list(reversed(pairs)), (x, res), 0)
    assert _items(kb, pl) == ["decompose b3 −q→ D", "decompose b2 −q→ D", "decompose b1 −q→ C"]
    pl.integrate_first = True
    got = pl.pop()
    assert got is not None and got.describe(kb) == "decompose b3 −q→ D"


def test_only_decompose_items_take_another_alternative(nested):
    kb, pl, i = nested(ALT, ALT_FACTS)
    pl.start(i("x"))
    pl.integrate_first = True
    got = [pl.pop(), pl.pop(), pl.pop()]
    assert _subjects(kb, got) == ["integrate b1 −q→ C", "integrate b2 −q→ D", "integrate b3 −q→ D"]


# ------------------------------------------------------------------ book-keeping and siblings
def test_two_reserving_items_on_one_subject(nested):
    """Decompose items through an inverse property reserve their subject for the reasoner's
    choice of alternatives (Reasoner.reserved) while they are on the agenda: s needs a q⁻ and an
    r⁻ value."""
    inverse = "[ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:{} ] ; owl:someValuesFrom ex:D ]"
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {inverse.format('q')}, {inverse.format('r')} .\n", "ex:s a ex:A .\n",
                       decomposable=("q⁻", "r⁻"))
    s_ = i("s")
    pl.start(s_)
    assert _items(kb, pl) == ["decompose s −q⁻→ D", "decompose s −r⁻→ D"]
    assert pl.r.reserved.get(s_) == 2
    assert pl.pop() is not None and pl.r.reserved.get(s_) == 1
    assert pl.pop() is not None and not pl.r.reserved.get(s_)


def test_every_release_of_a_reservation_is_a_new_reserved_epoch(nested):
    """Reasoner._first_unreserved keeps the reserved values it met for as long as reservations
    only grow: the planner gives the reasoner an epoch never seen before whenever one is released
    (an item popped, the agenda rebuilt by _retain), and none when one is made (fifth pass)."""
    inverse = "[ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:{} ] ; owl:someValuesFrom ex:D ]"
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {inverse.format('q')}, {inverse.format('r')}, {inverse.format('p')} .\n",
                       "ex:s a ex:A .\n", decomposable=("q⁻", "r⁻", "p⁻"))
    s_ = i("s")
    seen = [pl.r.reserved_epoch]
    pl.start(s_)
    assert pl.r.reserved.get(s_) == 3
    assert pl.r.reserved_epoch == seen[0]  # reservations made: the marks stay valid
    assert pl.pop() is not None and pl.r.reserved.get(s_) == 2
    assert pl.r.reserved_epoch not in seen
    seen.append(pl.r.reserved_epoch)
    pl._retain(lambda it: True)  # rebuilt: every reservation counted again
    assert pl.r.reserved.get(s_) == 2 and pl.r.reserved_epoch not in seen
    seen.append(pl.r.reserved_epoch)
    assert pl.pop() is not None and pl.r.reserved_epoch not in seen
    seen.append(pl.r.reserved_epoch)
    assert pl.pop() is not None and not pl.r.reserved.get(s_) and pl.r.reserved_epoch not in seen


def test_a_classification_of_the_cause_itself_stays_at_its_depth(nested):
    """x : A, A ⊑ p some (p⁻ some D), D ⊑ A: the way back from x's value b1 is x itself, so x is
    to be classified a D; that is x's own requirement, and the items D adds are at x's depth."""
    back = "[ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:p ] ; owl:someValuesFrom ex:D ]"
    axioms = f"ex:A rdfs:subClassOf {some('p', back)} .\nex:D rdfs:subClassOf ex:A, {some('r', 'ex:C')} .\n"
    kb, pl, i = nested(axioms, "ex:x a ex:A ; ex:p ex:b1 .\n")
    pl.start(i("x"))
    assert _items(kb, pl) == ["classify x D"]
    st = pl.step()
    assert st is not None and st.item == "classify x D" and st.outcome is Outcome.STEP
    assert [(it.describe(kb), it.depth) for it in pl.agenda] == [("integrate x −r→ C", 0)]


def test_a_decided_value_is_not_given_to_the_specification_methods(nested):
    """The shared decisions of b2 and b3 (their domain is C_1 itself): a specification method that
    matches their items is not asked (there is nothing left to choose); b1's item is asked."""
    asked = []

    def ask(planner, item, p, dom, taken):
        asked.append((planner.kb.name(item.subject), planner.kb.name(p)))
    register_specification_method("test-ask", ask)
    try:
        kb, pl, i = nested(SHARE, SHARE_FACTS, decomposable=("q",))
        pl.strategy = Strategy("t", pl.strategy.decomposable, (), (), perform=((Pattern("q", prop=i("q")), "test-ask"),))
        pl._methods = [(pat, SPECIFICATION_METHODS[name]) for pat, name in pl.strategy.perform]
        _run(pl, i("x"))
    finally:
        SPECIFICATION_METHODS.pop("test-ask", None)
    assert [s.item for s in pl.steps] == ["decompose b1 −q→ C", "decompose b2 −q→ C_1", "decompose b3 −q→ C_1"]
    assert asked == [("b1", "q")]  # with the item's (inferred) property


def test_a_refresh_does_not_make_a_decision_again(nested):
    """x got its q value; the value is taken back after the agenda ran empty. The refresh finds
    the same decision (integrate x −q→ C) already performed: no progress, nothing added."""
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('q', 'ex:C')} .\n", "ex:x a ex:A .\nex:c a ex:C .\n")
    _run(pl, i("x"))
    assert [s.item for s in pl.steps] == ["integrate x −q→ C"]
    with kb.store.transaction():
        kb.store.remove(i("x"), i("q"), i("c"))
    assert not pl.refresh() and pl.step() is None
    assert [s.item for s in pl.steps] == ["integrate x −q→ C"]


SIBLINGS = "ex:hasWheel a owl:ObjectProperty . ex:hasFront a owl:ObjectProperty ; rdfs:subPropertyOf ex:hasWheel .\n" \
    "ex:R rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:hasFront ; " \
    "owl:qualifiedCardinality \"1\"^^xsd:nonNegativeInteger ; owl:onClass ex:C ] .\n" \
    "ex:R rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:hasWheel ; " \
    "owl:cardinality \"3\"^^xsd:nonNegativeInteger ] .\n"


def test_siblings_do_not_overfill_a_sub_property(nested):
    """R ⊑ hasFront exactly 1 C ⊓ hasWheel exactly 3, hasFront ⊑ hasWheel: one front wheel and
    three wheels in all."""
    kb, pl, i = nested(SIBLINGS, "ex:car a ex:R .\n" + "".join(f"ex:w{k} a ex:C .\n" for k in range(4)))
    _run(pl, i("car"))
    front = list(kb.store.objects(i("car"), i("hasFront")))
    assert len(front) == 1 and len(pl.r.values(i("car"), i("hasWheel"))) == 3, _steps(kb, pl)


def test_a_sibling_asking_for_more_values_keeps_the_rest(nested):
    """The same car with hasWheel's range C, and a strategy that takes the hasFront item first: it
    takes one wheel, which the hasWheel ×3 sibling counts; the sibling stays with two more to
    integrate, as hasWheel values (hasFront is full)."""
    kb, pl, i = nested(SIBLINGS + "ex:hasWheel rdfs:range ex:C .\n",
                       "ex:car a ex:R .\n" + "".join(f"ex:w{k} a ex:C .\n" for k in range(4)))
    front_first = Criterion(CriterionKind.PATTERN, 10, pattern=Pattern("front first", prop=i("hasFront")))
    pl.strategy = Strategy("front first", (), (), (front_first,))
    _run(pl, i("car"))
    assert _steps(kb, pl) == [("integrate car −hasFront→ C", "STEP", ["car hasFront w0"]),
                              ("integrate car −hasWheel→ Thing ×2", "STEP", ["car hasWheel w1", "car hasWheel w2"])]


def test_a_sibling_with_a_decided_value_leaves_with_the_step_that_takes_it(nested):
    """A ⊑ p some (q value c) ⊓ p some (q some D), x's value b: b's two q items are siblings; the
    D item taken first (a custom criterion) takes c, the value its sibling is decided to, which leaves the
    agenda with the step (not popped later as done)."""
    val = "[ a owl:Restriction ; owl:onProperty ex:q ; owl:hasValue ex:c ]"
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('p', val)}, {some('p', some('q', 'ex:D'))} .\n",
                       "ex:x a ex:A ; ex:p ex:b .\nex:d a ex:D .\nex:c a ex:D .\n")
    d_first = Criterion(CriterionKind.CUSTOM, 10, name="classes first", func=lambda pl_, it: int(type(it.domain) is Named))
    pl.strategy = Strategy("D first", (), (), (d_first,))
    pl.start(i("x"))
    assert _items(kb, pl) == ["integrate b −q→ D", "integrate b −q→ c"]
    st = pl.step()
    assert st is not None and st.asserted == ((i("b"), i("q"), i("c")),)
    assert _items(kb, pl) == [] and pl.step() is None and len(pl.steps) == 1


def test_selected_values_not_yet_in_a_siblings_domain_are_refined_towards_it(nested):
    """A ⊑ p some (q exactly 2 D) ⊓ p some (q exactly 2 (q2 some F)), x's value b: b's two q items are
    siblings; the D item takes d1 and d2, d1 has its q2 F already, d2 has not: the sibling derives
    d2's item, which answers for the sibling's requirement (b needs q values that have a q2 F) by
    way of d2, and the plan goes on to give d2 its F."""
    ex2 = lambda f: (f'[ a owl:Restriction ; owl:onProperty ex:q ; owl:qualifiedCardinality "2"^^xsd:nonNegativeInteger ; '
                     f'owl:onClass {f} ]')
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('p', ex2('ex:D'))}, {some('p', ex2(some('q2', 'ex:F')))} .\n",
                       "ex:x a ex:A ; ex:p ex:b .\nex:d1 a ex:D ; ex:q2 ex:f .\nex:f a ex:F .\nex:d2 a ex:D .\n")
    pl.start(i("x"))
    sib = list(pl.agenda)[1]
    st = pl.step()
    assert st is not None and st.selection == (i("d1"), i("d2"))
    (it,) = list(pl.agenda)
    has_f = Some(i("q2"), Named(i("F")))
    assert it.describe(kb) == "integrate d2 −q2→ F" and it.cause == sib.cause and it.depth == sib.depth
    assert it.local == (i("b"), Some(i("q"), has_f)) and it.inner == (i("d2"), has_f)
    _run(pl, i("x"))
    assert [s.item for s in pl.steps] == ["integrate b −q→ D ×2", "integrate d2 −q2→ F"]
    assert pl.r.is_instance(i("d2"), has_f) and pl.steps[1].asserted == ((i("d2"), i("q2"), i("f")),)


def test_a_value_goes_through_the_sub_property_a_sibling_from_elsewhere_asks_for(nested):
    """x ⊑ hasWheel exactly 1 (its own class A), and y ⊑ p some (hasFront some C) with y −p→ x: x's
    two items are siblings, the hasWheel item taken first (a custom criterion); its value goes
    through hasFront, which no restriction on x's own types names, so one wheel meets both, in one
    step (through hasWheel, y's requirement would ask again and w0 be told twice)."""
    one = "ex:A rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:hasWheel ; " \
          "owl:cardinality \"1\"^^xsd:nonNegativeInteger ] .\n"
    kb, pl, i = nested(SIBLINGS.split("ex:R rdfs:subClassOf")[0] + one
                       + f"ex:Y rdfs:subClassOf {some('p', some('hasFront', 'ex:C'))} .\n",
                       "ex:y a ex:Y ; ex:p ex:x .\nex:x a ex:A .\n" + "".join(f"ex:w{k} a ex:C .\n" for k in range(2)),
                       decomposable=("p",))
    wheel, front = i("hasWheel"), i("hasFront")
    pl.strategy = Strategy("wheels first", (i("p"),), (), (Criterion(CriterionKind.CUSTOM, 10, name="wheels first",
                                                                       func=lambda pl_, it: int(it.prop == wheel)),))
    _run(pl, i("y"))
    assert list(kb.store.objects(i("x"), front)) == [i("w0")] and pl.r.values(i("x"), wheel) == (i("w0"),), _steps(kb, pl)
    assert _steps(kb, pl) == [("integrate x −hasWheel→ Thing", "STEP", ["x hasFront w0"])]  # one step, one triple


def test_a_full_sub_property_of_two_is_counted_once_per_value(nested):
    """R2 ⊑ hasFront exactly 2 C ⊓ hasWheel exactly 3, the car with one front wheel: a second C
    wheel still goes through hasFront, a third not."""
    two = SIBLINGS.replace("ex:R rdfs:subClassOf", "ex:R2 rdfs:subClassOf").replace(
        'owl:qualifiedCardinality \"1\"', 'owl:qualifiedCardinality \"2\"')
    assert 'owl:qualifiedCardinality \"2\"' in two
    kb, pl, i = nested(two, "ex:car a ex:R2 ; ex:hasFront ex:w0 .\n" + "".join(f"ex:w{k} a ex:C .\n" for k in range(3)))
    assert pl.specialise_property(i("car"), i("hasWheel"), i("w1")) == i("hasFront")
    with kb.store.transaction():
        kb.store.add(i("car"), i("hasFront"), i("w1"))
    assert pl.specialise_property(i("car"), i("hasWheel"), i("w2")) == i("hasWheel")


def test_a_value_through_a_full_sub_property_is_a_value_of_the_property_only(nested):
    """R ⊑ hasFront exactly 1 C ⊓ hasWheel exactly 3, car has its front wheel already: a hasWheel
    value that is a C is asserted as hasWheel (hasFront would take a second front wheel); without
    one it is a hasFront value (assert_triple's specialisation)."""
    kb, pl, i = nested(SIBLINGS, "ex:car a ex:R .\n" + "".join(f"ex:w{k} a ex:C .\n" for k in range(3)))
    assert pl.specialise_property(i("car"), i("hasWheel"), i("w1")) == i("hasFront")
    with kb.store.transaction():
        kb.store.add(i("car"), i("hasFront"), i("w0"))
    assert pl.specialise_property(i("car"), i("hasWheel"), i("w1")) == i("hasWheel")
    assert pl.specialise_property(i("car"), i("hasWheel"), i("w0")) == i("hasFront")  # its own value


def test_a_refresh_adds_the_items_a_new_belief_asks_for_one_level_down(nested):
    """After the plan, x is told an A2 (A2 ⊑ r some C): the refresh derives x's new item, at depth
    1 (items of a refresh are one level below the root's), and the plan goes on."""
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('q', 'ex:C')} .\nex:A2 rdfs:subClassOf {some('r', 'ex:C')} .\n",
                       "ex:x a ex:A .\nex:c a ex:C .\n")
    _run(pl, i("x"))
    with kb.store.transaction():
        kb.store.add(i("x"), kb.RDF_TYPE, i("A2"))
    assert pl.refresh()
    assert [(it.describe(kb), it.depth) for it in pl.agenda] == [("integrate x −r→ C", 1)]
    assert not pl.refresh()  # once per belief state
    st = pl.step()
    assert st is not None and st.item == "integrate x −r→ C" and st.asserted == ((i("x"), i("r"), i("c")),)


def test_an_item_no_longer_needed_is_dropped_when_popped(nested):
    """x got its q value since the item was added: popped, the item is not valid, its cause's
    restriction needs nothing instead, and nothing is left to do."""
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('q', 'ex:C')} .\n", "ex:x a ex:A .\nex:c a ex:C .\n")
    pl.start(i("x"))
    (it,) = list(pl.agenda)
    assert it.local is None
    with kb.store.transaction():
        kb.store.add(i("x"), i("q"), i("c"))
    assert pl.pop() is None and not pl.agenda


def test_a_subject_is_never_its_own_value(nested):
    """A ⊑ q some A: x, the first A in store order, needs an A as its q value: y, not x itself."""
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('q', 'ex:A')} .\n", "ex:x a ex:A .\nex:y a ex:A .\n")
    pl.start(i("x"))
    st = pl.step()
    assert st is not None and st.item == "integrate x −q→ A" and st.asserted == ((i("x"), i("q"), i("y")),)


def test_a_pattern_criterion_reads_the_subject_classes(nested):
    """A selection pattern on items about a B1: b1's item goes first though it was added last."""
    kb, pl, i = nested(ALT, "ex:x a ex:A ; ex:p ex:b2, ex:b1 . ex:b1 a ex:B1 . ex:b2 a ex:B2 .\n")
    b1_first = Criterion(CriterionKind.PATTERN, 10, pattern=Pattern("q of a B1", prop=i("q"),
                                                                      subject_classes=(Named(i("B1")),)))
    pl.strategy = Strategy("b1 first", (), (), (b1_first,))
    pl.start(i("x"))
    assert _items(kb, pl) == ["integrate b1 −q→ C", "integrate b2 −q→ D"]
    assert [pl.vector(it) for it in pl.agenda] == [(1,), (0,)]


def test_an_item_filed_for_sharing_follows_its_subjects_new_types(nested):
    """A ⊑ p some (D ⊓ q some C), C ⊑ q⁻ max 1, x's values Fs (D ⊑ F): b1's new C takes no other subject, so nothing is
    shared and b2's, b3's items stay filed by their subjects' types; classifying b2 a D moves its
    item to the D bucket (the indexes are checked at every step)."""
    room = "ex:C rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:q ] ; " \
           "owl:maxCardinality \"1\"^^xsd:nonNegativeInteger ] .\n"
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('p', both('ex:D', some('q', 'ex:C')))} .\n"
                       "ex:D rdfs:subClassOf ex:F .\n" + room,
                       SHARE_FACTS + "ex:b1 a ex:F . ex:b2 a ex:F . ex:b3 a ex:F .\n", decomposable=("q",))
    _run(pl, i("x"))
    assert [s.item for s in pl.steps] == [
        "classify b1 D", "decompose b1 −q→ C", "classify b2 D", "decompose b2 −q→ C", "classify b3 D",
        "decompose b3 −q→ C"]
    assert [kb.name(x) for x in pl.created] == ["C_1", "C_2", "C_3"]


# ------------------------------------------------------------------ third pass, the sample's survivors
def test_run_returns_the_steps(nested):
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('q', 'ex:C')} .\n", "ex:x a ex:A .\n")
    pl.start(i("x"))
    steps = pl.run()
    assert steps is pl.steps and [s.outcome for s in steps] == [Outcome.NO_VALUE, Outcome.NO_VALUE]
    assert pl.gave_up is not None


def test_add_local_counts_the_items_it_added(nested):
    kb, pl, i = nested(THREE, "ex:x a ex:A .\n")
    x = i("x")
    pairs = [pair for res in pl.r.unsatisfied_restrictions(x) for pair in pl.r.up_to_routes(x, res)]
    assert pl.add_local(pairs, (x, "cause"), 0) == 3
    assert pl.add_local(pairs, (x, "cause"), 0) == 0


def test_a_value_a_failed_attempt_took_is_not_taken_again(car):
    """Reasoner.forbidden (a later planning attempt): w2 must not be the car's wheel this time;
    the next candidate is."""
    kb, pl, i, N = car()
    item = Item(1, ItemKind.INTEGRATE, i("car"), i("hasWheel"), N("Wheel"), 1, 0, (i("car"), "cause"))
    assert kb.name(pl.choose_integrate(item, i("hasWheel"), N("Wheel"), [])) == "w2"
    pl.r.forbidden = frozenset({(i("w2"), inv(i("hasWheel")))})
    assert kb.name(pl.choose_integrate(item, i("hasWheel"), N("Wheel"), [])) == "w9"


def _pop_after_b1_is_replaced(kb, pl, i, expected: str) -> None:
    """x's p value b1 becomes b2; the next pop is ``expected``."""
    with kb.store.transaction():
        kb.store.remove(i("x"), i("p"), i("b1"))
        kb.store.add(i("x"), i("p"), i("b2"))
    got = pl.pop()
    assert got is not None and got.describe(kb) == expected


def test_an_item_no_longer_valid_is_replaced_by_what_its_cause_needs_now(nested):
    """x's p value b1 is replaced by b2: b1's item is not valid any more, and b2's is derived from
    the cause's restriction when b1's is popped."""
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('p', some('q', 'ex:C'))} .\n", "ex:x a ex:A ; ex:p ex:b1 .\nex:b2 a owl:NamedIndividual .\n")
    pl.start(i("x"))
    assert _items(kb, pl) == ["integrate b1 −q→ C"]
    _pop_after_b1_is_replaced(kb, pl, i, "integrate b2 −q→ C")


def test_re_derived_items_are_not_focus_checked(nested):
    """The focus is on q items about a B1; when b1 (a B1) is replaced by b2 (no B1), b1's item
    is not valid and b2's takes its place although b2's is out of the focus: it continues a
    requirement already on its way."""
    kb, pl, i = nested(f"ex:A rdfs:subClassOf {some('p', some('q', 'ex:C'))} .\n",
                       "ex:x a ex:A ; ex:p ex:b1 . ex:b1 a ex:B1 .\nex:b2 a owl:NamedIndividual .\n")
    pl.strategy = Strategy("b1s", (), (Pattern("q of a B1", prop=i("q"), subject_classes=(Named(i("B1")),)),), ())
    pl.start(i("x"))
    assert _items(kb, pl) == ["integrate b1 −q→ C"]
    _pop_after_b1_is_replaced(kb, pl, i, "integrate b2 −q→ C")


def test_siblings_are_found_past_items_of_other_kinds(nested):
    """x needs a q value in C, an r value (a decompose item) and a zq value in D (zq ⊑ q, D ⊑ C):
    the q item's sibling is the zq item, behind the decompose item, so the one step chooses a D
    and tells it through zq, which meets both."""
    kb, pl, i = nested("ex:zq a owl:ObjectProperty ; rdfs:subPropertyOf ex:q .\nex:D rdfs:subClassOf ex:C .\n"
                       f"ex:A rdfs:subClassOf {some('zq', 'ex:D')}, {some('r', 'ex:C')}, {some('q', 'ex:C')} .\n",
                       "ex:x a ex:A .\nex:c a ex:C .\nex:d a ex:D .\n", decomposable=("r",))
    pl.start(i("x"))
    assert _items(kb, pl) == ["integrate x −q→ C", "decompose x −r→ C", "integrate x −zq→ D"]
    _run(pl, i("x"))
    got = [(s.item, sorted(" ".join(kb.name(x) for x in t) for t in s.asserted)) for s in pl.steps
           if s.kind is ItemKind.INTEGRATE]
    assert got == [("integrate x −q→ C", ["x zq d"])]



def _first_step_with_method(nested, method, tbox: str, abox: str):
    """x's first step under a strategy whose perform rule gives x's q items to ``method``."""
    register_specification_method("test-method", method)
    try:
        kb, pl, i = nested(tbox, abox)
        pl.strategy = Strategy("t", (), (), (), perform=((Pattern("q", prop=i("q")), "test-method"),))
        pl._methods = [(pat, SPECIFICATION_METHODS[name]) for pat, name in pl.strategy.perform]
        pl.start(i("x"))
        st = pl.step()
    finally:
        SPECIFICATION_METHODS.pop("test-method", None)
    return kb, pl, i, st

def test_a_restricting_method_changes_the_domain_a_value_is_chosen_from(nested):
    """A specification method restricts x's q item from C to D: the value is a D."""
    def to_d(planner, item, p, dom, taken):
        return Restrict(Named(planner.kb.iri("ex:D")))
    kb, pl, i, st = _first_step_with_method(nested, to_d, f"ex:A rdfs:subClassOf {some('q', 'ex:C')} .\n",
                                            "ex:x a ex:A .\nex:c a ex:C .\nex:d a ex:D .\n")
    assert st is not None and st.outcome is Outcome.STEP and st.asserted == ((i("x"), i("q"), i("d")),)


def test_a_deferred_item_keeps_the_domain_inferred_for_it(nested):
    """q's range is D (⊑ C): the item "x −q→ C" is inferred to need a D; deferred by a method,
    it goes back on the agenda with that domain."""
    def later(planner, item, p, dom, taken):
        return Defer("later")
    kb, pl, i, st = _first_step_with_method(
        nested, later, f"ex:q rdfs:range ex:D .\nex:D rdfs:subClassOf ex:C .\nex:A rdfs:subClassOf {some('q', 'ex:C')} .\n",
        "ex:x a ex:A .\n")
    assert st is not None and st.outcome is Outcome.DEFERRED and st.domain == Named(i("D"))
    (it,) = list(pl.agenda)
    assert it.describe(kb) == "integrate x −q→ D" and it.inhibition == 1
