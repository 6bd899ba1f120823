"""The knowledge base: terms + triple store + the compiled TBox, loaded all-or-nothing."""

from __future__ import annotations

import difflib
import gc
import os
import re
from collections.abc import Iterable
from dataclasses import dataclass

from . import vocab as V
from .errors import LoadError, UnknownTermError
from .ontology import cache as closure_cache
from .ontology.loader import CLI_POLICY, FilePolicy, Loader, LoadReport, Resolver
from .ontology.order import canonical_coded
from .store import TripleStore
from .tbox import TBox
from .terms import IRI, BNode, Literal, TermTable

_IRI_OK = re.compile(r"^[A-Za-z][A-Za-z0-9+.\-]*:[^\s<>\"{}|\\^`]*$")


@dataclass(frozen=True)
class Summary:
    files: int
    triples: int
    classes: int
    properties: int
    individuals: int


class KnowledgeBase:
    """Holds what the robot knows (ABox) and the terminology (TBox) over one indexed store."""

    def __init__(self) -> None:
        self.terms = TermTable()
        self.store = TripleStore()
        self.prefixes: dict[str, str] = dict(V.WELL_KNOWN_PREFIXES)
        self.reports: list[LoadReport] = []
        self.ontologies: dict[str, str] = {}
        self._tbox: TBox | None = None
        self.RDF_TYPE = self.terms.iri(V.RDF_TYPE)

    # ------------------------------------------------------------------ loading
    @classmethod
    def from_files(cls, files: Iterable[str | os.PathLike], package_paths: Iterable[str] = (), *,
                   catalog: dict[str, str] | None = None, strict: bool = False,
                   policy: FilePolicy = CLI_POLICY) -> KnowledgeBase:
        kb = cls()
        kb.load(files, package_paths, catalog=catalog, strict=strict, policy=policy)
        return kb

    def load(self, files: Iterable[str | os.PathLike], package_paths: Iterable[str] = (), *,
             catalog: dict[str, str] | None = None, strict: bool = False,
             policy: FilePolicy = CLI_POLICY) -> LoadReport:
        """Load files and their import closure. On any error nothing is added (all-or-nothing).
        ``policy`` bounds what may be read (see :class:`~owlassembly.ontology.loader.FilePolicy`)."""
        files = [os.fspath(f) for f in files]
        if not files:
            raise LoadError("no ontology file given")
        package_paths = list(package_paths)
        resolver = Resolver(package_paths, catalog, policy)
        # a fresh knowledge base: the closure may come from the cache (ontology/cache.py)
        fresh = not self.reports and not self.ontologies and len(self.store) == 0 and self._tbox is None
        key = None
        if fresh:
            key = closure_cache.closure_key(files, package_paths, catalog, strict, policy)
            entry = closure_cache.lookup(key, resolver, policy)
            if entry is not None:
                report = self._load_cached(entry)
                if report is not None:
                    return self._loaded(report)
        loader = Loader(resolver, strict=strict, policy=policy)
        docs, report = loader.load_closure(files, self.ontologies,
                                           tag_start=sum(len(r.files) for r in self.reports))
        terms, store = self.terms, self.store
        n_terms = len(terms)
        order: list[int] | None = [] if fresh else None
        try:
            with store.transaction():
                added = 0
                intern = terms.intern
                for doc in docs:
                    for _s, p, _o in doc.triples:
                        if type(p) is not IRI:
                            raise LoadError(f"predicate {p} is not an IRI", file=doc.path)
                # a defined order, not the files': a plan does not depend on the syntax or on
                # the order of the triples (ontology/order.py)
                new_terms, ranked, coded = canonical_coded(t for doc in docs for t in doc.triples)
                ids = [0] * len(new_terms)
                for i in ranked:
                    ids[i] = intern(new_terms[i])
                for cs, cp, co in coded:
                    a, b, c = ids[cs], ids[cp], ids[co]
                    if store.add(a, b, c):
                        added += 1
                        if order is not None:
                            order += (a, b, c)
        except BaseException:
            # the store rolled back; forget the terms this load interned (all-or-nothing)
            terms.truncate(n_terms)
            raise
        report.triples_added = added
        if fresh:
            assert key is not None and order is not None  # set for every fresh load above
            closure_cache.save(key, docs, loader.resolutions, report, terms._terms[n_terms:], n_terms, order)
        return self._loaded(report)

    def _load_cached(self, entry) -> LoadReport | None:
        """Intern the cached terms and add the cached triples into this fresh knowledge base, as
        the load they came from did; None (and nothing changed) if they do not fit."""
        terms, store = self.terms, self.store
        n0 = len(terms)
        if entry["initial_terms"] != n0:
            return None
        try:
            for i, t in enumerate(entry["terms"], n0):
                kind = t[0]
                tid = (terms.iri(t[1]) if kind == "i" else terms.intern(BNode(t[1])) if kind == "b"
                       else terms.literal(t[1], t[2], t[3]))
                if tid != i:
                    raise ValueError("cached terms do not fit")
            triples = entry["triples"]
            if not all(terms.is_iri(p) for p in set(triples[1::3])):
                raise ValueError("cached triples do not fit")
            gc_was_on = gc.isenabled()
            gc.disable()  # tens of thousands of small dicts, no cycles: no collections meanwhile
            try:
                n = store.add_flat(triples)
            finally:
                if gc_was_on:
                    gc.enable()
            if n != len(triples) // 3:
                raise ValueError("cached triples do not fit")
        except Exception:
            terms.truncate(n0)
            self.store = TripleStore()
            return None
        r = entry["report"]
        return LoadReport(files=list(r["files"]), ontologies=dict(r["ontologies"]), warnings=list(r["warnings"]),
                          notes=list(r["notes"]), unresolved_imports=[tuple(u) for u in r["unresolved_imports"]],
                          triples_added=r["triples_added"], syntaxes=dict(r["syntaxes"]))

    def _loaded(self, report: LoadReport) -> LoadReport:
        for ont, path in report.ontologies.items():
            self.ontologies[ont] = path
            m = re.match(r"^.*/([A-Za-z_][\w\-]*)(?:\.owl|\.ttl|\.rdf)?$", ont)
            if m and m.group(1) not in self.prefixes:
                self.prefixes[m.group(1)] = ont + ("" if ont.endswith(("#", "/")) else "#")
        self.reports.append(report)
        self._tbox = None
        return report

    @property
    def tbox(self) -> TBox:
        if self._tbox is None:
            self._tbox = TBox(self.terms, self.store)
        return self._tbox

    def invalidate_tbox(self) -> None:
        self._tbox = None

    # ------------------------------------------------------------------ names
    def iri(self, name: str, *, create: bool = False) -> int:
        """Resolve a full IRI, ``<IRI>``, ``prefix:local`` or a unique local name to a term id."""
        full = self.expand(name)
        tid = self.terms.find_iri(full)
        if create:
            if tid is not None:
                return tid
            if not _IRI_OK.match(full):
                raise ValueError(f"not a valid IRI: {full!r}")
            return self.terms.iri(full)
        if tid is None or not (any(True for _ in self.store.match(tid, None, None)) or
                               any(True for _ in self.store.match(None, None, tid)) or
                               any(True for _ in self.store.match(None, tid, None))):
            raise UnknownTermError(name, "IRI", hint=self._did_you_mean(full) + "check the spelling or the "
                                   "prefix; `owlassembly load --list classes FILE` (or `--list individuals`) lists the names")
        return tid

    def _did_you_mean(self, full: str) -> str:
        """``did you mean 'p:Name'? `` for the used IRI closest to ``full`` by its local name (else '')."""


        local = re.split(r"[#/:]", full)[-1]
        ns = full[:len(full) - len(local)]
        if not local or len(self.terms) > 500_000:   # bounded work on huge knowledge bases
            return ""
        same: dict[str, int] = {}    # local names in the namespace asked for first, then anywhere
        names: dict[str, int] = {}
        for tid, t in enumerate(self.terms._terms):
            if type(t) is str:  # an IRI (the term table keeps IRIs as their strings)
                key = re.split(r"[#/]", t)[-1]
                (same if ns and t.startswith(ns) else names).setdefault(key.lower(), tid)
        for pool in (same, names):
            close = difflib.get_close_matches(local.lower(), list(pool), n=1, cutoff=0.7)
            if close:
                return f"did you mean {self.qname(pool[close[0]])!r}? "
        return ""

    def expand(self, name: str) -> str:
        name = name.strip()
        if name.startswith("<") and name.endswith(">"):
            return name[1:-1]
        if "://" in name or name.startswith("urn:"):
            return name
        if ":" in name:
            pfx, local = name.split(":", 1)
            if pfx in self.prefixes:
                return self.prefixes[pfx] + local

            close = difflib.get_close_matches(pfx, list(self.prefixes), n=1)
            raise UnknownTermError(name, "prefix", hint=(f"did you mean '{close[0]}:{local}'? " if close else "")
                                   + f"known prefixes: {', '.join(sorted(self.prefixes))}")
        # a bare local name: unique match among IRIs
        matches = [v for v in self.terms.iri_values() if v.endswith(("#" + name, "/" + name))]
        if len(matches) == 1:
            return matches[0]
        if not matches:
            raise UnknownTermError(name, "IRI", hint=self._did_you_mean(name) + "use a full IRI or prefix:name")
        raise UnknownTermError(name, "IRI", hint="ambiguous local name: " + ", ".join(matches[:5]))

    def name(self, tid: int) -> str:
        """Short display name: the local part of an IRI."""
        t = self.terms.term(tid)
        if type(t) is IRI:
            v = t.value
            for sep in ("#", "/"):
                if sep in v:
                    tail = v.rsplit(sep, 1)[1]
                    if tail:
                        return tail
            return v
        if type(t) is BNode:
            return "_:" + t.label
        return str(t)

    def text(self, tid: int) -> str:
        return self.terms.text(tid)

    def qname(self, tid: int) -> str:
        t = self.terms.term(tid)
        if type(t) is not IRI:
            return str(t)
        best = None
        for pfx, ns in self.prefixes.items():
            if t.value.startswith(ns) and (best is None or len(ns) > len(self.prefixes[best])):
                best = pfx
        return f"{best}:{t.value[len(self.prefixes[best]):]}" if best else t.value

    # ------------------------------------------------------------------ summary
    def summary(self) -> Summary:
        tb = self.tbox
        named_ind = set(self.store.subjects(self.RDF_TYPE, tb.NAMED_INDIVIDUAL))
        classish = set(tb.named_classes)
        props = set(tb.properties)
        # a type from the RDF/RDFS/OWL vocabulary (owl:Ontology, owl:AnnotationProperty, rdfs:Datatype,
        # ...) does not make its subject an individual; owl:Thing and owl:NamedIndividual do
        meta = {o for _, _, o in self.store.match(None, self.RDF_TYPE, None)
                if self.terms.is_iri(o) and self.terms.text(o).startswith((V.RDF, V.RDFS, V.OWL))}
        meta -= {tb.THING_ID, tb.NAMED_INDIVIDUAL}
        inds = set()
        for s, _, o in self.store.match(None, self.RDF_TYPE, None):
            if o not in meta and self.terms.is_iri(s) and s not in classish and s not in props:
                inds.add(s)
        inds |= named_ind
        return Summary(sum(len(r.files) for r in self.reports), len(self.store), len(tb.named_classes),
                       len(tb.properties), len(inds))

    def literal(self, tid: int) -> Literal | None:
        t = self.terms.term(tid)
        return t if type(t) is Literal else None
