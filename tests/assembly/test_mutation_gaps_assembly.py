"""Gaps that mutation testing found in the assembly layer (issue 20): the four prioritized criteria
that choose the mobile part (paper §6), each decisive on its own and in its priority, and
``specified()`` of an assemblage whose sub-assemblage is underspecified."""

from __future__ import annotations

import pytest

from owlassembly.assembly.actions import ActionPlanner
from owlassembly.assembly.model import AssemblyModel
from owlassembly.models import ontology_catalog

HEAD = """\
@prefix oa: <http://owlassembly.org/ontology/assembly#> .
<http://example.org/t> a owl:Ontology ; owl:imports <http://owlassembly.org/ontology/assembly> .
ex:A a oa:Assemblage, owl:NamedIndividual ; oa:usesConnection ex:C .
ex:C a oa:PartConnection, owl:NamedIndividual ; oa:consumesAffordance ex:Alpha_joint, ex:Zed_joint .
"""


def _part(x: str, *, grasp=True, blocked=False, attached=False, links=0, linked_grasp=False) -> str:
    """Part ``x`` joined into ex:C through ``x_joint``. ``grasp``: it has a grasping affordance;
    ``blocked``: a fixture's (established) holder connection blocks ``x_joint``; ``attached``: an
    established holder connection holds another affordance of x on a fixture; ``links``: x is
    rigidly connected (established part connections) to that many other parts, graspable only
    when ``linked_grasp``."""
    affs = [f"ex:{x}_joint"] + ([f"ex:{x}_grasp"] if grasp else [])
    out = [f"ex:{x}_joint a oa:SlidingAffordance, owl:NamedIndividual ."]
    if grasp:
        out.append(f"ex:{x}_grasp a oa:PowerGrasp, owl:NamedIndividual .")
    if blocked:
        out += [f"ex:{x}_Jig a oa:FixedPart, owl:NamedIndividual ; oa:hasAffordance ex:{x}_Jig_a .",
                f"ex:{x}_Jig_a a oa:SlidingAffordance, owl:NamedIndividual .",
                f"ex:{x}_OnJig a oa:HolderConnection, owl:NamedIndividual ; oa:consumesAffordance ex:{x}_Jig_a ; "
                f"oa:blocksAffordance ex:{x}_joint ."]
    if attached:
        affs.append(f"ex:{x}_held")
        out += [f"ex:{x}_held a oa:SlidingAffordance, owl:NamedIndividual .",
                f"ex:{x}_Clamp a oa:FixedPart, owl:NamedIndividual ; oa:hasAffordance ex:{x}_Clamp_a .",
                f"ex:{x}_Clamp_a a oa:SlidingAffordance, owl:NamedIndividual .",
                f"ex:{x}_InClamp a oa:HolderConnection, owl:NamedIndividual ; "
                f"oa:consumesAffordance ex:{x}_Clamp_a, ex:{x}_held ."]
    for i in range(links):
        affs.append(f"ex:{x}_link{i}")
        out += [f"ex:{x}_link{i} a oa:SlidingAffordance, owl:NamedIndividual .",
                f"ex:{x}_Other{i} a oa:MobilePart, owl:NamedIndividual ; oa:hasAffordance ex:{x}_Other{i}_a"
                + (f", ex:{x}_Other{i}_grasp .\nex:{x}_Other{i}_grasp a oa:PowerGrasp, owl:NamedIndividual ."
                   if linked_grasp else " ."),
                f"ex:{x}_Other{i}_a a oa:SlidingAffordance, owl:NamedIndividual .",
                f"ex:{x}_Joined{i} a oa:PartConnection, owl:NamedIndividual ; "
                f"oa:consumesAffordance ex:{x}_link{i}, ex:{x}_Other{i}_a ."]
    out.insert(0, f"ex:{x} a oa:MobilePart, owl:NamedIndividual ; oa:hasAffordance {', '.join(affs)} .")
    return "\n".join(out) + "\n"


@pytest.fixture
def choose(small_kb):
    """``choose(alpha=..., zed=...) -> (name of the mobile part, its reasons)``. Alpha's IRI sorts
    first, so the last tie-breaker (IRI order) always favours Alpha: Zed wins only by a criterion."""
    def run(alpha: dict, zed: dict):
        kb = small_kb(HEAD + _part("Alpha", **alpha) + _part("Zed", **zed), catalog=ontology_catalog())
        m = AssemblyModel(kb)
        a, c = kb.iri("ex:A"), kb.iri("ex:C")
        parts = m.connection_parts(c)
        assert sorted(kb.name(p) for p in parts) == ["Alpha", "Zed"]
        got = ActionPlanner(m).choose_mobile(a, c, parts)
        return kb.name(got.part), got.reasons
    return run


def test_all_criteria_equal_the_iri_decides(choose):
    assert choose({}, {})[0] == "Alpha"
    assert choose({"links": 1}, {"links": 1})[0] == "Alpha"


def test_criterion_1_a_part_with_an_unblocked_grasp_is_moved(choose):
    """(1) prefer parts with an unblocked grasping affordance."""
    name, reasons = choose({"grasp": False}, {})
    assert name == "Zed" and reasons[0] == "graspable"
    assert choose({}, {"grasp": False})[0] == "Alpha"


def test_criterion_1_a_grasp_of_a_connected_part_counts(choose):
    """(1) ... or which are connected to a part with an unblocked grasping affordance."""
    # Zed has no grasp of its own but is rigidly connected to a part that has one (and so to more
    # parts than Alpha, which criterion 4 would hold against it)
    name, reasons = choose({"grasp": False}, {"grasp": False, "links": 1, "linked_grasp": True})
    assert name == "Zed" and reasons[0] == "graspable (via a connected part)"
    # without that grasp neither part is graspable, and criterion 4 decides
    assert choose({"grasp": False}, {"grasp": False, "links": 1})[0] == "Alpha"


def test_criterion_2_a_part_whose_affordance_a_fixture_blocks_is_moved(choose):
    """(2) prefer parts whose assembly affordance is blocked by a fixture (they must be moved
    anyway to expose the affordance)."""
    name, reasons = choose({}, {"blocked": True})
    assert name == "Zed" and reasons[1] == "its assembly affordance is blocked by a fixture"
    assert choose({"blocked": True}, {})[0] == "Alpha"


def test_criterion_3_a_part_not_attached_to_a_fixture_is_moved(choose):
    """(3) prefer parts that are not attached to a fixture."""
    name, reasons = choose({"attached": True}, {})
    assert name == "Zed" and reasons[2] == "not attached to a fixture"
    assert choose({}, {"attached": True})[0] == "Alpha"


def test_criterion_4_the_part_connected_to_fewer_parts_is_moved(choose):
    """(4) prefer parts connected to a small number of other parts (move small assemblages into
    big ones)."""
    name, reasons = choose({"links": 1}, {})
    assert name == "Zed" and reasons[3] == "connected to 0 other part(s)"
    name, reasons = choose({"links": 2}, {"links": 1})
    assert name == "Zed" and reasons[3] == "connected to 1 other part(s)"
    assert choose({}, {"links": 1})[0] == "Alpha"


@pytest.mark.parametrize("alpha, zed", [
    # 1 over 2: Alpha's affordance is blocked by a fixture, but Alpha cannot be grasped
    ({"grasp": False, "blocked": True}, {}),
    # 2 over 3: Zed is attached to a fixture, but its affordance is blocked by one
    ({}, {"blocked": True, "attached": True}),
    # 3 over 4: Alpha is connected to no other part, but it is attached to a fixture
    ({"attached": True}, {"links": 1}),
], ids=["grasp-before-blocked", "blocked-before-attached", "attached-before-connected"])
def test_the_criteria_are_prioritized(choose, alpha, zed):
    assert choose(alpha, zed)[0] == "Zed"


# ====================================================================================== specified
def _planned_car():
    from owlassembly.loop import AssemblyTask
    from owlassembly.models.sources import bundled_product

    kb, target, strategy = bundled_product("car")
    t = AssemblyTask(kb, target, strategy=strategy)
    assert t.plan.complete
    return kb, t.model, t.root


def _chain(m, root):
    """root, a sub-assemblage of it, one of that, ... down to a leaf (first sub-assemblage each)."""
    out = [root]
    while m.subassemblages(out[-1]):
        out.append(m.subassemblages(out[-1])[0])
    return out


@pytest.mark.parametrize("depth", [1, -1], ids=["child", "deepest"])
def test_specified_is_false_when_a_sub_assemblage_is_underspecified(depth):
    """An assemblage is fully specified when it and every assemblage it requires are (paper §5:
    planning ends when the target is fully specified). Take one part out of the connection of a
    sub-assemblage (the direct child, or the deepest one): every assemblage above it is no longer
    specified, although each of them satisfies its own restrictions."""
    kb, m, root = _planned_car()
    chain = _chain(m, root)
    assert len(chain) >= 4 and all(m.specified(a) for a in chain)
    victim = chain[depth]
    c = m.connection(victim)
    aff = m.consumed(c)[-1]
    prop = kb.iri("http://owlassembly.org/ontology/assembly#consumesAffordance")
    assert kb.store.remove(c, prop, aff)
    assert m.underspecified(victim) and not m.specified(victim)
    above = chain[:chain.index(victim)]
    for a in above:
        assert not m.underspecified(a), kb.name(a)   # its own restrictions still hold
        assert not m.specified(a), kb.name(a)
    # below the victim nothing changed
    for a in chain[chain.index(victim) + 1:]:
        assert m.specified(a), kb.name(a)


def test_a_grasp_carries_the_specification_its_affordance_is_grasped_at(small_kb):
    """``graspAt``: the grasp chosen for a part names the specification its grasping affordance
    gives; an affordance without one gives none."""
    spec = ("ex:Alpha_grasp oa:graspAt ex:TopGrip .\nex:TopGrip a oa:GraspSpecification, owl:NamedIndividual .\n")
    kb = small_kb(HEAD + _part("Alpha") + _part("Zed") + spec, catalog=ontology_catalog())
    ap = ActionPlanner(AssemblyModel(kb))
    c = kb.iri("ex:C")
    g = ap.best_grasp(kb.iri("ex:Alpha"), c)
    assert g is not None and kb.name(g.affordance) == "Alpha_grasp" and kb.name(g.specification) == "TopGrip"
    g = ap.best_grasp(kb.iri("ex:Zed"), c)
    assert g is not None and kb.name(g.affordance) == "Zed_grasp" and g.specification is None
