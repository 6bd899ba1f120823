"""The reasoner: instance and value queries, ranges, cardinalities, specializability and
satisfied-up-to, with the (incomplete, closed-world counting) semantics of the reference
planner (reference §2.0–2.4). TBox-level results are cached for the life of the TBox;
ABox-dependent results are cached per store version.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .. import nextfree
from ..classexpr import And, Card, ClassExpr, Named, Not, OneOf, Only, Or, Some, Value, inv, is_restriction, or_of
from ..terms import Literal
from ..vocab import OWL, RDFS
from .explain import Classify, Detach, Individual, Individuals, Specify

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

_RDFS_LITERAL = RDFS + "Literal"
_MAX_DEPTH = 40
#: most instances of a filler that an existential over a chain is searched backwards from
_BACKWARD_MAX = 64


@dataclass(frozen=True)
class Options:
    """Named behaviour switches where we deliberately differ from the reference implementation.

    ``abox_rule``: ``"strict"`` (the reference code: an individual is specializable to a named
    class C when one of its most specific types T has C ⊑ T) or ``"paper"`` (paper Figure 2:
    T and C have a common sub-class).
    ``detach_count``: ``"excess"`` (paper §4.3: detach card − max values) or ``"total"``
    (the reference code: detach card values).
    ``qualified_minmax``: ``"ignore"`` (the reference: owl:min/maxQualifiedCardinality are never
    checked) or ``"enforce"``.
    """

    abox_rule: str = "strict"
    detach_count: str = "excess"
    qualified_minmax: str = "ignore"

    def __post_init__(self) -> None:
        if self.abox_rule not in ("strict", "paper"):
            raise ValueError(f"abox_rule must be 'strict' or 'paper', not {self.abox_rule!r}")
        if self.detach_count not in ("excess", "total"):
            raise ValueError(f"detach_count must be 'excess' or 'total', not {self.detach_count!r}")
        if self.qualified_minmax not in ("ignore", "enforce"):
            raise ValueError(f"qualified_minmax must be 'ignore' or 'enforce', not {self.qualified_minmax!r}")


@dataclass
class _Caches:
    version: int = -1
    values: dict = field(default_factory=dict)
    asserted: dict = field(default_factory=dict)
    instance: dict = field(default_factory=dict)
    types: dict = field(default_factory=dict)
    spec: dict = field(default_factory=dict)
    subj_range: dict = field(default_factory=dict)
    unsat: dict = field(default_factory=dict)
    upto: dict = field(default_factory=dict)


class Reasoner:
    """Reasoning over one knowledge base. Create it after loading (it compiles the TBox)."""

    def __init__(self, kb: KnowledgeBase, options: Options | None = None) -> None:
        self.kb = kb
        self.tbox = kb.tbox
        self.store = kb.store
        self.terms = kb.terms
        self.options = options or Options()
        self.RDF_TYPE = self.tbox.RDF_TYPE
        self.THING = self.tbox.THING
        self._c = _Caches()
        self._range_cache: dict = {}
        self._card_cache: dict = {}
        self._min_cache: dict = {}  # (class, property) -> fillers with a positive minimum
        self._cls_spec_cache: dict = {}
        self._range_guard: set = set()
        self._literal_id = kb.terms.iri(_RDFS_LITERAL)
        # results that depend on one node's triples, kept across belief states while that node's
        # version (Store.node_version) is unchanged
        self._stable_values: dict = {}
        self._loc: tuple | None = None  # the local restriction while up_to runs
        self._inner: tuple | None = None  # the route's innermost (value, filler) while up_to runs
        self._backward: dict = {}
        self._witness: dict = {}  # (individual, existential) -> index of the value that met it
        self._hv: set | None = None
        self._ranges_all: frozenset | None = None
        #: individuals that agenda items are already about to build something around (set by the
        #: planner); a nested alternative prefers others
        self.reserved: dict | None = None
        #: bumped by the planner whenever a reservation is released (Planner._track, _retain):
        #: until then reservations only grow, which the first-free hint of _up relies on
        self.reserved_epoch = 0
        self._reserved_marks: dict = {}  # (individual, property, order) -> see _first_unreserved
        self._stable_instance: dict = {}
        self._stable_types: dict = {}
        self._stable_specific: dict = {}  # types tuple -> most specific of them (TBox only)
        self._local: dict = {}
        self._defs: dict = {}
        self._caps_cache: dict = {}  # (class, property) -> its universal caps (_caps)
        self._expanded: dict = {}  # property -> its chain as non-chain steps (expand_chain)
        #: domain hook ``no_new_value(s, p) -> bool``: s is an individual that can take no further
        #: value of p, whatever the cardinalities say (an affordance a connection already consumes
        #: cannot be needed by another connection). Set by :class:`~owlassembly.assembly.AssemblyModel`.
        self.no_new_value: Callable[[int, int], bool] | None = None
        #: explore alternative values of a nested existential last-first (a second planning attempt
        #: takes the other way: see :func:`owlassembly.assembly.planning.plan`)
        self.reverse_alternatives = False
        #: (individual, property) pairs that take no new value in this planning attempt: ways a
        #: failed attempt took that led to a requirement no step could meet (see planning.plan)
        self.forbidden: frozenset = frozenset()

    # ------------------------------------------------------------------ caches
    def _cache(self) -> _Caches:
        c = self._c
        if c.version != self.store.version:
            c = self._c = _Caches(self.store.version)
        return c

    # ------------------------------------------------------------------ asserted data
    def types(self, x: int) -> tuple:
        """Asserted types of x as class expressions (owl:NamedIndividual left out)."""
        c = self._c
        if c.version != self.store.version:
            c = self._cache()
        t = c.types.get(x)
        if t is None:
            # x's own rdf:type triples decide: kept while x's node version is unchanged
            st_ = self.store
            nv = (st_.node_version.get(x, 0), st_.epoch)
            hit = self._stable_types.get(x)
            if hit is not None and hit[0] == nv:
                t = c.types[x] = hit[1]
                return t
            tb = self.tbox
            skip = (tb.NAMED_INDIVIDUAL,)
            t = c.types[x] = tuple(tb.expr(o) for o in self.store.objects(x, self.RDF_TYPE) if o not in skip)
            self._stable_types[x] = (nv, t)
        return t

    def most_specific_types(self, x: int) -> list:
        ts = self.types(x)
        if not ts:
            return []
        hit = self._stable_specific.get(ts)
        if hit is None:
            hit = self._stable_specific[ts] = tuple(self.tbox.most_specific(ts))
        return list(hit)

    def asserted_values(self, s: int, p: int) -> tuple[int, ...]:
        """Told values of p on s, through sub-properties (rdf_has), no chains or inverses of names."""
        c = self._cache()
        key = (s, p)
        r = c.asserted.get(key)
        if r is None:
            out: dict[int, None] = {}
            st = self.store
            for q in self.tbox.subprops(p):
                if q >= 0:
                    out.update(dict.fromkeys(st.objects(s, q)))
                else:
                    out.update(dict.fromkeys(st.subjects(inv(q), s)))
            r = c.asserted[key] = tuple(out)
        return r

    def values(self, s: int, p: int) -> tuple[int, ...]:
        """owl_has: values of p on s through sub-properties, inverses (named and anonymous),
        property chains, symmetry, transitivity and class-level hasValue restrictions."""
        c = self._c
        if c.version != self.store.version:
            c = self._cache()
        key = (s, p)
        r = c.values.get(key)
        if r is not None:
            return r
        local = self._local_prop(p)
        if local:
            # depends on s's own triples only: valid for as long as s's node version is unchanged
            st_ = self.store
            nv = (st_.node_version.get(s, 0), st_.epoch)
            hit = self._stable_values.get(key)
            if hit is not None and hit[0] == nv:
                c.values[key] = hit[1]
                return hit[1]
        c.values[key] = ()  # guard against recursive chains
        tb, st = self.tbox, self.store
        out: dict[int, None] = {}
        for form in tb.equivalent_forms(p):
            for q in tb.subprops(form):
                if q >= 0:
                    out.update(dict.fromkeys(st.objects(s, q)))
                else:
                    out.update(dict.fromkeys(st.subjects(inv(q), s)))
        base = p if p >= 0 else inv(p)
        if base in tb.symmetric:
            out.update(dict.fromkeys(st.subjects(base, s) if p >= 0 else st.objects(s, base)))
        chain = tb.chain(p)
        if chain:
            frontier = [s]
            for step in chain:
                nxt: dict[int, None] = {}
                for x in frontier:
                    nxt.update(dict.fromkeys(self.values(x, step)))
                frontier = list(nxt)
                if not frontier:
                    break
            out.update(dict.fromkeys(frontier))
        if p >= 0:
            for t in self.types(s):
                for r_ in tb.has_value_restrictions(t):
                    if tb.is_subproperty(r_.prop, p):
                        out[r_.value] = None
        if base in tb.transitive:
            todo = list(out)
            while todo:
                x = todo.pop()
                for y in self.values(x, p):
                    if y not in out:
                        out[y] = None
                        todo.append(y)
        r = c.values[key] = tuple(out)
        if local:
            self._stable_values[key] = (nv, r)
        return r

    def _local_prop(self, p: int) -> bool:
        """Are the values of p on s read from s's own triples only (no chain, no transitivity)?"""
        r = self._local.get(p)
        if r is None:
            tb = self.tbox
            base = p if p >= 0 else inv(p)
            r = not tb.chain(p) and base not in tb.transitive and not any(
                tb.chain(q) for form in tb.equivalent_forms(p) for q in tb.subprops(form))
            self._local[p] = r
        return r

    # ------------------------------------------------------------------ instances
    def is_instance(self, x: int, cls) -> bool:
        """owl_individual_of: told types through the class closure, equivalent-class definitions,
        restriction satisfaction (closed-world counting), structural unions/intersections/complements,
        and rdfs:range typing of incoming triples."""
        if cls == self.THING:
            return not self.terms.is_literal(x)
        c = self._c
        if c.version != self.store.version:
            c = self._cache()
        key = (x, cls)
        r = c.instance.get(key)
        if r is None:
            stable = type(cls) is Named and not self._has_definitions(cls)
            if stable:
                # a named class without definitions: x's types and incoming triples decide
                st_ = self.store
                nv = (st_.node_version.get(x, 0), st_.epoch)
                hit = self._stable_instance.get(key)
                if hit is not None and hit[0] == nv:
                    c.instance[key] = hit[1]
                    return hit[1]
            c.instance[key] = False  # cycle guard
            r = c.instance[key] = self._is_instance(x, cls)
            if stable:
                self._stable_instance[key] = (nv, r)
        return r

    def instance_of_any(self, classes):
        """A test ``x -> any(is_instance(x, k) for k in classes)``; when the classes are named and
        without definitions (an assemblage asking for N sub-assemblage kinds) it takes one pass
        over x's types instead of N membership tests."""
        classes = tuple(classes)
        if len(classes) <= 2 or not all(type(k) is Named and not self._has_definitions(k) for k in classes):
            return lambda x: any(self.is_instance(x, k) for k in classes)
        ks = frozenset(classes)
        tb = self.tbox

        def test(x: int) -> bool:
            if self.terms.is_literal(x):
                return any(self.is_instance(x, k) for k in classes)
            if any(not ks.isdisjoint(tb.super_set(ty)) for ty in self.types(x)):
                return True
            return any(not ks.isdisjoint(tb.range_supers(p)) for _s, p in self.store.incoming(x))
        return test

    def _has_definitions(self, cls) -> bool:
        r = self._defs.get(cls)
        if r is None:
            r = self._defs[cls] = bool(self.tbox.definitions(cls))
        return r

    def _is_instance(self, x: int, cls) -> bool:
        t = type(cls)
        tb = self.tbox
        if t is Named:
            term = self.terms.term(x)
            if type(term) is Literal:
                return cls.id == self._literal_id or self.terms.find_iri(term.datatype) == cls.id
            super_set = tb.super_set
            for ty in self.types(x):
                if cls in super_set(ty):
                    return True
            for sup in tb.definitions(cls):
                # owl:equivalentClass definitions count (the closure holds them in both directions)
                if self.is_instance(x, sup):
                    return True
            range_supers = tb.range_supers
            return any(cls in range_supers(p) for _s, p in self.store.incoming(x))
        if t is And:
            return all(self.is_instance(x, m) for m in cls.members)
        if t is Or:
            return any(self.is_instance(x, m) for m in cls.members)
        if t is Not:
            return not self.is_instance(x, cls.arg)
        if t is OneOf:
            return x in cls.items
        return self.satisfies(x, cls)

    def satisfies(self, x: int, r) -> bool:
        t = type(r)
        if t is Some:
            f = r.filler
            if type(f) is Some or self.tbox.chain(r.prop):
                met = self._some_both_ends(x, r)
                if met is not None:
                    return met
            return any(self.is_instance(v, f) for v in self.values(x, r.prop))
        if t is Only:
            f = r.filler
            return all(self.is_instance(v, f) for v in self.values(x, r.prop))
        if t is Value:
            return r.value in self.values(x, r.prop)
        if t is Card:
            if r.qualified_minmax and self.options.qualified_minmax == "ignore":
                return True
            n = self.count(x, r.prop, r.filler)
            return r.min <= n and (r.max is None or n <= r.max)
        return self.is_instance(x, r)

    def count(self, x: int, p: int, filler) -> int:
        vs = self.values(x, p)
        if filler == self.THING:
            return len(vs)
        return sum(1 for v in vs if self.is_instance(v, filler))

    def unsatisfied_restrictions(self, x: int) -> tuple:
        """Restrictions among the super-classes of x's asserted types that x does not satisfy."""
        c = self._cache()
        r = c.unsat.get(x)
        if r is None:
            out: dict = {}
            for ty in self.types(x):
                for res in self.tbox.restrictions(ty):
                    if res not in out and not self.satisfies(x, res):
                        out[res] = None
            r = c.unsat[x] = tuple(out)
        return r

    def instances_of(self, cls) -> list[int]:
        """Individuals that are instances of cls, in store order of their type assertions."""
        return list(self.iter_instances(cls))

    def iter_instances(self, cls):
        """:meth:`instances_of` lazily, in the same order: a caller that wants the first fitting
        instance tests only the candidates before it. The store must not change while iterating."""
        tb = self.tbox
        is_instance = self.is_instance
        seen: set[int] = set()
        names = tb.named_parts(cls) if type(cls) in (Named, And) else []
        if names:
            subjects = self.store.subjects
            rdf_type = self.RDF_TYPE
            # a subject told to be of a named sub-class of a named class is its instance: no test
            # (with 100,000 distractor parts, the test was most of the planning time)
            told = type(cls) is Named
            for sub in tb.named_subclasses(names[0]):
                for x in subjects(rdf_type, sub):
                    if x not in seen:
                        seen.add(x)
                        if told or is_instance(x, cls):
                            yield x
            return
        # no named class to start from: subjects whose type is not a named class first, then
        # every other typed subject
        match, is_iri, subs = self.store.match, self.terms.is_iri, tb._named_subs
        for s, _p, o in match(None, self.RDF_TYPE, None):
            if (not is_iri(o) or o not in subs) and s not in seen:
                seen.add(s)
                if is_instance(s, cls):
                    yield s
        for s, _p, _o in match(None, self.RDF_TYPE, None):
            if s not in seen:
                seen.add(s)
                if is_instance(s, cls):
                    yield s

    # ------------------------------------------------------------------ §4.1 ranges
    def range_on_class(self, cls, p: int) -> tuple:
        """ρ(P, C): the set of ranges a value of p on an instance of cls must be in."""
        if cls == self.THING:
            return (self.THING,)  # reference §2.1 step 3: ρ(P, Thing) = Thing, rdfs:range not consulted
        key = (cls, p)
        r = self._range_cache.get(key)
        if r is not None:
            return r
        if key in self._range_guard:
            return (self.THING,)
        self._range_guard.add(key)
        try:
            tb = self.tbox
            cands = self._ranges_from_class(cls, p)
            cands.extend(tb.declared_ranges(p))
            cands = [c for c in cands if c != self.THING]
            if not cands:
                r = (self.THING,)
            else:
                r = tuple(dict.fromkeys(self._refine(cls, p, rs) for rs in tb.most_specific(cands)))
        finally:
            self._range_guard.discard(key)
        self._range_cache[key] = r
        return r

    def _ranges_from_class(self, cls, p: int) -> list:
        if cls == self.THING:
            return []
        t = type(cls)
        if t is Or:
            parts = []
            for m in cls.members:
                rs = [x for x in self.range_on_class(m, p) if x != self.THING]
                if not rs:
                    return []
                parts.append(rs[0])
            return [or_of(*parts)]
        if t is And:
            out = []
            for m in cls.members:
                out.extend(self._ranges_from_class(m, p))
            return out
        out = []
        for res in self.tbox.restrictions(cls):
            x = self._range_on_restriction(res, p)
            if x is not None:
                out.append(x)
        return out

    def _range_on_restriction(self, res, p: int):
        t = type(res)
        if res.prop == p:
            if t is Only:
                return res.filler
            if t is Value:
                return OneOf((res.value,))
            return None
        if t is Value:
            return None
        d = res.filler
        if d == self.THING or (t is Card and res.min == 0):
            return None
        for k in self.range_on_class(d, inv(res.prop)):
            if k == self.THING:
                continue
            rk = [x for x in self.range_on_class(k, p) if x != self.THING]
            return rk[0] if rk else Some(inv(p), k)
        return None

    def _refine(self, cls, p: int, rng):
        """Cardinality refinement (reference §2.1 step 2): drop leaf sub-classes of the range whose
        cardinality on cls must be zero."""
        if type(rng) is not Named:
            return rng
        leaves = self.tbox.leaves(rng.id)
        if len(leaves) < 2 or len(leaves) >= 20:
            return rng
        on = cls
        if type(cls) in (Some, Only, Card) and cls.filler != self.THING:
            ks = [k for k in self.range_on_class(cls.filler, inv(cls.prop)) if k != self.THING]
            if ks:
                on = ks[0]
        # card(on, p, leaf)'s min is _card_direct's (the sibling rule only lowers the max): the
        # fillers with a positive min, found in one pass over on's cardinality restrictions
        required = self._min_fillers(on, p)
        keep = [leaf for leaf in leaves if Named(leaf) in required]
        if not keep or len(keep) == len(leaves):
            return rng
        return or_of(*(Named(k) for k in keep))

    def _min_fillers(self, cls, p: int) -> frozenset:
        """The fillers D with card(cls, p, D) ≥ 1: a Card restriction on a sub-property of p with
        a positive min (TBox only; cached)."""
        key = (cls, p)
        r = self._min_cache.get(key)
        if r is None:
            tb = self.tbox
            ignore = self.options.qualified_minmax == "ignore"
            out = set()
            for m in (cls.members if type(cls) is And else (cls,)):
                for d, rs in tb.cards_by_filler(m).items():
                    if d not in out and any(x.min > 0 and tb.is_subproperty(x.prop, p) and
                                            not (x.qualified_minmax and ignore) for x in rs):
                        out.add(d)
            r = self._min_cache[key] = frozenset(out)
        return r

    def range_on_subject(self, s: int, p: int) -> tuple:
        """ρ(P, s) for an individual (reference §2.1, 'on an individual')."""
        c = self._cache()
        key = (s, p)
        r = c.subj_range.get(key)
        if r is not None:
            return r
        tb = self.tbox
        if tb.is_functional(p):
            vs = self.values(s, p)
            if vs:
                ts = self.types(vs[0])
                r = c.subj_range[key] = tuple(ts) if ts else (self.THING,)
                return r
        out: dict = {}
        for ty in self.types(s):
            for x in self.range_on_class(ty, p):
                if x != self.THING:
                    out[x] = None
        r = c.subj_range[key] = tuple(out) if out else (self.THING,)
        return r

    def ranges(self, s, p: int) -> tuple:
        return self.range_on_subject(s, p) if type(s) is int else self.range_on_class(s, p)

    # ------------------------------------------------------------------ cardinality
    def card_on_class(self, cls, p: int, d) -> tuple[int, int | None]:
        """card(C, P, D) = (min, max) from functional properties, qualified cardinality restrictions
        on sub-properties of P with filler D, and the sibling rule."""
        key = (cls, p, d)
        r = self._card_cache.get(key)
        if r is None:
            self._card_cache[key] = (0, None)
            lo, hi = self._card_direct(cls, p, d)
            if type(d) is Named:
                for parent in self.tbox._up.get(d.id, ()):
                    if not self.terms.is_iri(parent):
                        continue
                    pmax = self._card_direct(cls, p, Named(parent))[1]
                    if pmax is None:
                        continue
                    sib_min = sum(self._card_direct(cls, p, Named(sib))[0]
                                  for sib in self._direct_named_subs(parent) if sib != d.id)
                    m = max(pmax - sib_min, 0)
                    hi = m if hi is None else min(hi, m)
            r = self._card_cache[key] = (lo, hi)
        return r

    def _direct_named_subs(self, cid: int) -> list[int]:
        return [x for x in self.tbox.named_subclasses(cid) if cid in self.tbox._up.get(x, ())]

    def _card_direct(self, cls, p: int, d) -> tuple[int, int | None]:
        tb = self.tbox
        lo, hi = 0, None
        if tb.is_functional(p):
            hi = 1
        # the Card restrictions with filler d (min and max combine in any order)
        for res in tb.cards_by_filler(cls).get(d, ()) if type(cls) is not And else \
                [x for m in cls.members for x in tb.cards_by_filler(m).get(d, ())]:
            if not tb.is_subproperty(res.prop, p):
                continue
            if res.qualified_minmax and self.options.qualified_minmax == "ignore":
                continue
            lo = max(lo, res.min)
            if res.max is not None:
                hi = res.max if hi is None else min(hi, res.max)
        return lo, hi

    def card_on_subject(self, s: int, p: int, d) -> tuple[int, int | None]:
        lo, hi = 0, None
        for ty in self.types(s):
            a, b = self.card_on_class(ty, p, d)
            lo = max(lo, a)
            if b is not None:
                hi = b if hi is None else min(hi, b)
        return lo, hi

    def decomposable(self, s, p: int, d, n: int) -> bool:
        """decomposable(s, P, C, n) (§4.2): n more values of p in d fit under the max cardinality."""
        if type(s) is int and self.takes_no_value(s, p):
            return False
        hi = (self.card_on_subject(s, p, d) if type(s) is int else self.card_on_class(s, p, d))[1]
        if hi is None:
            return True
        cur = self.count(s, p, d) if type(s) is int else 0
        return hi >= cur + n

    def takes_no_value(self, s: int, p: int) -> bool:
        """The individual s can take no new value of p of any class: the way is forbidden in
        this attempt, the domain says so (no_new_value), or p's universal fillers are all at
        their maximum."""
        if (s, p) in self.forbidden:
            return True
        if self.no_new_value is not None and self.no_new_value(s, p):
            return True
        return self._saturated(s, p)

    def forbid(self, s: int, p: int) -> None:
        """Forbid one more way in this attempt (a dead end found before it is taken, see
        Planner.dead_end); what was derived while it was open is derived again."""
        self.forbidden = self.forbidden | {(s, p)}
        self._c = _Caches(self.store.version)

    def allow(self, s: int, p: int) -> None:
        """Take back :meth:`forbid` (the requirement the way was a dead end for is met)."""
        if (s, p) in self.forbidden:
            self.forbidden = self.forbidden - {(s, p)}
            self._c = _Caches(self.store.version)

    def _saturated(self, s: int, p: int) -> bool:
        """Every value of p on s must be in ``C1 ⊔ … ⊔ Cn`` (a universal restriction on p or a
        super-property), and s already has the maximum number of values in each Ci: any new
        value would exceed one of the maxima (a connection ``needsAffordance only (A ⊔ B)`` that
        consumes exactly one A and one B and has both needs nothing more)."""
        c = self._cache()
        key = ("sat", s, p)
        r = c.spec.get(key)
        if r is not None:
            return r
        c.spec[key] = False
        r = False
        for ty in self.types(s):
            for q, members in self._caps(ty, p):
                if all(self._at_max(s, q, m) for m in members):
                    r = True
                    break
            if r:
                break
        c.spec[key] = r
        return r

    def _caps(self, ty, p: int) -> tuple:
        """The universal restrictions of class ty on p or a super-property whose filler is a
        named class or a union of named classes, as (property, members) (TBox only; cached)."""
        key = (ty, p)
        r = self._caps_cache.get(key)
        if r is None:
            tb = self.tbox
            out = []
            for res in tb.restrictions(ty):
                if type(res) is not Only or not tb.is_subproperty(p, res.prop):
                    continue
                f = res.filler
                members = f.members if type(f) is Or else (f,)
                if all(type(m) is Named for m in members):
                    out.append((res.prop, members))
            r = self._caps_cache[key] = tuple(out)
        return r

    def _at_max(self, s: int, p: int, m) -> bool:
        hi = self.card_on_subject(s, p, m)[1]
        return hi is not None and self.count(s, p, m) >= hi

    # ------------------------------------------------------------------ §4.2 specializability
    def specializable(self, s, d, outer: bool = True) -> bool:
        """s ≫ d: s (an individual id or a class expression) can be specialized to d."""
        if type(s) is int:
            c = self._c
            if c.version != self.store.version:
                c = self._cache()
            key = (s, d, outer)
            r = c.spec.get(key)
            if r is None:
                c.spec[key] = False
                r = c.spec[key] = self._spec(s, d, outer)
            return r
        key = (s, d, outer)
        r = self._cls_spec_cache.get(key)
        if r is None:
            self._cls_spec_cache[key] = False
            r = self._cls_spec_cache[key] = self._spec(s, d, outer)
        return r

    def _spec(self, s, d, outer: bool) -> bool:
        tb = self.tbox
        ind = type(s) is int
        if outer:
            if s == d:
                return True
            if ind:
                if self.is_instance(s, d):
                    return True
            elif tb.is_subclass(s, d):
                return True
        if s == self.THING:
            return True
        td = type(d)
        if td is Named:
            return self._spec_named(s, d)
        if td is OneOf:
            if ind:
                return s in d.items
            return any(self.specializable(i, s) for i in d.items)
        if td in (Some, Only, Value, Card) and not ind and type(s) in (Some, Only, Value, Card):
            return self._spec_restriction_pair(s, d)
        if td is Only:
            if not ind:
                return True
            return all(self.specializable(o, d.filler, outer=False) for o in self.values(s, d.prop))
        if td is Some:
            if ind and self._some_value_specializable(s, d):
                return True
            return self.decomposable(s, d.prop, d.filler, 1) and self._range_checks(s, d.prop, d.filler)
        if td is Card:
            c = self.count(s, d.prop, d.filler) if ind else 0
            if d.min <= c and (d.max is None or c <= d.max):
                return True
            if c < d.min:
                return self.decomposable(s, d.prop, d.filler, d.min - c) and self._range_checks(s, d.prop, d.filler)
            return False
        if td is Value:
            o = d.value
            if ind and o in self.values(s, d.prop):
                return True
            ots = self.types(o)
            otype = ots[0] if ots else self.THING
            if not self.decomposable(s, d.prop, otype, 1):
                return False
            if ind and not self.terms.is_literal(o):
                # the other side must have room too: o takes s as a value of the inverse
                for st in self.most_specific_types(s) or [self.THING]:
                    if not self.decomposable(o, inv(d.prop), st, 1):
                        return False
            if not all(self.specializable(o, r) for r in self.ranges(s, d.prop)):
                return False
            return all(self.specializable(s, r) for r in self.range_on_subject(o, inv(d.prop)))
        if td is And:
            return all(self.specializable(s, m) for m in d.members)
        if td is Or:
            return any(self.specializable(s, m) for m in d.members)
        if td is Not:
            if ind:
                return not self.is_instance(s, d.arg)
            return not tb.is_subclass(s, d.arg)
        return False

    def _some_value_specializable(self, s: int, d: Some) -> bool:
        """Can some value of d.prop on s be specialised to d.filler? The scan starts at the value
        that could last time (the witness) and goes round: a hub part whose first k affordances
        are taken costs one test per step, not k."""
        vals = self.values(s, d.prop)
        n = len(vals)
        if not n:
            return False
        key = (s, d)
        start = self._witness.get(key, 0)
        if start >= n:
            start = 0
        f = d.filler
        for k in range(n):
            i = start + k
            if i >= n:
                i -= n
            if self.specializable(vals[i], f, outer=False):
                self._witness[key] = i
                return True
        return False

    def _range_checks(self, s, p: int, f) -> bool:
        """Forward ρ(P, s) and backward ρ(P⁻, F) checks of §4.2."""
        for r in self.ranges(s, p):
            if r != self.THING and not self.specializable(f, r):
                return False
        return not any(r != self.THING and not self.specializable(s, r) for r in self.range_on_class(f, inv(p)))

    def _spec_named(self, s, d: Named) -> bool:
        tb = self.tbox
        if type(s) is int:
            for t in self.most_specific_types(s):
                if tb.is_subclass(d, t):
                    return True
                if self.options.abox_rule == "paper" and self._common_subclass(t, d):
                    return True
            return False
        ts = type(s)
        if ts in (Some, Only, Card) and (ts is not Card or s.min > 0):
            f = s.filler
            if not all(x == self.THING or self.specializable(x, f) for x in self.range_on_class(d, s.prop)):
                return False
            return all(y == self.THING or self.specializable(y, d) for y in self.range_on_class(f, inv(s.prop)))
        if ts is And:
            return all(self.specializable(m, d) for m in s.members)
        if ts is Or:
            return any(self.specializable(m, d) for m in s.members)
        if ts is OneOf:
            return any(self.specializable(i, d) for i in s.items)
        if tb.is_subclass(d, s):
            return True
        return self._common_subclass(s, d)

    def _common_subclass(self, a, b: Named) -> bool:
        if type(a) is not Named:
            return False
        tb = self.tbox
        subs_b = tb.named_subclass_set(b.id)
        return any(x in subs_b for x in tb.named_subclasses(a.id))

    def _spec_restriction_pair(self, s, d) -> bool:
        tb = self.tbox
        if not tb.is_subproperty(d.prop, s.prop):
            return False
        ts, td = type(s), type(d)
        if ts is not td:
            return False
        if ts is Value:
            return s.value == d.value
        if ts is Card:
            if s.min > d.min:
                return False
            if s.max is not None and (d.max is None or s.max < d.max):
                return False
        return self.specializable(s.filler, d.filler)

    # ------------------------------------------------------------------ §4.3 satisfied up to
    def up_to(self, s: int, d) -> list:
        """Every frontier statement at which s fails to satisfy d (empty when s ≫ d fails)."""
        return [e for e, _loc in self.up_to_local(s, d)]

    def up_to_local(self, s: int, d, nested: bool = False) -> list:
        """:meth:`up_to` with, for each frontier statement, the restriction it answers locally:
        ``(individual, restriction)`` of the innermost conjunct it came from (``(s, d)`` when d
        has no conjunction on the way). An agenda item stays valid while its local restriction
        still has it on its frontier, so its check does not re-derive every other conjunct."""
        return [(e, loc) for e, loc, _inner in self.up_to_routes(s, d, nested)]

    def up_to_routes(self, s: int, d, nested: bool = False) -> list:
        """:meth:`up_to_local` with the route of each frontier statement: ``inner`` is the
        innermost ``(value, filler)`` the derivation descended to through nested existentials
        below the local restriction (the free hole of a panel that a new connection will take),
        or None. While the local restriction is still unmet, an item is valid as long as its
        route's requirement still has it on its frontier (:meth:`is_instance`, Planner.valid): the
        check costs the same however many other values the route passed by."""
        c = self._cache()
        key = (s, d, nested)
        r = c.upto.get(key)
        if r is None:
            if not self.specializable(s, d):
                r = ()
            else:
                out: list = []
                saved, saved_inner = self._loc, self._inner
                self._loc, self._inner = (s, d), None
                try:
                    # nested: d is evaluated as a part of a larger requirement (no top-level
                    # quirks: an existential that one value satisfies needs nothing more)
                    self._up(s, d, out, 1 if nested else 0)
                finally:
                    self._loc, self._inner = saved, saved_inner
                first: dict = {}
                for e, loc, inner in out:
                    if e not in first:
                        first[e] = (loc, inner)
                r = tuple((e, loc, inner) for e, (loc, inner) in first.items())
            c.upto[key] = r
        return list(r)

    def _some_both_ends(self, s: int, d: Some):
        steps: list[int] = []
        f: ClassExpr = d
        while type(f) is Some:
            if self._told_chain(f.prop):
                return None
            steps.extend(self._expand_chain(f.prop))
            f = f.filler
        if type(f) is Named and len(steps) > 1:
            return self._chain_some(s, steps, f)
        return None

    def _told_chain(self, p: int) -> bool:
        """Has a chain property on p's way told values of its own (``linksAssemblage`` triples
        asserted beside the chain)? Then only :meth:`values` sees them all."""
        tb = self.tbox
        chain = tb.chain(p)
        if not chain:
            return False
        subjects_of = self.store.subjects_of_property
        for form in tb.equivalent_forms(p):
            for q in tb.subprops(form):
                if next(iter(subjects_of(q if q >= 0 else inv(q))), None) is not None:
                    return True
        return any(self._told_chain(st) for st in chain)

    def _chain_some(self, s: int, steps: list, filler: Named):
        """``s : p1 some (p2 some … (pk some filler))`` (a chain existential, or nested ones),
        searched from s forwards and from the filler's instances backwards until the two
        frontiers meet (expanding the smaller one first); None when the filler's instances cannot
        be listed from the store (definitions, range typing) or a step has class-level values
        (hasValue) that only the forward direction sees."""
        if not self._backward_ok(filler, steps):
            return None
        subjects, rdf_type = self.store.subjects, self.RDF_TYPE
        told = 0
        for c in self.tbox.named_subclasses(filler.id):  # (a class with N sub-classes: stops early)
            told += len(subjects(rdf_type, c))
            if told > _BACKWARD_MAX:
                return None  # many instances: the forward walk is the cheaper one
        back: dict[int, None] = dict.fromkeys(self.iter_instances(filler))
        fwd: dict[int, None] = {s: None}
        i, j = 0, len(steps)
        values = self.values
        while i < j:
            if not fwd or not back:
                return False
            if len(fwd) <= len(back):
                nxt: dict[int, None] = {}
                for x in fwd:
                    nxt.update(dict.fromkeys(values(x, steps[i])))
                fwd, i = nxt, i + 1
            else:
                nxt = {}
                for y in back:
                    nxt.update(dict.fromkeys(values(y, inv(steps[j - 1]))))
                back, j = nxt, j - 1
        small, big = (fwd, back) if len(fwd) <= len(back) else (back, fwd)
        return any(x in big for x in small)

    def _backward_ok(self, filler: Named, steps: list) -> bool:
        # owl:Thing: every individual is an instance, typed or not, and the store lists only the
        # typed ones (issue 20: ``u some (w some Thing)`` was false for an untyped end)
        if filler == self.THING or self._has_definitions(filler) or filler in self._range_typed():
            return False
        key = tuple(steps)
        r = self._backward.get(key)
        if r is None:
            tb = self.tbox
            hv = self._has_value_props()
            bases = {st if st >= 0 else inv(st) for st in steps}
            r = self._backward[key] = not any(
                tb.is_subproperty(q, b) or tb.is_subproperty(q, inv(b)) for q in hv for b in bases)
        return r

    def _range_typed(self) -> frozenset:
        """Classes an individual can be in through the range of a property it is a value of."""
        if self._ranges_all is None:
            # the union of every property's range_supers: the supers of every declared range
            tb = self.tbox
            out: set = set()
            for rs in tb._ranges.values():
                for r in rs:
                    out.update(tb.supers(r))
            self._ranges_all = frozenset(out)
        return self._ranges_all

    def _has_value_props(self) -> set:
        if self._hv is None:
            st, terms = self.store, self.terms
            hv, onp = terms.find_iri(OWL + "hasValue"), terms.find_iri(OWL + "onProperty")
            self._hv = set()
            if hv is not None and onp is not None:
                for node, _p, _o in st.match(None, hv, None):
                    self._hv.update(st.objects(node, onp))
        return self._hv

    def _up(self, s: int, d, out: list, depth: int) -> None:
        if depth > _MAX_DEPTH:
            return
        t = type(d)
        tb = self.tbox
        if t is Named:
            if not self.is_instance(s, d):
                out.append(self._at_loc(Classify(s, d)))
            return
        if t is And:
            saved, saved_inner = self._loc, self._inner
            for m in d.members:
                if is_restriction(m):
                    self._loc, self._inner = (s, m), None
                self._up(s, m, out, depth + 1)
                self._loc, self._inner = saved, saved_inner
            return
        if t is Or:
            if any(self.is_instance(s, m) for m in d.members):
                return
            for m in d.members:
                if self.specializable(s, m):
                    self._up(s, m, out, depth + 1)
            return
        if t in (Some, Only, Value, Card):
            chain = tb.chain(d.prop)
            if chain:
                if t is Some and depth > 0 and self.is_instance(s, d):
                    return  # a nested existential already met (see the Some case below)
                self._up(s, self.unwrap_chain(d), out, depth + 1)
                return
        if t is Value:
            if d.value not in self.values(s, d.prop):
                out.append(self._at_loc(Specify(s, d.prop, Individual(d.value), 1)))
            return
        if t is Only:
            for o in self.values(s, d.prop):
                if not self.is_instance(o, d.filler):
                    if self.specializable(o, d.filler, outer=False):
                        self._up(o, d.filler, out, depth + 1)
                    else:
                        out.append(self._at_loc(Detach(s, d.prop, Individual(o), 1)))
            return
        if t is Some:
            vals = self.values(s, d.prop)
            if depth > 0 and self.is_instance(s, d):
                # a nested existential that one value satisfies: the other values are alternatives,
                # not needs (at the top level the reference's inner-rule quirk is kept, §2.3)
                return
            if depth > 0:
                # nested: the first value that can be specialised stands for all (see below)
                seq = list(reversed(vals)) if self.reverse_alternatives else vals
                res = self.reserved
                first = None
                if res:
                    # prefer a value no other agenda item is already built around (N screws
                    # to place get N different holes, not all the first free one)
                    first = self._first_unreserved(s, d, vals, seq, res)
                if first is None:
                    first = next((o for o in seq if self.specializable(o, d.filler, outer=False)), None)
                os_ = [] if first is None else [first]
            else:
                os_ = [o for o in vals if self.specializable(o, d.filler, outer=False)]
                if self.reverse_alternatives:
                    os_.reverse()
            if os_:
                # a nested existential is met by any one of its values: the first one that can be
                # specialised stands for all of them (one frontier per requirement, not one per
                # candidate: a panel with N free holes and N screws to place gives N items, not
                # N²); the top level keeps every value, as the reference does
                if depth > 0:
                    saved_inner, self._inner = self._inner, (os_[0], d.filler)
                    try:
                        self._up(os_[0], d.filler, out, depth + 1)
                    finally:
                        self._inner = saved_inner
                else:
                    for o in os_:
                        self._up(o, d.filler, out, depth + 1)
            elif depth == 0 or (self.decomposable(s, d.prop, d.filler, 1) and self._range_checks(s, d.prop, d.filler)):
                out.append(self._at_loc(Specify(s, d.prop, d.filler, 1)))
            return
        if t is Card:
            if d.qualified_minmax and self.options.qualified_minmax == "ignore":
                return
            vals = self.values(s, d.prop)
            inst = [v for v in vals if self.is_instance(v, d.filler)]
            c = len(inst)
            if c < d.min:
                if not self.specializable(s, Some(d.prop, d.filler)):
                    return
                cands = [o for o in vals if o not in inst and self.specializable(o, d.filler, outer=False)]
                for o in cands:
                    self._up(o, d.filler, out, depth + 1)
                n = d.min - c - len(cands)
                if n > 0:
                    out.append(self._at_loc(Specify(s, d.prop, d.filler, n)))
            elif d.max is not None and c > d.max:
                n = c - d.max if self.options.detach_count == "excess" else c
                out.append(self._at_loc(Detach(s, d.prop, d.filler, n)))
            else:
                for o in self.asserted_values(s, d.prop):
                    if self.is_instance(o, d.filler):
                        self._up(o, d.filler, out, depth + 1)
            return
        # complements and enumerations: nothing (reference, paper-era)

    def _first_unreserved(self, s: int, d: Some, vals: tuple, seq, res: dict):
        """The first value in ``seq`` that no agenda item has reserved and that can be
        specialised to d's filler, or None. The reserved values met are marked per (s, property)
        (:mod:`owlassembly.nextfree`): while no reservation is released they stay reserved
        (reservations only grow), and later scans jump over them, whatever the filler and the
        belief state — the marks say "reserved", nothing about the filler. Kept for as long as
        the same values (s's own triples unchanged: the same tuple) are scanned. N items, each
        placing its own kind of screw in a panel of N holes, cost N tests, not N²."""
        key = (s, d.prop, self.reverse_alternatives)
        marks = self._reserved_marks
        epoch = self.reserved_epoch
        hint = marks.get(key)
        if hint is None or hint[0] is not res or hint[1] != epoch or hint[2] is not vals:
            hint = marks[key] = (res, epoch, vals, nextfree.pointers(len(seq)))
        jump = hint[3]
        f = d.filler
        spec = self.specializable
        n = len(seq)
        i = nextfree.first_unmarked(jump, 0)
        while i < n:
            o = seq[i]
            if res.get(o):
                nextfree.mark(jump, i)
            elif spec(o, f, outer=False):
                return o
            i = nextfree.first_unmarked(jump, i + 1)
        return None

    def _at_loc(self, e) -> tuple:
        return (e, self._loc, self._inner)

    def expand_chain(self, p: int) -> list[int]:
        """A chain property as a flat list of non-chain steps (inverse chains reversed and
        inverted)."""
        return list(self._expand_chain(p))

    def _expand_chain(self, p: int) -> tuple[int, ...]:
        """:meth:`expand_chain`, computed once per TBox."""
        r = self._expanded.get(p)
        if r is None:
            c = self.tbox.chain(p)
            if not c:
                r = (p,)
            else:
                out: list[int] = []
                for step in c:
                    out.extend(self._expand_chain(step))
                r = tuple(out)
            self._expanded[p] = r
        return r

    def unwrap_chain(self, r):
        """Rewrite a restriction on a chain property into nested existentials (reference §2.4)."""
        steps = self._expand_chain(r.prop)
        t = type(r)
        if t is Card and r.min >= 2 and not r.qualified_minmax:
            # "at least n distinct values" can only be produced where the chain branches: put the
            # count on the last step that is not functional (for hasPart: needsAffordance, since a
            # connection uses one affordance per part contribution and an affordance has one part).
            # The reference form (count on the last step) is kept for n <= 1, where both agree.
            k = max((i for i, st in enumerate(steps) if not self.tbox.is_functional(st)), default=len(steps) - 1)
            inner = r.filler
            for st in reversed(steps[k + 1:]):
                inner = Some(st, inner)
            inner = Card(steps[k], r.min, None, inner)
            for st in reversed(steps[:k]):
                inner = Some(st, inner)
            return inner
        last = steps[-1]
        if t is Some:
            inner = Some(last, r.filler)
        elif t is Only:
            inner = Only(last, r.filler)
        elif t is Value:
            inner = Value(last, r.value)
        else:
            inner = Card(last, r.min, r.max, r.filler, r.qualified_minmax)
        for step in reversed(steps[:-1]):
            inner = Some(step, inner)
        return inner


__all__ = ["Individual", "Individuals", "Options", "Reasoner"]
