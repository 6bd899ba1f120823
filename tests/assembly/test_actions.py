"""Action designators (paper §6) on the KnowRob airplane and the bundled products."""

from __future__ import annotations

import pytest

from owlassembly.assembly.actions import plan_actions
from owlassembly.assembly.planning import plan
from owlassembly.kb import KnowledgeBase
from owlassembly.models.sources import bundled_product

AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"


def _names(kb, acts):
    return [(kb.name(a.connection_type), kb.name(a.mobile), sorted(kb.name(x) for x in a.fixed)) for a in acts]


@pytest.fixture(scope="module")
def knowrob_body(knowrob_dir):
    kb = KnowledgeBase.from_files([knowrob_dir / AIRPLANE], [knowrob_dir])
    p = plan(kb, "bt:BattatPlaneBody")
    return kb, p, plan_actions(p)


def test_knowrob_plane_body_designators(knowrob_body):
    """Reference §5.2's nine designators, with the window (not the top wing) as the mobile part."""
    kb, p, acts = knowrob_body
    got = _names(kb, acts)
    assert [g[0] for g in got] == [
        "BottomWingSlideInChassis", "UnderBodySlideInFrame", "MotorGrillSlideInUnderBody", "UpperBodySlideInFrame",
        "TopWingSlideInBody", "FrontWingsScrewedOnBody", "WindowSlideInBody", "PlaneWindowScrewedOnBody",
        "RearWingScrewedOnBody"]
    assert got[0][1:] == ("PlaneBottomWing_1", ["PlaneChassis_1"])
    assert got[1][1:] == ("PlaneUnderBody_1", ["PlaneBottomWing_1", "PlaneRearWing_1"])
    assert got[2][1:] == ("PlaneMotorGrill_1", ["PlaneUnderBody_1"])
    assert got[3][1:] == ("PlaneUpperBody_1", ["PlaneMotorGrill_1", "PlaneRearWing_1", "PlaneUnderBody_1"])
    assert got[4][1:] == ("PlaneTopWing_1", ["PlaneUpperBody_1"])
    assert got[6][1] == "PlaneWindow_1"          # the original chose the top wing (stale batch + IRI tie)
    assert all(g[1].startswith("BattatBolt_") for g in (got[5], got[7], got[8]))
    # the chassis is never mobile: it is on the horizontal holder and its only grasp is consumed
    assert all(g[1] != "PlaneChassis_1" for g in got)


def test_designator_text_and_grasps(knowrob_body):
    kb, p, acts = knowrob_body
    first = acts[0]
    assert first.designator(kb).startswith("[an, action, [type: 'AssembleTwoParts'], [part: [an, object, "
                                           "[type: 'PlaneBottomWing'], [name: 'PlaneBottomWing_1']]]")
    assert "[with-connection: [a, thing, [type: 'BottomWingSlideInChassis']" in first.designator(kb)
    for a in acts:
        assert a.grasp is not None
        # the grasp is not consumed by the connection being made
        assert a.grasp.affordance not in p.model.consumed(a.connection)
    bolt = acts[5]
    assert bolt.take_out and kb.name(bolt.take_out[0][0]).startswith("BoltSlideInHolder")
    assert bolt.grasp.specification is not None and kb.name(bolt.grasp.specification) == "TopGraspBoltHead_1"


def test_reference_part_and_transform(knowrob_body):
    kb, p, acts = knowrob_body
    a = acts[0]
    assert kb.name(a.reference) == "PlaneChassis_1"
    assert a.transform[0] == pytest.approx((0.035, 0.005, -0.004))


def _order_ok(p, acts):
    m = p.model
    pos = {a.assemblage: a.index for a in acts}
    for a in acts:
        for b in m.subassemblages(a.assemblage):
            if b in pos:
                assert pos[b] < pos[a.assemblage], "a sub-assemblage is connected before its parent"
    return pos


@pytest.mark.parametrize("product", ["plane", "car"])
def test_bundled_products_plan_to_sensible_actions(product):
    kb, target, strategy = bundled_product(product)
    p = plan(kb, target, strategy=strategy)
    assert p.complete, p.verdict()
    acts = plan_actions(p)
    assert acts, "a complete plan yields actions"
    created = [x for x in [*p.created, p.root] if p.model.is_assemblage(x)]
    assert {a.assemblage for a in acts} == set(created)
    _order_ok(p, acts)
    m = p.model
    for a in acts:
        assert not m.is_fixed_part(a.mobile)
        assert a.grasp is not None
    if product == "plane":
        # bolts only after the parts they fix: a screw connection's other parts are already placed
        placed: set[int] = set()
        for a in acts:
            if kb.name(a.mobile_type) == "Bolt":
                assert all(x in placed for x in a.fixed), kb.name(a.connection)
            placed.update((a.mobile, *a.fixed))
        # the variant: the top wing of the scene is a StraightWing, the assemblage asks for TopWing
        assert any(kb.name(a.mobile_type) == "StraightWing" for a in acts)


def test_plan_cli_default_is_bundled_plane(capsys):
    from owlassembly.cli import main
    assert main(["plan"]) == 0
    out = capsys.readouterr().out
    assert "actions (18):" in out and "complete: ToyPlane_1" in out


def test_plan_cli_json_has_actions(capsys):
    import json

    from owlassembly.cli import main
    assert main(["plan", "--product", "car", "--format", "json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["complete"] and d["actions"] and d["actions"][0]["type"] == "AssembleTwoParts"
    assert {"part", "with_parts", "connection", "grasp", "designator"} <= set(d["actions"][0])


def test_grasp_designator(knowrob_body):
    kb, p, acts = knowrob_body
    g = acts[5].grasp_designator(kb)
    assert g.startswith("[an, action, [type: 'Grasping'], [object: [an, object, [type: 'BattatBolt']")
    assert "[grasp-specification: 'TopGraspBoltHead_1']" in g
    assert acts[5].to_json(kb)["grasp_designator"] == g


@pytest.mark.parametrize("goal", ["BottomWingOnHolder", "TopWingOnHolder", "WindowOnHolder"])
def test_part_already_on_its_holder_is_recognized(goal):
    """The scene has the part on its holder (a connection without an assemblage): the goal is
    recognized over that connection instead of consuming the same affordances a second time."""
    kb, _target, strategy = bundled_product("plane")
    p = plan(kb, f"plane:{goal}", strategy=strategy)
    assert p.complete and p.reused, p.verdict()
    assert "already connected" in p.verdict()
    assert p.model.connection(p.root) is not None and p.model.specified(p.root)
