"""The knowledge base's objects as belief-state frames (paper §3).

:class:`AssemblyBeliefs` builds a :class:`~owlassembly.belief.BeliefFrames` from the object poses
of a knowledge base and applies action designators to it:

* KnowRob: ``ps:hasTransform`` → a ``ps:Transform`` with ``kr:translation "x y z"``,
  ``kr:quaternion "x y z w"`` and optionally ``kr:relativeTo`` the object it is posed in;
* the project's own vocabulary: ``oa:hasPose`` / ``oa:translation`` / ``oa:quaternion`` /
  ``oa:relativeTo`` (read through :class:`~owlassembly.assembly.vocabulary.AssemblyVocabulary`).

An object posed relative to another object is fixed to it (a part on a holder, a wheel on its
wing); one without ``relativeTo`` is posed in the world. Frame names are the objects' full IRIs.

:meth:`AssemblyBeliefs.apply_action` executes an :class:`~owlassembly.assembly.actions.AssembleAction`
the way §3 describes: the mobile part's rigid group is released from its fixtures (holders), the
part is grasped (its assembly is now fixed in the gripper's tool frame), moved by the gripper to
the pose the connection's transform prescribes relative to the reference part, connected (the
parts now form one assembly), and released (the assembly is posed relative to its reference part
in the world again). Pose events come from the frames, so they are emitted only when an object's
frame or its pose in that frame changes.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from ..belief import BeliefFrames, FrameKind, Pose, PoseEvent
from ..errors import OwlAssemblyError
from .actions import AssembleAction, Grasp, plan_actions
from .model import AssemblyModel


class BeliefBridgeError(OwlAssemblyError, ValueError):
    """An action or grasp that the belief frames cannot apply."""


@dataclass(frozen=True)
class KBPose:
    """One object pose read from the knowledge base."""

    object: int
    transform: int
    pose: Pose
    relative_to: int | None


def read_poses(model: AssemblyModel) -> tuple[list[KBPose], list[str]]:
    """Every object pose of the knowledge base, and notes on the ones that could not be read."""
    kb, v = model.kb, model.v
    find = kb.terms.find_iri
    has_pose, rel, tr_p, q_p = find(v.hasPose), find(v.relativeTo), find(v.translation), find(v.quaternion)
    out: list[KBPose] = []
    notes: list[str] = []
    if has_pose is None:
        return out, notes

    def lexical(s: int, p: int | None) -> str | None:
        if p is None:
            return None
        o = kb.store.first_object(s, p)
        lit = kb.literal(o) if o is not None else None
        return lit.lexical if lit is not None else None

    seen: set[int] = set()
    for s, _p, t in sorted(kb.store.match(None, has_pose, None), key=lambda x: (kb.text(x[0]), kb.text(x[2]))):
        if s in seen:
            notes.append(f"{kb.name(s)} has several poses; {kb.name(t)} is ignored")
            continue
        ts, qs = lexical(t, tr_p), lexical(t, q_p)
        try:
            pose = Pose.from_strings(ts or "0 0 0", qs or "0 0 0 1")
        except ValueError as e:
            notes.append(f"pose {kb.name(t)} of {kb.name(s)} is ignored: {e}")
            continue
        parent = kb.store.first_object(t, rel) if rel is not None else None
        seen.add(s)
        out.append(KBPose(s, t, pose, parent))
    return out, notes


class AssemblyBeliefs:
    """Belief-state frames for the objects of a knowledge base, updated by actions and grasps."""

    def __init__(self, model: AssemblyModel, *, gripper: str = "gripper",
                 clock: Callable[[], float] = time.monotonic, load: bool = True) -> None:
        self.model = model
        self.kb = model.kb
        self.gripper = gripper
        self.frames = BeliefFrames(clock=clock)
        self.events: list[PoseEvent] = []
        self.notes: list[str] = []
        self._ind: dict[str, int] = {}
        if load:
            self.load_poses()

    @classmethod
    def from_kb(cls, kb, **kwargs) -> AssemblyBeliefs:
        return cls(AssemblyModel(kb), **kwargs)

    # ------------------------------------------------------------------ names
    def frame(self, x: int) -> str:
        """The frame name of an individual (its full IRI)."""
        return self.kb.text(x)

    def individual(self, name: str) -> int:
        """The individual of a frame name."""
        if name not in self._ind:
            raise BeliefBridgeError(f"{name!r} is not the frame of an individual")
        return self._ind[name]

    def _record(self, events: list[PoseEvent]) -> list[PoseEvent]:
        self.events.extend(events)
        return events

    def ensure_object(self, x: int) -> str:
        """The frame of individual x, added at the world origin if it has no pose yet."""
        name = self.frame(x)
        if name not in self.frames:
            self.notes.append(f"{self.kb.name(x)} has no pose; placed at the world origin")
            self._ind[name] = x
            self._record(self.frames.add_object(name))
        return name

    def is_fixture(self, name: str) -> bool:
        x = self._ind.get(name)
        return x is not None and self.model.is_fixed_part(x)

    # ------------------------------------------------------------------ loading
    def load_poses(self) -> list[PoseEvent]:
        """Add a frame for every object pose of the knowledge base (parents before children)."""
        poses, notes = read_poses(self.model)
        self.notes.extend(notes)
        by_obj = {p.object: p for p in poses}
        events: list[PoseEvent] = []
        state: dict[int, int] = {}   # 1: in progress, 2: done

        def add(x: int) -> None:
            if state.get(x) == 2 or self.frame(x) in self.frames:
                state[x] = 2
                return
            if state.get(x) == 1:
                raise _Cycle(x)
            state[x] = 1
            p = by_obj.get(x)
            parent = None
            if p is not None and p.relative_to is not None:
                try:
                    add(p.relative_to)
                    parent = self.frame(p.relative_to)
                except _Cycle:
                    self.notes.append(f"the pose of {self.kb.name(x)} is relative to its own descendant; "
                                      "it is read as a world pose")
            if p is None:
                self.notes.append(f"{self.kb.name(x)} is a reference frame without a pose; "
                                  "placed at the world origin")
            name = self.frame(x)
            self._ind[name] = x
            events.extend(self.frames.add_object(name, p.pose if p else None, parent))
            state[x] = 2

        for p in poses:
            add(p.object)
        return self._record(events)

    # ------------------------------------------------------------------ grasping
    def _ensure_gripper(self, gripper: str) -> None:
        if gripper not in self.frames:
            self.frames.add_link(gripper)
        elif self.frames.kind(gripper) is not FrameKind.LINK:
            raise BeliefBridgeError(f"{gripper!r} is not a gripper frame")

    def grasp(self, part: int, grasp: Grasp | None = None, gripper: str | None = None) -> list[PoseEvent]:
        """Grasp ``part`` (through ``grasp``: the part its affordance belongs to, ``grasp.via`` when
        the grasp is through a connected part). The gripper is moved to the grasped object and
        takes over whatever it held before; the object's assembly is now fixed in the gripper."""
        gripper = gripper or self.gripper
        self._ensure_gripper(gripper)
        events: list[PoseEvent] = []
        for held in self.frames.grasped_objects(gripper):
            events += self.frames.release(held)
        target = grasp.via if grasp is not None and grasp.via is not None else part
        obj = self.ensure_object(target)
        self.frames.set_pose(gripper, self.frames.world_pose(obj), relative_to=self.frames.world)
        events += self.frames.grasp(obj, gripper, Pose.identity())
        return self._record(events)

    def release(self, part: int | None = None, gripper: str | None = None) -> list[PoseEvent]:
        """Release ``part`` (default: whatever the gripper holds), keeping world poses."""
        gripper = gripper or self.gripper
        names = [self.frame(part)] if part is not None else \
            (list(self.frames.grasped_objects(gripper)) if gripper in self.frames else [])
        events: list[PoseEvent] = []
        for n in names:
            if self.frames.grasped_by(n) is not None:
                events += self.frames.release(n)
        return self._record(events)

    # ------------------------------------------------------------------ fixtures
    def rigid_group(self, part: int) -> list[str]:
        """The frames connected to ``part`` without passing through a fixture."""
        start = self.ensure_object(part)
        seen, todo = [start], [start]
        while todo:
            p = todo.pop(0)
            for q in self.frames.neighbours(p):
                if q not in seen and not self.is_fixture(q):
                    seen.append(q)
                    todo.append(q)
        return seen

    def release_fixtures(self, part: int) -> list[PoseEvent]:
        """Detach ``part``'s rigid group from every fixture (holder) it is fixed in."""
        events: list[PoseEvent] = []
        for p in self.rigid_group(part):
            for q in self.frames.neighbours(p):
                if self.is_fixture(q) and not self.is_fixture(p):
                    events += self.frames.disconnect(p, q)
        return self._record(events)

    # ------------------------------------------------------------------ actions
    def target_pose(self, action: AssembleAction) -> tuple[str, Pose | None]:
        """The part the mobile part is attached to, and ``T_anchor_mobile`` from the connection
        transform (``None``: no transform known, keep the current pose)."""
        if not action.fixed:
            raise BeliefBridgeError(f"{self.kb.name(action.assemblage)}: the action has no part to connect to")
        ref = action.reference
        anchor = ref if ref is not None and ref != action.mobile and ref in action.fixed else action.fixed[0]
        if action.transform is None:
            return self.ensure_object(anchor), None
        # Pose checks the lengths (ValueError), the transform's numbers are read unchecked
        t = Pose(action.transform[0], action.transform[1])  # type: ignore[arg-type]
        if ref == action.mobile:       # the transform places the other part relative to the mobile one
            t = t.inverse()
        return self.ensure_object(anchor), t

    def apply_action(self, action: AssembleAction, *, grasp: bool = True, release: bool = True,
                     gripper: str | None = None) -> list[PoseEvent]:
        """Execute ``action`` in the belief state; returns the pose events it caused.

        Releases the mobile part from its fixtures, grasps it (``grasp``), moves it to the pose
        the connection transform gives relative to the reference part, connects it to every other
        part of the connection and finally releases the grasp (``release``).
        """
        gripper = gripper or self.gripper
        mobile = self.ensure_object(action.mobile)
        for x in action.fixed:
            self.ensure_object(x)
        events: list[PoseEvent] = []
        events += self.release_fixtures(action.mobile)
        anchor, rel = self.target_pose(action)
        grasped = grasp and action.grasp is not None
        if grasped:
            events += self.grasp(action.mobile, action.grasp, gripper)
            if rel is not None and not self.frames.are_connected(mobile, anchor):
                # the gripper carries the part (and what is connected to it) into place
                w_mobile = self.frames.world_pose(anchor) @ rel
                w_gripper = w_mobile @ self.frames.transform(mobile, gripper)
                self.frames.set_pose(gripper, w_gripper, relative_to=self.frames.world)
        events += self._record(self.frames.connect(mobile, anchor, rel))
        for x in action.fixed:
            other = self.frame(x)
            if other == anchor:
                continue
            if self.frames.are_connected(mobile, other):
                events += self._record(self.frames.connect(mobile, other))   # closes a loop: no frame changes
            else:
                events += self._record(self.frames.connect(other, mobile))   # attach keeping its pose
        if grasped and release:
            events += self.release(gripper=gripper)
        return events

    def apply_actions(self, actions: Iterable[AssembleAction], **kwargs) -> list[PoseEvent]:
        events: list[PoseEvent] = []
        for a in actions:
            events += self.apply_action(a, **kwargs)
        return events


class _Cycle(Exception):
    def __init__(self, x: int) -> None:
        self.x = x


def beliefs_after(plan, actions: Iterable[AssembleAction] | None = None, **kwargs) -> AssemblyBeliefs:
    """The belief frames of a plan's knowledge base after executing its actions in order."""

    b = AssemblyBeliefs(plan.model, **kwargs)
    b.apply_actions(plan_actions(plan) if actions is None else actions)
    return b


__all__ = ["AssemblyBeliefs", "BeliefBridgeError", "KBPose", "beliefs_after", "read_poses"]
