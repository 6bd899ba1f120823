"""BeliefFrames: the assembly belief state of paper §3 and the belief updates of report §3.2."""

from __future__ import annotations

import numpy as np
import pytest

from owlassembly.belief import (
    BeliefFrames,
    EventReason,
    FrameCycleError,
    FrameError,
    FrameKind,
    Pose,
    PoseEvent,
    UnknownFrameError,
)

R = EventReason


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def T(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Pose:
    return Pose((x, y, z))


def summary(events: list[PoseEvent]) -> list[tuple[str, str, str]]:
    return [(e.object, e.parent, e.reason.value) for e in events]


def check_invariants(b: BeliefFrames) -> None:
    """Every assembly is one tree over its connections, rooted at a grasped part or its reference."""
    conns = {frozenset(c) for c in b.connections()}
    seen: set[str] = set()
    for obj in b.objects():
        if obj in seen:
            continue
        comp = set(b.assembly(obj))
        seen |= comp
        roots = [p for p in comp if b.kind(b.parent(p)) is not FrameKind.OBJECT]
        assert len(roots) == 1, (comp, roots)
        for p in comp - set(roots):
            assert frozenset((p, b.parent(p))) in conns
        root = roots[0]
        assert b.reference(obj) in comp
        grasped = [p for p in comp if b.grasped_by(p)]
        if grasped:
            assert b.parent(root) == b.grasped_by(root)
            assert all(b.holder(p) == b.parent(root) for p in comp)
        else:
            assert root == b.reference(obj) and b.parent(root) == b.world
            assert all(b.holder(p) is None for p in comp)


@pytest.fixture
def clock() -> Clock:
    return Clock()


@pytest.fixture
def belief(clock: Clock) -> BeliefFrames:
    b = BeliefFrames(clock=clock)
    b.add_link("gripper", T(0.0, 0.0, 1.0))
    return b


# -- §3: free objects, connections, grasps -------------------------------------------------------

def test_free_object_is_in_the_world(belief: BeliefFrames, clock: Clock) -> None:
    events = belief.add_object("wheel", T(1.0, 2.0, 0.0))
    assert events == [PoseEvent("wheel", "world", T(1.0, 2.0, 0.0), R.ADDED, clock.now)]
    assert belief.parent("wheel") == "world"
    assert belief.world_pose("wheel") == T(1.0, 2.0, 0.0)
    assert belief.reference("wheel") == "wheel"
    assert belief.connected_parts("wheel") == ()
    assert belief.holder("wheel") is None and belief.grasped_by("wheel") is None
    assert belief.objects() == ("wheel",) and belief.links() == ("gripper",)
    assert belief.kind("world") is FrameKind.WORLD and "wheel" in belief


def test_connect_makes_the_mobile_relative_to_the_reference(belief: BeliefFrames) -> None:
    belief.add_object("chassis", T(1.0, 0.0, 0.0))
    belief.add_object("axle", T(5.0, 5.0, 0.0))
    belief.add_object("wheel", T(6.0, 5.0, 0.0), parent="axle")  # already on the axle
    rel = Pose((0.0, 0.5, 0.0), (0.0, 0.0, 1.0, 0.0))  # 180 degrees about z
    events = belief.connect("axle", "chassis", rel)
    assert summary(events) == [("axle", "chassis", "entered_assembly")]
    assert belief.parent("axle") == "chassis" and belief.pose("axle") == rel
    assert belief.world_pose("axle").isclose(T(1.0, 0.0, 0.0) @ rel)
    # the wheel follows the axle: same pose relative to it
    assert belief.parent("wheel") == "axle" and belief.pose("wheel") == T(6.0, 5.0, 0.0)
    assert belief.world_pose("wheel").translation == pytest.approx((1.0 - 6.0, 0.5 - 5.0, 0.0))
    assert belief.connected_parts("chassis") == ("axle", "wheel")
    assert belief.connected_parts("wheel") == ("axle", "chassis")
    assert belief.assembly("axle") == ("axle", "chassis", "wheel")
    assert belief.reference("wheel") == "chassis"
    assert belief.are_connected("wheel", "chassis") and not belief.are_connected("wheel", "wheel")
    assert belief.connection_transform("chassis", "axle").isclose(rel)
    assert belief.connections() == (("axle", "chassis"), ("axle", "wheel"))
    assert belief.neighbours("axle") == ("chassis", "wheel")
    check_invariants(belief)


def test_connect_re_roots_the_mobile_subtree(belief: BeliefFrames) -> None:
    belief.add_object("a", T(1.0, 0.0, 0.0))
    belief.add_object("b", T(0.0, 1.0, 0.0), parent="a")  # a is the reference of {a, b}
    belief.add_object("r", T(0.0, 0.0, 5.0))
    events = belief.connect("b", "r", T(0.0, 0.0, 1.0))
    # make_reference: b becomes the root of {a, b}, the a->b link is inverted
    assert summary(events) == [("a", "b", "entered_assembly"), ("b", "r", "entered_assembly")]
    assert belief.pose("a").isclose(T(0.0, -1.0, 0.0))
    assert belief.world_pose("b").isclose(T(0.0, 0.0, 6.0))
    assert belief.world_pose("a").isclose(T(0.0, -1.0, 6.0))
    assert belief.reference("a") == "r"
    check_invariants(belief)


def test_grasping_a_part_moves_the_whole_assembly_with_the_gripper(belief: BeliefFrames) -> None:
    belief.add_object("chassis", T(1.0, 0.0, 0.0))
    belief.add_object("axle", T(0.0, 1.0, 0.0), parent="chassis")
    belief.add_object("wheel", T(0.0, 0.0, 1.0), parent="axle")
    belief.add_object("other", T(9.0, 9.0, 9.0))
    relative = {(a, b): belief.transform(a, b) for a in belief.assembly("axle") for b in belief.assembly("axle")}
    grasp_pose = Pose((0.0, 0.0, -0.1), (1.0, 0.0, 0.0, 0.0))
    events = belief.grasp("wheel", "gripper", grasp_pose)
    assert summary(events) == [("axle", "wheel", "grasped"), ("chassis", "axle", "grasped"),
                               ("wheel", "gripper", "grasped")]
    assert belief.parent("wheel") == "gripper" and belief.pose("wheel") == grasp_pose
    assert belief.grasped_by("wheel") == "gripper" and belief.grasped_by("axle") is None
    assert belief.grasped_objects() == ("wheel",) and belief.grasped_objects("gripper") == ("wheel",)
    assert all(belief.holder(p) == "gripper" for p in ("chassis", "axle", "wheel"))
    assert belief.holder("other") is None
    assert belief.reference("wheel") == "chassis"  # the assembly keeps its reference part
    check_invariants(belief)
    # moving the gripper moves all of them, rigidly, and publishes nothing
    log: list[PoseEvent] = []
    belief.subscribe(log.append)
    new_gripper = Pose((3.0, 2.0, 1.0), (0.0, 0.0, np.sqrt(0.5), np.sqrt(0.5)))
    belief.set_pose("gripper", new_gripper)
    assert log == []
    assert belief.world_pose("wheel").isclose(new_gripper @ grasp_pose)
    for (a, b), pose in relative.items():
        assert belief.transform(a, b).isclose(pose)
    assert belief.world_pose("chassis").isclose(new_gripper @ belief.transform("gripper", "chassis"))
    assert belief.world_pose("other") == T(9.0, 9.0, 9.0)


def test_release_restores_the_world_frame(belief: BeliefFrames) -> None:
    belief.add_object("cup", T(1.0, 0.0, 0.0))
    belief.grasp("cup", "gripper")
    assert belief.parent("cup") == "gripper"
    assert belief.world_pose("cup").isclose(T(1.0, 0.0, 0.0))
    belief.set_pose("gripper", T(0.0, 0.0, 3.0))
    moved = belief.world_pose("cup")
    assert moved.isclose(T(1.0, 0.0, 2.0))
    events = belief.release("cup")
    assert summary(events) == [("cup", "world", "released")]
    assert belief.parent("cup") == "world" and belief.world_pose("cup").isclose(moved)
    assert belief.grasped_by("cup") is None and belief.holder("cup") is None
    belief.set_pose("gripper", T())
    assert belief.world_pose("cup").isclose(moved)


def test_release_of_an_assembly_goes_back_to_its_reference(belief: BeliefFrames) -> None:
    belief.add_object("chassis", T(1.0, 0.0, 0.0))
    belief.add_object("axle", T(0.0, 1.0, 0.0), parent="chassis")
    belief.grasp("axle", "gripper")
    belief.set_pose("gripper", T(0.0, 0.0, 2.0))
    before = {p: belief.world_pose(p) for p in ("chassis", "axle")}
    events = belief.release("axle")
    assert summary(events) == [("axle", "chassis", "released"), ("chassis", "world", "released")]
    assert belief.pose("axle").isclose(T(0.0, 1.0, 0.0))
    for p, pose in before.items():
        assert belief.world_pose(p).isclose(pose)
    check_invariants(belief)


def test_connecting_while_grasped_keeps_the_assembly_in_the_gripper(belief: BeliefFrames) -> None:
    belief.add_object("axle", T(0.0, 0.0, 0.5), parent="gripper")  # held from the start
    assert belief.grasped_by("axle") == "gripper"
    belief.add_object("chassis", T(2.0, 0.0, 0.0))
    belief.add_object("holder", T(2.0, 0.0, -0.1))
    belief.connect("chassis", "holder")
    chassis_world = belief.world_pose("chassis")
    events = belief.connect("axle", "chassis", T(0.0, 0.3, 0.0))
    assert {e.object for e in events} == {"axle", "chassis", "holder"}
    assert belief.parent("axle") == "gripper"
    assert belief.world_pose("chassis").isclose(chassis_world)  # the reference side does not move
    assert belief.transform("chassis", "axle").isclose(T(0.0, 0.3, 0.0))
    assert belief.holder("holder") == "gripper" and belief.reference("axle") == "holder"
    check_invariants(belief)
    belief.release("axle")
    assert belief.parent("holder") == "world" and belief.parent("chassis") == "holder"
    check_invariants(belief)


def test_two_grippers_hand_over(belief: BeliefFrames) -> None:
    belief.add_link("left", T(-1.0, 0.0, 1.0))
    belief.add_object("a", T(0.0, 0.0, 0.0))
    belief.add_object("b", T(0.1, 0.0, 0.0), parent="a")
    belief.grasp("a", "gripper")
    belief.grasp("b", "left")  # the latest grasp carries the assembly
    assert belief.parent("b") == "left" and belief.holder("a") == "left"
    check_invariants(belief)
    belief.release("b")  # still held by the other gripper
    assert belief.parent("a") == "gripper" and belief.holder("b") == "gripper"
    check_invariants(belief)
    belief.grasp("a", "left")  # re-grasp with the other gripper
    assert belief.parent("a") == "left" and belief.grasped_objects() == ("a",)
    check_invariants(belief)


def test_regrasp_with_new_pose_publishes(belief: BeliefFrames) -> None:
    belief.add_object("a", T())
    belief.grasp("a", "gripper", T(0.0, 0.0, -0.1))
    assert belief.grasp("a", "gripper", T(0.0, 0.0, -0.1)) == []
    assert summary(belief.grasp("a", "gripper", T(0.0, 0.0, -0.2))) == [("a", "gripper", "grasped")]


def test_disconnect_goes_back_to_the_world(belief: BeliefFrames) -> None:
    # chain a - b - c with a loop c - a closed later; b is the reference
    belief.add_object("b", T(0.0, 0.0, 1.0))
    belief.add_object("a", T(1.0, 0.0, 0.0), parent="b")
    belief.add_object("c", T(0.0, 1.0, 0.0), parent="b")
    assert belief.connect("c", "a") == []  # closes a loop: recorded, no frame change
    assert belief.connections() == (("a", "b"), ("a", "c"), ("b", "c"))
    before = {p: belief.world_pose(p) for p in belief.objects()}
    events = belief.disconnect("b")
    assert summary(events) == [("a", "world", "left_assembly"), ("c", "a", "left_assembly")]
    assert belief.parent("b") == "world" and belief.connected_parts("b") == ()
    assert belief.assembly("a") == ("a", "c") and belief.reference("c") == "a"
    for p, pose in before.items():
        assert belief.world_pose(p).isclose(pose)
    check_invariants(belief)
    events = belief.disconnect("a", "c")
    assert summary(events) == [("c", "world", "left_assembly")]
    assert belief.reference("c") == "c"
    assert belief.disconnect("c") == []
    with pytest.raises(FrameError, match="not connected"):
        belief.disconnect("a", "c")
    with pytest.raises(FrameError, match="not connected"):
        belief.connection_transform("a", "c")
    check_invariants(belief)


def test_disconnect_a_grasped_part_keeps_it_in_the_gripper(belief: BeliefFrames) -> None:
    belief.add_object("a", T(1.0, 0.0, 0.0))
    belief.add_object("b", T(0.0, 1.0, 0.0), parent="a")
    belief.grasp("b", "gripper")
    events = belief.disconnect("b")
    assert summary(events) == [("a", "world", "left_assembly")]
    assert belief.parent("b") == "gripper" and belief.holder("a") is None
    check_invariants(belief)


# -- publishing ----------------------------------------------------------------------------------

def test_events_only_on_frame_changes(belief: BeliefFrames, clock: Clock) -> None:
    log: list[PoseEvent] = []
    unsubscribe = belief.subscribe(log.append)
    belief.add_object("cup", T(1.0, 0.0, 0.0))
    assert summary(log) == [("cup", "world", "added")]
    belief.set_pose("cup", T(2.0, 0.0, 0.0))  # moved, same frame: nothing yet
    belief.set_pose("cup", T(1.0, 1.0, 1.0), relative_to="gripper")
    assert belief.world_pose("cup").isclose(T(1.0, 1.0, 2.0))
    assert len(log) == 1
    clock.now += 1.0
    assert belief.republish() == [] and len(log) == 1
    clock.now += 1.0
    events = belief.republish()
    assert events == [PoseEvent("cup", "world", belief.pose("cup"), R.REPUBLISH, clock.now)]
    assert log[1:] == events
    unsubscribe()
    unsubscribe()
    belief.grasp("cup", "gripper")
    assert len(log) == 2


def test_republish_interval_and_order(clock: Clock) -> None:
    b = BeliefFrames(clock=clock, republish_interval=5.0)
    b.add_link("gripper")
    for name in ("c", "a", "b"):
        b.add_object(name, T())
    clock.now += 3.0
    b.grasp("b", "gripper")  # b is published now
    assert b.republish(104.9) == []  # a and c were published at 100, b at 103
    assert summary(b.republish(105.0)) == [("a", "world", "republish"), ("c", "world", "republish")]
    assert b.republish(107.9) == []
    events = b.republish(108.0)
    assert [e.object for e in events] == ["b"] and events[0].parent == "gripper"
    assert events[0].stamp == 108.0
    clock.now = 113.0
    assert [e.object for e in b.republish()] == ["a", "b", "c"]  # default now: the clock
    assert [e.object for e in b.publish_all()] == ["a", "b", "c"]
    with pytest.raises(ValueError):
        BeliefFrames(republish_interval=0)


def test_events_are_sorted_and_carry_the_stored_pose(belief: BeliefFrames) -> None:
    belief.add_object("z", T(0.0, 0.0, 1.0))
    belief.add_object("m", T(0.0, 1.0, 0.0), parent="z")
    belief.add_object("a", T(1.0, 0.0, 0.0), parent="m")
    events = belief.grasp("a", "gripper")
    assert [e.object for e in events] == ["a", "m", "z"]
    for e in events:
        assert e.pose == belief.pose(e.object) and e.parent == belief.parent(e.object)
        assert e.reason is R.GRASPED


# -- errors --------------------------------------------------------------------------------------

def test_unknown_frames(belief: BeliefFrames) -> None:
    belief.add_object("a")
    calls = [
        lambda: belief.world_pose("X"), lambda: belief.transform("a", "X"),
        lambda: belief.add_object("b", parent="X"), lambda: belief.add_link("l", parent="X"),
        lambda: belief.connect("a", "X"), lambda: belief.connect("X", "a"),
        lambda: belief.disconnect("X"), lambda: belief.grasp("X", "gripper"), lambda: belief.grasp("a", "X"),
        lambda: belief.release("X"), lambda: belief.set_pose("X", T()), lambda: belief.connected_parts("X"),
        lambda: belief.connection_transform("a", "X"), lambda: belief.grasped_objects("X"),
    ]
    for call in calls:
        with pytest.raises(KeyError, match="Unknown frame 'X'") as info:
            call()
        assert isinstance(info.value, UnknownFrameError)


def test_cycles_and_wrong_kinds_are_rejected(belief: BeliefFrames) -> None:
    belief.add_object("a")
    belief.add_object("b", T(1.0, 0.0, 0.0), parent="a")
    with pytest.raises(FrameCycleError, match="itself"):
        belief.connect("a", "a")
    with pytest.raises(FrameCycleError):
        belief.set_pose("a", T(), relative_to="b")
    with pytest.raises(FrameError):
        belief.add_link("camera", parent="a")  # a robot link is never fixed in an object
    with pytest.raises(FrameError, match="not a gripper"):
        belief.grasp("a", "b")
    with pytest.raises(FrameError, match="not an object"):
        belief.connect("a", "gripper")
    with pytest.raises(FrameError, match="not an object"):
        belief.grasp("gripper", "gripper")
    with pytest.raises(FrameError, match="not grasped"):
        belief.release("a")
    with pytest.raises(FrameError, match="already exists"):
        belief.add_object("gripper")
    with pytest.raises(FrameError, match="already exists"):
        belief.add_link("a")
    with pytest.raises(FrameError):
        belief.set_pose("world", T())
    assert belief.parent("b") == "a" and belief.parent("a") == "world"
    check_invariants(belief)


# -- seeded random cases -------------------------------------------------------------------------

def random_scene(rng: np.random.Generator, random_pose, clock: Clock) -> BeliefFrames:
    b = BeliefFrames(clock=clock)
    b.add_link("base", random_pose(rng))
    b.add_link("gripper", random_pose(rng), parent="base")
    b.add_link("left", random_pose(rng))
    for i in range(7):
        b.add_object(f"p{i}", random_pose(rng))
    return b


def test_transform_chain_through_objects_and_links(rng, random_pose, clock, close) -> None:
    b = random_scene(rng, random_pose, clock)
    for _ in range(4):
        m, r = rng.choice(b.objects(), size=2, replace=False)
        b.connect(str(m), str(r), random_pose(rng))
    b.grasp(str(rng.choice(b.objects())), "gripper", random_pose(rng))
    frames = ["world", *b.links(), *b.objects()]
    for _ in range(5):
        x, y, z = (str(f) for f in rng.choice(frames, size=3))
        assert close(b.transform(x, y) @ b.transform(y, z), b.transform(x, z))
        assert close(b.transform(x, y).inverse(), b.transform(y, x))
    check_invariants(b)


def test_world_poses_unchanged_by_connect_grasp_release(rng, random_pose, clock, close) -> None:
    """Connect with the current pose, grasp, release, disconnect: no world pose changes."""
    b = random_scene(rng, random_pose, clock)
    for _ in range(25):
        before = {f: b.world_pose(f) for f in b.objects()}
        op = int(rng.integers(5))
        obj = str(rng.choice(b.objects()))
        if op == 0:
            other = str(rng.choice([o for o in b.objects() if o != obj]))
            b.connect(obj, other)
        elif op == 1:
            b.grasp(obj, str(rng.choice(["gripper", "left"])))
        elif op == 2 and b.grasped_objects():
            b.release(str(rng.choice(b.grasped_objects())))
        elif op == 3:
            b.disconnect(obj)
        else:  # move a gripper: what it holds moves rigidly with it
            gripper = str(rng.choice(["gripper", "left"]))
            held = [o for o in b.objects() if b.holder(o) == gripper]
            local = {o: b.transform(gripper, o) for o in held}
            b.set_pose(gripper, random_pose(rng))
            for o in held:
                assert close(b.transform(gripper, o), local[o])
                before[o] = b.world_pose(gripper) @ local[o]
        for f, pose in before.items():
            assert close(b.world_pose(f), pose, atol=1e-8), (op, f)
        check_invariants(b)


def test_connect_snaps_mobile_side_only(rng, random_pose, clock, close) -> None:
    b = random_scene(rng, random_pose, clock)
    b.connect("p1", "p0", random_pose(rng))
    b.connect("p3", "p2", random_pose(rng))
    if rng.integers(2):
        b.grasp("p2", "gripper")
    ref_side = {p: b.world_pose(p) for p in ("p0", "p1")}
    mobile_local = b.transform("p2", "p3")
    rel = random_pose(rng)
    events = b.connect("p3", "p1", rel)
    assert {e.object for e in events} <= {"p0", "p1", "p2", "p3"} and events
    assert all(e.reason is R.ENTERED_ASSEMBLY for e in events)
    assert close(b.transform("p1", "p3"), rel)
    assert close(b.transform("p2", "p3"), mobile_local)
    for p, pose in ref_side.items():
        assert close(b.world_pose(p), pose)
    assert b.connected_parts("p0") == ("p1", "p2", "p3")
    assert close(b.connection_transform("p0", "p3"), b.world_pose("p0").inverse() @ b.world_pose("p3"))
    check_invariants(b)
