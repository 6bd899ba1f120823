"""The planner's parts (paper §5.3) as units on a tiny car TBox written in the test, with a
strategy built in the test: fresh individual names, item kinds and keys, patterns, focus,
selection vectors, property specialisation, the types of new values, domain comparison and domain
inference. Each test takes milliseconds. Part of the fast test set of ``make mutate``."""

from __future__ import annotations

import itertools
from collections import Counter

import pytest

from owlassembly import nextfree
from owlassembly.agenda import Criterion, CriterionKind, ItemKind, Pattern
from owlassembly.agenda.items import Item
from owlassembly.agenda.planner import Outcome, Planner, _Buckets, _cause_key, _reserves, fresh_individual
from owlassembly.agenda.strategy import Strategy
from owlassembly.assembly.planning import plan
from owlassembly.classexpr import And, Named, Or, Some, Value, inv
from owlassembly.models import generate as G
from owlassembly.reasoning.explain import Classify, Detach, Individual, Individuals, Specify

TBOX = """\
ex:hasPart a owl:ObjectProperty .
ex:hasEngine a owl:ObjectProperty ; rdfs:subPropertyOf ex:hasPart .
ex:hasWheel a owl:ObjectProperty ; rdfs:subPropertyOf ex:hasPart ; rdfs:range ex:Wheel .
ex:hasFrontWheel a owl:ObjectProperty ; rdfs:subPropertyOf ex:hasWheel .
ex:mounts a owl:ObjectProperty, owl:InverseFunctionalProperty .
ex:mountsTight a owl:ObjectProperty ; rdfs:subPropertyOf ex:mounts .
ex:paint a owl:ObjectProperty .
ex:Part a owl:Class .
ex:Wheel a owl:Class ; rdfs:subClassOf ex:Part .
ex:Engine a owl:Class ; rdfs:subClassOf ex:Part .
ex:Diesel a owl:Class ; rdfs:subClassOf ex:Engine .
ex:Petrol a owl:Class ; rdfs:subClassOf ex:Engine .
ex:Heavy a owl:Class .
ex:Colour a owl:Class .
ex:Car a owl:Class ; rdfs:subClassOf
    [ a owl:Restriction ; owl:onProperty ex:hasEngine ; owl:someValuesFrom ex:Engine ],
    [ a owl:Restriction ; owl:onProperty ex:hasWheel ; owl:minQualifiedCardinality "2"^^xsd:nonNegativeInteger ;
      owl:onClass ex:Wheel ] .
ex:Racer a owl:Class ; rdfs:subClassOf ex:Car,
    [ a owl:Restriction ; owl:onProperty ex:hasFrontWheel ; owl:qualifiedCardinality "2"^^xsd:nonNegativeInteger ;
      owl:onClass ex:Wheel ],
    [ a owl:Restriction ; owl:onProperty ex:mountsTight ; owl:hasValue ex:w9 ],
    [ a owl:Restriction ; owl:onProperty ex:mountsTight ; owl:maxQualifiedCardinality "3"^^xsd:nonNegativeInteger ;
      owl:onClass ex:Part ] .
ex:car a ex:Car, owl:NamedIndividual ; ex:hasWheel ex:w1 .
ex:racer a ex:Racer, owl:NamedIndividual .
ex:w1 a ex:Wheel . ex:w2 a ex:Wheel . ex:w9 a ex:Wheel .
ex:e1 a ex:Diesel .
ex:Car_1 a ex:Car .
"""


def _strategy(kb, focus=(), selection=()) -> Strategy:
    return Strategy("test", (kb.iri("ex:hasPart"),), tuple(focus), tuple(selection))


@pytest.fixture
def car(small_kb):
    """``car(focus=(), selection=(), extra="") -> (kb, planner, name -> id, name -> Named)``."""
    def make(focus=(), selection=(), extra: str = "", reasoner=None):
        kb = small_kb(TBOX + extra)
        pl = Planner(kb, _strategy(kb, focus, selection), reasoner)
        return kb, pl, (lambda n: kb.iri(f"ex:{n}")), (lambda n: Named(kb.iri(f"ex:{n}")))
    return make


# ---------------------------------------------------------------------------- fresh individuals
def test_fresh_individuals_take_the_first_free_number(car):
    kb, pl, i, N = car()
    # Car_1 is in a triple: taken
    new, n = fresh_individual(kb, i("Car"))
    assert (kb.name(new), n) == ("Car_2", 2)
    # counting on from a given counter
    new, n = fresh_individual(kb, i("Car"), 5)
    assert (kb.name(new), n) == ("Car_6", 6)
    assert kb.text(new) == kb.text(i("Car")) + "_6"
    # a name interned but in no triple (an attempt rolled back) is free again; one used as an
    # object only is taken
    kb.terms.iri(kb.text(i("Car")) + "_2")
    kb.store.add(i("car"), i("paint"), kb.terms.iri(kb.text(i("Colour")) + "_1"))
    assert kb.name(fresh_individual(kb, i("Car"))[0]) == "Car_2"
    assert kb.name(fresh_individual(kb, i("Colour"))[0]) == "Colour_2"
    # the planner counts on from its last new individual
    assert [kb.name(pl.new_individual(i("Wheel"))) for _ in range(2)] == ["Wheel_1", "Wheel_2"]
    kb.store.add(kb.terms.iri(kb.text(i("Wheel")) + "_9"), kb.RDF_TYPE, i("Wheel"))
    assert kb.name(pl.new_individual(i("Engine"))) == "Engine_3"


# ------------------------------------------------------------------------------ items and keys
def test_cause_keys_and_reservations(car):
    kb, pl, i, N = car()
    cause = (i("car"), Some(i("hasEngine"), N("Engine")))
    it = Item(7, ItemKind.DECOMPOSE, i("car"), i("hasEngine"), N("Engine"), 1, 0, cause)
    assert _cause_key(cause) == cause
    assert _cause_key(it) == ("item", 7)
    assert not _reserves(it)
    assert _reserves(it.evolve(prop=inv(i("hasEngine"))))
    assert not _reserves(it.evolve(kind=ItemKind.INTEGRATE, prop=inv(i("hasEngine"))))


def test_buckets_file_items_by_types():
    b = _Buckets()
    one = Item(1, ItemKind.INTEGRATE, 10, 3, Named(4), 1, 0, None)
    two = Item(2, ItemKind.INTEGRATE, 11, 3, Named(4), 1, 0, None)
    b.put(one, (5,))
    b.put(two, (5,))
    assert b.by_types == {(5,): {1: one, 2: two}} and b.where == {1: (5,), 2: (5,)}
    b.put(one, (5,))            # same types: stays, in its place (the order decisions are shared in)
    assert b.by_types == {(5,): {1: one, 2: two}} and list(b.by_types[(5,)]) == [1, 2]
    one2 = one.evolve(card=2)   # a new version of the item (its card changed on the agenda)
    b.put(one2, (5,))
    assert list(b.by_types[(5,)].items()) == [(1, one2), (2, two)]
    lone = Item(3, ItemKind.INTEGRATE, 12, 3, Named(4), 1, 0, None)
    b.put(lone, (7,))
    b.put(Item(4, ItemKind.INTEGRATE, 13, 3, Named(4), 1, 0, None), (8,))
    b.put(lone.evolve(card=3), (7,))  # alone in its bucket: the bucket keeps its place too
    assert list(b.by_types) == [(5,), (7,), (8,)]
    b.drop(3)
    b.drop(4)
    b.put(one, (5,))
    b.put(one, (6,))            # other types: moves
    assert b.by_types == {(5,): {2: two}, (6,): {1: one}} and b.where[1] == (6,)
    b.drop(1)
    assert b.by_types == {(5,): {2: two}} and 1 not in b.where
    b.drop(1)                   # not filed: nothing happens
    b.drop(2)
    assert b.by_types == {} and b.where == {}


def test_item_kinds_keys_and_wrapping(car):
    kb, pl, i, N = car()
    car_, cause = i("car"), (i("car"), Some(i("hasEngine"), N("Engine")))
    assert pl.decomposable(i("hasEngine")) and pl.decomposable(i("hasPart"))
    assert not pl.decomposable(i("mounts")) and not pl.decomposable(i("mounts"))  # cached answer
    cases = [
        (Classify(car_, N("Racer")), ItemKind.CLASSIFY, kb.RDF_TYPE, N("Racer"), 1),
        (Specify(car_, i("hasEngine"), N("Engine"), 1), ItemKind.DECOMPOSE, i("hasEngine"), N("Engine"), 1),
        (Specify(car_, i("mounts"), N("Part"), 3), ItemKind.INTEGRATE, i("mounts"), N("Part"), 3),
        (Detach(car_, i("hasWheel"), Individual(i("w1")), 2), ItemKind.DETACH, i("hasWheel"), Individual(i("w1")), 2),
    ]
    for n, (e, kind, prop, dom, card) in enumerate(cases):
        assert pl._kind_of(e) is kind
        key = pl._key_of(e, cause)
        assert key == (kind, car_, prop, dom, cause)
        it = pl.wrap(e, cause, 4, local=(car_, N("Car")), inner=(i("e1"), N("Engine")))
        assert (it.serial, it.kind, it.subject, it.prop, it.domain, it.card, it.depth, it.cause, it.local, it.inner) == \
            (2 * n + 1, kind, car_, prop, dom, card, 4, cause, (car_, N("Car")), (i("e1"), N("Engine")))
        assert it.key() == key and it.inhibition == 0
        assert pl.wrap(e, it, 0).cause is it and pl._key_of(e, it) == (kind, car_, prop, dom, ("item", it.serial))
    assert pl.serial == 8


# ------------------------------------------------------------------------- patterns and focus
def test_patterns_match_kind_subject_property_and_domain(car):
    kb, pl, i, N = car()
    car_, racer = i("car"), i("racer")
    integ = Item(1, ItemKind.INTEGRATE, car_, i("hasFrontWheel"), N("Wheel"), 1, 0, None)
    classify = Item(2, ItemKind.CLASSIFY, car_, kb.RDF_TYPE, N("Racer"), 1, 0, None)
    m = pl.matches
    assert m(integ, Pattern(prop=i("hasWheel")), car_)                   # a sub-property matches
    assert not m(integ, Pattern(prop=i("hasEngine")), car_)
    assert not m(integ, Pattern(), car_)                                 # no property: rdf:type only
    assert m(classify, Pattern(), car_) and m(classify, Pattern(kinds=(ItemKind.CLASSIFY,)), car_)
    assert not m(integ, Pattern(kinds=(ItemKind.DECOMPOSE,), prop=i("hasWheel")), car_)
    assert m(integ, Pattern(kinds=(ItemKind.DECOMPOSE, ItemKind.INTEGRATE), prop=i("hasWheel")), car_)
    # the subject: an individual, or classes it must be an instance of (not checked without one)
    assert m(integ, Pattern(subject=car_, prop=i("hasWheel")), car_)
    assert not m(integ, Pattern(subject=racer, prop=i("hasWheel")), car_)
    assert m(integ, Pattern(subject=racer, prop=i("hasWheel")), None)
    assert m(integ, Pattern(subject_classes=(N("Car"),), prop=i("hasWheel")), car_)
    assert not m(integ, Pattern(subject_classes=(N("Car"), N("Racer")), prop=i("hasWheel")), car_)
    assert m(integ, Pattern(subject_classes=(N("Car"), N("Racer")), prop=i("hasWheel")), racer)
    assert m(integ, Pattern(subject_classes=(N("Racer"),), prop=i("hasWheel")), None)
    # the domain: specializable to the pattern's, or individuals that are instances of it
    wheel = Pattern(prop=i("hasWheel"), domain=N("Wheel"))
    assert m(integ, wheel, car_) and not m(integ, Pattern(prop=i("hasWheel"), domain=N("Engine")), car_)
    assert m(integ.evolve(domain=N("Part")), wheel, car_)      # Part can still become a Wheel
    assert not m(integ.evolve(domain=N("Heavy")), wheel, car_)
    assert m(integ.evolve(domain=Individual(i("w1"))), wheel, car_)
    assert not m(integ.evolve(domain=Individual(i("e1"))), wheel, car_)
    assert m(integ.evolve(domain=Individuals((i("w1"), i("w2")))), wheel, car_)
    assert not m(integ.evolve(domain=Individuals((i("w1"), i("e1")))), wheel, car_)


def test_focus(car):
    kb, pl, i, N = car()
    engine = Item(1, ItemKind.DECOMPOSE, i("car"), i("hasEngine"), N("Engine"), 1, 0, None)
    assert pl.in_focus(engine)                                   # no focus: everything
    pl.strategy = _strategy(kb, focus=[Pattern(prop=i("hasWheel")), Pattern(prop=i("mounts"), subject_classes=(N("Racer"),))])
    wheel = Item(1, ItemKind.INTEGRATE, i("car"), i("hasFrontWheel"), N("Wheel"), 1, 0, None)
    assert pl.in_focus(wheel)
    assert not pl.in_focus(wheel.evolve(prop=i("hasEngine")))
    assert pl.in_focus(wheel.evolve(subject=i("racer"), prop=i("mounts")))
    assert not pl.in_focus(wheel.evolve(prop=i("mounts")))
    # an item through an inverse property is in focus when the item it stands for, seen from
    # its value's side, would be: w1 −hasWheel⁻→ Car is the car's hasWheel item
    back = Item(2, ItemKind.DECOMPOSE, i("w1"), inv(i("hasWheel")), N("Car"), 1, 0, None)
    assert pl.in_focus(back)
    assert not pl.in_focus(back.evolve(prop=inv(i("hasEngine"))))
    assert not pl.in_focus(back.evolve(subject=i("w1"), prop=i("hasEngine")))


def test_focused_properties_are_followed_from_the_root(car):
    kb, pl, i, N = car(extra=(
        "ex:car ex:mounts ex:m1 . ex:m1 ex:paint ex:red . ex:x1 ex:mountsTight ex:car . ex:car ex:paint ex:blue .\n"
        "ex:w1 ex:hasEngine ex:e1 . ex:e9 ex:hasPart ex:car . ex:car ex:hasWheel \"label\" .\n"))
    pl.strategy = _strategy(kb, focus=[Pattern(prop=i("mounts"))])
    assert pl._focused_prop(i("mountsTight")) and pl._focused_prop(i("mounts"))
    assert not pl._focused_prop(i("paint")) and not pl._focused_prop(i("hasPart"))
    # through focused and decomposable properties, both ways, breadth first; no literal, no paint
    assert [kb.name(x) for x in pl._linked(i("car"))] == ["car", "e9", "w1", "m1", "x1", "e1"]


# ------------------------------------------------------------------------------- selection
def test_the_selection_vector_has_one_value_per_criterion(car):
    kb, pl, i, N = car()
    crit = [Criterion(CriterionKind.INHIBITION, 9), Criterion(CriterionKind.CONTINUITY, 8),
            Criterion(CriterionKind.DEPTH, 7), Criterion(CriterionKind.PATTERN, 6, Pattern(prop=i("hasWheel"))),
            Criterion(CriterionKind.CUSTOM, 5, func=lambda planner, item: item.card * 10)]
    kb, pl, i, N = car(selection=crit)
    it = Item(1, ItemKind.INTEGRATE, i("car"), i("hasWheel"), N("Wheel"), 2, 3, None, inhibition=4)
    pl.last_subject = i("car")
    assert pl.vector(it) == (-4, 1, 3, 1, 20)
    pl.last_subject = i("racer")
    assert pl.vector(it.evolve(prop=i("hasEngine"), card=1, depth=0, inhibition=0)) == (0, 0, 0, 0, 10)
    # integrate items first: ranked right after the inhibition criteria
    pl.integrate_first = True
    assert pl.vector(it) == (-4, 1, 0, 3, 1, 20)
    assert pl.vector(it.evolve(kind=ItemKind.DECOMPOSE)) == (-4, 0, 0, 3, 1, 20)
    kb, pl, i, N = car(selection=[Criterion(CriterionKind.INHIBITION, 9), Criterion(CriterionKind.INHIBITION, 8),
                                  Criterion(CriterionKind.DEPTH, 1)])
    pl.integrate_first = True
    assert pl.vector(it) == (-4, -4, 1, 3)
    kb, pl, i, N = car(selection=[Criterion(CriterionKind.DEPTH, 1)])
    pl.integrate_first = True
    assert pl.vector(it) == (1, 3)
    kb, pl, i, N = car()
    pl.integrate_first = True
    assert pl.vector(it) == (1,) and pl.vector(it.evolve(kind=ItemKind.CLASSIFY)) == (0,)


# ---------------------------------------------------------------------- property specialisation
def test_the_most_specific_restricted_sub_property_is_asserted(car):
    kb, pl, i, N = car(extra="ex:racer ex:hasWheel ex:w1 .\nex:e2 a ex:Petrol .\n")
    sp = pl.specialise_property
    racer, car_ = i("racer"), i("car")
    # Racer: hasFrontWheel exactly 2 Wheel (a Card with min > 0): a wheel is a front wheel
    assert sp(racer, i("hasWheel"), i("w2")) == i("hasFrontWheel")
    assert sp(racer, i("hasPart"), i("w2")) == i("hasFrontWheel")
    assert sp(racer, i("hasPart"), i("e1")) == i("hasEngine")      # Car ⊑ hasEngine some Engine
    assert sp(racer, i("hasFrontWheel"), i("w2")) == i("hasFrontWheel")  # the property itself
    assert sp(racer, i("hasPart"), i("racer")) == i("hasPart")     # no restriction fits: itself
    assert sp(car_, i("hasWheel"), i("w2")) == i("hasWheel")        # a Car has no front-wheel restriction
    assert sp(car_, i("hasPart"), i("w2")) == i("hasWheel")
    # hasValue: only the value itself; a max cardinality asks for nothing
    assert sp(racer, i("mounts"), i("w9")) == i("mountsTight")
    assert sp(racer, i("mounts"), i("w2")) == i("mounts")
    # the orientation of an inverse property: s −p⁻→ o is o −p'→ s
    assert pl._orient(i("w2"), inv(i("hasWheel")), racer) == (racer, i("hasFrontWheel"), i("w2"))
    assert pl._orient(racer, i("hasWheel"), i("w2")) == (racer, i("hasFrontWheel"), i("w2"))


# --------------------------------------------------------------------------- new values
def test_the_types_of_a_new_value(car):
    kb, pl, i, N = car(extra="ex:big a ex:Car, ex:Heavy .\n")
    item = Item(1, ItemKind.DECOMPOSE, i("car"), i("hasWheel"), N("Part"), 1, 0, None)
    dt = pl.decompose_types
    # the domain, then the ranges of the property on the subject (not owl:Thing, no restriction)
    assert dt(item, i("hasWheel"), N("Part")) == [N("Part"), N("Wheel")]
    assert dt(item, i("hasWheel"), N("Wheel")) == [N("Wheel")]
    assert dt(item, i("hasEngine"), And((N("Engine"), N("Heavy"), Some(i("paint"), N("Colour"))))) == \
        [N("Engine"), N("Heavy")]
    union = Or((N("Diesel"), N("Petrol")))
    assert dt(item, i("hasEngine"), union) == [union]
    assert dt(item, i("hasEngine"), Some(i("paint"), N("Colour"))) == []
    assert dt(item, i("paint"), Some(i("paint"), N("Colour"))) == []
    # a union is committed to its most specific common named ancestor
    assert pl._commit_union(union) == N("Engine")
    assert pl._commit_union(Or((N("Diesel"), N("Wheel")))) == N("Part")
    assert pl._commit_union(Or((N("Diesel"), N("Colour")))) == kb.tbox.THING
    assert pl._commit_union(N("Diesel")) == N("Diesel")


def test_a_new_value_is_typed_with_every_class_not_implied(car):
    kb, pl, i, N = car()
    st, rdf_type = kb.store, kb.RDF_TYPE

    def types(x):
        return sorted(kb.name(o) for o in st.objects(x, rdf_type))
    with st.transaction():
        a = pl.create_value([N("Part"), N("Wheel"), N("Heavy"), Some(i("paint"), N("Colour"))])
        b = pl.create_value([Or((N("Diesel"), N("Petrol")))])
        c = pl.create_value([])
        d = pl.create_value([N("Engine"), Or((N("Diesel"), N("Petrol"))), N("Heavy")])
    assert (kb.name(a), types(a)) == ("Wheel_1", ["Heavy", "Wheel"])
    assert (kb.name(b), types(b)) == ("Engine_2", ["Engine"])
    assert (kb.name(c), types(c)) == ("Thing_3", ["Thing"])
    assert (kb.name(d), types(d)) == ("Engine_4", ["Engine", "Heavy"])
    assert pl.created == [a, b, c, d]


# ------------------------------------------------------------------------------ domains
def test_domains_compare_by_specializability(car):
    kb, pl, i, N = car(extra="ex:p1 a ex:Part .\n")
    ds = pl.domain_spec
    w1, w2, e1, p1 = (Individual(i(n)) for n in ("w1", "w2", "e1", "p1"))
    assert ds(N("Part"), N("Wheel")) and not ds(N("Wheel"), N("Engine"))
    assert ds(w1, w1) and not ds(w1, w2)                     # individuals: the same one
    assert ds(p1, N("Wheel")) and not ds(w1, N("Engine"))    # an individual specializable to a class
    assert ds(N("Part"), w1) and ds(N("Wheel"), p1) and not ds(N("Engine"), w1)
    assert ds(Individuals((i("w2"), i("w1"))), w1) and not ds(Individuals((i("w2"), i("e1"))), w1)
    assert ds(w1, Individuals((i("w2"), i("w1")))) and not ds(e1, Individuals((i("w2"), i("w1"))))
    assert ds(N("Engine"), Individuals((i("w2"), i("e1")))) and not ds(N("Engine"), Individuals((i("w1"), i("w2"))))


def test_the_domain_of_an_item_is_inferred_from_its_siblings(car):
    kb, pl, i, N = car(extra="ex:Racer rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:hasPart ; "
                       "owl:allValuesFrom ex:Part ] .\n")
    racer = i("racer")
    mk = lambda n, prop, dom, kind=ItemKind.INTEGRATE: Item(n, kind, racer, prop, dom, 1, 0, None)
    wheel = mk(1, i("hasWheel"), N("Part"))
    # the range of the property on the subject narrows the domain (hasWheel rdfs:range Wheel)
    assert pl.infer_domain(wheel, [wheel]) == (i("hasWheel"), N("Wheel"))
    # siblings: the most specific property among them and the most specific domain
    front = mk(2, i("hasFrontWheel"), N("Wheel"))
    part = mk(3, i("hasPart"), N("Part"))
    assert pl.infer_domain(part, [part, front]) == (i("hasFrontWheel"), N("Wheel"))
    # Racer ⊑ hasPart only Part, refined (reference §2.1 step 2) to the one leaf of Part that a
    # Racer must have: Wheel (hasFrontWheel exactly 2 Wheel)
    assert pl.infer_domain(part, [part]) == (i("hasPart"), N("Wheel"))
    on_car = part.evolve(subject=i("car"))
    assert pl.infer_domain(on_car, [on_car]) == (i("hasPart"), N("Part"))
    # an individual domain wins
    decided = mk(4, i("hasWheel"), Individual(i("w2")))
    assert pl.infer_domain(part, [part, decided]) == (i("hasWheel"), Individual(i("w2")))
    assert pl.infer_domain(part, [decided, part]) == (i("hasWheel"), Individual(i("w2")))
    # a restriction domain: the range of its property's inverse on its filler
    restr = mk(5, i("hasPart"), Some(inv(i("hasWheel")), N("Car")))
    assert pl.infer_domain(restr, [restr]) == (i("hasPart"), N("Wheel"))
    value = mk(6, i("paint"), Value(i("paint"), i("w1")))
    assert pl.infer_domain(value, [value]) == (i("paint"), Value(i("paint"), i("w1")))
    anything = mk(7, i("paint"), Some(i("paint"), kb.tbox.THING))
    assert pl.infer_domain(anything, [anything]) == (i("paint"), Some(i("paint"), kb.tbox.THING))
    thing = mk(8, i("paint"), kb.tbox.THING)
    assert pl.infer_domain(thing, [thing]) == (i("paint"), kb.tbox.THING)
    # classify and detach items keep theirs
    cl = mk(9, kb.RDF_TYPE, N("Racer"), ItemKind.CLASSIFY)
    assert pl.infer_domain(cl, [cl, wheel]) == (kb.RDF_TYPE, N("Racer"))
    det = mk(10, i("hasWheel"), Individual(i("w1")), ItemKind.DETACH)
    assert pl.infer_domain(det, [det, wheel]) == (i("hasWheel"), Individual(i("w1")))


def test_inverse_functional_values_taken_elsewhere(car):
    kb, pl, i, N = car(extra="ex:car ex:mountsTight ex:w2 .\n")
    racer, car_ = i("racer"), i("car")
    assert pl._ifp_taken(racer, i("mounts"), i("w2"))        # the car mounts w2 (a sub-property)
    assert not pl._ifp_taken(car_, i("mounts"), i("w2"))     # by the subject itself
    assert not pl._ifp_taken(racer, i("mounts"), i("w1"))
    assert not pl._ifp_taken(racer, i("hasWheel"), i("w2"))  # not inverse-functional
    assert pl._ifp_taken(i("w2"), inv(i("mounts")), racer)  # w2 −mounts⁻→ racer is racer −mounts→ w2
    assert not pl._ifp_taken(i("w2"), inv(i("mounts")), car_)
    assert pl._ifp_holders(i("mountsTight"), i("w2")) == {car_}
    assert pl._ifp_holders(i("mounts"), i("w2")) == {car_}
    assert pl._ifp_holders(i("hasWheel"), i("w1")) == set()
    # decomposing w −mounts⁻→ new: w2 is already mounted, w1 is not
    assert pl._ifp_object_taken(i("w2"), inv(i("mounts")))
    assert not pl._ifp_object_taken(i("w1"), inv(i("mounts")))
    assert not pl._ifp_object_taken(i("w1"), inv(i("hasWheel")))   # car has w1, not inverse-functional


# ------------------------------------------------------------------------- performing items
def test_an_integrate_item_whose_domain_stays_a_restriction_is_restricted_not_specified(car):
    kb, pl, i, N = car()
    car_ = i("car")
    dom = Some(i("paint"), kb.tbox.THING)
    cause = (car_, dom)
    item = Item(5, ItemKind.INTEGRATE, car_, i("paint"), dom, 1, 2, cause)
    pl.steps.append(None)  # the step's index counts the steps before it
    step = pl.perform(item)
    assert (step.index, step.item, step.kind, step.subject, step.prop, step.domain, step.cause, step.outcome,
            step.asserted, step.retracted, step.selection, step.note) == \
        (2, "integrate car −paint→ paint some Thing", ItemKind.INTEGRATE, car_, i("paint"), dom,
         "car ⊑ paint some Thing", Outcome.RESTRICTED, (), (), (), "domain restricted")
    # the item goes back on the agenda with the computed domain (here: the same restriction)
    back = pl.agenda.current(5)
    assert back is not None and back.domain == dom and back.depth == 2 and pl._present(back.key())
    assert not pl.failing and pl.gave_up is None


def test_a_restricted_item_takes_the_restriction_computed_from_its_siblings(car):
    """car −paint→ Thing with a sibling −paint→ (paint value w1) on the agenda: the computed domain
    is the sibling's restriction, not atomic, so the item goes back with it as its domain."""
    kb, pl, i, N = car()
    car_, paint = i("car"), i("paint")
    value = Value(paint, i("w1"))
    cause = (car_, Some(paint, kb.tbox.THING))
    pl.insert(Item(6, ItemKind.INTEGRATE, car_, paint, value, 1, 2, cause))
    item = Item(5, ItemKind.INTEGRATE, car_, paint, kb.tbox.THING, 1, 2, cause)
    step = pl.perform(item)
    assert step.outcome is Outcome.RESTRICTED and step.asserted == ()
    back = pl.agenda.current(5)
    assert back is not None and back.domain == value and pl._present(back.key())


def test_siblings_are_found_past_items_of_another_kind(car):
    """On car's agenda, in order: a classify item, the item itself and a hasFrontWheel item: the
    siblings of a hasWheel item are itself and the hasFrontWheel item, whatever lies between."""
    kb, pl, i, N = car()
    car_ = i("car")
    cause = (car_, Some(i("hasPart"), N("Part")))
    classify = Item(1, ItemKind.CLASSIFY, car_, kb.RDF_TYPE, N("Racer"), 1, 0, cause)
    wheel = Item(2, ItemKind.INTEGRATE, car_, i("hasWheel"), N("Wheel"), 1, 0, cause)
    front = Item(3, ItemKind.INTEGRATE, car_, i("hasFrontWheel"), N("Wheel"), 1, 0, cause)
    paint = Item(4, ItemKind.INTEGRATE, car_, i("paint"), N("Colour"), 1, 0, cause)
    for it in (classify, wheel, paint, front):
        pl.insert(it)
    assert [it.serial for it in pl.agenda] == [1, 2, 4, 3]
    assert [it.serial for it in pl.siblings(wheel)] == [2, 3]
    popped = Item(5, ItemKind.INTEGRATE, car_, i("hasPart"), N("Part"), 1, 0, cause)
    assert [it.serial for it in pl.siblings(popped)] == [5, 2, 3]


def test_choosing_a_value_to_integrate(car):
    kb, pl, i, N = car(extra="ex:w3 a ex:Wheel .\nex:racer ex:mountsTight ex:w3 .\n")
    car_, w1, w2, w3, w9 = i("car"), i("w1"), i("w2"), i("w3"), i("w9")
    item = Item(1, ItemKind.INTEGRATE, car_, i("hasWheel"), N("Wheel"), 1, 0, None)
    ci = pl.choose_integrate
    # store order; w1 is already a value of the car
    assert ci(item, i("hasWheel"), N("Wheel"), []) == w2
    assert ci(item, i("hasWheel"), N("Wheel"), [w2]) == w3
    pl.excluded.add(w3)
    assert ci(item, i("hasWheel"), N("Wheel"), [w2]) == w9
    pl.excluded.clear()
    # an inverse-functional property: w3 is mounted by the racer already
    assert ci(item, i("mounts"), N("Wheel"), [w1, w2]) == w9
    on_racer = item.evolve(subject=i("racer"))
    assert ci(on_racer, i("mounts"), N("Wheel"), [w1, w2, w9]) is None   # its own w3: already a value
    # the preference hook: its candidates first, if they are in the domain
    asked = []
    pl.value_preference = lambda s, p: asked.append((s, p)) or [i("e1"), w9]
    assert ci(item, i("hasWheel"), N("Wheel"), []) == w9 and asked == [(car_, i("hasWheel"))]
    pl.value_preference = None
    # the defer hook: those it names are tried last
    deferred = []
    pl.value_defer = lambda s, p, o: deferred.append((s, p, o)) or o in (w2, w9)
    assert ci(item, i("hasWheel"), N("Wheel"), []) == w3
    assert (car_, i("hasWheel"), w2) in deferred
    assert ci(item, i("hasWheel"), N("Wheel"), [w3]) == w2
    # the filter hook refuses candidates, deferred ones too
    pl.value_filter = lambda s, p, o: o != w2
    assert ci(item, i("hasWheel"), N("Wheel"), [w3]) == w9
    pl.value_filter = lambda s, p, o: False
    assert ci(item, i("hasWheel"), N("Wheel"), []) is None
    pl.value_defer = None
    pl.value_filter = lambda s, p, o: o == w3
    assert ci(item, i("hasWheel"), N("Wheel"), []) == w3


def test_a_detach_item_removes_the_first_asserted_value_in_its_domain(car):
    kb, pl, i, N = car(extra="ex:car ex:hasFrontWheel ex:w2 ; ex:hasEngine ex:e1 .\n")
    car_, st = i("car"), kb.store
    hw = i("hasWheel")
    item = Item(1, ItemKind.DETACH, car_, hw, N("Wheel"), 1, 0, None)
    # the asserted values in order (w2 through the sub-property first); removed where asserted
    with st.transaction():
        assert pl._specify_one(item, hw, N("Wheel"), []) == i("w2")
    assert (car_, i("hasFrontWheel"), i("w2")) not in st and (car_, hw, i("w1")) in st
    with st.transaction():
        assert pl._specify_one(item, hw, N("Wheel"), [i("w1")]) is None
        assert pl._specify_one(item, hw, Individuals((i("e1"), i("w1"))), []) == i("w1")
    assert (car_, hw, i("w1")) not in st
    with st.transaction():
        assert pl._specify_one(item, i("hasPart"), N("Engine"), [i("e1")]) is None
        assert pl._specify_one(item, i("hasPart"), Individual(i("w9")), []) is None
        assert pl._specify_one(item, i("hasPart"), Individual(i("e1")), []) == i("e1")
    assert (car_, i("hasEngine"), i("e1")) not in st
    # through an inverse property: w −p⁻→ s is s −p→ w
    kb.store.add(car_, hw, i("w9"))
    back = Item(2, ItemKind.DETACH, i("w9"), inv(hw), N("Car"), 1, 0, None)
    with st.transaction():
        assert pl._specify_one(back, inv(hw), N("Car"), []) == car_
    assert (car_, hw, i("w9")) not in st


def test_integrate_candidates_leave_out_values_held_elsewhere(car):
    """Instances of the domain in store order, without those another subject holds through an
    inverse-functional property (or p's specialisation on the subject); a value held by the
    subject alone is offered to it in its place; a removal frees a held value."""
    kb, pl, i, N = car(extra="ex:w3 a ex:Wheel .\nex:racer ex:mountsTight ex:w3 .\nex:car ex:mounts ex:w1 .\n")

    def cands(s, p, dom):
        return [kb.name(x) for x in pl._integrate_candidates(i(s), i(p), dom)]
    assert cands("car", "mounts", N("Wheel")) == ["w1", "w2", "w9"]
    assert cands("racer", "mounts", N("Wheel")) == ["w2", "w3", "w9"]
    assert cands("car", "mounts", N("Wheel")) == ["w1", "w2", "w9"]       # the snapshot, again
    assert cands("car", "mountsTight", N("Wheel")) == ["w1", "w2", "w9"]  # a sub-property: the same holders
    assert cands("car", "hasWheel", N("Wheel")) == ["w1", "w2", "w3", "w9"]  # not inverse-functional
    # a domain that is not a named class: every instance, no snapshot
    assert cands("car", "mounts", And((N("Wheel"), N("Part")))) == ["w1", "w2", "w3", "w9"]
    kb.store.remove(i("racer"), i("mountsTight"), i("w3"))
    assert cands("car", "mounts", N("Wheel")) == ["w1", "w2", "w3", "w9"]
    kb.store.add(i("racer"), i("mounts"), i("w9"))
    assert cands("car", "mounts", N("Wheel")) == ["w1", "w2", "w3"]



def test_integrate_candidates_leave_out_values_held_through_the_specialised_property(car):
    """p not inverse-functional, but specialised on the subject's types to one that is (a Clamp's
    grips value is a clamps value, as a connection's needsAffordance is a consumesAffordance): a
    value another subject holds through the specialisation is left out for a Clamp, offered to a
    subject p is not specialised on (fifth pass, issue 20)."""
    kb, pl, i, N = car(extra="ex:grips a owl:ObjectProperty .\n"
                             "ex:clamps a owl:ObjectProperty, owl:InverseFunctionalProperty ; rdfs:subPropertyOf ex:grips .\n"
                             "ex:Clamp a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:clamps ; "
                             "owl:someValuesFrom ex:Wheel ] .\n"
                             "ex:k1 a ex:Clamp . ex:k2 a ex:Clamp ; ex:clamps ex:w2 .\n")

    def cands(s, p, dom):
        return [kb.name(x) for x in pl._integrate_candidates(i(s), i(p), dom)]
    assert kb.name(pl._orient(i("k1"), i("grips"), i("w1"))[1]) == "clamps"
    assert cands("k1", "grips", N("Wheel")) == ["w1", "w9"]
    assert cands("car", "grips", N("Wheel")) == ["w1", "w2", "w9"]
    assert cands("k2", "grips", N("Wheel")) == ["w1", "w2", "w9"]  # its own value: in its place
    assert cands("k1", "grips", N("Wheel")) == ["w1", "w9"]


def test_integrate_candidates_leave_out_a_value_held_by_the_subject_and_another(car):
    """w1 mounted by car and by van (mounts is inverse-functional: an inconsistent state a
    perception can bring): it is no candidate of either, not even in car's place; w2 held by car
    alone still is (fifth pass, issue 20)."""
    kb, pl, i, N = car(extra="ex:car ex:mounts ex:w1, ex:w2 .\nex:van ex:mounts ex:w1 .\n")

    def cands(s):
        return [kb.name(x) for x in pl._integrate_candidates(i(s), i("mounts"), N("Wheel"))]
    assert cands("car") == ["w2", "w9"]
    assert cands("van") == ["w9"]
    assert cands("car") == ["w2", "w9"]


def test_the_indexes_rebuilt_by_retain_leave_individual_domains_out_of_the_groups(car):
    """Planner._retain rebuilds the indexes as insert keeps them: an item whose domain is an
    individual is in no (cause, property) group (nothing to share), a class-domain one is
    (fifth pass, issue 20)."""
    from .test_core_planner_steps import check_indexes

    kb, pl, i, N = car()
    cause = (i("car"), Some(i("mounts"), N("Wheel")))
    pl.insert(Item(1, ItemKind.INTEGRATE, i("car"), i("mounts"), Individual(i("w2")), 1, 0, cause))
    pl.insert(Item(2, ItemKind.DECOMPOSE, i("car"), i("hasWheel"), N("Wheel"), 1, 0, cause))
    check_indexes(pl)
    pl._retain(lambda it: True)
    check_indexes(pl)
    assert [list(g) for g in pl._by_cause.values() if g] == [[2]]


def test_a_dead_end_forbids_its_way_and_records_the_requirement_to_reopen_it(car):
    """Planner._dead with the domain's dead_end hook saying yes: a decompose item through an
    inverse property is not performed, its way is forbidden and recorded with the requirement
    it answers (its local restriction, else its cause) once, however often it is met; an item of
    another kind, or a cause that is an item, records nothing; the way opens again when the
    requirement is met (Planner._reopen_met; fifth pass, issue 20)."""
    kb, pl, i, N = car()
    asked = []
    pl.dead_end = lambda item: asked.append(item.serial) or True
    car_, w1, mounts = i("car"), i("w1"), i("mounts")
    need_car = (car_, Some(i("hasEngine"), N("Engine")))
    need_w1 = (w1, Some(i("paint"), N("Colour")))
    way = (w1, inv(mounts))

    def item(serial, kind=ItemKind.DECOMPOSE, cause=need_car, local=None, subject=w1):
        return Item(serial, kind, subject, inv(mounts), N("Car"), 1, 0, cause, local=local)
    assert not pl._dead(item(1, kind=ItemKind.INTEGRATE)) and asked == []
    assert pl._dead(item(2, local=need_w1))  # the local restriction, not the cause
    assert way in pl.r.forbidden and pl.dead_ends == [way] and pl._dead_open == [(way, need_w1)]
    assert pl._dead(item(3))  # forbidden already: recorded once
    assert pl.dead_ends == [way, way] and pl._dead_open == [(way, need_w1)]
    other = (car_, inv(mounts))
    assert pl._dead(item(4, subject=car_))  # no local restriction: the cause
    assert pl._dead_open == [(way, need_w1), (other, need_car)]
    assert pl._dead(item(5, subject=i("w2"), cause=item(9)))  # caused by an item: nothing to reopen on
    assert pl._dead_open == [(way, need_w1), (other, need_car)] and asked == [2, 3, 4, 5]
    pl._reopen_met()  # neither requirement met
    assert way in pl.r.forbidden and len(pl._dead_open) == 2
    kb.store.add(car_, i("hasEngine"), i("e1"))
    pl._reopen_met()
    assert other not in pl.r.forbidden and way in pl.r.forbidden and pl._dead_open == [(way, need_w1)]


def test_a_stack_of_blocks_walks_each_held_candidate_once(monkeypatch):
    # the consumed affordances of a stack of N blocks come before the free one in store order:
    # each integrate step used to walk all of them again (N²); now a held run is jumped over
    offered = {"n": 0}
    unmarked = nextfree.unmarked

    def counted(jump):
        for x in unmarked(jump):
            offered["n"] += 1
            yield x

    monkeypatch.setattr(nextfree, "unmarked", counted)
    n = 120
    kb, target, strategy = G.to_knowledge_base(G.deep(n))
    p = plan(kb, target, strategy=strategy)
    assert p.complete
    assert 0 < offered["n"] <= 4 * n  # N² / 2 = 7,200 before

def test_an_item_with_decided_values_takes_the_first_free_one(car):
    kb, pl, i, N = car(extra="ex:racer ex:mounts ex:w2 .\n")
    st, car_ = kb.store, i("car")
    item = Item(1, ItemKind.INTEGRATE, car_, i("mounts"), Individuals((i("w1"), i("w2"), i("w9"))), 1, 0, None)
    with st.transaction():
        # w1 is taken by this step, w2 is mounted by the racer: w9
        assert pl._specify_one(item, i("mounts"), item.domain, [i("w1")]) == i("w9")
        assert pl._specify_one(item, i("mounts"), Individual(i("w2")), []) is None
        assert pl._specify_one(item, i("mounts"), Individual(i("w1")), []) == i("w1")
    assert (car_, i("mounts"), i("w9")) in st and (car_, i("mounts"), i("w1")) in st
    assert i("w9") in pl.touched and i("w1") in pl.touched


def test_the_reserved_holes_of_a_panel_are_jumped_over(monkeypatch):
    # a panel with N holes and N screw assemblages, each of its own class: every item prefers a
    # hole no other item is about to build around (Reasoner._first_unreserved); the holes other
    # items reserved are passed once, not once per item (7,613 lookups at N = 120 before)
    looked = {"n": 0}

    class Counting(Counter):
        def get(self, key, default=None):
            looked["n"] += 1
            return super().get(key, default)

    init = Planner.__init__

    def counting_init(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self._reserved = Counting()
        self.r.reserved = self._reserved

    monkeypatch.setattr(Planner, "__init__", counting_init)
    n = 120
    kb, target, strategy = G.to_knowledge_base(G.wide(n))
    p = plan(kb, target, strategy=strategy)
    assert p.complete
    assert 0 < looked["n"] <= 8 * n


# ------------------------------------------------------------------------------ bounds
def test_planning_and_the_traversal_of_linked_individuals_are_bounded(car):
    """Time and memory bounded on any input: run() stops after 10,000 steps by default, and the
    individuals linked to a root are collected up to 10,000 (here a hasPart chain of 10,050)."""
    kb, pl, i, N = car()
    dummy = object()

    def step():
        pl.steps.append(dummy)
        return dummy
    pl.step = step
    assert len(pl.run()) == 10000
    kb, pl, i, N = car()
    chain = [i("car")] + [kb.terms.iri(f"http://example.org/t#link{k}") for k in range(10050)]
    with kb.store.transaction():
        for a, b in itertools.pairwise(chain):
            kb.store.add(a, i("hasPart"), b)
    linked = pl._linked(i("car"))
    assert len(linked) == 10001 and linked[:2] == chain[:2] and set(linked) <= set(chain) | {i("w1")}
