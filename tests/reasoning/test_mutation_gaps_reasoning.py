"""Gaps that mutation testing found in the reasoner (issue 20): ranges on intersections (paper
§4.1: the range of P on an intersection class is the intersection of its members' ranges), and
the decision that specializability (paper §4.2) is about subsumption, not disjointness."""

from __future__ import annotations

import pytest

from owlassembly.classexpr import And, Named, Only
from owlassembly.reasoning.core import Options, Reasoner

RANGES = """\
ex:p a owl:ObjectProperty .
ex:A a owl:Class .
ex:B a owl:Class .
ex:C a owl:Class ; rdfs:subClassOf ex:B .
ex:Wide a owl:Class ;
    rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:allValuesFrom ex:B ] .
ex:Narrow a owl:Class ;
    rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:allValuesFrom ex:C ] .
"""


@pytest.fixture
def ranges_kb(small_kb):
    kb = small_kb(RANGES)
    return kb, Reasoner(kb)


def N(kb, name):
    return Named(kb.iri(f"ex:{name}"))


def test_range_on_an_intersection_whose_later_member_narrows_it(ranges_kb):
    """ρ(p, A ⊓ ∀p.B) = B: A says nothing about p, the second member does."""
    kb, r = ranges_kb
    p = kb.iri("ex:p")
    cls = And((N(kb, "A"), Only(p, N(kb, "B"))))
    assert cls.members[0] == N(kb, "A")          # the narrowing member is not the first one
    assert r.range_on_class(cls, p) == (N(kb, "B"),)


def test_range_on_an_intersection_is_its_most_specific_member_range(ranges_kb):
    """ρ(p, ∀p.B ⊓ Narrow) = C (C ⊑ B): every member contributes, the most specific range wins,
    whichever member comes first."""
    kb, r = ranges_kb
    p = kb.iri("ex:p")
    assert r.range_on_class(And((Only(p, N(kb, "B")), N(kb, "Narrow"))), p) == (N(kb, "C"),)
    assert r.range_on_class(And((N(kb, "Narrow"), N(kb, "Wide"))), p) == (N(kb, "C"),)
    assert r.range_on_class(And((N(kb, "Wide"), N(kb, "Narrow"))), p) == (N(kb, "C"),)


# ====================================================================================== disjointness
DISJOINT = """\
ex:Part a owl:Class .
ex:Metal a owl:Class .
ex:Plastic a owl:Class ; owl:disjointWith ex:Metal .
ex:MetalPart a owl:Class ; rdfs:subClassOf ex:Part, ex:Metal .
ex:PlasticPart a owl:Class ; rdfs:subClassOf ex:Part, ex:Plastic .
ex:Bad a owl:Class ; rdfs:subClassOf ex:Metal, ex:Plastic .
ex:part1 a ex:Part, owl:NamedIndividual .
ex:plastic1 a ex:Plastic, owl:NamedIndividual .
ex:both1 a ex:Part, ex:Plastic, owl:NamedIndividual .
"""


def test_specializability_is_subsumption_and_rejects_a_disjoint_class_through_it(small_kb):
    """Decision (docs/mutation.md, "Disjointness"): specializability is the paper's subsumption
    test and reads no owl:disjointWith. In a consistent TBox subsumption already rejects a class
    disjoint with an individual's type: Plastic ⋢ Metal and no class is below both."""
    kb = small_kb(DISJOINT)
    r = Reasoner(kb)
    assert ("disjointWith", 1) in kb.tbox.profile.items()
    part1, plastic1 = kb.iri("ex:part1"), kb.iri("ex:plastic1")
    assert r.specializable(part1, N(kb, "MetalPart")) and r.specializable(part1, N(kb, "PlasticPart"))
    assert not r.specializable(plastic1, N(kb, "Metal"))
    assert not r.specializable(plastic1, N(kb, "MetalPart"))
    assert r.specializable(plastic1, N(kb, "PlasticPart"))


def test_specializability_does_not_check_consistency_with_disjoint_types(small_kb):
    """The documented limit of that decision: an individual that is a Part *and* Plastic is
    specializable to MetalPart through its type Part, although MetalPart is disjoint with its
    other type. Such beliefs are refused where they enter (perceptions, --root); the reasoner
    does not repeat the check."""
    kb = small_kb(DISJOINT)
    r = Reasoner(kb)
    both = kb.iri("ex:both1")
    assert r.specializable(both, N(kb, "MetalPart"))
    # the class-level rule of the paper (common sub-class): an unsatisfiable class (lint:
    # disjoint-superclasses) still counts as the common sub-class of Metal and Plastic
    paper = Reasoner(kb, options=Options(abox_rule="paper"))
    assert paper.specializable(kb.iri("ex:plastic1"), N(kb, "Metal"))
    strict = Reasoner(kb)
    assert not strict.specializable(kb.iri("ex:plastic1"), N(kb, "Metal"))


def test_disjointness_is_checked_where_a_root_enters():
    """The other half of the decision: a root individual of a class disjoint with the target is
    refused before planning (an atomic part cannot become an assemblage: Assemblage is declared
    disjoint with AtomicPart), with a message that names the axiom."""
    from owlassembly.errors import PlanningError
    from owlassembly.loop import AssemblyTask
    from owlassembly.models.sources import bundled_product

    kb, target, strategy = bundled_product("car")
    with pytest.raises(PlanningError, match=r"--root Chassis_1 cannot become a ToyCar: .*disjoint with"):
        AssemblyTask(kb, target, strategy=strategy, root="http://owlassembly.org/products/car#Chassis_1")
