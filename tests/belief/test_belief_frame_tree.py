"""FrameTree: transforms between any two frames, re-rooting, cycle rejection (paper §3)."""

from __future__ import annotations

import numpy as np
import pytest

from owlassembly.belief import FrameCycleError, FrameError, FrameTree, Pose, UnknownFrameError
from owlassembly.errors import OwlAssemblyError, UnknownTermError


def random_tree(rng: np.random.Generator, random_pose, n: int = 9) -> FrameTree:
    """Frames f0..f{n-1}, each under the world or a random earlier frame."""
    tree = FrameTree()
    names = [tree.root]
    for i in range(n):
        parent = names[int(rng.integers(len(names)))]
        tree.add(f"f{i}", parent, random_pose(rng))
        names.append(f"f{i}")
    return tree


def world_poses(tree: FrameTree) -> dict[str, Pose]:
    return {f: tree.world_pose(f) for f in tree}


def test_add_and_query() -> None:
    tree = FrameTree("map")
    tree.add("a", pose=Pose((1.0, 0.0, 0.0)))
    tree.add("b", "a", Pose((0.0, 1.0, 0.0)))
    assert tree.root == "map"
    assert list(tree) == ["a", "b"] and len(tree) == 2
    assert "b" in tree and "map" in tree and "c" not in tree
    assert tree.parent("b") == "a" and tree.parent("map") is None
    assert tree.children("map") == ("a",)
    assert tree.ancestors("b") == ("a", "map")
    assert tree.subtree("a") == ("a", "b")
    assert tree.world_pose("b").translation == pytest.approx((1.0, 1.0, 0.0))
    assert tree.transform("b", "a").translation == pytest.approx((0.0, -1.0, 0.0))
    assert tree.pose("map") == Pose.identity()


def test_unknown_frames_raise_key_error() -> None:
    tree = FrameTree()
    tree.add("a")
    for call in (lambda: tree.world_pose("X"), lambda: tree.transform("a", "X"),
                 lambda: tree.add("b", "X"), lambda: tree.reparent("X", "a"),
                 lambda: tree.reroot("X"), lambda: tree.parent("X"), lambda: tree.set_pose("X", Pose())):
        with pytest.raises(KeyError) as info:
            call()
        assert isinstance(info.value, UnknownFrameError)
        assert isinstance(info.value, UnknownTermError)
        assert str(info.value) == "Unknown frame 'X'"


def test_duplicate_frame_is_rejected() -> None:
    tree = FrameTree()
    tree.add("a")
    with pytest.raises(FrameError):
        tree.add("a")
    with pytest.raises(FrameError):
        tree.add("world")


def test_cycles_are_rejected() -> None:
    tree = FrameTree()
    tree.add("a")
    tree.add("b", "a")
    tree.add("c", "b")
    for name, parent in (("a", "a"), ("a", "b"), ("a", "c"), ("b", "c"), ("world", "a")):
        with pytest.raises(FrameCycleError, match=r"cannot|root"):
            tree.reparent(name, parent)
    assert isinstance(FrameCycleError("x"), OwlAssemblyError)
    assert tree.parent("a") == "world" and tree.parent("b") == "a" and tree.parent("c") == "b"
    with pytest.raises(FrameError):
        tree.set_pose("world", Pose())


def test_reroot_inverts_the_chain() -> None:
    tree = FrameTree()
    tree.add("holder", pose=Pose((0.0, 0.0, 1.0)))
    tree.add("a", "holder", Pose((1.0, 0.0, 0.0)))
    tree.add("b", "a", Pose((0.0, 1.0, 0.0)))
    tree.add("c", "b", Pose((0.0, 0.0, 1.0)))
    tree.add("side", "a", Pose((0.0, -1.0, 0.0)))
    before = world_poses(tree)
    former = tree.reroot("c", within=lambda f: f != "holder")
    assert former == ("b", "a")
    assert tree.parent("c") == "holder" and tree.parent("b") == "c" and tree.parent("a") == "b"
    assert tree.parent("side") == "a"
    assert tree.pose("b").translation == pytest.approx((0.0, 0.0, -1.0))
    for f, p in before.items():
        assert tree.world_pose(f).isclose(p)
    assert tree.reroot("c", within=lambda f: f != "holder") == ()


# -- seeded random cases -------------------------------------------------------------------------

def test_transform_chain(rng, random_pose, close) -> None:
    tree = random_tree(rng, random_pose)
    frames = [tree.root, *tree]
    a, b, c = (frames[int(i)] for i in rng.integers(len(frames), size=3))
    assert close(tree.transform(a, b) @ tree.transform(b, c), tree.transform(a, c))
    assert close(tree.transform(a, b), tree.transform(b, a).inverse())
    assert close(tree.transform(a, a), Pose.identity())
    assert close(tree.transform(tree.root, b), tree.world_pose(b))
    assert close(tree.world_pose(a) @ tree.transform(a, b), tree.world_pose(b))


def test_reroot_keeps_world_poses(rng, random_pose, close) -> None:
    tree = random_tree(rng, random_pose)
    before = world_poses(tree)
    name = f"f{int(rng.integers(len(tree)))}"
    old_top = (name, *tree.ancestors(name))[-2]
    former = tree.reroot(name)
    assert tree.parent(name) == tree.root
    assert set(tree.subtree(name)) >= set(former) | {old_top}
    for f, p in before.items():
        assert close(tree.world_pose(f), p)


def test_reparent_keeps_world_pose_or_takes_given_pose(rng, random_pose, close) -> None:
    tree = random_tree(rng, random_pose)
    name = f"f{int(rng.integers(len(tree)))}"
    candidates = [f for f in (tree.root, *tree) if not tree.is_descendant(f, name)]
    parent = candidates[int(rng.integers(len(candidates)))]
    before = world_poses(tree)
    tree.reparent(name, parent)
    assert tree.parent(name) == parent
    for f, p in before.items():
        assert close(tree.world_pose(f), p)
    relative = random_pose(rng)
    tree.reparent(name, parent, relative)
    assert close(tree.transform(parent, name), relative)
    for descendant in tree.subtree(name)[1:]:
        assert close(tree.transform(name, descendant), before[name].inverse() @ before[descendant])
