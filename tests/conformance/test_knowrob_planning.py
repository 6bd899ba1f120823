"""All 60 tests of the paper-era ``knowrob_planning.plt`` (reference §4.1), on planning_test.owl
plus knowrob.owl.

Test names are the original ones with a ``test_`` prefix; the original file repeats the names
``owl_satisfies_restriction_up_cardinality_values1`` (three times) and ``..._values2`` (twice),
those get the suffixes ``_a``, ``_b``, ``_c`` in file order.

"An instance of X" is a fresh individual whose only asserted type is X (Prolog
``rdf_instance_from_class``); it is removed after the test. The original checks up-to results
with ``member``; where the reference (§2.4, §4.1) states the complete result, the tests compare the
whole list, so that a spurious extra frontier statement fails too.

Named classes versus class-expression terms: the original passes named classes as RDF nodes but
restrictions, intersections and unions as *Prolog terms* (``restriction(P, some_values_from(C))``).
Its rule 0 (``owl_specialization_of``: "already an instance of D") requires ``atom(General)``, so
for a term only the identity check and the inner rules apply (reference §2.3). :func:`spec_term`
reproduces that call, ``Reasoner.specializable(s, d, outer=False)``; named classes go through
the full outer rule. The difference shows only in ``all_values2``, see there.
"""

from __future__ import annotations

from owlassembly.classexpr import And, Card, Only, Or, Some, Value, and_of, or_of
from owlassembly.reasoning.explain import Classify, Individual, Specify

CONTAINER = "kr:Container"
SINK = "kr:Sink"
HSO = "kr:HumanScaleObject"
SPATIAL = "kr:SpatialThing"
LOCALIZED = "kr:SpatialThing-Localized"
EVENT = "kr:Event"
DOUGH = "kr:Dough"
THING = "owl:Thing"


def tp(w) -> int:
    return w.i("planning_test:testProperty")


def tsr1(w) -> int:
    return w.i("planning_test:TestSomeRestr_1")


def tsr2(w) -> int:
    return w.i("planning_test:TestSomeRestr_2")


def tc1(w) -> int:
    return w.i("planning_test:TestContainer_1")


def spec_term(w, s, d) -> bool:
    """``owl_specializable(S, Term)`` for a description given as a Prolog term (no rule 0)."""
    return s == d or w.r.specializable(s, d, outer=False)


def some(w, cls: str):
    return Some(tp(w), w.c(cls))


def only(w, cls: str):
    return Only(tp(w), w.c(cls))


def card(w, lo: int, hi: int, cls: str):
    return Card(tp(w), lo, hi, w.c(cls))


def union(w, *names: str):
    """union_of([...]) as written, also with a single member (the original tests use those)."""
    return Or(tuple(w.c(n) for n in names))


def intersection(w, *names: str):
    return And(tuple(w.c(n) for n in names))


# ---------------------------------------------------------------- owl_most_specific

def test_owl_most_specific_specializations1(planning):
    w = planning
    assert w.r.tbox.most_specific([w.c(CONTAINER), w.c(SINK)])[0] == w.c(SINK)


def test_owl_most_specific_specializations2(planning):
    w = planning
    sols = w.r.tbox.most_specific([w.c(CONTAINER), w.c(HSO)])
    assert w.c(CONTAINER) in sols and w.c(HSO) in sols


def test_owl_most_specific_specializations3(planning):
    w = planning
    assert w.r.tbox.most_specific([w.c(SINK), w.c(HSO)])[0] == w.c(SINK)


def test_owl_most_specific_specializations4(planning):
    w = planning
    assert w.r.tbox.most_specific([w.c(SINK)]) == [w.c(SINK)]


# ---------------------------------------------------------------- owl_specializable

def test_owl_specializable_Instance_Cls1(planning):
    w = planning
    x = w.fresh(SPATIAL)
    assert w.r.specializable(x, w.c(CONTAINER))
    assert w.r.specializable(x, w.c(LOCALIZED))
    assert w.r.specializable(x, w.c(HSO))
    assert not w.r.specializable(x, w.c(EVENT))


def test_owl_specializable_Instance_Cls2(planning):
    # pins the strict ABox rule of the reference code (§2.3 rule 2): HumanScaleObject ⋢ Container
    w = planning
    x = w.fresh(CONTAINER)
    assert w.r.specializable(x, w.c(SPATIAL))
    assert w.r.specializable(x, w.c(SINK))
    assert not w.r.specializable(x, w.c(HSO))


def test_owl_specializable_Cls_Cls1(planning):
    w = planning
    assert w.r.specializable(w.c(SPATIAL), w.c(CONTAINER))
    assert w.r.specializable(w.c(SPATIAL), w.c(LOCALIZED))


def test_owl_specializable_Cls_Cls2(planning):
    w = planning
    assert w.r.specializable(w.c(CONTAINER), w.c(SPATIAL))
    assert w.r.specializable(w.c(LOCALIZED), w.c(SPATIAL))


def test_owl_specializable_intersection_of1(planning):
    w = planning
    x = w.fresh(SPATIAL)
    assert spec_term(w, x, intersection(w, CONTAINER, HSO))


def test_owl_specializable_intersection_of2(planning):
    w = planning
    x = w.fresh(CONTAINER)
    assert not w.r.specializable(x, w.c(HSO))
    assert not spec_term(w, x, intersection(w, CONTAINER, HSO))


def test_owl_specializable_union_of1(planning):
    w = planning
    x = w.fresh(CONTAINER)
    assert not w.r.specializable(x, w.c(HSO))
    assert spec_term(w, x, union(w, CONTAINER, HSO))


def test_owl_specializable_some_values1(planning):
    w = planning
    assert spec_term(w, tsr1(w), some(w, CONTAINER))
    assert spec_term(w, tsr2(w), some(w, CONTAINER))


def test_owl_specializable_some_values2(planning):
    w = planning
    assert spec_term(w, tsr1(w), some(w, SINK))
    assert spec_term(w, tsr2(w), some(w, SINK))


def test_owl_specializable_some_values3(planning):
    w = planning
    assert spec_term(w, tsr1(w), some(w, SPATIAL))
    assert spec_term(w, tsr2(w), some(w, SPATIAL))


def test_owl_specializable_some_values4(planning):
    # class-level rule: a sub-class of HumanScaleObject is also a Container (e.g. Sink)
    w = planning
    assert spec_term(w, tsr1(w), some(w, HSO))


def test_owl_specializable_some_values5(planning):
    # Dough has no Container sub-class
    w = planning
    assert not spec_term(w, tsr1(w), some(w, DOUGH))


def test_owl_specializable_some_values6(planning):
    w = planning
    x = w.fresh("planning_test:TestSomeRestrA")
    assert spec_term(w, x, some(w, SINK))


def test_owl_specializable_some_values7(planning):
    # blocked by the `testProperty only Container` range of TestSomeRestrA
    w = planning
    x = w.fresh("planning_test:TestSomeRestrA")
    assert not spec_term(w, x, some(w, DOUGH))


def test_owl_specializable_all_values1(planning):
    w = planning
    assert spec_term(w, tsr1(w), only(w, CONTAINER))
    assert spec_term(w, tsr1(w), only(w, SINK))


def test_owl_specializable_all_values2(planning):
    # SpatialThing is less specific than Container: the value TC_1 cannot be specialised to it
    # under the inner rule (§2.3, C ⊑ T fails)
    w = planning
    assert not spec_term(w, tsr1(w), only(w, SPATIAL))
    assert not spec_term(w, tsr1(w), only(w, HSO))
    # As an RDF node the first restriction passes rule 0, because TSR_1 already satisfies it
    # (TC_1 is a Container ⊑ SpatialThing). The second is no instance, so it stays false.
    assert w.r.is_instance(tsr1(w), only(w, SPATIAL))
    assert w.r.specializable(tsr1(w), only(w, SPATIAL))
    assert not w.r.specializable(tsr1(w), only(w, HSO))


def test_owl_specializable_all_values3(planning):
    # vacuous: a fresh TestSomeRestrA has no values
    w = planning
    x = w.fresh("planning_test:TestSomeRestrA")
    assert spec_term(w, x, only(w, HSO))
    assert spec_term(w, x, only(w, CONTAINER))


def test_owl_specializable_cardinality1(planning):
    w = planning
    assert spec_term(w, tsr1(w), card(w, 2, 2, CONTAINER))


def test_owl_specializable_cardinality2(planning):
    w = planning
    assert spec_term(w, tsr2(w), card(w, 1, 1, CONTAINER))


def test_owl_specializable_cardinality3(planning):
    w = planning
    assert spec_term(w, tsr2(w), card(w, 1, 1, SINK))


def test_owl_specializable_cardinality4(planning):
    w = planning
    assert not spec_term(w, tsr2(w), card(w, 2, 2, CONTAINER))


def test_owl_specializable_cardinality5(planning):
    w = planning
    assert not spec_term(w, tsr1(w), card(w, 2, 4, DOUGH))


def test_owl_specializable_has_value1(planning):
    w = planning
    w.fresh("planning_test:TestSomeRestrA")  # as in the original: an unrelated fresh individual
    assert spec_term(w, tsr1(w), Value(tp(w), tc1(w)))


def test_owl_specializable_has_value2(planning):
    w = planning
    w.fresh("planning_test:TestSomeRestrB")
    assert spec_term(w, tsr1(w), Value(tp(w), tc1(w)))


def test_owl_specializable_has_value3(planning):
    w = planning
    c1 = w.fresh(CONTAINER)
    assert spec_term(w, tsr1(w), Value(tp(w), c1))


def test_owl_specializable_has_value4(planning):
    # TestSomeRestrB: testProperty exactly 1 Container, and TSR_2 already has one
    w = planning
    c1 = w.fresh(CONTAINER)
    assert not spec_term(w, tsr2(w), Value(tp(w), c1))


# ---------------------------------------------------------------- owl_specialization_of

def test_owl_specialization_of_Class_Class1(planning):
    w = planning
    tb = w.r.tbox
    assert tb.is_subclass(w.c(CONTAINER), w.c(CONTAINER))
    assert tb.is_subclass(w.c(CONTAINER), w.c(SPATIAL))
    assert tb.is_subclass(w.c(SINK), w.c(CONTAINER))
    assert tb.is_subclass(w.c(SINK), w.c(HSO))


def test_owl_specialization_of_Class_Class2(planning):
    w = planning
    assert not w.r.tbox.is_subclass(w.c(SPATIAL), w.c(CONTAINER))


# ---------------------------------------------------------------- owl_satisfies_restriction_up_to

def test_owl_satisfies_restriction_up_to_class1(planning):
    w = planning
    assert w.r.up_to(tc1(w), w.c(SINK)) == [Classify(tc1(w), w.c(SINK))]


def test_owl_satisfies_restriction_up_to_class2(planning):
    w = planning
    assert w.r.up_to(tc1(w), w.c(CONTAINER)) == []


def test_owl_satisfies_restriction_up_to_intersection1(planning):
    # Container cannot be specialised to HumanScaleObject (strict ABox rule)
    w = planning
    assert w.r.up_to(tc1(w), intersection(w, CONTAINER, HSO)) == []


def test_owl_satisfies_restriction_up_to_intersection2(planning):
    w = planning
    x = w.fresh(SPATIAL)
    got = w.r.up_to(x, intersection(w, CONTAINER, HSO))
    assert sorted(got, key=repr) == sorted([Classify(x, w.c(CONTAINER)), Classify(x, w.c(HSO))], key=repr)


def test_owl_satisfies_restriction_up_to_intersection3(planning):
    w = planning
    assert w.r.up_to(tc1(w), intersection(w, CONTAINER)) == []
    assert w.r.up_to(tc1(w), and_of(w.c(CONTAINER))) == []


def test_owl_satisfies_restriction_up_to_union1(planning):
    w = planning
    assert w.r.up_to(tc1(w), union(w, SINK, HSO)) == [Classify(tc1(w), w.c(SINK))]


def test_owl_satisfies_restriction_up_to_union2(planning):
    w = planning
    assert w.r.up_to(tc1(w), union(w, CONTAINER)) == []
    assert w.r.up_to(tc1(w), or_of(w.c(CONTAINER))) == []


def test_owl_satisfies_restriction_up_to_union3(planning):
    w = planning
    assert w.r.up_to(tc1(w), union(w, CONTAINER, HSO)) == []


def test_owl_satisfies_restriction_up_to_union4(planning):
    # a Container cannot become a HumanScaleObject (strict ABox rule)
    w = planning
    assert w.r.up_to(tc1(w), union(w, HSO)) == []
    assert w.r.up_to(tc1(w), or_of(w.c(HSO))) == []


def test_owl_satisfies_restriction_up_to_union5(planning):
    w = planning
    x = w.fresh(SPATIAL)
    assert w.r.up_to(x, union(w, HSO)) == [Classify(x, w.c(HSO))]
    assert w.r.up_to(x, or_of(w.c(HSO))) == [Classify(x, w.c(HSO))]


def test_owl_satisfies_restriction_up_to_union6(planning):
    w = planning
    x = w.fresh(THING)
    got = w.r.up_to(x, union(w, HSO, EVENT))
    assert got == [Classify(x, w.c(HSO)), Classify(x, w.c(EVENT))]


def test_owl_satisfies_restriction_up_to_has_value1(planning):
    w = planning
    x = w.fresh(THING)
    assert w.r.up_to(x, Value(tp(w), tc1(w))) == [Specify(x, tp(w), Individual(tc1(w)), 1)]


def test_owl_satisfies_restriction_up_to_has_value2(planning):
    w = planning
    assert w.r.up_to(tsr1(w), Value(tp(w), tc1(w))) == []


def test_owl_satisfies_restriction_up_to_all_values1(planning):
    # the guard TSR_1 ≫ (only Event) fails: TC_1 cannot become an Event
    w = planning
    assert not spec_term(w, tsr1(w), only(w, EVENT))
    assert w.r.up_to(tsr1(w), only(w, EVENT)) == []


def test_owl_satisfies_restriction_up_to_all_values2(planning):
    w = planning
    assert w.r.up_to(tsr1(w), only(w, SINK)) == [Classify(tc1(w), w.c(SINK))]


def test_owl_satisfies_restriction_up_to_all_values4(planning):
    w = planning
    assert w.r.up_to(tsr1(w), only(w, CONTAINER)) == []


def test_owl_satisfies_restriction_up_to_all_values5(planning):
    # no values: nothing to explain
    w = planning
    x = w.fresh(THING)
    assert w.r.up_to(x, only(w, CONTAINER)) == []


def test_owl_satisfies_restriction_up_to_some_values1(planning):
    w = planning
    x = w.fresh(THING)
    assert w.r.up_to(x, some(w, CONTAINER)) == [Specify(x, tp(w), w.c(CONTAINER), 1)]


def test_owl_satisfies_restriction_up_to_some_values2(planning):
    w = planning
    assert w.r.up_to(tsr1(w), some(w, CONTAINER)) == []


def test_owl_satisfies_restriction_up_to_some_values3(planning):
    w = planning
    assert w.r.up_to(tsr1(w), some(w, SINK)) == [Classify(tc1(w), w.c(SINK))]


def test_owl_satisfies_restriction_up_to_some_values5(planning):
    w = planning
    inner = Value(tp(w), tc1(w))
    got = w.r.up_to(tsr1(w), Some(tp(w), inner))
    assert got == [Specify(tc1(w), tp(w), Individual(tc1(w)), 1)]


def test_owl_satisfies_restriction_up_to_some_values4(planning):
    # not allowed: TestSomeRestrA restricts testProperty to Containers
    w = planning
    assert w.r.up_to(tsr1(w), some(w, DOUGH)) == []


def test_owl_satisfies_restriction_up_to_some_values7(planning):
    # "exactly 1 Container" still allows values of other types
    w = planning
    assert w.r.up_to(tsr2(w), some(w, HSO)) == [Specify(tsr2(w), tp(w), w.c(HSO), 1)]


def test_owl_satisfies_restriction_up_cardinality_values1_a(planning):
    w = planning
    got = w.r.up_to(tsr1(w), card(w, 2, 2, CONTAINER))
    assert got == [Specify(tsr1(w), tp(w), w.c(CONTAINER), 1)]


def test_owl_satisfies_restriction_up_cardinality_values2_a(planning):
    w = planning
    got = w.r.up_to(tsr1(w), card(w, 3, 3, CONTAINER))
    assert got == [Specify(tsr1(w), tp(w), w.c(CONTAINER), 2)]


def test_owl_satisfies_restriction_up_cardinality_values2_b(planning):
    w = planning
    got = w.r.up_to(tsr1(w), card(w, 2, 3, CONTAINER))
    assert got == [Specify(tsr1(w), tp(w), w.c(CONTAINER), 1)]


def test_owl_satisfies_restriction_up_cardinality_values1_b(planning):
    # not allowed: the testProperty range of TestSomeRestr_1 is Container
    w = planning
    assert w.r.up_to(tsr1(w), card(w, 1, 1, DOUGH)) == []


def test_owl_satisfies_restriction_up_cardinality_values1_c(planning):
    # "exactly 1" cannot become "exactly 2"
    w = planning
    assert w.r.up_to(tsr2(w), card(w, 2, 2, CONTAINER)) == []
