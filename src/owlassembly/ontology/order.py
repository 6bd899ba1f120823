"""The defined order in which a load's triples enter the store (issue 18).

Everything the planner enumerates (the restrictions of a class, the instances of a class, the
values of a property, the sub-classes of a class) comes out of the store in insertion order
(:mod:`owlassembly.store`), and where the strategy's criteria tie, that order decides: which of
five identical bolts is taken, which restriction's agenda item comes first. So that a plan does
not depend on the syntax a product was written in, nor on the order of its triples or axioms (a
parser, Protégé or py-horned-owl may write them in any order), the loader puts every load's
triples into the store in this order (:func:`canonical_coded`; term ids are given in it too):

* a triple by (subject, predicate, object);
* IRIs before blank nodes before literals;
* IRIs by their text with runs of digits compared as numbers (``Bolt_2`` before ``Bolt_10``);
* literals by lexical form, datatype, language;
* a blank node by its content — the sorted (predicate, object) pairs of its own triples, blank
  objects by their content in turn, an RDF list by its members in list order (the order every OWL
  syntax keeps) — then by where it occurs (the least (predicate, subject) pointing at it). A blank
  node nested more than :data:`MAX_STRUCTURAL_HEIGHT` levels deep is keyed by a hash of that
  content instead, one on a cycle of blank nodes by a hash of its neighbourhood (colour
  refinement); no labelling changes either.

The order depends on the triples only: the same graph, in any syntax and any order, is stored
(and planned) the same way. Blank nodes with the same content and context are interchangeable.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterable

from ..gcpolicy import fewer_collections
from ..terms import IRI, BNode, Literal, Term
from ..vocab import RDF_FIRST, RDF_NIL, RDF_REST

RawTriple = tuple[Term, Term, Term]

#: blank nodes nested deeper than this (lists count by their members' depth, not their length)
#: are keyed by a hash of their content (bounded recursion and key size)
MAX_STRUCTURAL_HEIGHT = 48
#: most rounds of colour refinement (blank nodes on a cycle)
_WL_ROUNDS = 64
_DIGITS = re.compile(r"[0-9]+")


def _run(m: re.Match) -> str:
    digits = m.group().lstrip("0")
    return "0" + chr(0x40 + len(digits)) + digits


def natural_key(text: str) -> tuple[str, str]:
    """``text`` with its runs of digits (0-9) compared by their value (``Bolt_2`` before
    ``Bolt_10``), then as written (``x01`` before ``x1``): a run is written as ``0``, its length
    and its digits without leading zeros, so that plain string comparison does the rest."""
    return (_DIGITS.sub(_run, text), text)


_IRI_KIND, _BNODE_KIND, _LITERAL_KIND = 0, 1, 2


class _Keys:
    """Keys of the distinct terms of a set of triples, the terms coded as ints (their position in
    ``terms``) so that the work is on ints and strings, not on term objects."""

    def __init__(self, terms: list[Term], triples: list[tuple[int, int, int]], iri_code: dict[str, int]) -> None:
        self.terms = terms
        out: dict[int, list[tuple[int, int]]] = {}
        inc: dict[int, list[tuple[int, int]]] = {}
        bnode = [type(t) is BNode for t in terms]
        for s, p, o in triples:
            if bnode[s]:
                out.setdefault(s, []).append((p, o))
            if bnode[o]:
                inc.setdefault(o, []).append((p, s))
        self.bnode = bnode
        self.out, self.inc = out, inc
        self._value: dict[int, tuple] = {}
        self._content: dict[int, tuple] = {}
        self._wl: dict[int, str] | None = None
        self._digests: dict[int, str] = {}
        self._first, self._rest, self._nil = (iri_code.get(x, -1) for x in (RDF_FIRST, RDF_REST, RDF_NIL))
        self._lists()
        self._height = self._heights()

    # -- blank node structure --------------------------------------------------------------
    def _lists(self) -> None:
        """Well-formed RDF lists (cells with exactly rdf:first and rdf:rest, each but the first
        reached only from the cell before it, ending in rdf:nil): ``members`` of the first cell,
        ``cell_of``: a later cell -> (first cell, position)."""
        first_p, rest_p, nil = self._first, self._rest, self._nil
        cells: dict[int, tuple[int, int]] = {}
        for b, edges in self.out.items():
            if len(edges) == 2:
                first = next((o for p, o in edges if p == first_p), None)
                rest = next((o for p, o in edges if p == rest_p), None)
                if first is not None and rest is not None:
                    cells[b] = (first, rest)
        self.members: dict[int, list[int]] = {}
        self.cell_of: dict[int, tuple[int, int]] = {}
        inc = self.inc

        def continues(x: int) -> bool:
            return x in cells and len(inc.get(x, ())) == 1

        for head in cells:
            if continues(head) and inc[head][0][1] in cells:
                continue  # not a first cell
            chain, node, seen = [head], cells[head][1], {head}
            while node != nil and continues(node) and node not in seen:
                seen.add(node)
                chain.append(node)
                node = cells[node][1]
            if node != nil:
                continue  # malformed: its cells are keyed as plain blank nodes
            self.members[head] = [cells[c][0] for c in chain]
            for i, c in enumerate(chain[1:], 1):
                self.cell_of[c] = (head, i)

    def _children(self, b: int) -> list[int]:
        """The blank nodes b's content is made of."""
        if b in self.cell_of:
            return [self.cell_of[b][0]]
        objs = self.members[b] if b in self.members else [o for _p, o in self.out.get(b, ())]
        return [o for o in objs if self.bnode[o]]

    def _heights(self) -> dict[int, float]:
        """Nesting height of every blank node (a list counts by its members' height, not its
        length), inf on or above a cycle; iterative (no recursion on deep input)."""
        inf = float("inf")
        height: dict[int, float] = {}
        on_path: set[int] = set()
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

    def _text(self, c: int) -> str:
        x = self.terms[c]
        return f"{type(x).__name__}:{x}"

    def _digest(self, root: int) -> str:
        """A hash of the content of an acyclic blank node (its own triples, its blank objects'
        contents in turn, lists in order), computed bottom-up without recursion."""
        digest = self._digests
        stack = [root]
        while stack:
            b = stack[-1]
            if b in digest:
                stack.pop()
                continue
            todo = [c for c in self._children(b) if c not in digest]
            if todo:
                stack.extend(todo)
                continue
            stack.pop()

            def k(x: int) -> str:
                return digest[x] if self.bnode[x] else self._text(x)

            if b in self.members:
                text = repr(("list", [k(m) for m in self.members[b]]))
            elif b in self.cell_of:
                head, i = self.cell_of[b]
                text = repr(("cell", digest[head], i))
            else:
                text = repr(sorted((self._text(p), k(o)) for p, o in self.out.get(b, ())))
            digest[b] = hashlib.sha256(text.encode()).hexdigest()
        return digest[root]

    def _wl_labels(self) -> dict[int, str]:
        """Colour refinement over the blank nodes' neighbourhoods, until it tells no more nodes
        apart (at most :data:`_WL_ROUNDS` rounds): for blank nodes on a cycle."""
        if self._wl is None:
            bnodes = list(self.out.keys() | self.inc.keys())
            label = dict.fromkeys(bnodes, "")
            classes = 1

            def k(x: int) -> str:
                return label[x] if self.bnode[x] else self._text(x)

            for _ in range(_WL_ROUNDS):
                label = {b: hashlib.sha256(repr((sorted((self._text(p), k(o)) for p, o in self.out.get(b, ())),
                                                 sorted((self._text(p), k(s)) for p, s in self.inc.get(b, ())))
                                                ).encode()).hexdigest() for b in bnodes}
                n = len(set(label.values()))
                if n == classes:
                    break
                classes = n
            self._wl = label
        return self._wl

    # -- keys ------------------------------------------------------------------------------
    def value(self, c: int) -> tuple:
        """The key of a term as an object inside a blank node's content (no context)."""
        k = self._value.get(c)
        if k is None:
            x = self.terms[c]
            t = type(x)
            if t is IRI:
                k = (_IRI_KIND, *natural_key(x.value))  # type: ignore[union-attr]
            elif t is Literal:
                k = (_LITERAL_KIND, x.lexical, x.datatype, x.language or "")  # type: ignore[union-attr]
            else:
                k = (_BNODE_KIND, self.content(c))
            self._value[c] = k
        return k

    def content(self, b: int) -> tuple:
        c = self._content.get(b)
        if c is None:
            h = self._height.get(b, 1.0)
            if h == float("inf"):
                c = (1, self._wl_labels()[b])
            elif h > MAX_STRUCTURAL_HEIGHT:
                c = (1, self._digest(b))
            elif b in self.members:
                c = (0, ((self.value(self._first), (3, tuple(self.value(m) for m in self.members[b]))),))
            elif b in self.cell_of:
                head, i = self.cell_of[b]
                c = (2, self.content(head), i)
            else:
                c = (0, tuple(sorted((self.value(p), self.value(o)) for p, o in self.out.get(b, ()))))
            self._content[b] = c
        return c

    def term(self, c: int) -> tuple:
        """The key of a term in a triple: for a blank node its content, then its context."""
        if not self.bnode[c]:
            return self.value(c)
        ctx = min(((self.value(p), self.value(s)) for p, s in self.inc.get(c, ())), default=())
        return (_BNODE_KIND, self.content(c), ctx)


@fewer_collections  # many small tuples, no cycles: the collector's full passes are wasted here
def canonical_coded(triples: Iterable[RawTriple]) -> tuple[list[Term], list[int], list[tuple[int, int, int]]]:
    """The triples in the defined order of this module, coded: ``(terms, ranked, coded)``, each
    triple of ``coded`` as three positions in ``terms``, and ``ranked`` the positions of the
    terms in their defined order (in which to give them ids, so that ids are defined too).
    Repeated triples are kept (next to each other). Predicates must be IRIs."""
    return _canonical_coded(triples)


def _canonical_coded(triples: Iterable[RawTriple]) -> tuple[list[Term], list[int], list[tuple[int, int, int]]]:
    iri_code: dict[str, int] = {}
    other_code: dict[Term, int] = {}
    terms: list[Term] = []
    coded: list[tuple[int, int, int]] = []
    add, iri_get, other_get, new_term = coded.append, iri_code.get, other_code.get, terms.append
    for s, p, o in triples:
        if type(s) is IRI:
            cs = iri_get(s.value)
            if cs is None:
                cs = iri_code[s.value] = len(terms)
                new_term(s)
        else:
            cs = other_get(s)
            if cs is None:
                cs = other_code[s] = len(terms)
                new_term(s)
        cp = iri_get(p.value)  # type: ignore[union-attr]  # a predicate is an IRI (checked before)
        if cp is None:
            cp = iri_code[p.value] = len(terms)  # type: ignore[union-attr]
            new_term(p)
        if type(o) is IRI:
            co = iri_get(o.value)
            if co is None:
                co = iri_code[o.value] = len(terms)
                new_term(o)
        else:
            co = other_get(o)
            if co is None:
                co = other_code[o] = len(terms)
                new_term(o)
        add((cs, cp, co))
    keys = _Keys(terms, coded, iri_code)
    n = len(terms)
    rank = [0] * n
    ranked = sorted(range(n), key=keys.term)
    for r, c in enumerate(ranked):
        rank[c] = r
    coded.sort(key=lambda t: (rank[t[0]] * n + rank[t[1]]) * n + rank[t[2]])
    return terms, ranked, coded


def canonical_order(triples: Iterable[RawTriple]) -> list[RawTriple]:
    """The distinct triples in the defined order of this module (see the module docstring)."""
    terms, _ranked, coded = canonical_coded(triples)
    return [(terms[s], terms[p], terms[o]) for s, p, o in dict.fromkeys(coded)]
