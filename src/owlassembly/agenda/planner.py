"""The consistency-agenda planning loop (paper §5.3; reference §2.5–2.8).

Initialization → selection (sorted insertion, values frozen at insertion) → validity check on
pop → specification (with sibling items) → projection (assert / retract) → update. Each step
is one store transaction; the transaction log says what was asserted and retracted and why.
"""

from __future__ import annotations

import heapq
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from enum import Enum
from itertools import chain as _chain
from typing import TYPE_CHECKING

from .. import nextfree
from ..classexpr import And, Card, Named, OneOf, Or, Some, Value, inv, is_restriction
from ..reasoning.core import Reasoner
from ..reasoning.explain import Classify, Individual, Individuals, Specify
from ..reasoning.notation import expr_str
from .items import Agenda, Desc, Item, ItemKind, is_individual_domain
from .specification import Defer, Pick, Restrict, resolve
from .strategy import CriterionKind, Pattern, Strategy

if TYPE_CHECKING:
    from ..kb import KnowledgeBase


@dataclass(frozen=True)
class PlannerOptions:
    """Fixes of reference defects (reference §6.3), each switchable back to the original."""

    traverse_initial: bool = True     # #1: initial agenda covers parts already linked to the root
    ifp_after_specialization: bool = True  # #3: inverse-functional check on the specialised property
    reuse_existing: bool = True       # #10: an existing, established instance of the target is reused
    traverse_extra: tuple = ()        # further properties followed by the initial traversal (part links)


def fresh_individual(kb, cls_id: int, counter: int = 0) -> tuple[int, int]:
    """A new individual named ``<ClassIRI>_<n>`` with the first n above ``counter`` that is not
    taken (deterministic, unlike the reference's random suffixes); returns (id, n)."""
    base = kb.text(cls_id)
    st = kb.store
    while True:
        counter += 1
        iri = f"{base}_{counter}"
        t = kb.terms.find_iri(iri)
        # free: never seen, or seen but no longer in any triple (a planning attempt rolled back)
        if t is None or not (st.properties_of(t) or any(True for _ in st.incoming(t))):
            return kb.terms.iri(iri), counter




def _cause_key(cause) -> object:
    """Items of one cause share a key (a cause is an (individual, restriction) pair or an item)."""
    return cause if isinstance(cause, tuple) else ("item", cause.serial)


def _reserves(item: Item) -> bool:
    """A decompose item through an inverse property is about to build something around its
    subject (Planner._reserved, Reasoner.reserved)."""
    return item.kind is ItemKind.DECOMPOSE and item.prop < 0


class _Buckets:
    """The open items of one (cause, property) group by their subject's asserted types
    (:meth:`Planner._update_specify`): whether a selected value has room for one more subject is
    the same for every subject of one set of types, so sharing a decision tests each set once
    instead of each of the group's N items (a panel's N holes: a step costs the same whatever N)."""

    __slots__ = ("by_types", "where")

    def __init__(self) -> None:
        self.by_types: dict[tuple, dict[int, Item]] = {}
        self.where: dict[int, tuple] = {}  # serial -> the types it is filed under

    def put(self, item: Item, types: tuple) -> None:
        old = self.where.get(item.serial)
        if old is not None and old != types:
            self.drop(item.serial)
        self.where[item.serial] = types
        self.by_types.setdefault(types, {})[item.serial] = item

    def drop(self, serial: int) -> None:
        types = self.where.pop(serial, None)
        if types is not None:
            bucket = self.by_types[types]
            del bucket[serial]
            if not bucket:
                del self.by_types[types]


class Outcome(Enum):
    STEP = "step"
    NO_VALUE = "no-value"
    RESTRICTED = "restricted"
    DEFERRED = "deferred"


@dataclass(frozen=True)
class Step:
    index: int
    item: str
    kind: ItemKind
    subject: int
    prop: int
    domain: object
    cause: str
    outcome: Outcome
    asserted: tuple
    retracted: tuple
    selection: tuple = ()
    note: str = ""


class Planner:
    def __init__(self, kb: KnowledgeBase, strategy: Strategy, reasoner: Reasoner | None = None,
                 options: PlannerOptions | None = None) -> None:
        self.kb = kb
        self.tb = kb.tbox
        self.r = reasoner or Reasoner(kb)
        self.strategy = strategy
        self.options = options or PlannerOptions()
        self.agenda = Agenda()
        #: a custom selection criterion (values not known to be numbers): orders wrap the vector
        self._custom = any(c.kind is CriterionKind.CUSTOM for c in strategy.selection)
        #: keys of the items on the agenda, with multiplicity (``_present`` in O(1))
        self._keys: Counter = Counter()
        #: subjects of decompose items on the agenda (Reasoner.reserved)
        self._reserved: Counter = Counter()
        self.r.reserved = self._reserved
        #: the items on the agenda by (cause, property) whose domain is still open — not yet an
        #: individual — (sharing a decision, _update_specify), and by subject (siblings)
        self._by_cause: dict = {}
        self._by_subject: dict = {}
        self._seq = 0  # insertion sequence (the second half of an item's order on the agenda)
        #: serial -> the latest version of an item that has been changed (_evolve): an item that
        #: is the cause of others (detach items) is read as it is now, not as it was then
        self._versions: dict[int, Item] = {}
        #: (cause, property) -> its open items by subject types (_Buckets), kept in step with the
        #: belief state as of ``_buckets_at`` (store version, epoch): every step's rdf:type changes
        #: re-file the items of their subjects; any other change to the store drops them all
        self._buckets: dict[tuple, _Buckets] = {}
        self._buckets_at: tuple[int, int] = (-1, -1)
        self.serial = 0
        self.last_subject: int | None = None
        self.failing: set[int] = set()
        self.steps: list[Step] = []
        self.created: list[int] = []
        self.touched: dict[int, None] = {}
        self.gave_up: str | None = None
        self.gave_up_item: Item | None = None
        #: individuals never chosen as values (parts that failed repeatedly, and their affordances)
        self.excluded: set[int] = set()
        #: (value, inverse property) of each integrate step that took a value while the domain hook
        #: value_defer held others back: a choice a later planning attempt may take the other way
        #: (it forbids the value, see Reasoner.forbidden), in step order
        self.deferring_choices: dict[tuple[int, int], None] = {}
        #: domain hook: value_filter(subject, property, candidate) -> bool (e.g. distinct parts)
        self.value_filter: Callable[[int, int, int], bool] | None = None
        #: domain hook: value_preference(subject, property) -> candidates tried first, in order
        #: (the affordances of parts already in the assemblages the subject is linked to)
        self.value_preference: Callable[[int, int], list[int]] | None = None
        #: rank integrate items first (a variant used when the strategy's own order fails)
        self.integrate_first = False
        #: domain hook: value_defer(subject, property, candidate) -> try the candidate last
        self.value_defer: Callable[[int, int, int], bool] | None = None
        #: domain hook: dead_end(item) -> the popped item is a way no plan completes (a
        #: sub-assemblage that cannot be built around the part it chose); the planner forbids the
        #: way for this attempt (Reasoner.forbid) and derives the item's requirement again
        self.dead_end: Callable[[Item], bool] | None = None
        #: (subject, property) of the ways dead_end ruled out, in step order
        self.dead_ends: list[tuple[int, int]] = []
        #: the ways ruled out whose requirement is still unmet, with that requirement: a way is
        #: a dead end for the requirement that chose it, and open again once it is met
        self._dead_open: list[tuple[tuple[int, int], tuple]] = []
        self._new_counter = 0
        self._refreshed_at = -1
        #: (kind, subject, property, domain) of every item performed: a refresh does not make the
        #: same decision again (that would be no progress, e.g. a connection over-consuming)
        self._performed: set = set()
        self._decomposable: dict = {}
        self._expr_text: dict = {}  # (individual, restriction) cause -> its text (see _cause_str)
        self._cands: dict = {}  # (property, domain) -> candidates (see _integrate_candidates)
        self.RDF_TYPE = kb.RDF_TYPE
        self._methods = [(pat, resolve(name)) for pat, name in strategy.perform]

    # ------------------------------------------------------------------ items
    def decomposable(self, p: int) -> bool:
        r = self._decomposable.get(p)
        if r is None:
            r = self._decomposable[p] = any(self.tb.is_subproperty(p, root) for root in self.strategy.decomposable)
        return r

    def _kind_of(self, e) -> ItemKind:
        if type(e) is Classify:
            return ItemKind.CLASSIFY
        if type(e) is Specify:
            return ItemKind.DECOMPOSE if self.decomposable(e.prop) else ItemKind.INTEGRATE
        return ItemKind.DETACH

    def _key_of(self, e, cause) -> tuple:
        """The key :meth:`wrap` would give the item of explanation e (without making it)."""
        kind = self._kind_of(e)
        if kind is ItemKind.CLASSIFY:
            prop, dom = self.RDF_TYPE, e.cls
        elif kind is ItemKind.DETACH:
            prop, dom = e.prop, e.value
        else:
            prop, dom = e.prop, e.domain
        c = cause if isinstance(cause, tuple) else ("item", cause.serial)
        return (kind, e.subject, prop, dom, c)

    def wrap(self, e, cause, depth: int, local: tuple | None = None, inner: tuple | None = None) -> Item:
        self.serial += 1
        if type(e) is Classify:
            return Item(self.serial, ItemKind.CLASSIFY, e.subject, self.RDF_TYPE, e.cls, 1, depth, cause,
                        local=local, inner=inner)
        if type(e) is Specify:
            kind = ItemKind.DECOMPOSE if self.decomposable(e.prop) else ItemKind.INTEGRATE
            return Item(self.serial, kind, e.subject, e.prop, e.domain, e.count, depth, cause, local=local, inner=inner)
        return Item(self.serial, ItemKind.DETACH, e.subject, e.prop, e.value, e.count, depth, cause,
                    local=local, inner=inner)

    def latest(self, item: Item) -> Item:
        """The latest version of an item (it may have changed since ``item`` was taken)."""
        return self._versions.get(item.serial, item)

    def _evolve(self, item: Item, **changes) -> Item:
        """A new version of ``item`` with ``changes``; on the agenda, it takes the old one's place
        (and its place in the indexes)."""
        new = item.evolve(**changes)
        self._versions[new.serial] = new
        if self.agenda.current(item.serial) is not None:
            # on the agenda only the domain and the cardinality change: the indexes keep their
            # order (the cause index drops an item whose domain is decided)
            assert "subject" not in changes and "prop" not in changes, "an item on the agenda keeps its subject and property"
            old_key, new_key = item.key(), new.key()
            if old_key != new_key:
                self._keys[old_key] -= 1
                self._keys[new_key] += 1
            gkey = (_cause_key(item.cause), item.prop)
            group = self._by_cause.get(gkey)
            if group is not None and item.serial in group:
                b = self._buckets.get(gkey)
                if is_individual_domain(new.domain):
                    del group[item.serial]
                    if b is not None:
                        b.drop(item.serial)
                else:
                    group[item.serial] = new
                    if b is not None:
                        b.put(new, b.where[item.serial])
            same = self._by_subject.get(item.subject)
            if same is not None and item.serial in same:
                same[item.serial] = new
            self.agenda.swap(new)
        return new

    def matches(self, item: Item, pat: Pattern, subject: int | None) -> bool:
        r = self.r
        if pat.kinds is not None and item.kind not in pat.kinds:
            return False
        if pat.subject is not None and subject is not None and subject != pat.subject:
            return False
        if subject is not None:
            for c in pat.subject_classes:
                if not r.is_instance(subject, c):
                    return False
        pprop = self.RDF_TYPE if pat.prop is None else pat.prop
        if not self.tb.is_subproperty(item.prop, pprop):
            return False
        if pat.domain is not None:
            d = item.domain
            if type(d) is Individual:
                return r.is_instance(d.id, pat.domain)
            if type(d) is Individuals:
                return all(r.is_instance(i, pat.domain) for i in d.ids)
            return r.specializable(pat.domain, d)
        return True

    def in_focus(self, item: Item) -> bool:
        focus = self.strategy.focus
        if not focus:
            return True
        if any(self.matches(item, p, item.subject) for p in focus):
            return True
        if item.prop < 0:
            for t in self.r.most_specific_types(item.subject):
                probe = Item(0, item.kind, item.subject, inv(item.prop), t, 1, 0, None)
                if any(self.matches(probe, p, None) for p in focus):
                    return True
        return False

    def vector(self, item: Item) -> tuple:
        out: list = []
        for c in self.strategy.selection:
            if c.kind is CriterionKind.INHIBITION:
                out.append(-item.inhibition)
            elif c.kind is CriterionKind.CONTINUITY:
                out.append(1 if item.subject == self.last_subject else 0)
            elif c.kind is CriterionKind.DEPTH:
                out.append(item.depth)
            elif c.kind is CriterionKind.PATTERN:
                assert c.pattern is not None  # checked by Criterion
                out.append(1 if self.matches(item, c.pattern, item.subject) else 0)
            else:
                assert c.func is not None  # checked by Criterion
                out.append(c.func(self, item))
        if self.integrate_first:
            # later planning attempts complete connections before they look for sub-assemblages
            # (ranked right after inhibition: an item that failed still yields to its detach items)
            k = 0
            while k < len(self.strategy.selection) and self.strategy.selection[k].kind is CriterionKind.INHIBITION:
                k += 1
            out.insert(k, 1 if item.kind is ItemKind.INTEGRATE else 0)
        return tuple(out)

    def _track(self, item: Item, n: int) -> None:
        """Book-keeping of an item entering (n = 1) or leaving (n = -1) the agenda."""
        self._keys[item.key()] += n
        if _reserves(item):
            self._reserved[item.subject] += n
            if n < 0:
                self.r.reserved_epoch += 1
        gkey = (_cause_key(item.cause), item.prop)
        group = self._by_cause.setdefault(gkey, {})
        same = self._by_subject.setdefault(item.subject, {})
        b = self._buckets.get(gkey)
        if n > 0:
            if not is_individual_domain(item.domain):
                group[item.serial] = item
                if b is not None:
                    b.put(item, self.r.types(item.subject))
            same[item.serial] = item
        else:
            group.pop(item.serial, None)
            same.pop(item.serial, None)
            if b is not None:
                b.drop(item.serial)

    def insert(self, item: Item) -> None:
        """Sorted insertion before the first element the item strictly beats (FIFO among equals):
        the agenda is kept in (vector descending, insertion sequence) order (:class:`Agenda`)."""
        self._seq += 1
        self._track(item, 1)
        v = self.vector(item)
        # best first: a vector of the built-in criteria (integers) negated compares in C; a
        # custom criterion's values may be any ordered kind, so those vectors are wrapped
        self.agenda.push(item, (Desc(v) if self._custom else tuple([-x for x in v]), self._seq))

    def _present(self, key) -> bool:
        return self._keys.get(key, 0) > 0

    def _retain(self, keep) -> None:
        """Keep the agenda items for which ``keep(item)`` is true, and rebuild the indexes."""
        self.agenda.retain(keep)
        items = list(self.agenda)
        self._keys = Counter(it.key() for it in items)
        self._reserved.clear()
        self.r.reserved_epoch += 1
        self._reserved.update(it.subject for it in items if _reserves(it))
        self._by_cause = {}
        self._by_subject = {}
        self._buckets = {}
        for it in items:
            if not is_individual_domain(it.domain):
                self._by_cause.setdefault((_cause_key(it.cause), it.prop), {})[it.serial] = it
            self._by_subject.setdefault(it.subject, {})[it.serial] = it

    def add_local(self, pairs, cause, depth: int, focus_check: bool = True) -> int:
        """Insert the items of ``(explanation, local restriction[, route])`` tuples
        (Reasoner.up_to_local, Reasoner.up_to_routes) that are not on the agenda yet (and, with focus_check, are in the strategy's focus)."""
        n = 0
        for e, loc, *route in pairs:
            if self._present(self._key_of(e, cause)):
                continue
            it = self.wrap(e, cause, depth, loc if loc != cause else None, route[0] if route else None)
            if focus_check and not self.in_focus(it):
                continue
            self.insert(it)
            n += 1
        return n

    def add_object(self, x: int, depth: int) -> None:
        self.touched[x] = None
        for res in self.r.unsatisfied_restrictions(x):
            self.add_local(self.r.up_to_routes(x, res), (x, res), depth)

    # ------------------------------------------------------------------ initialization
    def new_individual(self, cls_id: int) -> int:
        new, self._new_counter = fresh_individual(self.kb, cls_id, self._new_counter)
        return new

    def start(self, root: int) -> None:
        self.root = root
        self.add_object(root, 0)
        if self.options.traverse_initial:
            for x in self._linked(root):
                if x != root:
                    self.add_object(x, 1)

    def _linked(self, root: int) -> list[int]:
        """Individuals already linked to the root through focused properties (§5.3 step 2)."""
        out: dict[int, None] = {root: None}
        todo = [root]
        props = [p for p in self.tb.properties if self.decomposable(p) or self._focused_prop(p)]
        props += [p for p in self.options.traverse_extra if p not in props]
        while todo:
            x = todo.pop(0)
            for p in props:
                for v in self.kb.store.objects(x, p):
                    if v not in out and not self.kb.terms.is_literal(v):
                        out[v] = None
                        todo.append(v)
                for v in self.kb.store.subjects(p, x):
                    if v not in out:
                        out[v] = None
                        todo.append(v)
            if len(out) > 10000:
                break
        return list(out)

    def _focused_prop(self, p: int) -> bool:
        return any(f.prop is not None and self.tb.is_subproperty(p, f.prop) for f in self.strategy.focus)

    # ------------------------------------------------------------------ pop / validity
    def valid(self, item: Item, _seen=None) -> bool:
        cause = item.cause
        if isinstance(cause, Item):
            seen = _seen or set()
            if cause.serial in seen:
                return False
            seen.add(cause.serial)
            return self.valid(self.latest(cause), seen)
        if item.local is not None:
            if item.inner is not None and type(item.local[1]) is Some:
                # the route's own requirement, as long as the local one is unmet
                if self.r.is_instance(*item.local):
                    return False
                frontier = [e for e, _loc in self.r.up_to_local(*item.inner, nested=True)]
            else:
                frontier = [e for e, _loc in self.r.up_to_local(*item.local, nested=True)]
        else:
            assert cause is not None, "a probe item is never checked"
            frontier = self.r.up_to(*cause)
        for e in frontier:
            if e.subject != item.subject:
                continue
            kind = self._kind_of(e)
            if item.kind is ItemKind.CLASSIFY:
                if kind is ItemKind.CLASSIFY and self.domain_spec(item.domain, e.cls):
                    return True
                continue
            if kind is ItemKind.CLASSIFY:
                continue
            dom = e.value if kind is ItemKind.DETACH else e.domain
            if e.prop == item.prop and self.domain_spec(item.domain, dom):
                return True
        return False

    def domain_spec(self, a, b) -> bool:
        r = self.r
        ta, tb_ = type(a), type(b)
        if ta is Individuals:
            return any(self.domain_spec(Individual(i), b) for i in a.ids)
        if tb_ is Individuals:
            return any(self.domain_spec(a, Individual(i)) for i in b.ids)
        if ta is Individual:
            return a == b if tb_ is Individual else r.specializable(a.id, b)
        if tb_ is Individual:
            return r.is_instance(b.id, a) or r.specializable(b.id, a)
        return r.specializable(a, b)

    def pop(self) -> Item | None:
        if self._dead_open:
            self._reopen_met()
        while self.agenda:
            item = self.agenda.pop()
            self._track(item, -1)
            item = self._evolve(item, inhibition=item.inhibition + 1)
            if self.valid(item) and not self._dead(item):
                if self.integrate_first:
                    item = self._freshest_alternative(item)
                return item
            cause = item.cause
            if isinstance(cause, tuple):
                # what the item's (local) restriction needs now instead
                src = item.local if item.local is not None else cause
                pairs = self.r.up_to_routes(*src, nested=item.local is not None)
                if item.local is not None:
                    pairs = [(e, loc if loc != src else item.local, inner) for e, loc, inner in pairs]
                self.add_local(pairs, cause, item.depth, focus_check=False)
        return None

    def _dead(self, item: Item) -> bool:
        """A decompose item through an inverse property that the domain proves a dead end
        (dead_end): the way is forbidden from now on, and the item is not performed."""
        if self.dead_end is None or item.kind is not ItemKind.DECOMPOSE or item.prop >= 0 \
                or not self.dead_end(item):
            return False
        way = (item.subject, item.prop)
        before = way in self.r.forbidden
        self.r.forbid(*way)
        self.dead_ends.append(way)
        need = item.local if item.local is not None else item.cause
        if isinstance(need, tuple) and not before:
            self._dead_open.append((way, need))
        return True

    def _reopen_met(self) -> None:
        """Open the ways ruled out for requirements that are met now (Reasoner.allow)."""
        r = self.r
        still = []
        for way, need in self._dead_open:
            if r.is_instance(*need):
                r.allow(*way)
            else:
                still.append((way, need))
        self._dead_open = still

    def _freshest_alternative(self, item: Item) -> Item:
        """Later planning attempts: a decompose item derived from a nested requirement that
        several individuals can meet (a sub-assemblage sharing either part of a connection) takes
        the first of the alternatives as they are now, not as they were when the item was derived
        (the connection may have got its other parts since)."""
        if item.kind is not ItemKind.DECOMPOSE or not isinstance(item.cause, tuple):
            return item
        for e in self.r.up_to(*item.cause):
            if type(e) is not Specify or e.prop != item.prop or e.domain != item.domain:
                continue
            if e.subject != item.subject and not self._present(
                    (item.kind, e.subject, item.prop, item.domain, item.key()[4])):
                return self._evolve(item, subject=e.subject)
            return item
        return item

    # ------------------------------------------------------------------ perform
    def siblings(self, item: Item) -> list[Item]:
        """The item and the agenda items of the same kind on its subject whose property is a
        sub- or super-property of the item's, in agenda order."""
        tb = self.tb
        out = [item]
        same = sorted(self._by_subject.get(item.subject, {}).values(), key=self.agenda.order)
        for it in same:
            if it is item or it.kind is not item.kind:
                continue
            if tb.is_subproperty(it.prop, item.prop) or tb.is_subproperty(item.prop, it.prop):
                out.append(it)
        return out

    def infer_domain(self, item: Item, sibs: list[Item]):
        r, tb = self.r, self.tb
        if item.kind is ItemKind.CLASSIFY or item.kind is ItemKind.DETACH:
            return item.prop, item.domain
        collected: list = []
        for s in sibs:
            d = s.domain
            if is_individual_domain(d):
                collected.append(d)
                continue
            collected.extend(x for x in r.range_on_subject(item.subject, s.prop) if x != tb.THING)
            if is_restriction(d):
                f = None if isinstance(d, Value) else d.filler
                if f is not None and f != tb.THING:
                    collected.extend(x for x in r.range_on_class(f, inv(d.prop)) if x != tb.THING)
                elif type(d) is Value:
                    collected.append(d)
            else:
                collected.append(d)
        props = [s.prop for s in sibs]
        p_inf = next((p for p in props if not any(q != p and tb.is_subproperty(q, p) for q in props)), item.prop)
        for x in collected:
            if is_individual_domain(x):
                return p_inf, x
        classes = [x for x in collected if x != tb.THING]
        if not classes:
            return p_inf, item.domain
        return p_inf, tb.most_specific(classes)[0]

    def specialise_property(self, subj: int, prop: int, obj: int) -> int:
        """The most specific sub-property P' of prop restricted on subj whose filler has obj
        (this is how needsAffordance items assert consumesAffordance)."""
        r, tb = self.r, self.tb
        cands: list[int] = []
        for t in r.types(subj):
            for res in tb.restrictions(t):
                q = res.prop
                if q == prop or not tb.is_subproperty(q, prop) or q in cands:
                    continue
                tr = type(res)
                if tr is Value:
                    ok = res.value == obj
                elif tr is Some or (tr is Card and res.min > 0):
                    ok = r.is_instance(obj, res.filler)
                    if ok and tr is Card and res.max is not None:
                        # not past the sub-property's maximum: a value more is a value of prop only
                        ok = sum(1 for v in r.values(subj, q) if v != obj and r.is_instance(v, res.filler)) < res.max
                else:
                    ok = False
                if ok:
                    cands.append(q)
        best = [q for q in cands if not any(o != q and tb.is_subproperty(o, q) for o in cands)]
        return best[0] if best else prop

    def _orient(self, s: int, p: int, o: int) -> tuple[int, int, int]:
        if p < 0:
            s, p, o = o, inv(p), s
        return s, self.specialise_property(s, p, o), o

    def _ifp_taken(self, s: int, p: int, o: int) -> bool:
        """o is already the object of an inverse-functional p (or sub-property) elsewhere."""
        tb = self.tb
        ss, pp, oo = self._orient(s, p, o) if self.options.ifp_after_specialization else (s, p, o)
        if pp < 0:
            return False
        ifps = [q for q in tb.superprops(pp) if q >= 0 and q in tb.inverse_functional]
        for q in ifps:
            for sub in tb.subprops(q):
                if sub < 0:
                    continue
                for x in self.kb.store.subjects(sub, oo):
                    if x != ss:
                        return True
        return False

    def _ifp_object_taken(self, s: int, p: int) -> bool:
        """Decomposing ``s −p⁻→ new`` asserts ``new −p'→ s`` with p' the specialisation of p on the
        new value's class (consumesAffordance for needsAffordance); is s already the object of an
        inverse-functional super-property of p' for some other subject?"""
        tb = self.tb
        q = inv(p)
        cands = [x for x in tb.subprops(q) if x >= 0]
        for sub in cands:
            if not any(x in tb.inverse_functional for x in tb.superprops(sub) if x >= 0):
                continue
            if self.kb.store.subjects(sub, s):
                return True
        return False

    def choose_integrate(self, item: Item, p: int, domain, taken: list[int]) -> int | None:
        r = self.r
        existing = set(r.values(item.subject, p))
        preferred: Iterable[int] = (self.value_preference(item.subject, p) if self.value_preference is not None
                                    else ())
        preferred = [o for o in preferred if r.is_instance(o, domain)]
        # lazily: candidates after the chosen one are not tested; those the domain says to try
        # last (a part already joined by a joint of this kind) wait until no other one fits
        later: list[int] = []
        defer = self.value_defer
        subj = item.subject
        forbidden = r.forbidden
        for o in _chain(preferred, self._integrate_candidates(subj, p, domain)):
            if o in taken or o in existing or o == subj or o in self.excluded:
                continue
            if forbidden and (o, inv(p)) in forbidden:
                continue  # a failed attempt took this value while others waited: not again
            if self._ifp_taken(subj, p, o):
                continue
            if defer is not None and defer(item.subject, p, o):
                later.append(o)
                continue
            if self.value_filter is not None and not self.value_filter(item.subject, p, o):
                continue
            if later:
                self.deferring_choices[(o, inv(p))] = None
            return o
        for o in later:
            if self.value_filter is None or self.value_filter(item.subject, p, o):
                return o
        return None

    def _integrate_candidates(self, s: int, p: int, domain):
        """Instances of domain in store order (Reasoner.iter_instances) without those a subject
        already holds through p (or its specialisation on s) inverse-functionally. Only a removal
        can free such a candidate, so once found it is left out of later calls for as long as
        nothing was removed and no instance was added: a stack of N blocks would otherwise test
        every consumed affordance below the free one (N² tests); now each is tested once. A
        candidate whose only holder is s itself is still offered to s, in its place. The caller
        tests every candidate offered: this only leaves out ones it would refuse."""
        st, r = self.kb.store, self.r
        if type(domain) is not Named or r._has_definitions(domain):
            # membership can change with any triple: no snapshot
            yield from r.iter_instances(domain)
            return
        token = (st.removals, st.epoch, self._instance_sizes(domain))
        # holders through p itself when p is inverse-functional; else through the property p is
        # specialised to on s, which s's types decide (a connection's needsAffordance becomes
        # consumesAffordance)
        generic = p >= 0 and any(q >= 0 and q in self.tb.inverse_functional for q in self.tb.superprops(p))
        key = (p, domain) if generic else (p, domain, tuple(r.types(s)))
        entry = self._cands.get(key)
        if entry is None or entry[0] != token:
            cands = list(r.iter_instances(domain))
            # [token, instances, sole holders' indexes, next-free pointers (the held ones marked)]
            entry = self._cands[key] = [token, cands, {}, nextfree.pointers(len(cands))]
        _token, cands, sole, jump = entry
        mine = sole.get(s)
        # a walk costs what it tests, not the instances the domain has: the caller stops at the
        # first candidate that fits, and runs of held candidates are jumped over, not walked.
        # (index, 0): in store order; (index, 1): held by s alone
        ahead = ((i, 0) for i in nextfree.unmarked(jump))
        walk = heapq.merge(ahead, ((i, 1) for i in sorted(mine))) if mine else ahead
        for i, alone in walk:
            if alone:
                yield cands[i]
                continue
            o = cands[i]  # not held: the walk leaves out what is marked, also while it goes on
            if p >= 0:
                spec = not generic and self.options.ifp_after_specialization
                holders = self._ifp_holders(self._orient(s, p, o)[1] if spec else p, o)
                if holders:
                    # held through p (or its specialisation) by a subject: never a candidate
                    # again while the token holds, but to a sole holder (see above)
                    nextfree.mark(jump, i)
                    if len(holders) == 1:
                        sole.setdefault(next(iter(holders)), []).append(i)
                    if s not in holders or len(holders) > 1:
                        continue
            yield o

    def _instance_sizes(self, domain: Named) -> tuple:
        """How many individuals each named sub-class of domain has (a new instance changes it)."""
        subjects = self.kb.store.subjects
        return tuple(len(subjects(self.RDF_TYPE, sub)) for sub in self.tb.named_subclasses(domain.id))

    def _ifp_holders(self, p: int, o: int) -> set:
        """Subjects that hold o through an inverse-functional super-property of p (see
        _ifp_taken)."""
        tb = self.tb
        out: set = set()
        for q in tb.superprops(p):
            if q < 0 or q not in tb.inverse_functional:
                continue
            for sub in tb.subprops(q):
                if sub >= 0:
                    out.update(self.kb.store.subjects(sub, o))
        return out

    def decompose_types(self, item: Item, p: int, domain) -> list:
        tb, r = self.tb, self.r
        out: list = []
        if type(domain) is Named:
            out.append(domain)
        elif type(domain) is And:
            out.extend(m for m in domain.members if type(m) is Named)
        elif type(domain) is Or:
            out.append(domain)
        for x in r.range_on_subject(item.subject, p):
            if x != tb.THING and not is_restriction(x) and type(x) is not OneOf and x not in out:
                out.append(x)
        return out

    def _commit_union(self, e):
        """A union is committed to the most specific common named ancestor of its members."""
        tb = self.tb
        if type(e) is not Or:
            return e
        common = None
        for m in e.members:
            sups = [x for x in tb.supers(m) if type(x) is Named]
            common = sups if common is None else [x for x in common if x in sups]
        ms = tb.most_specific(common or [tb.THING])
        return ms[0]

    def create_value(self, types: list) -> int:
        tb = self.tb
        named = [t for t in types if type(t) is Named or type(t) is Or]
        main = tb.most_specific(named)[0] if named else tb.THING
        main = self._commit_union(main)
        new = self.new_individual(main.id if type(main) is Named else tb.THING_ID)
        st = self.kb.store
        st.add(new, self.RDF_TYPE, main.id)
        for t in named:
            t2 = self._commit_union(t)
            if type(t2) is Named and t2 != main and not tb.is_subclass(main, t2):
                st.add(new, self.RDF_TYPE, t2.id)
        self.created.append(new)
        return new

    def perform(self, item: Item) -> Step:
        kb, st = self.kb, self.kb.store
        sibs = self.siblings(item)
        p_inf, dom = self.infer_domain(item, sibs)
        desc = item.describe(kb)
        cause = self._cause_str(item)
        if not is_individual_domain(dom) and is_restriction(dom) and item.kind in (ItemKind.INTEGRATE,):
            # restrict instead of specify: the computed domain is not atomic
            item = self._evolve(item, domain=dom)
            self.insert(item)
            return Step(len(self.steps) + 1, desc, item.kind, item.subject, item.prop, item.domain, cause,
                        Outcome.RESTRICTED, (), (), note="domain restricted")
        for pat, method in self._methods:
            if is_individual_domain(dom) or not self.matches(item, pat, item.subject):
                continue
            d = method(self, item, p_inf, dom, [])
            if type(d) is Pick:
                dom = Individual(d.individual)
            elif type(d) is Restrict:
                dom = d.domain
            elif type(d) is Defer:
                if not is_individual_domain(item.domain):
                    item = self._evolve(item, domain=dom)
                self.insert(item)
                return Step(len(self.steps) + 1, desc, item.kind, item.subject, item.prop, item.domain, cause,
                            Outcome.DEFERRED, (), (), note=f"deferred: {d.reason}")
        selection: list[int] = []
        before = st.version
        # through the siblings' most specific property no more values than its sibling asks for;
        # the rest through the item's own property
        n_inf = item.card if p_inf == item.prop else max(s.card for s in sibs if s.prop == p_inf)
        with st.transaction() as changes:
            for k in range(item.card):
                o = self._specify_one(item, p_inf if k < n_inf else item.prop, dom, selection)
                if o is None:
                    break
                selection.append(o)
        self._sync_buckets(before, changes)
        asserted = tuple(c.triple for c in changes if c.op.value == "+")
        retracted = tuple(c.triple for c in changes if c.op.value == "-")
        if not selection:
            return self._no_value(item, p_inf, dom, desc, cause)
        self.failing.clear()
        self._performed.add(item.key()[:4])
        self._update(item, sibs, selection)
        for o in selection:
            if item.kind is not ItemKind.DETACH and item.kind is not ItemKind.CLASSIFY:
                self.add_object(o, item.depth + 1)
        return Step(len(self.steps) + 1, desc, item.kind, item.subject, item.prop, item.domain, cause,
                    Outcome.STEP, asserted, retracted, tuple(selection))

    def _specify_one(self, item: Item, p: int, dom, taken: list[int]) -> int | None:
        r, st = self.r, self.kb.store
        s = item.subject
        if item.kind is ItemKind.CLASSIFY:
            c = self._commit_union(dom)
            if type(c) is not Named or taken:
                return None
            st.add(s, self.RDF_TYPE, c.id)
            return c.id
        if item.kind is ItemKind.DETACH:
            vals = r.asserted_values(s, p)
            for o in vals:
                if o in taken:
                    continue
                ok = (o == dom.id) if type(dom) is Individual else (o in dom.ids) if type(dom) is Individuals \
                    else r.is_instance(o, dom)
                if ok:
                    ss, pp, oo = (o, inv(p), s) if p < 0 else (s, p, o)
                    for q in self.tb.subprops(pp):
                        if q >= 0:
                            st.remove(ss, q, oo)
                    return o
            return None
        if type(dom) is Individual or type(dom) is Individuals:
            ids = (dom.id,) if isinstance(dom, Individual) else dom.ids
            for o in ids:
                if o not in taken and not self._ifp_taken(s, p, o):
                    st.add(*self._orient(s, p, o))
                    self.touched[o] = None
                    return o
            return None
        if item.kind is ItemKind.INTEGRATE:
            v = self.choose_integrate(item, p, dom, taken)
            if v is None:
                return None
            st.add(*self._orient(s, p, v))
            return v
        types = self.decompose_types(item, p, dom)
        if not types:
            return None
        if p < 0 and self._ifp_object_taken(s, p):
            # s would become the object of a second inverse-functional assertion (an affordance
            # consumed by two connections): no new value can fix that
            return None
        new = self.create_value(types)
        st.add(*self._orient(s, p, new))
        return new

    def _no_value(self, item: Item, p: int, dom, desc: str, cause: str) -> Step:
        if item.serial in self.failing:
            self.gave_up_item = item
            self.gave_up = (f"giving up on `{desc}`: no free {expr_str(self.kb, dom)} is present "
                            "(every candidate is missing, used elsewhere or inconsistent)")
            return Step(len(self.steps) + 1, desc, item.kind, item.subject, item.prop, item.domain, cause,
                        Outcome.NO_VALUE, (), (), note=self.gave_up)
        self.failing.add(item.serial)
        added = self._add_candidates(item, p, dom)
        self.insert(item)
        note = "no consistent value" + (f"; {added} detach item(s) added" if added else "; no candidate value")
        return Step(len(self.steps) + 1, desc, item.kind, item.subject, item.prop, item.domain, cause,
                    Outcome.NO_VALUE, (), (), note=note)

    def _add_candidates(self, item: Item, p: int, dom) -> int:
        """For an inverse-functional property, values used by unfocused facts may be detached."""
        if is_individual_domain(dom) or item.kind is not ItemKind.INTEGRATE:
            return 0
        tb, st = self.tb, self.kb.store
        q = p if p >= 0 else None
        if q is None or not tb.is_inverse_functional_any(q):
            return 0
        n = 0
        for x in self.r.instances_of(dom):
            for v in st.subjects(q, x):
                if v == item.subject:
                    continue
                self.serial += 1
                det = Item(self.serial, ItemKind.DETACH, v, q, Individual(x), 1, item.depth + 1, item)
                if self.in_focus(det) or self._present(det.key()):
                    continue
                self.insert(det)
                n += 1
        return n

    def _update(self, item: Item, sibs: list[Item], selection: list[int]) -> None:
        n = len(selection)
        if item.kind is ItemKind.CLASSIFY:
            self._retain(lambda it: not (it.kind is ItemKind.CLASSIFY and it.subject == item.subject))
            depth = item.depth if (isinstance(item.cause, tuple) and item.cause[0] == item.subject) else item.depth + 1
            self.add_object(item.subject, depth)
            return
        if item.kind is ItemKind.DETACH:
            for s in sibs:
                if s.card <= n:
                    self._remove(s)
                    ck = _cause_key(s.cause)
                    self._retain(lambda it, ck=ck: _cause_key(it.cause) != ck)
                else:
                    self._evolve(s, card=s.card - n)
            return
        for s in sibs:
            if s.card <= n:
                if self._update_specify(s, selection):
                    self._remove(s)
            else:
                self._evolve(s, card=s.card - n)

    def _remove(self, item: Item) -> None:
        cur = self.agenda.current(item.serial)  # the version on the agenda
        if cur is not None:
            self.agenda.discard(cur)
            self._track(cur, -1)

    def _update_specify(self, x: Item, selection: list[int]) -> bool:
        r = self.r
        # (a) share the decision with same-cause items on other subjects
        lit = self.kb.terms.is_literal
        group = self._by_cause.get((_cause_key(x.cause), x.prop), {})
        if len(group) > 1 and any(not lit(o) and r.takes_no_value(o, inv(x.prop)) for o in selection):
            group = {}  # a selected value takes nothing more, whatever the subject's class
        xs, xcard, p_inv = x.subject, x.card, inv(x.prop)
        decided: list[Item] = []
        # the group holds the open items of x's cause and property (_track): no decided domain
        if group:
            for bucket in self._group_buckets((_cause_key(x.cause), x.prop), group).by_types.values():
                ok = None
                for it in bucket.values():
                    s_ = it.subject
                    if it is x or s_ == xs or it.card != xcard:
                        continue
                    if ok is None:
                        ts = r.most_specific_types(s_)
                        # a necessary condition of s ≫ (p value o), the same for every subject of
                        # these types: o has room for one more value of p⁻ of them (a hole
                        # consumed by the selected connection rules out all N other holes at once)
                        ok = all(lit(o) or all(
                            r.decomposable(o, p_inv, t, 1) for t in ts or (r.THING,)) for o in selection)
                        if not ok:
                            break
                    if all(r.specializable(s_, Value(it.prop, o)) for o in selection):
                        # each subject decided takes room of its own: o must still have room for
                        # this one after those decided before it (o ⊑ p⁻ max n, of the subject's
                        # types or of anything)
                        if not all(lit(o) or all(r.decomposable(o, p_inv, t, len(decided) + 1)
                                                 for t in (*ts, r.THING)) for o in selection):
                            break
                        decided.append(it)
        decision = Individual(selection[0]) if len(selection) == 1 else Individuals(tuple(selection))
        for it in decided:
            self._evolve(it, domain=decision)  # decided: no longer open (_track)
        # (b) refine: selected values not yet in the sibling's domain must explain why
        if is_individual_domain(x.domain):
            return True
        for o in selection:
            if r.is_instance(o, x.domain):
                continue
            ups = r.up_to_routes(o, x.domain)
            if not ups:
                return False
            # the requirement is the sibling's: its subject needs some value in its domain (one
            # selected value that gets there is enough; the others are alternatives), by way of o
            need = (x.subject, Some(x.prop, x.domain))
            for e, loc, inner in ups:
                if self._present(self._key_of(e, x.cause)):
                    continue
                if loc == (o, x.domain):
                    it = self.wrap(e, x.cause, x.depth, need, inner or loc)
                else:
                    it = self.wrap(e, x.cause, x.depth, loc, inner)
                self.insert(it)
        return True

    def _group_buckets(self, gkey: tuple, group: dict) -> _Buckets:
        """The group's items by subject types (:class:`_Buckets`), filed now if not yet."""
        st = self.kb.store
        if self._buckets_at != (st.version, st.epoch):
            self._buckets = {}  # the store changed outside a step: file everything again
            self._buckets_at = (st.version, st.epoch)
        b = self._buckets.get(gkey)
        if b is None:
            b = self._buckets[gkey] = _Buckets()
            types = self.r.types
            for it in group.values():
                b.put(it, types(it.subject))
        return b

    def _sync_buckets(self, before: int, changes) -> None:
        """After a step: re-file the items whose subject's rdf:type triples the step changed (the
        only changes that move an item to other types), if the filing was up to date before it."""
        st = self.kb.store
        if self._buckets:
            if self._buckets_at != (before, st.epoch):
                self._buckets = {}
            else:
                rdf_type, types = self.RDF_TYPE, self.r.types
                for c in changes:
                    s, p, _o = c.triple
                    if p != rdf_type:
                        continue
                    for it in self._by_subject.get(s, {}).values():
                        b = self._buckets.get((_cause_key(it.cause), it.prop))
                        if b is not None and it.serial in b.where:
                            b.put(it, types(s))
        self._buckets_at = (st.version, st.epoch)

    def _cause_str(self, item: Item) -> str:
        c = item.cause
        if isinstance(c, Item):
            return f"item #{c.serial}: {self.latest(c).describe(self.kb)}"
        assert c is not None, "a probe item is never performed"
        text = self._expr_text.get(c)
        if text is None:
            # a product's target restriction can name every one of its N sub-assemblages: its
            # text is made once, and the steps of that cause share it
            x, res = c
            text = self._expr_text[c] = f"{self.kb.name(x)} ⊑ {expr_str(self.kb, res)}"
        return text

    # ------------------------------------------------------------------ loop
    def step(self) -> Step | None:
        if self.gave_up:
            return None
        item = self.pop()
        if item is None and self.refresh():
            item = self.pop()
        if item is None:
            return None
        st = self.perform(item)
        # Continuity compares with the last selected item; items created while performing are
        # valued against the previous selection (this reproduces the reference agendas S1–S21).
        self.last_subject = item.subject
        self.steps.append(st)
        return st

    def refresh(self) -> bool:
        """The agenda ran empty: derive the items of every individual the plan has touched
        again from the current belief state. Items are derived when an individual is first
        visited; later steps can open ways that did not exist then (an affordance of another part
        that became shared), and can close the ones recorded. Runs once per belief state, so it
        ends; returns whether an item was added."""
        version = self.kb.store.version
        if version == self._refreshed_at:
            return False
        self._refreshed_at = version
        before = len(self.agenda)
        for x in list(self.touched):
            for res in self.r.unsatisfied_restrictions(x):
                cause = (x, res)
                fresh = [(e, loc, inner) for e, loc, inner in self.r.up_to_routes(x, res)
                         if self._key_of(e, cause)[:4] not in self._performed]
                self.add_local(fresh, cause, 1)
        return len(self.agenda) > before

    def run(self, max_steps: int = 10000) -> list[Step]:
        while len(self.steps) < max_steps:
            s = self.step()
            if s is None or self.gave_up:
                break
        return self.steps
