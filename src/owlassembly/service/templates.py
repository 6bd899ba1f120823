"""Task templates: a task created once, kept as a frozen copy, so that a later creation of the same
task starts from a copy of its planned state instead of planning again (issue 17: service
throughput).

Planning is deterministic: the same knowledge base, target, root and strategy give the same plan,
the same timeline and the same changes to the beliefs. A template is keyed by
:func:`template_key`, a sha256 over everything a creation depends on: the task's spec (product or
files, package paths, catalog, target, strategy, root, retry limit), the engine version and the
*sources digest* — the bytes of every file the knowledge base was loaded from, as the load just
read them (so an edited file, or a new file that an import now resolves to, gives another key).
That is the criterion the journal already uses to resume a task by replay: when it holds, replaying
the creation gives this task. Each creation still loads the knowledge base (that is how the files
and their imports are found and read); a hit then skips planning, the action order and the belief
frames.

A template holds the task and its knowledge base pickled right after creation, before any
operation, plus what the creation journals (result, changes, digest, sizes). The compiled TBox is
not copied: it is derived from the ontology's axioms, which no task operation changes (operations
change individuals only), and every copy shares the template's (its caches are filled
deterministically; the few class expressions it compiles on demand are read from the store and
term table it was built on, which belong to the planned task the template was made of — that task
is never handed out or operated on: even the first creation gets a copy). Everything else — terms,
store, reasoner, planner, model, belief frames — is the copy's own. A task that cannot be copied
(an object that does not pickle) is simply not cached: it is created the normal way.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import pickle
import threading
from collections import OrderedDict
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..gcpolicy import fewer_collections
from ..tbox import TBox

if TYPE_CHECKING:
    from ..loop import AssemblyTask

#: templates kept per task manager (least recently used dropped first)
MAX_TEMPLATES = 8

def template_key(spec_json: dict, sources_digest: str, files: list[str], engine: str) -> str:
    """The digest of everything that determines a created task (see the module text)."""
    blob = json.dumps({"spec": spec_json, "sources": sources_digest, "files": list(files), "engine": engine,
                       "format": 1}, sort_keys=True).encode("utf-8")
    return hashlib.sha256(blob).hexdigest()


class _Pickler(pickle.Pickler):
    def __init__(self, f, tbox: TBox) -> None:
        super().__init__(f, protocol=pickle.HIGHEST_PROTOCOL)
        self.tbox = tbox

    def persistent_id(self, obj: Any) -> Any:
        return "tbox" if obj is self.tbox else None


class _Unpickler(pickle.Unpickler):
    def __init__(self, f, tbox: TBox) -> None:
        super().__init__(f)
        self.tbox = tbox

    def persistent_load(self, pid: Any) -> Any:
        if pid != "tbox":
            raise pickle.UnpicklingError(f"unknown persistent id {pid!r}")
        return self.tbox


@fewer_collections
def _load(blob: bytes, tbox: TBox) -> AssemblyTask:
    """Unpickle a task: some 40,000 objects (the plane), with the collector's thresholds raised as
    while planning (:mod:`owlassembly.gcpolicy`): otherwise the allocations trigger full
    collections, which walk every live task of the service."""
    return _Unpickler(io.BytesIO(blob), tbox).load()


@fewer_collections
def _dump(task: AssemblyTask, tbox: TBox) -> bytes:
    f = io.BytesIO()
    _Pickler(f, tbox).dump(task)
    return f.getvalue()


@dataclass
class Template:
    """A created task, frozen: :meth:`copy` gives a new, independent task in the same state."""

    key: str
    blob: bytes
    tbox: TBox
    #: what the creation journals, and the belief delta it leaves (see ``service.tasks``)
    base: frozenset
    added: dict
    removed: dict
    result: dict
    changes: list
    digest: str
    size: int

    @classmethod
    def of(cls, key: str, task: AssemblyTask, **kw) -> Template | None:
        """A template of ``task`` (just created: no operation run on it, no observer), or None if
        its objects cannot be copied."""
        tbox = task.kb.tbox
        try:
            blob = _dump(task, tbox)
        except (pickle.PicklingError, TypeError, AttributeError, RecursionError):
            return None
        return cls(key, blob, tbox, **kw)

    def copy(self) -> AssemblyTask | None:
        """A new task in the template's state, or None if it cannot be made (the caller plans)."""
        try:
            return _load(self.blob, self.tbox)
        except (pickle.UnpicklingError, RecursionError, MemoryError, AttributeError, TypeError, ValueError,
                EOFError):
            return None


class Templates:
    """The templates of one task manager, by key (thread-safe; at most ``max_entries``)."""

    def __init__(self, max_entries: int = MAX_TEMPLATES) -> None:
        self.max_entries = max_entries
        self._lock = threading.Lock()
        self._by_key: OrderedDict[str, Template] = OrderedDict()
        self._making: dict[str, list] = {}     # key -> [lock, waiters]
        self.hits = 0
        self.misses = 0

    def get(self, key: str) -> Template | None:
        with self._lock:
            tpl = self._by_key.get(key)
            if tpl is None:
                self.misses += 1
                return None
            self._by_key.move_to_end(key)
            self.hits += 1
            return tpl

    @contextlib.contextmanager
    def making(self, key: str) -> Iterator[None]:
        """Hold the key's creation lock: one task of a key is planned at a time, and creations
        that wait for it find its template."""
        with self._lock:
            slot = self._making.setdefault(key, [threading.Lock(), 0])
            slot[1] += 1
        try:
            with slot[0]:
                yield
        finally:
            with self._lock:
                slot[1] -= 1
                if not slot[1]:
                    del self._making[key]

    def put(self, tpl: Template) -> None:
        with self._lock:
            self._by_key[tpl.key] = tpl
            self._by_key.move_to_end(tpl.key)
            while len(self._by_key) > self.max_entries:
                self._by_key.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._by_key.clear()

    def __len__(self) -> int:
        return len(self._by_key)
