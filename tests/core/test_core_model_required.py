"""Required assemblages and the structural two-parts requirement, beyond
tests/core/test_core_model.py: every link restriction of an assemblage's classes is read,
whatever comes before it, and the closure of required assemblages reaches every one of them.
Part of the fast test set of ``make mutate``."""

from __future__ import annotations

import pytest

from owlassembly.assembly.model import AssemblyModel
from owlassembly.models import ontology_catalog

from .test_core_model import STACK, TBOX, _block


def _model(small_kb, extra: str, base: str = STACK):
    kb = small_kb(base + extra, catalog=ontology_catalog())
    return kb, AssemblyModel(kb), (lambda n: kb.iri(f"ex:{n}"))


LINKED = ("[ a owl:Restriction ; owl:onProperty oa:linkedByAssemblage ; owl:someValuesFrom ex:Three ]")
BEFORE = {
    "only": "[ a owl:Restriction ; owl:onProperty oa:hasAtomicPart ; owl:allValuesFrom ex:Block ]",
    "uses": '[ a owl:Restriction ; owl:onProperty oa:usesConnection ; owl:minCardinality "1"^^xsd:nonNegativeInteger ]',
    "max": ('[ a owl:Restriction ; owl:onProperty oa:linkedByAssemblage ; owl:maxQualifiedCardinality '
            '"3"^^xsd:nonNegativeInteger ; owl:onClass ex:Four ]'),
}


@pytest.mark.parametrize("other", sorted(BEFORE))
def test_a_link_restriction_is_read_whatever_is_written_beside_it(small_kb, other):
    """A Two that must be linked by a Three requires it, beside a restriction that requires
    nothing (an only, a usesConnection restriction, a max), written before or after it."""
    for first, second in ((BEFORE[other], LINKED), (LINKED, BEFORE[other])):
        kb, m, n = _model(small_kb, f"ex:LinkedTwo a owl:Class ; rdfs:subClassOf ex:Two, {first}, {second} .\n"
                          "ex:A1 a ex:LinkedTwo .\n")
        assert m.required(n("A1")) == [n("A2")], (other, first == LINKED)


def test_an_only_link_restriction_requires_nothing(small_kb):
    """``linksAssemblage only Two`` says what a link may be, not that one is needed."""
    kb, m, n = _model(small_kb, "ex:FourX a owl:Class ; rdfs:subClassOf ex:Four, [ a owl:Restriction ; "
                      "owl:onProperty oa:linksAssemblage ; owl:allValuesFrom ex:Two ] .\n"
                      "ex:A3 a ex:FourX ; oa:linksAssemblage ex:A1 .\n")
    assert m.required(n("A3")) == [n("A2")]


def test_the_closure_reaches_every_required_assemblage(small_kb):
    """X links A2, A1 and A3 (told); A2 requires A1 too: the closure holds all of them once."""
    kb, m, n = _model(small_kb, "ex:Links3 a owl:Class ; rdfs:subClassOf oa:Assemblage, [ a owl:Restriction ; "
                      "owl:onProperty oa:linksAssemblage ; owl:someValuesFrom oa:Assemblage ] .\n"
                      "ex:X a ex:Links3 ; oa:linksAssemblage ex:A2, ex:A1, ex:A3 .\n")
    req = m.required(n("X"))
    assert sorted(req) == sorted([n("A1"), n("A2"), n("A3")])
    closure = m.closure(n("X"))
    assert closure[0] == n("X") and sorted(closure) == sorted([n("X"), n("A1"), n("A2"), n("A3")])
    assert len(closure) == len(set(closure))


def test_the_two_parts_requirement_stands_beside_the_assemblage_own_needs(small_kb):
    """A Loose assemblage needing three parts, whose connection joins one part: both its own
    restriction and the structural two-parts requirement are reported."""
    tbox = TBOX + _block(0) + ("ex:Loose a owl:Class ; rdfs:subClassOf oa:Assemblage, [ a owl:Restriction ; "
                               'owl:onProperty oa:hasAtomicPart ; owl:minCardinality "3"^^xsd:nonNegativeInteger ] .\n'
                               "ex:L a ex:Loose ; oa:usesConnection ex:CL .\nex:CL a oa:PartConnection ;"
                               " oa:consumesAffordance ex:b0_top .\n")
    kb, m, n = _model(small_kb, "", base=tbox)
    un = m.unsatisfied(n("L"))
    assert (n("L"), m.two_parts) in un
    assert any(x == n("L") and r != m.two_parts for x, r in un)
