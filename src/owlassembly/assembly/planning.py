"""Plan a target class end to end: choose or create the root, run the agenda, judge completeness
(§2.9) and report every restriction left unsatisfied with the reason no step fixed it."""

from __future__ import annotations

import dataclasses
import enum
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..agenda import Planner, PlannerOptions, Strategy, load_strategy, strategy_individuals
from ..agenda.items import ItemKind
from ..agenda.planner import Outcome, Step, fresh_individual
from ..classexpr import ClassExpr, Named
from ..deepstack import deep
from ..errors import PlanningError, UnknownTermError
from ..gcpolicy import fewer_collections
from ..reasoning import Options, Reasoner
from ..reasoning.notation import expr_json, expr_str
from ..vocab import XSD_BOOLEAN
from .hosting import SubassemblyHosting
from .model import AssemblyModel

if TYPE_CHECKING:
    from ..kb import KnowledgeBase


@dataclass(frozen=True)
class Unsatisfied:
    individual: int
    restriction: ClassExpr
    reason: str


class PlanStatus(enum.Enum):
    """How a plan call ended (paper §2.9: complete when the root is fully specified)."""

    #: the agenda ran empty and the root assemblage is fully specified
    COMPLETE = "complete"
    #: an existing established assemblage (or one over an existing connection) is the answer
    REUSED = "reused"
    #: the agenda ran empty but restrictions remain unsatisfied
    INCOMPLETE = "incomplete"
    #: an agenda item was given up: a requirement no step could meet
    GAVE_UP = "gave-up"
    #: the step limit was reached with items left on the agenda
    STEP_LIMIT = "step-limit"

    @property
    def complete(self) -> bool:
        return self in (PlanStatus.COMPLETE, PlanStatus.REUSED)


@dataclass(kw_only=True)
class Plan:
    """The result of :func:`plan`: the steps taken, the verdict and the belief state they led to."""

    kb: KnowledgeBase
    target: int
    root: int
    strategy: str
    status: PlanStatus
    steps: list[Step] = field(default_factory=list)
    unsatisfied: list[Unsatisfied] = field(default_factory=list)
    created: list[int] = field(default_factory=list)
    model: AssemblyModel
    planner: Planner | None = None
    timing: dict = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return self.status.complete

    @property
    def reused(self) -> bool:
        return self.status is PlanStatus.REUSED

    @property
    def step_limit(self) -> bool:
        return self.status is PlanStatus.STEP_LIMIT

    @property
    def transactions(self) -> int:
        return sum(len(s.asserted) + len(s.retracted) for s in self.steps)

    def lines(self) -> list[str]:
        kb = self.kb
        out = []
        for s in self.steps:
            line = f"{s.index:3d}. {s.item}"
            if s.outcome is Outcome.NO_VALUE:
                line += f"   [{s.note}]"
            out.append(line)
            for t in s.asserted:
                out.append("       + " + " ".join(kb.name(x) for x in t))
            for t in s.retracted:
                out.append("       − " + " ".join(kb.name(x) for x in t))
        return out

    def verdict(self) -> str:
        kb = self.kb
        if self.reused and self.steps:
            return (f"complete: the parts are already connected; {kb.name(self.root)} "
                    f"({kb.name(self.target)}) is recorded over the existing connection")
        if self.reused:
            return f"complete: {kb.name(self.root)} already exists and is established (no step needed)"
        if self.complete:
            return (f"complete: {kb.name(self.root)} ({kb.name(self.target)}) is fully specified after "
                    f"{len(self.steps)} steps, {self.transactions} transactions")
        lines = [f"INCOMPLETE: {kb.name(self.root)} ({kb.name(self.target)}) is not fully specified"
                 + (f" (step limit of {len(self.steps)} steps reached)" if self.step_limit else "")]
        for u in self.unsatisfied:
            lines.append(f"  - {kb.name(u.individual)} does not satisfy {expr_str(kb, u.restriction)}: {u.reason}")
        return "\n".join(lines)

    def to_json(self) -> dict:
        kb, m = self.kb, self.model
        created = set(self.created)
        steps = []
        for s in self.steps:
            steps.append({
                "index": s.index, "kind": s.kind.value, "subject": kb.text(s.subject),
                "property": kb.text(s.prop if s.prop >= 0 else ~s.prop), "inverse": s.prop < 0,
                "domain": expr_json(kb, s.domain), "outcome": s.outcome.value, "note": s.note,
                "asserted": [[kb.text(x) for x in t] for t in s.asserted],
                "retracted": [[kb.text(x) for x in t] for t in s.retracted],
                "cause": s.cause, "text": s.item,
            })
        assemblages = []
        for a in m.assemblages():
            c = m.connection(a)
            assemblages.append({
                "iri": kb.text(a), "types": [kb.text(t.id) for t in m.r.types(a) if type(t) is Named],
                "connection": kb.text(c) if c is not None else None,
                "parts": [kb.text(p) for p in m.parts(a)],
                "subassemblages": [kb.text(b) for b in m.subassemblages(a)],
                "created": a in created, "specified": m.specified(a),
            })
        return {
            "target": kb.text(self.target), "root": kb.text(self.root), "strategy": self.strategy,
            "steps": steps, "complete": self.complete,
            "unsatisfied": [{"individual": kb.text(u.individual), "restriction": expr_json(kb, u.restriction),
                             "text": expr_str(kb, u.restriction), "reason": u.reason} for u in self.unsatisfied],
            "assemblages": assemblages, "timing": self.timing, "reused": self.reused,
            "step_limit": self.step_limit, "status": self.status.value,
        }


def find_strategy(kb: KnowledgeBase, iri: str | None) -> Strategy:
    """The named strategy, or the only strategy individual (``pl:AgendaStrategy`` or
    ``oag:Strategy``) in the knowledge base."""
    cands = strategy_individuals(kb)
    if iri:
        sid = kb.iri(iri)  # an unknown IRI is an UnknownTermError
        if sid not in cands:
            names = ", ".join(kb.qname(c) for c in cands) or "none"
            raise PlanningError(f"--strategy {iri} is not a strategy individual (an instance of "
                                f"knowrob_planning:AgendaStrategy or oag:Strategy); loaded: {names}")
        return load_strategy(kb, sid)
    if not cands:
        raise PlanningError("no consistency strategy found; pass --strategy IRI "
                            "(an individual of knowrob_planning:AgendaStrategy)")
    if len(cands) > 1:
        names = ", ".join(kb.qname(c) for c in cands)
        raise PlanningError(f"several strategies are loaded ({names}); choose one with --strategy")
    return load_strategy(kb, cands[0])


@deep
@fewer_collections
def plan(kb: KnowledgeBase, target: str, *, root: str | None = None, strategy: Strategy | str | None = None,
         reasoner_options: Options | None = None, planner_options: PlannerOptions | None = None,
         max_steps: int | None = None, exclude=()) -> Plan:
    tb = kb.tbox  # compiled once after loading; not part of the plan time
    if max_steps is None:
        max_steps = default_max_steps(kb)
    t0 = time.perf_counter()
    target_id = kb.iri(target)
    if target_id not in tb.named_classes:
        raise UnknownTermError(target, "target class", hint="the target must be a named OWL class")
    strat = strategy if isinstance(strategy, Strategy) else find_strategy(kb, strategy)
    r = Reasoner(kb, reasoner_options)
    popts = planner_options or PlannerOptions()
    model = AssemblyModel(kb, r)
    hosting = SubassemblyHosting(model)
    target_cls = Named(target_id)
    if root is None and popts.reuse_existing:
        for x in r.instances_of(target_cls):
            if model.established(x) and model.specified(x):
                return Plan(kb=kb, target=target_id, root=x, strategy=strat.name, status=PlanStatus.REUSED,
                            model=model, timing={"plan_s": time.perf_counter() - t0})
    if root is None and popts.reuse_existing:
        found = _assemblage_over_existing_connection(kb, r, model, target_cls, t0, strat)
        if found is not None:
            return found
    if root is not None and popts.traverse_initial and not popts.traverse_extra:
        # from an existing assemblage, follow parts too: their other affordances lead to the
        # connections and assemblages already built or planned around them (paper §5.3 step 2)
        popts = dataclasses.replace(popts, traverse_extra=(model.hasAffordance,))
    if root is not None:
        root_id = root if isinstance(root, int) else kb.iri(root)
        _check_root(kb, r, model, root_id, target_cls)
    else:
        root_id = None

    def attempt(reverse: bool, forbidden: frozenset = frozenset()) -> Plan:
        r.reverse_alternatives = reverse
        r.forbidden = forbidden
        planner = Planner(kb, strat, r, popts)
        planner.excluded.update(exclude)
        planner.value_filter = model.distinct_part_filter
        planner.value_preference = model.preferred_affordances
        planner.value_defer = model.joined_alike
        planner.dead_end = hosting.dead_end
        planner.integrate_first = reverse
        rid = root_id
        if rid is None:
            with kb.store.transaction():
                rid = planner.create_value([target_cls])
        elif not r.is_instance(rid, target_cls):
            with kb.store.transaction():
                kb.store.add(rid, kb.RDF_TYPE, target_id)
        planner.start(rid)
        planner.run(max_steps)
        step_limit = len(planner.steps) >= max_steps and bool(planner.agenda) and not planner.gave_up
        complete = model.specified(rid) if model.is_assemblage(rid) else not r.unsatisfied_restrictions(rid)
        # an item given up is a requirement no step could meet: never complete, whatever is left
        if planner.gave_up:
            status = PlanStatus.GAVE_UP
        elif step_limit:
            status = PlanStatus.STEP_LIMIT
        else:
            status = PlanStatus.COMPLETE if complete else PlanStatus.INCOMPLETE
        uns = [] if status.complete else _explain_incomplete(kb, r, model, planner, rid, step_limit, max_steps)
        return Plan(kb=kb, target=target_id, root=rid, strategy=strat.name, status=status, steps=planner.steps,
                    unsatisfied=uns, created=list(planner.created), model=model, planner=planner,
                    timing={"plan_s": time.perf_counter() - t0})

    # The agenda never takes a decision back, and where a nested requirement can be met by several
    # values (a sub-assemblage sharing either part of a connection) it follows the first one. When
    # that way ends in a requirement no step can meet, the whole attempt is rolled back and the
    # other way is tried; the first attempt is the one reported when neither completes.
    # The agenda never takes a decision back. Where a nested requirement can be met through
    # several parts (a sub-assemblage sharing either part of a connection), it follows the first
    # one, and that way can end in a requirement no step meets (three identical blocks stacked so
    # that the lowest one is taken). Then the attempt is rolled back and the search backtracks,
    # depth first: the latest such choice is forbidden first ("nogood"), within a budget of
    # MAX_ATTEMPTS attempts. The first attempt is the one reported when none completes.
    budget = [MAX_ATTEMPTS]

    def search(forbidden: frozenset) -> Plan | None:
        budget[0] -= 1
        result, choices = _tentatively(kb, lambda: attempt(bool(forbidden), forbidden))
        if result is not None:
            return result
        for d in reversed(choices):
            if budget[0] <= 0:
                break
            if d not in forbidden:
                found = search(forbidden | {d})
                if found is not None:
                    return found
        return None

    result = search(frozenset())
    if result is None:
        result = attempt(False)
    r.reverse_alternatives, r.forbidden, r.reserved = False, frozenset(), None
    result.timing["plan_s"] = time.perf_counter() - t0
    result.timing["attempts"] = MAX_ATTEMPTS - budget[0]
    return result


def default_max_steps(kb: KnowledgeBase) -> int:
    """The step limit when none is given: a safety net against a runaway agenda that grows with
    the product (a plan takes a few steps per part, a part takes several triples)."""
    return max(DEFAULT_MAX_STEPS, len(kb.store))


#: the smallest default step limit (see default_max_steps)
DEFAULT_MAX_STEPS = 10000

#: planning attempts before the verdict "incomplete" (each later one avoids one more dead end)
MAX_ATTEMPTS = 16


def _tentatively(kb: KnowledgeBase, fn) -> tuple[Plan | None, list]:
    """Run a planning attempt in a transaction: keep it when it completes (or stops at the step
    limit); otherwise roll every change back and return the choices it made, in order."""
    box: list = []
    try:
        with kb.store.transaction():
            p = fn()
            if p.complete or p.step_limit:
                box.append(p)
            else:
                box.append(_choices(p))
                raise _Undo()
    except _Undo:
        return None, box[0]
    return box[0], []


def _choices(p: Plan) -> list[tuple[int, int]]:
    """The choices an attempt made that another attempt may take differently, as (individual,
    property) pairs that the next attempt forbids: each step that built a new connection or
    assemblage around an existing individual (a scene part's affordance) through an inverse
    property, in step order; before them (so that the search, latest first, tries them last) each
    value an integrate step took while the model held others back (``joined_alike``)."""
    created = set(p.created)
    out: dict = dict.fromkeys(p.planner.deferring_choices) if p.planner is not None else {}
    for st in p.steps:
        if st.outcome is Outcome.STEP and st.kind is ItemKind.DECOMPOSE and st.prop < 0 \
                and st.subject not in created:
            out[(st.subject, st.prop)] = None
    return list(out)


def _check_root(kb: KnowledgeBase, r, model, root_id: int, target_cls) -> None:
    """``--root`` must name an individual that can become an instance of the target: one the
    knowledge base knows, that is not a part, an affordance or a connection, and whose types
    are not disjoint with the target."""
    name = kb.name(root_id)
    tname = kb.name(target_cls.id)
    st = kb.store
    if not st.objects(root_id, kb.RDF_TYPE) and not any(True for _ in st.match(root_id, None, None)):
        raise UnknownTermError(kb.text(root_id), "root individual",
                               hint="name an existing (partial) assemblage, or leave --root out")
    if r.is_instance(root_id, target_cls):
        return
    tb = kb.tbox
    for a, b in tb.disjoint_pairs:
        for x, y in ((a, b), (b, a)):
            if tb.is_subclass(target_cls, x) and r.is_instance(root_id, y):
                raise PlanningError(f"--root {name} cannot become a {tname}: it is an instance of {expr_str(kb, y)}, "
                                    f"which is disjoint with {expr_str(kb, x)}; name an assemblage")
    if not model.is_assemblage(root_id) and model.is_assemblage_class(target_cls):
        kinds = [kb.name(t.id) for t in r.most_specific_types(root_id) if type(t) is Named]
        raise PlanningError(f"--root {name} is not an assemblage ({', '.join(kinds) or 'untyped'}), so it cannot "
                            f"become a {tname}; name an existing (partial) assemblage, or leave --root out")
    if not r.specializable(root_id, target_cls):
        kinds = [kb.name(t.id) for t in r.most_specific_types(root_id) if type(t) is Named]
        raise PlanningError(f"--root {name} ({', '.join(kinds) or 'untyped'}) cannot be specialised to {tname}: "
                            f"{tname} is not a sub-class of its type; name an assemblage of a super-class of {tname}")


def _assemblage_over_existing_connection(kb: KnowledgeBase, r, model, target_cls, t0, strat):
    """The parts may already be connected without an assemblage saying so (a part sitting on its
    holder in the initial scene): if an established connection that no assemblage uses makes a new
    instance of the target fully specified, record that assemblage instead of planning a second
    connection over affordances that are already consumed."""
    ranges = [x for x in r.range_on_class(target_cls, model.uses) if x != kb.tbox.THING]
    if not ranges:
        return None
    cands = []
    for c in r.instances_of(ranges[0]):
        if not model.assemblages_using(c) and model.consumed(c) and all(r.is_instance(c, x) for x in ranges):
            cands.append(c)
    for c in cands:
        ok = False
        try:
            with kb.store.transaction() as ch:
                a, _ = fresh_individual(kb, target_cls.id)
                kb.store.add(a, kb.RDF_TYPE, target_cls.id)
                kb.store.add(a, model.uses, c)
                ok = model.specified(a)
                if not ok:
                    raise _Undo()
        except _Undo:
            continue
        if ok:
            est = kb.terms.iri(model.v.assemblageEstablished)
            with kb.store.transaction():
                kb.store.add(a, est, kb.terms.literal("true", XSD_BOOLEAN))
            step = Step(1, f"recognize {kb.name(a)} −usesConnection→ {kb.name(c)} (already connected)",
                        ItemKind.INTEGRATE, a, model.uses, c, "the parts are already connected", Outcome.STEP,
                        tuple(x.triple for x in ch), ())
            return Plan(kb=kb, target=target_cls.id, root=a, strategy=strat.name, status=PlanStatus.REUSED,
                        steps=[step], created=[a], model=model, timing={"plan_s": time.perf_counter() - t0})
    return None


class _Undo(Exception):
    pass


def _explain_incomplete(kb: KnowledgeBase, r, model, planner, root, step_limit: bool = False,
                        max_steps: int = 0) -> list[Unsatisfied]:
    out: list[Unsatisfied] = []
    todo, seen = [root], set()
    while todo:
        a = todo.pop(0)
        if a in seen:
            continue
        seen.add(a)
        pairs = model.unsatisfied(a) if model.is_assemblage(a) else \
            [(a, res) for res in r.unsatisfied_restrictions(a)]
        for x, res in pairs:
            ups = r.up_to(x, res)
            if res == model.two_parts and res not in r.unsatisfied_restrictions(x):
                c = model.connection(x)
                reason = (f"its connection {kb.name(c)} consumes affordances of fewer than two distinct parts, "
                          "so no action can establish it (plan a concrete assemblage class whose connection "
                          "names the affordances it consumes)")
            elif step_limit:
                reason = (f"the step limit was reached ({max_steps} steps) with {len(planner.agenda)} agenda "
                          "item(s) left; raise --max-steps")
            elif not ups:
                reason = ("no individual can satisfy it from this state (not specializable: "
                          "the required parts or affordances do not exist or are taken)")
            else:
                items = [planner.wrap(e, (x, res), 0) for e in ups]
                if not any(planner.in_focus(it) for it in items):
                    reason = (f"out of the focus of strategy {planner.strategy.name}: "
                              + "; ".join(it.describe(kb) for it in items[:3]))
                elif planner.gave_up:
                    gi = planner.gave_up_item
                    mine = gi is not None and (gi.subject == x or gi.cause == (x, res)
                                               or any(it.key()[:3] == gi.key()[:3] for it in items))
                    reason = planner.gave_up if mine else (
                        "not reached: planning stopped when another requirement was given up "
                        f"({gi.describe(kb) if gi is not None else planner.gave_up})")
                else:
                    reason = ("the agenda ran empty without a value for it: no existing individual fits "
                              + "; ".join(it.describe(kb) for it in items[:3]))
            out.append(Unsatisfied(x, res, reason))
        todo.extend(model.required(a) if model.is_assemblage(a) else ())
    if not out and planner.gave_up:
        out.append(Unsatisfied(root, Named(kb.tbox.THING_ID), planner.gave_up))
    if not out and step_limit:
        out.append(Unsatisfied(root, Named(kb.tbox.THING_ID),
                               f"the step limit was reached ({max_steps} steps); raise --max-steps"))
    return out
