"""Replanning latency of the perception–action loop (``owlassembly bench loop``).

On a bundled product, an :class:`~owlassembly.loop.AssemblyTask` runs its plan while perception
events arrive; each measured sample is one event followed by the next action, i.e. the time
from ``perceive(event)`` being called until ``next_action()`` has returned the action to execute
(or said why there is none) — what a robot waits for after it saw something change.

The events, in turn: two spare parts of the type the next action moves appear
(``part-appeared``, with affordances inferred from their class), a part moves (``pose-changed``;
the reference part of the next action), one spare vanishes again (``part-vanished``: a part the
plan does not use), and the part the next action moves vanishes (``used-part-vanished``: the
other spare takes its place, the plan is changed). The first three kinds leave a complete plan
as it is; the last one repairs it in place when the validator accepts the repair (the record's
``repaired``), and replans otherwise. After each round the current action is reported as done, so the
samples spread over the whole task (from the first action to the last); a finished task starts
again on a freshly loaded knowledge base (not timed).

Each sample records CPU (process) time and wall time; the summary gives medians and p95 per
event kind and over all.
"""

from __future__ import annotations

import statistics
import time

from ..loop import AssemblyTask
from ..loop.executive import ActionRequest
from ..models.sources import bundled_product, require_target


def _pct(xs: list[float], q: float) -> float | None:
    if not xs:
        return None
    xs = sorted(xs)
    i = min(len(xs) - 1, max(0, round(q * (len(xs) - 1))))
    return xs[i]


def _fresh_task(product: str):
    loaded = bundled_product(product)
    return AssemblyTask(loaded.kb, require_target(loaded), strategy=loaded.strategy)


def _spare_type(task) -> str | None:
    """The type of a part the current action moves (a spare of it is one the plan could use)."""
    req = task.next_action()
    mobile_type = getattr(req.action, "mobile_type", None) if isinstance(req, ActionRequest) else None
    if mobile_type is not None:
        return task.kb.text(mobile_type)
    return None


def run(product: str = "plane", samples: int = 300) -> list[dict]:
    """``samples`` timed events (about a third of each kind) on ``product``; one record each."""
    out: list[dict] = []
    task = _fresh_task(product)
    k = 0
    rnd = 0
    while len(out) < samples:
        req = task.next_action()
        if not isinstance(req, ActionRequest):
            task = _fresh_task(product)
            continue
        spare_type = _spare_type(task)
        reference = getattr(req.action, "reference", None)
        mover = task.kb.text(reference) if reference is not None else None
        k += 1
        spare = f"BenchSpare{k}"
        events: list[tuple[str, dict]] = []
        mobile = getattr(req.action, "mobile", None)
        if spare_type:
            events.append(("part-appeared", {"kind": "part-appeared", "part": spare, "type": spare_type}))
            events.append(("part-appeared", {"kind": "part-appeared", "part": spare + "b", "type": spare_type}))
        if mover:
            events.append(("pose-changed", {"kind": "pose-changed", "part": mover,
                                            "pose": {"translation": [0.01 * (rnd % 7), 0.0, 0.0]}}))
        if spare_type:
            ns = spare_type[:max(spare_type.rfind("#"), spare_type.rfind("/")) + 1]
            # a spare the plan does not use, then the part the next action moves (a spare takes
            # its place: the plan changes)
            events.append(("part-vanished", {"kind": "part-vanished", "part": ns + spare + "b"}))
            if mobile is not None:
                events.append(("used-part-vanished", {"kind": "part-vanished", "part": task.kb.text(mobile)}))
        for kind, ev in events:
            repairs = task.repairs
            c0, w0 = time.process_time(), time.perf_counter()
            res = task.perceive(ev)
            nxt = task.next_action()
            c1, w1 = time.process_time(), time.perf_counter()
            out.append({"bench": "loop", "product": product, "event": kind, "replanned": bool(res.replanned),
                        "repaired": task.repairs > repairs,
                        "cpu_s": c1 - c0, "wall_s": w1 - w0, "round": rnd,
                        "has_action": isinstance(nxt, ActionRequest)})
            if len(out) >= samples:
                break
        # the robot executes the action: the task moves on (not timed)
        req = task.next_action()
        if isinstance(req, ActionRequest):
            task.report(req.id, True)
        rnd += 1
    return out


def summarize(records: list[dict]) -> list[dict]:
    rows = []
    kinds = [*sorted({r["event"] for r in records}), "all"]
    for kind in kinds:
        rs = [r for r in records if kind == "all" or r["event"] == kind]
        if not rs:
            continue
        cpu = [r["cpu_s"] for r in rs]
        wall = [r["wall_s"] for r in rs]
        rows.append({"product": rs[0]["product"], "event": kind, "samples": len(rs),
                     "replanned": sum(r["replanned"] for r in rs),
                     "repaired": sum(r.get("repaired", False) for r in rs),
                     "cpu_median_ms": 1000 * statistics.median(cpu), "cpu_p95_ms": 1000 * (_pct(cpu, 0.95) or 0.0),
                     "wall_median_ms": 1000 * statistics.median(wall), "wall_p95_ms": 1000 * (_pct(wall, 0.95) or 0.0)})
    return rows


def table(rows: list[dict]) -> str:
    lines = ["| product | event | samples | replanned | of which repaired | CPU median ms | CPU p95 ms | "
             "wall median ms | wall p95 ms |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['product']} | {r['event']} | {r['samples']} | {r['replanned']} | {r.get('repaired', 0)} | "
                     f"{r['cpu_median_ms']:.2f} | "
                     f"{r['cpu_p95_ms']:.2f} | {r['wall_median_ms']:.2f} | {r['wall_p95_ms']:.2f} |")
    return "\n".join(lines)
