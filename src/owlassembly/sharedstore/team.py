"""Several executives, one cell: ``owlassembly simulate --agents N [--store URL]``.

Each agent is an executive (:class:`~owlassembly.loop.shared.SharedAssemblyTask`) on its own
thread, with its own replica of the cell (:class:`~owlassembly.sharedstore.replica.Replica`), its
own store connection and its own gripper frame. They share nothing but the store. The simulated
cell's clock advances in **action rounds** (one action per arm and round):

1. the world's perceptions that are due (seeded faults, as ``simulate --faults``) reach the
   first agent, which commits what it makes of them;
2. in agent order, each agent refreshes its replica if the store moved on, picks its next action
   among the assemblages nobody else claimed, and claims the assemblage and its parts (one
   transaction);
3. each agent executes its action in the simulated cell and reports the outcome (one
   transaction, releasing the claim) — a report computed on a replica that another agent's report
   made stale loses the version check, and the agent refreshes and reports again.

So an assemblage whose sub-assemblages are built in round r can be built in round r + 1 at the
earliest: the makespan (rounds with an action) is at least the sub-assemblage DAG's critical path
(the longest chain of assemblages to build), and equals it with enough arms and parts. Agents
take turns within a phase in a fixed order, so runs are reproducible.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from typing import Any

from ..errors import OwlAssemblyError
from ..loop.executive import ActionRequest, NoAction
from ..loop.failures import DetachAction
from ..loop.shared import SharedAssemblyTask
from ..loop.simulation import FaultSpec, SimulatedCell
from ..models.sources import NoTargetError
from ..terms import IRI
from .protocol import Endpoint
from .replica import Replica, StoreError


@dataclass
class Agent:
    name: str
    pool: ThreadPoolExecutor
    replica: Replica
    task: SharedAssemblyTask | None = None
    cell: SimulatedCell | None = None

    def call(self, fn: Callable[[], Any]) -> Any:
        """Run ``fn`` on this agent's thread (its replica and task live there)."""
        return self.pool.submit(fn).result()


class _Perceiving:
    """The first agent's task as the simulated cell sees it: perceptions are committed to the store."""

    def __init__(self, agent: Agent) -> None:
        self._agent = agent

    def __getattr__(self, name: str) -> Any:
        return getattr(self._agent.task, name)

    def perceive(self, event: dict):
        a = self._agent
        a.replica.sync()
        return a.replica.transact(lambda: a.task.perceive(event), task=a.task,  # type: ignore[union-attr]
                                  what=f"{a.name}: perceive {event.get('kind')}")


@dataclass
class TeamResult:
    finished: bool
    agents: list[str]
    rounds: int
    makespan: int
    critical_path: int
    records: list[dict] = field(default_factory=list)
    lines: list[str] = field(default_factory=list)
    account: str = ""
    stats: dict = field(default_factory=dict)
    version: int = 0
    root: str = ""
    target: str = ""
    failures: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        acts = [r for r in self.records if r["kind"] == "action"]
        per_agent = {a: sum(1 for r in acts if r["agent"] == a) for a in self.agents}
        return {"finished": self.finished, "agents": self.agents, "makespan": self.makespan,
                "critical_path": self.critical_path, "rounds": self.rounds, "actions": len(acts),
                "actions_by_agent": per_agent, "failures": self.failures, "root": self.root, "target": self.target,
                "store": {"version": self.version, "agents": self.stats}, "account": self.account,
                "timeline": self.records, "lines": self.lines}


def critical_path(task: SharedAssemblyTask, initially_established: set[int]) -> int:
    """The longest chain of assemblages of the task to build, each after its sub-assemblages."""
    m = task.model
    memo: dict[int, int] = {}

    def cp(a: int, depth: int = 0) -> int:
        if a in memo:
            return memo[a]
        if depth > 10_000:
            raise OwlAssemblyError("the sub-assemblage relation has a cycle")
        subs = m.subassemblages(a)
        below = max((cp(b, depth + 1) for b in subs), default=0)
        memo[a] = below + (0 if a in initially_established else 1)
        return memo[a]

    return max((cp(a) for a in task.scope), default=0)


def run_team(make_endpoint: Callable[[str], Endpoint], graph: str, *, agents: int = 2,
             faults: FaultSpec | None = None, seed: int = 0, max_actions: int = 200,
             target: str | None = None, strategy: str | None = None, max_retries: int | None = None,
             retry_budget: int | None = None, check_faults: Callable[[Any], None] | None = None) -> TeamResult:
    """Run ``agents`` executives on the cell in ``graph`` until the product is assembled (or
    nothing more can be done, or ``max_actions`` actions were executed)."""
    if agents < 1:
        raise StoreError("--agents must be at least 1")
    spec = faults or FaultSpec()
    lines: list[str] = []
    lock = threading.Lock()
    names = [f"agent-{i}" for i in range(1, agents + 1)]
    team: list[Agent] = []

    def note(name: str) -> Callable[[str, str], None]:
        def f(kind: str, text: str) -> None:
            if kind in ("outage", "resumed"):
                with lock:
                    lines.append(f"      {name}: {text}")
        return f

    try:
        for name in names:
            pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix=name)
            on_event = note(name)

            def opened(name=name, on_event=on_event) -> Replica:
                ep = make_endpoint(name)
                if hasattr(ep, "on_outage"):
                    ep.on_outage = lambda msg, _d: on_event("outage", msg)
                    ep.on_resume = lambda s: on_event("resumed", f"the store answers again (after {s:.1f} s)")  # type: ignore[attr-defined]
                r = Replica(ep, graph, agent=name, on_event=on_event)
                r.open()
                return r

            replica = pool.submit(opened).result()
            ag = Agent(name, pool, replica)
            team.append(ag)
            ag.task = ag.call(partial(_create, ag, target, strategy, max_retries, retry_budget))
            ag.replica.task = ag.task
        lead = team[0]
        if check_faults is not None:
            check_faults(lead.task)
        cell0 = lead.call(lambda: SimulatedCell(_Perceiving(lead), spec, seed))   # type: ignore[arg-type]
        lead.cell = cell0
        for ag in team[1:]:
            def cell(ag=ag) -> SimulatedCell:
                assert ag.task is not None
                c = SimulatedCell(ag.task, FaultSpec(), seed)
                c.faults, c.rng = spec, cell0.rng                 # one world
                return c
            ag.cell = ag.call(cell)
        assert lead.task is not None
        initially = {a for a in lead.task.scope if lead.task.model.established(a)}
        return _rounds(team, cell0, lines, max_actions, initially)
    finally:
        for ag in team:
            ag.pool.submit(ag.replica.endpoint.close).result()
            ag.pool.shutdown(wait=True)


def _create(ag: Agent, target: str | None, strategy: str | None, max_retries, retry_budget) -> SharedAssemblyTask:
    r = ag.replica
    kb = r.kb
    assert kb is not None and r.loaded is not None
    tgt = target or r.loaded.target
    if not tgt:
        raise NoTargetError("--target CLASS is required: the cell records no target (store load it with a product "
                            "or --target)")
    given = {x for x in (kb.terms.find(t) for t in r.base_subjects) if x is not None}
    kwargs: dict[str, Any] = {}
    if max_retries is not None:
        kwargs["max_retries"] = max_retries
    if retry_budget is not None:
        kwargs["retry_budget"] = retry_budget

    def create() -> SharedAssemblyTask:
        root = r.meta_text("taskRoot")
        return SharedAssemblyTask(kb, tgt, agent=ag.name, given=given, strategy=strategy or r.loaded.strategy,  # type: ignore[union-attr]
                                  root=root, **kwargs)

    return r.transact(create, what=f"{ag.name}: plan",
                      meta=lambda t: {"taskRoot": IRI(kb.text(t.root))})


def _synced_done(ag: Agent) -> bool:
    ag.replica.sync()
    assert ag.task is not None
    return ag.task.done()


def _claim(ag: Agent) -> ActionRequest | NoAction:
    task, r = ag.task, ag.replica
    assert task is not None
    r.sync()

    def op() -> ActionRequest | NoAction:
        na = task.next_action()
        if isinstance(na, ActionRequest):
            task.claim(na)
        return na

    return r.transact(op, task=task, what=f"{ag.name}: claim")


def _report(ag: Agent, req: ActionRequest, ok: bool, details: dict):
    task, r = ag.task, ag.replica
    assert task is not None

    def op():
        res = task.report(req.id, ok, details)
        task.release(req)
        return res

    return r.transact(op, task=task, what=f"{ag.name}: report {req.id}")


def _rounds(team: list[Agent], cell0: SimulatedCell, lines: list[str], max_actions: int,
            initially: set[int]) -> TeamResult:
    lead = team[0]
    records: list[dict] = []
    executed = rounds = makespan = 0
    last_reason = ""
    finished = False
    while executed < max_actions:
        cell0.executed = executed
        n_rec = len(cell0.records)
        lead.call(cell0._scheduled)
        for rec in cell0.records[n_rec:]:
            records.append({**rec, "round": rounds + 1, "agent": lead.name})
        lines.extend(cell0.lines)
        cell0.lines.clear()
        reqs: list[tuple[Agent, ActionRequest]] = []
        reasons = []
        for ag in team:
            na = ag.call(partial(_claim, ag))
            if isinstance(na, ActionRequest):
                reqs.append((ag, na))
            else:
                reasons.append((ag, na))
        if not reqs:
            done = all(ag.call(partial(_synced_done, ag)) for ag in team)
            if done:
                finished = True
                last_reason = next((na.reason for _ag, na in reasons if na.done), "assembled")
                break
            upcoming = cell0._upcoming()
            if upcoming and not any(ag.task.gave_up for ag in team):   # type: ignore[union-attr]
                lines.append(f"      waiting for perception ({reasons[0][1].reason.splitlines()[0]})")
                executed = max(executed, min(upcoming))
                continue
            last_reason = reasons[0][1].reason
            break
        rounds += 1
        makespan = rounds
        for ag, req in reqs:
            assert ag.cell is not None
            kb = ag.replica.kb
            assert kb is not None
            ok, details = ag.call(partial(ag.cell.execute, req))
            res = ag.call(partial(_report, ag, req, ok, details))
            outcome = "ok" if ok else details["reason"]
            act = req.action
            lines.append(f"{rounds:3d} {ag.name} {req.id} {act.summary(kb)}")
            lines.append(f"      {'ok' if ok else 'FAILED ' + details['reason']}: {res.message}")
            records.append({
                "kind": "action", "round": rounds, "agent": ag.name, "id": req.id,
                "type": "Detach" if isinstance(act, DetachAction) else "AssembleTwoParts",
                "assemblage": kb.text(act.assemblage), "part": kb.text(act.mobile),
                "takes": [kb.text(p) for p in ag.task.claimed_parts[req.id][0]],   # type: ignore[union-attr]
                "builds_on": [kb.text(p) for p in ag.task.claimed_parts[req.id][1]],   # type: ignore[union-attr]
                "designator": act.designator(kb), "outcome": outcome, "attempt": req.attempt,
                "retries": req.attempt - 1, "replanned": res.replanned, "message": res.message})
            executed += 1
        if any(ag.task.gave_up for ag in team):   # type: ignore[union-attr]
            last_reason = next(ag.task.gave_up for ag in team if ag.task.gave_up)   # type: ignore[union-attr]
            break
    else:
        last_reason = f"more than {max_actions} actions"
    for ag in team:
        ag.call(ag.replica.sync)
    task = lead.task
    assert task is not None
    finished = finished and all(ag.task.done() for ag in team)   # type: ignore[union-attr]
    lines.append(("done: " if finished else "stopped: ") + last_reason.splitlines()[0])
    failures: dict[str, int] = {}
    for ag in team:
        for k, v in ag.task.failure_kinds.items():   # type: ignore[union-attr]
            failures[k] = failures.get(k, 0) + v
    kb = lead.replica.kb
    assert kb is not None
    return TeamResult(finished, [ag.name for ag in team], rounds, makespan,
                      lead.call(lambda: critical_path(task, initially)), records, lines, task.account(),
                      {ag.name: ag.replica.stats.to_json() for ag in team}, lead.replica.version,
                      kb.text(task.root), kb.text(task.plan.target), dict(sorted(failures.items())))


__all__ = ["TeamResult", "critical_path", "run_team"]
