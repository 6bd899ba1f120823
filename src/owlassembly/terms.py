"""Interned RDF terms: IRIs, blank nodes and literals are ints in the hot paths.

The table keeps one immutable term object per id (strings at the edges, as owlready2's
"storids"). Kinds are kept apart: an IRI and a blank node with the same label are different terms.
"""

from __future__ import annotations

from dataclasses import dataclass

XSD = "http://www.w3.org/2001/XMLSchema#"
XSD_STRING = XSD + "string"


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


class TermTable:
    """Bidirectional map term <-> int. Ids are dense and assigned in first-seen order.

    IRIs (the bulk of the terms) are kept as their plain strings, keyed by the string (one
    object per IRI, hashed once); :meth:`term` wraps them in :class:`IRI` on the way out.
    Blank nodes and literals are kept as term objects."""

    __slots__ = ("_iris", "_ids", "_terms", "_bnode_counter")

    def __init__(self) -> None:
        self._iris: dict[str, int] = {}
        self._ids: dict[Term, int] = {}  # blank nodes and literals
        self._terms: list[str | BNode | Literal] = []
        self._bnode_counter = 0

    def __len__(self) -> int:
        return len(self._terms)

    def intern(self, term: Term) -> int:
        if type(term) is IRI:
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
            tid = len(self._terms)
            value = str(value)
            self._iris[value] = tid
            self._terms.append(value)
        return tid

    def bnode(self, label: str | None = None) -> int:
        if label is None:
            self._bnode_counter += 1
            label = f"g{self._bnode_counter}"
        return self.intern(BNode(label))

    def literal(self, lexical: str, datatype: str = XSD_STRING, language: str | None = None) -> int:
        return self.intern(Literal(lexical, datatype, language))

    def find(self, term: Term) -> int | None:
        if type(term) is IRI:
            return self._iris.get(term.value)
        return self._ids.get(term)

    def find_iri(self, value: str) -> int | None:
        return self._iris.get(value)

    def term(self, tid: int) -> Term:
        t = self._terms[tid]
        return IRI(t) if type(t) is str else t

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
        for t in self._terms[n:]:
            if type(t) is str:
                del self._iris[t]
            else:
                del self._ids[t]
        del self._terms[n:]
