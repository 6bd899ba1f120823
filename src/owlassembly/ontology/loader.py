"""Parse documents and follow owl:imports transitively, never over the network.

pyoxigraph parses (fast); for RDF/XML that it rejects (it does not accept single-quoted DTD
entity values, which two KnowRob files use) rdflib parses the same bytes, and when both fail the
error carries rdflib's line and column. Loading is all-or-nothing: documents are parsed into
plain term tuples first, and only a fully successful load touches the knowledge base.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlparse

import pyoxigraph as ox

from ..errors import ImportResolutionError, LoadError
from ..terms import BNode, IRI, Literal, Term
from ..vocab import OWL_IMPORTS, OWL_ONTOLOGY, RDF_TYPE

RawTriple = tuple[Term, Term, Term]

_FORMATS = {
    ".owl": "xml", ".rdf": "xml", ".xml": "xml", ".rdfxml": "xml",
    ".ttl": "turtle", ".turtle": "turtle", ".nt": "nt",
}


@dataclass
class Document:
    path: str
    triples: list[RawTriple]
    ontology_iris: list[str]
    imports: list[str]
    parser: str


@dataclass
class LoadReport:
    files: list[str] = field(default_factory=list)
    ontologies: dict[str, str] = field(default_factory=dict)   # ontology IRI -> file
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    unresolved_imports: list[tuple[str, str]] = field(default_factory=list)  # (IRI, importer)
    triples_added: int = 0


def _format_of(path: str) -> str:
    ext = os.path.splitext(path)[1].lower()
    return _FORMATS.get(ext, "xml")


def _convert_ox(term, doc_tag: str) -> Term:
    if isinstance(term, ox.NamedNode):
        return IRI(term.value)
    if isinstance(term, ox.BlankNode):
        return BNode(f"{doc_tag}.{term.value}")
    if isinstance(term, ox.Literal):
        return Literal(term.value, term.datatype.value, term.language)
    raise LoadError(f"unsupported RDF term {term!r}")


def _convert_rdflib(term, doc_tag: str) -> Term:
    import rdflib

    if isinstance(term, rdflib.URIRef):
        return IRI(str(term))
    if isinstance(term, rdflib.BNode):
        return BNode(f"{doc_tag}.{term}")
    if isinstance(term, rdflib.Literal):
        dt = str(term.datatype) if term.datatype else "http://www.w3.org/2001/XMLSchema#string"
        if term.language:
            dt = "http://www.w3.org/1999/02/22-rdf-syntax-ns#langString"
        return Literal(str(term), dt, term.language)
    raise LoadError(f"unsupported RDF term {term!r}")


def _parse_rdflib(path: str, fmt: str, doc_tag: str, base: str) -> list[RawTriple]:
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
        g.parse(path, format=fmt, publicID=base)
    except xml.sax.SAXParseException as e:
        raise LoadError(f"malformed RDF/XML: {e.getMessage()}", file=path, line=e.getLineNumber(),
                        column=e.getColumnNumber(), hint="fix the XML, e.g. open and save it in Protégé") from None
    except Exception as e:  # rdflib raises a variety of parser errors
        line = getattr(e, "lineno", None) or getattr(e, "line", None)
        raise LoadError(f"malformed {fmt}: {e}", file=path, line=line if isinstance(line, int) else None) from None
    triples = g.in_order if len(g.in_order) == len(g) else dict.fromkeys(g)
    return [(_convert_rdflib(s, doc_tag), _convert_rdflib(p, doc_tag), _convert_rdflib(o, doc_tag))
            for s, p, o in triples]


def _well_formed_xml(data: bytes) -> bool:
    import xml.parsers.expat

    try:
        xml.parsers.expat.ParserCreate().Parse(data, True)
    except xml.parsers.expat.ExpatError:
        return False
    return True


def parse_document(path: str | os.PathLike, doc_tag: str = "d0") -> Document:
    """Parse one file into term triples. Raises :class:`LoadError` naming file, line and column."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise LoadError("no such file", file=path, hint="check the path or the --package-path roots")
    if os.path.isdir(path):
        raise LoadError("is a directory, not an ontology file", file=path)
    fmt = _format_of(path)
    base = Path(path).resolve().as_uri()
    parser = "pyoxigraph"
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as e:
        raise LoadError(f"cannot read file: {e.strerror}", file=path) from None
    oxfmt = {"xml": ox.RdfFormat.RDF_XML, "turtle": ox.RdfFormat.TURTLE, "nt": ox.RdfFormat.N_TRIPLES}[fmt]
    try:
        triples = [(_convert_ox(q.subject, doc_tag), _convert_ox(q.predicate, doc_tag), _convert_ox(q.object, doc_tag))
                   for q in ox.parse(data, format=oxfmt, base_iri=base)]
        if fmt == "xml" and not _well_formed_xml(data):
            # pyoxigraph streams and accepts a truncated document (unclosed elements at EOF)
            raise SyntaxError("not well-formed XML")
    except SyntaxError as e:
        if fmt != "xml":
            line, col = None, None
            if isinstance(e.args[-1], tuple) and len(e.args[-1]) >= 3:
                line, col = e.args[-1][1], e.args[-1][2]
            msg = str(e.args[0]) if e.args else str(e)
            raise LoadError(f"malformed {fmt}: {msg}", file=path, line=line, column=col) from None
        # pyoxigraph gives no position for RDF/XML and rejects some valid DTDs: let rdflib try.
        parser = "rdflib"
        triples = _parse_rdflib(path, "xml", doc_tag, base)
    except ValueError as e:
        raise LoadError(f"invalid content: {e}", file=path) from None
    onts: list[str] = []
    imports: list[str] = []
    for s, p, o in triples:
        if type(p) is IRI:
            if p.value == RDF_TYPE and type(o) is IRI and o.value == OWL_ONTOLOGY and type(s) is IRI:
                onts.append(s.value)
            elif p.value == OWL_IMPORTS and type(o) is IRI:
                imports.append(o.value)
    return Document(path, triples, onts, imports, parser)


class Resolver:
    """Maps import IRIs to files: ``package://PKG/PATH`` against package roots (searched in order,
    like ROS_PACKAGE_PATH), other IRIs through a catalog (IRI -> file) or ontologies already seen."""

    def __init__(self, package_paths=(), catalog: dict[str, str] | None = None) -> None:
        self.package_paths = [os.fspath(p) for p in package_paths]
        self.catalog = dict(catalog or {})

    def resolve(self, iri: str) -> str | None:
        if iri in self.catalog:
            return self.catalog[iri]
        u = urlparse(iri)
        if u.scheme == "package":
            rel = (u.netloc + u.path).lstrip("/")
            for root in self.package_paths:
                cand = os.path.join(root, rel)
                if os.path.isfile(cand):
                    return cand
            return None
        if u.scheme == "file":
            return u.path if os.path.isfile(u.path) else None
        return None


class Loader:
    """Collects documents and their import closure before anything is added to a knowledge base."""

    def __init__(self, resolver: Resolver, *, strict: bool = False) -> None:
        self.resolver = resolver
        self.strict = strict

    def load_closure(self, files, known_ontologies: dict[str, str] | None = None, *,
                     tag_start: int | None = None) -> tuple[list[Document], LoadReport]:
        """``tag_start``: documents already loaded into the target (blank-node labels are
        prefixed with a per-document tag that must not repeat within one knowledge base)."""
        report = LoadReport()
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
            doc = parse_document(path, doc_tag=f"d{counter[0]}")
            seen_paths[real] = doc
            docs.append(doc)  # pre-order: a document's own triples come before its imports'
            for ont in doc.ontology_iris:
                known[ont] = path
                report.ontologies[ont] = path
            for imp in doc.imports:
                target = self.resolver.resolve(imp)
                if target is None and imp in known:
                    continue
                if target is None:
                    report.unresolved_imports.append((imp, path))
                    msg = f"unresolved import <{imp}> (imported by {path})"
                    if self.strict:
                        raise ImportResolutionError(msg, file=path,
                                                    hint="add a --package-path root or a catalog entry for it")
                    report.warnings.append(msg + "; skipped, nothing is fetched over the network")
                    continue
                visit(target, path, stack + (real,))

        for f in files:
            visit(os.fspath(f), None, ())
        report.files = [d.path for d in docs]
        return docs, report
