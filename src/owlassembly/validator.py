"""An independent plan validator, in the spirit of VAL for PDDL.

``validate_plan(kb, plan_json)`` replays the output of ``owlassembly plan --format json`` on a
knowledge base in its *initial* state and checks the result against the ontology, without using
the planner's reasoning: the raw triples are copied into a small string graph, the property
hierarchy (``rdfs:subPropertyOf``, ``owl:equivalentProperty``, ``owl:inverseOf``,
``owl:propertyChainAxiom``) and the told class hierarchy (``rdfs:subClassOf`` /
``owl:equivalentClass`` between named classes and through ``owl:intersectionOf``) are computed
here, and OWL class expressions are evaluated by a small recursive, closed-world evaluator
(:meth:`World.is_instance`) over the plan's final state. Nothing is inferred from definitions:
an individual is an instance of a named class only if one of its asserted types is that class or
a told subclass of it.

The plan is applied as the planner does it: the root is instantiated as ``target`` (paper §5.3,
step 2: the planner asserts that type before the first step, so it is not listed among the steps),
then every step's ``retracted`` and ``asserted`` triples are applied in step order.

Violation codes
---------------
Structural (reported for every plan):

``affordance-reused``
    an affordance is consumed (``consumesAffordance`` or a sub-property) by two connections.
``connection-reused``
    a connection is used (``usesConnection``) by two assemblages: each assemblage establishes its
    own connection (two actions cannot make the same physical joint).
``connection-parts``
    a connection used by an assemblage joins fewer than two distinct parts (the owners, through
    ``hasAffordance⁻``, of the affordances it consumes).
``connection-consumes``
    a connection used by an assemblage violates a restriction of its class hierarchy on
    ``needsAffordance`` / ``consumesAffordance`` (or their sub-properties).
``part-reused``
    one part fills two affordance roles of a connection although the assemblage using it requires
    distinct parts of that part's type (``hasAtomicPart exactly 2 Block`` with one block plugged
    into itself).

Goal and executability (reported only when the plan claims ``complete: true``):

``restriction``
    the root, or an assemblage or connection it requires (its connection, its sub-assemblages
    named by ``linksAssemblage`` restrictions, its partners named by ``linkedByAssemblage``
    restrictions, recursively) violates a restriction on ``hasAtomicPart``/``hasPart``,
    ``usesConnection``, ``consumesAffordance``, ``linksAssemblage`` or ``linkedByAssemblage``.
``target-not-reached``
    the root is not an instance of ``target`` in the final state, or violates one of the
    restrictions of the target class.
``missing-action`` / ``duplicate-action`` / ``unneeded-action``
    a required assemblage that is not established initially has no action / more than one action;
    an action establishes an assemblage that the goal does not require (or that already exists).
``action-bodies``
    an action (``AssembleTwoParts``) joins more than two bodies: the parts its connection joins
    fall, before the action, into more than two groups connected by established connections
    (every fixed part is fixed to the world, so parts held by fixtures are one group with it). The
    robot moves one body into another; with-parts that are not yet connected to each other would
    have to be held in place together, e.g. a bolt through a leg that was never slid into its
    socket because one inserted leg served several boltings' ``linksAssemblage some LegInserted``.
``action-order``
    an action comes before the action of one of its assemblage's sub-assemblages (b is a
    sub-assemblage of a if a's connection satisfies a ``linksAssemblage some X`` restriction with b,
    or if b satisfies a ``linkedByAssemblage ... X`` restriction with a).
``action-parts``
    the action's connection is not its assemblage's connection, ``part`` + ``with_parts`` are not
    exactly the connection's parts, or the mobile part is a fixed part.
``fixture-not-released``
    the mobile part (or a part rigidly connected to it by established connections) is attached to a
    fixed part by an established connection that the action neither releases
    (``release_from_fixtures`` / ``take_out_of_holder``) nor the plan retracts.
``not-graspable``
    the grasp is missing, its affordance is not a grasping affordance of the mobile part or of a
    part rigidly connected to it, is consumed by the action's own connection, or is blocked by a
    connection established at that moment.

Incomplete plans (``complete: false``) are checked on what was planned, but only the structural
codes are reported, and of ``connection-consumes`` only what cannot be repaired by planning further
(too many values, values outside an ``only`` filler); missing values are expected in an
unfinished plan, so ``connection-parts`` (too few parts) is not reported for them either. Such a plan is *valid as far as it goes*: ``Report.valid`` is true when it has no
structural violation, and ``Report.complete`` is false.

Checking on a mirror (:class:`Mirror`, the loop's repair checks): the validator's own string graph
of a knowledge base, built once by :func:`graph_from_kb` and then brought up to date by the changes
a task's operations made to the store (each applied only when the mirror is at the store version
it starts from; otherwise it is rebuilt). It stays an independent check of the full claim: the
triples are the store's, read through the term table's texts as :func:`graph_from_kb` reads them —
the only thing the validator ever took from the knowledge base — and every derived notion (the
property and class hierarchy, class expressions, the required closure, the actions' replay) is
this module's, computed for each check on that graph; what a check reuses is the graph itself and
its :class:`Ontology`, which depends only on the triples of :data:`SCHEMA_PREDICATES` and is
dropped when one of those changes. A check on a mirror gives the verdict of a check on a fresh
graph (``tests/loop/test_repair_mirror.py``).

Replaying the actions: an assemblage is established if it is ``assemblageEstablished true`` in the
initial state or an earlier action built it; a connection is established if an established
assemblage uses it or no assemblage uses it at all (a part sitting in a holder). Connections listed
in an action's ``release_from_fixtures`` / ``take_out_of_holder`` are released before the grasp and
stay released. Connection/affordance links are those of the final state (so a holder link the plan
retracts no longer attaches the part).
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .errors import OwlAssemblyError
from .limits import MAX_PLAN_BYTES, MiB, reject_constant
from .vocab import ASSEMBLY_NS, OWL, RDF, RDFS, XSD

if TYPE_CHECKING:
    from .kb import KnowledgeBase

RDF_TYPE = RDF + "type"
RDF_FIRST, RDF_REST, RDF_NIL = RDF + "first", RDF + "rest", RDF + "nil"
SUBCLASS, SUBPROP = RDFS + "subClassOf", RDFS + "subPropertyOf"
EQCLASS, EQPROP = OWL + "equivalentClass", OWL + "equivalentProperty"
INVERSE_OF, CHAIN = OWL + "inverseOf", OWL + "propertyChainAxiom"
THING, NOTHING = OWL + "Thing", OWL + "Nothing"

STRUCTURAL_CODES = frozenset({"affordance-reused", "connection-reused", "connection-parts", "connection-consumes",
                              "part-reused"})
ALL_CODES = STRUCTURAL_CODES | {
    "restriction", "target-not-reached", "missing-action", "duplicate-action", "unneeded-action",
    "action-order", "action-parts", "fixture-not-released", "not-graspable", "action-bodies"}


class PlanInputError(OwlAssemblyError, ValueError):
    """The plan cannot be validated: unreadable or malformed JSON, or it refers to IRIs (or
    retracts triples) that the knowledge base does not have."""


# ---------------------------------------------------------------------------------- report
@dataclass(frozen=True)
class Violation:
    code: str
    subject: str      # IRI of the individual the violation is about
    message: str

    def to_json(self) -> dict:
        return {"code": self.code, "subject": self.subject, "message": self.message}


@dataclass
class Report:
    valid: bool
    violations: list[Violation] = field(default_factory=list)
    complete: bool = True          # what the plan claims; incomplete plans get structural checks only
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        return {"valid": self.valid, "violations": [v.to_json() for v in self.violations]}

    def codes(self) -> list[str]:
        return [v.code for v in self.violations]

    def lines(self) -> list[str]:
        """The report as text lines (what ``owlassembly validate`` prints)."""
        scope = "" if self.complete else " (incomplete plan: structural checks only)"
        if self.valid:
            out = [f"VALID: 0 violations{scope}"]
        else:
            n = len(self.violations)
            out = [f"INVALID: {n} violation{'s' if n != 1 else ''}{scope}"]
        out += [f"  [{v.code}] {short(v.subject)}: {v.message}" for v in self.violations]
        out += [f"note: {x}" for x in self.notes]
        return out


# ---------------------------------------------------------------------------------- terms
def is_bnode(t: str) -> bool:
    return t.startswith("_:")


def is_literal(t: str) -> bool:
    return t.startswith('"')


def is_iri(t: str) -> bool:
    return not (t.startswith("_:") or t.startswith('"'))


_LIT = re.compile(r'^"(.*)"(?:@([A-Za-z0-9-]+)|\^\^<([^>]*)>)?$', re.DOTALL)


def literal_parts(t: str) -> tuple[str, str | None, str | None] | None:
    """(lexical, datatype, language) of a literal in the N-Triples-like form, or None."""
    m = _LIT.match(t)
    if m is None:
        return None
    return m.group(1), m.group(3), m.group(2)


def literal_int(t: str) -> int | None:
    parts = literal_parts(t)
    if parts is None:
        return None
    try:
        return int(parts[0].strip())
    except ValueError:
        return None


def literal_true(t: str) -> bool:
    parts = literal_parts(t)
    return parts is not None and parts[0].strip() in ("true", "1")


def short(t: str) -> str:
    """The local part of an IRI (after the last # or /); literals by their lexical form."""
    if is_literal(t):
        parts = literal_parts(t)
        return parts[0] if parts else t
    if is_bnode(t):
        return t
    for sep in ("#", "/"):
        if sep in t:
            tail = t.rsplit(sep, 1)[1]
            if tail:
                return tail
    return t


def _names(xs: Iterable[str]) -> str:
    xs = list(xs)
    return ", ".join(short(x) for x in xs) if xs else "none"


# ---------------------------------------------------------------------------------- graph
class Graph:
    """A set of string triples with s→p→o and p→o→s indexes (insertion ordered)."""

    __slots__ = ("pos", "size", "spo")

    def __init__(self, triples: Iterable[tuple[str, str, str]] = ()) -> None:
        spo: dict[str, dict[str, dict[str, None]]] = {}
        pos: dict[str, dict[str, dict[str, None]]] = {}
        self.spo, self.pos = spo, pos
        n = 0
        for s, p, o in triples:   # add(s, p, o), inlined (a graph of the whole knowledge base)
            ps = spo.get(s)
            if ps is None:
                ps = spo[s] = {}
            os_ = ps.get(p)
            if os_ is None:
                os_ = ps[p] = {}
            if o in os_:
                continue
            os_[o] = None
            po = pos.get(p)
            if po is None:
                po = pos[p] = {}
            ss = po.get(o)
            if ss is None:
                ss = po[o] = {}
            ss[s] = None
            n += 1
        self.size = n

    def add(self, s: str, p: str, o: str) -> bool:
        os_ = self.spo.setdefault(s, {}).setdefault(p, {})
        if o in os_:
            return False
        os_[o] = None
        self.pos.setdefault(p, {}).setdefault(o, {})[s] = None
        self.size += 1
        return True

    def remove(self, s: str, p: str, o: str) -> bool:
        os_ = self.spo.get(s, {}).get(p)
        if os_ is None or o not in os_:
            return False
        del os_[o]
        del self.pos[p][o][s]
        self.size -= 1
        return True

    def has(self, s: str, p: str, o: str) -> bool:
        return o in self.spo.get(s, {}).get(p, {})

    def objects(self, s: str, p: str) -> list[str]:
        return list(self.spo.get(s, {}).get(p, {}))

    def subjects(self, p: str, o: str) -> list[str]:
        return list(self.pos.get(p, {}).get(o, {}))

    def first(self, s: str, p: str) -> str | None:
        for o in self.spo.get(s, {}).get(p, {}):
            return o
        return None

    def pairs(self, p: str) -> Iterator[tuple[str, str]]:
        for o, ss in self.pos.get(p, {}).items():
            for s in ss:
                yield s, o

    def triples(self) -> Iterator[tuple[str, str, str]]:
        for s, ps in self.spo.items():
            for p, os_ in ps.items():
                for o in os_:
                    yield s, p, o

    def terms(self) -> set[str]:
        """Every term that occurs in a triple."""
        out: set[str] = set()
        for s, ps in self.spo.items():
            for p, os_ in ps.items():
                if os_:   # a removal leaves empty entries behind
                    out.add(s)
                    out.add(p)
                    out.update(os_)
        return out

    def occurs(self, t: str) -> bool:
        """Does ``t`` occur in a triple (``t in self.terms()``, without building the set)?"""
        ps = self.spo.get(t)
        if ps and any(ps.values()):
            return True
        po = self.pos.get(t)
        if po and any(po.values()):
            return True
        return any(po.get(t) for po in self.pos.values())

    def copy(self) -> Graph:
        g = Graph()
        g.spo = {s: {p: dict(os_) for p, os_ in ps.items()} for s, ps in self.spo.items()}
        g.pos = {p: {o: dict(ss) for o, ss in os_.items()} for p, os_ in self.pos.items()}
        g.size = self.size
        return g

    def rdf_list(self, node: str) -> list[str]:
        out: list[str] = []
        seen: set[str] = set()
        while node != RDF_NIL and node not in seen:
            seen.add(node)
            first = self.first(node, RDF_FIRST)
            if first is None:
                break
            out.append(first)
            nxt = self.first(node, RDF_REST)
            if nxt is None:
                break
            node = nxt
        return out


def graph_from_kb(kb: KnowledgeBase) -> Graph:
    """All triples of a knowledge base as strings (IRIs by value, blank nodes ``_:label``,
    literals in N-Triples-like form)."""
    text = kb.terms.text
    cache: dict[int, str] = {}
    out = []
    for s, p, o in kb.store.match(None, None, None):
        ts, tp, to = cache.get(s), cache.get(p), cache.get(o)
        if ts is None:
            ts = cache[s] = text(s)
        if tp is None:
            tp = cache[p] = text(p)
        if to is None:
            to = cache[o] = text(o)
        out.append((ts, tp, to))
    return Graph(out)


# ---------------------------------------------------------------------------------- vocabulary
@dataclass(frozen=True)
class Vocabulary:
    name: str
    ns: str
    Assemblage: str
    AssemblyConnection: str
    FixedPart: str
    GraspingAffordance: str
    hasAffordance: str
    needsAffordance: str
    consumesAffordance: str
    blocksAffordance: str
    usesConnection: str
    hasPart: str
    linksAssemblage: str
    linkedByAssemblage: str
    assemblageEstablished: str


def _vocabulary(name: str, ns: str, has_part: str) -> Vocabulary:
    return Vocabulary(
        name, ns, ns + "Assemblage", ns + "AssemblyConnection", ns + "FixedPart", ns + "GraspingAffordance",
        ns + "hasAffordance", ns + "needsAffordance", ns + "consumesAffordance", ns + "blocksAffordance",
        ns + "usesConnection", ns + has_part, ns + "linksAssemblage", ns + "linkedByAssemblage",
        ns + "assemblageEstablished")


OWLASSEMBLY = _vocabulary("owlassembly", ASSEMBLY_NS, "hasAtomicPart")
KNOWROB = _vocabulary("knowrob", "http://knowrob.org/kb/knowrob_assembly.owl#", "hasPart")


def detect_vocabulary(g: Graph) -> Vocabulary:
    """The vocabulary whose assembly properties the graph's triples use most (the project's own on
    a tie)."""
    def score(v: Vocabulary) -> int:
        props = (v.usesConnection, v.consumesAffordance, v.hasAffordance, v.needsAffordance)
        n = sum(sum(len(ss) for ss in g.pos.get(p, {}).values()) for p in props)
        return n + sum(len(g.pos.get(RDF_TYPE, {}).get(c, {})) for c in (v.Assemblage, v.AssemblyConnection))
    return OWLASSEMBLY if score(OWLASSEMBLY) >= score(KNOWROB) else KNOWROB


# ---------------------------------------------------------------------------------- ontology
PropExpr = tuple[str, bool]          # (property IRI, inverse?)


class Ontology:
    """Property and told class hierarchy read from raw triples."""

    def __init__(self, g: Graph) -> None:
        self.g = g
        self._subs: dict[str, set[str]] = {}
        for s, o in g.pairs(SUBPROP):
            if is_iri(s) and is_iri(o):
                self._subs.setdefault(o, set()).add(s)
        for s, o in g.pairs(EQPROP):
            if is_iri(s) and is_iri(o):
                self._subs.setdefault(o, set()).add(s)
                self._subs.setdefault(s, set()).add(o)
        self._inv: dict[str, set[str]] = {}
        for s, o in g.pairs(INVERSE_OF):
            if is_iri(s) and is_iri(o):
                self._inv.setdefault(s, set()).add(o)
                self._inv.setdefault(o, set()).add(s)
        self._chains: dict[str, list[list[PropExpr]]] = {}
        for s, o in g.pairs(CHAIN):
            chain = [self.prop_expr(x) for x in g.rdf_list(o)]
            if chain and all(x is not None for x in chain):
                self._chains.setdefault(s, []).append([x for x in chain if x is not None])
        self._sub_cache: dict[str, tuple[str, ...]] = {}
        self._restr_cache: dict[str, tuple[PropExpr | None, str, str, int, bool, bool]] = {}
        self._expansions: dict[tuple[str, bool], tuple] = {}
        self._class_cache: dict[str, tuple[tuple[str, ...], tuple[tuple[str, str], ...]]] = {}

    # -- properties
    def prop_expr(self, node: str) -> PropExpr | None:
        """A property node: an IRI, or a blank node ``[ owl:inverseOf P ]`` (nested allowed)."""
        if is_iri(node):
            return node, False
        if is_bnode(node):
            inner = self.g.first(node, INVERSE_OF)
            if inner is not None:
                pe = self.prop_expr(inner)
                if pe is not None:
                    return pe[0], not pe[1]
        return None

    def sub_props(self, p: str) -> tuple[str, ...]:
        """p and all its (transitive) sub-properties and equivalent properties."""
        got = self._sub_cache.get(p)
        if got is None:
            out: dict[str, None] = {p: None}
            todo = [p]
            while todo:
                q = todo.pop()
                for r in self._subs.get(q, ()):
                    if r not in out:
                        out[r] = None
                        todo.append(r)
            got = self._sub_cache[p] = tuple(out)
        return got

    def inverses(self, p: str) -> set[str]:
        return self._inv.get(p, set())

    def chains(self, p: str) -> list[list[PropExpr]]:
        return self._chains.get(p, [])

    def expansion(self, p: str, inv: bool) -> tuple[bool, tuple[tuple[str, tuple[str, ...], tuple[tuple, ...]], ...]]:
        """How :meth:`World.values` finds p's values (inverted when ``inv``), read once: for each
        sub-property q (in :meth:`sub_props` order) its named inverses and its chains as steps
        from the subject; and whether there is nothing but sub-properties (no inverse, no chain)."""
        key = (p, inv)
        got = self._expansions.get(key)
        if got is None:
            plan = tuple((q, tuple(self.inverses(q)),
                          tuple(tuple(chain) if not inv else tuple((pp, not ii) for pp, ii in reversed(chain))
                                for chain in self.chains(q)))
                         for q in self.sub_props(p))
            got = self._expansions[key] = (all(not rs and not cs for _q, rs, cs in plan), plan)
        return got

    def restriction(self, r: str) -> tuple[PropExpr | None, str, str, int, bool, bool]:
        """A restriction node read once: ``(property, kind, filler or value, n, bounds from below,
        bounds from above)``; kind is some, all, value, self, card or unsupported (property None:
        no usable ``owl:onProperty``)."""
        got = self._restr_cache.get(r)
        if got is None:
            got = self._restr_cache[r] = self._read_restriction(r)
        return got

    def _read_restriction(self, r: str) -> tuple[PropExpr | None, str, str, int, bool, bool]:
        g = self.g
        p = g.first(r, OWL + "onProperty")
        pe = self.prop_expr(p) if p is not None else None
        if pe is None:
            return None, "unsupported", "", 0, False, False
        for key, kind in (("someValuesFrom", "some"), ("allValuesFrom", "all"), ("hasValue", "value")):
            f = g.first(r, OWL + key)
            if f is not None:
                return pe, kind, f, 0, False, False
        if g.first(r, OWL + "hasSelf") is not None:
            return pe, "self", "", 0, False, False
        for key, lo, hi, is_qualified in _CARDINALITIES:
            lit = g.first(r, OWL + key)
            if lit is None:
                continue
            n = literal_int(lit)
            if n is None:
                break
            filler = THING
            if is_qualified:
                filler = g.first(r, OWL + "onClass") or g.first(r, OWL + "onDataRange") or THING
            return pe, "card", filler, n, lo, hi
        return pe, "unsupported", "", 0, False, False

    # -- classes
    def _flatten(self, node: str, named: dict[str, None], restrictions: dict[str, str], origin: str,
                 seen: set[str]) -> None:
        """Collect the named classes and restrictions that a super-expression implies."""
        if node in seen:
            return
        seen.add(node)
        if is_iri(node):
            named[node] = None
            return
        members = self.g.first(node, OWL + "intersectionOf")
        if members is not None:
            for m in self.g.rdf_list(members):
                self._flatten(m, named, restrictions, origin, seen)
            return
        if self.g.first(node, OWL + "onProperty") is not None:
            restrictions.setdefault(node, origin)

    def class_closure(self, c: str) -> tuple[tuple[str, ...], tuple[tuple[str, str], ...]]:
        """(named superclasses of c including c, (restriction node, class it is stated on) pairs)."""
        got = self._class_cache.get(c)
        if got is not None:
            return got
        named: dict[str, None] = {c: None}
        restrictions: dict[str, str] = {}
        todo = [c]
        done: set[str] = set()
        while todo:
            d = todo.pop(0)
            if d in done:
                continue
            done.add(d)
            exprs = self.g.objects(d, SUBCLASS) + self.g.objects(d, EQCLASS) + self.g.subjects(EQCLASS, d)
            for e in exprs:
                found: dict[str, None] = {}
                self._flatten(e, found, restrictions, d, set())
                for n in found:
                    if n not in named:
                        named[n] = None
                    if n not in done:
                        todo.append(n)
        got = (tuple(named), tuple(restrictions.items()))
        self._class_cache[c] = got
        return got


# ---------------------------------------------------------------------------------- evaluator
OK, MISSING, EXCESS, UNSUPPORTED = "ok", "missing", "excess", "unsupported"
#: (owl: property, bounds from below, bounds from above, qualified with owl:onClass / onDataRange)
_CARDINALITIES = (("qualifiedCardinality", True, True, True), ("minQualifiedCardinality", True, False, True),
                  ("maxQualifiedCardinality", False, True, True), ("cardinality", True, True, False),
                  ("minCardinality", True, False, False), ("maxCardinality", False, True, False))
Record = list[tuple[str, PropExpr, list[str]]]      # (subject, property, witnesses) of positive restrictions


@dataclass
class Outcome:
    status: str
    detail: str = ""
    witnesses: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.status in (OK, UNSUPPORTED)


_NO_CUT: frozenset = frozenset()


class World:
    """Closed-world view of one graph: property values (with sub-properties, inverses and chains),
    told types and a recursive class-expression evaluator."""

    def __init__(self, g: Graph, onto: Ontology | None = None) -> None:
        self.g = g
        self.onto = onto or Ontology(g)
        self._values: dict[tuple[str, str, bool], list[str]] = {}
        self._chain_memo: dict[tuple[str, tuple], list[str]] = {}
        self._types: dict[str, tuple[frozenset[str], tuple[tuple[str, str], ...]]] = {}
        self._active: set[tuple[str, str]] = set()
        self.unsupported: dict[str, None] = {}

    # -- property values
    def values(self, x: str, pe: PropExpr) -> list[str]:
        return self._vals(x, pe[0], pe[1], _NO_CUT)[0]

    def _vals(self, x: str, p: str, inv: bool, stack: frozenset) -> tuple[list[str], frozenset]:
        """Values of p (inverted when ``inv``) on x, and the properties whose evaluation was cut
        short because they were already being evaluated (a named inverse leads back to its pair,
        a chain to itself). A result is kept when the only such property is its own: it is then
        complete (what the cut-off call would have added, this one adds itself)."""
        key = (x, p, inv)
        got = self._values.get(key)
        if got is not None:
            return got, _NO_CUT
        g = self.g
        simple, plan = self.onto.expansion(p, inv)
        if simple:   # sub-properties only: nothing to recurse into, the result is complete
            if len(plan) == 1:
                res = g.subjects(p, x) if inv else g.objects(x, p)
            else:
                out: dict[str, None] = {}
                for q, _rs, _cs in plan:
                    out.update(dict.fromkeys(g.subjects(q, x) if inv else g.objects(x, q)))
                res = list(out)
            self._values[key] = res
            return res, _NO_CUT
        me = (p, inv)
        if me in stack:
            return [], frozenset((me,))
        stack = stack | {me}
        cut: frozenset = _NO_CUT
        out = {}
        for q, rs, chains in plan:
            for v in (g.subjects(q, x) if inv else g.objects(x, q)):
                out[v] = None
            for r in rs:
                vs, c = self._vals(x, r, not inv, stack)
                cut |= c
                out.update(dict.fromkeys(vs))
            for steps in chains:
                vs, c = self._chain_vals(x, steps, stack)
                cut |= c
                out.update(dict.fromkeys(vs))
        res = list(out)
        cut = cut - {me}
        if not cut:
            self._values[key] = res
        return res, cut

    def _chain_vals(self, x: str, steps: tuple, stack: frozenset) -> tuple[list[str], frozenset]:
        """Values of a chain of steps from x (and what was cut short, see _vals). The values of
        each remaining part of the chain are kept per node, so a hub (a panel whose N affordances
        lead to N connections) is walked once, not once per connection that reaches it."""
        if not steps:
            return [x], frozenset()
        key = (x, steps)
        got = self._chain_memo.get(key)
        if got is not None:
            return got, frozenset()
        (pp, ii), rest = steps[0], steps[1:]
        vs, cut = self._vals(x, pp, ii, stack)
        out: dict[str, None] = {}
        for y in vs:
            ws, c = self._chain_vals(y, rest, stack)
            cut |= c
            out.update(dict.fromkeys(ws))
        res = list(out)
        if not cut:
            self._chain_memo[key] = res
        return res, cut

    def pairs(self, p: str) -> list[tuple[str, str]]:
        """All (s, o) with p(s, o) through sub-properties and named inverses (not chains)."""
        out: dict[tuple[str, str], None] = {}
        for q in self.onto.sub_props(p):
            for s, o in self.g.pairs(q):
                out[(s, o)] = None
            for r in self.onto.inverses(q):
                for r2 in self.onto.sub_props(r):
                    for s, o in self.g.pairs(r2):
                        out[(o, s)] = None
        return list(out)

    # -- types
    def _type_info(self, x: str) -> tuple[frozenset[str], tuple[tuple[str, str], ...]]:
        got = self._types.get(x)
        if got is None:
            named: dict[str, None] = {THING: None}
            restrictions: dict[str, str] = {}
            for t in self.g.objects(x, RDF_TYPE):
                if is_iri(t):
                    ns, rs = self.onto.class_closure(t)
                    named.update(dict.fromkeys(ns))
                    for r, origin in rs:
                        restrictions.setdefault(r, origin)
                else:
                    found: dict[str, None] = {}
                    self.onto._flatten(t, found, restrictions, x, set())
                    for n in found:
                        ns, rs = self.onto.class_closure(n)
                        named.update(dict.fromkeys(ns))
                        for r, origin in rs:
                            restrictions.setdefault(r, origin)
            got = self._types[x] = (frozenset(named), tuple(restrictions.items()))
        return got

    def types(self, x: str) -> frozenset[str]:
        return self._type_info(x)[0]

    def has_type(self, x: str, c: str) -> bool:
        return c in self._type_info(x)[0]

    def restrictions(self, x: str) -> tuple[tuple[str, str], ...]:
        """(restriction node, class it is stated on) for every restriction in x's told types."""
        return self._type_info(x)[1]

    def asserted_types(self, x: str) -> list[str]:
        return [t for t in self.g.objects(x, RDF_TYPE) if is_iri(t) and not t.startswith(OWL)]

    # -- class expressions
    def is_instance(self, x: str, node: str, record: Record | None = None) -> bool:
        """Closed-world membership of x in a class expression (named class, intersection, union,
        complement, enumeration, restriction), recursively."""
        if is_iri(node):
            if node in (THING, RDFS + "Resource"):
                return True
            if node == NOTHING:
                return False
            if is_literal(x):
                if node == RDFS + "Literal":
                    return True
                parts = literal_parts(x)
                dt = (parts[1] if parts else None) or XSD + "string"
                return dt == node
            return self.has_type(x, node)
        key = (x, node)
        if key in self._active:           # a cyclic expression: assume it holds
            return True
        self._active.add(key)
        try:
            g = self.g
            members = g.first(node, OWL + "intersectionOf")
            if members is not None:
                return all(self.is_instance(x, m, record) for m in g.rdf_list(members))
            members = g.first(node, OWL + "unionOf")
            if members is not None:
                return any(self.is_instance(x, m, record) for m in g.rdf_list(members))
            comp = g.first(node, OWL + "complementOf")
            if comp is not None:
                return not self.is_instance(x, comp, None)
            members = g.first(node, OWL + "oneOf")
            if members is not None:
                return x in g.rdf_list(members)
            if g.first(node, OWL + "onProperty") is not None:
                return self.check(x, node, record).ok
            self.unsupported[f"class expression {self.render(node)}"] = None
            return True
        finally:
            self._active.discard(key)

    def restriction_prop(self, r: str) -> PropExpr | None:
        return self.onto.restriction(r)[0]

    def check(self, x: str, r: str, record: Record | None = None) -> Outcome:
        """Evaluate the restriction node r on x: OK, MISSING (too few values) or EXCESS (too many,
        or a value outside an ``only`` filler), with a detail text (made only for a failure)."""
        pe, kind, f, n, lo, hi = self.onto.restriction(r)
        if pe is None:
            self.unsupported[f"restriction {self.render(r)}"] = None
            return Outcome(UNSUPPORTED)
        vals = self.values(x, pe)
        is_instance = self.is_instance

        def note(wit: list[str]) -> None:
            if record is not None and wit:
                record.append((x, pe, wit))

        if kind == "some":
            wit = [v for v in vals if is_instance(v, f, record)]
            note(wit)
            if wit:
                return Outcome(OK, witnesses=wit)
            return Outcome(MISSING, f"none of its {self.render_prop(pe)} values ({_names(vals)}) is {self.render(f)}")
        if kind == "all":
            bad = [v for v in vals if not is_instance(v, f, record)]
            if not bad:
                return Outcome(OK)
            return Outcome(EXCESS, f"{_names(bad)} {'is' if len(bad) == 1 else 'are'} not {self.render(f)}")
        if kind == "value":
            if f in vals:
                note([f])
                return Outcome(OK, witnesses=[f])
            return Outcome(MISSING, f"its {self.render_prop(pe)} values are {_names(vals)}")
        if kind == "self":
            if x in vals:
                return Outcome(OK)
            return Outcome(MISSING, f"it is not its own {self.render_prop(pe)} value")
        if kind == "card":
            wit = list(vals) if f == THING else [v for v in vals if is_instance(v, f, record)]
            if lo and n >= 1:
                note(wit)
            c = len(wit)
            if (lo and c < n) or (hi and c > n):
                what = f"{self.render_prop(pe)} value{'s' if c != 1 else ''}"
                if f != THING:
                    what += f" that {'is' if c == 1 else 'are'} {self.render(f)}"
                listing = f" ({_names(wit)})" if wit else ""
                if lo and c < n:
                    return Outcome(MISSING, f"it has {c} {what}{listing}, needs {n}", wit)
                return Outcome(EXCESS, f"it has {c} {what}{listing}, at most {n} allowed", wit)
            return Outcome(OK, witnesses=wit)
        self.unsupported[f"restriction {self.render(r)}"] = None
        return Outcome(UNSUPPORTED)

    # -- rendering (Manchester-like, short names)
    def render_prop(self, pe: PropExpr) -> str:
        return short(pe[0]) + ("⁻" if pe[1] else "")

    def render(self, node: str, nested: bool = False) -> str:
        if not is_bnode(node):
            return short(node)
        g = self.g

        def wrap(s: str) -> str:
            return f"({s})" if nested else s

        for key, sep in (("intersectionOf", " and "), ("unionOf", " or ")):
            members = g.first(node, OWL + key)
            if members is not None:
                return wrap(sep.join(self.render(m, True) for m in g.rdf_list(members)))
        comp = g.first(node, OWL + "complementOf")
        if comp is not None:
            return "not " + self.render(comp, True)
        members = g.first(node, OWL + "oneOf")
        if members is not None:
            return "{" + ", ".join(short(m) for m in g.rdf_list(members)) + "}"
        pe = self.restriction_prop(node)
        if pe is None:
            return node
        p = self.render_prop(pe)
        for key, word in (("someValuesFrom", "some"), ("allValuesFrom", "only"), ("hasValue", "value")):
            f = g.first(node, OWL + key)
            if f is not None:
                return wrap(f"{p} {word} {self.render(f, True)}")
        for key, word in (("qualifiedCardinality", "exactly"), ("minQualifiedCardinality", "min"),
                          ("maxQualifiedCardinality", "max"), ("cardinality", "exactly"),
                          ("minCardinality", "min"), ("maxCardinality", "max")):
            lit = g.first(node, OWL + key)
            if lit is not None:
                filler = g.first(node, OWL + "onClass") or g.first(node, OWL + "onDataRange")
                tail = f" {self.render(filler, True)}" if filler else ""
                return wrap(f"{p} {word} {short(lit)}{tail}")
        if g.first(node, OWL + "hasSelf") is not None:
            return wrap(f"{p} Self")
        return wrap(f"{p} ?")


# ---------------------------------------------------------------------------------- the plan
@dataclass(frozen=True)
class _Action:
    index: int
    assemblage: str
    connection: str
    part: str
    with_parts: tuple[str, ...]
    grasp_part: str | None
    grasp_affordance: str | None
    grasp_via: str | None
    has_grasp: bool
    releases: tuple[str, ...]          # connections from release_from_fixtures and take_out_of_holder


@dataclass
class _Plan:
    target: str
    root: str
    complete: bool
    steps: list[tuple[int, list[tuple[str, str, str]], list[tuple[str, str, str]]]]
    actions: list[_Action]


def _need_str(v: object, what: str) -> str:
    if not isinstance(v, str) or not v:
        raise PlanInputError(f"malformed plan: {what} must be a non-empty string, got {v!r}")
    return v


def _triples(v: object, what: str) -> list[tuple[str, str, str]]:
    if v is None:
        return []
    if not isinstance(v, list):
        raise PlanInputError(f"malformed plan: {what} must be a list of [s, p, o] triples")
    out = []
    for t in v:
        if not (isinstance(t, list | tuple) and len(t) == 3 and all(isinstance(x, str) and x for x in t)):
            raise PlanInputError(f"malformed plan: {what} holds {t!r}, not an [s, p, o] triple of strings")
        out.append((t[0], t[1], t[2]))
    return out


def _parse_plan(data: object) -> _Plan:
    if not isinstance(data, dict):
        raise PlanInputError("malformed plan: expected a JSON object (the output of `owlassembly plan --format json`)")
    for key in ("target", "root", "steps"):
        if key not in data:
            raise PlanInputError(f"malformed plan: no {key!r} key (is this `owlassembly plan --format json` output?)")
    target = _need_str(data["target"], "'target'")
    root = _need_str(data["root"], "'root'")
    complete = data.get("complete", False)
    if not isinstance(complete, bool):
        raise PlanInputError(f"malformed plan: 'complete' must be true or false, got {complete!r}")
    if not isinstance(data["steps"], list):
        raise PlanInputError("malformed plan: 'steps' must be a list")
    steps = []
    for i, st in enumerate(data["steps"], 1):
        if not isinstance(st, dict):
            raise PlanInputError(f"malformed plan: step {i} is not an object")
        idx = st.get("index", i)
        steps.append((idx if isinstance(idx, int) else i, _triples(st.get("asserted"), f"step {i} 'asserted'"),
                      _triples(st.get("retracted"), f"step {i} 'retracted'")))
    acts_raw = data.get("actions", [])
    if acts_raw is None:
        acts_raw = []
    if not isinstance(acts_raw, list):
        raise PlanInputError("malformed plan: 'actions' must be a list")
    actions = []
    for i, a in enumerate(acts_raw, 1):
        if not isinstance(a, dict):
            raise PlanInputError(f"malformed plan: action {i} is not an object")
        what = f"action {i}"
        with_parts = a.get("with_parts", [])
        if not isinstance(with_parts, list):
            raise PlanInputError(f"malformed plan: {what} 'with_parts' must be a list")
        grasp = a.get("grasp")
        if grasp is not None and not isinstance(grasp, dict):
            raise PlanInputError(f"malformed plan: {what} 'grasp' must be an object or null")
        releases: list[str] = []
        for key in ("release_from_fixtures", "take_out_of_holder"):
            lst = a.get(key) or []
            if not isinstance(lst, list) or not all(isinstance(x, dict) for x in lst):
                raise PlanInputError(f"malformed plan: {what} {key!r} must be a list of objects")
            releases += [_need_str(x.get("connection"), f"{what} {key} connection") for x in lst]
        g = grasp or {}

        def optional(key: str, g: dict = g, what: str = what) -> str | None:
            value = g.get(key)
            return None if value is None else _need_str(value, f"{what} grasp {key!r}")

        index = a.get("index", i)
        actions.append(_Action(
            index if isinstance(index, int) else i,
            _need_str(a.get("assemblage"), f"{what} 'assemblage'"),
            _need_str(a.get("connection"), f"{what} 'connection'"),
            _need_str(a.get("part"), f"{what} 'part'"),
            tuple(_need_str(x, f"{what} 'with_parts'") for x in with_parts),
            optional("part"), optional("affordance"), optional("via"),
            grasp is not None,
            tuple(releases)))
    return _Plan(target, root, complete, steps, actions)


# ---------------------------------------------------------------------------------- validator
_WORLD = "\x00world"


class _Bodies:
    """The bodies the parts form as the actions are replayed: a union-find over mobile parts joined
    by established connections, with a count per body of its links to fixed parts (a body held by a
    fixture is part of the world). Connections only become established; releases undo links to fixed
    parts (a released link between two mobile parts keeps them in one body)."""

    def __init__(self, v: _Validator, initial: list[str]) -> None:
        self.v = v
        self.parent: dict[str, str] = {}
        self.held: dict[str, int] = {}       # root -> established links to fixed parts of the body
        self.counted: set[str] = set()       # connections counted (established, not released)
        self.establish(initial)

    def find(self, q: str) -> str:
        p = self.parent.setdefault(q, q)
        while p != self.parent[p]:
            self.parent[p] = self.parent[self.parent[p]]
            p = self.parent[p]
        self.parent[q] = p
        return p

    def establish(self, conns: Iterable[str]) -> None:
        for e in conns:
            if e in self.counted:
                continue
            self.counted.add(e)
            parts = self.v.parts(e)
            mobile = [q for q in parts if not self.v.is_fixed(q)]
            fixed = len(parts) - len(mobile)
            for q in mobile[1:]:
                a, b = self.find(mobile[0]), self.find(q)
                if a != b:
                    self.parent[b] = a
                    self.held[a] = self.held.get(a, 0) + self.held.pop(b, 0)
            if mobile and fixed:
                r = self.find(mobile[0])
                self.held[r] = self.held.get(r, 0) + 1

    def release(self, conns: Iterable[str]) -> None:
        for e in conns:
            if e not in self.counted:
                continue
            self.counted.discard(e)
            parts = self.v.parts(e)
            mobile = [q for q in parts if not self.v.is_fixed(q)]
            if mobile and len(mobile) < len(parts):
                r = self.find(mobile[0])
                self.held[r] = self.held.get(r, 0) - 1

    def body(self, q: str) -> str:
        if self.v.is_fixed(q):
            return _WORLD
        r = self.find(q)
        return _WORLD if self.held.get(r, 0) > 0 else r


#: the predicates whose triples an :class:`Ontology` reads (the property and told class hierarchy,
#: intersections, restrictions, RDF lists): a change to triples of any other predicate leaves an
#: ontology built on the graph valid
SCHEMA_PREDICATES = frozenset({
    SUBPROP, EQPROP, INVERSE_OF, CHAIN, SUBCLASS, EQCLASS, RDF_FIRST, RDF_REST,
    *(OWL + k for k in ("intersectionOf", "onProperty", "someValuesFrom", "allValuesFrom", "hasValue", "hasSelf",
                        "onClass", "onDataRange")),
    *(OWL + k for k, _lo, _hi, _q in _CARDINALITIES)})


def is_schema_predicate(p: str) -> bool:
    """Is ``p`` one of :data:`SCHEMA_PREDICATES`?"""
    return p in SCHEMA_PREDICATES


class _Validator:
    """One validation. ``g0`` is the initial state; it is copied for the final state, unless
    ``in_place``: then the plan's steps are applied to ``g0`` itself (each effective change
    recorded in :attr:`undo`, which the caller reverts) and ``onto``, an :class:`Ontology` of
    ``g0``, serves both states — only allowed when no step changes a triple the ontology reads
    (:func:`is_schema_predicate`)."""

    def __init__(self, g0: Graph, data: object, *, onto: Ontology | None = None, in_place: bool = False) -> None:
        self.plan = _parse_plan(data)
        self.g0 = g0
        self.v = detect_vocabulary(g0)
        self.notes: list[str] = []
        self.violations: list[Violation] = []
        self._seen: set[tuple[str, str, str]] = set()
        self.onto = onto
        self.in_place = in_place
        #: effective changes made to ``g0`` when in place: (added?, triple), in order
        self.undo: list[tuple[bool, tuple[str, str, str]]] = []

    # -- helpers
    def report(self, code: str, subject: str, message: str) -> None:
        key = (code, subject, message)
        if key not in self._seen:
            self._seen.add(key)
            self.violations.append(Violation(code, subject, message))

    def _check_known(self) -> None:
        p = self.plan
        occurs: dict[str, bool] = {}

        def in_graph(t: str) -> bool:
            got = occurs.get(t)
            if got is None:
                got = occurs[t] = self.g0.occurs(t)
            return got

        if not in_graph(p.target):
            raise PlanInputError(f"the plan's target {p.target} is not in the knowledge base "
                                 "(was the plan made for these ontology files?)")
        created = {p.root}
        for _i, asserted, _r in p.steps:
            created.update(s for s, pr, _o in asserted if pr == RDF_TYPE)

        def known(t: str) -> bool:
            return not is_iri(t) or t in created or in_graph(t)

        def need(t: str, where: str) -> None:
            if not known(t):
                raise PlanInputError(f"{where} refers to {t}, which the knowledge base does not contain "
                                     "(was the plan made for these ontology files?)")

        for i, asserted, retracted in p.steps:
            for s, pr, o in asserted + retracted:
                for t in (s, pr, o):
                    need(t, f"step {i}")
        for a in p.actions:
            for t in (a.assemblage, a.connection, a.part, *a.with_parts, *a.releases):
                need(t, f"action {a.index}")
            for g in (a.grasp_part, a.grasp_affordance, a.grasp_via):
                if g is not None:
                    need(g, f"action {a.index} grasp")

    def _final_state(self) -> Graph:
        p = self.plan
        g = self.g0 if self.in_place else self.g0.copy()
        undo = self.undo if self.in_place else None
        if not self.w0.has_type(p.root, p.target):
            if g.add(p.root, RDF_TYPE, p.target) and undo is not None:
                undo.append((True, (p.root, RDF_TYPE, p.target)))
            self.notes.append(f"initialization: {short(p.root)} is instantiated as {short(p.target)} "
                              "before the first step (the planner does this; it is not listed among the steps)")
        for i, asserted, retracted in p.steps:
            for t in retracted:
                if not g.remove(*t):
                    raise PlanInputError(
                        f"step {i} retracts ({short(t[0])}, {short(t[1])}, {short(t[2])}), which the knowledge "
                        "base does not hold at that point (is it in its initial state, before planning?)")
                if undo is not None:
                    undo.append((False, t))
            for t in asserted:
                if g.add(*t) and undo is not None:
                    undo.append((True, t))
        return g

    def _initially(self, fn: Callable[[World], object]):
        """``fn(w0)`` on the initial state (in place: with the steps taken back meanwhile)."""
        if not self.in_place:
            return fn(self.w0)
        revert(self.g0, self.undo)
        try:
            return fn(self.w0)
        finally:
            for added, t in self.undo:
                (self.g0.add if added else self.g0.remove)(*t)

    # -- structure helpers over the final world
    def _setup(self) -> None:
        self._check_known()
        self.w0 = World(self.g0, self.onto)
        self.g = self._final_state()
        self.w = World(self.g, self.onto if self.in_place else None)
        w, v = self.w, self.v
        onto = w.onto
        self.consume_props = set(onto.sub_props(v.consumesAffordance))
        self.need_props = set(onto.sub_props(v.needsAffordance)) | self.consume_props
        self.checked_props = (set(onto.sub_props(v.hasPart)) | set(onto.sub_props(v.usesConnection)) |
                              self.consume_props | set(onto.sub_props(v.linksAssemblage)) |
                              set(onto.sub_props(v.linkedByAssemblage)))
        self.links_props = set(onto.sub_props(v.linksAssemblage))
        self.linked_by_props = set(onto.sub_props(v.linkedByAssemblage))
        self.part_props = set(onto.sub_props(v.hasPart))
        # the individuals with an IRI type that are assemblages, in the order of their first IRI
        # type; found per type (a told type of an assemblage class), not by the told types of
        # every typed individual: the same individuals as asking ``has_type(s, Assemblage)``
        typed = self.g.pos.get(RDF_TYPE, {})
        candidates: set[str] = set()
        for o, ss in typed.items():
            if ss and v.Assemblage in self._type_closure(o):
                candidates.update(ss)
        asm: dict[str, None] = {}
        if candidates:
            for o, ss in typed.items():
                if is_iri(o):
                    for s in ss:
                        if s in candidates:
                            asm[s] = None
        for s, _o in w.pairs(v.usesConnection):
            asm[s] = None
        self.assemblages = list(asm)
        self.asm_set = set(asm)
        est = (v.assemblageEstablished, False)
        self.established0 = self._initially(
            lambda w0: {a for a in self.assemblages if any(literal_true(o) for o in w0.values(a, est))})

    def _type_closure(self, t: str) -> frozenset[str] | tuple[str, ...]:
        """The named classes an individual told to be of type ``t`` is an instance of (as
        :meth:`World._type_info` finds them for each of its types)."""
        onto = self.w.onto
        if is_iri(t):
            return onto.class_closure(t)[0]
        found: dict[str, None] = {}
        onto._flatten(t, found, {}, t, set())
        out: dict[str, None] = {}
        for n in found:
            out.update(dict.fromkeys(onto.class_closure(n)[0]))
        return frozenset(out)

    def connection_of(self, a: str) -> list[str]:
        return self.w.values(a, (self.v.usesConnection, False))

    def users(self, c: str) -> list[str]:
        return self.w.values(c, (self.v.usesConnection, True))

    def consumed(self, c: str) -> list[str]:
        return self.w.values(c, (self.v.consumesAffordance, False))

    def owners(self, aff: str) -> list[str]:
        return self.w.values(aff, (self.v.hasAffordance, True))

    def parts(self, c: str) -> list[str]:
        out: dict[str, None] = {}
        for aff in self.consumed(c):
            out.update(dict.fromkeys(self.owners(aff)))
        return list(out)

    def is_fixed(self, p: str) -> bool:
        return self.w.has_type(p, self.v.FixedPart)

    def label(self, x: str) -> str:
        ts = self.w.asserted_types(x)
        return f"{short(x)} ({_names(ts)})" if ts else short(x)

    def restriction_text(self, r: str, origin: str) -> str:
        return f"{self.w.render(r)}" + (f" (stated on {short(origin)})" if is_iri(origin) else "")

    # -- checks 1, 2, 4 (structural)
    def check_affordances(self) -> None:
        by_aff: dict[str, dict[str, None]] = {}
        for c, aff in self.w.pairs(self.v.consumesAffordance):
            by_aff.setdefault(aff, {})[c] = None
        for aff, conns in by_aff.items():
            if len(conns) > 1:
                owner = self.owners(aff)
                of = f" of part {_names(owner)}" if owner else ""
                self.report("affordance-reused", aff,
                            f"affordance {short(aff)}{of} is consumed by {len(conns)} connections "
                            f"({_names(conns)}); an affordance can be consumed by at most one connection")

    def used_connections(self) -> list[str]:
        out: dict[str, None] = {}
        for a in self.assemblages:
            out.update(dict.fromkeys(self.connection_of(a)))
        return list(out)

    def check_connections(self, complete: bool) -> None:
        w = self.w
        for c in self.used_connections():
            users = self.users(c)
            parts = self.parts(c)
            if len(users) > 1:
                self.report("connection-reused", c,
                            f"connection {self.label(c)} is used by {len(users)} assemblages ({_names(users)}); "
                            "an assemblage establishes its own connection, so a connection is used by at most "
                            "one assemblage")
            if complete and len(parts) < 2:
                self.report("connection-parts", c,
                            f"connection {self.label(c)} used by assemblage {_names(users)} joins "
                            f"{len(parts)} part{'s' if len(parts) != 1 else ''} ({_names(parts)}); an assembly "
                            "connection joins at least two distinct parts (the owners of the affordances it consumes)")
            for r, origin in w.restrictions(c):
                pe = w.restriction_prop(r)
                if pe is None or pe[1] or pe[0] not in self.need_props:
                    continue
                out = w.check(c, r)
                if out.ok or (not complete and out.status != EXCESS):
                    continue
                self.report("connection-consumes", c,
                            f"connection {self.label(c)} does not satisfy {self.restriction_text(r, origin)}: "
                            f"{out.detail}")
            self._check_part_reuse(c, users)

    def _roles(self, c: str) -> list[tuple[str, str]]:
        """(restriction node, filler) of the affordance roles the connection's class defines: its
        restrictions ``needsAffordance``/``consumesAffordance`` (or sub-properties) ``exactly 1 F``,
        ``min 1 F`` or ``some F``."""
        w = self.w
        out = []
        for r, _origin in w.restrictions(c):
            pe = w.restriction_prop(r)
            if pe is None or pe[1] or pe[0] not in self.need_props:
                continue
            filler = w.g.first(r, OWL + "someValuesFrom") or w.g.first(r, OWL + "onClass")
            if filler is None:
                continue
            lit = (w.g.first(r, OWL + "qualifiedCardinality") or w.g.first(r, OWL + "minQualifiedCardinality"))
            if lit is not None and literal_int(lit) != 1:
                continue          # a role is one affordance: cardinality 1, or someValuesFrom
            if lit is None and w.g.first(r, OWL + "someValuesFrom") is None:
                continue
            out.append((r, filler))
        return out

    def _check_part_reuse(self, c: str, users: list[str]) -> None:
        w, g = self.w, self.g
        parts = self.parts(c)
        consumed = self.consumed(c)
        for a in users:
            for r, origin in w.restrictions(a):
                pe = w.restriction_prop(r)
                if pe is None or pe[1] or pe[0] not in self.part_props:
                    continue
                lit = None
                filler = THING
                for key in ("qualifiedCardinality", "minQualifiedCardinality"):
                    lit = lit or g.first(r, OWL + key)
                if lit is not None:
                    filler = g.first(r, OWL + "onClass") or THING
                else:
                    lit = g.first(r, OWL + "cardinality") or g.first(r, OWL + "minCardinality")
                n = literal_int(lit) if lit is not None else None
                if n is None or n < 2:
                    continue
                typed = [p for p in parts if w.is_instance(p, filler)]
                if len(typed) >= n:
                    continue
                roles = self._roles(c)
                for p in typed:
                    mine = [x for x in consumed if p in self.owners(x)]
                    if roles:
                        filled = [r2 for r2, f2 in roles if any(w.is_instance(x, f2) for x in mine)]
                        if len(filled) < 2:
                            continue
                        what = ", ".join(w.render(r2) for r2 in filled)
                        self.report("part-reused", p,
                                    f"part {self.label(p)} fills {len(filled)} roles of connection {short(c)} "
                                    f"({what}), but assemblage {short(a)} requires {self.restriction_text(r, origin)}: "
                                    f"distinct parts, and the connection joins only {len(typed)}")
                    elif len(mine) >= 2:
                        self.report("part-reused", p,
                                    f"part {self.label(p)} contributes {len(mine)} affordances ({_names(mine)}) to "
                                    f"connection {short(c)}, but assemblage {short(a)} requires "
                                    f"{self.restriction_text(r, origin)}: distinct parts, and the connection joins "
                                    f"only {len(typed)}")

    # -- check 3 (goal)
    def closure(self) -> tuple[list[str], dict[str, dict[str, None]], dict[str, list[tuple[str, str, Outcome]]]]:
        """The assemblages the root requires, their sub-assemblage edges, and each required
        individual's failed restrictions (on the checked properties)."""
        w = self.w
        root = self.plan.root
        order: dict[str, None] = {root: None}
        queue = [root]
        sub_of: dict[str, dict[str, None]] = {}
        failures: dict[str, list[tuple[str, str, Outcome]]] = {}
        checked_conns: set[str] = set()

        def add(x: str) -> None:
            if x in self.asm_set and x not in order:
                order[x] = None
                queue.append(x)

        def evaluate(x: str, skip_need: bool) -> Record:
            rec: Record = []
            for r, origin in w.restrictions(x):
                pe = w.restriction_prop(r)
                if pe is None or pe[0] not in self.checked_props:
                    continue
                if skip_need and pe[0] in self.need_props and not pe[1]:
                    continue          # a connection's affordance restrictions: connection-consumes
                out = w.check(x, r, rec)
                if not out.ok:
                    failures.setdefault(x, []).append((r, origin, out))
            return rec

        while queue:
            a = queue.pop(0)
            rec = evaluate(a, False)
            for c in self.connection_of(a):
                if c not in checked_conns:
                    checked_conns.add(c)
                    rec += evaluate(c, True)
            for subj, (p, inv), wit in rec:
                if p in self.links_props:
                    if not inv:           # subj is a connection; the witnesses are its sub-assemblages
                        for x in wit:
                            add(x)
                            for u in self.users(subj):
                                if u != x:
                                    sub_of.setdefault(u, {})[x] = None
                    else:                 # subj is an assemblage linked by the witness connections
                        for cw in wit:
                            for u in self.users(cw):
                                add(u)
                                if u != subj:
                                    sub_of.setdefault(u, {})[subj] = None
                elif p in self.linked_by_props:
                    for x in wit:
                        add(x)
                        if x == subj:
                            continue
                        if not inv:       # subj is linked by x: subj is a sub-assemblage of x
                            sub_of.setdefault(x, {})[subj] = None
                        else:
                            sub_of.setdefault(subj, {})[x] = None
                else:
                    for x in wit:
                        add(x)
        return list(order), sub_of, failures

    def check_goal(self) -> tuple[list[str], dict[str, dict[str, None]]]:
        w, p = self.w, self.plan
        required, sub_of, failures = self.closure()
        for x, fails in failures.items():
            what = "assemblage" if x in self.asm_set else "connection"
            for r, origin, out in fails:
                self.report("restriction", x, f"{what} {self.label(x)} does not satisfy "
                                              f"{self.restriction_text(r, origin)}: {out.detail}")
        root = p.root
        if not w.has_type(root, p.target):
            self.report("target-not-reached", root, f"root {short(root)} is not a {short(p.target)} in the final state")
        else:
            _named, target_rs = w.onto.class_closure(p.target)
            target_set = {r for r, _o in target_rs}
            bad = [(r, origin, out) for r, origin, out in failures.get(root, []) if r in target_set]
            if bad:
                r, origin, out = bad[0]
                more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
                self.report("target-not-reached", root,
                            f"root {short(root)} is not a complete {short(p.target)}: it does not satisfy "
                            f"{self.restriction_text(r, origin)}{more}")
        return required, sub_of

    # -- check 5 (actions)
    @staticmethod
    def _tag(k: int, act: _Action) -> str:
        """'action N': N is the position in execution order (and the designator's index if it differs)."""
        return f"action {k + 1}" + (f" [index {act.index}]" if act.index != k + 1 else "")

    def check_actions(self, required: list[str], sub_of: dict[str, dict[str, None]]) -> None:
        w, v, acts = self.w, self.v, self.plan.actions
        by_asm: dict[str, list[int]] = {}
        for k, action in enumerate(acts):
            by_asm.setdefault(action.assemblage, []).append(k)
        req_set = set(required)
        for a in required:
            if a in self.established0:
                continue
            n = len(by_asm.get(a, []))
            if n == 0:
                self.report("missing-action", a, f"assemblage {self.label(a)} is required by {short(self.plan.root)} "
                                                 "and not established, but no action establishes it")
            elif n > 1:
                which = ", ".join(self._tag(k, acts[k]) for k in by_asm[a])
                self.report("duplicate-action", a, f"assemblage {self.label(a)} is established by {n} actions "
                                                   f"({which}); exactly one is needed")
        established = set(self.established0)
        released: set[str] = set()
        first_action = {a: ks[0] for a, ks in by_asm.items()}

        def conn_established(c: str) -> bool:
            if c in released:
                return False
            us = self.users(c)
            return not us or any(u in established for u in us)

        bodies = _Bodies(self, [e for e in self.used_connections_all() if conn_established(e)])

        for k, act in enumerate(acts):
            a, c, m = act.assemblage, act.connection, act.part
            tag = self._tag(k, act)
            if a not in self.asm_set:
                self.report("unneeded-action", a, f"{tag} establishes {short(a)}, which is not an assemblage in the "
                                                  "plan's final state")
            elif a not in req_set:
                self.report("unneeded-action", a, f"{tag} establishes assemblage {self.label(a)}, which "
                                                  f"{short(self.plan.root)} does not require")
            elif a in self.established0:
                self.report("unneeded-action", a, f"{tag} establishes assemblage {self.label(a)}, which is "
                                                  "already established initially")
            conns = self.connection_of(a)
            if c not in conns:
                self.report("action-parts", a, f"{tag} makes connection {short(c)} for assemblage {short(a)}, "
                                               f"but {short(a)} uses connection {_names(conns)}")
            expected = self.parts(c)
            given = [m, *act.with_parts]
            if sorted(set(given)) != sorted(expected) or len(set(given)) != len(given):
                self.report("action-parts", a, f"{tag} moves {short(m)} into {_names(act.with_parts)}, but connection "
                                               f"{short(c)} joins {_names(expected)}")
            if self.is_fixed(m):
                self.report("action-parts", a, f"{tag} moves {short(m)}, which is a fixed part")
            # order: sub-assemblages first
            for b in sub_of.get(a, {}):
                if b in established:
                    continue
                j = first_action.get(b)
                if j is not None and j > k:
                    self.report("action-order", a, f"{tag} establishes assemblage {short(a)} before its "
                                                   f"sub-assemblage {short(b)} ({self._tag(j, acts[j])})")
            current = set(act.releases) - {c}     # releasing the connection it makes is no release
            # the rigid group that moves with the mobile part
            group: dict[str, None] = {m: None}
            todo = [m]
            while todo:
                q = todo.pop(0)
                if self.is_fixed(q):
                    continue
                for aff in w.values(q, (v.hasAffordance, False)):
                    for e in w.values(aff, (v.consumesAffordance, True)):
                        if e == c or not conn_established(e):
                            continue
                        for q2 in self.parts(e):
                            if q2 not in group:
                                group[q2] = None
                                todo.append(q2)
            movers = [q for q in group if not self.is_fixed(q)]
            for q in movers:
                for aff in w.values(q, (v.hasAffordance, False)):
                    for e in w.values(aff, (v.consumesAffordance, True)):
                        if e == c or not conn_established(e) or e in current:
                            continue
                        for f in self.parts(e):
                            if f != q and self.is_fixed(f):
                                via = "" if q == m else f" (rigidly connected to {short(m)})"
                                self.report("fixture-not-released", e,
                                            f"{tag} moves {short(m)}, but {short(q)}{via} is attached to fixed part "
                                            f"{short(f)} by established connection {short(e)}, which the action does "
                                            "not release (release_from_fixtures / take_out_of_holder) and the plan "
                                            "does not retract")
            bodies.release(current - released)
            self._check_bodies(bodies, act, tag)
            released |= current
            self._check_grasp(act, tag, m, c, movers, conn_established)
            established.add(a)
            bodies.establish([e for e in self.connection_of(a) if e not in released])

    def _check_bodies(self, bodies: _Bodies, act: _Action, tag: str) -> None:
        """The connection's parts form at most two bodies before the action (fixed parts: the world)."""
        joined = [act.part, *act.with_parts]
        groups: dict[str, list[str]] = {}
        for q in joined:
            groups.setdefault(bodies.body(q), []).append(q)
        if len(groups) > 2:
            mobile = bodies.body(act.part)
            loose = [g for r, g in groups.items() if r != mobile]
            self.report("action-bodies", act.assemblage,
                        f"{tag} joins {len(groups)} bodies, not two: it moves {short(act.part)} into "
                        + " and ".join(_names(g) for g in loose)
                        + f", {len(loose)} bodies that no established connection or fixture holds together "
                        "before it (a connection that should join them first is missing)")

    def used_connections_all(self) -> list[str]:
        """Every connection of the final state (with the parts it joins)."""
        out: dict[str, None] = {}
        for e, _aff in self.w.pairs(self.v.consumesAffordance):
            out[e] = None
        return list(out)

    def _check_grasp(self, act: _Action, tag: str, m: str, c: str, movers: list[str],
                     conn_established: Callable[[str], bool]) -> None:
        w, v = self.w, self.v
        aff = act.grasp_affordance
        if not act.has_grasp or aff is None:
            self.report("not-graspable", m, f"{tag} moves {short(m)} without a grasp")
            return
        if act.grasp_part is not None and act.grasp_part != m:
            self.report("not-graspable", aff, f"{tag} grasps {short(act.grasp_part)}, but it moves {short(m)}")
        owners = self.owners(aff)
        if act.grasp_via is not None and act.grasp_via not in owners:
            self.report("not-graspable", aff, f"{tag} grasps affordance {short(aff)} via {short(act.grasp_via)}, "
                                              f"but the affordance belongs to {_names(owners)}")
        if not any(o in movers for o in owners):
            self.report("not-graspable", aff, f"{tag} grasps affordance {short(aff)} of {_names(owners)}, which is "
                                              f"not an affordance of {short(m)} or of a part rigidly connected to it")
        if not w.has_type(aff, v.GraspingAffordance):
            self.report("not-graspable", aff, f"{tag} grasps {short(m)} at {self.label(aff)}, which is not a "
                                              f"{short(v.GraspingAffordance)}")
        if aff in self.consumed(c):
            self.report("not-graspable", aff, f"{tag} grasps {short(m)} at affordance {short(aff)}, which its own "
                                              f"connection {short(c)} consumes")
        for e in w.values(aff, (v.blocksAffordance, True)):
            if e != c and conn_established(e):
                self.report("not-graspable", aff, f"{tag} grasps {short(m)} at affordance {short(aff)}, which "
                                                  f"established connection {short(e)} blocks")

    # -- run
    def run(self) -> Report:
        self._setup()
        complete = self.plan.complete
        self.check_affordances()
        self.check_connections(complete)
        if complete:
            required, sub_of = self.check_goal()
            self.check_actions(required, sub_of)
        else:
            self.notes.append("the plan is incomplete: only structural violations (affordance-reused, "
                              "connection-reused, connection-parts, connection-consumes beyond repair, part-reused) "
                              "are reported")
        for u in list(self.w.unsupported):
            self.notes.append(f"not evaluated (assumed to hold): {u}")
        valid = not self.violations
        return Report(valid, list(self.violations), complete, self.notes)


def validate_plan(kb: KnowledgeBase, plan_json: dict) -> Report:
    """Validate a plan (``owlassembly plan --format json`` output, as parsed JSON) against ``kb``
    in its initial state. Raises :class:`PlanInputError` on malformed plans or plans that refer to
    IRIs the knowledge base lacks; never modifies ``kb``."""
    return _Validator(graph_from_kb(kb), plan_json).run()


def _undo_steps(g: Graph, plan_json: dict, undo: list[tuple[bool, tuple[str, str, str]]] | None = None) -> None:
    """Take the plan's steps back on ``g``, last step first (retract what each step asserted,
    restore what it retracted); with ``undo``, record each effective change there."""
    steps = plan_json.get("steps") if isinstance(plan_json, dict) else None
    for st in reversed(steps if isinstance(steps, list) else []):
        if not isinstance(st, dict):
            continue
        for t in st.get("asserted") or ():
            if isinstance(t, (list, tuple)) and len(t) == 3:
                x = (str(t[0]), str(t[1]), str(t[2]))
                if g.remove(*x) and undo is not None:
                    undo.append((False, x))
        for t in st.get("retracted") or ():
            if isinstance(t, (list, tuple)) and len(t) == 3:
                x = (str(t[0]), str(t[1]), str(t[2]))
                if g.add(*x) and undo is not None:
                    undo.append((True, x))


def revert(g: Graph, undo: list[tuple[bool, tuple[str, str, str]]]) -> None:
    """Take back the effective changes ``undo`` records ((added?, triple), in the order made)."""
    for added, t in reversed(undo):
        if added:
            g.remove(*t)
        else:
            g.add(*t)


def _touches_schema(plan_json: dict) -> bool:
    steps = plan_json.get("steps") if isinstance(plan_json, dict) else None
    for st in steps if isinstance(steps, list) else []:
        if isinstance(st, dict):
            for key in ("asserted", "retracted"):
                for t in st.get(key) or ():
                    if isinstance(t, (list, tuple)) and len(t) == 3 and is_schema_predicate(str(t[1])):
                        return True
    return False


def validate_final(kb: KnowledgeBase, plan_json: dict, *, mirror: Mirror | None = None) -> Report:
    """:func:`validate_plan` for a knowledge base in its *final* state, right after planning (as
    ``owlassembly plan`` does): the initial state is recovered by undoing the plan's steps, last
    step first (retract what each step asserted, restore what it retracted).

    With a ``mirror`` (:class:`Mirror`, the validator's own graph of ``kb`` kept up to date) the
    graph is not built again: it is brought to the store's state, the steps are undone and redone
    on it in place and every change is taken back afterwards (the mirror again equals the store),
    and its ontology is reused while no change touched the triples it reads. The verdict is the
    same as without it."""
    if mirror is None or not isinstance(plan_json, dict) or _touches_schema(plan_json):
        g = mirror.graph_copy(kb) if mirror is not None else graph_from_kb(kb)
        _undo_steps(g, plan_json)
        return _Validator(g, plan_json).run()
    g = mirror.current(kb)
    undo: list[tuple[bool, tuple[str, str, str]]] = []
    validator = None
    try:
        _undo_steps(g, plan_json, undo)
        validator = _Validator(g, plan_json, onto=mirror.ontology(), in_place=True)
        return validator.run()
    except BaseException:
        mirror.invalidate()   # never leave a graph that may differ from the store
        raise
    finally:
        if validator is not None:
            revert(g, validator.undo)
        revert(g, undo)


class Mirror:
    """The validator's own string graph of one knowledge base, kept equal to its store so that a
    validation need not copy the whole knowledge base again (the loop checks every repair of a
    task's plan; issue 17).

    It is built once with :func:`graph_from_kb` and then follows the store by the changes it is
    given (:meth:`advance`): each comes with the store version it starts from and the version it
    brings the store to, and is applied only when the mirror is at the start version (the store's
    version moves with every change, a rolled-back one too). A mirror that cannot follow — changes
    it was not given, an error during a validation — rebuilds itself from the store the next time
    it is used (:meth:`current`; :attr:`rebuilds` counts the builds). It keeps an :class:`Ontology`
    of its graph while no change touched a predicate the ontology reads (:func:`is_schema_predicate`).
    Only the store's triples are read, through the term table's texts, never the planner's
    reasoning."""

    def __init__(self) -> None:
        self.graph: Graph | None = None
        self.version: int | None = None
        self.rebuilds = 0
        self._onto: Ontology | None = None

    def invalidate(self) -> None:
        self.version = None

    def current(self, kb: KnowledgeBase) -> Graph:
        """The graph, equal to ``kb``'s store now (rebuilt if it could not follow)."""
        if self.graph is None or self.version != kb.store.version or self.graph.size != len(kb.store):
            self.graph = graph_from_kb(kb)
            self.version = kb.store.version
            self._onto = None
            self.rebuilds += 1
        return self.graph

    def graph_copy(self, kb: KnowledgeBase) -> Graph:
        return self.current(kb).copy()

    def ontology(self) -> Ontology:
        if self._onto is None:
            assert self.graph is not None, "the ontology of a built mirror"
            self._onto = Ontology(self.graph)
        return self._onto

    def advance(self, kb: KnowledgeBase, changes: Iterable[tuple[bool, tuple[int, int, int]]],
                before: int, after: int) -> bool:
        """Apply ``changes`` ((added?, (s, p, o)) of the store's term ids, in order), which took
        the store from version ``before`` to ``after``. Returns whether the mirror follows (it is
        at ``after``); otherwise it is stale and rebuilds when next used."""
        if self.graph is None or self.version is None or self.version != before:
            self.version = None
            return False
        text = kb.terms.text
        g = self.graph
        for added, (s, p, o) in changes:
            ts, tp, to = text(s), text(p), text(o)
            if added:
                g.add(ts, tp, to)
            else:
                g.remove(ts, tp, to)
            if is_schema_predicate(tp):
                self._onto = None
        self.version = after
        return True


def read_plan_file(path: str | os.PathLike) -> dict:

    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_PLAN_BYTES + 1)
    except FileNotFoundError:
        raise PlanInputError(f"{path}: no such plan file") from None
    except OSError as e:
        raise PlanInputError(f"{path}: cannot read plan: {e.strerror}") from None
    if len(raw) > MAX_PLAN_BYTES:
        raise PlanInputError(f"{path}: the plan file is larger than {MAX_PLAN_BYTES // MiB} MiB, the limit for one plan")
    try:
        data = json.loads(raw.decode("utf-8"), parse_constant=reject_constant)
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise PlanInputError(f"{path}: not valid JSON: {e}") from None
    except ValueError as e:
        raise PlanInputError(f"{path}: not valid JSON: {e}") from None
    except RecursionError:
        raise PlanInputError(f"{path}: not a plan: the JSON nests too deeply "
                             "(`owlassembly plan --format json` writes a few levels)") from None
    if not isinstance(data, dict):
        raise PlanInputError(f"{path}: malformed plan: expected a JSON object")
    return data


def validate_plan_file(kb: KnowledgeBase, path: str | os.PathLike) -> Report:
    """:func:`validate_plan` on a JSON file."""
    return validate_plan(kb, read_plan_file(path))


__all__ = ["ALL_CODES", "KNOWROB", "OWLASSEMBLY", "SCHEMA_PREDICATES", "STRUCTURAL_CODES", "Graph", "Mirror",
           "Ontology", "PlanInputError", "Report", "Violation", "Vocabulary", "World", "detect_vocabulary",
           "graph_from_kb", "is_schema_predicate", "read_plan_file", "short", "validate_final", "validate_plan",
           "validate_plan_file"]
