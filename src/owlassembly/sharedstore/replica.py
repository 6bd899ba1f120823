"""The shared world model: a cell's beliefs in named graphs of a SPARQL 1.1 store, and the
planner's in-memory replica of them.

Layout in the store (``owlassembly store load`` writes it; :class:`CellGraphs`):

* the **cell graph** (``--graph IRI``, default :data:`DEFAULT_GRAPH`): what the agents may change —
  every triple about an individual (parts, affordances, assemblages, connections, poses), plus
  the cell's metadata as triples about the graph IRI itself: ``oas:beliefVersion`` (an integer,
  raised by every transaction), ``oas:tboxGraph``, ``oas:target``, ``oas:strategy``,
  ``oas:prefixes`` and, once a task has planned, ``oas:taskRoot``;
* the **TBox graph** (``CELL/tbox``): classes, properties, restrictions, ontology headers: read
  once by each agent;
* the **initial graph** (``CELL/initial``): the cell graph as loaded (what no plan created);
* the **transaction log** (``CELL/transactions``): one ``oas:Transaction`` per committed write
  (its id, the version it made, the agent), so a writer whose answer was lost learns whether its
  write was applied.

A :class:`Replica` is one agent's copy: a :class:`~owlassembly.kb.KnowledgeBase` filled from the
TBox and cell graphs, on which the planner and the executive work as on the embedded store.
:meth:`Replica.transact` runs one planner/executive operation in a store transaction and writes
its net change back as **one SPARQL Update** guarded by the version it was computed on::

    DELETE { GRAPH <cell> { <cell> oas:beliefVersion 5 . …retracted… } }
    INSERT { GRAPH <cell> { <cell> oas:beliefVersion 6 . …asserted… }
             GRAPH <cell/transactions> { <urn:uuid:…> a oas:Transaction ; oas:beliefVersion 6 ; oas:agent "a1" } }
    WHERE  { GRAPH <cell> { <cell> oas:beliefVersion 5 } }

If another agent wrote first the ``WHERE`` matches nothing and nothing changes: the local
operation is rolled back, the replica refreshed from the cell graph (the difference applied to the
store, then handed to the task as a perception), and the operation run again on the new beliefs.
An operation is acknowledged (returns) only once the log shows its transaction: nothing
acknowledged is lost, and an update resent after an outage is never applied twice.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import re
import threading
import time
import uuid
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeVar

import pyoxigraph as ox

from .. import vocab as V
from ..errors import OwlAssemblyError
from ..kb import KnowledgeBase
from ..models.sources import Loaded
from ..service.tasks import _restore as service_restore
from ..service.tasks import _snapshot as service_snapshot
from ..store import Change, Op
from ..terms import IRI, BNode, Literal, Term
from .protocol import Endpoint, HttpEndpoint, StoreError

if TYPE_CHECKING:
    from ..loop.executive import AssemblyTask

#: the cell graph when ``--graph`` is not given
DEFAULT_GRAPH = "urn:owlassembly:cell"
#: how often one operation is tried again after a version conflict before giving up
MAX_CONFLICTS = 50

T = TypeVar("T")
TermTriple = tuple[Term, Term, Term]


class GraphNotFoundError(StoreError):
    """The store has no cell graph of that name (or it is not an owlassembly cell)."""


class ConflictLimitError(StoreError):
    """An operation lost the version check too often in a row."""


class _Conflict(Exception):
    """The store's version moved on: the write was not applied."""


@dataclass(frozen=True)
class CellGraphs:
    cell: str
    tbox: str
    initial: str
    log: str

    @classmethod
    def of(cls, cell: str = DEFAULT_GRAPH, tbox: str | None = None) -> CellGraphs:
        check_iri(cell, "--graph")
        return cls(cell, tbox or f"{cell}/tbox", f"{cell}/initial", f"{cell}/transactions")


_IRI_BAD = re.compile(r"[\s<>\"{}|\\^`]")


def check_iri(iri: str, what: str) -> str:
    if not re.match(r"^[A-Za-z][A-Za-z0-9+.\-]*:", iri) or _IRI_BAD.search(iri):
        raise StoreError(f"{what} {iri!r} is not an absolute IRI (e.g. urn:owlassembly:cell or http://example.org/cell1)")
    return iri


# ------------------------------------------------------------------------------ terms <-> RDF
def _from_ox(t) -> Term:
    if isinstance(t, ox.NamedNode):
        return IRI(t.value)
    if isinstance(t, ox.BlankNode):
        return BNode(f"store.{t.value}")
    if isinstance(t, ox.Literal):
        return Literal(t.value, t.datatype.value, t.language)
    raise StoreError(f"unsupported RDF term {t!r} in the store")


def _to_ox(t: Term):
    if type(t) is IRI:
        return ox.NamedNode(t.value)
    if type(t) is Literal:
        if t.language:
            return ox.Literal(t.lexical, language=t.language)
        return ox.Literal(t.lexical, datatype=ox.NamedNode(t.datatype))
    if type(t) is BNode:
        # a blank node of the replica (``store.LABEL``) is the store's ``_:LABEL`` (graph store output)
        label = t.label.split(".", 1)[1] if t.label.startswith("store.") else t.label
        return ox.BlankNode(re.sub(r"[^A-Za-z0-9_]", "_", label))
    raise StoreError(f"cannot write {t!r} to the store")


def nt(t: Term) -> str:
    """A term in N-Triples (also SPARQL) syntax."""
    return str(_to_ox(t))


@functools.lru_cache(maxsize=4096)
def _canonical_literal(lexical: str, datatype: str, language: str | None) -> Literal:
    store = ox.Store()
    store.add(ox.Quad(ox.NamedNode("urn:x"), ox.NamedNode("urn:x"), _to_ox(Literal(lexical, datatype, language))))
    return _from_ox(next(iter(store)).object)   # type: ignore[return-value]


def canonical(t: Term) -> Term:
    """The term as the store keeps it: a SPARQL store may normalise literals (Oxigraph writes
    ``"0.50"^^xsd:double`` as ``"0.5"``); the replica's mirror of the cell must match what it reads."""
    if type(t) is Literal and t.datatype.startswith(V.XSD) and t.datatype != V.XSD + "string":
        return _canonical_literal(t.lexical, t.datatype, t.language)
    return t


def parse_ntriples(text: str) -> list[TermTriple]:
    try:
        return [(_from_ox(q.subject), _from_ox(q.predicate), _from_ox(q.object))
                for q in ox.parse(text.encode("utf-8"), format=ox.RdfFormat.N_TRIPLES)]
    except SyntaxError as e:
        raise StoreError(f"the store sent N-Triples that cannot be read: {e}") from None


def to_ntriples(triples: Iterable[TermTriple]) -> str:
    return "".join(f"{nt(s)} {nt(p)} {nt(o)} .\n" for s, p, o in triples)


_DIGITS = re.compile(r"(\d+)")


def _natural(t: Term) -> tuple:
    text = t.value if type(t) is IRI else t.label if type(t) is BNode else t.lexical  # type: ignore[union-attr]
    return (type(t).__name__, tuple(int(x) if x.isdigit() else x for x in _DIGITS.split(text)), str(t))


def _bnode_labels(triples: list[TermTriple], rounds: int = 5) -> dict[Term, str]:
    """A label for each blank node that does not depend on the server's labels: its neighbourhood
    (the properties and terms around it, refined ``rounds`` times, as colour refinement does) —
    an OWL restriction is told apart by what it restricts and whose superclass it is, a list cell
    by its place in the list."""
    bnodes = {x for t in triples for x in (t[0], t[2]) if type(x) is BNode}
    if not bnodes:
        return {}
    out: dict[Term, list[tuple[str, Term]]] = {b: [] for b in bnodes}
    inc: dict[Term, list[tuple[str, Term]]] = {b: [] for b in bnodes}
    for s, p, o in triples:
        if s in out:
            out[s].append((str(p), o))
        if o in inc:
            inc[o].append((str(p), s))
    label: dict[Term, str] = dict.fromkeys(bnodes, "")

    def k(x: Term) -> str:
        return label[x] if type(x) is BNode else str(x)

    for _ in range(rounds):
        label = {b: hashlib.sha256(repr((sorted((p, k(o)) for p, o in out[b]),
                                         sorted((p, k(x)) for p, x in inc[b]))).encode()).hexdigest()
                 for b in bnodes}
    return label


def natural_order(triples: Iterable[TermTriple]) -> list[TermTriple]:
    """A defined order (names with numbers in numeric order: ``Bolt_2`` before ``Bolt_10``; blank
    nodes by their neighbourhood, not by the server's labels): the store keeps no order, the
    replica's enumeration order must not depend on the server."""
    triples = list(triples)
    blabel = _bnode_labels(triples)
    keys: dict[Term, tuple] = {}

    def key(t: Term) -> tuple:
        x = keys.get(t)
        if x is None:
            x = keys[t] = ("BNode", blabel[t], str(t)) if t in blabel else _natural(t)
        return x

    return sorted(triples, key=lambda t: (key(t[0]), key(t[1]), key(t[2])))


# ------------------------------------------------------------------------------ store load
def individuals(kb: KnowledgeBase) -> set[int]:
    """The individuals of a knowledge base, as :meth:`KnowledgeBase.summary` counts them."""
    tb = kb.tbox
    classish, props = set(tb.named_classes), set(tb.properties)
    meta = {o for _, _, o in kb.store.match(None, kb.RDF_TYPE, None)
            if kb.terms.is_iri(o) and kb.terms.text(o).startswith((V.RDF, V.RDFS, V.OWL))}
    meta -= {tb.THING_ID, tb.NAMED_INDIVIDUAL}
    out = set(kb.store.subjects(kb.RDF_TYPE, tb.NAMED_INDIVIDUAL))
    for s, _, o in kb.store.match(None, kb.RDF_TYPE, None):
        if o not in meta and kb.terms.is_iri(s) and s not in classish and s not in props:
            out.add(s)
    return out


def split_beliefs(kb: KnowledgeBase) -> tuple[list[TermTriple], list[TermTriple]]:
    """``(tbox, cell)``: the cell gets every triple about an individual whose object is not a blank
    node (what the agents change); the TBox graph the rest."""
    inds = individuals(kb)
    term = kb.terms.term
    tbox: list[TermTriple] = []
    cell: list[TermTriple] = []
    for s, p, o in kb.store.match():
        t = (term(s), term(p), term(o))
        (cell if s in inds and not kb.terms.is_bnode(o) else tbox).append(t)
    return tbox, cell


def _meta(graphs: CellGraphs, key: str, value: Term) -> TermTriple:
    return (IRI(graphs.cell), IRI(V.OAS[key]), value)


def _int(n: int) -> Literal:
    return Literal(str(n), V.XSD + "integer")


def store_load(endpoint: Endpoint, loaded: Loaded, graphs: CellGraphs) -> dict:
    """Write a loaded knowledge base to the store as a cell (replacing what the graphs held)."""
    kb = loaded.kb
    tbox, cell = split_beliefs(kb)
    meta = [_meta(graphs, "beliefVersion", _int(0)), _meta(graphs, "tboxGraph", IRI(graphs.tbox)),
            _meta(graphs, "initialGraph", IRI(graphs.initial)), _meta(graphs, "logGraph", IRI(graphs.log)),
            _meta(graphs, "prefixes", Literal(json.dumps({"prefixes": kb.prefixes, "ontologies": kb.ontologies},
                                                         sort_keys=True)))]
    if loaded.target:
        meta.append(_meta(graphs, "target", Literal(kb.expand(loaded.target))))
    if loaded.strategy:
        meta.append(_meta(graphs, "strategy", Literal(loaded.strategy)))
    endpoint.put_graph(graphs.tbox, to_ntriples(tbox))
    endpoint.put_graph(graphs.initial, to_ntriples(cell))
    endpoint.update(f"DROP SILENT GRAPH <{graphs.log}>")
    endpoint.put_graph(graphs.cell, to_ntriples(cell + meta))   # last: a cell graph means a complete load
    return {"cell_graph": graphs.cell, "tbox_graph": graphs.tbox, "tbox_triples": len(tbox),
            "cell_triples": len(cell), "target": kb.expand(loaded.target) if loaded.target else None,
            "version": 0}


# ------------------------------------------------------------------------------ the replica
_TBOX_CACHE: dict[tuple[str, str], tuple[float, list[TermTriple]]] = {}
_TBOX_LOCK = threading.Lock()

#: one lock per store (its update URL, or the in-process store object): a version-checked update and
#: the check that it applied run alone among the agents of this process. The version check needs
#: updates that the server runs one at a time; Oxigraph 0.5 runs concurrent updates on snapshots,
#: and two of them that read the same version both apply (seen: 31 versions for 32 writes by four
#: threads). Agents in one process are serialized here; agents in several processes are checked
#: after the fact (two transactions at one version stop with StoreRaceError).
_WRITE_LOCKS: dict[object, threading.Lock] = {}
_WRITE_LOCKS_GUARD = threading.Lock()


def _write_lock(endpoint: Endpoint) -> threading.Lock:
    urls = getattr(endpoint, "urls", None)
    # an HTTP store by its update URL; an in-process one by the store object the endpoints share
    key: object = getattr(urls, "update", None) or id(getattr(endpoint, "store", endpoint))
    with _WRITE_LOCKS_GUARD:
        lock = _WRITE_LOCKS.get(key)
        if lock is None:
            lock = _WRITE_LOCKS[key] = threading.Lock()
        return lock


class StoreRaceError(StoreError):
    """Two agents committed the same version of a cell: the store applied two concurrent
    version-checked updates (it does not run updates one at a time)."""


@dataclass
class StoreStats:
    """What a replica did (``--format json`` reports it; the benchmark reads it)."""

    commits: int = 0
    conflicts: int = 0
    refreshes: int = 0
    outages: int = 0
    outage_s: float = 0.0
    write_s: list[float] = field(default_factory=list)

    def to_json(self) -> dict:
        return {"commits": self.commits, "conflicts": self.conflicts, "refreshes": self.refreshes,
                "outages": self.outages, "outage_s": round(self.outage_s, 3)}


class Replica:
    """One agent's in-memory replica of a cell (see the module docstring)."""

    def __init__(self, endpoint: Endpoint, graph: str = DEFAULT_GRAPH, *, agent: str = "agent-1",
                 on_event: Callable[[str, str], None] | None = None) -> None:
        self.endpoint = endpoint
        self.graph = check_iri(graph, "--graph")
        self.agent = agent
        self.on_event = on_event
        self.stats = StoreStats()
        self.version = -1
        self.meta: dict[str, list[Term]] = {}
        self.graphs: CellGraphs = CellGraphs.of(graph)
        self.kb: KnowledgeBase | None = None
        self.loaded: Loaded | None = None
        #: the cell graph's belief triples (no metadata) as of :attr:`version`
        self.mirror: set[TermTriple] = set()
        #: subjects of the cell as loaded (individuals no plan created)
        self.base_subjects: set[Term] = set()
        self.task: AssemblyTask | None = None
        #: the transactions this replica committed: (id, version)
        self.transactions: list[tuple[str, int]] = []
        #: the local changes of the last operation :meth:`transact` committed
        self.last_changes: list[Change] = []

    # ---------------------------------------------------------------- reading
    def _fetch_cell(self) -> tuple[int, dict[str, list[Term]], set[TermTriple]]:
        text = self.endpoint.get_graph(self.graph)
        if text is None:
            raise GraphNotFoundError(
                f"the store {self.endpoint.name} has no graph <{self.graph}>: load the cell first "
                f"(`owlassembly store load [FILE...] [--product P] --store URL --graph {self.graph}`) or "
                "give the cell's graph with --graph IRI")
        meta: dict[str, list[Term]] = {}
        beliefs: set[TermTriple] = set()
        cell = IRI(self.graph)
        for t in parse_ntriples(text):
            if t[0] == cell and type(t[1]) is IRI and t[1].value.startswith(V.STORE_NS):
                meta.setdefault(t[1].value[len(V.STORE_NS):], []).append(t[2])
            else:
                beliefs.add(t)
        vs = meta.get("beliefVersion", [])
        if len(vs) != 1 or type(vs[0]) is not Literal or not vs[0].lexical.isdigit():
            raise GraphNotFoundError(
                f"graph <{self.graph}> in {self.endpoint.name} is not an owlassembly cell (it has "
                f"{'no' if not vs else 'more than one'} oas:beliefVersion): load one with `owlassembly store "
                "load ... --graph IRI`, or name the cell's graph with --graph")
        return int(vs[0].lexical), meta, beliefs

    def _meta_iri(self, key: str, default: str) -> str:
        v = self.meta.get(key)
        return v[0].value if v and type(v[0]) is IRI else default

    def meta_text(self, key: str) -> str | None:
        v = self.meta.get(key)
        if not v:
            return None
        x = v[0]
        return x.value if type(x) is IRI else x.lexical if type(x) is Literal else None

    def open(self) -> Loaded:
        """Fill a fresh knowledge base from the TBox and cell graphs (the replica)."""
        version, meta, beliefs = self._fetch_cell()
        self.version, self.meta, self.mirror = version, meta, beliefs
        self.graphs = CellGraphs(self.graph, self._meta_iri("tboxGraph", f"{self.graph}/tbox"),
                                 self._meta_iri("initialGraph", f"{self.graph}/initial"),
                                 self._meta_iri("logGraph", f"{self.graph}/transactions"))
        tbox = self._tbox()
        initial = self.endpoint.get_graph(self.graphs.initial)
        self.base_subjects = {t[0] for t in parse_ntriples(initial or "")}
        kb = KnowledgeBase()
        info = json.loads(self.meta_text("prefixes") or "{}")
        kb.prefixes.update(info.get("prefixes", {}))
        kb.ontologies.update(info.get("ontologies", {}))
        intern, add = kb.terms.intern, kb.store.add
        for s, p, o in [*tbox, *natural_order(beliefs)]:
            add(intern(s), intern(p), intern(o))
        _ = kb.tbox
        self.kb = kb
        self.loaded = Loaded(kb, self.meta_text("target"), self.meta_text("strategy"))
        return self.loaded

    def _tbox(self) -> list[TermTriple]:
        """The TBox graph's triples in a defined order (one fetch per process and graph while the
        graph is unchanged: agents in one process share it)."""
        key = (self.endpoint.name, self.graphs.tbox)
        text = self.endpoint.get_graph(self.graphs.tbox)
        if text is None:
            raise GraphNotFoundError(f"the store has no TBox graph <{self.graphs.tbox}> for the cell <{self.graph}>: "
                                     "load the cell again with `owlassembly store load`")
        digest = hash(text)
        with _TBOX_LOCK:
            hit = _TBOX_CACHE.get(key)
            if hit is not None and hit[0] == digest:
                return hit[1]
        triples = natural_order(parse_ntriples(text))
        with _TBOX_LOCK:
            _TBOX_CACHE[key] = (digest, triples)
        return triples

    def remote_version(self) -> int:
        rows = self.endpoint.select(f"SELECT ?v WHERE {{ GRAPH <{self.graph}> {{ <{self.graph}> "
                                    f"<{V.OAS.beliefVersion}> ?v }} }}")
        if len(rows) != 1:
            self._fetch_cell()     # no such graph, or not a cell: its own message
            raise GraphNotFoundError(f"graph <{self.graph}> lost its oas:beliefVersion: it was changed by "
                                     "something else than owlassembly (load it again with `owlassembly store load`)")
        try:
            return int(rows[0]["v"]["value"])
        except (KeyError, TypeError, ValueError):
            raise StoreError(f"graph <{self.graph}>: oas:beliefVersion is not an integer") from None

    def sync(self) -> bool:
        """Refresh if another agent wrote since; True if the beliefs changed."""
        if self.remote_version() == self.version:
            return False
        return self.refresh()

    def refresh(self) -> bool:
        """Apply the cell graph's changes since :attr:`version` to the replica and tell the task
        (the perception path); True if any belief changed."""
        kb = self._kb()
        version, meta, beliefs = self._fetch_cell()
        added = natural_order(beliefs - self.mirror)
        removed = natural_order(self.mirror - beliefs)
        old = self.version
        self.stats.refreshes += 1
        find, intern, st = kb.terms.find, kb.terms.intern, kb.store
        with st.transaction():
            for s, p, o in removed:
                ids = (find(s), find(p), find(o))
                if None not in ids:
                    st.remove(*ids)  # type: ignore[arg-type]
            for s, p, o in added:
                st.add(intern(s), intern(p), intern(o))
        self.version, self.meta, self.mirror = version, meta, beliefs
        if added or removed:
            self._event("refresh", f"beliefs refreshed from the store (version {old} → {version}: "
                                   f"+{len(added)} −{len(removed)} triples)")
            if self.task is not None and hasattr(self.task, "beliefs_changed"):
                self.transact(lambda: self.task.beliefs_changed(added, removed, old, version),  # type: ignore[union-attr]
                              task=self.task, what="replan after refresh")
        return bool(added or removed)

    def _kb(self) -> KnowledgeBase:
        if self.kb is None:
            raise StoreError("the replica is not open")
        return self.kb

    def _event(self, kind: str, text: str) -> None:
        if self.on_event is not None:
            self.on_event(kind, text)

    # ---------------------------------------------------------------- writing
    def transact(self, op: Callable[[], T], *, task: AssemblyTask | None = None, what: str = "",
                 meta: Callable[[T], dict[str, Term]] | None = None) -> T:
        """Run ``op`` in a store transaction and commit its net change to the shared store as one
        version-checked SPARQL Update; on a conflict roll it back (and the task's state), refresh,
        and run it again. ``meta(result)`` gives metadata about the cell to set with the change."""
        kb = self._kb()
        st = kb.store
        for _attempt in range(MAX_CONFLICTS):
            snap = _snapshot(task) if task is not None else None
            try:
                with st.transaction():
                    with st.transaction() as ch:
                        result = op()
                    self._write(ch, what, meta(result) if meta is not None else {})
                self.last_changes = list(ch)
                return result
            except _Conflict:
                if task is not None and snap is not None:
                    _restore(task, snap)
                self.stats.conflicts += 1
                self._event("conflict", f"{what or 'write'}: another agent wrote first (version {self.version} "
                                        "is stale); refreshing the replica and trying again")
                self.refresh()
            except BaseException:
                if task is not None and snap is not None:
                    _restore(task, snap)
                raise
        raise ConflictLimitError(f"{what or 'an operation'} lost the store's version check {MAX_CONFLICTS} times "
                                 "in a row; too many agents write to this cell at once")

    def _write(self, changes: list[Change], what: str, meta: dict[str, Term]) -> None:
        kb = self._kb()
        term = kb.terms.term
        first: dict[tuple[int, int, int], bool] = {}
        last: dict[tuple[int, int, int], bool] = {}
        for c in changes:
            first.setdefault(c.triple, c.op is Op.RETRACT)   # present before iff its first change removes it
            last[c.triple] = c.op is Op.ASSERT
        adds = [tuple(map(term, t)) for t, present in last.items() if present and not first[t]]
        dels = [tuple(map(term, t)) for t, present in last.items() if not present and first[t]]
        for t in adds + dels:
            if any(type(x) is BNode for x in t):
                raise StoreError(f"{what or 'an operation'} changed a triple with a blank node "
                                 f"({' '.join(map(str, t))}), which cannot be written to a shared store")
        meta = {k: v for k, v in meta.items() if self.meta.get(k) != [v]}
        if not adds and not dels and not meta:
            return
        g, log = self.graphs.cell, self.graphs.log
        cell = IRI(g)
        new = self.version + 1
        tx = f"urn:uuid:{uuid.uuid4()}"
        old_meta = [(cell, IRI(V.OAS[k]), v) for k in meta for v in self.meta.get(k, [])]
        new_meta = [(cell, IRI(V.OAS[k]), v) for k, v in meta.items()]
        vp = f"<{V.OAS.beliefVersion}>"
        update = (
            f"DELETE {{ GRAPH <{g}> {{ <{g}> {vp} {self.version} .\n{to_ntriples([*dels, *old_meta])}}} }}\n"   # type: ignore[list-item]
            f"INSERT {{ GRAPH <{g}> {{ <{g}> {vp} {new} .\n{to_ntriples([*adds, *new_meta])}}}\n"   # type: ignore[list-item]
            f"  GRAPH <{log}> {{ <{tx}> a <{V.OAS.Transaction}> ; {vp} {new} ; <{V.OAS.agent}> "
            f"{nt(Literal(self.agent))} . }} }}\n"
            f"WHERE {{ GRAPH <{g}> {{ <{g}> {vp} {self.version} }} }}")
        t0 = time.perf_counter()
        with _write_lock(self.endpoint):
            self.endpoint.update(update)
            applied = self.endpoint.ask(f"ASK {{ GRAPH <{log}> {{ <{tx}> {vp} {new} }} }}")
            rivals = [] if not applied else [
                row for row in self.endpoint.select(f"SELECT ?tx WHERE {{ GRAPH <{log}> {{ ?tx {vp} {new} }} }}")
                if row.get("tx", {}).get("value") != tx]
        self.stats.write_s.append(time.perf_counter() - t0)
        if not applied:
            raise _Conflict
        if rivals:
            raise StoreRaceError(
                f"the store applied two version-checked updates of cell {g} at once (version {new}: this "
                f"agent's {tx} and {rivals[0]['tx']['value']}); the cell may now hold both changes. The store "
                "does not run updates one at a time: run the agents in one process (simulate --agents N, "
                "serve --store) or use a store whose updates are serializable")
        self.version = new
        self.mirror.difference_update(tuple(map(canonical, t)) for t in dels)
        self.mirror.update(tuple(map(canonical, t)) for t in adds)   # type: ignore[misc]
        for k, v in meta.items():
            self.meta[k] = [v]
        self.stats.commits += 1
        self.transactions.append((tx, new))


def _snapshot(task: Any) -> dict:
    """The task's Python state, containers copied (the store rolls back with its transaction) —
    the snapshot the service takes around an operation — and its belief frames."""
    snap = service_snapshot(task)
    beliefs = getattr(task, "beliefs", None)
    if beliefs is not None:
        snap["_frames"] = (beliefs, copy.deepcopy(beliefs.frames), list(beliefs.events))
    return snap


def _restore(task: Any, snap: dict) -> None:
    frames = snap.pop("_frames", None)
    service_restore(task, snap)
    if frames is not None:
        beliefs, f, events = frames
        beliefs.frames, beliefs.events[:] = f, events


def connect(urls, *, retry_for: float = 60.0, on_outage=None, on_resume=None) -> Endpoint:
    """An HTTP endpoint for the URLs (see :func:`~owlassembly.sharedstore.protocol.endpoint_urls`)."""
    try:
        return HttpEndpoint(urls, retry_for=retry_for, on_outage=on_outage, on_resume=on_resume)
    except ImportError as e:  # pragma: no cover - the `store` extra
        raise StoreError(f"a SPARQL store needs the `store` extra: pip install 'owlassembly[store]' ({e})") from None


__all__ = ["DEFAULT_GRAPH", "CellGraphs", "ConflictLimitError", "GraphNotFoundError", "OwlAssemblyError",
           "Replica", "StoreRaceError", "StoreStats", "canonical", "check_iri", "connect", "individuals", "natural_order", "parse_ntriples",
           "split_beliefs", "store_load", "to_ntriples"]
