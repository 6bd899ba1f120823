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


class TermTable:
    """Bidirectional map term <-> int. Ids are dense and assigned in first-seen order."""

    __slots__ = ("_bnode_counter", "_ids", "_terms")

    def __init__(self) -> None:
        self._ids: dict[Term, int] = {}
        self._terms: list[Term] = []
        self._bnode_counter = 0

    def __len__(self) -> int:
        return len(self._terms)

    def intern(self, term: Term) -> int:
        tid = self._ids.get(term)
        if tid is None:
            tid = len(self._terms)
            self._ids[term] = tid
            self._terms.append(term)
        return tid

    def iri(self, value: str) -> int:
        return self.intern(IRI(value))

    def bnode(self, label: str | None = None) -> int:
        if label is None:
            self._bnode_counter += 1
            label = f"g{self._bnode_counter}"
        return self.intern(BNode(label))

    def literal(self, lexical: str, datatype: str = XSD_STRING, language: str | None = None) -> int:
        return self.intern(Literal(lexical, datatype, language))

    def find(self, term: Term) -> int | None:
        return self._ids.get(term)

    def find_iri(self, value: str) -> int | None:
        return self._ids.get(IRI(value))

    def term(self, tid: int) -> Term:
        return self._terms[tid]

    def is_iri(self, tid: int) -> bool:
        return type(self._terms[tid]) is IRI

    def is_bnode(self, tid: int) -> bool:
        return type(self._terms[tid]) is BNode

    def is_literal(self, tid: int) -> bool:
        return type(self._terms[tid]) is Literal

    def text(self, tid: int) -> str:
        t = self._terms[tid]
        return t.value if type(t) is IRI else str(t)
