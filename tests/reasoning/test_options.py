"""The named Options where the reasoner may differ from the reference code, each setting tested
on a small hand-made ontology (reference §2.3 rule 2, §2.4 too-many case, §2.0/§6.2 #6)."""

from __future__ import annotations

import pytest

from owlassembly.classexpr import And, Card, Named, Some
from owlassembly.reasoning.core import Options, Reasoner
from owlassembly.reasoning.explain import Classify, Detach, Specify

KITCHEN = """
ex:SpatialThing a owl:Class .
ex:Container rdfs:subClassOf ex:SpatialThing .
ex:HumanScaleObject rdfs:subClassOf ex:SpatialThing .
ex:Sink rdfs:subClassOf ex:Container, ex:HumanScaleObject .
ex:Dough rdfs:subClassOf ex:HumanScaleObject .
ex:Event a owl:Class .
ex:c a ex:Container .
"""

QUALIFIED = """
ex:needs a owl:ObjectProperty .
ex:Aff a owl:Class .
ex:Conn rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:needs ;
    owl:minQualifiedCardinality "2"^^xsd:nonNegativeInteger ; owl:onClass ex:Aff ] .
ex:Conn2 rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:needs ;
    owl:maxQualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:Aff ] .
ex:ConnExact rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:needs ;
    owl:qualifiedCardinality "2"^^xsd:nonNegativeInteger ; owl:onClass ex:Aff ] .
ex:a1 a ex:Aff .
ex:a2 a ex:Aff .
ex:c a ex:Conn ; ex:needs ex:a1 .
ex:d a ex:Conn2 ; ex:needs ex:a1, ex:a2 .
ex:e a ex:ConnExact ; ex:needs ex:a1 .
"""

TOO_MANY = """
ex:p a owl:ObjectProperty .
ex:C a owl:Class .
ex:s ex:p ex:v1, ex:v2, ex:v3 .
ex:v1 a ex:C . ex:v2 a ex:C . ex:v3 a ex:C .
"""


def named(kb, local: str) -> Named:
    return Named(kb.iri("ex:" + local))


@pytest.mark.parametrize("field, value", [("abox_rule", "common"), ("detach_count", "all"),
                                          ("qualified_minmax", "yes")])
def test_options_reject_unknown_values(field, value):
    with pytest.raises(ValueError, match=field):
        Options(**{field: value})


def test_default_options_are_the_documented_ones():
    assert Options() == Options(abox_rule="strict", detach_count="excess", qualified_minmax="ignore")


# ---------------------------------------------------------------- abox_rule

@pytest.mark.parametrize("rule, expected", [("strict", False), ("paper", True)])
def test_abox_rule_common_subclass(small_kb, rule, expected):
    """strict (reference code): C ⊑ T for a most specific type T; paper (Figure 2): T and C share a
    sub-class. Sink ⊑ Container ⊓ HumanScaleObject, so only the paper rule lets a Container
    become a HumanScaleObject."""
    kb = small_kb(KITCHEN)
    r = Reasoner(kb, Options(abox_rule=rule))
    c = kb.iri("ex:c")
    hso = named(kb, "HumanScaleObject")
    assert r.specializable(c, hso) is expected
    assert r.specializable(c, And((named(kb, "Container"), hso))) is expected
    assert r.up_to(c, hso) == ([Classify(c, hso)] if expected else [])


@pytest.mark.parametrize("rule", ["strict", "paper"])
def test_abox_rule_common_ground(small_kb, rule):
    """What both rules agree on: sub-classes of the type yes, no shared sub-class no."""
    kb = small_kb(KITCHEN)
    r = Reasoner(kb, Options(abox_rule=rule))
    c = kb.iri("ex:c")
    assert r.specializable(c, named(kb, "Sink"))
    assert r.specializable(c, named(kb, "SpatialThing"))  # already an instance (rule 0)
    assert not r.specializable(c, named(kb, "Dough"))
    assert not r.specializable(c, named(kb, "Event"))
    assert r.up_to(c, named(kb, "Sink")) == [Classify(c, named(kb, "Sink"))]


# ---------------------------------------------------------------- qualified_minmax

def test_qualified_minmax_ignore(small_kb):
    kb = small_kb(QUALIFIED)
    r = Reasoner(kb, Options(qualified_minmax="ignore"))
    c, d, needs, aff = kb.iri("ex:c"), kb.iri("ex:d"), kb.iri("ex:needs"), named(kb, "Aff")
    (rmin,) = r.tbox.restrictions(named(kb, "Conn"))
    assert rmin == Card(needs, 2, None, aff, qualified_minmax=True)
    assert r.satisfies(c, rmin)
    assert r.unsatisfied_restrictions(c) == ()
    assert r.unsatisfied_restrictions(d) == ()
    assert r.up_to(c, rmin) == []
    assert r.card_on_class(named(kb, "Conn"), needs, aff) == (0, None)
    assert r.card_on_class(named(kb, "Conn2"), needs, aff) == (0, None)
    assert r.decomposable(d, needs, aff, 1)


def test_qualified_minmax_enforce(small_kb):
    kb = small_kb(QUALIFIED)
    r = Reasoner(kb, Options(qualified_minmax="enforce"))
    c, d, needs, aff = kb.iri("ex:c"), kb.iri("ex:d"), kb.iri("ex:needs"), named(kb, "Aff")
    (rmin,) = r.tbox.restrictions(named(kb, "Conn"))
    (rmax,) = r.tbox.restrictions(named(kb, "Conn2"))
    assert not r.satisfies(c, rmin)
    assert r.unsatisfied_restrictions(c) == (rmin,)
    assert r.unsatisfied_restrictions(d) == (rmax,)
    assert r.up_to(c, rmin) == [Specify(c, needs, aff, 1)]
    assert r.card_on_class(named(kb, "Conn"), needs, aff) == (2, None)
    assert r.card_on_class(named(kb, "Conn2"), needs, aff) == (0, 1)
    assert not r.decomposable(d, needs, aff, 1)
    assert r.decomposable(c, needs, aff, 5)  # a min gives no max
    assert r.specializable(c, Some(needs, aff))


@pytest.mark.parametrize("mode", ["ignore", "enforce"])
def test_exact_qualified_cardinality_always_counts(small_kb, mode):
    kb = small_kb(QUALIFIED)
    r = Reasoner(kb, Options(qualified_minmax=mode))
    e, needs, aff = kb.iri("ex:e"), kb.iri("ex:needs"), named(kb, "Aff")
    (rexact,) = r.tbox.restrictions(named(kb, "ConnExact"))
    assert rexact == Card(needs, 2, 2, aff)
    assert r.unsatisfied_restrictions(e) == (rexact,)
    assert r.up_to(e, rexact) == [Specify(e, needs, aff, 1)]
    assert r.card_on_class(named(kb, "ConnExact"), needs, aff) == (2, 2)


# ---------------------------------------------------------------- detach_count

@pytest.mark.parametrize("mode", ["excess", "total"])
def test_too_many_values_are_not_specializable(small_kb, mode):
    """Paper-era rule 6 has no case for c > max, so s ≫ R fails and up-to's guard yields nothing:
    through the public up_to the detach count is never reached (see the next test)."""
    kb = small_kb(TOO_MANY)
    r = Reasoner(kb, Options(detach_count=mode))
    s, p = kb.iri("ex:s"), kb.iri("ex:p")
    d = Card(p, 0, 1, named(kb, "C"))
    assert not r.specializable(s, d)
    assert r.up_to(s, d) == []


@pytest.mark.parametrize("mode, count", [("excess", 2), ("total", 3)])
def test_detach_count(small_kb, mode, count):
    """The too-many case of satisfied-up-to (§2.4): the paper detaches c − max values, the code c."""
    kb = small_kb(TOO_MANY)
    r = Reasoner(kb, Options(detach_count=mode))
    s, p, cls = kb.iri("ex:s"), kb.iri("ex:p"), named(kb, "C")
    out: list = []
    r._up(s, Card(p, 0, 1, cls), out, 0)  # below the guard: the only way to reach this case
    assert [e for e, _local, _route in out] == [Detach(s, p, cls, count)]
