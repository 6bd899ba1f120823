"""``owlassembly serve --store URL``: the service's tasks as executives on a shared cell.

Every task is a :class:`~owlassembly.loop.shared.SharedAssemblyTask` (agent ``task-ID``) on its
own replica of the cell in the SPARQL store (:mod:`owlassembly.sharedstore`): creating it adopts
the cell's task (the first task plans it), every operation is committed to the store as one
version-checked SPARQL Update (a conflict refreshes the replica and runs the operation again), and
a ``next-action`` claims the action's assemblage and parts, which its report releases — so several
services, or several clients of one, drive one cell without taking the same part. The request's
``product`` or ``files`` are loaded into the cell only when the store has no such cell yet.

The SQLite journal still records every operation (for audit); the beliefs themselves are in the
store. Shared tasks are not evicted; one brought back after a restart of the service re-opens its
replica and continues from the beliefs in the store with a fresh executive, rather than replaying
the journal: an action that was open when the service stopped is forgotten (its claims released;
its report is refused with 409 and the client asks for the next action).
"""

from __future__ import annotations

import builtins
import uuid
from collections.abc import Callable

from ..loop.executive import ActionRequest
from ..loop.shared import SharedAssemblyTask
from ..models.sources import Loaded
from ..sharedstore.protocol import Endpoint
from ..sharedstore.replica import CellGraphs, GraphNotFoundError, Replica, store_load
from ..terms import IRI
from .journal import Operation, now
from .tasks import LiveTask, OperationError, TaskManager, TaskNotFound, TaskSpec, apply_operation, belief_digest
from .tasks import event_json as _event_json


class SharedTaskManager(TaskManager):
    """A :class:`~owlassembly.service.tasks.TaskManager` whose tasks live on a shared cell."""

    #: a replica refreshed from the store changes it outside the operation's transaction
    logged_changes = False

    def __init__(self, journal, *, make_endpoint: Callable[[str], Endpoint], graph: str, **kwargs) -> None:
        super().__init__(journal, **kwargs)
        self.make_endpoint = make_endpoint
        self.graph = graph
        self._replicas: dict[str, Replica] = {}

    def _open(self, tid: str, spec: TaskSpec, *, load_missing: bool) -> tuple[Replica, SharedAssemblyTask]:
        ep = self.make_endpoint(f"task-{tid}")
        r = Replica(ep, self.graph, agent=f"task-{tid}")
        try:
            r.remote_version()
        except GraphNotFoundError:
            if not load_missing or ep.get_graph(self.graph) is not None:
                raise
            kb, target, strategy = spec.load(self.policy)
            store_load(ep, Loaded(kb, target, strategy), CellGraphs.of(self.graph))
        loaded = r.open()
        kb = loaded.kb
        target = spec.target or loaded.target
        if not target:
            raise OperationError(f"the cell <{self.graph}> records no target: give 'target'")
        given = {x for x in (kb.terms.find(t) for t in r.base_subjects) if x is not None}

        def create() -> SharedAssemblyTask:
            t = SharedAssemblyTask(kb, target, agent=r.agent, given=given, strategy=spec.strategy or loaded.strategy,
                                   root=spec.root or r.meta_text("taskRoot"), max_retries=spec.max_retries)
            t.release()    # claims an earlier life of this task left (it was evicted or the service restarted)
            return t

        task = r.transact(create, what=f"task {tid}: create", meta=lambda t: {"taskRoot": IRI(kb.text(t.root))})
        r.task = task
        return r, task

    def create(self, request: dict) -> LiveTask:
        spec = TaskSpec.from_request(request, self.policy)
        tid = uuid.uuid4().hex[:16]
        r, task = self._open(tid, spec, load_missing=True)
        kb = task.kb
        base = frozenset(kb.store.match())
        live = LiveTask(tid, spec=spec, created_at=now(), task=task, base=base)
        result = {"root": kb.text(task.root), "target": kb.text(task.plan.target),
                  "complete": task.plan.complete, "steps": len(task.plan.steps), "store": self.graph}
        digest = belief_digest(kb, base)
        op = Operation(tid, 0, "create", spec.to_json(), result, [self._change(kb, c) for c in r.last_changes],
                       len(kb.store), digest, len(task.timeline), live.created_at)
        self.journal.create_task(tid, spec.to_json(), f"store:{self.graph}", len(kb.store), "shared", op)
        live.seq, live.digest, live.size = 0, digest, len(kb.store)
        live.events = [_event_json(i, e) for i, e in enumerate(task.timeline)]
        self._replicas[tid] = r
        with self._lock:
            self._live[tid] = live
        self._evict_idle(keep=tid)
        return live

    def _evict_idle(self, keep: str | None = None) -> None:
        """Shared tasks stay in memory (their open actions and claims are not in the journal's
        replay): ``--max-live-tasks`` does not apply to them."""
        return None

    def _operate(self, live: LiveTask, op: str, args: dict) -> tuple[dict, dict, builtins.list]:
        task = live.task
        assert isinstance(task, SharedAssemblyTask)
        r = self._replicas[live.id]
        r.sync()

        def run() -> tuple[dict, dict]:
            answer, result = apply_operation(task, op, args)
            if op == "next_action" and "id" in result:
                act = task.issued[result["id"]]
                task.claim(ActionRequest(result["id"], act, result["attempt"]))
            elif op == "report":
                task.release()
            return answer, result

        answer, result = r.transact(run, task=task, what=f"task {live.id}: {op}")
        return answer, result, r.last_changes

    def _resume(self, live: LiveTask) -> None:
        rec = self.journal.task(live.id)
        if rec is None:
            raise TaskNotFound(live.id)
        ops = self.journal.operations(live.id)
        spec = TaskSpec.from_json(rec.spec)
        old = self._replicas.pop(live.id, None)
        if old is not None:
            old.endpoint.close()
        r, task = self._open(live.id, spec, load_missing=False)
        self._replicas[live.id] = r
        live.pending = None
        live.spec, live.created_at, live.task, live.base = spec, rec.created_at, task, frozenset(task.kb.store.match())
        live.beliefs = None    # the digest's delta is computed from the reopened replica
        live.seq, live.digest, live.size = ops[-1].seq, ops[-1].digest, len(task.kb.store)
        live.events = [_event_json(i, e) for i, e in enumerate(task.timeline)]
        live.resumed = True


__all__ = ["SharedTaskManager"]
