"""The assembly model (paper §3, §4.3; reference §2.9, §3.1) as units on a tiny block stack
written in the test: parts and connections of assemblages, sub-assemblages, required and linked
assemblages, fully-specified tests, established assemblages and connections, taken affordances,
two parts of the same type, joint cycles and preferred affordances.

The stack: blocks b0 … b3, each with a top and a bottom affordance. A1 (a ``Two``) puts b1 on b0
(connection C1), A2 (a ``Three``) puts b2 on b1 (C2) and needs a ``Two`` as its sub-assemblage,
A3 (a ``Four``) puts b3 on b2 (C3) and needs a ``Three``. Part of the fast test set of
``make mutate``."""

from __future__ import annotations

import pytest

from owlassembly.assembly.model import AssemblyModel
from owlassembly.classexpr import Card, Named, Some, inv
from owlassembly.models import ontology_catalog

OA_NS = "http://owlassembly.org/ontology/assembly#"


def _exactly(prop: str, n: int, cls: str) -> str:
    return (f"[ a owl:Restriction ; owl:onProperty {prop} ; "
            f'owl:qualifiedCardinality "{n}"^^xsd:nonNegativeInteger ; owl:onClass {cls} ]')


def _uses_linking(child: str) -> str:
    return _exactly("oa:usesConnection", 1, "[ owl:intersectionOf ( ex:OnBlock [ a owl:Restriction ; "
                    f"owl:onProperty oa:linksAssemblage ; owl:someValuesFrom {child} ] ) ]")


TBOX = f"""\
@prefix oa: <{OA_NS}> .
<http://example.org/t> a owl:Ontology ; owl:imports <http://owlassembly.org/ontology/assembly> .
ex:Top a owl:Class ; rdfs:subClassOf oa:FemaleSlidingAffordance .
ex:Bottom a owl:Class ; rdfs:subClassOf oa:MaleSlidingAffordance .
ex:Block a owl:Class ; rdfs:subClassOf oa:MobilePart .
ex:Plate a owl:Class ; rdfs:subClassOf oa:FixedPart .
ex:OnBlock a owl:Class ; rdfs:subClassOf oa:PartConnection, {_exactly("oa:consumesAffordance", 1, "ex:Top")},
    {_exactly("oa:consumesAffordance", 1, "ex:Bottom")} .
ex:Two a owl:Class ; rdfs:subClassOf oa:Assemblage, {_exactly("oa:usesConnection", 1, "ex:OnBlock")},
    {_exactly("oa:hasAtomicPart", 2, "ex:Block")} .
ex:Three a owl:Class ; rdfs:subClassOf oa:Assemblage, {_uses_linking("ex:Two")}, {_exactly("oa:hasAtomicPart", 2, "ex:Block")} .
ex:Four a owl:Class ; rdfs:subClassOf oa:Assemblage, {_uses_linking("ex:Three")}, {_exactly("oa:hasAtomicPart", 2, "ex:Block")} .
ex:plate a ex:Plate, owl:NamedIndividual ; oa:hasAffordance ex:plate_slot .
ex:plate_slot a ex:Top, owl:NamedIndividual .
ex:loose_aff a ex:Top, owl:NamedIndividual .
"""


def _block(k: int) -> str:
    return (f"ex:b{k} a ex:Block, owl:NamedIndividual ; oa:hasAffordance ex:b{k}_top, ex:b{k}_bottom .\n"
            f"ex:b{k}_top a ex:Top, owl:NamedIndividual .\nex:b{k}_bottom a ex:Bottom, owl:NamedIndividual .\n")


def _on(a: str, cls: str, c: str, upper: int | None, lower: int | None) -> str:
    consumed = [f"ex:b{upper}_bottom"] * (upper is not None) + [f"ex:b{lower}_top"] * (lower is not None)
    out = f"ex:{a} a ex:{cls}, owl:NamedIndividual ; oa:usesConnection ex:{c} .\nex:{c} a ex:OnBlock, owl:NamedIndividual"
    return out + (f" ; oa:consumesAffordance {', '.join(consumed)} .\n" if consumed else " .\n")


STACK = TBOX + "".join(_block(k) for k in range(4)) + _on("A1", "Two", "C1", 1, 0) + \
    _on("A2", "Three", "C2", 2, 1) + _on("A3", "Four", "C3", 3, 2)


@pytest.fixture
def stack(small_kb):
    """``stack(extra_turtle="", base=STACK) -> (kb, model, name -> id)``."""
    def make(extra: str = "", base: str = STACK):
        kb = small_kb(base + extra, catalog=ontology_catalog())
        m = AssemblyModel(kb)
        return kb, m, lambda n: kb.iri(f"ex:{n}")
    return make


def _oa(kb, local: str) -> int:
    return kb.iri(OA_NS + local)


def _names(kb, ids) -> list[str]:
    return [kb.name(x) for x in ids]


# ------------------------------------------------------------------------------------ structure
def test_connections_parts_and_affordances(stack):
    kb, m, n = stack()
    assert m.connection(n("A1")) == n("C1") and m.connection(n("b0")) is None
    assert m.assemblages_using(n("C1")) == (n("A1"),) and m.assemblages_using(n("b0")) == ()
    assert m.part_of_affordance(n("b1_top")) == n("b1") and m.part_of_affordance(n("loose_aff")) is None
    # in the defined order of the load (ontology/order.py): IRIs by their text
    assert _names(kb, m.consumed(n("C1"))) == ["b0_top", "b1_bottom"]
    assert _names(kb, m.connection_parts(n("C1"))) == ["b0", "b1"]
    assert _names(kb, m.parts(n("A2"))) == ["b1", "b2"] and m.parts(n("b0")) == []
    assert _names(kb, m.all_parts(n("A3"))) == ["b2", "b3", "b1", "b0"]  # its own parts, then deeper
    assert _names(kb, m.all_parts(n("A1"))) == ["b0", "b1"]


def test_a_connection_part_is_counted_once(stack):
    """A connection consuming two affordances of one part has one part."""
    kb, m, n = stack("ex:C1 oa:consumesAffordance ex:b1_top .\n")
    assert _names(kb, m.connection_parts(n("C1"))) == ["b0", "b1"]
    kb, m, n = stack("ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:loose_aff, ex:b0_bottom .\n")
    assert _names(kb, m.connection_parts(n("C9"))) == ["b0"]      # an affordance of no part adds none


def test_assemblages_and_assemblage_classes(stack):
    kb, m, n = stack()
    assert m.is_assemblage(n("A1")) and m.is_assemblage(n("A3"))
    assert not m.is_assemblage(n("b0")) and not m.is_assemblage(n("C1"))
    assert m.is_assemblage_class(Named(n("Two"))) and m.is_assemblage_class(m.ASSEMBLAGE)
    assert not m.is_assemblage_class(Named(n("Block"))) and not m.is_assemblage_class(Named(n("OnBlock")))
    assert sorted(_names(kb, m.assemblages())) == ["A1", "A2", "A3"]
    assert m.is_fixed_part(n("plate")) and not m.is_fixed_part(n("b0"))


def test_subassemblages_are_found_through_shared_parts_of_the_asked_kind(stack):
    kb, m, n = stack()
    assert m.subassemblages(n("A3")) == [n("A2")]
    assert m.subassemblages(n("A2")) == [n("A1")]
    assert m.subassemblages(n("A1")) == []                  # a Two asks for no sub-assemblage
    assert m.subassemblages(n("b0")) == []                  # no connection
    # an assemblage sharing a part but not of the kind asked for is no sub-assemblage
    kb, m, n = stack(base=STACK.replace("ex:A1 a ex:Two,", "ex:A1 a ex:Four,"))
    assert m.subassemblages(n("A2")) == []
    # an assemblage whose connection shares no part is none either
    kb, m, n = stack(base=STACK.replace("oa:consumesAffordance ex:b2_bottom, ex:b1_top", "oa:consumesAffordance ex:b2_bottom"))
    assert m.subassemblages(n("A2")) == []


def test_child_classes_come_from_some_and_exactly_restrictions(stack):
    """``usesConnection some (… ⊓ linksAssemblage some T)`` asks for a T as much as ``exactly 1``."""
    some_tbox = STACK.replace(
        "ex:Three a owl:Class ; rdfs:subClassOf oa:Assemblage, " + _uses_linking("ex:Two") + ",",
        "ex:Three a owl:Class ; rdfs:subClassOf oa:Assemblage, [ a owl:Restriction ; owl:onProperty "
        "oa:usesConnection ; owl:someValuesFrom [ a owl:Restriction ; owl:onProperty oa:linksAssemblage ; "
        "owl:someValuesFrom ex:Two ] ],")
    assert some_tbox != STACK
    kb, m, n = stack(base=some_tbox)
    assert m.subassemblages(n("A2")) == [n("A1")]


@pytest.mark.parametrize("restriction", ["owl:someValuesFrom {f}", 'owl:minQualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass {f}'])
def test_only_the_usesconnection_restriction_asks_for_sub_assemblages(stack, restriction):
    """A Some or a cardinality on another property (here ``linksAssemblage`` itself, on a
    ``hasAtomicPart`` filler) whose filler links a Two asks for no sub-assemblage: A1 shares b1
    with A2, a Side, but is no sub-assemblage of it."""
    filler = "[ a owl:Restriction ; owl:onProperty oa:linksAssemblage ; owl:someValuesFrom ex:Two ]"
    side = ("ex:Side a owl:Class ; rdfs:subClassOf oa:Assemblage, [ a owl:Restriction ; owl:onProperty "
            f"oa:hasAtomicPart ; {restriction.format(f=filler)} ] .\n")
    kb, m, n = stack(base=STACK.replace("ex:A2 a ex:Three", "ex:A2 a ex:Side") + side)
    assert m._child_classes(n("A2")) == [] and m.subassemblages(n("A2")) == []


# -------------------------------------------------------------------------------- established
def test_established_assemblages_and_connections(stack):
    kb, m, n = stack('ex:A1 oa:assemblageEstablished true .\nex:A2 oa:assemblageEstablished false .\n'
                     'ex:A3 oa:assemblageEstablished ex:b0 .\nex:C9 a ex:OnBlock .\n')
    assert m.established(n("A1")) and not m.established(n("A2")) and not m.established(n("A3"))
    assert not m.established(n("b0"))
    assert m.connection_established(n("C1"))        # used by an established assemblage
    assert not m.connection_established(n("C2"))    # used only by one that is not
    assert m.connection_established(n("C9"))        # used by none: a holder-like connection


def test_a_connection_used_by_two_assemblages_is_established_by_either(stack):
    kb, m, n = stack('ex:A9 a ex:Two ; oa:usesConnection ex:C1 ; oa:assemblageEstablished true .\n')
    assert set(m.assemblages_using(n("C1"))) == {n("A1"), n("A9")}
    assert m.connection_established(n("C1"))
    kb, m, n = stack('ex:A9 a ex:Two ; oa:usesConnection ex:C1 .\n')
    assert not m.connection_established(n("C1"))


# ------------------------------------------------------------------------------- completeness
def test_a_complete_stack_is_specified(stack):
    kb, m, n = stack()
    for a in ("A1", "A2", "A3"):
        assert m.unsatisfied(n(a)) == [] and not m.underspecified(n(a)) and m.specified(n(a)), a
    assert m.required(n("A3")) == [n("A2")] and m.required(n("A1")) == []
    assert _names(kb, m.closure(n("A3"))) == ["A3", "A2", "A1"]
    assert m.closure(n("A1")) == [n("A1")]


def test_a_missing_affordance_leaves_the_assemblage_and_every_one_above_unspecified(stack):
    """Paper §5: planning ends when the target and everything it requires are fully specified.
    C1 without b0's top joins one part: A1 is underspecified (its connection lacks a top, it
    has one part, not two blocks), A2 and A3 satisfy their own restrictions but are not specified."""
    kb, m, n = stack(base=STACK.replace("oa:consumesAffordance ex:b1_bottom, ex:b0_top", "oa:consumesAffordance ex:b1_bottom"))
    a1, c1 = n("A1"), n("C1")
    un = m.unsatisfied(a1)
    assert (a1, m.two_parts) not in un                     # the connection's own restriction says it
    assert (c1, Card(_oa(kb, "consumesAffordance"), 1, 1, Named(n("Top")))) in un
    assert (a1, Card(_oa(kb, "hasAtomicPart"), 2, 2, Named(n("Block")))) in un
    assert m.underspecified(a1) and not m.specified(a1)
    for a in ("A2", "A3"):
        assert not m.underspecified(n(a)) and not m.specified(n(a)), a


def test_a_connection_joining_one_part_builds_nothing(stack):
    """An assemblage class with no restriction on the parts of its connection: the structural
    requirement (its connection joins two parts) is still checked."""
    tbox = TBOX + ("ex:Loose a owl:Class ; rdfs:subClassOf oa:Assemblage .\n"
                   "ex:L a ex:Loose ; oa:usesConnection ex:CL .\nex:CL a oa:PartConnection ;"
                   " oa:consumesAffordance ex:b0_top .\n") + _block(0)
    kb, m, n = stack(base=tbox)
    assert m.unsatisfied(n("L")) == [(n("L"), m.two_parts)]
    assert m.two_parts == Card(_oa(kb, "hasAtomicPart"), 2, None, Named(kb.tbox.THING_ID))
    kb, m, n = stack(base=tbox + "ex:CL oa:consumesAffordance ex:b1_bottom .\n" + _block(1))
    assert m.unsatisfied(n("L")) == []
    kb, m, n = stack(base=TBOX + "ex:L a ex:Loose .\nex:Loose a owl:Class ; rdfs:subClassOf oa:Assemblage .\n")
    un = m.unsatisfied(n("L"))                             # no connection at all: the usesConnection need
    assert un and all(x == n("L") for x, _ in un) and (n("L"), m.two_parts) not in un


def test_only_structural_restrictions_keep_an_assemblage_unspecified(stack):
    """Restrictions on parts, connections, affordances and links count, also on their inverses;
    others (where the parts lie, how they are grasped) do not."""
    extra = ("ex:Odd a owl:Class ; rdfs:subClassOf ex:Two, [ a owl:Restriction ; owl:onProperty oa:graspAt ;"
             " owl:someValuesFrom owl:Thing ] .\nex:A1 a ex:Odd .\n")
    kb, m, n = stack(extra)
    assert m.unsatisfied(n("A1")) == [] and m.specified(n("A3"))
    inverse = ("ex:Linked a owl:Class ; rdfs:subClassOf ex:Two, [ a owl:Restriction ; owl:onProperty "
               "[ owl:inverseOf oa:linksAssemblage ] ; owl:someValuesFrom ex:Plate ] .\nex:A1 a ex:Linked .\n")
    kb, m, n = stack(inverse)
    un = m.unsatisfied(n("A1"))
    assert [kb.name(r.filler.id) for _x, r in un] == ["Plate"] and un[0][1].prop == inv(_oa(kb, "linksAssemblage"))
    assert not m.specified(n("A3"))


def test_required_follows_linked_and_linking_assemblages(stack):
    """A finished Two may have to be linked by a Three (``linkedByAssemblage some Three``): the Three
    is required too. ``max`` restrictions (min 0) and restrictions on inverses require nothing."""
    linked = ("ex:LinkedTwo a owl:Class ; rdfs:subClassOf ex:Two, [ a owl:Restriction ; owl:onProperty "
              "oa:linkedByAssemblage ; owl:someValuesFrom ex:Three ] .\nex:A1 a ex:LinkedTwo .\n")
    kb, m, n = stack(linked)
    assert m.required(n("A1")) == [n("A2")]
    assert _names(kb, m.closure(n("A1"))) == ["A1", "A2"]
    assert _names(kb, m.closure(n("A2"))) == ["A2", "A1"]
    at_most = linked.replace("owl:someValuesFrom ex:Three", 'owl:maxQualifiedCardinality "1"^^xsd:nonNegativeInteger ;'
                             " owl:onClass ex:Three")
    kb, m, n = stack(at_most)
    assert m.required(n("A1")) == []
    exactly = linked.replace("owl:someValuesFrom ex:Three", 'owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ;'
                             " owl:onClass ex:Three")
    kb, m, n = stack(exactly)
    assert m.required(n("A1")) == [n("A2")]
    # linksAssemblage on the assemblage itself, and a filler the linked one is not an instance of
    links = ("ex:Links a owl:Class ; rdfs:subClassOf ex:Three, [ a owl:Restriction ; owl:onProperty "
             "oa:linksAssemblage ; owl:someValuesFrom ex:Two ] .\nex:A2 a ex:Links .\n"
             "ex:A2 oa:linksAssemblage ex:A1, ex:b0, ex:A3 .\n")
    kb, m, n = stack(links)
    assert m.required(n("A2")) == [n("A1")]                # A3 is no Two, b0 no assemblage
    inverse = ("ex:Inv a owl:Class ; rdfs:subClassOf ex:Two, [ a owl:Restriction ; owl:onProperty "
               "[ owl:inverseOf oa:linkedByAssemblage ] ; owl:someValuesFrom ex:Three ] .\nex:A1 a ex:Inv .\n"
               "ex:A2 oa:linkedByAssemblage ex:A1 .\n")
    kb, m, n = stack(inverse)
    assert m.required(n("A1")) == []


def test_required_is_recomputed_when_the_beliefs_change(stack):
    kb, m, n = stack()
    assert m.required(n("A2")) == [n("A1")] and m.specified(n("A2"))
    assert kb.store.remove(n("C1"), _oa(kb, "consumesAffordance"), n("b0_top"))
    assert not m.specified(n("A2"))
    kb.store.add(n("C1"), _oa(kb, "consumesAffordance"), n("b0_top"))
    assert m.specified(n("A2"))
    assert kb.store.remove(n("C2"), _oa(kb, "consumesAffordance"), n("b1_top"))
    assert m.required(n("A2")) == []


# ---------------------------------------------------------------------------- taken affordances
def test_what_a_part_affords_and_a_consumed_affordance_are_taken(stack):
    kb, m, n = stack("ex:C9 a ex:OnBlock .\nex:A4 a ex:Two .\n")
    has_aff, needs, uses = _oa(kb, "hasAffordance"), _oa(kb, "needsAffordance"), _oa(kb, "usesConnection")
    assert m.r.no_new_value == m.affordance_taken
    assert m.affordance_taken(n("b0"), has_aff) and m.affordance_taken(n("b0_top"), inv(has_aff))
    assert m.affordance_taken(n("C1"), inv(uses))               # used by A1: no other assemblage
    assert not m.affordance_taken(n("C9"), inv(uses))
    assert not m.affordance_taken(n("A4"), uses)                # an assemblage may take a connection
    assert m.affordance_taken(n("b0_top"), inv(needs))          # consumed by C1
    assert m.affordance_taken(n("b0_top"), inv(_oa(kb, "consumesAffordance")))
    assert not m.affordance_taken(n("b3_top"), inv(needs))      # free
    assert not m.affordance_taken(n("C9"), needs)
    assert not m.affordance_taken(n("A1"), _oa(kb, "linksAssemblage"))
    assert not m.affordance_taken(n("A1"), inv(_oa(kb, "linksAssemblage")))


# ------------------------------------------------------------------- two parts of the same type
def test_a_connection_needing_two_blocks_takes_a_second_block(stack):
    kb, m, n = stack("ex:A9 a ex:Two ; oa:usesConnection ex:C9 .\nex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b3_top .\n")
    needs, c9 = _oa(kb, "needsAffordance"), n("C9")
    assert not m.distinct_part_filter(c9, needs, n("b3_bottom"))   # b3 again: A9 needs two distinct blocks
    assert m.distinct_part_filter(c9, needs, n("loose_aff"))       # an affordance of no part
    assert m.distinct_part_filter(c9, inv(needs), n("b3_bottom"))  # the inverse direction is not filtered
    assert m.distinct_part_filter(c9, needs, n("plate_slot"))      # another part (no joint cycle)


def test_a_second_affordance_of_a_part_is_fine_once_the_assemblage_has_its_parts(stack):
    kb, m, n = stack("ex:A9 a ex:Two ; oa:usesConnection ex:C9 .\n"
                     "ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b3_top, ex:plate_slot .\n"
                     "ex:plate a ex:Block .\n")
    assert m.distinct_part_filter(n("C9"), _oa(kb, "needsAffordance"), n("b3_bottom"))   # b3 and plate: 2 blocks
    # an assemblage whose class asks for no two parts of a type takes the same part again
    kb, m, n = stack("ex:L a oa:Assemblage ; oa:usesConnection ex:C9 .\nex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b3_top .\n")
    assert m.distinct_part_filter(n("C9"), _oa(kb, "needsAffordance"), n("b3_bottom"))


def test_two_blocks_of_a_needed_type_counted_only_when_of_that_type(stack):
    """``hasAtomicPart exactly 2 Block``: a plate in the connection is no second block."""
    kb, m, n = stack("ex:A9 a ex:Two ; oa:usesConnection ex:C9 .\n"
                     "ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b3_top, ex:plate_slot .\n")
    assert not m.distinct_part_filter(n("C9"), _oa(kb, "needsAffordance"), n("b3_bottom"))
    # the plate itself is no block: the restriction does not hold it back
    assert m.distinct_part_filter(n("C9"), _oa(kb, "needsAffordance"), n("plate_slot"))


# ------------------------------------------------------------------------------ joint cycles
CYCLE = TBOX + "".join(_block(k) for k in range(3)) + _on("A1", "Two", "C1", 1, 0) + _on("A2", "Two", "C2", 2, 1)


def test_a_joint_that_would_close_a_cycle_of_blocks_is_refused(stack):
    """b1 on b0 and b2 on b1: putting b0 on b2 closes a cycle no robot can build; b0 on the plate
    or a fresh block on b2 is fine. Both directions: the upper part already in the connection,
    or the lower one."""
    needs = "needsAffordance"
    kb, m, n = stack("ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b0_bottom .\n", base=CYCLE)
    assert not m.distinct_part_filter(n("C9"), _oa(kb, needs), n("b2_top"))       # b0 on b2
    assert m.distinct_part_filter(n("C9"), _oa(kb, needs), n("plate_slot"))       # b0 on the plate
    kb, m, n = stack("ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b2_top .\n", base=CYCLE)
    assert not m.distinct_part_filter(n("C9"), _oa(kb, needs), n("b0_bottom"))    # b0 on b2 again
    assert not m.distinct_part_filter(n("C9"), _oa(kb, needs), n("b1_bottom"))    # b1 on b2 on b1
    kb, m, n = stack("ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b2_top .\n" + _block(3), base=CYCLE)
    assert m.distinct_part_filter(n("C9"), _oa(kb, needs), n("b3_bottom"))        # a fresh block on b2
    kb, m, n = stack("ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b1_top .\n", base=CYCLE)
    assert not m.distinct_part_filter(n("C9"), _oa(kb, needs), n("b0_bottom"))    # b0 on b1 on b0
    assert m.distinct_part_filter(n("C9"), _oa(kb, needs), n("plate_slot"))


def test_a_cycle_is_seen_only_along_joints_of_the_same_kind(stack):
    """b0 on b2 by a joint of another kind closes no cycle of stacking joints."""
    other = ("ex:Glue a owl:Class ; rdfs:subClassOf oa:PartConnection .\n"
             "ex:C9 a ex:Glue ; oa:consumesAffordance ex:b0_bottom .\n")
    kb, m, n = stack(other, base=CYCLE)
    assert m.distinct_part_filter(n("C9"), _oa(kb, "needsAffordance"), n("b2_top"))


def test_a_cycle_is_seen_in_the_current_beliefs(stack):
    kb, m, n = stack("ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b0_bottom .\n", base=CYCLE)
    needs, cons = _oa(kb, "needsAffordance"), _oa(kb, "consumesAffordance")
    assert not m.distinct_part_filter(n("C9"), needs, n("b2_top"))
    assert kb.store.remove(n("C2"), cons, n("b1_top"))        # b2 is no longer on b1
    assert m.distinct_part_filter(n("C9"), needs, n("b2_top"))
    kb.store.add(n("C2"), cons, n("b1_top"))
    assert not m.distinct_part_filter(n("C9"), needs, n("b2_top"))


def test_joints_of_parts_with_alike_affordances_have_no_direction(stack):
    """Two parts joined top to top give no upper and lower part: no cycle is ever claimed."""
    kb, m, n = stack("ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b0_top .\n", base=CYCLE)
    assert m.distinct_part_filter(n("C9"), _oa(kb, "needsAffordance"), n("b2_top"))


def test_a_part_already_joined_alike_is_tried_last(stack):
    kb, m, n = stack("ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b0_bottom .\n" + _block(3), base=CYCLE)
    needs = _oa(kb, "needsAffordance")
    assert m.joined_alike(n("C9"), needs, n("b2_top"))          # b2 is in a stacking joint (C2)
    assert not m.joined_alike(n("C9"), needs, n("b3_top"))      # b3 is in none
    assert not m.joined_alike(n("C9"), inv(needs), n("b2_top"))
    assert not m.joined_alike(n("C9"), needs, n("loose_aff"))
    assert not m.joined_alike(n("C9"), needs, n("b0_top"))      # b0 is in C9 already
    glue = ("ex:Glue a owl:Class ; rdfs:subClassOf oa:PartConnection .\n"
            "ex:C9 a ex:Glue ; oa:consumesAffordance ex:b0_bottom .\n")
    kb, m, n = stack(glue, base=CYCLE)
    assert not m.joined_alike(n("C9"), _oa(kb, "needsAffordance"), n("b2_top"))   # joined, but not alike


# ----------------------------------------------------------------------- preferred affordances
def test_the_affordances_of_the_sub_assemblage_parts_come_first(stack):
    kb, m, n = stack()
    needs = _oa(kb, "needsAffordance")
    # the affordances of the sub-assemblage A1's parts (b0, b1), in the defined order of the load
    assert _names(kb, m.preferred_affordances(n("C2"), needs)) == ["b0_bottom", "b0_top", "b1_bottom", "b1_top"]
    assert m.preferred_affordances(n("C1"), needs) == []                 # A1 has no sub-assemblage
    assert m.preferred_affordances(n("C2"), inv(needs)) == []
    assert m.preferred_affordances(n("C2"), _oa(kb, "usesConnection")) == []
    assert _names(kb, m.preferred_affordances(n("C2"), _oa(kb, "consumesAffordance")))[:1] == ["b0_bottom"]


def test_the_vocabulary_terms_of_the_model(stack):
    kb, m, _n = stack()
    assert (Named(_oa(kb, "AssemblyConnection")), Named(_oa(kb, "GraspingAffordance"))) == (m.CONNECTION, m.GRASP_AFF)
    assert Some(m.uses, m.CONNECTION) != m.two_parts


def test_two_cycle_checks_in_one_belief_state(stack):
    """Two joints being chosen at once (C9: b0 on something, C8: something on b2): each check
    searches from its own part."""
    kb, m, n = stack("ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b0_bottom .\n"
                     "ex:C8 a ex:OnBlock ; oa:consumesAffordance ex:b2_top .\n", base=CYCLE)
    needs = _oa(kb, "needsAffordance")
    assert not m.distinct_part_filter(n("C9"), needs, n("b2_top"))      # b0 on b2
    assert not m.distinct_part_filter(n("C8"), needs, n("b0_bottom"))   # b0 on b2, seen from b2
    assert m.distinct_part_filter(n("C9"), needs, n("plate_slot"))
    assert not m.distinct_part_filter(n("C8"), needs, n("b1_bottom"))   # b1 on b2 on b1


def test_a_diamond_of_joints_is_no_cycle(stack):
    """b1 and b2 both sit on the wide block w; b1 on b2 as well closes no cycle (the joints point
    down: b1 → b2 → w and b1 → w)."""
    wide = ("ex:w a ex:Block ; oa:hasAffordance ex:w_top1, ex:w_top2 .\nex:w_top1 a ex:Top .\nex:w_top2 a ex:Top .\n"
            "ex:C1 a ex:OnBlock ; oa:consumesAffordance ex:b1_bottom, ex:w_top1 .\n"
            "ex:C2 a ex:OnBlock ; oa:consumesAffordance ex:b2_bottom, ex:w_top2 .\n"
            "ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b2_top .\n")
    kb, m, n = stack(wide, base=TBOX + "".join(_block(k) for k in range(3)))
    assert m.distinct_part_filter(n("C9"), _oa(kb, "needsAffordance"), n("b1_bottom"))


def test_a_cycle_of_glued_parts_is_seen_only_along_glue(stack):
    """b2 is glued to b3 and C9 glues b0 to something: gluing b0 to b2 closes no cycle of glue
    joints, although b0 → b1 → b2 are stacked (joints of another kind)."""
    glue = ("ex:Glue a owl:Class ; rdfs:subClassOf oa:PartConnection .\n"
            "ex:G1 a ex:Glue ; oa:consumesAffordance ex:b3_bottom, ex:b2_top .\n"
            "ex:C9 a ex:Glue ; oa:consumesAffordance ex:b0_bottom .\n")
    kb, m, n = stack(glue + _block(3), base=CYCLE)
    assert m.distinct_part_filter(n("C9"), _oa(kb, "needsAffordance"), n("b2_top"))
    # b3 glued on b2, gluing b2 on b3 again closes a cycle of glue joints
    glue2 = glue.replace("ex:C9 a ex:Glue ; oa:consumesAffordance ex:b0_bottom .", "ex:C9 a ex:Glue ; oa:consumesAffordance ex:b3_top .")
    kb, m, n = stack(glue2 + _block(3), base=CYCLE)
    assert not m.distinct_part_filter(n("C9"), _oa(kb, "needsAffordance"), n("b2_bottom"))


def test_a_joint_that_joins_other_parts_is_seen_anew(stack):
    """The direction of a joint is remembered while it consumes the same affordances. C1 puts b1
    on b0, so b0 on b1 closes a cycle; once C1 puts b2 on b0 instead, it does not."""
    base = TBOX + "".join(_block(k) for k in range(3)) + _on("A1", "Two", "C1", 1, 0)
    kb, m, n = stack("ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b0_bottom .\n", base=base)
    needs, cons = _oa(kb, "needsAffordance"), _oa(kb, "consumesAffordance")
    assert not m.distinct_part_filter(n("C9"), needs, n("b1_top"))
    assert kb.store.remove(n("C1"), cons, n("b1_bottom"))
    kb.store.add(n("C1"), cons, n("b2_bottom"))
    assert m.distinct_part_filter(n("C9"), needs, n("b1_top"))
    assert not m.distinct_part_filter(n("C9"), needs, n("b2_top"))


def test_a_linked_assemblage_whose_connection_only_needs_is_a_sub_assemblage(small_kb):
    """A3 (a Four) links A2 (a Three) only through what its connection needs (C2 consumes
    nothing): whatever satisfies A3's ``linksAssemblage some Three`` must be specified for A3 to
    be. A four-block stack was once called complete this way (the validator disagreed)."""
    kb = small_kb(TBOX + "".join(_block(k) for k in range(3)) + """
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


# ------------------------------------------------------------------ walks over shared and cyclic requirements
HUBS = TBOX + ("ex:Hub a owl:Class ; rdfs:subClassOf oa:Assemblage, [ a owl:Restriction ; "
               "owl:onProperty oa:usesConnection ; owl:someValuesFrom [ a owl:Restriction ; "
               "owl:onProperty oa:linksAssemblage ; owl:someValuesFrom ex:Hub ] ] .\n")


def _hubs(links: dict[int, list[int]], n: int, broken: tuple[int, ...] = ()) -> str:
    """Hubs H1 … Hn, Hk on connection Kk joining blocks b(2k) and b(2k+1) (a block of its own each);
    Kk links the hubs ``links[k]`` (told, in that order); a broken hub's connection lacks its bottom."""
    out = HUBS + "".join(_block(k) for k in range(2, 2 * n + 2))
    for k in range(1, n + 1):
        consumed = [f"ex:b{2 * k}_top"] + ([] if k in broken else [f"ex:b{2 * k + 1}_bottom"])
        out += (f"ex:H{k} a ex:Hub, owl:NamedIndividual ; oa:usesConnection ex:K{k} .\n"
                f"ex:K{k} a ex:OnBlock, owl:NamedIndividual ; oa:consumesAffordance {', '.join(consumed)} .\n")
        for j in links.get(k, []):
            out += f"ex:K{k} oa:linksAssemblage ex:H{j} .\n"
    return out


def test_a_walk_reaching_an_assemblage_twice_goes_on_after_it(stack):
    """H1 requires H2, H3 and H4, H2 requires H3 too, H3 requires H5: H3 is reached twice, and
    what lies after it in the walk (H4, and H5 below H3) still belongs to H1's parts and closure."""
    kb, m, n = stack(base=_hubs({1: [2, 3, 4], 2: [3], 3: [5]}, 5))
    assert _names(kb, m.subassemblages(n("H1"))) == ["H2", "H3", "H4"]
    assert sorted(_names(kb, m.closure(n("H1")))) == ["H1", "H2", "H3", "H4", "H5"]
    assert sorted(_names(kb, m.all_parts(n("H1")))) == sorted(f"b{k}" for k in range(2, 12))
    assert all(m.specified(n(f"H{k}")) for k in range(1, 6))


def test_an_assemblage_settled_earlier_in_the_walk_keeps_its_answer_for_the_others(stack):
    """H1 requires H2 and H3, both require H4, whose requirement H5 is underspecified: the walk from
    H1 settles H4 below H2 first, and H3, reached later, is not specified either (asked after the
    walk, from the answers it kept)."""
    kb, m, n = stack(base=_hubs({1: [2, 3], 2: [4], 3: [4], 4: [5]}, 5, broken=(5,)))
    assert not m.specified(n("H1"))
    assert [m.specified(n(f"H{k}")) for k in range(2, 6)] == [False, False, False, False]
    # the same questions in another order, in a fresh belief state
    kb, m, n = stack(base=_hubs({1: [2, 3], 2: [4], 3: [4], 4: [5]}, 5, broken=(5,)))
    assert [m.specified(n(f"H{k}")) for k in (3, 2, 1)] == [False, False, False]


@pytest.mark.parametrize("start", [1, 2, 3])
def test_assemblages_that_require_each_other_share_one_answer(stack, start):
    """H1 → H2 → H3 → H1, a cycle, with H1's connection lacking its bottom: asked from any of
    them first, none is specified (the cycle is settled as one); without the broken hub, all are."""
    kb, m, n = stack(base=_hubs({1: [2], 2: [3], 3: [1]}, 3, broken=(1,)))
    assert not m.specified(n(f"H{start}"))
    assert [m.specified(n(f"H{k}")) for k in (1, 2, 3)] == [False, False, False]
    kb, m, n = stack(base=_hubs({1: [2], 2: [3], 3: [1]}, 3))
    assert m.specified(n(f"H{start}")) and all(m.specified(n(f"H{k}")) for k in (1, 2, 3))


def test_a_cycle_below_the_first_assemblage_is_settled_as_one(stack):
    """H1 → H2 → H3 → H2: the cycle H2, H3 hangs below H1, and H2 is broken: H3, which requires H2,
    is not specified either (asked after the walk from H1, from the answers it kept)."""
    kb, m, n = stack(base=_hubs({1: [2], 2: [3], 3: [2]}, 3, broken=(2,)))
    assert not m.specified(n("H1"))
    assert [m.specified(n(f"H{k}")) for k in (2, 3)] == [False, False]


def test_a_part_counts_against_the_two_part_restriction_of_its_own_type_only(stack):
    """``hasAtomicPart exactly 2 Block`` and ``exactly 2 Plate`` (and a usesConnection restriction)
    on one class: the plate again in C9 is refused by the Plate restriction, read after the others;
    b3 again by the Block one."""
    pair = ("ex:Pair a owl:Class ; rdfs:subClassOf oa:Assemblage, "
            f"{_exactly('oa:usesConnection', 1, 'ex:OnBlock')}, {_exactly('oa:hasAtomicPart', 2, 'ex:Block')}, "
            f"{_exactly('oa:hasAtomicPart', 2, 'ex:Plate')} .\n"
            "ex:plate oa:hasAffordance ex:plate_b .\nex:plate_b a ex:Bottom, owl:NamedIndividual .\n")
    needs = "needsAffordance"
    kb, m, n = stack(pair + "ex:A9 a ex:Pair ; oa:usesConnection ex:C9 .\nex:C9 a ex:OnBlock ; oa:consumesAffordance ex:plate_slot .\n")
    assert not m.distinct_part_filter(n("C9"), _oa(kb, needs), n("plate_b"))
    kb, m, n = stack(pair + "ex:A9 a ex:Pair ; oa:usesConnection ex:C9 .\nex:C9 a ex:OnBlock ; oa:consumesAffordance ex:b3_top .\n")
    assert not m.distinct_part_filter(n("C9"), _oa(kb, needs), n("b3_bottom"))
