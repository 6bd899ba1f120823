"""The service's cost of one robot cycle, in process (not a test): CPU time of
``TaskManager.perform(next_action)``, ``perform(report)`` and ``create`` on a bundled product, with
the real SQLite journal (WAL, synchronous=FULL) in a temporary directory, one client.

    python benchmarks/bench_cycle.py [--product plane] [--tasks N] [--json FILE]

Runs ``--tasks`` tasks to completion (next-action + successful report until done) and reports
the median and mean CPU milliseconds of each kind of operation, and the CPU of a whole cycle
with the creation of its task spread over the task's cycles (what ``owlassembly bench service``
pays per cycle, without HTTP). ``OWLASSEMBLY_SRC=/path/to/src`` measures another checkout
(for an A/B comparison).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, os.environ.get("OWLASSEMBLY_SRC") or str(REPO_ROOT / "src"))

from owlassembly.service.journal import Journal
from owlassembly.service.tasks import TaskManager


def run(product: str, tasks: int) -> dict:
    tm = TaskManager(Journal(os.path.join(tempfile.mkdtemp(prefix="owlassembly-bench-cycle-"), "j.db")))
    times: dict[str, list[float]] = {"create": [], "next_action": [], "report": []}
    cycles = 0
    for i in range(tasks + 1):   # the first task warms up (imports, caches) and is not counted
        c0 = time.process_time()
        live = tm.create({"product": product})
        got: dict[str, list[float]] = {"create": [time.process_time() - c0], "next_action": [], "report": []}
        while True:
            c0 = time.process_time()
            a = tm.perform(live.id, "next_action", {})
            got["next_action"].append(time.process_time() - c0)
            if "id" not in a:
                break
            c0 = time.process_time()
            tm.perform(live.id, "report", {"action_id": a["id"], "success": True})
            got["report"].append(time.process_time() - c0)
        if i == 0:
            continue
        for k, v in got.items():
            times[k].extend(v)
        cycles += len(got["report"])
    total = sum(sum(v) for v in times.values())
    out = {"bench": "cycle", "product": product, "tasks": tasks, "cycles": cycles,
           "cpu_ms_per_cycle": 1000 * total / cycles}
    for k in ("create", "next_action", "report"):
        out[f"{k}_median_ms"] = 1000 * statistics.median(times[k])
        out[f"{k}_mean_ms"] = 1000 * statistics.fmean(times[k])
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--product", default="plane")
    ap.add_argument("--tasks", type=int, default=3)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    rec = run(args.product, args.tasks)
    print("| product | tasks | cycles | create ms | next-action ms | report ms | CPU ms/cycle (creation spread) |")
    print("|---|---|---|---|---|---|---|")
    print(f"| {rec['product']} | {rec['tasks']} | {rec['cycles']} | {rec['create_median_ms']:.1f} | "
          f"{rec['next_action_median_ms']:.2f} | {rec['report_median_ms']:.2f} | {rec['cpu_ms_per_cycle']:.1f} |")
    if args.json:
        Path(args.json).write_text(json.dumps(rec, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
