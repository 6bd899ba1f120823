"""The defined order in which a load's triples enter the store (issue 18).

Everything the planner enumerates (the restrictions of a class, the instances of a class, the
values of a property, the sub-classes of a class) comes out of the store in insertion order
(:mod:`owlassembly.store`), and where the strategy's criteria tie, that order decides: which of
five identical bolts is taken, which restriction's agenda item comes first. So that a plan does
not depend on the syntax a product was written in, nor on the order of its triples or axioms (a
parser, Protégé or py-horned-owl may write them in any order), the loader puts every load's
triples into the store sorted by :func:`triple_key`:

* a triple by (subject, predicate, object);
* IRIs before blank nodes before literals;
* IRIs by their text with runs of digits compared as numbers (``Bolt_2`` before ``Bolt_10``);
* literals by lexical form, datatype, language;
* a blank node by its content — the sorted (predicate, object) pairs of its own triples, blank
  objects by their content in turn, an RDF list by its members in list order (the order every OWL
  syntax keeps) — then by where it occurs (the least (predicate, subject) pointing at it). A blank
  node nested more than :data:`MAX_STRUCTURAL_HEIGHT` levels deep, or on a cycle, is keyed by a
  hash of its neighbourhood instead (colour refinement), which no labelling changes either.

The order depends on the triples only: the same graph, in any syntax and any order, is stored
(and planned) the same way. Blank nodes with the same content and context are interchangeable.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterable

from ..terms import IRI, BNode, Literal, Term
from ..vocab import RDF_FIRST, RDF_NIL, RDF_REST

RawTriple = tuple[Term, Term, Term]

#: blank nodes nested deeper than this (lists count by their members' depth, not their length)
#: are keyed by a neighbourhood hash (bounded recursion and key size)
MAX_STRUCTURAL_HEIGHT = 48
_WL_ROUNDS = 6
_DIGITS = re.compile(r"(\d+)")
_FIRST, _REST, _NIL = IRI(RDF_FIRST), IRI(RDF_REST), IRI(RDF_NIL)


def natural_key(text: str) -> tuple:
    """``text`` with its runs of ASCII/Unicode decimal digits compared as numbers, then as text
    (``x01`` and ``x1`` are told apart)."""
    parts = _DIGITS.split(text)
    parts[1::2] = [int(p) for p in parts[1::2]]  # type: ignore[call-overload]
    return (tuple(parts), text)


class _Keys:
    def __init__(self, triples: list[RawTriple]) -> None:
        out: dict[Term, list[tuple[Term, Term]]] = {}
        inc: dict[Term, list[tuple[Term, Term]]] = {}
        for s, p, o in triples:
            if type(s) is BNode:
                out.setdefault(s, []).append((p, o))
            if type(o) is BNode:
                inc.setdefault(o, []).append((p, s))
        self.out, self.inc = out, inc
        self._iri: dict[Term, tuple] = {}
        self._content: dict[Term, tuple] = {}
        self._full: dict[Term, tuple] = {}
        self._lists()
        self._height = self._heights()
        self._wl: dict[Term, str] | None = None

    # -- blank node structure --------------------------------------------------------------
    def _lists(self) -> None:
        """Well-formed RDF lists (cells with exactly rdf:first and rdf:rest, each but the first
        reached only from the cell before it, ending in rdf:nil): ``members`` of the first cell,
        ``cell_of``: a later cell -> (first cell, position)."""
        cells: dict[Term, tuple[Term, Term]] = {}
        for b, edges in self.out.items():
            if len(edges) == 2:
                first = next((o for p, o in edges if p == _FIRST), None)
                rest = next((o for p, o in edges if p == _REST), None)
                if first is not None and rest is not None:
                    cells[b] = (first, rest)
        self.members: dict[Term, list[Term]] = {}
        self.cell_of: dict[Term, tuple[Term, int]] = {}

        def continues(x: Term) -> bool:
            return x in cells and len(self.inc.get(x, ())) == 1

        for head in cells:
            if continues(head) and self.inc[head][0][1] in cells:
                continue  # not a first cell
            chain, node, seen = [head], cells[head][1], {head}
            while node != _NIL and continues(node) and node not in seen:
                seen.add(node)
                chain.append(node)
                node = cells[node][1]
            if node != _NIL:
                continue  # malformed: its cells are keyed as plain blank nodes
            self.members[head] = [cells[c][0] for c in chain]
            for i, c in enumerate(chain[1:], 1):
                self.cell_of[c] = (head, i)

    def _children(self, b: Term) -> list[Term]:
        """The blank nodes b's content is made of."""
        if b in self.cell_of:
            return [self.cell_of[b][0]]
        objs = self.members[b] if b in self.members else [o for _p, o in self.out.get(b, ())]
        return [o for o in objs if type(o) is BNode]

    def _heights(self) -> dict[Term, float]:
        """Nesting height of every blank node (a list counts by its members' height, not its
        length), inf on or above a cycle; iterative (no recursion on deep input)."""
        inf = float("inf")
        height: dict[Term, float] = {}
        on_path: set[Term] = set()
        for root in self.out:
            if root in height:
                continue
            stack = [(root, iter(self._children(root)))]
            on_path.add(root)
            while stack:
                node, it = stack[-1]
                child = next(it, None)
                if child is None:
                    stack.pop()
                    on_path.discard(node)
                    if height.get(node) != inf:
                        height[node] = max((height.get(c, 0.0) for c in self._children(node)), default=0.0) + 1
                    continue
                if child in on_path:  # a cycle: it and everything above it is keyed by hash
                    for n, _ in stack:
                        height[n] = inf
                elif child not in height:
                    on_path.add(child)
                    stack.append((child, iter(self._children(child))))
        return height

    def _wl_labels(self) -> dict[Term, str]:
        """Colour refinement over the blank nodes' neighbourhoods (for deep or cyclic ones)."""
        if self._wl is None:
            bnodes = list(self.out.keys() | self.inc.keys())
            label = dict.fromkeys(bnodes, "")

            def k(x: Term) -> str:
                return label[x] if type(x) is BNode else f"{type(x).__name__}:{x}"

            for _ in range(_WL_ROUNDS):
                label = {b: hashlib.sha256(repr((sorted((str(p), k(o)) for p, o in self.out.get(b, ())),
                                                 sorted((str(p), k(s)) for p, s in self.inc.get(b, ())))).encode()
                                           ).hexdigest() for b in bnodes}
            self._wl = label
        return self._wl

    # -- keys ------------------------------------------------------------------------------
    def value(self, x: Term) -> tuple:
        """The key of a term as an object inside a blank node's content (no context)."""
        t = type(x)
        if t is IRI:
            k = self._iri.get(x)
            if k is None:
                k = self._iri[x] = (0, natural_key(x.value))  # type: ignore[union-attr]
            return k
        if t is Literal:
            return (2, x.lexical, x.datatype, x.language or "")  # type: ignore[union-attr]
        return (1, self.content(x))

    def content(self, b: Term) -> tuple:
        c = self._content.get(b)
        if c is None:
            if self._height.get(b, 1.0) > MAX_STRUCTURAL_HEIGHT:
                c = (1, self._wl_labels()[b])
            elif b in self.members:
                c = (0, ((self.value(_FIRST), (3, tuple(self.value(m) for m in self.members[b]))),))
            elif b in self.cell_of:
                head, i = self.cell_of[b]
                c = (2, self.content(head), i)
            else:
                c = (0, tuple(sorted((self.value(p), self.value(o)) for p, o in self.out.get(b, ()))))
            self._content[b] = c
        return c

    def term(self, x: Term) -> tuple:
        """The key of a term in a triple: for a blank node its content, then its context."""
        if type(x) is not BNode:
            return self.value(x)
        k = self._full.get(x)
        if k is None:
            ctx = min(((self.value(p), self.value(s)) for p, s in self.inc.get(x, ())), default=())
            k = self._full[x] = (1, self.content(x), ctx)
        return k


def canonical_order(triples: Iterable[RawTriple]) -> list[RawTriple]:
    """The distinct triples in the defined order of this module (see the module docstring)."""
    ts = list(dict.fromkeys(triples))
    keys = _Keys(ts)
    key = keys.term
    ts.sort(key=lambda t: (key(t[0]), key(t[1]), key(t[2])))
    return ts
