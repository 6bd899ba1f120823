"""The paper's belief-state queries (§3, §7) on the KnowRob airplane, and `owlassembly query` /
`owlassembly actions`."""

from __future__ import annotations

import json

import pytest

from owlassembly.assembly import queries as Q
from owlassembly.assembly.actions import plan_actions
from owlassembly.assembly.beliefs import beliefs_after
from owlassembly.assembly.planning import plan
from owlassembly.cli import main
from owlassembly.kb import KnowledgeBase

AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"


def _fresh(knowrob_dir) -> KnowledgeBase:
    # planning writes to the knowledge base: never plan on the shared session fixtures
    return KnowledgeBase.from_files([knowrob_dir / AIRPLANE], [knowrob_dir])


@pytest.fixture(scope="module")
def body(knowrob_dir):
    kb = _fresh(knowrob_dir)
    p = plan(kb, "bt:BattatPlaneBody")
    assert p.complete, p.verdict()
    return kb, p, plan_actions(p)


def _names(kb, xs):
    return sorted(kb.name(x) for x in xs)


def _act(kb, acts, connection_type):
    return next(a for a in acts if kb.name(a.connection_type) == connection_type)


# ---------------------------------------------------------------------------------- parts
def test_parts_of_the_root(body):
    kb, p, _ = body
    direct = Q.parts(p.model, p.root)
    assert len(direct.parts) == 4
    assert _names(kb, direct.parts) == ["PlaneMotorGrill_1", "PlaneRearWing_1", "PlaneUnderBody_1", "PlaneUpperBody_1"]
    rec = Q.parts(p.model, p.root, recursive=True)
    assert {"PlaneChassis_1", "PlaneBottomWing_1"} <= set(_names(kb, rec.parts))
    assert set(direct.parts) < set(rec.parts)
    assert rec.to_json(kb)["parts"][0].startswith("http://")
    assert rec.lines(kb)[0].startswith("BattatPlaneBody_1 contains 6 part(s)")


def test_parts_of_a_part_is_an_error(body):
    kb, p, _ = body
    with pytest.raises(Q.QueryError):
        Q.parts(p.model, kb.iri("sim:PlaneChassis_1"))


# ---------------------------------------------------------------------------------- connected
def test_connected_parts_initial_state_ignores_holders(body):
    kb, p, _ = body
    m = p.model
    chassis = kb.iri("sim:PlaneChassis_1")
    # planned connections are not established yet; the chassis only sits on the horizontal holder
    assert Q.connected_parts(m, chassis).parts == ()
    via = Q.connected_parts(m, chassis, through_fixtures=True)
    assert "BattatPlaneHorizontalHolder_1" in _names(kb, via.parts)
    assert "PlaneRearWing_1" in _names(kb, via.parts)        # also on that holder
    wing = Q.connected_parts(m, kb.iri("sim:PlaneRearWing_1"))
    assert {"PlaneRearWheelLeft_1", "PlaneRearWheelRight_1"} <= set(_names(kb, wing.parts))
    assert "PlaneChassis_1" not in _names(kb, wing.parts)


def test_connected_parts_in_the_final_state(body):
    kb, p, acts = body
    est = Q.final_state_established(acts)
    ans = Q.connected_parts(p.model, kb.iri("sim:PlaneChassis_1"), established=est)
    names = _names(kb, ans.parts)
    assert {"PlaneBottomWing_1", "PlaneUnderBody_1", "PlaneUpperBody_1", "PlaneTopWing_1", "PlaneWindow_1"} <= set(names)
    assert not any("Holder" in n for n in names)
    assert "BottomWingSlideInChassis_15" in _names(kb, ans.connections)
    json.dumps(ans.to_json(kb))


# ---------------------------------------------------------------------------------- transforms
def test_transform_of_a_direct_connection(body):
    kb, p, acts = body
    first = acts[0]
    chassis, wing = kb.iri("sim:PlaneChassis_1"), kb.iri("sim:PlaneBottomWing_1")
    t = Q.part_transform(p.model, chassis, wing, actions=acts)
    assert t.source == "connections" and len(t.path) == 1
    assert t.path[0].reference == chassis and t.path[0].placed == wing
    assert t.pose.translation == pytest.approx(first.transform[0])
    back = Q.part_transform(p.model, wing, chassis, actions=acts)
    assert (t.pose @ back.pose).isclose(type(t.pose).identity())


def test_transform_composes_connections_and_matches_the_frames(body):
    kb, p, acts = body
    rear, upper = kb.iri("sim:PlaneRearWing_1"), kb.iri("sim:PlaneUpperBody_1")
    t = Q.part_transform(p.model, rear, upper, actions=acts)
    assert [kb.name(h.connection) for h in t.path] == ["UnderBodySlideInFrame_13", "UpperBodySlideInFrame_2"]
    assert (t.path[0].pose @ t.path[1].pose).isclose(t.pose)
    b = beliefs_after(p, acts)
    assert b.frames.transform(b.frame(rear), b.frame(upper)).isclose(t.pose, atol=1e-9)
    # the chassis and the upper body are joined only through three-part connections: the frames answer
    chassis = kb.iri("sim:PlaneChassis_1")
    with pytest.raises(Q.QueryError):
        Q.part_transform(p.model, chassis, upper, actions=acts)
    f = Q.part_transform(p.model, chassis, upper, actions=acts, beliefs=b)
    assert f.source == "belief frames"
    assert f.pose.isclose(b.frames.transform(b.frame(chassis), b.frame(upper)))


def test_transform_of_unconnected_parts_is_an_error(body):
    kb, p, acts = body
    with pytest.raises(Q.QueryError, match="not connected"):
        Q.part_transform(p.model, kb.iri("sim:PlaneChassis_1"), kb.iri("sim:PlaneBottomWing_1"))  # not executed
    with pytest.raises(Q.QueryError):
        Q.part_transform(p.model, kb.iri("sim:PlaneChassis_1"), kb.iri("sim:PlanePropeller_1"), actions=acts)


# ---------------------------------------------------------------------------------- affordances
def test_used_affordances(body):
    kb, p, _ = body
    m = p.model
    ans = Q.used_affordances(m, p.root)
    assert len(ans.affordances) == len(m.consumed(m.connection(p.root))) == 6
    assert {u.part for u in ans.affordances} == set(m.parts(p.root))
    assert all(u.connection == m.connection(p.root) for u in ans.affordances)
    rec = Q.used_affordances(m, p.root, recursive=True)
    chassis_affs = [u for u in rec.affordances if kb.name(u.part) == "PlaneChassis_1"]
    assert [kb.name(u.affordance) for u in chassis_affs] == ["PlaneChassisSlideInBottomWingM_1"]
    assert kb.name(chassis_affs[0].affordance_type) == "PlaneChassisSlideInBottomWingM"
    assert any("PlaneBodySlideInM_1 (PlaneBodySlideInM) of PlaneUnderBody_1" in line for line in ans.lines(kb))
    json.dumps(rec.to_json(kb))


# ---------------------------------------------------------------------------------- incomplete / why
def test_incomplete_after_planning_is_empty(body):
    kb, p, _ = body
    ans = Q.incomplete_subassemblages(p.model, p.root)
    assert ans.specified and ans.incomplete == ()
    why = Q.why_incomplete(p.model, p.root)
    assert why.specified and why.reasons == ()
    assert why.lines(kb) == ["BattatPlaneBody_1 is fully specified"]


@pytest.fixture(scope="module")
def front_wheel(knowrob_dir):
    kb = _fresh(knowrob_dir)
    p = plan(kb, "bt:FrontWheelLeftLooseOnChassis")
    assert not p.complete
    return kb, p


def test_incomplete_for_an_unreachable_target(front_wheel):
    kb, p = front_wheel
    ans = Q.incomplete_subassemblages(p.model, p.root)
    assert not ans.specified and ans.incomplete
    assert ans.incomplete[0].assemblage == p.root and ans.incomplete[0].underspecified
    assert Q.incomplete_subassemblages(p.model, p.root, include_self=False).incomplete == ()


def test_why_incomplete_in_paper_notation(front_wheel):
    kb, p = front_wheel
    why = Q.why_incomplete(p.model, p.root)
    texts = [r["text"] for r in why.to_json(kb)["reasons"]]
    assert "hasPart exactly 1 PlaneFrontWheel" in texts
    wheel = why.reasons[texts.index("hasPart exactly 1 PlaneFrontWheel")]
    assert not wheel.specializable          # no free front wheel can become a part of it
    lines = why.lines(kb)
    assert lines[0] == "FrontWheelLeftLooseOnChassis_1 is incomplete:"
    assert any(line.strip().startswith("specify(") for line in lines)
    # the same unsatisfied restrictions as the planner's verdict
    assert {kb.name(u.individual) for u in p.unsatisfied} == {kb.name(r.individual) for r in why.reasons}


def test_incomplete_sub_assemblages_of_a_partial_plan(knowrob_dir):
    kb = _fresh(knowrob_dir)
    p = plan(kb, "bt:BattatPlaneBody", max_steps=20)
    assert not p.complete
    ans = Q.incomplete_subassemblages(p.model, p.root)
    subs = [i for i in ans.incomplete if i.assemblage != p.root]
    assert subs and all(i.depth >= 1 and i.parent is not None for i in subs)
    assert all(not p.model.specified(i.assemblage) for i in subs)
    why = Q.why_incomplete(p.model, p.root)
    assert {r.assemblage for r in why.reasons} <= {i.assemblage for i in ans.incomplete}
    assert len(Q.why_incomplete(p.model, p.root, recursive=False).reasons) <= len(why.reasons)


# ---------------------------------------------------------------------------------- grasps
def test_chassis_cannot_be_grasped_for_the_bottom_wing(body):
    kb, p, acts = body
    m = p.model
    chassis = kb.iri("sim:PlaneChassis_1")
    conn = Q.resolve_connection(m, chassis, kb.iri("bt:BottomWingSlideInChassis"))
    assert conn == acts[0].connection
    ans = Q.grasp_options(m, chassis, conn)
    assert not ans.possible and ans.grasps == ()
    assert [(kb.name(r.affordance), r.reason) for r in ans.rejected] == [
        ("PlaneChassisSlideInBottomWingM_1", "consumed by BottomWingSlideInChassis_15 itself")]
    assert ans.lines(kb)[0] == "PlaneChassis_1 cannot be grasped for BottomWingSlideInChassis_15"


def test_grasps_agree_with_the_action_planner(body):
    kb, p, acts = body
    m = p.model
    for a in acts:
        est, act = Q.state_before(acts, a.connection)
        assert act is a
        ans = Q.grasp_options(m, a.mobile, a.connection, established=est)
        assert ans.possible and ans.grasps[0] == a.grasp
        assert all(g.affordance not in m.consumed(a.connection) for g in ans.grasps)
    bolt = acts[5]
    ans = Q.grasp_options(m, bolt.mobile, bolt.connection, established=Q.state_before(acts, bolt.connection)[0])
    assert kb.name(ans.grasps[0].specification) == "TopGraspBoltHead_1"
    # an assemblage names its connection
    assert Q.resolve_connection(m, acts[0].mobile, acts[0].assemblage) == acts[0].connection
    with pytest.raises(Q.QueryError):
        Q.resolve_connection(m, acts[0].mobile, kb.iri("sim:PlaneChassis_1"))


def test_a_holder_is_never_graspable(body):
    kb, p, acts = body
    ans = Q.grasp_options(p.model, kb.iri("sim:BattatPlaneHorizontalHolder_1"), acts[0].connection)
    assert not ans.possible


# ---------------------------------------------------------------------------------- CLI
def _cli(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def _files(knowrob_dir):
    return [str(knowrob_dir / AIRPLANE), "--package-path", str(knowrob_dir)]


def test_cli_query_parts_and_connected(knowrob_dir, capsys):
    f = _files(knowrob_dir)
    code, out, _ = _cli(capsys, "query", "parts", "@root", *f, "--plan", "--target", "bt:BattatPlaneBody",
                        "--recursive", "--format", "json")
    assert code == 0
    d = json.loads(out)
    assert d["state"]["planned"] and d["state"]["complete"] and d["recursive"]
    assert len(d["parts"]) == 6
    code, out, _ = _cli(capsys, "query", "connected", "sim:PlaneChassis_1", *f)
    assert code == 0 and out.strip() == "PlaneChassis_1 is connected to no other part"
    code, out, _ = _cli(capsys, "query", "connected", "sim:PlaneChassis_1", *f, "--through-fixtures")
    assert code == 0 and "BattatPlaneHorizontalHolder_1" in out


@pytest.mark.slow
def test_cli_query_transform_grasp_why(knowrob_dir, capsys):
    f = _files(knowrob_dir)
    planned = ["--plan", "--target", "bt:BattatPlaneBody"]
    code, out, _ = _cli(capsys, "query", "transform", "sim:PlaneChassis_1", "sim:PlaneBottomWing_1", *f, *planned)
    assert code == 0 and "translation 0.035 0.005 -0.004" in out
    code, out, _ = _cli(capsys, "query", "grasp", "sim:PlaneChassis_1", "bt:BottomWingSlideInChassis", *f, *planned)
    assert code == 0 and "cannot be grasped" in out
    code, out, _ = _cli(capsys, "query", "grasp", "sim:PlaneBottomWing_1", "bt:BottomWingSlideInChassis", *f,
                        *planned, "--format", "json")
    d = json.loads(out)
    assert code == 0 and d["possible"] and d["grasps"][0]["affordance"].endswith("#PlaneBottomWingSideGraspLeft_1")
    assert d["release_from_fixtures"] == []   # the KnowRob scene has no holder connection for the bottom wing
    code, out, _ = _cli(capsys, "query", "why", "@root", *f, *planned)
    assert code == 0 and out.strip() == "BattatPlaneBody_1 is fully specified"
    code, out, _ = _cli(capsys, "query", "incomplete", "@root", *f, "--plan", "--target",
                        "bt:FrontWheelLeftLooseOnChassis")
    assert code == 0 and "FrontWheelLeftLooseOnChassis_1 (underspecified)" in out
    code, out, _ = _cli(capsys, "query", "affordances", "RearWingWithFixedWheels_1", *f)
    assert code == 0 and "of BattatBolt_1" in out


@pytest.mark.slow
def test_cli_query_errors(knowrob_dir, capsys):
    f = _files(knowrob_dir)
    code, _, err = _cli(capsys, "query", "parts", "@root", *f)
    assert code == 1 and "--plan" in err
    code, _, err = _cli(capsys, "query", "parts", "@root", *f, "--plan")
    assert code == 2 and "--target" in err
    code, _, err = _cli(capsys, "query", "parts", "sim:PlaneChassis_1", *f)
    assert code == 1 and "not an assemblage" in err
    code, _, err = _cli(capsys, "query", "transform", "sim:PlaneChassis_1", "sim:PlaneBottomWing_1", *f)
    assert code == 1 and "not connected" in err
    code, _, err = _cli(capsys, "query", "parts", "NoSuchThing_9", *f)
    assert code == 1 and "unknown" in err
    code, _, _ = _cli(capsys, "query", "nosuchkind", "x")
    assert code == 2
    code, _, _ = _cli(capsys, "query")
    assert code == 2


def test_cli_query_bundled_product(capsys):
    code, out, _ = _cli(capsys, "query", "parts", "@root", "--plan", "--product", "car", "--format", "json")
    assert code == 0
    d = json.loads(out)
    assert d["assemblage"].endswith("#ToyCar_1") and d["parts"]
    code, out, _ = _cli(capsys, "query", "incomplete", "@root", "--plan")
    assert code == 0 and "ToyPlane_1 is fully specified" in out


def test_cli_actions_text_and_json(knowrob_dir, capsys, body):
    kb, _p, acts = body
    f = _files(knowrob_dir)
    code, out, _ = _cli(capsys, "actions", *f, "--target", "bt:BattatPlaneBody")
    assert code == 0
    lines = out.splitlines()
    assert len(lines) == len(acts) == 9
    assert lines[0] == "1. " + acts[0].designator(kb)
    assert lines[0].startswith("1. [an, action, [type: 'AssembleTwoParts'], [part: [an, object, "
                               "[type: 'PlaneBottomWing'], [name: 'PlaneBottomWing_1']]]")
    code, out, _ = _cli(capsys, "actions", "--product", "car", "--format", "json")
    assert code == 0
    d = json.loads(out)
    assert d["complete"] and d["actions"][0]["type"] == "AssembleTwoParts"
    assert [a["index"] for a in d["actions"]] == list(range(1, len(d["actions"]) + 1))
    assert {"part", "with_parts", "connection", "grasp", "designator"} <= set(d["actions"][0])


def test_cli_actions_incomplete_plan(knowrob_dir, capsys):
    code, out, err = _cli(capsys, "actions", *_files(knowrob_dir), "--target", "bt:FrontWheelLeftLooseOnChassis")
    assert code == 3 and "INCOMPLETE" in err
    code, _, err = _cli(capsys, "actions", *_files(knowrob_dir))
    assert code == 2 and "--target" in err
