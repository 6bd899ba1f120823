"""Micro-benchmark of the §4 reasoning calls on the KnowRob airplane (not a test).

    python benchmarks/bench_reasoning.py [--repeat N]

Reports the median cost of cold and warm ρ (range_on_class), ≫ (specializable) and
satisfied-up-to calls, and of whole plans (BattatPlaneBody) with a fresh knowledge base per run.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

from owlassembly.assembly.planning import plan
from owlassembly.classexpr import Named
from owlassembly.kb import KnowledgeBase
from owlassembly.reasoning import Reasoner

ROOT = Path(os.environ.get("OWLASSEMBLY_KNOWROB", Path(__file__).resolve().parents[2] / "shared" / "knowrob"))
AIRPLANE = ROOT / "knowrob_assembly/owl/battat_airplane_test.owl"


def _median_us(fn, n: int) -> float:
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts) * 1e6


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--json", metavar="FILE")
    a = ap.parse_args(argv)
    rows = {}
    kb = KnowledgeBase.from_files([AIRPLANE], [ROOT])
    r = Reasoner(kb)
    fw = Named(kb.iri("bt:FrontWingsScrewedOnBody"))
    needs = kb.iri("ka:needsAffordance")
    rows["range_cold_us"] = _median_us(lambda: Reasoner(kb).range_on_class(fw, needs), a.repeat)
    rows["range_warm_us"] = _median_us(lambda: r.range_on_class(fw, needs), 1000)
    p = plan(kb, "bt:BattatPlaneBodyWithoutWindow")
    root = p.root
    res = Named(kb.iri("bt:BattatPlaneBodyWithoutWindow"))
    goal_restr = [x for x in kb.tbox.restrictions(res)]
    rr = Reasoner(kb)
    rows["up_to_cold_us"] = _median_us(lambda: [Reasoner(kb).up_to(root, x) for x in goal_restr[:1]], a.repeat)
    rr.up_to(root, goal_restr[0])
    rows["up_to_warm_us"] = _median_us(lambda: rr.up_to(root, goal_restr[0]), 1000)
    aff = kb.iri("sim:PlaneBodyThreadWing_1")
    dom = goal_restr[0]
    rows["specializable_warm_us"] = _median_us(lambda: rr.specializable(aff, dom), 1000)
    times, steps = [], 0
    for _ in range(a.repeat):
        k = KnowledgeBase.from_files([AIRPLANE], [ROOT])
        _ = k.tbox
        t = time.perf_counter()
        pp = plan(k, "bt:BattatPlaneBody")
        times.append(time.perf_counter() - t)
        steps = len(pp.steps)
        trans = pp.transactions
    rows["plan_BattatPlaneBody_median_s"] = statistics.median(times)
    rows["plan_steps"] = steps
    rows["plan_transactions"] = trans
    rows["ms_per_step"] = rows["plan_BattatPlaneBody_median_s"] * 1000 / steps
    rows["ms_per_transaction"] = rows["plan_BattatPlaneBody_median_s"] * 1000 / trans
    rows["speedup_vs_original_1.311s"] = 1.311 / rows["plan_BattatPlaneBody_median_s"]
    for k_, v in rows.items():
        print(f"{k_:32s} {v:10.3f}" if isinstance(v, float) else f"{k_:32s} {v:10d}")
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
