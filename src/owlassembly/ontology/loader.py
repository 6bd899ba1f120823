"""Parse documents and follow owl:imports transitively, never over the network.

Every standard OWL 2 syntax is read, told from the content (:mod:`.syntax`): RDF/XML, Turtle and
N-Triples by pyoxigraph (fast); for RDF/XML that it rejects (it does not accept single-quoted DTD
entity values, which two KnowRob files use) rdflib parses the same bytes, and when both fail the
error carries rdflib's line and column. OWL functional syntax, OWL/XML and Manchester syntax by
py-horned-owl (:mod:`.owl2`, the extra ``owl2``). Imports resolve over package roots, catalogs
given, and the Protégé catalog (``catalog-v001.xml``) beside the importing file. Loading is
all-or-nothing: documents are parsed into plain term tuples first, and only a fully successful
load touches the knowledge base.
"""

from __future__ import annotations

import hashlib
import os
import re
import xml.parsers.expat as expat
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlparse

import pyoxigraph as ox

from .. import limits
from ..errors import ImportResolutionError, LoadError
from ..terms import IRI, BNode, Literal, Term
from ..vocab import OWL_IMPORTS, OWL_ONTOLOGY, RDF_LANGSTRING, RDF_TYPE, XSD_STRING
from . import owl2
from .catalogs import read_catalog
from .files import CLI_POLICY, FilePolicy, read_bounded
from .syntax import SUPPORTED_TEXT, Syntax, detect

RawTriple = tuple[Term, Term, Term]


class _TermTooLong(Exception):
    def __init__(self, n: int, what: str = "a literal", limit: int = limits.MAX_LITERAL_CHARS) -> None:
        self.n, self.what, self.limit = n, what, limit



@dataclass
class Document:
    path: str
    triples: list[RawTriple]
    ontology_iris: list[str]
    imports: list[str]
    parser: str
    #: SHA-256 of the bytes parsed (the closure cache checks files against it)
    sha256: str = ""
    #: the syntax it was read in (:attr:`~owlassembly.ontology.syntax.Syntax.title`)
    syntax: str = ""


@dataclass
class LoadReport:
    files: list[str] = field(default_factory=list)
    ontologies: dict[str, str] = field(default_factory=dict)   # ontology IRI -> file
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    unresolved_imports: list[tuple[str, str]] = field(default_factory=list)  # (IRI, importer)
    triples_added: int = 0
    syntaxes: dict[str, str] = field(default_factory=dict)    # file -> the syntax it was read in

# ---------------------------------------------------------------------------------- RDF/XML pre-scan
_ENTITY_REF = re.compile(r"&([^\s&;#]+);")


class _Refused(Exception):
    pass


def check_xml(data: bytes, path: str, syntax: Syntax = Syntax.RDF_XML) -> None:
    """Refuse an XML document before any RDF parser sees it: malformed XML (expat's message and
    position), external entities, and DTD entity expansion beyond the bounds of
    :mod:`owlassembly.limits` (billion laughs, quadratic blowup). One bounded pass of expat:
    each declared entity's expanded length is computed from the lengths of the entities it uses
    (without expanding anything), and the text the document expands to is counted as expat
    produces it, stopping at the bound."""
    lengths: dict[str, int] = {}
    budget = len(data) + limits.MAX_ENTITY_EXPANSION
    total = [0]

    def expanded(value: str) -> int:
        n = len(value)
        for m in _ENTITY_REF.finditer(value):
            n += lengths.get(m.group(1), 1) - len(m.group(0))
        return n

    def decl(name, is_param, value, _base, system_id, public_id, _notation):
        if system_id is not None or public_id is not None:
            raise _Refused(f"external entity {name!r} is not read (only internal DTD entities are supported)")
        if value is None:
            return
        n = expanded(value)
        if n > limits.MAX_ENTITY_CHARS:
            raise _Refused(f"DTD entity {name!r} expands to {n:,} characters, more than the limit of "
                           f"{limits.MAX_ENTITY_CHARS:,} (an entity-expansion bomb?)")
        if not is_param:
            lengths[name] = n

    def count(n: int) -> None:
        total[0] += n
        if total[0] > budget:
            raise _Refused(f"DTD entities expand the document by more than {limits.MAX_ENTITY_EXPANSION:,} "
                           "characters (an entity-expansion bomb?)")

    p = expat.ParserCreate()
    p.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    p.EntityDeclHandler = decl
    p.CharacterDataHandler = lambda text: count(len(text))
    depth = [0]

    def start(_name, attrs) -> None:
        depth[0] += 1
        if depth[0] > limits.MAX_NESTING:
            raise _Refused(f"elements nest deeper than {limits.MAX_NESTING} levels")
        count(sum(len(k) + len(v) for k, v in attrs.items()))

    def end(_name) -> None:
        depth[0] -= 1

    p.StartElementHandler = start
    p.EndElementHandler = end
    p.ExternalEntityRefHandler = lambda *a: 1   # never fetched
    try:
        p.Parse(data, True)
    except _Refused as e:
        raise LoadError(f"refused: {e}", file=path, line=p.CurrentLineNumber,
                        hint=None if "nest" in str(e) else "remove the DTD entities or declare them with short values") from None
    except expat.ExpatError as e:
        msg = expat.ErrorString(e.code)
        if "amplification" in msg:
            raise LoadError(f"refused: DTD entities expand too much ({msg})", file=path, line=e.lineno,
                            hint="remove the DTD entities or declare them with short values") from None
        raise LoadError(f"malformed {syntax.label}: {msg}", file=path, line=e.lineno, column=e.offset,
                        hint=syntax.advice if syntax is Syntax.RDF_XML else "fix the XML, e.g. open and save it "
                        "in Protégé") from None
    except RecursionError:  # pragma: no cover - expat is not recursive
        raise LoadError("refused: the XML nests too deeply", file=path) from None


def _convert_ox(term, doc_tag: str) -> Term:
    if isinstance(term, ox.NamedNode):
        if len(term.value) > limits.MAX_IRI_CHARS:
            raise _TermTooLong(len(term.value), "an IRI", limits.MAX_IRI_CHARS)
        return IRI(term.value)
    if isinstance(term, ox.BlankNode):
        return BNode(f"{doc_tag}.{term.value}")
    if isinstance(term, ox.Literal):
        v = term.value
        if len(v) > limits.MAX_LITERAL_CHARS:
            raise _TermTooLong(len(v))
        return Literal(v, term.datatype.value, term.language)
    raise LoadError(f"unsupported RDF term {term!r}")


def _convert_rdflib(term, doc_tag: str) -> Term:
    import rdflib

    if isinstance(term, rdflib.URIRef):
        if len(term) > limits.MAX_IRI_CHARS:
            raise _TermTooLong(len(term), "an IRI", limits.MAX_IRI_CHARS)
        return IRI(str(term))
    if isinstance(term, rdflib.BNode):
        return BNode(f"{doc_tag}.{term}")
    if isinstance(term, rdflib.Literal):
        dt = str(term.datatype) if term.datatype else XSD_STRING
        if term.language:
            dt = RDF_LANGSTRING
        v = str(term)
        if len(v) > limits.MAX_LITERAL_CHARS:
            raise _TermTooLong(len(v))
        return Literal(v, dt, term.language)
    raise LoadError(f"unsupported RDF term {term!r}")


def _parse_rdflib(data: bytes, path: str, fmt: str, doc_tag: str, base: str,
                  policy: FilePolicy = CLI_POLICY) -> list[RawTriple]:
    import xml.sax

    import rdflib

    class _DocumentOrderGraph(rdflib.Graph):
        """Records triples in the order the parser emits them (iterating a Graph is hash-ordered,
        which would make triple and import order differ from run to run)."""

        def __init__(self) -> None:
            super().__init__()
            self.in_order: dict = {}

        def add(self, triple):
            self.in_order[triple] = None
            return super().add(triple)

    g = _DocumentOrderGraph()
    try:
        g.parse(data=data, format=fmt, publicID=base)
    except xml.sax.SAXParseException as e:
        raise LoadError(f"malformed RDF/XML: {e.getMessage()}", file=path, line=e.getLineNumber(),
                        column=e.getColumnNumber(), hint="fix the XML, e.g. open and save it in Protégé") from None
    except RecursionError:
        raise LoadError(f"refused: the {fmt} document nests too deeply", file=path) from None
    except Exception as e:  # rdflib raises a variety of parser errors
        line = getattr(e, "lineno", None) or getattr(e, "line", None)
        what = str(e) if policy.quote_content else f"{type(e).__name__} (the service does not quote file content)"
        raise LoadError(f"malformed {fmt}: {what}", file=path, line=line if isinstance(line, int) else None) from None
    triples = g.in_order if len(g.in_order) == len(g) else dict.fromkeys(g)
    return [(_convert_rdflib(s, doc_tag), _convert_rdflib(p, doc_tag), _convert_rdflib(o, doc_tag))
            for s, p, o in triples]


_TURTLE_TOKENS = re.compile(rb'"""(?:[^"\\]|\\.|"(?!""))*"""' + rb"|'''(?:[^'\\]|\\.|'(?!''))*'''"
                            + rb'|"(?:[^"\\\n]|\\.)*"' + rb"|'(?:[^'\\\n]|\\.)*'" + rb'|<[^>\s]*>|#[^\n]*|[\[\]()]')


def check_turtle_nesting(data: bytes, path: str) -> None:
    """Refuse Turtle whose [ ] and ( ) nest deeper than :data:`limits.MAX_NESTING` (a linear scan
    that skips strings, IRIs and comments), before the parser builds the nested structure."""
    if data.count(b"[") + data.count(b"(") <= limits.MAX_NESTING:
        return
    depth = 0
    for m in _TURTLE_TOKENS.finditer(data):
        t = m.group()
        if t in (b"[", b"("):
            depth += 1
            if depth > limits.MAX_NESTING:
                line = data.count(b"\n", 0, m.start()) + 1
                raise LoadError(f"refused: brackets nest deeper than {limits.MAX_NESTING} levels", file=path,
                                line=line)
        elif t in (b"]", b")"):
            depth -= 1


def parse_document(path: str | os.PathLike, doc_tag: str = "d0", policy: FilePolicy = CLI_POLICY) -> Document:
    """Parse one file into term triples. Raises :class:`LoadError` naming file, line and column,
    the syntax tried and advice for it.

    The syntax is told from the content (:func:`owlassembly.ontology.syntax.detect`). The file is
    read within the bounds of ``policy`` (size, roots, regular files, time); an XML document is
    pre-scanned (:func:`check_xml`), Turtle and the OWL text syntaxes for their nesting (and the
    OWL syntaxes for literal and IRI lengths), before any parser runs. Functional syntax, OWL/XML
    and Manchester syntax go through py-horned-owl (:mod:`owlassembly.ontology.owl2`) to RDF/XML."""
    path = os.fspath(path)
    data = read_bounded(path, policy)
    syntax, from_content = detect(data, path)
    if from_content:
        return _parse(data, path, syntax, doc_tag, policy)
    try:
        return _parse(data, path, syntax, doc_tag, policy)
    except LoadError as e:
        raise LoadError(f"{e.message} (the content looks like no OWL 2 syntax; {syntax.label} was tried "
                        f"because of the file name; supported: {SUPPORTED_TEXT})", file=e.file, line=e.line,
                        column=e.column, hint=e.hint) from None


def _parse(data: bytes, path: str, syntax: Syntax, doc_tag: str, policy: FilePolicy) -> Document:
    base = Path(path).resolve().as_uri()
    parser = "pyoxigraph"
    if syntax in (Syntax.RDF_XML, Syntax.OWL_XML):
        check_xml(data, path, syntax)
    elif syntax is Syntax.TURTLE:
        check_turtle_nesting(data, path)
    if syntax in (Syntax.FUNCTIONAL, Syntax.MANCHESTER):
        owl2.check_text(data, path, syntax)
    elif syntax is Syntax.OWL_XML:
        owl2.check_owl_xml_terms(data, path)
    source: bytes | str = data
    if syntax.horned is not None:
        source = owl2.to_rdfxml(data, path, syntax, policy)
        parser = "py-horned-owl"
    oxfmt = {Syntax.TURTLE: ox.RdfFormat.TURTLE, Syntax.NTRIPLES: ox.RdfFormat.N_TRIPLES}.get(syntax, ox.RdfFormat.RDF_XML)
    try:
        try:
            triples = [(_convert_ox(q.subject, doc_tag), _convert_ox(q.predicate, doc_tag),
                        _convert_ox(q.object, doc_tag))
                       for q in ox.parse(source, format=oxfmt, base_iri=base)]
        except SyntaxError as e:
            if syntax.horned is not None:  # pragma: no cover - py-horned-owl's own RDF/XML
                raise LoadError(f"{syntax.label} converted to RDF/XML does not parse: {e}", file=path) from None
            if syntax is not Syntax.RDF_XML:
                line, col = None, None
                if isinstance(e.args[-1], tuple) and len(e.args[-1]) >= 3:
                    line, col = e.args[-1][1], e.args[-1][2]
                msg = str(e.args[0]) if e.args else str(e)
                if not policy.quote_content:
                    msg = "syntax error (the service does not quote file content)"
                raise LoadError(f"malformed {syntax.label}: {msg}", file=path, line=line, column=col,
                                hint=syntax.advice) from None
            # pyoxigraph gives no position for RDF/XML and rejects some valid DTDs: let rdflib try.
            parser = "rdflib"
            triples = _parse_rdflib(data, path, "xml", doc_tag, base, policy)
        except ValueError as e:
            msg = str(e) if policy.quote_content else f"{type(e).__name__} (the service does not quote file content)"
            raise LoadError(f"invalid content: {msg}", file=path) from None
        except RecursionError:
            raise LoadError("refused: the document nests too deeply to parse", file=path) from None
        except MemoryError as e:  # pyoxigraph: a token beyond its 16 MiB buffer
            raise LoadError(f"refused: a token (e.g. a literal) is too large to parse ({e})", file=path,
                            hint="keep large data out of the ontology and refer to it by IRI") from None
    except _TermTooLong as e:
        raise LoadError(f"refused: {e.what} of {e.n:,} characters, more than the limit of "
                        f"{e.limit:,}", file=path,
                        hint="keep large data out of the ontology and refer to it by IRI") from None
    triples = _stable_blank_nodes(triples, doc_tag)
    onts: list[str] = []
    imports: list[str] = []
    for s, p, o in triples:
        if type(p) is IRI:
            if p.value == RDF_TYPE and type(o) is IRI and o.value == OWL_ONTOLOGY and type(s) is IRI:
                onts.append(s.value)
            elif p.value == OWL_IMPORTS and type(o) is IRI:
                imports.append(o.value)
    return Document(path, triples, onts, imports, parser, hashlib.sha256(data).hexdigest(), syntax.title)


def _stable_blank_nodes(triples: list[RawTriple], doc_tag: str) -> list[RawTriple]:
    """Blank nodes renamed ``{doc_tag}.b{n}`` in the order they first occur: the parsers invent
    random labels for anonymous nodes (nested RDF/XML elements, Turtle's ``[ ]``), and what
    ``load`` and ``lint`` print must not change from run to run."""
    names: dict[Term, BNode] = {}

    def name(t: Term) -> Term:
        if type(t) is not BNode:
            return t
        b = names.get(t)
        if b is None:
            b = names[t] = BNode(f"{doc_tag}.b{len(names)}")
        return b

    if not any(type(s) is BNode or type(o) is BNode for s, _p, o in triples):
        return triples
    return [(name(s), p, name(o)) for s, p, o in triples]


#: the catalog Protégé reads beside an ontology file
PROTEGE_CATALOG = "catalog-v001.xml"


class Resolver:
    """Maps import IRIs to files: the catalog given (IRI -> file), then the Protégé catalog
    ``catalog-v001.xml`` beside the importing file (as Protégé does; read once per directory,
    within the policy), then ``package://PKG/PATH`` against package roots (searched in order,
    like ROS_PACKAGE_PATH) and ``file:`` IRIs; otherwise ontologies already seen."""

    def __init__(self, package_paths=(), catalog: dict[str, str] | None = None,
                 policy: FilePolicy = CLI_POLICY, *, local_catalogs: bool = True) -> None:
        self.package_paths = [os.fspath(p) for p in package_paths]
        self.catalog = dict(catalog or {})
        self.policy = policy
        self.local_catalogs = local_catalogs
        self._dir_catalogs: dict[str, tuple[str | None, dict[str, str]]] = {}

    def local_catalog(self, importer: str | None) -> tuple[str | None, dict[str, str]]:
        """``(path, mapping)`` of the Protégé catalog beside ``importer`` (``(None, {})`` if none)."""
        if importer is None or not self.local_catalogs:
            return None, {}
        d = os.path.dirname(os.path.abspath(importer))
        if d not in self._dir_catalogs:
            path = os.path.join(d, PROTEGE_CATALOG)
            if os.path.isfile(path) and self.policy.allows(path):
                self._dir_catalogs[d] = (path, read_catalog(path, self.policy))
            else:
                self._dir_catalogs[d] = (None, {})
        return self._dir_catalogs[d]

    def resolve(self, iri: str, importer: str | None = None) -> str | None:
        if iri in self.catalog:
            return self.catalog[iri]
        local = self.local_catalog(importer)[1]
        if iri in local:
            return local[iri]
        u = urlparse(iri)
        if u.scheme == "package":
            rel = (u.netloc + u.path).lstrip("/")
            for root in self.package_paths:
                cand = os.path.join(root, rel)
                if os.path.isfile(cand):
                    return cand
            return None
        if u.scheme == "file":
            if not self.policy.allows(u.path):
                return u.path  # refused when read, whether it exists or not (no file-system oracle)
            return u.path if os.path.isfile(u.path) else None
        return None


class Loader:
    """Collects documents and their import closure before anything is added to a knowledge base."""

    def __init__(self, resolver: Resolver, *, strict: bool = False, policy: FilePolicy = CLI_POLICY) -> None:
        self.resolver = resolver
        self.strict = strict
        self.policy = policy
        #: (import IRI, importer, resolved file or None) of the last load_closure, in order
        self.resolutions: list[tuple[str, str, str | None]] = []

    def load_closure(self, files, known_ontologies: dict[str, str] | None = None, *,
                     tag_start: int | None = None) -> tuple[list[Document], LoadReport]:
        """``tag_start``: documents already loaded into the target (blank-node labels are
        prefixed with a per-document tag that must not repeat within one knowledge base)."""
        report = LoadReport()
        self.resolutions = []
        docs: list[Document] = []
        seen_paths: dict[str, Document] = {}
        known = dict(known_ontologies or {})
        counter = [len(known) if tag_start is None else tag_start]

        def visit(path: str, importer: str | None, stack: tuple[str, ...]) -> None:
            real = os.path.realpath(path)
            if real in stack:
                report.notes.append(f"import cycle through {path} (imported by {importer}); loaded once")
                return
            if real in seen_paths:
                return
            counter[0] += 1
            doc = parse_document(path, doc_tag=f"d{counter[0]}", policy=self.policy)
            seen_paths[real] = doc
            docs.append(doc)  # pre-order: a document's own triples come before its imports'
            for ont in doc.ontology_iris:
                known[ont] = path
                report.ontologies[ont] = path
            for imp in doc.imports:
                target = self.resolver.resolve(imp, path)
                self.resolutions.append((imp, path, target))
                if target is None and imp in known:
                    continue
                if target is None:
                    report.unresolved_imports.append((imp, path))
                    msg = f"unresolved import <{imp}> (imported by {path})"
                    if self.strict:
                        raise ImportResolutionError(msg, file=path,
                                                    hint="add a --package-path root or a catalog entry for it "
                                                    f"(--catalog, or {PROTEGE_CATALOG} beside the importing file)")
                    report.warnings.append(msg + "; skipped, nothing is fetched over the network")
                    continue
                visit(target, path, (*stack, real))

        for f in files:
            visit(os.fspath(f), None, ())
        report.files = [d.path for d in docs]
        report.syntaxes = {d.path: d.syntax for d in docs}
        return docs, report
