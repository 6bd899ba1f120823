"""An assemblage's sub-assemblages include every assemblage its connection links
(``linksAssemblage``: through the affordances it needs), not only those sharing a consumed
affordance: whatever satisfies the parent's ``linksAssemblage some T`` must itself be specified
before the parent is. A four-block stack was once called complete while its Three's connection
only needed an affordance and consumed none (the independent validator disagreed)."""

from __future__ import annotations

from owlassembly.assembly.actions import designators_json
from owlassembly.assembly.model import AssemblyModel
from owlassembly.assembly.planning import plan
from owlassembly.models import ontology_catalog
from owlassembly.validator import validate_final

OA = "http://owlassembly.org/ontology/assembly#"


def _exactly(prop: str, n: int, cls: str) -> str:
    return (f"[ a owl:Restriction ; owl:onProperty {prop} ; "
            f'owl:qualifiedCardinality "{n}"^^xsd:nonNegativeInteger ; owl:onClass {cls} ]')


def _uses_linking(child: str) -> str:
    return _exactly("oa:usesConnection", 1, "[ owl:intersectionOf ( ex:OnBlock [ a owl:Restriction ; "
                    f"owl:onProperty oa:linksAssemblage ; owl:someValuesFrom {child} ] ) ]")


TBOX = f"""\
@prefix oa: <{OA}> .
<http://example.org/t> a owl:Ontology ; owl:imports <http://owlassembly.org/ontology/assembly>,
    <http://owlassembly.org/ontology/agenda> .
ex:Top a owl:Class ; rdfs:subClassOf oa:FemaleSlidingAffordance .
ex:Bottom a owl:Class ; rdfs:subClassOf oa:MaleSlidingAffordance .
ex:Block a owl:Class ; rdfs:subClassOf oa:MobilePart .
ex:OnBlock a owl:Class ; rdfs:subClassOf oa:PartConnection, {_exactly("oa:consumesAffordance", 1, "ex:Top")},
    {_exactly("oa:consumesAffordance", 1, "ex:Bottom")} .
ex:Two a owl:Class ; rdfs:subClassOf oa:Assemblage, {_exactly("oa:usesConnection", 1, "ex:OnBlock")},
    {_exactly("oa:hasAtomicPart", 2, "ex:Block")} .
ex:Three a owl:Class ; rdfs:subClassOf oa:Assemblage, {_uses_linking("ex:Two")}, {_exactly("oa:hasAtomicPart", 2, "ex:Block")} .
ex:Four a owl:Class ; rdfs:subClassOf oa:Assemblage, {_uses_linking("ex:Three")}, {_exactly("oa:hasAtomicPart", 2, "ex:Block")} .
"""


def _blocks(n: int) -> str:
    return "".join(f"ex:b{k} a ex:Block, owl:NamedIndividual ; oa:hasAffordance ex:b{k}_top, ex:b{k}_bottom .\n"
                   f"ex:b{k}_top a ex:Top, owl:NamedIndividual .\nex:b{k}_bottom a ex:Bottom, owl:NamedIndividual .\n"
                   for k in range(n))


def test_a_linked_assemblage_whose_connection_only_needs_is_a_sub_assemblage(small_kb):
    # A3 (a Four) links A2 (a Three) only through what its connection needs: C2 consumes nothing
    kb = small_kb(TBOX + _blocks(3) + """
ex:A3 a ex:Four, owl:NamedIndividual ; oa:usesConnection ex:C3 ; oa:hasAtomicPart ex:b2, ex:b1 .
ex:C3 a ex:OnBlock, owl:NamedIndividual ; oa:consumesAffordance ex:b2_bottom, ex:b1_top .
ex:A2 a ex:Three, owl:NamedIndividual ; oa:usesConnection ex:C2 ; oa:hasAtomicPart ex:b1 .
ex:C2 a oa:AssemblyConnection, owl:NamedIndividual ; oa:needsAffordance ex:b1_bottom .
""", catalog=ontology_catalog())
    m = AssemblyModel(kb)
    a3, a2 = kb.iri("ex:A3"), kb.iri("ex:A2")
    assert a2 in m.r.values(m.connection(a3), m.links)
    assert a2 in m.subassemblages(a3) and a2 in m.closure(a3)
    assert m.underspecified(a2) and not m.specified(a3)


def test_a_four_block_stack_is_complete_only_when_the_validator_agrees(small_kb):
    kb = small_kb(TBOX + _blocks(4), catalog=ontology_catalog())
    p = plan(kb, "ex:Four")
    m = p.model
    data = p.to_json()
    data["actions"] = designators_json(p)
    report = validate_final(kb, data)
    assert report.valid, report.lines()
    if p.complete:
        linked = [b for b in m.r.values(m.connection(p.root), m.links) if b != p.root]
        assert all(not m.underspecified(b) for b in linked)
