"""A tree of named frames, each posed relative to its parent (paper §3).

Every frame except the root stores ``T_parent_frame``. Transforms between any two frames are
computed on request by chaining through their lowest common ancestor. :meth:`FrameTree.reroot`
inverts the links on a path so that a frame becomes the root of its subtree, like KnowRob's
``assemblage_part_make_reference`` (reference report §3.1). No operation can create a cycle.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator

from owlassembly.errors import OwlAssemblyError, UnknownTermError

from .pose import Pose


class UnknownFrameError(UnknownTermError):
    """A frame name that the tree does not know (a ``KeyError``)."""

    def __init__(self, name: str) -> None:
        self.name = name
        KeyError.__init__(self, f"Unknown frame {name!r}")


class FrameError(OwlAssemblyError, ValueError):
    """An operation that the current frame state does not allow; nothing was changed."""


class FrameCycleError(FrameError):
    """Attaching a frame under itself or under one of its descendants."""


class FrameTree:
    """Named frames with poses relative to their parents, rooted at ``root`` (the world/map)."""

    def __init__(self, root: str = "world") -> None:
        self._root = root
        self._parent: dict[str, str] = {}
        self._pose: dict[str, Pose] = {}
        self._children: dict[str, set[str]] = {root: set()}

    # -- basic access ------------------------------------------------------------------------
    @property
    def root(self) -> str:
        return self._root

    def __contains__(self, name: object) -> bool:
        return name in self._children

    def __iter__(self) -> Iterator[str]:
        """Frame names except the root, sorted."""
        return iter(sorted(self._parent))

    def __len__(self) -> int:
        return len(self._parent)

    def check(self, name: str) -> None:
        """Raise :class:`UnknownFrameError` unless ``name`` is a frame (or the root)."""
        if name not in self._children:
            raise UnknownFrameError(name)

    def parent(self, name: str) -> str | None:
        """The parent frame, ``None`` for the root."""
        self.check(name)
        return self._parent.get(name)

    def pose(self, name: str) -> Pose:
        """The stored pose of ``name`` in its parent frame (identity for the root)."""
        self.check(name)
        return self._pose.get(name, Pose.identity())

    def children(self, name: str) -> tuple[str, ...]:
        self.check(name)
        return tuple(sorted(self._children[name]))

    def ancestors(self, name: str) -> tuple[str, ...]:
        """Parent, grandparent, ..., root (empty for the root)."""
        self.check(name)
        out = []
        while name in self._parent:
            name = self._parent[name]
            out.append(name)
        return tuple(out)

    def is_descendant(self, name: str, of: str) -> bool:
        """True if ``of`` is ``name`` or one of its ancestors."""
        self.check(of)
        return name == of or of in self.ancestors(name)

    def subtree(self, name: str) -> tuple[str, ...]:
        """``name`` and all of its descendants, depth first, children in sorted order."""
        self.check(name)
        out, stack = [], [name]
        while stack:
            node = stack.pop()
            out.append(node)
            stack.extend(sorted(self._children[node], reverse=True))
        return tuple(out)

    # -- transforms --------------------------------------------------------------------------
    def _pose_in_ancestor(self, name: str, ancestor: str) -> Pose:
        if name == ancestor:
            return Pose.identity()
        pose = self._pose[name]
        name = self._parent[name]
        while name != ancestor:
            pose = self._pose[name] @ pose
            name = self._parent[name]
        return pose

    def world_pose(self, name: str) -> Pose:
        """Pose of ``name`` in the root frame."""
        self.check(name)
        return self._pose_in_ancestor(name, self._root)

    def transform(self, a: str, b: str) -> Pose:
        """``T_a_b``: the pose of frame ``b`` in frame ``a``, chained through their common ancestor."""
        self.check(a)
        self.check(b)
        up_a = (a, *self.ancestors(a))
        up_b = set((b, *self.ancestors(b)))
        common = next(f for f in up_a if f in up_b)
        return self._pose_in_ancestor(a, common).inverse() @ self._pose_in_ancestor(b, common)

    # -- changes -----------------------------------------------------------------------------
    def add(self, name: str, parent: str | None = None, pose: Pose | None = None) -> None:
        """Add a new frame under ``parent`` (default: the root) with ``pose`` in the parent frame."""
        if name in self._children:
            raise FrameError(f"frame {name!r} already exists")
        parent = self._root if parent is None else parent
        self.check(parent)
        self._parent[name] = parent
        self._pose[name] = Pose.identity() if pose is None else pose
        self._children[name] = set()
        self._children[parent].add(name)

    def set_pose(self, name: str, pose: Pose) -> None:
        """Replace the stored pose of ``name`` relative to its parent (its subtree follows)."""
        self.check(name)
        if name == self._root:
            raise FrameError(f"the root frame {name!r} has no pose to set")
        self._pose[name] = pose

    def reparent(self, name: str, parent: str, pose: Pose | None = None) -> None:
        """Attach ``name`` (with its subtree) under ``parent``.

        ``pose`` is the new pose in ``parent``; ``None`` keeps the current world pose.
        Raises :class:`FrameCycleError` if ``parent`` is ``name`` or one of its descendants.
        """
        self.check(name)
        self.check(parent)
        if name == self._root:
            raise FrameCycleError(f"the root frame {name!r} cannot be attached under {parent!r}")
        if self.is_descendant(parent, name):
            raise FrameCycleError(
                f"cannot attach {name!r} under {parent!r}: {parent!r} is {name!r} or one of its descendants")
        if pose is None:
            pose = self.transform(parent, name)
        self._children[self._parent[name]].discard(name)
        self._parent[name] = parent
        self._children[parent].add(name)
        self._pose[name] = pose

    def reroot(self, name: str, within: Callable[[str], bool] = lambda _f: True) -> tuple[str, ...]:
        """Make ``name`` the root of its subtree by inverting the links above it.

        Walk up from ``name`` while the parent is not the tree root and ``within(parent)`` holds;
        each link on that path is inverted, and ``name`` takes over the top frame's parent. World
        poses do not change. Returns the former ancestors whose links were inverted, nearest first
        (KnowRob's ``OldParents``).
        """
        self.check(name)
        path = [name]
        while True:
            parent = self._parent.get(path[-1])
            if parent is None or parent == self._root or not within(parent):
                break
            path.append(parent)
        if len(path) == 1:
            return ()
        top = path[-1]
        anchor = self._parent[top]
        new_pose = self._pose_in_ancestor(name, anchor)
        old = {f: self._pose[f] for f in path}
        for child, parent in itertools.pairwise(path):
            # parent becomes a child of child: T_child_parent = inverse(T_parent_child)
            self._children[parent].discard(child)
            self._children[child].add(parent)
            self._parent[parent] = child
            self._pose[parent] = old[child].inverse()
        self._children[anchor].discard(top)
        self._children[anchor].add(name)
        self._parent[name] = anchor
        self._pose[name] = new_pose
        return tuple(path[1:])
