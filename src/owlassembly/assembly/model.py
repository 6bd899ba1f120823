"""Assembly-specific reasoning over the belief state (paper §3, §4.3; reference §2.9, §3.1):
parts and connections of assemblages, sub-assemblages, fully-specified tests, established
connections, fixtures and blocked affordances."""

from __future__ import annotations

from collections.abc import Set as AbstractSet
from typing import TYPE_CHECKING

from ..classexpr import And, Card, Named, Some, inv
from ..reasoning.core import Reasoner
from .vocabulary import AssemblyVocabulary, detect

if TYPE_CHECKING:
    from ..kb import KnowledgeBase


class AssemblyModel:
    def __init__(self, kb: KnowledgeBase, reasoner: Reasoner | None = None, vocabulary: AssemblyVocabulary | None = None) -> None:
        self.kb = kb
        self.r = reasoner or Reasoner(kb)
        self.v = vocabulary or detect(kb)
        t = kb.terms.iri
        v = self.v
        self.ASSEMBLAGE = Named(t(v.Assemblage))
        self.CONNECTION = Named(t(v.AssemblyConnection))
        self.FIXED = Named(t(v.FixedPart))
        self.GRASP_AFF = Named(t(v.GraspingAffordance))
        self.hasAffordance = t(v.hasAffordance)
        self.needs = t(v.needsAffordance)
        self.consumes = t(v.consumesAffordance)
        self.blocks = t(v.blocksAffordance)
        self.uses = t(v.usesConnection)
        self.hasPart = t(v.hasPart)
        self.links = t(v.linksAssemblage)
        self.linkedBy = t(v.linkedByAssemblage)
        self.established_p = t(v.assemblageEstablished)
        self.graspAt = t(v.graspAt)
        self._relevant = {self.hasPart, self.uses, self.needs, self.consumes, self.links, self.linkedBy}
        self.r.no_new_value = self.affordance_taken
        self._reach_cache: dict = {}
        self._edges: dict = {}
        self._memo_version = -1
        self._memos: dict = {}
        self._reach_version = -1

    def affordance_taken(self, s: int, p: int) -> bool:
        """May s take no further value of p, whatever the cardinalities say? The reasoner asks this
        before it lets a value be added (decomposed or integrated). An affordance that a
        connection consumes is taken: no other connection can need it (consumesAffordance ⊑
        blocksAffordance, which is inverse-functional). And hasAffordance is never planned."""
        tb = self.kb.tbox
        base = p if p >= 0 else inv(p)
        if tb.is_subproperty(base, self.hasAffordance):
            # what a part affords is fixed by what it is: a part never gets another part's
            # affordance, and an affordance never changes its part
            return True
        if p < 0 and tb.is_subproperty(base, self.uses):
            # each assemblage establishes its own connection: a connection already used by an
            # assemblage is not used by another one
            return bool(self.r.values(s, p))
        if p >= 0 or not tb.is_subproperty(base, self.needs):
            return False
        return bool(self.r.values(s, inv(self.consumes)))

    # ------------------------------------------------------------------ structure
    def connection(self, a: int) -> int | None:
        vs = self.r.values(a, self.uses)
        return vs[0] if vs else None

    def assemblages_using(self, c: int) -> tuple[int, ...]:
        return self.r.values(c, inv(self.uses))

    def part_of_affordance(self, aff: int) -> int | None:
        ps = self.r.values(aff, inv(self.hasAffordance))
        return ps[0] if ps else None

    def consumed(self, c: int) -> tuple[int, ...]:
        return self.r.asserted_values(c, self.consumes)

    def connection_parts(self, c: int) -> list[int]:
        """Parts of connection c: those with an affordance c consumes (reference §3.1)."""
        out: dict[int, None] = {}
        for aff in self.consumed(c):
            p = self.part_of_affordance(aff)
            if p is not None:
                out[p] = None
        return list(out)

    def parts(self, a: int) -> list[int]:
        c = self.connection(a)
        return self.connection_parts(c) if c is not None else []

    def all_parts(self, a: int) -> list[int]:
        """Parts contained in an assemblage, directly or through its sub-assemblages."""
        out: dict[int, None] = {}
        todo, seen = [a], set()
        while todo:
            x = todo.pop(0)
            if x in seen:
                continue
            seen.add(x)
            out.update(dict.fromkeys(self.parts(x)))
            todo.extend(self.subassemblages(x))
        return list(out)

    def is_assemblage(self, x: int) -> bool:
        return self.r.is_instance(x, self.ASSEMBLAGE)

    def is_assemblage_class(self, cls) -> bool:
        return self.kb.tbox.is_subclass(cls, self.ASSEMBLAGE)

    def assemblages(self) -> list[int]:
        return [x for x in self.r.instances_of(self.ASSEMBLAGE)]

    def established(self, a: int) -> bool:
        for o in self.kb.store.objects(a, self.established_p):
            lit = self.kb.literal(o)
            if lit is not None and lit.python_value() is True:
                return True
        return False

    def connection_established(self, c: int) -> bool:
        """Used by an established assemblage, or by no assemblage at all (reference §3.1)."""
        users = self.assemblages_using(c)
        return not users or any(self.established(a) for a in users)

    # ------------------------------------------------------------------ §2.9 sub-assemblages
    def _child_classes(self, a: int) -> list:
        out = []
        for t in self.r.types(a):
            for res in self.kb.tbox.restrictions(t):
                if (type(res) is Card and res.prop == self.uses) or (type(res) is Some and res.prop == self.uses):
                    f = res.filler
                    members = f.members if type(f) is And else (f,)
                    for m in members:
                        if type(m) is Some and m.prop == self.links:
                            out.append(m.filler)
        return out

    def subassemblages(self, a: int) -> list[int]:
        """b is a sub-assemblage of a: a's usesConnection restriction asks for ``linksAssemblage
        some T`` with b an instance of T, and they share a part through consumed affordances — or
        a's connection links b (``linksAssemblage``, through the affordances it needs): whatever
        satisfies a's restriction must be specified for a to be (a sub-assemblage whose connection
        only needs, and consumes nothing, is not finished)."""
        c = self.connection(a)
        if c is None:
            return []
        kinds = self._child_classes(a)
        if not kinds:
            return []
        out: dict[int, None] = {}
        of_kind = self.r.instance_of_any(kinds)
        for part in self.connection_parts(c):
            for aff in self.r.values(part, self.hasAffordance):
                for c2 in self.r.values(aff, inv(self.consumes)):
                    if c2 == c:
                        continue
                    for b in self.assemblages_using(c2):
                        if b != a and of_kind(b):
                            out[b] = None
        for b in self.r.values(c, self.links):
            if b != a and b not in out and of_kind(b) and self.is_assemblage(b):
                out[b] = None
        return list(out)

    # ------------------------------------------------------------------ completeness
    def _relevant_prop(self, p: int) -> bool:
        base = p if p >= 0 else inv(p)
        return any(self.kb.tbox.is_subproperty(base, q) for q in self._relevant)

    def unsatisfied(self, a: int) -> list[tuple[int, object]]:
        """(individual, restriction) pairs that keep assemblage a from being specified."""
        out = []
        c = self.connection(a)
        for x in [a] + ([c] if c is not None else []):
            for res in self.r.unsatisfied_restrictions(x):
                if self._relevant_prop(res.prop):
                    out.append((x, res))
        if c is not None and len(self.connection_parts(c)) < 2 and not any(x == c for x, _ in out):
            # a connection joins parts: one that consumes no affordance of two distinct parts
            # (an abstract assemblage class planned through plain needsAffordance) builds nothing
            out.append((a, self.two_parts))
        return out

    @property
    def two_parts(self) -> Card:
        """The structural requirement that every assemblage's connection joins two parts."""
        return Card(self.hasPart, 2, None, Named(self.kb.tbox.THING_ID))

    def underspecified(self, a: int) -> bool:
        return bool(self.unsatisfied(a))

    def _memo(self, name: str) -> dict:
        """A cache of results that hold for the current belief state (cleared when it changes)."""
        version = self.kb.store.version
        if self._memo_version != version:
            self._memo_version, self._memos = version, {}
        return self._memos.setdefault(name, {})

    def required(self, a: int) -> list[int]:
        """Assemblages that a requires directly: its sub-assemblages, and the assemblages its
        ``linkedByAssemblage`` / ``linksAssemblage`` restrictions ask for (a finished plane body is
        linked by the assemblage that fixes its rear wing)."""
        memo = self._memo("required")
        got = memo.get(a)
        if got is None:
            got = memo[a] = self._required(a)
        return list(got)

    def _required(self, a: int) -> tuple[int, ...]:
        out: dict[int, None] = dict.fromkeys(self.subassemblages(a))
        tb = self.kb.tbox
        for t in self.r.types(a):
            for res in tb.restrictions(t):
                if type(res) not in (Card, Some) or res.prop < 0:
                    continue
                if not (tb.is_subproperty(res.prop, self.linkedBy) or tb.is_subproperty(res.prop, self.links)):
                    continue
                if type(res) is Card and res.min == 0:
                    continue
                for b in self.r.values(a, res.prop):
                    if b != a and self.r.is_instance(b, res.filler) and self.is_assemblage(b):
                        out[b] = None
        return tuple(b for b in out if b != a)

    def closure(self, a: int) -> list[int]:
        """a and every assemblage it requires, recursively (iteratively: any depth)."""
        out: dict[int, None] = {}
        todo = [a]
        while todo:
            x = todo.pop()
            if x in out:
                continue
            out[x] = None
            todo.extend(b for b in reversed(self.required(x)) if b not in out)
        return list(out)

    def specified(self, a: int) -> bool:
        """a and every assemblage it requires (sub-assemblages and linked assemblages, recursively)
        satisfy their part, connection and link restrictions.

        The answer is kept for every assemblage the walk reaches (per belief state), so asking it
        of each of N nested assemblages costs O(N), not one walk of a's whole closure each (the
        plan's JSON and the executive ask it of every assemblage). The walk is Tarjan's, without
        recursion: assemblages that require each other (a cycle) share one answer."""
        memo = self._memo("specified")
        got = memo.get(a)
        if got is not None:
            return got
        under_memo = self._memo("underspecified")

        def fine(b: int) -> bool:
            u = under_memo.get(b)
            if u is None:
                u = under_memo[b] = self.underspecified(b)
            return not u

        index = {a: 0}
        low = {a: 0}
        ok = {a: fine(a)}  # b and what b requires outside its cycle are specified, as far as seen
        stack, on_stack = [a], {a}
        work = [(a, iter(self.required(a)))]
        while work:
            v, succ = work[-1]
            for w in succ:
                done = memo.get(w)
                if done is not None:
                    if not done:
                        ok[v] = False
                elif w not in index:
                    index[w] = low[w] = len(index)
                    ok[w] = fine(w)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(self.required(w))))
                    break
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                parent = work[-1][0] if work else None
                if low[v] == index[v]:  # v roots a cycle (or stands alone): settle it
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    val = all(ok[w] for w in comp)
                    for w in comp:
                        memo[w] = val
                    if parent is not None and not val:
                        ok[parent] = False
                elif parent is not None:  # v is in its parent's cycle: settled with it
                    low[parent] = min(low[parent], low[v])
        return memo[a]

    # ------------------------------------------------------------------ parts of the same type
    def distinct_part_filter(self, conn: int, prop: int, aff: int) -> bool:
        """May connection ``conn`` take affordance ``aff``? Not when aff's part already contributes to
        the connection while the assemblage still needs another, distinct part of that type
        (``hasPart exactly 2 Block``): two parts of the same type are told apart by the affordance
        each contributes, which lifts the limitation of paper §2.2."""
        if prop < 0:
            return True
        owner = self.part_of_affordance(aff)
        if owner is None:
            return True
        current = self.connection_parts(conn)
        if owner not in current:
            return not self._joint_cycle(conn, owner, aff, current)
        for a in self.assemblages_using(conn):
            for t in self.r.types(a):
                for res in self.kb.tbox.restrictions(t):
                    if type(res) is not Card or res.prop != self.hasPart or res.min < 2:
                        continue
                    if not self.r.is_instance(owner, res.filler):
                        continue
                    have = sum(1 for p in current if self.r.is_instance(p, res.filler))
                    if have < res.min:
                        return False
        return True

    def _roles(self, c: int, part: int) -> set:
        """The affordance types through which ``part`` takes part in connection c."""
        return {t for aff in self.consumed(c) if self.part_of_affordance(aff) == part
                for t in self.r.most_specific_types(aff)}

    def joined_alike(self, conn: int, prop: int, aff: int) -> bool:
        """Is the part of ``aff`` already joined by another joint of ``conn``'s kind (then it is
        tried last: a fresh block goes under the stack before a block of the stack is checked
        for a joint cycle)?"""
        if prop < 0:
            return False
        owner = self.part_of_affordance(aff)
        if owner is None or owner in self.connection_parts(conn):
            return False
        return self._joined_by_kind(owner, set(self.r.most_specific_types(conn)), conn)

    def _joined_by_kind(self, part: int, kinds: AbstractSet[int], conn: int) -> bool:
        """Is ``part`` joined by a connection other than ``conn`` of one of these kinds?"""
        return any(kinds & set(self.r.most_specific_types(c2))
                   for pa in self.r.values(part, self.hasAffordance)
                   for c2 in self.r.values(pa, inv(self.consumes)) if c2 != conn)

    def _edge(self, roles: dict) -> tuple[int, int] | None:
        """A two-part joint as a directed edge: from the part whose affordance type comes first
        (by IRI) to the other one — block on block is "upper → lower" for every joint of the kind."""
        if len(roles) != 2:
            return None
        (p, tp), (q, tq) = roles.items()
        kp = min((self.kb.text(t.id) for t in tp if type(t) is Named), default="")
        kq = min((self.kb.text(t.id) for t in tq if type(t) is Named), default="")
        if kp == kq:
            return None
        return (p, q) if kp < kq else (q, p)

    def _joint_cycle(self, conn: int, owner: int, aff: int, current: list[int]) -> bool:
        """Would ``owner`` joining ``conn`` through ``aff`` close a cycle of joints of the same
        kind — block A on B, B on C and C on A — which no robot can build?"""
        kinds = frozenset(self.r.most_specific_types(conn))
        roles = {q: self._roles(conn, q) for q in current}
        roles.setdefault(owner, set()).update(self.r.most_specific_types(aff))
        e = self._edge(roles)
        if e is None:
            return False
        tail, head = e
        if not self._joined_by_kind(owner, kinds, conn):
            return False  # the part has no joint of this kind yet: it cannot close a cycle
        # a cycle needs a path head → … → tail; search from the part already in the connection
        # (the same for every candidate of one choice, so the search is done once per state)
        if owner == head:
            return head in self._reach(tail, kinds, forward=False)
        return tail in self._reach(head, kinds, forward=True)

    def _edge_of(self, c: int) -> tuple[int, int] | None:
        """:meth:`_edge` of connection c, remembered for as long as c consumes the same affordances."""
        consumed = self.consumed(c)
        hit = self._edges.get(c)
        if hit is not None and hit[0] == consumed:
            return hit[1]
        e = self._edge({q: self._roles(c, q) for q in self.connection_parts(c)})
        self._edges[c] = (consumed, e)
        return e

    def _reach(self, start: int, kinds: frozenset, forward: bool) -> frozenset:
        """Parts reachable from ``start`` along (forward) or against (backward) the edges of the
        joints of these kinds, in the current belief state."""
        version = self.kb.store.version
        if self._reach_version != version:
            self._reach_cache, self._reach_version = {}, version
        key = (start, kinds, forward)
        r = self._reach_cache.get(key)
        if r is not None:
            return r
        seen, todo = {start}, [start]
        while todo:
            x = todo.pop()
            for xa in self.r.values(x, self.hasAffordance):
                for c2 in self.r.values(xa, inv(self.consumes)):
                    if not kinds & set(self.r.most_specific_types(c2)):
                        continue
                    e2 = self._edge_of(c2)
                    if e2 is None:
                        continue
                    a, b = e2 if forward else (e2[1], e2[0])
                    if a == x and b not in seen:
                        seen.add(b)
                        todo.append(b)
        r = self._reach_cache[key] = frozenset(seen - {start})
        return r

    def preferred_affordances(self, conn: int, prop: int) -> list[int]:
        """Affordances to try first when connection ``conn`` needs one: those of the parts already
        in the sub-assemblages of the assemblage using it. A bolt that fixes the third leg goes
        through the hole of the leg that sits in the third socket, not through any free hole."""
        if prop < 0 or not self.kb.tbox.is_subproperty(prop, self.needs):
            return []
        out: dict[int, None] = {}
        for a in self.assemblages_using(conn):
            for b in self.subassemblages(a):
                for part in self.parts(b):
                    out.update(dict.fromkeys(self.r.values(part, self.hasAffordance)))
        return list(out)

    # ------------------------------------------------------------------ fixtures
    def is_fixed_part(self, p: int) -> bool:
        return self.r.is_instance(p, self.FIXED)
