"""Specializability (paper §4.2) at its edges, beyond tests/core/test_core_reasoner.py: the
backward range check, restriction classes against named classes, cardinality bounds of equal
size, intersections, and an existential whose witness value goes away. Part of the fast test set
of ``make mutate``."""

from __future__ import annotations

from owlassembly.classexpr import And, Card, Some

from .test_core_reasoner import rk  # noqa: F401  (the fixture)

OWNED = """\
ex:Owned a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:p ] ;
    owl:allValuesFrom ex:B ] .
ex:B2 a owl:Class .
ex:C rdfs:subClassOf ex:B2 .
"""


def test_the_backward_range_check(rk):  # noqa: F811
    """Whatever has an Owned as a value of p must be a B (``Owned ⊑ p⁻ only B``): an A cannot
    get a new Owned value, a B can, and ``p some Owned`` is no A."""
    kb, r, i, N = rk(OWNED)
    p = i("p")
    assert not r.specializable(i("u1"), Some(p, N("Owned")))
    assert r.specializable(i("b1"), Some(p, N("Owned")))
    assert not r.specializable(Some(p, N("Owned")), N("A"))
    assert r.specializable(Some(p, N("Owned")), N("B"))


def test_a_bounded_cardinality_with_min_0_is_a_plain_class_test(rk):  # noqa: F811
    """``p max 1 B`` is not made specializable to OnlyB by its filler (it needs no value)."""
    kb, r, i, N = rk()
    p = i("p")
    assert not r.specializable(Card(p, 0, 1, N("B")), N("OnlyB"))
    assert r.specializable(Card(p, 1, 1, N("B")), N("OnlyB"))


def test_cardinality_restrictions_of_equal_bounds(rk):  # noqa: F811
    kb, r, i, N = rk()
    p, B, C = i("p"), N("B"), N("C")
    assert r.specializable(Card(p, 1, None, B), Card(p, 1, None, C))
    assert r.specializable(Card(p, 1, 3, B), Card(p, 1, 3, C))
    assert r.specializable(Card(p, 0, 3, B), Card(p, 2, 3, C))


def test_an_intersection_is_specializable_when_every_member_is(rk):  # noqa: F811
    kb, r, i, N = rk(OWNED)
    assert r.specializable(And((N("B"), N("B2"))), N("C"))          # C ⊑ B and C ⊑ B2
    assert not r.specializable(And((N("B"), N("A"))), N("C"))


def test_an_existential_whose_witness_value_is_gone(rk):  # noqa: F811
    """The value that met ``p some C`` last time is removed: the others are still looked at."""
    kb, r, i, N = rk("ex:Y a owl:Class ; rdfs:subClassOf ex:OnlyB, [ a owl:Restriction ; owl:onProperty ex:p ;"
                     ' owl:qualifiedCardinality "2"^^xsd:nonNegativeInteger ; owl:onClass ex:B ] .\n'
                     "ex:o2 a ex:Y ; ex:p ex:x2, ex:x3 .\nex:x2 a ex:D .\nex:x3 a ex:B .\n")
    o2, d = i("o2"), Some(i("p"), N("C"))
    assert r.specializable(o2, d)                                   # through x3, the second value
    kb.store.remove(o2, i("p"), i("x2"))
    assert r.specializable(o2, d)                                   # x3 is now the first and only one
    kb.store.remove(o2, i("p"), i("x3"))
    kb.store.add(o2, i("p"), i("x2"))
    assert r.takes_no_value(o2, i("p")) is False
