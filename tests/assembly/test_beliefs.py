"""The knowledge base → belief frames bridge (paper §3): poses from the KB, actions and grasps
re-parenting frames, pose events only on frame changes."""

from __future__ import annotations

import pytest

from owlassembly.assembly.actions import plan_actions
from owlassembly.assembly.beliefs import AssemblyBeliefs, BeliefBridgeError, beliefs_after, read_poses
from owlassembly.assembly.planning import plan
from owlassembly.belief import EventReason, Pose
from owlassembly.kb import KnowledgeBase
from owlassembly.models.sources import bundled_product

AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"
SIM = "http://knowrob.org/kb/battat_airplane_simulation.owl#"


@pytest.fixture(scope="module")
def body(knowrob_dir):
    kb = KnowledgeBase.from_files([knowrob_dir / AIRPLANE], [knowrob_dir])
    p = plan(kb, "bt:BattatPlaneBody")
    assert p.complete
    return kb, p, plan_actions(p)


def _f(name: str) -> str:
    return SIM + name


class Recorder:
    """Checks that every published event changes the object's frame or its pose in it."""

    def __init__(self, frames):
        self.last: dict[str, tuple[str, Pose]] = {}
        self.events = []
        self.repeats = []
        frames.subscribe(self)

    def __call__(self, e):
        prev = self.last.get(e.object)
        if prev is not None and e.reason is not EventReason.REPUBLISH and prev[0] == e.parent \
                and prev[1].isclose(e.pose, atol=0.0):
            self.repeats.append(e)
        self.last[e.object] = (e.parent, e.pose)
        self.events.append(e)


def test_frames_from_the_knowrob_scene(body):
    kb, p, _ = body
    b = AssemblyBeliefs(p.model)
    f = b.frames
    assert b.notes == []
    assert f.parent(_f("PlaneChassis_1")) == _f("BattatPlaneHorizontalHolder_1")
    assert f.parent(_f("PlaneRearWing_1")) == _f("BattatPlaneHorizontalHolder_1")
    assert f.parent(_f("PlaneBottomWing_1")) == _f("BattatBottomWingHolder_1")
    assert f.parent(_f("BattatBolt_2")) == _f("BattatBoltHolder_1")
    assert f.parent(_f("PlaneRearWheelLeft_1")) == _f("PlaneRearWing_1")
    assert f.parent(_f("BattatPlaneHorizontalHolder_1")) == f.world
    assert f.parent(_f("PlaneUnderBody_1")) == f.world
    # the stored pose is the KB's transform, in the frame it is relative to
    chassis = f.pose(_f("PlaneChassis_1"))
    assert chassis.translation == pytest.approx((-0.085, 0.0523, 0.0))
    assert chassis.quaternion == pytest.approx((0.7071067811865476, 0.0, 0.0, -0.7071067811865476))
    # an object on a holder is fixed to it: connected in the frames
    assert _f("BattatPlaneHorizontalHolder_1") in f.neighbours(_f("PlaneChassis_1"))
    assert b.individual(_f("PlaneChassis_1")) == kb.iri("sim:PlaneChassis_1")
    # one ADDED event per object
    assert {e.object for e in b.events} == set(f.objects())
    assert all(e.reason is EventReason.ADDED for e in b.events)
    poses, notes = read_poses(p.model)
    assert len(poses) == len(f.objects()) and notes == []


def test_first_action_reparents_the_bottom_wing_under_the_chassis(body):
    kb, p, acts = body
    first = acts[0]
    b = AssemblyBeliefs(p.model)
    f = b.frames
    rec = Recorder(f)
    chassis, wing = _f("PlaneChassis_1"), _f("PlaneBottomWing_1")
    before = {o: f.world_pose(o) for o in f.objects()}
    events = b.apply_action(first)
    assert f.parent(wing) == chassis
    t = Pose(first.transform[0], first.transform[1])
    assert f.transform(chassis, wing).isclose(t, atol=1e-12)
    assert f.world_pose(wing).isclose(f.world_pose(chassis) @ t, atol=1e-12)
    # the reference side did not move; the wing left its holder
    for o in (chassis, _f("BattatPlaneHorizontalHolder_1"), _f("PlaneRearWing_1"), _f("BattatBottomWingHolder_1")):
        assert f.world_pose(o).isclose(before[o], atol=1e-12)
    assert _f("BattatBottomWingHolder_1") not in f.neighbours(wing)
    assert f.are_connected(wing, chassis)
    # released at the end: nothing in the gripper, the assembly back in the world
    assert f.grasped_objects() == () and f.holder(wing) is None
    reasons = [e.reason for e in events if e.object == wing]
    assert reasons[0] is EventReason.LEFT_ASSEMBLY and EventReason.GRASPED in reasons
    assert reasons[-1] is EventReason.RELEASED
    # pose events only for objects whose frame changed; none for objects the action did not touch
    assert rec.repeats == []
    assert rec.events == events
    touched = {e.object for e in events}
    assert _f("PlaneUpperBody_1") not in touched and _f("BattatNut_1") not in touched
    assert _f("PlaneRearWheelLeft_1") not in touched     # its frame (the rear wing) did not change


def test_grasped_assembly_lives_in_the_gripper_frame(body):
    kb, p, acts = body
    first = acts[0]
    b = AssemblyBeliefs(p.model, gripper="left_gripper")
    f = b.frames
    chassis, wing = _f("PlaneChassis_1"), _f("PlaneBottomWing_1")
    b.apply_action(first, release=False)
    # §3: the grasped part is posed in the tool frame and everything connected to it follows
    assert f.grasped_by(wing) == "left_gripper" and f.parent(wing) == "left_gripper"
    assert f.holder(chassis) == "left_gripper"
    t = Pose(first.transform[0], first.transform[1])
    assert f.transform(chassis, wing).isclose(t, atol=1e-12)
    events = b.release()
    assert {e.reason for e in events} == {EventReason.RELEASED}
    assert f.parent(wing) == chassis and f.holder(wing) is None
    assert f.transform(chassis, wing).isclose(t, atol=1e-12)


def test_grasp_and_release_a_free_part(body):
    kb, p, _ = body
    b = AssemblyBeliefs(p.model)
    f = b.frames
    ub = kb.iri("sim:PlaneUnderBody_1")
    w = f.world_pose(b.frame(ub))
    ev = b.grasp(ub)
    assert [e.reason for e in ev] == [EventReason.GRASPED]
    assert f.parent(b.frame(ub)) == "gripper" and f.pose(b.frame(ub)).isclose(Pose.identity())
    f.set_pose("gripper", Pose((0.1, 0.0, 0.2)) @ f.pose("gripper"))
    assert not f.world_pose(b.frame(ub)).isclose(w)          # it moved with the gripper
    ev = b.release(ub)
    assert [e.reason for e in ev] == [EventReason.RELEASED] and f.parent(b.frame(ub)) == f.world
    assert b.release(ub) == []                               # not grasped: nothing happens


def test_release_fixtures_of_a_bolt(body):
    kb, p, acts = body
    b = AssemblyBeliefs(p.model)
    bolt = acts[5].mobile
    ev = b.release_fixtures(bolt)
    assert [e.reason for e in ev] == [EventReason.LEFT_ASSEMBLY]
    assert b.frames.parent(b.frame(bolt)) == b.frames.world
    assert b.release_fixtures(bolt) == []


def test_all_actions_keep_every_connection_transform(body):
    kb, p, acts = body
    b = AssemblyBeliefs(p.model)
    rec = Recorder(b.frames)
    b.apply_actions(acts)
    assert rec.repeats == []
    f = b.frames
    for a in acts:
        if a.transform is None or a.reference is None or a.reference == a.mobile:
            continue
        t = Pose(a.transform[0], a.transform[1])
        assert f.transform(b.frame(a.reference), b.frame(a.mobile)).isclose(t, atol=1e-9), kb.name(a.connection)
    body_parts = {b.frame(x) for x in p.model.all_parts(p.root)}
    assert body_parts <= set(f.assembly(_f("PlaneChassis_1")))
    assert f.grasped_objects() == ()
    # bolts went from the bolt holder into the plane
    assert f.parent(b.frame(acts[5].mobile)) != _f("BattatBoltHolder_1")
    assert f.parent(_f("BattatBolt_5")) == _f("BattatBoltHolder_1")       # unused
    other = beliefs_after(p, acts)
    assert set(other.frames.objects()) == set(f.objects())
    for o in f.objects():
        assert other.frames.world_pose(o).isclose(f.world_pose(o), atol=1e-12)


def test_action_without_parts_to_connect_is_an_error(body):
    kb, p, acts = body
    b = AssemblyBeliefs(p.model)
    from dataclasses import replace
    with pytest.raises(BeliefBridgeError):
        b.apply_action(replace(acts[0], fixed=(), fixed_types=()))


def test_bundled_plane_poses_in_own_vocabulary():
    kb, target, strategy = bundled_product("plane")
    p = plan(kb, target, strategy=strategy)
    assert p.complete
    b = AssemblyBeliefs(p.model)
    f = b.frames
    ns = "http://owlassembly.org/products/plane#"
    assert b.notes == []
    assert f.parent(ns + "Chassis_1") == ns + "HorizontalHolder_1"
    assert f.pose(ns + "Chassis_1").translation == pytest.approx((0.05, 0.0, 0.03))
    assert f.parent(ns + "UnderBody_1") == f.world
    assert f.parent(ns + "Bolt_1") == ns + "BoltHolder_1"
    acts = plan_actions(p)
    rec = Recorder(f)
    b.apply_actions(acts)
    assert rec.repeats == []
    parts = {b.frame(x) for x in p.model.all_parts(p.root)}
    assert parts <= set(f.assembly(ns + "Chassis_1"))
    for a in acts:
        if a.transform is None or a.reference is None or a.reference == a.mobile:
            continue
        t = Pose(a.transform[0], a.transform[1])
        assert f.transform(b.frame(a.reference), b.frame(a.mobile)).isclose(t, atol=1e-9), kb.name(a.connection)


def test_object_without_pose_is_placed_at_the_origin(small_kb):
    kb = small_kb("""
        @prefix oa: <http://owlassembly.org/ontology/assembly#> .
        oa:usesConnection a owl:ObjectProperty .
        ex:c oa:usesConnection ex:d .
        ex:a oa:hasPose ex:pa .
        ex:pa oa:translation "1 2 3" ; oa:relativeTo ex:b .
        ex:b oa:hasPose ex:pb .
        ex:pb oa:translation "0 0 1" ; oa:quaternion "not a quaternion" .
        ex:x oa:hasPose ex:px .
        ex:px oa:translation "1 0 0" ; oa:relativeTo ex:nowhere .
    """)
    b = AssemblyBeliefs.from_kb(kb)
    f = b.frames
    ex = "http://example.org/t#"
    assert f.parent(ex + "a") == ex + "b"
    assert f.world_pose(ex + "a").translation == pytest.approx((1.0, 2.0, 3.0))   # b's bad pose was ignored
    assert f.parent(ex + "x") == ex + "nowhere"
    assert any("not a quaternion" in n or "ignored" in n for n in b.notes)
    assert any("nowhere" in n for n in b.notes)
