"""OWL functional syntax, OWL/XML and Manchester syntax, through py-horned-owl (the extra ``owl2``).

py-horned-owl parses the document into OWL 2's structural model and writes it as RDF/XML by the
OWL 2 mapping to RDF graphs; pyoxigraph then reads that RDF/XML into the same term triples as
every other document (the store holds triples). Nothing is lost on the way: the tests compare the
classes, properties, restrictions and annotations of SOMA/DUL in the store with counts taken from
the functional-syntax text itself, and the axioms re-read from the RDF with those parsed.

Before py-horned-owl sees a document (its parsers recurse in native code, where a stack overflow
would end the process), the bounds of :mod:`owlassembly.limits` are checked on the bytes: the
file size (read_bounded), nesting of parentheses (functional, Manchester) and of the operators
that nest without them (Manchester ``not``, ``some``, ``only``, ...), the length of each literal
and IRI; an OWL/XML document gets the XML pre-scan of RDF/XML (entities, nesting) and the same
literal and IRI bounds. A syntax error names file, line and column and what the parser expected.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any, cast
from xml.parsers import expat

from .. import limits
from ..errors import LoadError
from .syntax import Syntax

if TYPE_CHECKING:
    from .files import FilePolicy

EXTRA = "owl2"
INSTALL_HINT = f"pip install 'owlassembly[{EXTRA}]'"

# ---------------------------------------------------------------------------------- pre-scan
#: strings, IRIs in angle brackets, comments, brackets and (Manchester) the operators that nest
_TOKENS = re.compile(rb'"[^"\\]*(?:\\.[^"\\]*)*"?|<[^<>\s"]*>|#[^\n]*|[()\[\]{},]|[A-Za-z_][\w\-.:]*')
#: Manchester operators whose operand can be another restriction without parentheses
_NESTING_WORDS = frozenset((b"not", b"some", b"only", b"value", b"min", b"max", b"exactly", b"that",
                            b"inverse", b"Self"))
_RESETTING_WORDS = frozenset((b"and", b"or"))


def _line_col(data: bytes, offset: int) -> tuple[int, int]:
    line = data.count(b"\n", 0, offset) + 1
    col = offset - (data.rfind(b"\n", 0, offset) + 1) + 1
    return line, col


def check_text(data: bytes, path: str, syntax: Syntax) -> None:
    """Refuse functional or Manchester syntax that nests deeper than :data:`limits.MAX_NESTING`
    (an upper estimate for Manchester) or holds a literal or IRI beyond the limits: one linear
    pass over the tokens, before the parser runs."""
    manchester = syntax is Syntax.MANCHESTER
    depth = 0
    chains: list[int] = []   # Manchester: the operator chain open at each enclosing bracket
    chain = 0
    nested = 0               # sum of the chains of the enclosing brackets
    for m in _TOKENS.finditer(data):
        t = m.group()
        c = t[:1]
        if c == b'"':
            if len(t) - 2 > limits.MAX_LITERAL_CHARS:
                n = len(t) - 2
                raise LoadError(f"refused: a literal of {n:,} characters, more than the limit of "
                                f"{limits.MAX_LITERAL_CHARS:,}", file=path, line=_line_col(data, m.start())[0],
                                hint="keep large data out of the ontology and refer to it by IRI")
            continue
        if c == b"<":
            if len(t) - 2 > limits.MAX_IRI_CHARS:
                raise LoadError(f"refused: an IRI of {len(t) - 2:,} characters, more than the limit of "
                                f"{limits.MAX_IRI_CHARS:,}", file=path, line=_line_col(data, m.start())[0],
                                hint="keep large data out of the ontology and refer to it by IRI")
            continue
        if c == b"#":
            continue
        if t in (b"(", b"[", b"{"):
            depth += 1
            chains.append(chain)
            nested += chain
            chain = 0
        elif t in (b")", b"]", b"}"):
            if chains:
                depth -= 1
                chain = chains.pop()
                nested -= chain
            continue
        elif manchester:
            if t in _NESTING_WORDS:
                chain += 1
            elif t in _RESETTING_WORDS or t == b"," or (t.endswith(b":") and t[:1].isupper()):
                chain = 0
            else:
                continue
        else:
            continue
        if depth + nested + chain > limits.MAX_NESTING:
            raise LoadError(f"refused: class expressions nest deeper than {limits.MAX_NESTING} levels",
                            file=path, line=_line_col(data, m.start())[0],
                            hint="split the expression with named classes")


def check_owl_xml_terms(data: bytes, path: str) -> None:
    """Refuse OWL/XML whose text (a literal) or an attribute (an IRI) is longer than the limits
    (after the XML pre-scan of :func:`~owlassembly.ontology.loader.check_xml` bounded entities)."""
    p = expat.ParserCreate()
    p.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    text = [0]

    class _Long(Exception):
        pass

    def chars(s: str) -> None:
        text[0] += len(s)
        if text[0] > limits.MAX_LITERAL_CHARS:
            raise _Long(f"a literal of more than {limits.MAX_LITERAL_CHARS:,} characters")

    def start(_name, attrs) -> None:
        text[0] = 0
        for v in attrs.values():
            if len(v) > limits.MAX_IRI_CHARS:
                raise _Long(f"an IRI of {len(v):,} characters, more than the limit of {limits.MAX_IRI_CHARS:,}")

    def end(_name) -> None:
        text[0] = 0

    p.CharacterDataHandler = chars
    p.StartElementHandler = start
    p.EndElementHandler = end
    p.ExternalEntityRefHandler = lambda *a: 1
    try:
        p.Parse(data, True)
    except _Long as e:
        raise LoadError(f"refused: {e}", file=path, line=p.CurrentLineNumber,
                        hint="keep large data out of the ontology and refer to it by IRI") from None
    except expat.ExpatError:  # pragma: no cover - check_xml has parsed it already
        pass


# ---------------------------------------------------------------------------------- parsing
_LINE_COL = re.compile(r"line_col: Pos\(\((\d+), (\d+)\)\)")
_BYTE_POS = re.compile(r"BytePosition\((\d+)\)")
_EXPECTED = re.compile(r"positives: \[([^\]]*)\]")
_VALIDITY = re.compile(r'ValidityError\("((?:[^"\\]|\\.)*)"')


def _rule_names(text: str) -> str:
    """py-horned-owl's grammar rule names (``ObjectPropertyExpression``) as words."""
    rules = [r.strip() for r in text.split(",") if r.strip()]
    words = [re.sub(r"(?<=[a-z])(?=[A-Z])", " ", r).replace("Kw", "keyword").lower() for r in rules]
    return ", ".join(dict.fromkeys(words))


def _parse_error(e: BaseException, text_bytes: bytes, path: str, syntax: Syntax, policy: FilePolicy) -> LoadError:
    msg = str(e)
    line = col = None
    m = _LINE_COL.search(msg)
    if m:
        line, col = int(m.group(1)), int(m.group(2))
    else:
        b = _BYTE_POS.search(msg)
        if b:
            line, col = _line_col(text_bytes, min(int(b.group(1)), len(text_bytes)))
    what = "syntax error"
    exp = _EXPECTED.search(msg)
    val = _VALIDITY.search(msg)
    if exp and exp.group(1).strip():
        what = f"expected {_rule_names(exp.group(1))}"
    elif val:
        what = val.group(1) if policy.quote_content else "invalid content (the service does not quote file content)"
    elif "Syntax(" in msg or "Xml(" in msg:
        what = "not well-formed XML"
    return LoadError(f"malformed {syntax.label}: {what}", file=path, line=line, column=col, hint=syntax.advice)


def to_rdfxml(data: bytes, path: str, syntax: Syntax, policy: FilePolicy) -> str:
    """The document (functional syntax, OWL/XML or Manchester syntax) as RDF/XML, by py-horned-owl."""
    try:
        import pyhornedowl
    except ImportError:
        raise LoadError(f"this file is in {syntax.label}; reading it needs the optional extra "
                        f"'{EXTRA}' (py-horned-owl), which is not installed", file=path,
                        hint=INSTALL_HINT + ", or convert the file to RDF/XML or Turtle") from None
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line, col = _line_col(data, e.start)
        raise LoadError(f"malformed {syntax.label}: not UTF-8 text (byte {data[e.start]:#04x})", file=path,
                        line=line, column=col, hint="save the file as UTF-8") from None
    if "\x00" in text:
        line, col = _line_col(data, data.index(b"\x00"))
        raise LoadError(f"malformed {syntax.label}: a NUL character", file=path, line=line, column=col,
                        hint=syntax.advice)
    try:
        onto = cast(Any, pyhornedowl).open_ontology_from_string(text, syntax.horned)
        return onto.save_to_string("rdf")
    except Exception as e:
        raise _parse_error(e, data, path, syntax, policy) from None
    except BaseException as e:   # a Rust panic (pyo3's PanicException derives from BaseException)
        if type(e).__name__ != "PanicException":
            raise
        raise LoadError(f"malformed {syntax.label}: the parser gave up on this document (py-horned-owl: "
                        f"{str(e)[:200] if policy.quote_content else 'internal error'})", file=path,
                        hint=syntax.advice) from None


__all__ = ["EXTRA", "check_owl_xml_terms", "check_text", "to_rdfxml"]
