"""What a ROS 2 tool sees of an assembly task, without any ROS library: the belief state's frames
as transforms, the parts with their state, the executive's actions and events — and
:class:`TaskWatch`, which follows a task and hands every change to sinks (a rosbag2 recording,
:mod:`.bag`; a live Foxglove view, :mod:`.live`).

There is one event path: the executive's operations (:meth:`AssemblyTask.observe
<owlassembly.loop.AssemblyTask.observe>`, a :class:`~owlassembly.loop.TaskUpdate` after each
completed operation) and the belief frames' pose events
(:meth:`BeliefFrames.subscribe <owlassembly.belief.BeliefFrames.subscribe>`). On each, the watch
compares every frame of the belief state with what it last handed out and passes on the frames
that changed, so the sinks see every change (a grasp, a connection, a gripper move, a perceived
pose) with the frame names the belief state uses (the objects' IRIs, ``world``, ``gripper``).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple, Protocol

from ..belief import Pose
from ..classexpr import Named, Value
from ..errors import OwlAssemblyError
from ..loop.executive import ActionRequest, ReportResult
from ..vocab import KR, OA

if TYPE_CHECKING:
    from ..loop.executive import AssemblyTask, Event, TaskUpdate

#: the topics a recording and the live view publish (ROS 2 names and types)
TOPIC_TF = "/tf"
TOPIC_TF_STATIC = "/tf_static"
TOPIC_MARKERS = "/owlassembly/markers"
TOPIC_ACTIONS = "/owlassembly/actions"
TOPIC_EVENTS = "/owlassembly/events"
#: the live view only: the parts as a ``foxglove.SceneUpdate``
TOPIC_SCENE = "/owlassembly/scene"

#: part states, as markers colour them
FREE, ASSEMBLED, HELD, FIXTURE = "free", "assembled", "held", "fixture"
STATES = (FREE, ASSEMBLED, HELD, FIXTURE)
#: RGBA per state: free blue, in an assemblage green, held orange, fixtures grey
COLOURS: dict[str, tuple[float, float, float, float]] = {
    FREE: (0.25, 0.45, 0.85, 1.0), ASSEMBLED: (0.2, 0.7, 0.3, 1.0),
    HELD: (1.0, 0.55, 0.1, 1.0), FIXTURE: (0.55, 0.55, 0.55, 0.6)}
#: box sizes (m) of a part and of a fixture, where the model names no mesh
PART_BOX = (0.03, 0.03, 0.03)
FIXTURE_BOX = (0.08, 0.08, 0.01)

CAD_PROPERTIES = (OA.cadModel, KR + "pathToCadModel")


class Transform(NamedTuple):
    """``child`` is fixed in ``parent`` at ``pose`` (``T_parent_child``)."""

    parent: str
    child: str
    pose: Pose


@dataclass(frozen=True)
class PartView:
    """One part (or fixture) of the belief state: its frame, short name, type, state and mesh."""

    frame: str
    label: str
    type: str
    state: str
    mesh: str | None


class Sink(Protocol):
    """Where a :class:`TaskWatch` hands the changes; ``stamp`` is nanoseconds of its clock."""

    def transforms(self, stamp: int, task: str, changed: list[Transform], static: list[Transform] | None) -> None: ...

    def parts(self, stamp: int, task: str, parts: list[PartView]) -> None: ...

    def action(self, stamp: int, task: str, record: dict) -> None: ...

    def event(self, stamp: int, task: str, record: dict) -> None: ...

    def close(self) -> None: ...


class LogicalClock:
    """A deterministic clock for recordings of simulated runs: starts at ``start`` ns and
    advances ``step`` ns on each reading (the same run gives the same bag)."""

    def __init__(self, start: int = 1_000_000_000, step: int = 100_000_000) -> None:
        self.t, self.step = start - step, step

    def __call__(self) -> int:
        self.t += self.step
        return self.t


def wall_clock() -> int:
    return time.time_ns()


# ====================================================================================== views
def frame_state(task: AssemblyTask) -> dict[str, Transform]:
    """Every frame of the task's belief state but the world: ``child -> Transform``."""
    f = task.beliefs.frames
    out: dict[str, Transform] = {}
    for name in (*f.objects(), *f.links()):
        parent = f.parent(name)
        if parent is not None:
            out[name] = Transform(parent, name, f.pose(name))
    return out


def is_static(task: AssemblyTask, t: Transform) -> bool:
    """A fixture posed in the world does not move: it goes on ``/tf_static``."""
    return t.parent == task.beliefs.frames.world and task.beliefs.is_fixture(t.child)


class _Meshes:
    """The CAD model a part's class names (``oa:cadModel`` / ``knowrob:pathToCadModel`` value
    restrictions on the class or a super-class), cached per class."""

    def __init__(self, task: AssemblyTask) -> None:
        kb = task.kb
        self.kb, self.model = kb, task.model
        self.props = {p for p in (kb.terms.find_iri(x) for x in CAD_PROPERTIES) if p is not None}
        self.cache: dict[int, str | None] = {}

    def of_class(self, c: int) -> str | None:
        if c not in self.cache:
            found = None
            if self.props:
                for r in self.kb.tbox.restrictions(Named(c)):
                    if type(r) is Value and r.prop in self.props:
                        lit = self.kb.literal(r.value)
                        found = lit.lexical if lit is not None else self.kb.text(r.value)
                        break
            self.cache[c] = found
        return self.cache[c]

    def types(self, x: int) -> list[int]:
        return sorted((t.id for t in self.model.r.most_specific_types(x) if type(t) is Named),
                      key=self.kb.text)

    def of(self, x: int) -> str | None:
        for c in self.types(x):
            m = self.of_class(c)
            if m is not None:
                return m
        return None


def part_state(task: AssemblyTask, name: str) -> str:
    b = task.beliefs
    f = b.frames
    if b.is_fixture(name):
        return FIXTURE
    if f.holder(name) is not None:
        return HELD
    if any(not b.is_fixture(n) for n in f.neighbours(name)):
        return ASSEMBLED
    return FREE


def part_views(task: AssemblyTask, meshes: _Meshes | None = None) -> list[PartView]:
    """One view per object frame of the belief state, in frame-name order."""
    meshes = meshes or _Meshes(task)
    b, kb = task.beliefs, task.kb
    out = []
    for name in b.frames.objects():
        try:
            x: int | None = b.individual(name)
        except OwlAssemblyError:
            x = None
        types = meshes.types(x) if x is not None else []
        out.append(PartView(name, kb.name(x) if x is not None else name,
                            kb.name(types[0]) if types else "", part_state(task, name),
                            meshes.of(x) if x is not None else None))
    return out


def _jsonable(x):
    return json.loads(json.dumps(x, default=str, sort_keys=True))


def event_record(index: int, ev: Event, operation: str) -> dict:
    """An executive event as the topics carry it (the CLI's ``events`` JSON, with its index)."""
    return {"index": index, "kind": ev.kind, "text": ev.text, "operation": operation, "data": _jsonable(ev.data)}


def action_records(task: AssemblyTask, update: TaskUpdate, attempts: dict[str, int]) -> list[dict]:
    """The action records of one operation: an action issued (``next_action``) or its outcome
    (``report``), with the designator as ``simulate --format json`` prints it. ``attempts``:
    the attempt of each action id issued so far (filled in here)."""
    kb = task.kb
    if update.operation == "next_action" and isinstance(update.result, ActionRequest):
        req = update.result
        attempts[req.id] = req.attempt
        return [{"id": req.id, "attempt": req.attempt, "status": "issued", "outcome": "", "replanned": False,
                 "message": "", "designator": _jsonable(req.action.to_json(kb))}]
    if update.operation == "report" and isinstance(update.result, ReportResult):
        aid = update.args.get("action_id")
        act = task.issued.get(aid) if isinstance(aid, str) else None
        if act is None:
            return []
        ok = bool(update.args.get("success"))
        details = update.args.get("details") or {}
        return [{"id": aid, "attempt": attempts.get(str(aid), 0), "status": "succeeded" if ok else "failed",
                 "outcome": "ok" if ok else str(details.get("reason", "other")),
                 "replanned": update.result.replanned, "message": update.result.message,
                 "designator": _jsonable(act.to_json(kb))}]
    return []


#: poses that differ by less than this (m, quaternion components) are the same: re-rooting a
#: frame tree recomputes poses with rounding noise, which is no change
TOLERANCE = 1e-12


def _same(a: Transform | None, b: Transform) -> bool:
    if a is None or a.parent != b.parent:
        return False
    if a.pose == b.pose:
        return True
    return (all(abs(x - y) <= TOLERANCE for x, y in zip(a.pose.translation, b.pose.translation, strict=True))
            and all(abs(x - y) <= TOLERANCE for x, y in zip(a.pose.quaternion, b.pose.quaternion, strict=True)))


# ====================================================================================== the watch
class TaskWatch:
    """Follows one task and hands every change to ``sinks``: at start the whole belief state
    (every frame, every part, the timeline so far), then what each pose event and each completed
    operation changed. ``clock()`` gives the stamps (ns); ``task_id`` names the task in the
    messages (the service's id; empty for ``simulate``); ``history``: hand out the timeline so far
    at start; ``observe``: follow the task's operations itself (else the owner passes each
    :class:`~owlassembly.loop.TaskUpdate` to :meth:`update`). :meth:`close` detaches and closes
    the sinks."""

    def __init__(self, task: AssemblyTask, sinks: Iterable[Sink], *, task_id: str = "",
                 clock: Callable[[], int] = wall_clock, history: bool = True, observe: bool = True) -> None:
        self.task, self.sinks, self.task_id, self.clock = task, list(sinks), task_id, clock
        self.meshes = _Meshes(task)
        self._frames: dict[str, Transform] = {}
        self._parts: list[PartView] = []
        self._attempts: dict[str, int] = {}
        self._static: set[str] = set()
        self._closed = False
        stamp = self.clock()
        self._publish_frames(stamp, initial=True)
        if history:
            for i, ev in enumerate(task.timeline):
                self._each("event", stamp, event_record(i, ev, ""))
        self.observing = observe
        self._unsubscribe: list[Callable[[], None]] = []
        self._follow(task)

    def _follow(self, task: AssemblyTask) -> None:
        self._unsubscribe = [task.beliefs.frames.subscribe(self._pose_event)]
        if self.observing:
            self._unsubscribe.append(task.observe(self.update))

    @property
    def closed(self) -> bool:
        return self._closed

    def attach(self, task: AssemblyTask) -> None:
        """Follow ``task`` instead (the service resumed it by replay: the same beliefs in a new
        object); what is handed out continues from what the sinks have."""
        for u in self._unsubscribe:
            u()
        self.task = task
        self.meshes = _Meshes(task)
        self._publish_frames(self.clock())
        self._follow(task)

    # ------------------------------------------------------------------ changes
    def _each(self, what: str, stamp: int, *args) -> None:
        for s in self.sinks:
            getattr(s, what)(stamp, self.task_id, *args)

    def _publish_frames(self, stamp: int | None = None, initial: bool = False) -> bool:
        now = frame_state(self.task)
        changed = [t for name, t in sorted(now.items()) if not _same(self._frames.get(name), t)]
        parts = part_views(self.task, self.meshes)
        if not changed and parts == self._parts and not initial:
            return False
        stamp = self.clock() if stamp is None else stamp
        if changed or initial:
            statics = [t for t in changed if is_static(self.task, t)]
            dynamic = [t for t in changed if not is_static(self.task, t)]
            all_static = [t for _n, t in sorted(now.items()) if is_static(self.task, t)]
            names = {t.child for t in all_static}
            # the static frames again when one changed or the set changed (a fixture that is
            # re-rooted under a grasped part is on /tf until it stands in the world again)
            send = statics or initial or names != self._static
            self._static = names
            self._each("transforms", stamp, dynamic, all_static if send else None)
        if parts != self._parts or initial:
            self._each("parts", stamp, parts)
        self._frames, self._parts = now, parts
        return True

    def _pose_event(self, _event) -> None:
        if not self._closed:
            self._publish_frames()

    def update(self, task: AssemblyTask, update: TaskUpdate) -> None:
        """Hand out what one completed operation changed (the frames, its actions and events)."""
        if self._closed:
            return
        self._publish_frames()
        stamp = self.clock()
        for rec in action_records(task, update, self._attempts):
            self._each("action", stamp, rec)
        start = len(task.timeline) - len(update.events)
        for i, ev in enumerate(update.events, start):
            self._each("event", stamp, event_record(i, ev, update.operation))

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        for u in self._unsubscribe:
            u()
        errors = []
        for s in self.sinks:
            try:
                s.close()
            except Exception as e:  # close every sink; report the first failure
                errors.append(e)
        if errors:
            raise errors[0]


def world_poses(transforms: Iterable[Transform], world: str = "world") -> dict[str, Pose]:
    """World poses from the latest transform of each child frame (as a tf buffer computes them)."""
    latest = {t.child: t for t in transforms}
    out: dict[str, Pose] = {}

    def pose(name: str, depth: int = 0) -> Pose:
        if name == world:
            return Pose.identity()
        if name in out:
            return out[name]
        if depth > len(latest) or name not in latest:
            raise KeyError(name)
        t = latest[name]
        out[name] = pose(t.parent, depth + 1) @ t.pose
        return out[name]

    for name in latest:
        pose(name)
    return out


__all__ = ["COLOURS", "STATES", "TOPIC_ACTIONS", "TOPIC_EVENTS", "TOPIC_MARKERS", "TOPIC_SCENE", "TOPIC_TF",
           "TOPIC_TF_STATIC", "LogicalClock", "PartView", "Sink", "TaskWatch", "Transform", "action_records",
           "event_record", "frame_state", "part_views", "wall_clock", "world_poses"]
