"""The assembly belief state: where objects are, what is connected, what is grasped (paper §3).

Each object's pose is kept in a frame in which the object is fixed:

* a free object: the world (map) frame;
* an assembly (parts linked by connections) with no part grasped: one *reference* part is posed
  in the world, every other part relative to a connected part, down a tree rooted at the
  reference;
* an assembly with a grasped part (or a single grasped object): the tree is re-rooted at the
  grasped part, which is posed in the gripper's tool frame, so the whole assembly follows the
  gripper.

The operations mirror KnowRob's ``cram_assembly_apply_connection`` / ``apply_grasp`` /
``apply_ungrasp`` (reference report §3.2). Poses are published (see :class:`PoseEvent`) only when
an operation changes an object's frame or its pose in that frame, and by :meth:`republish`.
Grippers and other robot links are frames too, but their poses are not published here.

Differences from the KnowRob code, all deliberate: a connection made while the mobile part is
grasped keeps the resulting assembly in the gripper frame (the paper's rule; KnowRob moved it to
the reference object); removing fixtures before a grasp is left to the caller
(:meth:`disconnect` with two names).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from enum import Enum

from .events import EventReason, PoseEvent, PoseListener
from .frames import FrameCycleError, FrameError, FrameTree
from .pose import Pose

_Snapshot = dict[str, tuple[str | None, Pose]]


class FrameKind(Enum):
    WORLD = "world"
    OBJECT = "object"
    LINK = "link"


class BeliefFrames:
    """Object frames, connections and grasps of the assembly belief state (paper §3).

    ``clock`` stamps events and is the default ``now`` of :meth:`republish`;
    ``republish_interval`` is the period (seconds) after which an object is published again.
    """

    def __init__(self, *, world: str = "world", clock: Callable[[], float] = time.monotonic,
                 republish_interval: float = 2.0) -> None:
        if republish_interval <= 0:
            raise ValueError("republish_interval must be positive")
        self._tree = FrameTree(world)
        self._kind: dict[str, FrameKind] = {world: FrameKind.WORLD}
        self._edges: dict[str, set[str]] = {}
        self._grasps: dict[str, str] = {}
        self._references: set[str] = set()
        self._last_published: dict[str, float] = {}
        self._listeners: list[PoseListener] = []
        self._clock = clock
        self.republish_interval = republish_interval

    # ======================================================================================
    # frames
    # ======================================================================================
    @property
    def world(self) -> str:
        return self._tree.root

    def __contains__(self, name: object) -> bool:
        return name in self._kind

    def kind(self, name: str) -> FrameKind:
        self._tree.check(name)
        return self._kind[name]

    def objects(self) -> tuple[str, ...]:
        return tuple(sorted(n for n, k in self._kind.items() if k is FrameKind.OBJECT))

    def links(self) -> tuple[str, ...]:
        return tuple(sorted(n for n, k in self._kind.items() if k is FrameKind.LINK))

    def add_object(self, name: str, pose: Pose | None = None, parent: str | None = None) -> list[PoseEvent]:
        """Add an object with ``pose`` in ``parent`` (default: the world).

        Under another object it is rigidly attached to it (a connection, as KnowRob's
        ``kr:relativeTo`` between parts); under a link it is grasped by that link.
        """
        parent = self.world if parent is None else parent
        if name in self._kind:
            raise FrameError(f"frame {name!r} already exists")
        parent_kind = self.kind(parent)
        self._tree.add(name, parent, pose)
        self._kind[name] = FrameKind.OBJECT
        self._edges[name] = set()
        if parent_kind is FrameKind.OBJECT:
            self._edges[name].add(parent)
            self._edges[parent].add(name)
        else:
            self._references.add(name)
            if parent_kind is FrameKind.LINK:
                self._grasps[name] = parent
        return self._emit({name: (None, Pose.identity())}, EventReason.ADDED)

    def add_link(self, name: str, pose: Pose | None = None, parent: str | None = None) -> None:
        """Add a robot link (e.g. a gripper tool frame) under the world or another link."""
        parent = self.world if parent is None else parent
        if name in self._kind:
            raise FrameError(f"frame {name!r} already exists")
        if self.kind(parent) is FrameKind.OBJECT:
            raise FrameError(f"link {name!r} cannot be fixed in object {parent!r}")
        self._tree.add(name, parent, pose)
        self._kind[name] = FrameKind.LINK

    def set_pose(self, name: str, pose: Pose, relative_to: str | None = None) -> None:
        """Move frame ``name`` (and everything fixed in it) to ``pose``; publishes nothing.

        ``pose`` is in the frame's current parent, or in ``relative_to`` if given. The frame
        stays fixed in its parent; e.g. moving a gripper moves what it holds.
        """
        if self.kind(name) is FrameKind.WORLD:
            raise FrameError(f"the world frame {name!r} cannot be moved")
        parent = self._tree.parent(name)
        assert parent is not None
        if relative_to is not None and relative_to != parent:
            if self._tree.is_descendant(relative_to, name):
                raise FrameCycleError(f"cannot pose {name!r} relative to its own descendant {relative_to!r}")
            pose = self._tree.transform(parent, relative_to) @ pose
        self._tree.set_pose(name, pose)

    def parent(self, name: str) -> str | None:
        """The frame in which ``name`` is fixed (``None`` for the world)."""
        return self._tree.parent(name)

    def pose(self, name: str) -> Pose:
        """The stored pose of ``name`` in its parent frame."""
        return self._tree.pose(name)

    def world_pose(self, name: str) -> Pose:
        return self._tree.world_pose(name)

    def transform(self, a: str, b: str) -> Pose:
        """``T_a_b``: the pose of ``b`` in the frame of ``a``, for any two frames."""
        return self._tree.transform(a, b)

    def children(self, name: str) -> tuple[str, ...]:
        return self._tree.children(name)

    # ======================================================================================
    # connections (assemblies)
    # ======================================================================================
    def connect(self, mobile: str, reference: str, relative_pose: Pose | None = None) -> list[PoseEvent]:
        """Apply an executed connection: ``mobile`` is now fixed to ``reference`` (report §3.2).

        The mobile part becomes the root of its own subtree (links inverted), then it is attached
        under ``reference`` with ``relative_pose`` (``T_reference_mobile``; ``None`` keeps the
        current pose), so everything connected to it moves along. The reference side keeps its
        world pose and its assembly's reference part. If both parts already belong to one
        assembly, the connection only closes a loop: it is recorded and no frame changes.
        """
        self._require_object(mobile)
        self._require_object(reference)
        if mobile == reference:
            raise FrameCycleError(f"cannot connect {mobile!r} to itself")
        comp_m = self._component(mobile)
        if reference in comp_m:
            self._add_edge(mobile, reference)
            return []
        comp_r = self._component(reference)
        if relative_pose is None:
            relative_pose = self._tree.transform(reference, mobile)
        before = self._snapshot(comp_m | comp_r)
        keep = self._reference_in(comp_r)
        self._tree.reroot(mobile, within=self._is_object)
        self._tree.reparent(mobile, reference, relative_pose)
        self._add_edge(mobile, reference)
        self._settle(comp_m | comp_r, prefer_reference=keep)
        return self._emit(before, EventReason.ENTERED_ASSEMBLY)

    def disconnect(self, name: str, other: str | None = None) -> list[PoseEvent]:
        """Remove the connections of ``name`` (only the one with ``other`` if given).

        World poses are kept. A part that is left alone goes back to the world frame (or stays
        in its gripper's frame if grasped); every remaining piece of the assembly gets a reference
        part of its own.
        """
        self._require_object(name)
        if other is not None:
            self._require_object(other)
            if other not in self._edges[name]:
                raise FrameError(f"{name!r} and {other!r} are not connected")
            dropped = {other}
        else:
            dropped = set(self._edges[name])
        if not dropped:
            return []
        comp = self._component(name)
        before = self._snapshot(comp)
        for o in dropped:
            self._edges[name].discard(o)
            self._edges[o].discard(name)
        self._settle(comp)
        return self._emit(before, EventReason.LEFT_ASSEMBLY)

    def connections(self) -> tuple[tuple[str, str], ...]:
        """All direct connections as sorted name pairs."""
        return tuple(sorted((a, b) for a, nbrs in self._edges.items() for b in nbrs if a < b))

    def neighbours(self, part: str) -> tuple[str, ...]:
        """Parts directly connected to ``part``."""
        self._require_object(part)
        return tuple(sorted(self._edges[part]))

    def assembly(self, part: str) -> tuple[str, ...]:
        """All parts of the assembly of ``part`` (its connected component), ``part`` included."""
        self._require_object(part)
        return tuple(sorted(self._component(part)))

    def connected_parts(self, part: str) -> tuple[str, ...]:
        """Parts (possibly indirectly) connected to ``part`` through connections (paper §3)."""
        return tuple(p for p in self.assembly(part) if p != part)

    def are_connected(self, a: str, b: str) -> bool:
        """True if ``a`` and ``b`` are (possibly indirectly) connected."""
        self._require_object(b)
        return a != b and b in self.assembly(a)

    def connection_transform(self, a: str, b: str) -> Pose:
        """``T_a_b`` between two connected parts (paper §3); :class:`FrameError` if not connected."""
        if not self.are_connected(a, b):
            raise FrameError(f"{a!r} and {b!r} are not connected")
        return self._tree.transform(a, b)

    def reference(self, part: str) -> str:
        """The reference part of the assembly of ``part`` (``part`` itself if it is free)."""
        return self._reference_in(set(self.assembly(part)))

    # ======================================================================================
    # grasping
    # ======================================================================================
    def grasp(self, obj: str, gripper: str, grasp_pose: Pose | None = None) -> list[PoseEvent]:
        """Apply a grasp (report §3.2): ``obj``'s assembly is re-rooted at ``obj`` under ``gripper``.

        ``grasp_pose`` is ``T_gripper_obj``; ``None`` keeps the current pose. Moving the gripper
        afterwards moves the whole assembly.
        """
        self._require_object(obj)
        if self.kind(gripper) is not FrameKind.LINK:
            raise FrameError(f"{gripper!r} is not a gripper/link frame")
        comp = self._component(obj)
        before = self._snapshot(comp)
        self._grasps[obj] = gripper
        self._settle(comp, preferred_root=obj)
        if grasp_pose is not None:
            self._tree.set_pose(obj, grasp_pose)
        return self._emit(before, EventReason.GRASPED)

    def release(self, obj: str) -> list[PoseEvent]:
        """Apply an ungrasp (report §3.2), keeping world poses.

        A free object goes back to the world frame; an assembly is re-rooted at its reference
        part, posed in the world (or stays with another gripper that still holds one of its parts).
        """
        self._require_object(obj)
        if obj not in self._grasps:
            raise FrameError(f"{obj!r} is not grasped")
        comp = self._component(obj)
        before = self._snapshot(comp)
        del self._grasps[obj]
        self._settle(comp)
        return self._emit(before, EventReason.RELEASED)

    def grasped_by(self, obj: str) -> str | None:
        """The gripper that grasps ``obj`` itself, if any."""
        self._require_object(obj)
        return self._grasps.get(obj)

    def holder(self, obj: str) -> str | None:
        """The gripper in whose tool frame ``obj``'s assembly is fixed, if any."""
        self._require_object(obj)
        top = (obj, *self._tree.ancestors(obj))
        return next((f for f in top if self._kind[f] is FrameKind.LINK), None)

    def grasped_objects(self, gripper: str | None = None) -> tuple[str, ...]:
        """Objects grasped directly (by ``gripper`` if given)."""
        if gripper is not None:
            self._tree.check(gripper)
        return tuple(sorted(o for o, g in self._grasps.items() if gripper in (None, g)))

    # ======================================================================================
    # publishing
    # ======================================================================================
    def subscribe(self, listener: PoseListener) -> Callable[[], None]:
        """Call ``listener`` with every published event; returns a function that unsubscribes."""
        self._listeners.append(listener)

        def unsubscribe() -> None:
            if listener in self._listeners:
                self._listeners.remove(listener)

        return unsubscribe

    def republish(self, now: float | None = None) -> list[PoseEvent]:
        """Publish again every object whose last publication is ``republish_interval`` old."""
        now = self._clock() if now is None else now
        due = [o for o in self.objects() if now - self._last_published[o] >= self.republish_interval]
        return self._publish(due, EventReason.REPUBLISH, now)

    def publish_all(self, now: float | None = None) -> list[PoseEvent]:
        """Publish every object now, whatever its age (e.g. for a new subscriber)."""
        now = self._clock() if now is None else now
        return self._publish(list(self.objects()), EventReason.REPUBLISH, now)

    # ======================================================================================
    # internals
    # ======================================================================================
    def _is_object(self, name: str) -> bool:
        return self._kind.get(name) is FrameKind.OBJECT

    def _require_object(self, name: str) -> None:
        if self.kind(name) is not FrameKind.OBJECT:
            raise FrameError(f"{name!r} is not an object frame")

    def _add_edge(self, a: str, b: str) -> None:
        self._edges[a].add(b)
        self._edges[b].add(a)

    def _component(self, part: str) -> set[str]:
        seen, stack = {part}, [part]
        while stack:
            for n in self._edges[stack.pop()]:
                if n not in seen:
                    seen.add(n)
                    stack.append(n)
        return seen

    def _reference_in(self, comp: set[str]) -> str:
        return min(comp & self._references)

    def _settle(self, members: Iterable[str], *, preferred_root: str | None = None,
                prefer_reference: str | None = None) -> None:
        """Restore the frame invariants for every assembly that contains one of ``members``."""
        remaining = set(members)
        while remaining:
            comp = self._component(min(remaining))
            remaining -= comp
            self._settle_component(comp, preferred_root, prefer_reference)

    def _settle_component(self, comp: set[str], preferred_root: str | None,
                          prefer_reference: str | None) -> None:
        tree, world = self._tree, self.world
        # 1. cut every link that is no longer backed by a connection or a grasp
        for x in sorted(comp):
            parent = tree.parent(x)
            assert parent is not None
            if (self._kind[parent] is FrameKind.OBJECT and parent not in self._edges[x]) or (self._kind[parent] is FrameKind.LINK and self._grasps.get(x) != parent):
                tree.reparent(x, world)
        # 2. exactly one reference part per assembly
        refs = sorted(comp & self._references)
        if prefer_reference in refs:
            ref = prefer_reference
        elif refs:
            ref = refs[0]
        else:  # a split-off piece: its top-most part
            ref = min(x for x in comp if not self._is_object(tree.parent(x) or world))
        self._references -= comp
        self._references.add(ref)
        # 3. the tree root: a grasped part under its gripper, else the reference in the world
        grasped = sorted(x for x in comp if x in self._grasps)
        if grasped:
            if preferred_root in grasped:
                root = preferred_root
            else:
                held = [x for x in grasped if tree.parent(x) == self._grasps[x]]
                root = (held or grasped)[0]
            target = self._grasps[root]
        else:
            root, target = ref, world
        tree.reroot(root, within=self._is_object)
        if tree.parent(root) != target:
            tree.reparent(root, target)
        # 4. hang the other pieces under the tree along connections, keeping world poses
        joined = set(tree.subtree(root))
        while len(joined) < len(comp):
            u, v = min((u, v) for u in joined for v in self._edges[u] if v not in joined)
            tree.reroot(v, within=self._is_object)
            tree.reparent(v, u)
            joined.update(tree.subtree(v))

    def _snapshot(self, names: Iterable[str]) -> _Snapshot:
        return {n: (self._tree.parent(n), self._tree.pose(n)) for n in names}

    def _emit(self, before: _Snapshot, reason: EventReason) -> list[PoseEvent]:
        changed = [n for n in sorted(before)
                   if (self._tree.parent(n), self._tree.pose(n)) != before[n]]
        return self._publish(changed, reason, self._clock())

    def _publish(self, names: list[str], reason: EventReason, stamp: float) -> list[PoseEvent]:
        events = [PoseEvent(n, self._tree.parent(n) or self.world, self._tree.pose(n), reason, stamp)
                  for n in names]
        for e in events:
            self._last_published[e.object] = stamp
        for listener in list(self._listeners):
            for e in events:
                listener(e)
        return events
