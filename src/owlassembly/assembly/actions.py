"""Action designators (paper §6): connect two parts with a connection, with the mobile part chosen
by the paper's four prioritized criteria and a grasp that no connection blocks.

Designators are produced bottom-up: an assemblage gets its action once it is fully specified and
all its sub-assemblages have theirs. Each designator is computed against the belief state *as it
will be* when the earlier actions have been executed (their assemblages count as established), not
against a stale batch (reference §6.3 #12).
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..classexpr import Card, Named, inv
from ..errors import PlanningError
from .model import AssemblyModel

if TYPE_CHECKING:
    from ..kb import KnowledgeBase


@dataclass(frozen=True)
class Grasp:
    """Grasp ``part`` through ``affordance`` (on ``part`` itself or on ``via`` connected to it)."""

    part: int
    affordance: int
    specification: int | None
    via: int | None = None


@dataclass(frozen=True)
class MobileChoice:
    part: int
    key: tuple            # (not graspable, not blocked by fixture, attached to fixture, #connected, IRI)
    reasons: tuple[str, ...]


@dataclass(frozen=True)
class AssembleAction:
    """``AssembleTwoParts``: move ``mobile`` into ``fixed`` parts with ``connection``."""

    index: int
    assemblage: int
    assemblage_type: int
    connection: int
    connection_type: int
    mobile: int
    mobile_type: int
    fixed: tuple[int, ...]
    fixed_types: tuple[int, ...]
    grasp: Grasp | None
    reference: int | None
    transform: tuple[tuple[float, ...], tuple[float, ...]] | None
    release_from_fixtures: tuple[tuple[int, int], ...]   # (connection, fixture) to undo before moving
    take_out: tuple[tuple[int, int], ...] = ()            # (holder connection, affordance) detached by the plan
    choice: MobileChoice | None = field(default=None, compare=False)

    def designator(self, kb: KnowledgeBase) -> str:
        """The designator in the paper's Figure 6 notation."""
        def obj(t, x):
            return f"[an, object, [type: '{kb.name(t)}'], [name: '{kb.name(x)}']]"
        parts = ["[type: 'AssembleTwoParts']", f"[part: {obj(self.mobile_type, self.mobile)}]"]
        parts += [f"[with-part: {obj(t, x)}]" for x, t in zip(self.fixed, self.fixed_types, strict=True)]
        parts.append(f"[with-connection: [a, thing, [type: '{kb.name(self.connection_type)}'], "
                     f"[name: '{kb.name(self.connection)}']]]")
        return "[an, action, " + ", ".join(parts) + "]"

    def grasp_designator(self, kb: KnowledgeBase) -> str | None:
        """The grasp action that precedes the connection (paper §6, *Grasping Something*): the grasp
        becomes a connection that blocks its grasping affordance until the part is released."""
        g = self.grasp
        if g is None:
            return None
        holder = g.via if g.via is not None else g.part
        parts = ["[type: 'Grasping']",
                 f"[object: [an, object, [type: '{kb.name(self.mobile_type)}'], [name: '{kb.name(self.mobile)}']]]",
                 f"[grasp-affordance: [a, thing, [name: '{kb.name(g.affordance)}'], [on: '{kb.name(holder)}']]]"]
        if g.specification is not None:
            parts.append(f"[grasp-specification: '{kb.name(g.specification)}']")
        return "[an, action, " + ", ".join(parts) + "]"

    def summary(self, kb: KnowledgeBase) -> str:
        s = (f"{self.index}. AssembleTwoParts {kb.name(self.mobile)} into "
             f"{', '.join(kb.name(x) for x in self.fixed)} with {kb.name(self.connection_type)}"
             f" ({kb.name(self.assemblage)})")
        if self.grasp:
            g = self.grasp
            s += f"; grasp {kb.name(g.affordance)}"
            if g.via is not None:
                s += f" of {kb.name(g.via)}"
        for c, f in self.release_from_fixtures:
            s += f"; first release from {kb.name(f)} ({kb.name(c)})"
        for c, _a in self.take_out:
            s += f"; take out of {kb.name(c)}"
        return s

    def to_json(self, kb: KnowledgeBase) -> dict:
        g = self.grasp
        return {
            "index": self.index, "type": "AssembleTwoParts", "assemblage": kb.text(self.assemblage),
            "assemblage_type": kb.text(self.assemblage_type),
            "connection": kb.text(self.connection), "connection_type": kb.text(self.connection_type),
            "part": kb.text(self.mobile), "part_type": kb.text(self.mobile_type),
            "with_parts": [kb.text(x) for x in self.fixed],
            "grasp": None if g is None else {
                "part": kb.text(g.part), "affordance": kb.text(g.affordance),
                "specification": kb.text(g.specification) if g.specification is not None else None,
                "via": kb.text(g.via) if g.via is not None else None},
            "reference_part": kb.text(self.reference) if self.reference is not None else None,
            "transform": None if self.transform is None else
            {"translation": list(self.transform[0]), "quaternion_xyzw": list(self.transform[1])},
            "release_from_fixtures": [{"connection": kb.text(c), "fixture": kb.text(f)}
                                      for c, f in self.release_from_fixtures],
            "take_out_of_holder": [{"connection": kb.text(c), "affordance": kb.text(a)} for c, a in self.take_out],
            "mobile_choice": None if self.choice is None else list(self.choice.reasons),
            "designator": self.designator(kb),
            "grasp_designator": self.grasp_designator(kb),
        }


@dataclass
class _Group:
    """A rigid group of movable parts and the (connection, fixture) pairs that hold it."""

    members: list[int]
    links: dict[tuple[int, int], None]


class _Groups:
    """The rigid groups of one belief state and one set of simulated actions, found part by part
    (a walk of the established connections, as :meth:`ActionPlanner.linked_parts` does) and
    merged when an assemblage is added to the simulated set."""

    def __init__(self, ap: ActionPlanner, version: tuple, source: set[int]) -> None:
        self.ap = ap
        self.version = version
        self.source = source
        self.seen = set(source)
        self.by_part: dict[int, _Group] = {}

    def of(self, part: int) -> _Group:
        g = self.by_part.get(part)
        if g is None:
            g = self.ap._walk_group(part)
            for p in g.members:
                self.by_part[p] = g
        return g

    def grow(self, added: list[int]) -> None:
        """The assemblages ``added`` are established now: their connections join groups."""
        m = self.ap.m
        self.seen.update(added)
        for a in added:
            for c in m.r.values(a, m.uses):
                parts = m.connection_parts(c)
                movable = [p for p in parts if not m.is_fixed_part(p)]
                if any(p not in self.by_part for p in movable):
                    # a group not looked at yet: forget the ones it joins, walk them again when asked
                    for p in movable:
                        old = self.by_part.get(p)
                        if old is not None:
                            for q in old.members:
                                self.by_part.pop(q, None)
                    continue
                groups = list({id(self.by_part[p]): self.by_part[p] for p in movable}.values())
                if not groups:
                    continue
                big = max(groups, key=lambda g: len(g.members))
                for g in groups:
                    if g is big:
                        continue
                    big.members.extend(g.members)
                    big.links.update(g.links)
                    for q in g.members:
                        self.by_part[q] = big
                for q in parts:
                    if m.is_fixed_part(q):
                        big.links[(c, q)] = None


class ActionPlanner:
    """Derives action designators from a belief state. ``established`` holds the assemblages whose
    actions are (to be) executed before the next one; nothing is written to the knowledge base."""

    def __init__(self, model: AssemblyModel) -> None:
        self.m = model
        self.kb = model.kb
        self.r = model.r
        self.established: set[int] = set()
        self._linked_state: tuple = ()
        self._linked: dict = {}
        self._groups: _Groups | None = None
        v = model.v
        t = self.kb.terms.iri
        self.usesTransform = t(v.usesTransform)
        self.relativeTo = t(v.relativeTo)
        self.translation = t(v.translation)
        self.quaternion = t(v.quaternion)

    # -------------------------------------------------------------- state (with pending actions)
    def conn_established(self, c: int) -> bool:
        users = self.m.assemblages_using(c)
        return not users or any(self.m.established(a) or a in self.established for a in users)

    def established_connections_of(self, part: int) -> list[int]:
        out: dict[int, None] = {}
        for aff in self.r.values(part, self.m.hasAffordance):
            for c in self.r.values(aff, inv(self.m.consumes)):
                if self.conn_established(c):
                    out[c] = None
        return list(out)

    def _state(self) -> tuple:
        """What the established connections depend on: the beliefs and the actions simulated."""
        return (self.kb.store.version, len(self.established))

    def linked_parts(self, part: int) -> list[int]:
        """Parts rigidly connected to part through established connections (not through fixtures)."""
        state = self._state()
        if self._linked_state != state:
            self._linked_state, self._linked = state, {}
        got = self._linked.get(part)
        if got is None:
            got = self._linked[part] = self._linked_parts(part)
        return list(got)

    def _linked_parts(self, part: int) -> tuple[int, ...]:
        out, todo = {part: None}, [part]
        while todo:
            p = todo.pop(0)
            if self.m.is_fixed_part(p) and p != part:
                continue
            for c in self.established_connections_of(p):
                for q in self.m.connection_parts(c):
                    if q not in out:
                        out[q] = None
                        todo.append(q)
        return tuple(p for p in out if not self.m.is_fixed_part(p))

    def group(self, part: int) -> _Group:
        """The rigid group of a movable part: the parts :meth:`linked_parts` finds (in another
        order) and the (connection, fixture) pairs that hold it. Kept from one query to the next
        while only :attr:`established` grows: an assemblage added to it merges the groups its
        connection joins, so designating the N actions of a product costs O(N log N), not a walk of
        the growing group per action (issue 19: what follows planning grew with N²)."""
        if self.m.is_fixed_part(part):
            return self._walk_group(part)  # a fixture's walk is not a group: not kept
        return self._current_groups().of(part)

    def _current_groups(self) -> _Groups:
        st = self.kb.store
        g = self._groups
        est = self.established
        if g is None or g.version != (st.version, st.epoch) or g.source is not est or not g.seen <= est:
            g = self._groups = _Groups(self, (st.version, st.epoch), est)
        elif len(g.seen) != len(est):
            g.grow(sorted(est - g.seen, key=self.kb.text))
        return g

    def _walk_group(self, part: int) -> _Group:
        return _Group(list(self.linked_parts(part)), dict.fromkeys(self._fixture_links_walk(part)))

    def _fixture_links_walk(self, part: int) -> list[tuple[int, int]]:
        out: dict[tuple[int, int], None] = {}
        for p in self.linked_parts(part):
            for c in self.established_connections_of(p):
                for q in self.m.connection_parts(c):
                    if self.m.is_fixed_part(q):
                        out[(c, q)] = None
        return list(out)

    def fixture_links(self, part: int) -> list[tuple[int, int]]:
        """(connection, fixture) pairs attaching part's rigid group to fixtures, by the
        connection's and the fixture's IRI."""
        text = self.kb.text
        return sorted(self.group(part).links, key=lambda cq: (text(cq[0]), text(cq[1])))

    def blocked(self, aff: int, except_conn: int | None = None) -> bool:
        return any(c != except_conn and self.conn_established(c) for c in self.r.values(aff, inv(self.m.blocks)))

    # -------------------------------------------------------------- grasps
    def possible_grasps(self, part: int, target_conn: int) -> list[Grasp]:
        """Unblocked grasping affordances of the part or of a part connected to it that the target
        connection does not consume (reference §3.1 assemblage_possible_grasp), the part's own
        first, then those with a grasp specification, then by the affordance's IRI."""
        consumed = set(self.m.consumed(target_conn))
        out: list[Grasp] = []
        for p in self.group(part).members:
            self._grasps_on(part, p, consumed, out)
        out.sort(key=self._grasp_key)
        return out

    def best_grasp(self, part: int, target_conn: int) -> Grasp | None:
        """The first of :meth:`possible_grasps`, looking at the rest of the rigid group only when
        the part itself offers no usable grasp (its own come first)."""
        own: list[Grasp] = []
        self._grasps_on(part, part, set(self.m.consumed(target_conn)), own)
        if own:
            return min(own, key=self._grasp_key)
        every = self.possible_grasps(part, target_conn)
        return every[0] if every else None

    def _grasp_key(self, g: Grasp) -> tuple:
        return (g.via is not None, g.specification is None, self.kb.text(g.affordance))

    def _grasps_on(self, part: int, p: int, consumed: set[int], out: list[Grasp]) -> None:
        for aff in self.r.values(p, self.m.hasAffordance):
            if not self.r.is_instance(aff, self.m.GRASP_AFF) or aff in consumed or self.blocked(aff):
                continue
            specs = self.r.values(aff, self.m.graspAt)
            out.append(Grasp(part, aff, specs[0] if specs else None, None if p == part else p))

    # -------------------------------------------------------------- the four criteria
    def choose_mobile(self, a: int, c: int, parts: list[int]) -> MobileChoice:
        consumed = set(self.m.consumed(c))
        cands = []
        for p in parts:
            if self.m.is_fixed_part(p):
                continue
            best = self.best_grasp(p, c)
            my_affs = [x for x in self.r.values(p, self.m.hasAffordance) if x in consumed]
            fixture_blocked = any(
                any(self.conn_established(bc) and any(self.m.is_fixed_part(q) for q in self.m.connection_parts(bc))
                    for bc in self.r.values(x, inv(self.m.blocks)) if bc != c)
                for x in my_affs)
            grp = self.group(p)
            attached = bool(grp.links)
            ncon = len(grp.members) - 1
            key = (0 if best else 1, 0 if fixture_blocked else 1, 1 if attached else 0, ncon, self.kb.text(p))
            reasons = (
                "graspable" + (" (via a connected part)" if best and best.via is not None else "")
                if best else "no unblocked grasp",
                "its assembly affordance is blocked by a fixture" if fixture_blocked else "affordance not held by a fixture",
                "attached to a fixture" if attached else "not attached to a fixture",
                f"connected to {ncon} other part(s)")
            cands.append(MobileChoice(p, key, reasons))
        if not cands:
            raise PlanningError(f"no movable part in {self.kb.name(a)}: all its parts are fixtures")
        cands.sort(key=lambda x: x.key)
        return cands[0]

    # -------------------------------------------------------------- transform / reference
    def connection_transform(self, c: int, parts: list[int], mobile: int):
        ts = self.r.values(c, self.usesTransform)
        if not ts:
            return None, None
        tr = ts[0]
        ref = None
        for x in self.kb.store.objects(tr, self.relativeTo):
            ref = x
        if ref is None:
            for ty in self.r.types(tr):
                for res in self.kb.tbox.restrictions(ty):
                    if type(res) is Card and res.prop == self.relativeTo and res.filler != self.kb.tbox.THING:
                        refs = [p for p in parts if self.r.is_instance(p, res.filler)]
                        # two parts of the reference type (paper §2.2's limitation): the one that
                        # stays fixed is the reference
                        others = [p for p in refs if p != mobile]
                        ref = next(iter(others or refs), None)
        def floats(p):
            o = self.kb.store.first_object(tr, p)
            lit = self.kb.literal(o) if o is not None else None
            try:
                return tuple(float(x) for x in lit.lexical.split()) if lit else None
            except ValueError:
                return None
        t, q = floats(self.translation), floats(self.quaternion)
        return ref, ((t or (0.0, 0.0, 0.0)), (q or (0.0, 0.0, 0.0, 1.0))) if (t or q) else None

    # -------------------------------------------------------------- designators
    def action_for(self, a: int, index: int, take_out=()) -> AssembleAction:
        c = self.m.connection(a)
        if c is None:
            raise PlanningError(f"{self.kb.name(a)} has no connection yet")
        parts = self.m.connection_parts(c)
        choice = self.choose_mobile(a, c, parts)
        mobile = choice.part
        fixed = tuple(p for p in parts if p != mobile)
        grasp = self.best_grasp(mobile, c)
        ms = lambda x: (self.r.most_specific_types(x) or [self.kb.tbox.THING])[0]
        ident = lambda e: e.id if type(e) is Named else self.kb.tbox.THING_ID
        ref, transform = self.connection_transform(c, parts, mobile)
        return AssembleAction(
            index, a, ident(ms(a)), c, ident(ms(c)), mobile, ident(ms(mobile)), fixed,
            tuple(ident(ms(p)) for p in fixed), grasp, ref, transform,
            tuple(self.fixture_links(mobile)), tuple(take_out), choice)


def plan_actions(plan) -> list[AssembleAction]:
    """The action designators for a finished plan, bottom-up in execution order."""
    m: AssemblyModel = plan.model
    kb = plan.kb
    # an assemblage already established (recognised over an existing connection) needs no action
    created = [x for x in plan.created if m.is_assemblage(x) and not m.established(x)]
    if plan.root not in created and m.is_assemblage(plan.root) and not m.established(plan.root):
        created.append(plan.root)
    # when each assemblage got its last fact: the step that completed it
    last: dict[int, int] = {}
    about: dict[int, list[int]] = {}  # an assemblage, or its connection -> the assemblages
    for a in created:
        about.setdefault(a, []).append(a)
        c = m.connection(a)
        if c is not None and c != a:
            about.setdefault(c, []).append(a)
    for st in plan.steps:
        for s, _p, o in st.asserted:
            for a in about.get(s, []) + (about.get(o, []) if o != s else []):
                last[a] = st.index
    retracted = [(s, o, st.index) for st in plan.steps for s, _p, o in st.retracted]
    order: list[int] = []
    pending = sorted((a for a in created if m.specified(a)), key=lambda a: (last.get(a, 0), kb.text(a)))
    # each time, the first pending assemblage (in completion order) with no pending sub-assemblage
    rank = {a: i for i, a in enumerate(pending)}
    waiting = {a: {b for b in m.subassemblages(a) if b in rank and b != a} for a in pending}
    parents: dict[int, list[int]] = {}
    for a, bs in waiting.items():
        for b in bs:
            parents.setdefault(b, []).append(a)
    ready = [rank[a] for a in pending if not waiting[a]]
    heapq.heapify(ready)
    done: set[int] = set()
    while ready:
        a = pending[heapq.heappop(ready)]
        order.append(a)
        done.add(a)
        for up in parents.get(a, ()):
            waiting[up].discard(a)
            if not waiting[up] and up not in done:
                heapq.heappush(ready, rank[up])
    if len(order) < len(pending):  # a cycle in the sub-assemblage relation: keep completion order
        order.extend(a for a in pending if a not in done)
    ap = ActionPlanner(m)
    out = []
    for i, a in enumerate(order, 1):
        parts = m.parts(a)
        affs = {x for p in parts for x in m.r.values(p, m.hasAffordance)}
        take = [(s, o) for s, o, _ in retracted if o in affs]
        act = ap.action_for(a, i, take)
        take = [(s, o) for s, o in take if o in set(m.r.values(act.mobile, m.hasAffordance))]
        out.append(AssembleAction(**{**act.__dict__, "take_out": tuple(take)}))
        ap.established.add(a)
    return out


def designators_json(plan) -> list[dict]:
    return [a.to_json(plan.kb) for a in plan_actions(plan)] if plan.complete or plan.steps else []


def designators_text(plan) -> list[str]:
    return [a.summary(plan.kb) for a in plan_actions(plan)]
