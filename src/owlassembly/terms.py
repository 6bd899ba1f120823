"""Interned RDF terms: IRIs, blank nodes and literals are ints in the hot paths.

The table keeps one immutable term object per id (strings at the edges, as owlready2's
"storids"). Kinds are kept apart: an IRI and a blank node with the same label are different terms.
"""

from __future__ import annotations

from dataclasses import dataclass

from .vocab import XSD, XSD_STRING


@dataclass(frozen=True, slots=True)
class IRI:
    value: str

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True, slots=True)
class BNode:
    label: str

    def __str__(self) -> str:
        return "_:" + self.label


@dataclass(frozen=True, slots=True)
class Literal:
    lexical: str
    datatype: str = XSD_STRING
    language: str | None = None

    def __str__(self) -> str:
        if self.language:
            return f'"{self.lexical}"@{self.language}'
        if self.datatype == XSD_STRING:
            return f'"{self.lexical}"'
        return f'"{self.lexical}"^^<{self.datatype}>'

    def python_value(self) -> object:
        """The literal as a Python value where the datatype says so (bool, int, float), else text."""
        dt = self.datatype
        lex = self.lexical.strip()
        if dt == XSD + "boolean":
            return lex in ("true", "1")
        if dt in (XSD + "int", XSD + "integer", XSD + "nonNegativeInteger", XSD + "long",
                  XSD + "short", XSD + "positiveInteger", XSD + "unsignedInt"):
            return int(lex)
        if dt in (XSD + "float", XSD + "double", XSD + "decimal"):
            return float(lex)
        return self.lexical


Term = IRI | BNode | Literal


from bisect import bisect_left as _bisect_left

#: :meth:`TermTable.iri_many` keeps batches of at least this many new IRIs as a segment
_SEGMENT_MIN = 10_000


def _members(x, sorted_arr):
    """Boolean mask: which of x occur in the sorted array (binary search, no hashing)."""
    import numpy as np
    if not len(sorted_arr):
        return np.zeros(len(x), bool)
    i = np.searchsorted(sorted_arr, x)
    i[i == len(sorted_arr)] = 0
    return sorted_arr[i] == x


class TermTable:
    """Bidirectional map term <-> int. Ids are dense and assigned in first-seen order.

    IRIs (the bulk of the terms) are kept as their plain strings, keyed by the string (one
    object per IRI, hashed once); :meth:`term` wraps them in :class:`IRI` on the way out.
    Blank nodes and literals are kept as term objects."""

    __slots__ = ("_bnode_counter", "_ids", "_iris", "_segments", "_terms")

    def __init__(self) -> None:
        self._iris: dict[str, int] = {}
        self._ids: dict[Term, int] = {}  # blank nodes and literals
        self._terms: list[str | BNode | Literal] = []
        self._bnode_counter = 0
        #: batches of IRIs added by :meth:`iri_many`: (first id, sorted hashes, their positions,
        #: size, the hashes as a numpy array)
        self._segments: list = []

    def __len__(self) -> int:
        return len(self._terms)

    def intern(self, term: Term) -> int:
        if isinstance(term, IRI):
            return self.iri(term.value)
        tid = self._ids.get(term)
        if tid is None:
            tid = len(self._terms)
            self._ids[term] = tid
            self._terms.append(term)
        return tid

    def iri(self, value: str) -> int:
        tid = self._iris.get(value)
        if tid is None:
            if self._segments:
                tid = self._find_in_segments(value)
                if tid is not None:
                    return tid
            tid = len(self._terms)
            if type(value) is not str:
                value = str(value)
            self._iris[value] = tid
            self._terms.append(value)
        return tid

    def iri_many(self, values: list[str]):
        """:meth:`iri` of every value of a list, in order: their ids (a ``range`` when all were
        new). A large batch of new, distinct IRIs is kept as a segment: the strings in the term
        list and a sorted array of their hashes for lookup, not a dict entry each (about a
        third of the memory, and several times faster to build)."""
        k = len(values)
        if k >= _SEGMENT_MIN:
            ids = self._add_segment(values)
            if ids is not None:
                return ids
        return [self.iri(v) for v in values]

    def _add_segment(self, values: list[str]):
        import numpy as np
        if set(map(type, values)) != {str}:
            return None
        k = len(values)
        h = np.fromiter(map(hash, values), np.int64, count=k)
        order = np.argsort(h, kind="stable")
        sh = h[order]
        del h
        if (sh[1:] == sh[:-1]).any():
            return None  # a repeat (or a rare hash collision): one by one
        # none of them interned already: against the dict (from its smaller side) and the segments
        if len(self._iris) < k:
            known = np.fromiter(map(hash, self._iris), np.int64, count=len(self._iris))
            hit = _members(known, sh)
            if hit.any():
                keys = list(self._iris)
                if any(self._segment_find(values, sh, order, keys[i]) is not None for i in np.flatnonzero(hit)):
                    return None
        elif not self._iris.keys().isdisjoint(values):
            return None
        for seg in self._segments:
            hit = _members(sh, seg[4])
            if hit.any() and any(self._find_in_segments(values[order[i]]) is not None for i in np.flatnonzero(hit)):
                return None
        start = len(self._terms)
        self._terms.extend(values)
        self._segments.append((start, sh.data, order.astype(np.int32).data, k, sh))
        return range(start, start + k)

    @staticmethod
    def _segment_find(values, sh, order, value):
        from bisect import bisect_left
        hv = hash(value)
        i = bisect_left(sh, hv)
        while i < len(sh) and sh[i] == hv:
            if values[order[i]] == value:
                return int(order[i])
            i += 1
        return None

    def _find_in_segments(self, value: str) -> int | None:
        terms = self._terms
        hv = hash(value)
        for start, sh, order, k, _np in self._segments:
            i = _bisect_left(sh, hv)
            while i < k and sh[i] == hv:
                j = start + int(order[i])
                if terms[j] == value:
                    return j
                i += 1
        return None

    def bnode(self, label: str | None = None) -> int:
        if label is None:
            self._bnode_counter += 1
            label = f"g{self._bnode_counter}"
        return self.intern(BNode(label))

    def literal(self, lexical: str, datatype: str = XSD_STRING, language: str | None = None) -> int:
        return self.intern(Literal(lexical, datatype, language))

    def find(self, term: Term) -> int | None:
        if type(term) is IRI:
            return self.find_iri(term.value)
        return self._ids.get(term)

    def find_iri(self, value: str) -> int | None:
        tid = self._iris.get(value)
        if tid is None and self._segments:
            return self._find_in_segments(value)
        return tid

    def term(self, tid: int) -> Term:
        t = self._terms[tid]
        return IRI(t) if isinstance(t, str) else t

    def is_iri(self, tid: int) -> bool:
        return type(self._terms[tid]) is str

    def is_bnode(self, tid: int) -> bool:
        return type(self._terms[tid]) is BNode

    def is_literal(self, tid: int) -> bool:
        return type(self._terms[tid]) is Literal

    def text(self, tid: int) -> str:
        t = self._terms[tid]
        return t if type(t) is str else str(t)

    def iri_values(self):
        """Every interned IRI as a string, in id order."""
        return (t for t in self._terms if type(t) is str)

    def truncate(self, n: int) -> None:
        """Forget every term from id n on (undoes the interning of a failed load)."""
        segs = self._segments
        while segs and segs[-1][0] + segs[-1][3] > n:
            start, _sh, _order, _k, _np = segs.pop()
            if start < n:  # keep the part before n, one by one
                for j in range(start, n):
                    value = self._terms[j]
                    assert isinstance(value, str)  # a segment holds IRIs only
                    self._iris[value] = j
        for j in range(n, len(self._terms)):
            t = self._terms[j]
            if isinstance(t, str):
                if self._iris.get(t) == j:
                    del self._iris[t]
            else:
                del self._ids[t]
        del self._terms[n:]
