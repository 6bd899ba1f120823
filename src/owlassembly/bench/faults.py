"""Robustness benchmark (issue 12): the executive in the simulated cell under faults.

``slip_suite`` runs every (product, slip probability, seed) and records whether the run finished,
how many actions it took and how often the executive replanned; ``replace_suite`` replaces every
part of a product (it vanishes, or is found defective and taken out again) at three points of the
run (start, middle, late) with one spare of its type present, and checks the finished product with
the independent validator (:mod:`owlassembly.validator`) and that the old part is no longer in it.
"""

from __future__ import annotations

import statistics
import sys
import time
from typing import TYPE_CHECKING

from ..classexpr import Named
from ..loop import AssemblyTask, simulate
from ..models import PRODUCTS as _BUNDLED
from ..models.sources import load_source, require_target
from ..validator import validate_plan

if TYPE_CHECKING:
    from ..loop import AssemblyTask

PRODUCTS = tuple(_BUNDLED)
POINTS = ("start", "middle", "late")
REPLACE_KINDS = ("vanish", "defective")


def _task(product: str, **kw) -> AssemblyTask:
    loaded = load_source(product=product)
    return AssemblyTask(loaded.kb, require_target(loaded), strategy=loaded.strategy, **kw)


def run_one(product: str, faults: str, seed: int, max_actions: int = 400, **kw) -> tuple[dict, AssemblyTask]:
    t = _task(product, **kw)
    cells: list = []
    t0 = time.perf_counter()
    ok, _lines = simulate(t, faults, seed=seed, max_actions=max_actions, cell_out=cells)
    s = cells[0].summary(ok)
    rec = {"product": product, "faults": faults, "seed": seed, "finished": ok, "actions": s["actions"],
           "detach_actions": s["detach_actions"], "failed_attempts": s["failed_attempts"], "replans": s["replans"],
           "failures": s["failures"], "gave_up": s["gave_up"], "seconds": round(time.perf_counter() - t0, 3)}
    if not ok:
        rec["account"] = s["account"].splitlines()[0]
    return rec, t


def slip_suite(products, slips, seeds: int, seed0: int = 0, progress: bool = True, **kw) -> list[dict]:
    out = []
    for product in products:
        for p in slips:
            for i in range(seeds):
                rec, _t = run_one(product, f"slip={p}", seed0 + i, **kw)
                rec["slip"] = p
                out.append(rec)
            if progress:
                done = [r for r in out if r["product"] == product and r["slip"] == p]
                print(f"  {product} slip {p}: {sum(r['finished'] for r in done)}/{len(done)} finished",
                      file=sys.stderr)
    return out


def summarize_slips(records: list[dict]) -> list[dict]:
    rows: dict[tuple, list[dict]] = {}
    for r in records:
        rows.setdefault((r["product"], r["slip"]), []).append(r)
    out = []
    for (product, slip), rs in rows.items():
        out.append({"product": product, "slip": slip, "runs": len(rs), "finished": sum(r["finished"] for r in rs),
                    "finish_rate": sum(r["finished"] for r in rs) / len(rs),
                    "mean_actions": statistics.mean(r["actions"] for r in rs),
                    "mean_replans": statistics.mean(r["replans"] for r in rs),
                    "mean_failed_attempts": statistics.mean(r["failed_attempts"] for r in rs),
                    "unfinished": sorted({r.get("account", "") for r in rs if not r["finished"]})})
    return out


def slip_table(rows: list[dict]) -> str:
    lines = ["| product | slip | runs | finished | finish rate | mean actions | mean replans | mean failed attempts |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['product']} | {r['slip']} | {r['runs']} | {r['finished']} | {100 * r['finish_rate']:.1f} % "
                     f"| {r['mean_actions']:.1f} | {r['mean_replans']:.2f} | {r['mean_failed_attempts']:.1f} |")
    for r in rows:
        for acc in r["unfinished"]:
            lines.append(f"  unfinished ({r['product']}, slip {r['slip']}): {acc}")
    return "\n".join(lines)


def product_parts(product: str) -> tuple[list[tuple[str, str]], int]:
    """The movable parts the plan of a fault-free run uses, with their most specific class, and
    the number of actions of that run."""
    t = _task(product)
    m, kb = t.model, t.kb
    parts: dict[int, None] = {}
    for a in t.scope:
        for p in m.parts(a):
            if not m.is_fixed_part(p):
                parts[p] = None
    out = []
    for p in parts:
        ts = [x for x in m.r.most_specific_types(p) if type(x) is Named]
        out.append((kb.name(p), kb.text(ts[0].id)))
    return out, len(t.order)


def replace_suite(products, kinds=REPLACE_KINDS, progress: bool = True) -> list[dict]:
    out = []
    for product in products:
        parts, n = product_parts(product)
        at = {"start": 0, "middle": n // 2, "late": max(0, n - 2)}
        for kind in kinds:
            for name, cls in parts:
                for point in POINTS:
                    faults = f"spare={cls},{kind}={name}@{at[point]}"
                    rec, t = run_one(product, faults, 0)
                    kb = t.kb
                    used = {kb.name(p) for a in t.scope for p in t.model.parts(a)}
                    rep = validate_plan(kb, {"target": kb.text(t.plan.target), "root": kb.text(t.root),
                                             "complete": True, "steps": []}) if rec["finished"] else None
                    rec.update(kind=kind, part=name, point=point, at=at[point],
                               valid=bool(rep is not None and not rep.violations), old_part_used=name in used)
                    out.append(rec)
            if progress:
                done = [r for r in out if r["product"] == product and r["kind"] == kind]
                print(f"  {product} {kind}: {sum(_replaced(r) for r in done)}/{len(done)} replaced", file=sys.stderr)
    return out


def _replaced(r: dict) -> bool:
    return r["finished"] and r["valid"] and not r["old_part_used"]


def summarize_replacements(records: list[dict]) -> list[dict]:
    rows: dict[tuple, list[dict]] = {}
    for r in records:
        rows.setdefault((r["product"], r["kind"], r["point"]), []).append(r)
    return [{"product": p, "kind": k, "point": pt, "runs": len(rs), "replaced": sum(_replaced(r) for r in rs),
             "mean_actions": statistics.mean(r["actions"] for r in rs),
             "mean_detach_actions": statistics.mean(r["detach_actions"] for r in rs),
             "failed": [r["part"] for r in rs if not _replaced(r)]}
            for (p, k, pt), rs in rows.items()]


def replace_table(rows: list[dict]) -> str:
    lines = ["| product | replacement | point | parts | replaced | mean actions | mean detach actions |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['product']} | {r['kind']} | {r['point']} | {r['runs']} | {r['replaced']}/{r['runs']} "
                     f"| {r['mean_actions']:.1f} | {r['mean_detach_actions']:.1f} |")
    for r in rows:
        if r["failed"]:
            lines.append(f"  not replaced ({r['product']}, {r['kind']}, {r['point']}): {', '.join(r['failed'])}")
    return "\n".join(lines)
