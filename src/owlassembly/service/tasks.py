"""Assembly tasks kept in memory, journalled, and resumed by replay.

Every operation runs inside one store transaction and on a snapshot of the task's Python state:
if it raises, the store is rolled back, the state is put back and nothing is journalled. If it
succeeds, the operation, its arguments, its result, the triples it changed and the belief digest
after it are written to the journal before the answer goes out.

Resuming (after a restart, or when a task is first touched by this process) loads the knowledge
base exactly as at creation, re-creates the :class:`~owlassembly.loop.AssemblyTask` and replays the
journalled operations in order. The engine is deterministic, so the replay gives the same beliefs
and the same action ids; each replayed operation's result, store size and digest are compared with
the journal, and a task that does not come back identical is refused (:class:`ResumeError`).

The *belief digest* is the sha256 of the sorted N-Triples-like lines ``+ <s> <p> <o> .`` /
``- <s> <p> <o> .`` of the triples added to / removed from the knowledge base as loaded: it covers
every belief the task changed (planned assemblages, established connections, perceived parts).
:func:`belief_digest` computes it with one pass over the store; a live task keeps the change as a
:class:`BeliefDelta`, updated from each operation's logged changes (the same digest, at the cost of
the change), and computes it from the store again whenever the store changed in a way its log does
not show (a rolled-back inner transaction, a change outside an operation).
"""

from __future__ import annotations

import builtins
import contextlib
import copy
import functools
import hashlib
import json
import os
import threading
import uuid
from collections import Counter, OrderedDict
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .. import limits, models
from ..errors import BeliefConflictError, LoadError, OwlAssemblyError
from ..loop.events import check_strategy
from ..loop.executive import MAX_RETRIES, ActionRequest, AssemblyTask, NoAction
from ..models import PRODUCTS
from ..models.sources import load_source
from ..ontology.loader import FilePolicy, read_bounded
from ..ontology.locations import default_package_paths
from ..store import Op
from ..terms import IRI, BNode, Literal
from .journal import CorruptRecord, Journal, JournalError, Operation, now
from .templates import Template, Templates, template_key

if TYPE_CHECKING:
    from ..kb import KnowledgeBase


class TaskNotFound(OwlAssemblyError, KeyError):
    def __init__(self, task_id: str) -> None:
        self.task_id = task_id
        super().__init__(f"unknown task {task_id!r}")

    def __str__(self) -> str:
        return str(self.args[0])


class ResumeError(OwlAssemblyError, RuntimeError):
    """A journalled task could not be brought back with the same beliefs; it is left untouched."""


class OperationError(OwlAssemblyError, ValueError):
    """An operation failed on input the engine did not expect; nothing was changed."""


class TaskQuarantined(ResumeError):
    """The task's journal rows cannot be read; the task is set aside (listed with its error, every
    request for it answered 409) and the other tasks still serve. ``DELETE /tasks/{id}`` removes it."""


def service_policy(roots=None, *, read_timeout: float | None = limits.READ_TIMEOUT_S,
                   max_bytes: int = limits.MAX_ONTOLOGY_BYTES) -> FilePolicy:
    """What the service may read: regular files inside ``roots`` (default: the package roots,
    :func:`owlassembly.ontology.locations.default_package_paths`) and the bundled models, each at most
    ``max_bytes``, read within ``read_timeout`` seconds; errors never quote file content."""

    if not roots:
        roots = default_package_paths()
    bundled = os.path.dirname(os.path.abspath(models.__file__))
    return FilePolicy.inside(roots, also=[bundled], timeout=read_timeout, max_bytes=max_bytes)


@functools.cache
def engine_version() -> str:
    """The installed owlassembly's version (read once per process: every task creation keys its
    template and its journal row with it, and reading the package metadata costs milliseconds)."""
    try:
        from importlib.metadata import version
        return version("owlassembly")
    except Exception:  # pragma: no cover - not installed
        return "unknown"


# ====================================================================================== digest
def _nt(kb: KnowledgeBase, tid: int) -> str:
    t = kb.terms.term(tid)
    if type(t) is IRI:
        return f"<{t.value}>"
    if type(t) is BNode:
        return f"_:{t.label}"
    if type(t) is Literal:
        lex = t.lexical.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\r", "\\r")
        if t.language:
            return f'"{lex}"@{t.language}'
        return f'"{lex}"^^<{t.datatype}>'
    return str(t)  # pragma: no cover


def triple_text(kb: KnowledgeBase, triple) -> list[str]:
    return [_nt(kb, x) for x in triple]


def store_delta(kb: KnowledgeBase, base: frozenset) -> tuple[list, list]:
    """Triples added to and removed from the store since ``base`` (a snapshot of it)."""
    current = set(kb.store.match())
    return [t for t in current if t not in base], [t for t in base if t not in current]


def _line(kb: KnowledgeBase, sign: str, triple) -> str:
    return sign + " " + " ".join(triple_text(kb, triple)) + " ."


def _digest_lines(lines) -> str:
    h = hashlib.sha256()
    for line in sorted(lines):
        h.update(line.encode("utf-8"))
        h.update(b"\n")
    return h.hexdigest()


def belief_digest(kb: KnowledgeBase, base: frozenset) -> str:
    added, removed = store_delta(kb, base)
    return _digest_lines([_line(kb, "+", t) for t in added] + [_line(kb, "-", t) for t in removed])


class BeliefDelta:
    """The triples a task added to and removed from its knowledge base as loaded (``base``), kept
    up to date from the changes each operation's store transaction logged: :meth:`digest` equals
    :func:`belief_digest` without a pass over the store.

    An outermost store transaction logs every effective addition and removal made inside it (an
    inner transaction that is rolled back restores the triples and drops its entries), so its log
    is the operation's whole change. :meth:`update` applies it when the store is at the version
    the delta was last brought to; a store changed in between (outside any operation, e.g. a
    replica refreshed from a shared store) is walked again (:attr:`rebuilds` counts those walks)."""

    def __init__(self, kb: KnowledgeBase, base: frozenset) -> None:
        self.kb, self.base = kb, base
        self.added: dict = {}
        self.removed: dict = {}
        self.version = -1
        self.rebuilds = 0
        self.rebuild()

    @classmethod
    def of(cls, kb: KnowledgeBase, base: frozenset, added: dict, removed: dict) -> BeliefDelta:
        """A delta known to be ``added``/``removed`` for the store as it is now (a task copied from
        a template, whose delta was kept when the template was made): no walk of the store."""
        d = cls.__new__(cls)
        d.kb, d.base, d.added, d.removed = kb, base, dict(added), dict(removed)
        d.version, d.rebuilds = kb.store.version, 0
        return d

    def rebuild(self) -> None:
        kb = self.kb
        added, removed = store_delta(kb, self.base)
        self.added = {t: _line(kb, "+", t) for t in added}
        self.removed = {t: _line(kb, "-", t) for t in removed}
        self.version = kb.store.version
        self.rebuilds += 1

    def update(self, changes, version_before: int) -> None:
        """Apply the log of one outermost store transaction (``changes``, what
        ``store.transaction()`` yielded); ``version_before``: the store's version when it began."""
        st = self.kb.store
        if version_before != self.version:
            self.rebuild()
            return
        kb, added, removed = self.kb, self.added, self.removed
        for c in changes:
            t = c.triple
            if c.op is Op.ASSERT:
                # a triple of the base that was removed comes back; any other is new
                if removed.pop(t, None) is None:
                    added[t] = _line(kb, "+", t)
            elif added.pop(t, None) is None:
                removed[t] = _line(kb, "-", t)
        self.version = st.version

    def unchanged(self, version_before: int) -> None:
        """The store was rolled back to the content it had at ``version_before`` (an operation
        that was rejected): the delta still describes it."""
        if version_before == self.version:
            self.version = self.kb.store.version

    def digest(self) -> str:
        if self.version != self.kb.store.version:
            self.rebuild()
        return _digest_lines([*self.added.values(), *self.removed.values()])


def sources_digest(kb: KnowledgeBase, policy: FilePolicy | None = None) -> tuple[str, list[str]]:
    """sha256 over the bytes of every file the knowledge base was loaded from, in load order."""
    files = [f for r in kb.reports for f in r.files]
    h = hashlib.sha256()
    for f in files:
        try:
            data = read_bounded(f, policy) if policy is not None else read_bounded(f)
        except LoadError as e:
            raise ResumeError(f"cannot read {e}") from None
        h.update(len(data).to_bytes(8, "big"))
        h.update(data)
    return h.hexdigest(), files


# ====================================================================================== spec
@dataclass(frozen=True)
class TaskSpec:
    """How a task's knowledge base is loaded and the task created (recorded in the journal)."""

    product: str | None = None
    files: tuple[str, ...] = ()
    package_paths: tuple[str, ...] = ()
    catalog: str | None = None
    target: str | None = None
    strategy: str | None = None
    root: str | None = None
    max_retries: int = MAX_RETRIES

    @classmethod
    def from_request(cls, data: dict, policy: FilePolicy | None = None) -> TaskSpec:
        """Normalise a creation request: absolute file paths, default package paths made explicit.
        With a ``policy`` every file, package path and the catalog must lie inside its roots."""
        product = data.get("product")
        files = tuple(os.path.abspath(f) for f in data.get("files") or ())
        if bool(product) == bool(files):
            raise OperationError("give either 'product' or 'files'")
        pkg = tuple(os.path.abspath(p) for p in data.get("package_paths") or ())
        if files and not pkg:  # the service's data roots, else the command line's package roots
            pkg = (policy.default_package_paths if policy is not None and policy.default_package_paths
                   else tuple(os.path.abspath(p) for p in default_package_paths()))
        if files and not data.get("target"):
            raise OperationError("'target' (a class IRI) is required with 'files'")
        catalog = data.get("catalog")
        spec = cls(product or None, files, pkg, os.path.abspath(catalog) if catalog else None,
                   data.get("target"), data.get("strategy"), data.get("root"),
                   int(data.get("max_retries", MAX_RETRIES)))
        if policy is not None:
            spec.check_paths(policy)
        return spec

    def check_paths(self, policy: FilePolicy) -> None:
        for f in self.files:
            policy.check(f, "ontology file")
        for p in self.package_paths:
            policy.check(p, "package path")
        if self.catalog:
            policy.check(self.catalog, "catalog file")

    @classmethod
    def from_json(cls, d: dict) -> TaskSpec:
        def texts(x) -> tuple[str, ...]:
            if not isinstance(x, list) or not all(isinstance(v, str) for v in x):
                raise TypeError("expected a list of texts")
            return tuple(x)

        def text(x):
            if x is not None and not isinstance(x, str):
                raise TypeError("expected a text")
            return x

        mr = d.get("max_retries", MAX_RETRIES)
        if isinstance(mr, bool) or not isinstance(mr, int):
            raise TypeError("max_retries is not a whole number")
        return cls(text(d.get("product")), texts(d.get("files") or []), texts(d.get("package_paths") or []),
                   text(d.get("catalog")), text(d.get("target")), text(d.get("strategy")), text(d.get("root")), mr)

    def to_json(self) -> dict:
        return {"product": self.product, "files": list(self.files), "package_paths": list(self.package_paths),
                "catalog": self.catalog, "target": self.target, "strategy": self.strategy, "root": self.root,
                "max_retries": self.max_retries}

    def load(self, policy: FilePolicy | None = None, *, compile_tbox: bool = True):
        """``(kb, target, strategy)``: the loaded knowledge base and the effective target/strategy.
        Files are read within ``policy`` (the service's: inside its data roots). Without
        ``compile_tbox`` the TBox is compiled when first used (a creation that copies a template
        never uses it: the copy shares the template's)."""
        if self.product:
            if self.product not in PRODUCTS:
                raise OperationError(f"unknown bundled product {self.product!r}; products: {', '.join(PRODUCTS)}")
            loaded = load_source(product=self.product, target=self.target, strategy=self.strategy,
                                 compile_tbox=compile_tbox)
        else:
            if policy is not None:
                self.check_paths(policy)
            loaded = load_source(self.files, package_paths=self.package_paths, catalog=self.catalog,
                                 target=self.target, strategy=self.strategy, policy=policy,
                                 compile_tbox=compile_tbox)
        return loaded.kb, loaded.target, loaded.strategy


# ====================================================================================== operations
def _roundtrip(x):
    """The arguments exactly as the journal will hand them to a replay."""
    return json.loads(json.dumps(x, sort_keys=True))


def _jsonable(x):
    return json.loads(json.dumps(x, default=str))


def event_json(index: int, ev) -> dict:
    return {"index": index, "kind": ev.kind, "text": ev.text, "data": _jsonable(ev.data)}


def apply_operation(task: AssemblyTask, op: str, args: dict) -> tuple[dict, dict]:
    """Run one operation on the task: ``(answer JSON, result recorded in the journal)``."""
    kb = task.kb
    if op == "next_action":
        na = task.next_action()
        if isinstance(na, ActionRequest):
            return na.to_json(kb), {"id": na.id, "attempt": na.attempt, "assemblage": kb.text(na.action.assemblage)}
        assert isinstance(na, NoAction)
        return {"done": na.done, "reason": na.reason}, {"done": na.done, "reason": na.reason}
    if op == "report":
        r = task.report(args["action_id"], bool(args["success"]), args.get("details") or {})
    elif op == "perceive":
        event = args.get("event")
        if not isinstance(event, dict):
            raise BeliefConflictError("a perception is a JSON object with a 'kind'")
        r = task.perceive(event)
    elif op == "switch_strategy":
        task.switch_strategy(args["iri"])
        res = {"strategy": task.strategy.name, "complete": task.plan.complete, "steps": len(task.plan.steps)}
        return dict(res), res
    else:
        raise OperationError(f"unknown operation {op!r}")
    res = {"accepted": r.accepted, "replanned": r.replanned, "message": r.message}
    return dict(res), res


def _snapshot(task: AssemblyTask) -> dict:
    """The task's Python state, containers copied (the store is rolled back by its transaction)."""
    out = {}
    for k, v in vars(task).items():
        out[k] = copy.copy(v) if isinstance(v, (list, dict, set, Counter)) else v
    return out


def _restore(task: AssemblyTask, snap: dict) -> None:
    vars(task).clear()
    vars(task).update(snap)


# ====================================================================================== live tasks
@dataclass
class LiveTask:
    id: str
    lock: threading.RLock = field(default_factory=threading.RLock)
    spec: TaskSpec | None = None
    created_at: str = ""
    task: AssemblyTask | None = None
    base: frozenset = frozenset()
    #: what the task changed of ``base``, kept from the operations' change logs (the digest)
    beliefs: BeliefDelta | None = None
    seq: int = -1                        # the last journalled operation
    digest: str = ""
    size: int = 0
    events: list = field(default_factory=list)   # committed timeline entries (append-only)
    resumed: bool = False                # brought back from the journal by replay
    evicted: bool = False
    #: the answer of the last next-action that issued an action, while that action is open and
    #: nothing else happened: a repeated next-action returns it again (idempotent)
    pending: dict | None = None

    @property
    def kb(self):
        return self.task.kb

    def state(self) -> dict:
        t = self.task
        assert t is not None and self.spec is not None, "the state of a live (not evicted) task"
        kb = t.kb
        return {
            "id": self.id, "created_at": self.created_at, "spec": self.spec.to_json(),
            "target": kb.text(t.plan.target), "root": kb.text(t.root), "strategy": t.strategy.name,
            "done": t.done(), "account": t.account(),
            "pending": [kb.text(a) for a in t.pending()],
            "assemblages": [kb.text(a) for a in t.scope],
            "issued": list(t.issued), "open_actions": [a for a in t.issued if a not in t.reported],
            "failures": [{"assemblage": kb.text(a), "part": kb.text(p), "count": n}
                         for (a, p), n in t.failures.items()],
            "avoided": [kb.text(p) for p in t.avoided],
            "operations": self.seq + 1, "digest": self.digest, "store_size": self.size,
            "resumed": self.resumed, "timeline": list(self.events),
        }


class TaskManager:
    """The tasks of one service: created, operated on, journalled, resumed by replay.

    ``policy``: what task files may be read (default :func:`service_policy`). ``max_live``: how
    many tasks are held in memory; beyond it the least recently used idle task is evicted (it
    resumes from the journal, by replay, when it is next used)."""

    #: the changes :meth:`_operate` returns are the log of the operation's outermost store
    #: transaction (the belief digest is kept from them); False: computed from the store each time
    logged_changes = True

    def __init__(self, journal: Journal, *, verify_each: bool = True, policy: FilePolicy | None = None,
                 max_live: int = limits.MAX_LIVE_TASKS, watcher=None, templates: bool = True) -> None:
        if max_live < 1:
            raise ValueError("max_live must be at least 1")
        self.journal = journal
        self.verify_each = verify_each
        self.policy = policy if policy is not None else service_policy()
        self.max_live = max_live
        #: told of every task object this process holds (``watcher.attach(task_id, task, spec)``
        #: after a create and after a resume by replay, ``watcher.forget(task_id)`` after a delete):
        #: the recordings and the live view of ``serve --record/--foxglove`` (``ros.service``)
        self.watcher = watcher
        self._lock = threading.Lock()
        self._live: OrderedDict[str, LiveTask] = OrderedDict()   # least recently used first
        self._quarantined: dict[str, str] = {}
        #: created tasks kept as copies, so the same task is not planned again (``service.templates``)
        self.templates: Templates | None = Templates() if templates else None

    # ------------------------------------------------------------------ lookup
    def peek(self, task_id: str) -> LiveTask | None:
        live = self._live.get(task_id)
        return live if live is not None and live.task is not None else None

    def get(self, task_id: str) -> LiveTask:
        """The live task, resumed from the journal first if this process does not hold it."""
        with self._lock:
            if task_id in self._quarantined:
                raise TaskQuarantined(self._quarantined[task_id])
            live = self._live.get(task_id)
            if live is None:
                if self.journal.task(task_id) is None:
                    raise TaskNotFound(task_id)
                live = self._live[task_id] = LiveTask(task_id)
            else:
                self._live.move_to_end(task_id)
        with live.lock:
            if live.task is None:
                try:
                    self._resume(live)
                    if self.watcher is not None:
                        assert live.task is not None and live.spec is not None
                        self.watcher.attach(task_id, live.task, live.spec.to_json())
                except CorruptRecord as e:
                    self._quarantine(task_id, str(e))
                    raise TaskQuarantined(self._quarantined[task_id]) from None
                except BaseException:
                    with self._lock:
                        if self._live.get(task_id) is live:
                            del self._live[task_id]
                    raise
        self._evict_idle(keep=task_id)
        return live

    def _quarantine(self, task_id: str, why: str) -> None:
        with self._lock:
            why = why.removeprefix(f"task {task_id}: ")
            self._quarantined[task_id] = f"task {task_id} is quarantined: {why}"
            self._live.pop(task_id, None)

    def list(self) -> list[dict]:
        out = []
        for rec in self.journal.tasks():
            d = rec.to_json()
            if rec.problem and rec.id not in self._quarantined:
                self._quarantine(rec.id, rec.problem)
            if rec.id in self._quarantined:
                d.update(quarantined=True, error=self._quarantined[rec.id], loaded=False)
                out.append(d)
                continue
            live = self.peek(rec.id)
            d["loaded"] = live is not None
            if live is not None:
                with live.lock:
                    if live.task is not None:
                        d["done"] = live.task.done()
            out.append(d)
        return out

    def _evict(self, live: LiveTask) -> None:
        live.evicted = True
        with self._lock:
            if self._live.get(live.id) is live:
                del self._live[live.id]

    def _evict_idle(self, keep: str | None = None) -> None:
        """Drop the least recently used tasks beyond ``max_live`` (those not in use right now)."""
        with self._lock:
            if len(self._live) <= self.max_live:
                return
            victims: list[str] = []
            for tid, live in self._live.items():
                if len(self._live) - len(victims) <= self.max_live:
                    break
                if tid == keep or live.task is None:
                    continue
                if live.lock.acquire(blocking=False):   # idle: nobody is operating on it
                    try:
                        live.evicted = True
                    finally:
                        live.lock.release()
                    victims.append(tid)
            for tid in victims:
                del self._live[tid]

    # ------------------------------------------------------------------ delete
    def delete(self, task_id: str) -> None:
        """Forget a task: its journal rows and its copy in memory (a quarantined task too)."""
        with self._lock:
            live = self._live.pop(task_id, None)
            quarantined = self._quarantined.pop(task_id, None)
        if live is not None:
            with live.lock:  # wait for an operation in progress
                live.evicted = True
        if self.watcher is not None:
            self.watcher.forget(task_id)
        if not self.journal.delete_task(task_id) and quarantined is None:
            raise TaskNotFound(task_id)

    # ------------------------------------------------------------------ create
    def create(self, request: dict) -> LiveTask:
        spec = TaskSpec.from_request(request, self.policy)
        try:
            kb, target, strategy = spec.load(self.policy, compile_tbox=self.templates is None)
            if spec.strategy:
                check_strategy(kb, spec.strategy)
            src, files = sources_digest(kb, self.policy)
            base_size = len(kb.store)
            args = _roundtrip(spec.to_json())
            key = template_key(spec.to_json(), src, files, engine_version())
            with self.templates.making(key) if self.templates is not None else contextlib.nullcontext():
                # one creation per key at a time: those that wait copy the template it leaves
                tpl = self.templates.get(key) if self.templates is not None else None
                copied = tpl.copy() if tpl is not None and len(tpl.base) == base_size else None
                if tpl is not None and copied is not None:
                    # the same spec and the same file bytes: the task planned then is the task planned now
                    task, base = copied, tpl.base
                    kb = task.kb
                    beliefs = BeliefDelta.of(kb, base, tpl.added, tpl.removed)
                    result, changes, digest = dict(tpl.result), [list(c) for c in tpl.changes], tpl.digest
                else:
                    base = frozenset(kb.store.match())
                    beliefs = BeliefDelta(kb, base)
                    v0 = kb.store.version
                    with kb.store.transaction() as ch:
                        task = AssemblyTask(kb, target, strategy=strategy, root=spec.root,
                                            max_retries=spec.max_retries)
                    beliefs.update(ch, v0)
                    result = {"root": kb.text(task.root), "target": kb.text(task.plan.target),
                              "complete": task.plan.complete, "steps": len(task.plan.steps)}
                    changes = [self._change(kb, c) for c in ch]
                    digest = beliefs.digest()
                    if self.templates is not None:
                        made = Template.of(key, task, base=base, added=dict(beliefs.added),
                                           removed=dict(beliefs.removed), result=dict(result),
                                           changes=[list(c) for c in changes], digest=digest, size=len(kb.store))
                        first = made.copy() if made is not None else None
                        if made is not None and first is not None:
                            # the planned task stays as it is (its TBox, shared by every copy, reads
                            # its store and terms); the caller gets a copy, like later creations
                            self.templates.put(made)
                            task, kb = first, first.kb
                            beliefs = BeliefDelta.of(kb, base, made.added, made.removed)
        except OwlAssemblyError:
            raise
        except (ValueError, TypeError, KeyError, AttributeError) as e:
            raise OperationError(f"cannot create the task ({type(e).__name__}: {e})") from e
        tid = uuid.uuid4().hex[:16]
        live = LiveTask(tid, spec=spec, created_at=now(), task=task, base=base, beliefs=beliefs)
        op = Operation(tid, 0, "create", args, result, changes, len(kb.store),
                       digest, len(task.timeline), live.created_at)
        self.journal.create_task(tid, spec.to_json(), src, base_size, engine_version(), op)
        live.seq, live.digest, live.size = 0, digest, len(kb.store)
        live.events = [event_json(i, e) for i, e in enumerate(task.timeline)]
        with self._lock:
            self._live[tid] = live
        if self.watcher is not None:
            self.watcher.attach(tid, task, spec.to_json())
        self._evict_idle(keep=tid)
        return live

    @staticmethod
    def _change(kb: KnowledgeBase, c) -> builtins.list[str]:
        return ["+" if c.op is Op.ASSERT else "-", *triple_text(kb, c.triple)]

    # ------------------------------------------------------------------ operate
    def perform(self, task_id: str, op: str, args: dict) -> dict:
        """Run an operation; journal it if it succeeded and changed something. Raises and changes
        nothing if the engine rejects it."""
        live = self.get(task_id)
        with live.lock:
            if live.evicted or live.task is None:  # dropped meanwhile: resume afresh
                return self.perform(task_id, op, args)
            task, kb = live.task, live.task.kb
            if op == "next_action" and live.pending is not None and live.pending["id"] not in task.reported:
                return dict(live.pending)  # the same open action again: nothing new is issued
            args = _roundtrip(args)
            snap = _snapshot(task)
            n_events = len(task.timeline)
            v0 = kb.store.version
            try:
                answer, result, ch = self._operate(live, op, args)
            except OwlAssemblyError:
                self._rejected(live, task, snap, v0)
                raise
            except (ValueError, TypeError, KeyError, AttributeError) as e:
                self._rejected(live, task, snap, v0)
                raise OperationError(f"{op} rejected ({type(e).__name__}: {e}); nothing was changed") from e
            except BaseException:
                self._rejected(live, task, snap, v0)
                raise
            if op == "next_action" and "id" not in result and not ch and len(task.timeline) == n_events:
                if self.logged_changes and live.beliefs is not None and live.beliefs.kb is kb:
                    live.beliefs.update(ch, v0)   # no change (an inner rollback may have moved the version)
                return answer  # nothing happened: nothing to journal
            if (not self.logged_changes or live.beliefs is None or live.beliefs.kb is not kb
                    or live.beliefs.base is not live.base):
                live.beliefs = BeliefDelta(kb, live.base)
            else:
                live.beliefs.update(ch, v0)
            size, digest = len(kb.store), live.beliefs.digest()
            rec = Operation(task_id, live.seq + 1, op, args, result, [self._change(kb, c) for c in ch],
                            size, digest, len(task.timeline), now())
            try:
                self.journal.append(rec)
            except BaseException as e:
                # memory is ahead of the journal: drop this copy; the next request resumes from the journal
                self._evict(live)
                if isinstance(e, JournalError):
                    raise
                raise JournalError(f"operation not recorded: {e}") from e
            live.seq, live.digest, live.size = rec.seq, digest, size
            live.events.extend(event_json(i, e) for i, e in enumerate(task.timeline[n_events:], n_events))
            live.pending = {**answer, "operation": rec.seq} if op == "next_action" and "id" in result else None
            if op in ("report", "perceive"):
                answer["changes"] = rec.changes
            answer["operation"] = rec.seq
            return answer

    def _rejected(self, live: LiveTask, task: AssemblyTask, snap: dict, v0: int) -> None:
        """An operation raised: its store transaction was rolled back; put the task's state back."""
        _restore(task, snap)
        if self.logged_changes and live.beliefs is not None and live.beliefs.kb is task.kb:
            live.beliefs.unchanged(v0)

    def _operate(self, live: LiveTask, op: str, args: dict) -> tuple[dict, dict, builtins.list]:
        """Run one operation in a store transaction: ``(answer, result, changes)``."""
        assert live.task is not None
        with live.task.kb.store.transaction() as ch:
            answer, result = apply_operation(live.task, op, args)
        return answer, result, ch

    def read(self, task_id: str, fn):
        """``fn(live)`` under the task's lock (for state, plan and queries)."""
        live = self.get(task_id)
        with live.lock:
            return fn(live)

    # ------------------------------------------------------------------ resume
    def _resume(self, live: LiveTask) -> None:
        rec = self.journal.task(live.id)
        if rec is None:
            raise TaskNotFound(live.id)
        if rec.problem:
            raise CorruptRecord(live.id, rec.problem)
        ops = self.journal.operations(live.id)
        tid = live.id
        if not ops or ops[0].op != "create" or ops[0].seq != 0:
            raise ResumeError(f"task {tid}: the journal has no create operation")
        for i, o in enumerate(ops):
            if o.seq != i:
                raise ResumeError(f"task {tid}: operation #{i} is missing from the journal")
        try:
            spec = TaskSpec.from_json(rec.spec)
        except (TypeError, ValueError, AttributeError) as e:
            raise CorruptRecord(tid, f"task {tid}: the journal's spec cannot be read ({e})") from None
        for o in ops:
            if not isinstance(o.args, dict) or not isinstance(o.result, dict):
                raise CorruptRecord(tid, f"task {tid}: operation #{o.seq} in the journal is not a JSON object")
        try:
            kb, target, strategy = spec.load(self.policy)
        except OwlAssemblyError as e:
            raise ResumeError(f"task {tid}: cannot reload its knowledge base: {e}") from e
        src, files = sources_digest(kb, self.policy)
        if src != rec.sources_digest:
            raise ResumeError(f"task {tid}: the ontology files changed since the task was created "
                              f"({', '.join(files)}); its beliefs cannot be restored")
        if len(kb.store) != rec.base_size:
            raise ResumeError(f"task {tid}: the reloaded knowledge base has {len(kb.store)} triples, "
                              f"{rec.base_size} at creation")
        base = frozenset(kb.store.match())
        beliefs = BeliefDelta(kb, base)
        try:
            v0 = kb.store.version
            with kb.store.transaction() as ch:
                task = AssemblyTask(kb, target, strategy=strategy, root=spec.root, max_retries=spec.max_retries)
            beliefs.update(ch, v0)
        except OwlAssemblyError as e:
            raise ResumeError(f"task {tid}: re-creating the task failed: {e}") from e
        self._check(tid, kb, beliefs, task, ops[0], {"root": kb.text(task.root), "target": kb.text(task.plan.target),
                                                     "complete": task.plan.complete, "steps": len(task.plan.steps)},
                    last=len(ops) == 1)
        pending = None
        for o in ops[1:]:
            try:
                v0 = kb.store.version
                with kb.store.transaction() as ch:
                    answer, result = apply_operation(task, o.op, o.args)
                beliefs.update(ch, v0)
            except Exception as e:
                raise ResumeError(f"task {tid}: operation #{o.seq} ({o.op}) failed on replay: {e}") from e
            self._check(tid, kb, beliefs, task, o, result, last=o is ops[-1])
            pending = {**answer, "operation": o.seq} if o.op == "next_action" and "id" in result else None
        live.pending = pending
        live.spec, live.created_at, live.task, live.base, live.beliefs = spec, rec.created_at, task, base, beliefs
        live.seq, live.digest, live.size = ops[-1].seq, ops[-1].digest, ops[-1].store_size
        live.events = [event_json(i, e) for i, e in enumerate(task.timeline)]
        live.resumed = True

    def _check(self, tid, kb, beliefs: BeliefDelta, task, o: Operation, result: dict, *, last: bool) -> None:
        where = f"task {tid}: replaying operation #{o.seq} ({o.op})"
        if _jsonable(result) != o.result:
            raise ResumeError(f"{where} gave {result}, the journal says {o.result}")
        if len(kb.store) != o.store_size:
            raise ResumeError(f"{where}: {len(kb.store)} triples, the journal says {o.store_size}")
        if len(task.timeline) != o.timeline_len:
            raise ResumeError(f"{where}: {len(task.timeline)} timeline entries, the journal says {o.timeline_len}")
        # each operation's digest from the kept delta; the last one from the store as well
        if ((last or self.verify_each) and beliefs.digest() != o.digest) or \
                (last and belief_digest(kb, beliefs.base) != o.digest):
            raise ResumeError(f"{where}: the belief digest differs from the journal's; the beliefs "
                              "cannot be restored")
