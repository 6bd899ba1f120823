"""The assembly model's hooks into the reasoner, beyond tests/core/test_core_model.py: the
taken-affordance hook speaks only about new values of the inverse of needsAffordance (an
affordance a connection consumes), of hasAffordance and of the inverse of usesConnection.
Part of the fast test set of ``make mutate``."""

from __future__ import annotations

from owlassembly.assembly.model import AssemblyModel
from owlassembly.classexpr import inv
from owlassembly.models import ontology_catalog

from .test_core_model import OA_NS, STACK


def test_the_hook_has_no_opinion_on_forward_needs(small_kb):
    kb = small_kb(STACK, catalog=ontology_catalog())
    m = AssemblyModel(kb)
    needs = kb.iri(OA_NS + "needsAffordance")
    b0_top = kb.iri("ex:b0_top")
    assert m.affordance_taken(b0_top, inv(needs))      # consumed by C1
    assert not m.affordance_taken(b0_top, needs)       # forward needs: no opinion, whatever b0_top is
    assert not m.affordance_taken(b0_top, kb.iri(OA_NS + "consumesAffordance"))


def _model(small_kb, extra: str, base: str = STACK):
    kb = small_kb(base + extra, catalog=ontology_catalog())
    return kb, AssemblyModel(kb)


def test_a_joint_through_an_untyped_affordance_is_checked_too(small_kb):
    """A part taking part through an affordance of no named type has no role name: the joint's
    direction is still decided (the unnamed role sorts first)."""
    from .test_core_model import CYCLE
    kb, m = _model(small_kb, "ex:b2 oa:hasAffordance ex:bare .\nex:bare a owl:NamedIndividual .\n"
                   "ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b0_bottom .\n", base=CYCLE)
    needs = kb.iri(OA_NS + "needsAffordance")
    # the unnamed role sorts first: b2 is the upper part, b2 → b0 beside b2 → b1 → b0 is no cycle
    assert m.distinct_part_filter(kb.iri("ex:C9"), needs, kb.iri("ex:bare"))
    assert not m.distinct_part_filter(kb.iri("ex:C9"), needs, kb.iri("ex:b2_top"))


def test_every_two_parts_restriction_is_checked(small_kb):
    """``hasAtomicPart exactly 2 Plate`` says nothing about a block; ``exactly 2 Block`` beside it
    still keeps b3 from being joined to itself, whichever is written first."""
    for first, second in (("ex:Plate", "ex:Block"), ("ex:Block", "ex:Plate")):
        two = ("ex:TwoX a owl:Class ; rdfs:subClassOf oa:Assemblage, "
               f'[ a owl:Restriction ; owl:onProperty oa:hasAtomicPart ; owl:qualifiedCardinality "2"^^xsd:nonNegativeInteger ; owl:onClass {first} ], '
               f'[ a owl:Restriction ; owl:onProperty oa:hasAtomicPart ; owl:qualifiedCardinality "2"^^xsd:nonNegativeInteger ; owl:onClass {second} ] .\n'
               "ex:A9 a ex:TwoX ; oa:usesConnection ex:C9 .\nex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b3_top .\n")
        kb, m = _model(small_kb, two)
        assert not m.distinct_part_filter(kb.iri("ex:C9"), kb.iri(OA_NS + "needsAffordance"), kb.iri("ex:b3_bottom")), first
