"""The frozen TBox: class expressions compiled from RDF once, closures precomputed.

Semantics follow the reference reasoner (reference §2.0): the class closure is the transitive
closure of rdfs:subClassOf, with owl:equivalentClass counted as a sub-class edge in both
directions; named classes are never classified from their restrictions.
"""

from __future__ import annotations

from collections import Counter
from functools import lru_cache

from . import vocab as V
from .classexpr import INF, And, Card, Named, Not, OneOf, Only, Or, Some, Value, and_of, inv, is_restriction, or_of
from .store import TripleStore
from .terms import Literal, TermTable

_CACHED: list[str] = []


def _cached(fn):
    """Memoise a method per TBox instance: ``__init__`` replaces it on the instance with an
    ``lru_cache`` of the bound method. (``@lru_cache`` on the method itself would be one cache
    for the class, keyed on ``self``, keeping every TBox and its store alive for the process.)"""
    _CACHED.append(fn.__name__)
    return fn


# constructs that appear in OWL files but that the planner cannot evaluate
_UNSUPPORTED_PREDICATES = {
    V.OWL + "hasSelf": "hasSelf restriction", V.OWL + "disjointUnionOf": "disjoint union",
    V.OWL + "hasKey": "hasKey axiom", V.OWL + "withRestrictions": "datatype facet restriction",
    V.OWL + "datatypeComplementOf": "datatype complement", V.OWL + "onProperties": "n-ary restriction",
    V.OWL + "propertyDisjointWith": "disjoint properties",
}


class TBox:
    """Class and property model over one store. Build it after loading; it does not change while
    planning (run-time expressions are plain values and need no node)."""

    def __init__(self, terms: TermTable, store: TripleStore) -> None:
        for name in _CACHED:  # per-instance caches (freed with the TBox)
            setattr(self, name, lru_cache(maxsize=None)(getattr(self, name)))
        self.terms = terms
        self.store = store
        t = terms.iri
        self.RDF_TYPE = t(V.RDF_TYPE)
        self.SUBCLASS = t(V.RDFS_SUBCLASSOF)
        self.SUBPROP = t(V.RDFS_SUBPROPERTYOF)
        self.EQCLASS = t(V.OWL_EQUIVALENT_CLASS)
        self.EQPROP = t(V.OWL_EQUIVALENT_PROPERTY)
        self.THING_ID = t(V.OWL_THING)
        self.THING = Named(self.THING_ID)
        self.NOTHING = Named(t(V.OWL_NOTHING))
        self.NAMED_INDIVIDUAL = t(V.OWL_NAMED_INDIVIDUAL)
        self.INVERSE_OF = t(V.OWL_INVERSE_OF)
        self._ids = {k: t(v) for k, v in {
            "first": V.RDF_FIRST, "rest": V.RDF_REST, "nil": V.RDF_NIL,
            "onProperty": V.OWL_ON_PROPERTY, "onClass": V.OWL_ON_CLASS, "onDataRange": V.OWL_ON_DATARANGE,
            "some": V.OWL_SOME, "all": V.OWL_ALL, "hasValue": V.OWL_HAS_VALUE,
            "card": V.OWL_CARDINALITY, "min": V.OWL_MIN_CARDINALITY, "max": V.OWL_MAX_CARDINALITY,
            "qcard": V.OWL_QUALIFIED_CARDINALITY, "qmin": V.OWL_MIN_QUALIFIED_CARDINALITY,
            "qmax": V.OWL_MAX_QUALIFIED_CARDINALITY, "and": V.OWL_INTERSECTION_OF, "or": V.OWL_UNION_OF,
            "not": V.OWL_COMPLEMENT_OF, "oneOf": V.OWL_ONE_OF, "chain": V.OWL_PROPERTY_CHAIN,
            "domain": V.RDFS_DOMAIN, "range": V.RDFS_RANGE, "Class": V.OWL_CLASS,
            "Restriction": V.OWL_RESTRICTION, "disjoint": V.OWL_DISJOINT_WITH,
            "AllDisjoint": V.OWL_ALL_DISJOINT_CLASSES, "members": V.OWL_MEMBERS,
            "ObjectProperty": V.OWL_OBJECT_PROPERTY, "DatatypeProperty": V.OWL_DATATYPE_PROPERTY,
            "AnnotationProperty": V.OWL_ANNOTATION_PROPERTY,
            "Functional": V.OWL_FUNCTIONAL, "InverseFunctional": V.OWL_INVERSE_FUNCTIONAL,
            "Transitive": V.OWL_TRANSITIVE, "Symmetric": V.OWL_SYMMETRIC,
        }.items()}
        self.profile: Counter[str] = Counter()
        self.unsupported: list[str] = []
        self.problems: list[str] = []
        self._expr_of: dict[int, object] = {}
        self._nodes_of: dict[object, list[int]] = {}
        self._compile()

    # ------------------------------------------------------------------ compilation
    def _list(self, node: int) -> list[int]:
        out, seen = [], set()
        first, rest, nil = self._ids["first"], self._ids["rest"], self._ids["nil"]
        while node != nil and node not in seen:
            seen.add(node)
            f = self.store.first_object(node, first)
            if f is None:
                self.problems.append(f"malformed rdf:List at {self.terms.text(node)}")
                break
            out.append(f)
            nxt = self.store.first_object(node, rest)
            if nxt is None:
                break
            node = nxt
        return out

    def prop_ref(self, node: int) -> int:
        """A property node as a property reference (blank ``[owl:inverseOf P]`` nodes become ~P)."""
        if self.terms.is_bnode(node):
            q = self.store.first_object(node, self.INVERSE_OF)
            if q is not None:
                self.profile["anonymous inverse property"] += 1
                return inv(self.prop_ref(q))
        return node

    def expr(self, node: int, _stack: frozenset = frozenset()):
        """The class expression a node denotes (named IRIs are :class:`Named`)."""
        e = self._expr_of.get(node)
        if e is not None:
            return e
        if not self.terms.is_bnode(node) or node in _stack:
            e = Named(node)
        else:
            e = self._compile_bnode(node, _stack | {node})
        self._expr_of[node] = e
        self._nodes_of.setdefault(e, []).append(node)
        return e

    def _compile_bnode(self, node: int, stack: frozenset):
        ids, st = self._ids, self.store
        get = st.first_object
        prop = get(node, ids["onProperty"])
        if prop is not None:
            p = self.prop_ref(prop)
            cls_node = get(node, ids["onClass"]) or get(node, ids["onDataRange"])
            filler = self.expr(cls_node, stack) if cls_node is not None else self.THING
            v = get(node, ids["some"])
            if v is not None:
                self.profile["someValuesFrom"] += 1
                return Some(p, self.expr(v, stack))
            v = get(node, ids["all"])
            if v is not None:
                self.profile["allValuesFrom"] += 1
                return Only(p, self.expr(v, stack))
            v = get(node, ids["hasValue"])
            if v is not None:
                self.profile["hasValue"] += 1
                return Value(p, v)
            for key, kind in (("card", "exact"), ("qcard", "exact"), ("min", "min"), ("qmin", "min"),
                              ("max", "max"), ("qmax", "max")):
                v = get(node, ids[key])
                if v is None:
                    continue
                term = self.terms.term(v)
                try:
                    if type(term) is not Literal:
                        raise ValueError("not a literal")
                    n = int(term.lexical.strip())
                except ValueError:
                    self.problems.append(f"cardinality {self.terms.text(v)} of restriction "
                                         f"{self.terms.text(node)} is not a number")
                    n = 0
                qualified = key.startswith("q")
                self.profile[{"card": "cardinality", "qcard": "qualifiedCardinality", "min": "minCardinality",
                              "qmin": "minQualifiedCardinality", "max": "maxCardinality",
                              "qmax": "maxQualifiedCardinality"}[key]] += 1
                lo, hi = (n, n) if kind == "exact" else (n, INF) if kind == "min" else (0, n)
                return Card(p, lo, hi, filler, qualified_minmax=qualified and kind != "exact")
            for pred, what in _UNSUPPORTED_PREDICATES.items():
                if get(node, self.terms.iri(pred)) is not None:
                    self.unsupported.append(f"{what} on {self.terms.text(prop)} (node {self.terms.text(node)})")
                    return Named(node)
            self.problems.append(f"restriction {self.terms.text(node)} on {self.terms.text(prop)} has no "
                                 "someValuesFrom/allValuesFrom/hasValue/cardinality")
            return Named(node)
        v = get(node, ids["and"])
        if v is not None:
            self.profile["intersectionOf"] += 1
            ms = self._list(v)
            return and_of(*[self.expr(m, stack) for m in ms]) if ms else self.THING
        v = get(node, ids["or"])
        if v is not None:
            self.profile["unionOf"] += 1
            ms = self._list(v)
            return or_of(*[self.expr(m, stack) for m in ms]) if ms else self.NOTHING
        v = get(node, ids["not"])
        if v is not None:
            self.profile["complementOf"] += 1
            return Not(self.expr(v, stack))
        v = get(node, ids["oneOf"])
        if v is not None:
            self.profile["oneOf"] += 1
            return OneOf(tuple(self._list(v)))
        return Named(node)

    def _compile(self) -> None:
        st, ids = self.store, self._ids
        # -- class graph ------------------------------------------------------------------
        up: dict[int, list[int]] = {}
        for s, _, o in st.match(None, self.SUBCLASS, None):
            up.setdefault(s, []).append(o)
        for s, _, o in st.match(None, self.EQCLASS, None):
            self.profile["equivalentClass"] += 1
            up.setdefault(s, []).append(o)
            up.setdefault(o, []).append(s)
        self._up = up
        class_nodes: dict[int, None] = {}
        for s, os_ in up.items():
            class_nodes[s] = None
            for o in os_:
                class_nodes[o] = None
        for s in st.subjects(self.RDF_TYPE, ids["Class"]):
            class_nodes[s] = None
        for s in st.subjects(self.RDF_TYPE, ids["Restriction"]):
            class_nodes[s] = None
        for n in class_nodes:
            self.expr(n)
        self.named_classes = [n for n in class_nodes if self.terms.is_iri(n)]
        # named sub-class index (for leaves and common sub-classes)
        self._named_subs: dict[int, list[int]] = {}
        for c in self.named_classes:
            for sup in self._sup_nodes(c):
                if self.terms.is_iri(sup):
                    self._named_subs.setdefault(sup, []).append(c)
        # -- properties -------------------------------------------------------------------
        pu: dict[int, list[int]] = {}
        for s, _, o in st.match(None, self.SUBPROP, None):
            pu.setdefault(s, []).append(o)
        for s, _, o in st.match(None, self.EQPROP, None):
            pu.setdefault(s, []).append(o)
            pu.setdefault(o, []).append(s)
        self._pup = pu
        self._psub: dict[int, list[int]] = {}
        props: dict[int, None] = {}
        for kind in ("ObjectProperty", "DatatypeProperty", "Functional", "InverseFunctional", "Transitive",
                     "Symmetric"):
            for s in st.subjects(self.RDF_TYPE, ids[kind]):
                if self.terms.is_iri(s):
                    props[s] = None
        for s, os_ in pu.items():
            props[s] = None
            for o in os_:
                props[o] = None
        self.object_properties = set(st.subjects(self.RDF_TYPE, ids["ObjectProperty"]))
        self.datatype_properties = set(st.subjects(self.RDF_TYPE, ids["DatatypeProperty"]))
        self.properties = list(props)
        for p in self.properties:
            for q in self.superprops(p):
                self._psub.setdefault(q, []).append(p)
        self.functional = set(st.subjects(self.RDF_TYPE, ids["Functional"]))
        self.inverse_functional = set(st.subjects(self.RDF_TYPE, ids["InverseFunctional"]))
        self.transitive = set(st.subjects(self.RDF_TYPE, ids["Transitive"]))
        self.symmetric = set(st.subjects(self.RDF_TYPE, ids["Symmetric"]))
        for k, members in (("FunctionalProperty", self.functional),
                           ("InverseFunctionalProperty", self.inverse_functional),
                           ("TransitiveProperty", self.transitive), ("SymmetricProperty", self.symmetric)):
            if members:
                self.profile[k] = len(members)
        # named inverses (both directions); blank inverse nodes are handled by prop_ref
        self._inverses: dict[int, list[int]] = {}
        for s, _, o in st.match(None, self.INVERSE_OF, None):
            if self.terms.is_iri(s) and self.terms.is_iri(o):
                self._inverses.setdefault(s, []).append(o)
                self._inverses.setdefault(o, []).append(s)
                self.profile["inverseOf"] += 1
        self._chains: dict[int, tuple[int, ...]] = {}
        for s, _, o in st.match(None, ids["chain"], None):
            if self.terms.is_iri(s):
                self._chains[s] = tuple(self.prop_ref(x) for x in self._list(o))
                self.profile["propertyChainAxiom"] += 1
        self._domains: dict[int, list] = {}
        self._ranges: dict[int, list] = {}
        for s, _, o in st.match(None, ids["range"], None):
            self._ranges.setdefault(s, []).append(self.expr(o))
        for s, _, o in st.match(None, ids["domain"], None):
            self._domains.setdefault(s, []).append(self.expr(o))
        # disjointness (for the lint)
        self.disjoint_pairs: list[tuple[object, object]] = []
        for s, _, o in st.match(None, ids["disjoint"], None):
            self.disjoint_pairs.append((self.expr(s), self.expr(o)))
        for ax in st.subjects(self.RDF_TYPE, ids["AllDisjoint"]):
            m = st.first_object(ax, ids["members"])
            if m is not None:
                ms = [self.expr(x) for x in self._list(m)]
                self.disjoint_pairs.extend((a, b) for i, a in enumerate(ms) for b in ms[i + 1:])
        if self.disjoint_pairs:
            self.profile["disjointWith"] = len(self.disjoint_pairs)
        for pred, what in _UNSUPPORTED_PREDICATES.items():
            pid = self.terms.find_iri(pred)
            if pid is not None:
                for s, _, _o in st.match(None, pid, None):
                    where = self.terms.text(s)
                    msg = f"{what} at {where}"
                    # skip restrictions already reported while compiling ("... (node N)")
                    if msg not in self.unsupported and not any(u.startswith(what) and f"(node {where})" in u
                                                               for u in self.unsupported):
                        self.unsupported.append(msg)

    # ------------------------------------------------------------------ classes
    def _sup_nodes(self, node: int) -> list[int]:
        out: dict[int, None] = {node: None}
        stack = [node]
        up = self._up
        while stack:
            n = stack.pop()
            for m in up.get(n, ()):
                if m not in out:
                    out[m] = None
                    stack.append(m)
        return list(out)

    @_cached
    def supers(self, e) -> tuple:
        """Every class expression e is (told) a sub-class of, e itself first; owl:Thing excluded."""
        nodes = self._nodes_of.get(e)
        if not nodes:
            if type(e) is Named:
                nodes = [e.id]
            else:
                return (e,)
        out: dict[object, None] = {e: None}
        for n in nodes:
            for m in self._sup_nodes(n):
                x = self.expr(m)
                if x != self.THING:
                    out[x] = None
        return tuple(out)

    @_cached
    def super_set(self, e) -> frozenset:
        """:meth:`supers` as a set, for membership tests in the hot paths."""
        return frozenset(self.supers(e))

    @_cached
    def definitions(self, e) -> tuple:
        """The anonymous super-classes of e that are also sub-classes of e (its owl:equivalentClass
        definitions; the closure holds those edges in both directions), in :meth:`supers` order."""
        return tuple(x for x in self.supers(e)[1:] if type(x) is not Named and e in self.super_set(x))

    @_cached
    def range_supers(self, p: int) -> frozenset:
        """Every class a value of p is in through the declared ranges of p (union of their supers)."""
        out: set = set()
        for r in self.declared_ranges(p):
            out.update(self.supers(r))
        return frozenset(out)

    @_cached
    def restrictions(self, e) -> tuple:
        """Restrictions among e's super-classes (e itself included when it is one)."""
        return tuple(x for x in self.supers(e) if is_restriction(x))

    @_cached
    def cards_by_filler(self, e) -> dict:
        """The cardinality restrictions among :meth:`restrictions` of e, by filler (a class with
        one ``exactly 1`` restriction per required sub-assemblage has N of them)."""
        out: dict = {}
        for x in self.restrictions(e):
            if type(x) is Card:
                out.setdefault(x.filler, []).append(x)
        return {k: tuple(v) for k, v in out.items()}

    def named_subclasses(self, cid: int) -> list[int]:
        """Named classes X with X ⊑ cid (cid included)."""
        return self._named_subs.get(cid, [cid])

    @_cached
    def named_subclass_set(self, cid: int) -> frozenset[int]:
        """:meth:`named_subclasses` as a set, for membership tests."""
        return frozenset(self.named_subclasses(cid))

    @_cached
    def leaves(self, cid: int) -> tuple[int, ...]:
        """Terminal named sub-classes of a named class (the class itself when it has none)."""
        subs = self.named_subclasses(cid)
        out = [x for x in subs if len(self.named_subclasses(x)) <= 1 or
               all(y == x for y in self.named_subclasses(x))]
        return tuple(out) if out else (cid,)

    @_cached
    def is_subclass(self, a, b) -> bool:
        """owl_subclass_of: told sub-class, or a is an intersection with a member ⊑ b, or b is a
        union with a member that a is ⊑ of."""
        if a == b or b == self.THING:
            return True
        if b in self.super_set(a):
            return True
        ta = type(a)
        if ta is And and any(self.is_subclass(m, b) for m in a.members):
            return True
        return type(b) is Or and any(self.is_subclass(a, m) for m in b.members)

    def most_specific(self, exprs) -> list:
        """owl_most_specific: in list order, each e that no other listed class is a sub-class of;
        owl:Thing only if nothing else qualifies."""
        xs = list(dict.fromkeys(exprs))
        out = []
        if len(xs) > 8:
            # o ⊑ e for e not a union exactly when e is in o's closure (its supers, and for an
            # intersection its members' closures): the dominated ones come from one pass over the
            # closures (N classes: not N² subsumption tests); unions are tested directly
            closures: dict = {}

            def closure(x) -> frozenset:
                c = closures.get(x)
                if c is None:
                    c = self.super_set(x)
                    if type(x) is And:
                        c = c.union(*(closure(m) for m in x.members))
                    closures[x] = c
                return c

            def sub(a, b) -> bool:
                return b in closure(a) or (type(b) is Or and self.is_subclass(a, b))

            present = set(xs)
            unions = [e for e in xs if type(e) is Or]
            dominated: set = set()
            for o in xs:
                if o == self.THING:
                    continue  # every class is ⊑ owl:Thing: it dominates none
                cl = closure(o)
                for e in present.intersection(cl):
                    if e != o and not sub(e, o):
                        dominated.add(e)
                for e in unions:
                    if e != o and e not in cl and self.is_subclass(o, e) and not sub(e, o):
                        dominated.add(e)
            out = [e for e in xs if e != self.THING and e not in dominated]
        else:
            for e in xs:
                if e == self.THING:
                    continue
                if not any(o != e and self.is_subclass(o, e) and not self.is_subclass(e, o) for o in xs):
                    out.append(e)
        if not out:
            # equivalent classes all dominate each other: keep the first
            nonthing = [e for e in xs if e != self.THING]
            out = nonthing[:1] if nonthing else [self.THING]
        return out

    def named_parts(self, e) -> list[int]:
        """The named classes of an expression (a named class, or the named members of an intersection)."""
        if type(e) is Named:
            return [e.id]
        if type(e) is And:
            return [m.id for m in e.members if type(m) is Named]
        return []

    # ------------------------------------------------------------------ properties
    @_cached
    def superprops(self, p: int) -> tuple[int, ...]:
        if p < 0:
            return tuple(inv(q) for q in self.superprops(inv(p)))
        out: dict[int, None] = {p: None}
        stack = [p]
        while stack:
            n = stack.pop()
            for m in self._pup.get(n, ()):
                if m not in out:
                    out[m] = None
                    stack.append(m)
        return tuple(out)

    @_cached
    def subprops(self, p: int) -> tuple[int, ...]:
        if p < 0:
            return tuple(inv(q) for q in self.subprops(inv(p)))
        return tuple(self._psub.get(p, [p])) if p in self._psub else (p,)

    def named_inverses(self, p: int) -> list[int]:
        return self._inverses.get(p, [])

    @_cached
    def equivalent_forms(self, p: int) -> tuple[int, ...]:
        """p and the references equivalent to it through named owl:inverseOf declarations."""
        out = [p]
        base = inv(p) if p < 0 else p
        for q in self._inverses.get(base, ()):
            out.append(q if p < 0 else inv(q))
        return tuple(dict.fromkeys(out))

    @_cached
    def is_subproperty(self, p1: int, p2: int) -> bool:
        """p1 ⊑ p2, counting inverse-of-sub-property and named inverses."""
        if p1 == p2:
            return True
        for a in self.equivalent_forms(p1):
            for b in self.equivalent_forms(p2):
                if (a >= 0) == (b >= 0):
                    if a >= 0 and b in self.superprops(a):
                        return True
                    if a < 0 and inv(b) in self.superprops(inv(a)):
                        return True
        return False

    @_cached
    def chain(self, p: int) -> tuple[int, ...] | None:
        """The property chain of p (for an inverse, the reversed chain with inverted elements)."""
        if p >= 0:
            return self._chains.get(p)
        c = self._chains.get(inv(p))
        if c is None:
            for q in self._inverses.get(inv(p), ()):
                if q in self._chains:
                    return self._chains[q]
            return None
        return tuple(inv(x) for x in reversed(c))

    def is_functional(self, p: int) -> bool:
        return (p in self.functional) if p >= 0 else (inv(p) in self.inverse_functional)

    def is_inverse_functional(self, p: int) -> bool:
        return (p in self.inverse_functional) if p >= 0 else (inv(p) in self.functional)

    def is_inverse_functional_any(self, p: int) -> bool:
        """p or one of its super-properties is inverse-functional."""
        return any(self.is_inverse_functional(q) for q in self.superprops(p))

    @_cached
    def declared_ranges(self, p: int) -> tuple:
        """rdfs:range of p and its super-properties (for an inverse: of its named inverses)."""
        out: dict[object, None] = {}
        for form in self.equivalent_forms(p):
            if form < 0:
                continue
            for q in self.superprops(form):
                for r in self._ranges.get(q, ()):
                    out[r] = None
        return tuple(out)

    def declared_domains(self, p: int) -> tuple:
        out: dict[object, None] = {}
        for q in self.superprops(p) if p >= 0 else ():
            for d in self._domains.get(q, ()):
                out[d] = None
        return tuple(out)

    def has_value_restrictions(self, e) -> list:
        return [r for r in self.restrictions(e) if type(r) is Value]
