"""Executive interface (paper Figure 1, §5.3, §9): start an assembly task, ask for the next action,
report success or failure, feed perceptions; planning continues from the changed beliefs and takes
back earlier decisions that a change contradicts.

Every change to the beliefs is one store transaction: a malformed or conflicting report or
perception raises :class:`BeliefConflictError` and changes nothing.
"""

from __future__ import annotations

import functools
import inspect
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeVar

from ..agenda import load_strategy
from ..assembly.actions import ActionPlanner, AssembleAction, plan_actions
from ..assembly.beliefs import AssemblyBeliefs
from ..assembly.planning import Plan, PlanStatus, _explain_incomplete, find_strategy, plan
from ..belief import Pose
from ..classexpr import Card, Named, Some, inv
from ..errors import BeliefConflictError, OwlAssemblyError, UnknownTermError
from ..reasoning.notation import expr_str
from ..store import Op
from ..validator import Mirror
from ..vocab import XSD_BOOLEAN
from .events import check_event, check_strategy
from .failures import (
    BACK_OFF_AFTER,
    FAILURE_REASONS,
    MAX_RETRIES,
    RETRY_BUDGET,
    SUSPECT_AFTER,
    DetachAction,
    gave_up_text,
    plural,
    reason_words,
)
from .repair import check_remaining, follow, mirror_of

if TYPE_CHECKING:
    from ..kb import KnowledgeBase


class _NoAlternative(Exception):
    """Raised inside a store transaction to take back a tentative replanning."""


#: what a perception handler returns (instead of True) when it repaired the plan in place
_REPAIRED = "repaired"


@dataclass(frozen=True)
class ActionRequest:
    """What the plan executive needs to instantiate the next action."""

    id: str
    action: AssembleAction | DetachAction
    attempt: int

    def to_json(self, kb: KnowledgeBase) -> dict:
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


@dataclass(frozen=True)
class TaskUpdate:
    """What one completed operation of the executive interface did, for the task's observers
    (:meth:`AssemblyTask.observe`): the operation (``next_action``, ``report``, ``perceive``,
    ``switch_strategy``), its arguments by name, what it returned (an :class:`ActionRequest`,
    :class:`NoAction`, :class:`ReportResult` or ``None``) and the timeline entries it added."""

    operation: str
    args: dict
    result: Any
    events: tuple[Event, ...]


#: an observer of a task: called after each completed operation (never for one that raised)
TaskObserver = Callable[["AssemblyTask", TaskUpdate], None]

_F = TypeVar("_F", bound=Callable[..., Any])


def _operation(fn: _F) -> _F:
    """Mark a public operation of :class:`AssemblyTask`: when the outermost one returns, the
    task's observers get a :class:`TaskUpdate` with the timeline entries added since the last one.
    An operation that raises notifies nobody (its entries go out with the next one that returns,
    unless the caller rolls the task back, as the service does)."""
    sig = inspect.signature(fn)

    @functools.wraps(fn)
    def wrapper(self, *args, **kwargs):
        self._depth = getattr(self, "_depth", 0) + 1
        try:
            if self._depth == 1:
                # the outermost operation runs in a store transaction whose log keeps the
                # validator's mirror of the beliefs up to date (:func:`~owlassembly.loop.repair.
                # follow`); an error is re-raised after it, so that it takes back nothing the
                # operation's own transactions did not (as without it), and the mirror, which
                # may hold what those took back, rebuilds when next used
                st = self.kb.store
                v0 = st.version
                error: BaseException | None = None
                with st.transaction() as changes:
                    try:
                        result = fn(self, *args, **kwargs)
                    except BaseException as e:
                        error = e
                if self.mirror is not None:
                    if error is None:
                        follow(self, changes, v0)
                    else:
                        self.mirror.invalidate()
                if error is not None:
                    raise error
            else:
                result = fn(self, *args, **kwargs)
        finally:
            self._depth -= 1
        if self._depth == 0 and self.observers:
            bound = sig.bind(self, *args, **kwargs)
            bound.apply_defaults()
            named = {k: v for k, v in bound.arguments.items() if k != "self"}
            start = min(self._observed, len(self.timeline))
            self._observed = len(self.timeline)
            update = TaskUpdate(fn.__name__, named, result, tuple(self.timeline[start:]))
            for observer in list(self.observers):
                observer(self, update)
        return result

    return wrapper  # type: ignore[return-value]


class AssemblyTask:
    """One assembly task for a target class (or an existing partial assemblage) under a strategy.

    Failures follow the model of :mod:`owlassembly.loop.failures`: ``max_retries`` retries of one
    action and ``retry_budget`` failed attempts over the task for transient failures; a part is
    avoided only when it is suspect (``suspect_after`` failures with every grasp) and an equivalent
    part can take its place."""

    def __init__(self, kb: KnowledgeBase, target: str, *, strategy: str | None = None, root: str | None = None,
                 max_retries: int = MAX_RETRIES, retry_budget: int = RETRY_BUDGET,
                 suspect_after: int = SUSPECT_AFTER) -> None:
        self.kb = kb
        self.target = target
        self.strategy = find_strategy(kb, strategy)
        self.max_retries = max_retries
        self.retry_budget = retry_budget
        self.suspect_after = suspect_after
        #: failed attempts per (assemblage, part): the per-action budget counts these
        self.failures: Counter = Counter()
        #: failed attempts per (part, grasping affordance) and per (part, reason)
        self.grasp_failures: Counter = Counter()
        self.part_failures: Counter = Counter()
        #: failed attempts per reason over the task (the per-task budget counts all of them)
        self.failure_kinds: Counter = Counter()
        #: parts not to plan with: suspect (repeated failures, an alternative exists) or defective
        self.avoided: set[int] = set()
        self.defective: dict[int, str] = {}
        #: parts for which replanning without them found no complete plan (until the world changes)
        self.no_alternative: set[int] = set()
        #: parts that left the beliefs, by name: (type, why) — for the final account
        self.lost: dict[str, tuple[int | None, str]] = {}
        #: established assemblages whose connection must be taken apart (a defective part is in it)
        self.to_detach: list[tuple[int, int]] = []     # (assemblage, part)
        self.established_order: list[int] = []
        #: every assemblage this task established, in order (also those a fault took apart again)
        self.built: list[int] = []
        self.gave_up: str | None = None
        self.replans = 0
        #: replannings that were repairs in place (:meth:`_repair_vanished`; counted in replans too)
        self.repairs = 0
        self.timeline: list[Event] = []
        self.issued: dict[str, AssembleAction | DetachAction] = {}
        self.reported: set[str] = set()
        self._next_id = 0
        self.plan: Plan = plan(kb, target, root=root, strategy=self.strategy)
        self.root = self.plan.root
        self.scope: dict[int, None] = {}
        #: every individual a plan of this task created (connections and assemblages)
        self.created: dict[int, None] = {}
        self._refresh(initial=True)
        # the belief state's frames (paper §3): poses in the frame each object is fixed in
        self.beliefs = AssemblyBeliefs(self.plan.model)
        self.pose_events: list = list(self.beliefs.events)
        #: called after each completed operation (:meth:`observe`)
        self.observers: list[TaskObserver] = []
        self._observed = 0     # timeline entries handed to the observers so far
        self._depth = 0        # nesting of operations (report calls perceive)
        #: the validator's own graph of the beliefs, made at the first repair check and kept up to
        #: date from each operation's changes (:class:`owlassembly.validator.Mirror`)
        self.mirror: Mirror | None = None

    # ------------------------------------------------------------------ planning
    @property
    def model(self):
        return self.plan.model

    def _refresh(self, initial: bool = False) -> None:
        m = self.plan.model
        self.created.update(dict.fromkeys(self.plan.created))
        for a in [self.root, *self.plan.created]:
            if m.is_assemblage(a):
                self.scope[a] = None
        self.order = [a.assemblage for a in plan_actions(self.plan)] if self.plan.steps or not initial else []
        what = "planned" if initial else "replanned"
        self._log("plan", f"{what}: {len(self.plan.steps)} steps, "
                          f"{'complete' if self.plan.complete else 'incomplete'}")

    def _exclusions(self) -> set[int]:
        exclude = set(self.avoided)
        for p in self.avoided:
            exclude.update(self.model.r.values(p, self.model.hasAffordance))
        return exclude

    def _repair(self) -> None:
        """Plan each assemblage that was built and lost a part (kept by
        :meth:`_take_back_unexecuted`) as a root of its own, so its connection is completed with a
        spare; planning from the task's root does not descend below established assemblages."""
        m = self.model
        built = {a: i for i, a in enumerate(self.built)}
        # children before parents: in the order they were built (a parent links its children by parts)
        for a in sorted(self.scope, key=lambda a: built.get(a, -1)):
            if (a == self.root and a not in built) or not m.is_assemblage(a) or m.established(a) or m.specified(a):
                continue
            t = self.plan.target if a == self.root else self._type_id(a)
            if t is None:
                continue
            p = plan(self.kb, self.kb.text(t), root=a, strategy=self.strategy, exclude=self._exclusions())
            self.created.update(dict.fromkeys(p.created))
            for x in p.created:
                if p.model.is_assemblage(x):
                    self.scope[x] = None
            self._log("repair", f"{self.kb.name(a)}: {p.verdict().splitlines()[0]}")

    def replan(self, why: str) -> None:
        self._repair()
        self.plan = plan(self.kb, self.target, root=self.root, strategy=self.strategy, exclude=self._exclusions())
        self.replans += 1
        self._log("replan", why)
        self._refresh()
        suspects = [p for p in self.avoided if p not in self.defective]
        if not self.plan.complete and suspects:
            # a part avoided on suspicion is better than none: with its alternative gone, use it again
            for p in suspects:
                self.avoided.discard(p)
                self.no_alternative.add(p)
            self.plan = plan(self.kb, self.target, root=self.root, strategy=self.strategy,
                             exclude=self._exclusions())
            self.replans += 1
            self._log("replan", "no longer avoided (no alternative left): "
                      + ", ".join(self.kb.name(p) for p in suspects))
            self._refresh()

    def observe(self, observer: TaskObserver) -> Callable[[], None]:
        """Call ``observer(task, update)`` after each completed operation (a :class:`TaskUpdate`
        with the timeline entries it added; those logged before, e.g. the initial plan, are in
        ``task.timeline``). Returns a function that removes the observer. The belief frames have
        listeners of their own (``task.beliefs.frames.subscribe``) for the pose events within an
        operation."""
        if not self.observers:
            self._observed = len(self.timeline)
        self.observers.append(observer)

        def remove() -> None:
            if observer in self.observers:
                self.observers.remove(observer)

        return remove

    @_operation
    def switch_strategy(self, iri: str) -> None:
        """Strategies can be switched mid-task (paper §5.2); the next replanning uses it."""
        check_strategy(self.kb, iri)
        self.strategy = load_strategy(self.kb, iri)
        self._log("strategy", f"switched to {self.strategy.name}")
        self.replan(f"strategy switched to {self.strategy.name}")

    def _log(self, kind: str, text: str, **data) -> None:
        self.timeline.append(Event(kind, text, data))

    # ------------------------------------------------------------------ actions
    def done(self) -> bool:
        # the cheap tests first: while anything is pending the (costly) specification of the
        # whole tree need not be checked; the value is the same
        return not self.to_detach and not self.pending() and self.model.specified(self.root)

    def pending(self) -> list[int]:
        m = self.model
        return [a for a in self.scope if m.is_assemblage(a) and not m.established(a)]

    @_operation
    def next_action(self) -> ActionRequest | NoAction:
        m = self.model
        if self.gave_up:
            return NoAction(False, self.gave_up)
        if self.done():
            return NoAction(True, f"{self.kb.name(self.root)} is assembled "
                                  f"({len(self.scope)} assemblages established)")
        if self.to_detach and self._available(self.to_detach[0][0]):
            return self._issue(self._detach_action(*self.to_detach[0]))
        order = [a for a in self.order if a in self.scope] + [a for a in self.scope if a not in self.order]
        waiting = []
        ready: list[tuple[int, int, AssembleAction]] = []   # (failures so far, position, action)
        ap = ActionPlanner(m)
        for a in order:
            if m.established(a) or not m.is_assemblage(a) or not self._available(a):
                continue
            if not m.specified(a):
                waiting.append(a)
                continue
            subs = m.subassemblages(a)
            if any(not m.established(b) for b in subs):
                continue
            try:
                act = ap.action_for(a, len(self.issued) + 1)
            except OwlAssemblyError as e:
                waiting.append(a)
                self._log("blocked", str(e))
                continue
            n = self.failures[(a, act.mobile)]
            ready.append((n, len(ready), act))
            if n < BACK_OFF_AFTER:
                break   # the first ready action that need not back off: no need to look further
        if ready:
            # back off: an action that failed repeatedly waits behind any ready action that has not
            n, _i, act = min(ready, key=lambda x: (x[0] >= BACK_OFF_AFTER, x[1]))
            if n:
                grasps = ap.possible_grasps(act.mobile, act.connection)
                if len(grasps) > 1:  # the grasp that failed least often (in grasp order on ties)
                    g = min(grasps, key=lambda g: self.grasp_failures[(act.mobile, g.affordance)])
                    act = AssembleAction(**{**act.__dict__, "grasp": g})
            return self._issue(act, n + 1)
        if not self.plan.complete:
            return NoAction(False, self.plan.verdict())
        return NoAction(False, self.why_waiting(waiting))

    def _available(self, a: int) -> bool:
        """May this task act on assemblage ``a`` now? Always, for one agent; a task sharing the cell
        with other agents (:class:`~owlassembly.loop.shared.SharedAssemblyTask`) leaves what they
        claimed."""
        return True

    def _issue(self, act, attempt: int | None = None) -> ActionRequest:
        if attempt is None:
            attempt = self.failures[(act.assemblage, act.mobile)] + 1
        self._next_id += 1
        rid = f"A{self._next_id}"
        self.issued[rid] = act
        self._log("action", f"{rid}: {act.summary(self.kb)}", id=rid)
        return ActionRequest(rid, act, attempt)

    def _detach_action(self, a: int, part: int) -> DetachAction:
        m, kb = self.model, self.kb
        c = m.connection(a)
        ms = [t for t in m.r.most_specific_types(c) if type(t) is Named]
        pt = [t for t in m.r.most_specific_types(part) if type(t) is Named]
        others = tuple(p for p in m.connection_parts(c) if p != part)
        why = f"{kb.name(part)} is defective ({self.defective.get(part, 'reported')})"
        return DetachAction(len(self.issued) + 1, a, c, ms[0].id if ms else kb.tbox.THING_ID, part,
                            pt[0].id if pt else kb.tbox.THING_ID, others, why)

    def why_waiting(self, waiting: list[int]) -> str:
        """Why the remaining assemblages cannot be built: each open restriction with its reason."""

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

    @_operation
    def report(self, action_id: str, success: bool, details: dict | None = None) -> ReportResult:
        """Update the beliefs after an action: connection established, or record the failure and
        handle it by the failure model (:mod:`owlassembly.loop.failures`): transient failures are
        retried within the budgets, persistent ones change the beliefs."""
        details = dict(details or {})
        act = self.issued.get(action_id)
        if act is None:
            raise BeliefConflictError(f"unknown action id {action_id!r}; ids issued: {', '.join(self.issued) or 'none'}")
        if action_id in self.reported:
            raise BeliefConflictError(f"action {action_id} was already reported")
        if isinstance(act, DetachAction):
            return self._report_detach(action_id, act, success, details)
        m, kb = self.model, self.kb
        if success:
            if m.established(act.assemblage):
                raise BeliefConflictError(f"{kb.name(act.assemblage)} is already established")
            est = kb.terms.iri(m.v.assemblageEstablished)
            lit = kb.terms.literal("true", XSD_BOOLEAN)
            with kb.store.transaction() as ch:
                # the mobile part leaves its fixtures (reference §3.2 apply_connection)
                for c, _f in act.release_from_fixtures:
                    self._destroy_connection(c)
                kb.store.add(act.assemblage, est, lit)
            self.reported.add(action_id)
            self.established_order.append(act.assemblage)
            if act.assemblage not in self.built:
                self.built.append(act.assemblage)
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
        self.failure_kinds[reason] += 1
        self.part_failures[(part, reason)] += 1
        if act.grasp is not None and part == act.mobile:
            self.grasp_failures[(part, act.grasp.affordance)] += 1
        n = self.failures[(act.assemblage, part)]
        self._log("failure", f"{action_id}: {reason} on {kb.name(part)} (failure {n})", reason=reason)
        if reason == "part-missing":
            self.perceive({"kind": "part-vanished", "part": kb.text(part)})
            return ReportResult(True, True, f"{kb.name(part)} is gone; replanned")
        if reason == "wrong-variant":
            actual = details["actual_type"]
            self.perceive({"kind": "retyped", "part": kb.text(part), "type": actual})
            return ReportResult(True, True, f"{kb.name(part)} is a {actual}; replanned")
        if reason == "part-defective":
            res = self.perceive({"kind": "part-defective", "part": kb.text(part),
                                 "reason": details.get("note") or f"reported by action {action_id}"})
            return ReportResult(True, res.replanned, res.message)
        return self._transient(act, part, reason, n)

    def _transient(self, act: AssembleAction, part: int, reason: str, n: int) -> ReportResult:
        """A transient failure: retry (another grasp, after other ready actions), exchange a suspect
        part for an equivalent one, or stop when a budget is spent."""
        kb = self.kb
        total = sum(self.failure_kinds.values())
        if total > self.retry_budget:
            self.gave_up = (f"{kb.name(part)}: {reason_words(reason, n)} in its last action; the task's retry "
                            f"budget is spent ({total} failed attempts, --retry-budget {self.retry_budget})")
            self._log("gave-up", self.gave_up)
            return ReportResult(True, False, self.gave_up)
        if (n >= min(self.suspect_after, self.max_retries + 1) and self._suspect(act, part)
                and self._exchange(part, f"{reason_words(reason, n)} with every grasp")):
            return ReportResult(True, True, f"{kb.name(part)} avoided after {plural(n, 'failure')}; "
                                            f"replanned with another {self._type_name(part)}")
        if n > self.max_retries:
            kinds = {r: self.part_failures[(part, r)] for r in FAILURE_REASONS if self.part_failures[(part, r)]}
            self.gave_up = gave_up_text(kb.name(part), self._type_name(part), kinds,
                                        f"--max-retries {self.max_retries} retries of one action")
            self._log("gave-up", self.gave_up)
            return ReportResult(True, False, self.gave_up)
        return ReportResult(True, False, f"will retry ({n}/{self.max_retries}), with another grasp if one exists, "
                                         "after any other ready action")

    def _suspect(self, act: AssembleAction, part: int) -> bool:
        """Is the evidence that the part (not the grasp, not chance) is bad? Every grasp it offers
        has failed."""
        if part != act.mobile:
            return True
        grasps = ActionPlanner(self.model).possible_grasps(act.mobile, act.connection)
        return all(self.grasp_failures[(part, g.affordance)] for g in grasps)

    def _type_id(self, part: int) -> int | None:
        ts = [t for t in self.model.r.most_specific_types(part) if type(t) is Named]
        return ts[0].id if ts else None

    def _type_name(self, part: int) -> str:
        t = self._type_id(part)
        return self.kb.name(t) if t is not None else "part"

    def _equivalents(self, part: int) -> list[int]:
        """Other parts, not avoided, of every most specific type of ``part``."""
        m = self.model
        ts = [t for t in m.r.most_specific_types(part) if type(t) is Named]
        if not ts:
            return []
        cands = m.r.instances_of(ts[0])
        return [x for x in cands if x != part and x not in self.avoided and all(m.r.is_instance(x, t) for t in ts)]

    def _exchange(self, part: int, why: str) -> bool:
        """Avoid the part if a complete plan exists without it (another part can take its role,
        e.g. the car's other body); otherwise change nothing and remember that until the parts
        change."""
        if part in self.no_alternative:
            return False
        saved = (self.plan, dict(self.scope), list(self.order), dict(self.created), len(self.timeline), self.replans)
        self.avoided.add(part)
        try:
            with self.kb.store.transaction():
                self._free_part_decisions(part)
                self._take_back_unexecuted()
                self.plan = plan(self.kb, self.target, root=self.root, strategy=self.strategy,
                                 exclude=self._exclusions())
                if not self.plan.complete:
                    raise _NoAlternative
        except _NoAlternative:
            self.avoided.discard(part)
            self.no_alternative.add(part)
            self.plan, self.scope, self.order, self.created, n, self.replans = saved
            del self.timeline[n:]
            self._log("retry", f"{self.kb.name(part)} is suspect ({why}), but no plan without it is complete; "
                               "keep trying it")
            return False
        self.replans += 1
        self._log("replan", f"avoid {self.kb.name(part)}: {why}")
        self._refresh()
        return True

    def _report_detach(self, action_id: str, act: DetachAction, success: bool, details: dict) -> ReportResult:
        kb = self.kb
        if not success:
            reason = details.get("reason", "other")
            if reason not in FAILURE_REASONS:
                raise BeliefConflictError(f"unknown failure reason {reason!r}; one of {', '.join(FAILURE_REASONS)}")
            self.reported.add(action_id)
            self.failures[(act.assemblage, act.part)] += 1
            self.failure_kinds[reason] += 1
            self.part_failures[(act.part, reason)] += 1
            n = self.failures[(act.assemblage, act.part)]
            self._log("failure", f"{action_id}: detach failed ({reason}, failure {n})", reason=reason)
            total = sum(self.failure_kinds.values())
            if n > self.max_retries or total > self.retry_budget:
                self.gave_up = (f"{kb.name(act.part)} could not be taken out of {kb.name(act.connection)}: "
                                f"{reason_words(reason, n)}; gave up after the retry budget")
                self._log("gave-up", self.gave_up)
                return ReportResult(True, False, self.gave_up)
            return ReportResult(True, False, f"will retry the detach ({n}/{self.max_retries})")
        with kb.store.transaction() as ch:
            self._take_out(act.assemblage, act.part)
        self.reported.add(action_id)
        self.to_detach = [x for x in self.to_detach if x[0] != act.assemblage]
        self._log("detached", f"{action_id}: {kb.name(act.part)} taken out of {kb.name(act.connection)}")
        msg = f"{kb.name(act.part)} taken out of {kb.name(act.connection)}"
        if not any(p == act.part for _a, p in self.to_detach):
            with kb.store.transaction():
                taken = self._take_back_unexecuted()
            self.replan(f"{kb.name(act.part)} is out; replan with another {self._type_name(act.part)}"
                        + (f" ({len(taken)} planned assemblage(s) taken back)" if taken else ""))
            return ReportResult(True, True, msg + "; replanned", tuple(ch))
        return ReportResult(True, False, msg, tuple(ch))

    def _take_out(self, a: int, part: int) -> None:
        """The connection of ``a`` no longer holds ``part``: ``a`` is not established, and the
        connection keeps what it needs of the other parts (so a spare can take the part's place)."""
        m, st, kb = self.model, self.kb.store, self.kb
        est = kb.terms.iri(m.v.assemblageEstablished)
        c = m.connection(a)
        for b in m.assemblages_using(c):
            for lit in list(st.objects(b, est)):
                st.remove(b, est, lit)
        for aff in m.r.values(part, m.hasAffordance):
            self._unneed(c, aff)
        if a in self.established_order:
            self.established_order.remove(a)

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
    @_operation
    def perceive(self, event: dict) -> ReportResult:
        """Beliefs change: parts appear or vanish, are retyped, poses change, someone else connects
        or detaches parts. Planning continues from the new beliefs."""
        check_event(self, event)
        kind = event.get("kind")
        kb = self.kb
        handlers = {"part-appeared": self._appeared, "part-vanished": self._vanished, "retyped": self._retyped,
                    "pose-changed": self._pose, "connected": self._connected, "detached": self._detached,
                    "part-defective": self._defective}
        h = handlers.get(kind) if isinstance(kind, str) else None
        if h is None:
            raise BeliefConflictError(f"unknown perception kind {kind!r}; one of {', '.join(handlers)}")
        with kb.store.transaction() as ch:
            msg, replan = h(event)
        if kind != "pose-changed":
            self.no_alternative.clear()   # the parts changed: a part without alternative may have one now
        self._log("perceive", msg, event=kind, perception=dict(event))
        if replan is True:
            self.replan(msg)
        return ReportResult(True, bool(replan), msg, tuple(ch))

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
        kb = self.kb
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
        msg = f"{kb.name(part)} ({kb.name(cls)}) appeared with {len(affs)} affordances"
        if self._plan_holds():
            # a complete plan that waits for no other part stays as it is: the new part is a spare
            return msg + "; the plan still holds", False
        return msg, True

    def _plan_holds(self) -> bool:
        """Is the current plan complete, with no part kept only for want of an alternative? Then
        a part that appears, or a part the plan does not use that vanishes, changes nothing in it
        (replanning would find no step to take)."""
        return self.plan.complete and not self.no_alternative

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
        m = self.model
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

    def _take_back_unexecuted(self, keep=()) -> list[int]:
        """Take back every decision not yet executed: the planned (not established) assemblages of
        this task and their connections. A perception that removes or retypes a part can make any
        of them wrong — a sub-assemblage built around the vanished hub part would keep its bolts
        and compete with the assemblages planned anew — so the plan continues from what is
        established, not from a patched plan. Kept are the assemblages in ``keep`` and those an
        established assemblage still links as its sub-assemblage (they were built and lost a part:
        their identity and what their connection holds of the remaining parts are facts the
        established parent depends on). Returns the assemblages taken back."""
        m, st = self.model, self.kb.store
        keep = set(keep)
        for a in self.scope:
            if m.is_assemblage(a) and m.established(a):
                keep.update(b for b in m.subassemblages(a) if not m.established(b))
        taken = []
        for a in list(self.scope):
            if not m.is_assemblage(a) or m.established(a) or a in keep:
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
        self.scope = {a: None for a in self.scope
                      if a == self.root or a in keep or (m.is_assemblage(a) and m.established(a))}
        return taken

    def _erase(self, x: int) -> None:
        st = self.kb.store
        for t in list(st.match(x, None, None)) + list(st.match(None, None, x)):
            st.remove(*t)

    def _vanished(self, ev: dict):
        kb, m, st = self.kb, self.model, self.kb.store
        part = self._individual(ev.get("part", ""))
        affs = list(m.r.values(part, m.hasAffordance))
        self.lost[kb.name(part)] = (self._type_id(part), "vanished")
        types = self._part_types(part)
        slots = self._slots(part)
        # connections of fixtures (not of this task) that held the part are gone with it
        gone = [c for aff in affs for c in m.r.values(aff, inv(m.consumes))
                if not any(a in self.scope for a in m.assemblages_using(c))]
        v0 = st.version
        with st.transaction() as loss:   # the part leaving the beliefs (for a repair's check)
            for c in gone:
                self._erase(c)
            est = kb.terms.iri(m.v.assemblageEstablished)
            broken = []
            for x in [part, *affs]:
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
        self.defective.pop(part, None)
        self.to_detach = [x for x in self.to_detach if x[1] != part]
        self.established_order = [a for a in self.established_order if a not in broken]
        msg = f"{kb.name(part)} vanished"
        if not (slots or gone or broken) and self._plan_holds() and \
                not any(part in m.parts(a) for a in self.scope):
            return msg + "; the plan did not use it", False
        if broken:
            msg += "; no longer established: " + ", ".join(kb.name(a) for a in dict.fromkeys(broken))
        elif slots and self._plan_holds() and not self.to_detach:
            repaired = self._repair_vanished(part, types, slots, (loss, v0, st.version))
            if repaired is not None:
                return msg + "; " + repaired, _REPAIRED
        taken = self._take_back_unexecuted(keep=[a for a in broken if a in self.scope])
        if taken:
            msg += f"; {len(taken)} planned assemblage(s) taken back"
        spare = self._substitute(part, types, slots)
        if spare is not None:
            msg += f"; {kb.name(spare)} takes its place"
        return msg, True

    def _repair_vanished(self, part: int, types: list, slots: list, loss=None) -> str | None:
        """Repair the plan after a part it uses vanished, taking back only the decisions that
        depend on the part (paper §9, future work: taking back decisions): the connections that
        needed it get a spare of the same types in its place (:meth:`_substitute`); every other
        decision stays. The repaired plan counts as complete only if the model finds the root fully
        specified *and* the independent validator (:func:`~owlassembly.loop.repair.check_remaining`:
        the beliefs before the repair as the initial state, the substitution as its step, the
        actions still to execute) finds no violation. Otherwise nothing is changed and None is
        returned: the caller takes back every unexecuted decision and replans (as before).
        Called within the perception's store transaction, after the part left the beliefs
        (``loss``: that transaction's changes, and the store versions before and after it, which
        bring the validator's mirror of the beliefs up to date)."""
        kb, m = self.kb, self.model
        st = kb.store
        n = len(self.timeline)
        why = "no spare of the same types with free affordances"
        mirror = mirror_of(self)
        if loss is not None:
            mirror.advance(kb, [(c.op is Op.ASSERT, c.triple) for c in loss[0]], loss[1], loss[2])
        ch: list = []
        v1 = st.version
        v_sub = None   # the version right after the substitution
        try:
            with st.transaction():
                with st.transaction() as ch:
                    spare = self._substitute(part, types, slots)
                v_sub = st.version
                mirror.advance(kb, [(c.op is Op.ASSERT, c.triple) for c in ch], v1, v_sub)
                if spare is None:
                    raise _NoAlternative
                why = f"{kb.name(self.root)} is not fully specified with {kb.name(spare)}"
                if not m.specified(self.root):
                    raise _NoAlternative
                asserted = [c.triple for c in ch if c.op is Op.ASSERT]
                retracted = [c.triple for c in ch if c.op is not Op.ASSERT]
                try:
                    report = check_remaining(self, asserted, retracted)
                except OwlAssemblyError as e:   # a designator or the plan JSON cannot be made
                    why = f"the check could not run: {e}"
                    raise _NoAlternative from None
                if not (report.valid and report.complete):
                    why = "the validator disagrees: " + "; ".join(report.lines()[:3])
                    raise _NoAlternative
        except _NoAlternative:
            # the substitution was rolled back: so is it in the mirror (if the mirror holds exactly
            # the state after it; otherwise it rebuilds when next used)
            if v_sub is not None and mirror.version == v_sub:
                mirror.advance(kb, [(c.op is not Op.ASSERT, c.triple) for c in reversed(ch)], v_sub, st.version)
            else:
                mirror.invalidate()
            del self.timeline[n:]
            self._log("repair", f"{kb.name(part)} vanished: no repair in place ({why}); replanning")
            return None
        # the same decisions (no step was planned): what the plan created stays its creation
        self.plan = Plan(kb=kb, target=self.plan.target, root=self.root, strategy=self.plan.strategy,
                         status=PlanStatus.COMPLETE, created=list(self.plan.created), model=m,
                         planner=self.plan.planner, timing={"repair": "substitution"})
        self.replans += 1
        self.repairs += 1
        self._log("repair", f"{kb.name(spare)} takes the place of {kb.name(part)}; the other decisions stay "
                            f"({len(asserted)} triple(s) asserted; checked by the validator)")
        return f"{kb.name(spare)} takes its place (plan repaired)"

    def _part_types(self, part: int) -> list:
        return [t for t in self.model.r.most_specific_types(part) if type(t) is Named]

    def _slots(self, part: int, only=None) -> list[tuple[int, int, frozenset]]:
        """Where the part is built into (or planned for) a connection of this task: ``(connection,
        property, types of the affordance)`` — what a spare must offer to take its place."""
        m, st, kb = self.model, self.kb.store, self.kb
        props = {q for q in kb.tbox.subprops(m.needs) if q >= 0}
        out = []
        for aff in m.r.values(part, m.hasAffordance):
            ts = self._aff_types(aff)
            for c, p, _o in list(st.match(None, None, aff)):
                if p in props and (only is None or c in only) and \
                        any(a in self.scope for a in m.assemblages_using(c)):
                    out.append((c, p, ts))
        return out

    def _aff_types(self, aff: int) -> frozenset:
        return frozenset(t.id for t in self.model.r.most_specific_types(aff) if type(t) is Named)

    def _substitute(self, old: int, types: list, slots: list) -> int | None:
        """A spare of the old part's types, with a free affordance of the same type for each slot,
        takes the old part's place in those connections (the connections and their assemblages stay,
        so no sub-assemblage is planned twice). None if no spare fits: the planner then decides."""
        m, st, kb = self.model, self.kb.store, self.kb
        slots = [x for x in slots if any(a in self.scope for a in m.assemblages_using(x[0]))]
        if not slots or not types:
            return None
        props = {q for q in kb.tbox.subprops(m.needs) if q >= 0}
        cands = [x for x in m.r.instances_of(types[0]) if x != old and x not in self.avoided
                 and all(m.r.is_instance(x, t) for t in types[1:])]
        for x in cands:
            free = [aff for aff in m.r.values(x, m.hasAffordance)
                    if not any(p in props for _s, p, _o in st.match(None, None, aff))]
            pick: dict[int, int] = {}
            for i, (_c, _p, ts) in enumerate(slots):
                aff = next((a for a in free if a not in pick.values()
                            and self._aff_types(a) == ts), None)
                if aff is None:
                    break
                pick[i] = aff
            else:
                for i, (c, p, _ts) in enumerate(slots):
                    st.add(c, p, pick[i])
                self._log("substitute", f"{kb.name(x)} takes the place of {kb.name(old)} in "
                          + ", ".join(dict.fromkeys(kb.name(c) for c, _p, _t in slots)))
                return x
        return None

    def _retyped(self, ev: dict):
        kb, m, st = self.kb, self.model, self.kb.store
        part = self._individual(ev.get("part", ""))
        cls = self._class(ev.get("type", ""))
        self.lost[kb.name(part)] = (self._type_id(part), f"turned out to be a {kb.name(cls)}")
        self._free_part_decisions(part)
        # a connection built with the part's old affordances is contradicted (as for a vanished part)
        broken = [a for aff in m.r.values(part, m.hasAffordance) for c in m.r.values(aff, inv(m.consumes))
                  for a in m.assemblages_using(c) if m.established(a)]
        for a in broken:
            self._take_out(a, part)
        for aff in list(m.r.values(part, m.hasAffordance)):
            for s, p, o in list(st.match(aff, None, None)) + list(st.match(None, None, aff)):
                st.remove(s, p, o)
        for t in list(st.objects(part, kb.RDF_TYPE)):
            if t != kb.tbox.NAMED_INDIVIDUAL:
                st.remove(part, kb.RDF_TYPE, t)
        st.add(part, kb.RDF_TYPE, cls)
        self.infer_affordances(part, cls)
        self.avoided.discard(part)
        self.defective.pop(part, None)
        self.to_detach = [x for x in self.to_detach if x[1] != part]
        taken = self._take_back_unexecuted(keep=[a for a in broken if a in self.scope])
        return f"{kb.name(part)} is a {kb.name(cls)}" + (
            f"; no longer established: {', '.join(kb.name(a) for a in dict.fromkeys(broken))}" if broken else "") + (
            f"; {len(taken)} planned assemblage(s) taken back" if taken else ""), True

    def _pose(self, ev: dict):

        part = self._individual(ev.get("part", ""))
        pose = ev.get("pose")
        if not isinstance(pose, dict) or "translation" not in pose:
            raise BeliefConflictError("a pose-changed event needs 'pose': {translation, quaternion}")
        try:
            t = tuple(float(x) for x in pose["translation"])
            q = tuple(float(x) for x in pose.get("quaternion", (0, 0, 0, 1)))
            new = Pose(t, q)  # type: ignore[arg-type]  # Pose checks the lengths (ValueError, caught below)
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
        """Someone else took a connection apart. A connection of this task keeps what it consumes:
        the same parts can be joined again, and an established parent still links its assemblage;
        a connection of a fixture is gone."""
        m = self.model
        c = self._individual(ev.get("connection", ""))
        users = m.assemblages_using(c)
        if any(a in self.scope for a in users):
            est = self.kb.terms.iri(m.v.assemblageEstablished)
            for a in users:
                for lit in list(self.kb.store.objects(a, est)):
                    self.kb.store.remove(a, est, lit)
            self.established_order = [a for a in self.established_order if a not in users]
        else:
            self._destroy_connection(c)
        return f"{self.kb.name(c)} was detached", True

    def _defective(self, ev: dict):
        """A part is bad (perceived, or reported by a failed action): it is not planned with again;
        where it is built in, the connections that join it are taken apart first (detach actions,
        last established first), and then the task replans with a spare."""
        kb, m = self.kb, self.model
        part = self._individual(ev.get("part", ""))
        why = str(ev.get("reason") or "perceived")
        self.defective[part] = why
        self.avoided.add(part)
        self._free_part_decisions(part)
        joined = [a for a in self.scope if m.is_assemblage(a) and m.established(a)
                  and m.connection(a) is not None and part in m.connection_parts(m.connection(a))]
        rank = {a: i for i, a in enumerate(self.established_order)}
        joined.sort(key=lambda a: -rank.get(a, -1))
        self.to_detach = [x for x in self.to_detach if x[1] != part] + [(a, part) for a in joined]
        msg = f"{kb.name(part)} is defective ({why})"
        if not self._equivalents(part):
            msg += f"; no other {self._type_name(part)} is present"
        if joined:
            return msg + "; to take apart first: " + ", ".join(kb.name(m.connection(a)) for a in joined), False
        taken = self._take_back_unexecuted()
        return msg + (f"; {len(taken)} planned assemblage(s) taken back" if taken else ""), True

    def _destroy_connection(self, c: int) -> None:
        """The connection is physically undone. One that no assemblage of this task uses (a part
        on its fixture) is gone: erased, with the fixture assemblage's link to it, so no assemblage
        is left using a connection that joins nothing."""
        m, st, kb = self.model, self.kb.store, self.kb
        est = kb.terms.iri(m.v.assemblageEstablished)
        users = m.assemblages_using(c)
        for a in users:
            for lit in list(st.objects(a, est)):
                st.remove(a, est, lit)
        if users and not any(a in self.scope for a in users):
            self._erase(c)
            return
        self._unneed(c)

    # ------------------------------------------------------------------ reporting
    def account(self) -> str:
        """The finished product, or an honest account of why not: the budget that was spent, the
        part type that is missing (and what became of each part of that type), the open restrictions."""
        kb = self.kb
        if self.done():
            return f"finished: {kb.name(self.root)} ({kb.name(self.plan.target)}) is assembled"
        if self.gave_up:
            return "not finished: " + self.gave_up
        if not self.plan.complete:
            short = self.shortages()
            return ("".join(f"not finished: {x}\n" for x in short)) + self.plan.verdict()
        pend = self.pending()
        m = self.model
        waiting = [a for a in pend if not m.specified(a)]
        if waiting:
            return "not finished: " + self.why_waiting(waiting)
        return "not finished: still to execute: " + ", ".join(kb.name(a) for a in pend)

    def shortages(self) -> list[str]:
        """One line per part type the incomplete plan lacks: ``no Bolt is left: Bolt_2 vanished;
        the other Bolts (Bolt_1, ...) are used elsewhere``."""
        kb, m = self.kb, self.model
        tb = kb.tbox
        classes: dict[int, list[int]] = {}
        for u in self.plan.unsatisfied:
            res = u.restriction
            if (type(res) is Card or type(res) is Some) and type(res.filler) is Named and res.prop >= 0 \
                    and tb.is_subproperty(res.prop, m.hasPart):
                classes.setdefault(res.filler.id, []).append(u.individual)
        out = []
        for cls, needers in classes.items():
            name = kb.name(cls)
            why = []
            for pname, (t, what) in self.lost.items():
                if t is not None and tb.is_subclass(Named(t), Named(cls)):
                    why.append(f"{pname} {what}")
            present = m.r.instances_of(Named(cls))
            for p in present:
                if p in self.defective:
                    why.append(f"{kb.name(p)} is defective ({self.defective[p]})")
            used = [p for p in present if p not in self.defective and self._in_use(p)]
            free = [p for p in present if p not in self.defective and p not in used]
            if used:
                verb = "is" if len(used) == 1 else "are"
                why.append(f"{'the other ' if why else ''}{plural(len(used), name)} "
                           f"({', '.join(kb.name(p) for p in used)}) {verb} used elsewhere")
            if free:
                why.append(f"{', '.join(kb.name(p) for p in free)} cannot be used here")
            if not why:
                why.append(f"no {name} is present")
            out.append(f"no {name} is left for {', '.join(dict.fromkeys(kb.name(x) for x in needers))}: "
                       + "; ".join(why))
        return out

    def _in_use(self, part: int) -> bool:
        m = self.model
        return any(m.r.values(aff, inv(m.consumes)) and any(
            m.assemblages_using(c) for c in m.r.values(aff, inv(m.consumes)))
            for aff in m.r.values(part, m.hasAffordance))
