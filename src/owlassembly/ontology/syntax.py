"""Which OWL 2 syntax a document is in, told from its content (never from its file name alone).

The standard syntaxes: RDF/XML, Turtle, N-Triples (parsed by pyoxigraph, rdflib as fallback for
RDF/XML) and OWL functional syntax, OWL/XML, Manchester syntax (parsed by py-horned-owl, the
optional extra ``owl2``). :func:`detect` looks at the head of the document — the first element of
an XML document and its namespace, the first keyword of a text document — and falls back to the
file name only where the content says nothing (an empty or binary file), so that the error then
speaks of the syntax the name suggests.

Each :class:`Syntax` carries the advice an error gives for it: what to look at, in that syntax's
own terms.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from enum import Enum


@dataclass(frozen=True)
class SyntaxInfo:
    label: str       # in messages: "malformed {label}"
    advice: str      # the hint of a syntax error
    horned: str | None = None   # py-horned-owl's name of the serialisation, where it parses it
    title: str | None = None    # in summaries (default: the label)


class Syntax(Enum):
    RDF_XML = SyntaxInfo("RDF/XML", "fix the XML, e.g. open and save it in Protégé")
    TURTLE = SyntaxInfo("turtle", "check the statement before this position: a missing '.', ';' or "
                        "an undeclared prefix", title="Turtle")
    NTRIPLES = SyntaxInfo("N-Triples", "each line is one '<s> <p> <o> .' triple with full IRIs")
    FUNCTIONAL = SyntaxInfo("OWL functional syntax", "check the parentheses and the axiom or class "
                            "expression at this position (e.g. a missing ')' or a misspelt constructor); "
                            "Protégé reports the same position", "ofn")
    OWL_XML = SyntaxInfo("OWL/XML", "check the element at this position against the OWL/XML schema "
                         "(e.g. open and save it in Protégé)", "owx")
    MANCHESTER = SyntaxInfo("Manchester syntax", "check the frame at this position (e.g. a missing "
                            "keyword such as 'SubClassOf:', or 'some'/'only' without a filler)", "omn")

    @property
    def label(self) -> str:
        return self.value.label

    @property
    def title(self) -> str:
        return self.value.title or self.value.label

    @property
    def advice(self) -> str:
        return self.value.advice

    @property
    def horned(self) -> str | None:
        return self.value.horned


#: every syntax, in the order the README lists them
ALL = tuple(Syntax)
SUPPORTED_TEXT = ", ".join(s.label for s in ALL)

#: the file name's guess, used only where the content does not tell (empty or binary files)
_BY_EXTENSION = {
    ".owl": Syntax.RDF_XML, ".rdf": Syntax.RDF_XML, ".xml": Syntax.RDF_XML, ".rdfxml": Syntax.RDF_XML,
    ".ttl": Syntax.TURTLE, ".turtle": Syntax.TURTLE, ".nt": Syntax.NTRIPLES,
    ".ofn": Syntax.FUNCTIONAL, ".fss": Syntax.FUNCTIONAL, ".owx": Syntax.OWL_XML, ".omn": Syntax.MANCHESTER,
}

_OWL_NS = "http://www.w3.org/2002/07/owl#"
_RDF_NS = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
_HEAD_BYTES = 64 * 1024

_COMMENT_OR_SPACE = re.compile(rb"(?:\s+|#[^\n]*(?:\n|$))*")
_FUNCTIONAL_START = re.compile(rb"(?:Prefix|Ontology)\s*\(")
_MANCHESTER_START = re.compile(rb"(?:Prefix|Ontology|Import|Class|ObjectProperty|DataProperty|AnnotationProperty|"
                               rb"Individual|Datatype|Annotations)\s*:(?=\s|<|$)")
_TURTLE_START = re.compile(rb"@prefix\b|@base\b|(?i:prefix)\s+[\w\-.]*:|(?i:base)\s+<")
_XML_START = re.compile(rb"<\?xml|<!|<[A-Za-z_][\w.\-]*(?::[A-Za-z_][\w.\-]*)?[\s/>]")
_TURTLE_IRI_START = re.compile(rb'<[^<>\s"]*>\s+(?:<|_:|[A-Za-z][\w\-.]*:|a\s)')
_NT_LINE = re.compile(rb'(?:<[^>\s]*>|_:\S+)\s+<[^>\s]*>\s+(?:<[^>\s]*>|_:\S+|"(?:[^"\\\n]|\\.)*"'
                      rb'(?:@[A-Za-z\-]+|\^\^<[^>\s]*>)?)\s*\.\s*(?:#.*)?')


_START_TAG = re.compile(rb"<!--.*?-->|<!DOCTYPE[^\[>]*(?:\[.*?\]\s*)?>|<[?!][^>]*>|<([A-Za-z_][\w.\-]*(?::[A-Za-z_][\w.\-]*)?)((?:\s[^>]*)?)/?>", re.S)
_ATTR = re.compile(rb"""([A-Za-z_][\w.\-]*(?::[A-Za-z_][\w.\-]*)?)\s*=\s*(?:"([^"]*)"|'([^']*)')""")


def _xml_root(head: bytes) -> tuple[str, dict[str, str]] | None:
    """The namespaced name (``NS LOCAL``) and attributes (``NS LOCAL`` or ``LOCAL``) of the first
    element, read off the bytes (no XML parser: no entity is expanded before the pre-scan)."""
    for m in _START_TAG.finditer(head):
        if m.group(1) is None:
            continue   # comment, processing instruction, DOCTYPE (entity declarations)
        name = m.group(1).decode("utf-8", "replace")
        attrs = {a.group(1).decode("utf-8", "replace"): (a.group(2) or a.group(3) or b"").decode("utf-8", "replace")
                 for a in _ATTR.finditer(m.group(2))}
        ns = {k[6:] if k.startswith("xmlns:") else "": v for k, v in attrs.items() if k == "xmlns" or k.startswith("xmlns:")}

        def expand(q: str, default: bool, ns: dict[str, str] = ns) -> str:
            pfx, _, local = q.rpartition(":")
            uri = ns.get(pfx, "") if (pfx or default) else ""
            return f"{uri} {local}" if uri else local

        return expand(name, True), {expand(k, False): v for k, v in attrs.items()
                                    if k != "xmlns" and not k.startswith("xmlns:")}
    return None


def detect(data: bytes, path: str = "") -> tuple[Syntax, bool]:
    """``(syntax, from_content)``: the syntax the document is in, and whether its content said so
    (False: told from the file name, for content that looks like no syntax at all)."""
    head = data[:_HEAD_BYTES]
    if head.startswith(b"\xef\xbb\xbf"):
        head = head[3:]
    m = _COMMENT_OR_SPACE.match(head)
    start = head[m.end():] if m else head
    if _XML_START.match(start) and not _TURTLE_IRI_START.match(start):
        root = _xml_root(head)
        if root is not None:
            name, attrs = root
            if name == _OWL_NS + " Ontology" and not any(a.startswith(_RDF_NS) for a in attrs):
                return Syntax.OWL_XML, True
        return Syntax.RDF_XML, True
    if _FUNCTIONAL_START.match(start):
        return Syntax.FUNCTIONAL, True
    if _MANCHESTER_START.match(start):
        return Syntax.MANCHESTER, True
    if _TURTLE_START.match(start):
        return Syntax.TURTLE, True
    if start[:1] in (b"<", b"_") or start[:1].isalpha() or start[:1] in (b"[", b"(", b":"):
        lines = [ln.strip() for ln in head.splitlines()]
        if len(head) == len(data) or len(lines) > 1:
            body = [ln for ln in (lines if len(head) == len(data) else lines[:-1]) if ln and not ln.startswith(b"#")]
            if body and all(_NT_LINE.fullmatch(ln) for ln in body):
                return Syntax.NTRIPLES, True
        if start[:1] in (b"<", b"_", b"[", b"(", b":") or re.match(rb"[A-Za-z][\w\-.]*:", start):
            return Syntax.TURTLE, True
    ext = os.path.splitext(path)[1].lower()
    return _BY_EXTENSION.get(ext, Syntax.RDF_XML), False


__all__ = ["ALL", "SUPPORTED_TEXT", "Syntax", "detect"]
