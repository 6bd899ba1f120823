"""Executive interface (paper Figure 1, §5.3, §9): start an assembly task, ask for the next action,
report success or failure, feed perceptions; planning continues from the changed beliefs and takes
back earlier decisions that a change contradicts.

Every change to the beliefs is one store transaction: a malformed or conflicting report or
perception raises :class:`BeliefConflictError` and changes nothing.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from ..agenda import load_strategy
from ..assembly.actions import ActionPlanner, AssembleAction, plan_actions
from ..classexpr import Card, Named, Some, inv
from ..errors import BeliefConflictError, OwlAssemblyError, UnknownTermError
from ..planning import Plan, find_strategy, plan

#: how often the same action may fail before the part is avoided
MAX_RETRIES = 2


@dataclass(frozen=True)
class ActionRequest:
    """What the plan executive needs to instantiate the next action."""

    id: str
    action: AssembleAction
    attempt: int

    def to_json(self, kb) -> dict:
        return {"id": self.id, "attempt": self.attempt, **self.action.to_json(kb)}


@dataclass(frozen=True)
class NoAction:
    done: bool
    reason: str


@dataclass(frozen=True)
class Failure:
    action: str
    reason: str
    part: str | None
    note: str = ""


@dataclass(frozen=True)
class ReportResult:
    accepted: bool
    replanned: bool
    message: str
    changes: tuple = ()


@dataclass
class Event:
    kind: str
    text: str
    data: dict = field(default_factory=dict)


FAILURE_REASONS = ("grasp-slip", "part-missing", "wrong-variant", "blocked", "other")


class AssemblyTask:
    """One assembly task for a target class (or an existing partial assemblage) under a strategy."""

    def __init__(self, kb, target: str, *, strategy: str | None = None, root: str | None = None,
                 max_retries: int = MAX_RETRIES) -> None:
        self.kb = kb
        self.target = target
        self.strategy = find_strategy(kb, strategy)
        self.max_retries = max_retries
        self.failures: Counter = Counter()
        self.avoided: set[int] = set()
        self.timeline: list[Event] = []
        self.issued: dict[str, AssembleAction] = {}
        self.reported: set[str] = set()
        self._next_id = 0
        self.plan: Plan = plan(kb, target, root=root, strategy=self.strategy)
        self.root = self.plan.root
        self.scope: dict[int, None] = {}
        #: every individual a plan of this task created (connections and assemblages)
        self.created: dict[int, None] = {}
        self._refresh(initial=True)
        # the belief state's frames (paper §3): poses in the frame each object is fixed in
        from ..assembly.beliefs import AssemblyBeliefs
        self.beliefs = AssemblyBeliefs(self.plan.model)
        self.pose_events: list = list(self.beliefs.events)

    # ------------------------------------------------------------------ planning
    @property
    def model(self):
        return self.plan.model

    def _refresh(self, initial: bool = False) -> None:
        m = self.plan.model
        self.created.update(dict.fromkeys(self.plan.created))
        for a in [self.root] + list(self.plan.created):
            if m.is_assemblage(a):
                self.scope[a] = None
        self.order = [a.assemblage for a in plan_actions(self.plan)] if self.plan.steps or not initial else []
        what = "planned" if initial else "replanned"
        self._log("plan", f"{what}: {len(self.plan.steps)} steps, "
                          f"{'complete' if self.plan.complete else 'incomplete'}")

    def replan(self, why: str) -> None:
        exclude = set(self.avoided)
        for p in self.avoided:
            exclude.update(self.model.r.values(p, self.model.hasAffordance))
        self.plan = plan(self.kb, self.target, root=self.root, strategy=self.strategy, exclude=exclude)
        self._log("replan", why)
        self._refresh()

    def switch_strategy(self, iri: str) -> None:
        """Strategies can be switched mid-task (paper §5.2); the next replanning uses it."""
        from .events import check_strategy  # the IRI must name a strategy individual (issue 11)
        check_strategy(self.kb, iri)
        self.strategy = load_strategy(self.kb, iri)
        self._log("strategy", f"switched to {self.strategy.name}")
        self.replan(f"strategy switched to {self.strategy.name}")

    def _log(self, kind: str, text: str, **data) -> None:
        self.timeline.append(Event(kind, text, data))

    # ------------------------------------------------------------------ actions
    def done(self) -> bool:
        m = self.model
        return m.specified(self.root) and not self.pending()

    def pending(self) -> list[int]:
        m = self.model
        return [a for a in self.scope if m.is_assemblage(a) and not m.established(a)]

    def next_action(self) -> ActionRequest | NoAction:
        m = self.model
        if self.done():
            return NoAction(True, f"{self.kb.name(self.root)} is assembled "
                                  f"({len(self.scope)} assemblages established)")
        order = [a for a in self.order if a in self.scope] + [a for a in self.scope if a not in self.order]
        waiting = []
        for a in order:
            if m.established(a) or not m.is_assemblage(a):
                continue
            if not m.specified(a):
                waiting.append(a)
                continue
            subs = m.subassemblages(a)
            if any(not m.established(b) for b in subs):
                continue
            ap = ActionPlanner(m)
            try:
                act = ap.action_for(a, len(self.issued) + 1)
            except OwlAssemblyError as e:
                waiting.append(a)
                self._log("blocked", str(e))
                continue
            attempt = self.failures[(a, act.mobile)] + 1
            if attempt > 1:
                grasps = ap.possible_grasps(act.mobile, act.connection)
                if len(grasps) > 1:  # try an alternative grasp after a slip
                    act = AssembleAction(**{**act.__dict__, "grasp": grasps[(attempt - 1) % len(grasps)]})
            self._next_id += 1
            rid = f"A{self._next_id}"
            self.issued[rid] = act
            self._log("action", f"{rid}: {act.summary(self.kb)}", id=rid)
            return ActionRequest(rid, act, attempt)
        if not self.plan.complete:
            return NoAction(False, self.plan.verdict())
        return NoAction(False, self.why_waiting(waiting))

    def why_waiting(self, waiting: list[int]) -> str:
        """Why the remaining assemblages cannot be built: each open restriction with its reason."""
        from ..planning import _explain_incomplete
        from ..reasoning.notation import expr_str

        kb = self.kb
        lines = ["no action is possible: " + (", ".join(kb.name(a) for a in waiting) or "nothing")
                 + " cannot be completed from the current beliefs"]
        planner = self.plan.planner
        seen = set()
        for a in waiting:
            if planner is None:
                break
            for u in _explain_incomplete(kb, self.model.r, self.model, planner, a):
                key = (u.individual, u.restriction)
                if key in seen:
                    continue
                seen.add(key)
                lines.append(f"  - {kb.name(u.individual)} does not satisfy {expr_str(kb, u.restriction)}: {u.reason}")
        return "\n".join(lines)

    def report(self, action_id: str, success: bool, details: dict | None = None) -> ReportResult:
        """Update the beliefs after an action: connection established, or record the failure and
        plan around it (no blind retries: an alternative grasp, then the part is avoided)."""
        details = dict(details or {})
        act = self.issued.get(action_id)
        if act is None:
            raise BeliefConflictError(f"unknown action id {action_id!r}; ids issued: {', '.join(self.issued) or 'none'}")
        if action_id in self.reported:
            raise BeliefConflictError(f"action {action_id} was already reported")
        m, kb = self.model, self.kb
        if success:
            if m.established(act.assemblage):
                raise BeliefConflictError(f"{kb.name(act.assemblage)} is already established")
            est = kb.terms.iri(m.v.assemblageEstablished)
            lit = kb.terms.literal("true", "http://www.w3.org/2001/XMLSchema#boolean")
            with kb.store.transaction() as ch:
                # the mobile part leaves its fixtures (reference §3.2 apply_connection)
                for c, _f in act.release_from_fixtures:
                    self._destroy_connection(c)
                kb.store.add(act.assemblage, est, lit)
            self.reported.add(action_id)
            evs = self._apply_frames(act)
            self._log("success", f"{action_id}: {kb.name(act.assemblage)} established"
                      + (f" ({len(evs)} pose event(s))" if evs else ""))
            return ReportResult(True, False, f"{kb.name(act.assemblage)} established", tuple(ch))
        reason = details.get("reason", "other")
        if reason not in FAILURE_REASONS:
            raise BeliefConflictError(f"unknown failure reason {reason!r}; one of {', '.join(FAILURE_REASONS)}")
        part_name = details.get("part")
        part = self._individual(part_name) if part_name else act.mobile
        if part not in (act.mobile, *act.fixed):
            raise BeliefConflictError(f"{kb.name(part)} is not a part of action {action_id}")
        if reason == "wrong-variant":
            if not details.get("actual_type"):
                raise BeliefConflictError("a wrong-variant failure needs 'actual_type'")
            self._class(details["actual_type"])
        self.reported.add(action_id)
        self.failures[(act.assemblage, part)] += 1
        n = self.failures[(act.assemblage, part)]
        self._log("failure", f"{action_id}: {reason} on {kb.name(part)} (failure {n})", reason=reason)
        if reason == "part-missing":
            self.perceive({"kind": "part-vanished", "part": kb.text(part)})
            return ReportResult(True, True, f"{kb.name(part)} is gone; replanned")
        if reason == "wrong-variant":
            actual = details.get("actual_type")
            if not actual:
                raise BeliefConflictError("a wrong-variant failure needs 'actual_type'")
            self.perceive({"kind": "retyped", "part": kb.text(part), "type": actual})
            return ReportResult(True, True, f"{kb.name(part)} is a {actual}; replanned")
        if n > self.max_retries:
            self.avoid(part, f"{reason} {n} times")
            return ReportResult(True, True, f"{kb.name(part)} avoided after {n} failures; replanned")
        return ReportResult(True, False, f"will retry ({n}/{self.max_retries}) with another grasp if one exists")

    def _apply_frames(self, act: AssembleAction) -> list:
        """Re-parent the frames as the executed action did: fixtures released, the mobile part
        grasped, connected to the reference part with the connection transform, released."""
        try:
            evs = self.beliefs.apply_action(act)
        except OwlAssemblyError as e:  # the frames cannot follow (e.g. no pose known): say so
            self._log("frames", f"frames not updated: {e}")
            return []
        self.pose_events.extend(evs)
        return evs

    def world_pose(self, part: str):
        """The current world pose of a part as the belief frames have it."""
        return self.beliefs.frames.world_pose(self.beliefs.frame(self._individual(part)))

    def avoid(self, part: int, why: str) -> None:
        """Take back the decisions that use this part and plan with another one."""
        self.avoided.add(part)
        with self.kb.store.transaction():
            self._free_part_decisions(part)
        self.replan(f"avoid {self.kb.name(part)}: {why}")

    # ------------------------------------------------------------------ perception
    def perceive(self, event: dict) -> ReportResult:
        """Beliefs change: parts appear or vanish, are retyped, poses change, someone else connects
        or detaches parts. Planning continues from the new beliefs."""
        from .events import check_event  # terms of the right kind, consistent with the TBox (issue 11)
        check_event(self, event)
        kind = event.get("kind")
        kb = self.kb
        handlers = {"part-appeared": self._appeared, "part-vanished": self._vanished, "retyped": self._retyped,
                    "pose-changed": self._pose, "connected": self._connected, "detached": self._detached}
        h = handlers.get(kind)
        if h is None:
            raise BeliefConflictError(f"unknown perception kind {kind!r}; one of {', '.join(handlers)}")
        with kb.store.transaction() as ch:
            msg, replan = h(event)
        self._log("perceive", msg, event=kind)
        if replan:
            self.replan(msg)
        return ReportResult(True, replan, msg, tuple(ch))

    def _individual(self, name: str) -> int:
        try:
            return self.kb.iri(name)
        except UnknownTermError:
            raise BeliefConflictError(f"unknown individual {name!r}") from None

    def _class(self, name: str) -> int:
        try:
            c = self.kb.iri(name)
        except UnknownTermError:
            raise BeliefConflictError(f"unknown class {name!r}") from None
        if c not in self.kb.tbox.named_classes:
            raise BeliefConflictError(f"{name!r} is not a named class")
        return c

    def _appeared(self, ev: dict):
        kb, m = self.kb, self.model
        cls = self._class(ev.get("type", ""))
        name = ev.get("part")
        if not name:
            raise BeliefConflictError("a part-appeared event needs 'part' (a new IRI) and 'type'")
        if ":" in name:
            full = kb.expand(name)
        else:  # a bare name lives in the namespace of its class
            ctext = kb.text(cls)
            full = ctext[:max(ctext.rfind("#"), ctext.rfind("/")) + 1] + name
        if kb.terms.find_iri(full) is not None and any(True for _ in kb.store.match(kb.terms.find_iri(full), None, None)):
            raise BeliefConflictError(f"{name} is already known")
        part = kb.iri(full, create=True)
        kb.store.add(part, kb.RDF_TYPE, cls)
        affs = self.infer_affordances(part, cls)
        return f"{kb.name(part)} ({kb.name(cls)}) appeared with {len(affs)} affordances", True

    def infer_affordances(self, part: int, cls: int) -> list[int]:
        """Affordance individuals from the class's hasAffordance restrictions (paper §2.2)."""
        kb, m = self.kb, self.model
        out: list[int] = []
        tb = kb.tbox
        wanted = [res for res in tb.restrictions(Named(cls))
                  if res.prop == m.hasAffordance and type(res.filler) is Named and type(res) in (Card, Some)]
        # the most specific fillers first: a generic ``hasAffordance some AssemblyAffordance`` is
        # met by the specific affordances and must not make an extra, untyped affordance
        wanted.sort(key=lambda res: -len(tb.super_set(res.filler)))
        for res in wanted:
            n = res.min if type(res) is Card else 1
            have = sum(1 for a in out if tb.is_subclass(Named(self._type_of(a)), res.filler))
            for i in range(have, n):
                a = kb.iri(f"{kb.text(part)}_{kb.name(res.filler.id)}_{i + 1}", create=True)
                kb.store.add(a, kb.RDF_TYPE, res.filler.id)
                kb.store.add(part, m.hasAffordance, a)
                out.append(a)
        return out

    def _type_of(self, x: int) -> int:
        return next(iter(self.kb.store.objects(x, self.kb.RDF_TYPE)))

    def _free_part_decisions(self, part: int) -> int:
        """Retract planned (not established) consumptions of the part's affordances."""
        m, st = self.model, self.kb.store
        n = 0
        for aff in m.r.values(part, m.hasAffordance):
            for c in list(m.r.values(aff, inv(m.consumes))):
                users = m.assemblages_using(c)
                if users and any(m.established(a) for a in users):
                    continue
                n += self._unneed(c, aff)
        return n

    def _unneed(self, c: int, aff: int | None = None) -> int:
        """Retract what connection c needs/consumes (only ``aff`` when given); returns the count."""
        st, kb = self.kb.store, self.kb
        n = 0
        for q in kb.tbox.subprops(self.model.needs):
            if q < 0:
                continue
            for o in [aff] if aff is not None else list(st.objects(c, q)):
                n += st.remove(c, q, o)
        return n

    def _take_back_unexecuted(self) -> list[int]:
        """Take back every decision not yet executed: the planned (not established) assemblages of
        this task and their connections. A perception that removes or retypes a part can make any
        of them wrong — a sub-assemblage built around the vanished hub part would keep its bolts
        and compete with the assemblages planned anew — so the plan continues from what is
        established, not from a patched plan. Returns the assemblages taken back."""
        m, st = self.model, self.kb.store
        taken = []
        for a in list(self.scope):
            if not m.is_assemblage(a) or m.established(a):
                continue
            for c in list(m.r.asserted_values(a, m.uses)):
                if any(m.established(b) for b in m.assemblages_using(c)):
                    continue
                self._unneed(c)
                if c in self.created:
                    self._erase(c)
                else:
                    for q in self.kb.tbox.subprops(m.uses):
                        if q >= 0:
                            st.remove(a, q, c)
            if a != self.root and a in self.created:
                self._erase(a)
            taken.append(a)
        self.scope = {a: None for a in self.scope if a == self.root or (m.is_assemblage(a) and m.established(a))}
        return taken

    def _erase(self, x: int) -> None:
        st = self.kb.store
        for t in list(st.match(x, None, None)) + list(st.match(None, None, x)):
            st.remove(*t)

    def _vanished(self, ev: dict):
        kb, m, st = self.kb, self.model, self.kb.store
        part = self._individual(ev.get("part", ""))
        affs = list(m.r.values(part, m.hasAffordance))
        est = kb.terms.iri(m.v.assemblageEstablished)
        broken = []
        for x in [part] + affs:
            for s, p, o in list(st.match(x, None, None)) + list(st.match(None, None, x)):
                if s in affs or o in affs:
                    # a connection that used this part is contradicted: its assemblages are no longer built
                    c = s if o in affs else None
                    if c is not None:
                        for a in m.assemblages_using(c):
                            for lit in list(st.objects(a, est)):
                                st.remove(a, est, lit)
                                broken.append(a)
                st.remove(s, p, o)
        self.avoided.discard(part)
        msg = f"{kb.name(part)} vanished"
        if broken:
            msg += "; no longer established: " + ", ".join(kb.name(a) for a in dict.fromkeys(broken))
        taken = self._take_back_unexecuted()
        if taken:
            msg += f"; {len(taken)} planned assemblage(s) taken back"
        return msg, True

    def _retyped(self, ev: dict):
        kb, m, st = self.kb, self.model, self.kb.store
        part = self._individual(ev.get("part", ""))
        cls = self._class(ev.get("type", ""))
        self._free_part_decisions(part)
        for aff in list(m.r.values(part, m.hasAffordance)):
            for s, p, o in list(st.match(aff, None, None)) + list(st.match(None, None, aff)):
                st.remove(s, p, o)
        for t in list(st.objects(part, kb.RDF_TYPE)):
            if t != kb.tbox.NAMED_INDIVIDUAL:
                st.remove(part, kb.RDF_TYPE, t)
        st.add(part, kb.RDF_TYPE, cls)
        self.infer_affordances(part, cls)
        taken = self._take_back_unexecuted()
        return f"{kb.name(part)} is a {kb.name(cls)}" + (
            f"; {len(taken)} planned assemblage(s) taken back" if taken else ""), True

    def _pose(self, ev: dict):
        from ..belief import Pose

        part = self._individual(ev.get("part", ""))
        pose = ev.get("pose")
        if not isinstance(pose, dict) or "translation" not in pose:
            raise BeliefConflictError("a pose-changed event needs 'pose': {translation, quaternion}")
        try:
            t = tuple(float(x) for x in pose["translation"])
            q = tuple(float(x) for x in pose.get("quaternion", (0, 0, 0, 1)))
            new = Pose(t, q)
        except (TypeError, ValueError) as e:
            raise BeliefConflictError(f"malformed pose: {e}") from None
        name = self.beliefs.ensure_object(part)
        # a perceived pose is a world pose; it is stored relative to the frame the part is fixed in
        self.beliefs.frames.set_pose(name, new, relative_to=self.beliefs.frames.world)
        return f"{self.kb.name(part)} moved", False

    def _connected(self, ev: dict):
        """Someone else connected parts: a connection of a type consuming given affordances."""
        kb, m, st = self.kb, self.model, self.kb.store
        cls = self._class(ev.get("type", ""))
        affs = [self._individual(a) for a in ev.get("affordances", [])]
        if len(affs) < 2:
            raise BeliefConflictError("a connected event needs the 'affordances' it consumes (at least 2)")
        conn = kb.iri(ev.get("connection") or f"{kb.text(cls)}_perceived_{len(self.timeline)}", create=True)
        taken_back = []
        for a in affs:
            for c in list(m.r.values(a, inv(m.blocks))):
                users = m.assemblages_using(c)
                if users and any(m.established(u) for u in users):
                    raise BeliefConflictError(f"{kb.name(a)} is already used by established {kb.name(c)}")
                if self._unneed(c, a):
                    taken_back.append(c)
        st.add(conn, kb.RDF_TYPE, cls)
        for a in affs:
            st.add(conn, m.consumes, a)
        msg = f"{kb.name(conn)} ({kb.name(cls)}) was connected by someone else"
        if taken_back:
            msg += "; taken back: " + ", ".join(kb.name(c) for c in dict.fromkeys(taken_back))
        return msg, True

    def _detached(self, ev: dict):
        c = self._individual(ev.get("connection", ""))
        self._destroy_connection(c)
        return f"{self.kb.name(c)} was detached", True

    def _destroy_connection(self, c: int) -> None:
        m, st, kb = self.model, self.kb.store, self.kb
        est = kb.terms.iri(m.v.assemblageEstablished)
        for a in m.assemblages_using(c):
            for lit in list(st.objects(a, est)):
                st.remove(a, est, lit)
        self._unneed(c)

    # ------------------------------------------------------------------ reporting
    def account(self) -> str:
        """The finished product, or a clear account of what is missing."""
        kb = self.kb
        if self.done():
            return f"finished: {kb.name(self.root)} ({kb.name(self.plan.target)}) is assembled"
        if not self.plan.complete:
            return self.plan.verdict()
        pend = self.pending()
        m = self.model
        waiting = [a for a in pend if not m.specified(a)]
        if waiting:
            return "not finished: " + self.why_waiting(waiting)
        return "not finished: still to execute: " + ", ".join(kb.name(a) for a in pend)
