"""Load benchmark (not a test): the battat airplane closure, TBox compilation, indexed lookups, and
the SOMA/DUL closure in OWL functional syntax (KnowRob 2).

    python benchmarks/bench_load.py [--repeat N] [--lookups N] [--json FILE] [--knowrob DIR] [--soma DIR]

Reports the median wall and CPU time of loading battat_airplane_test.owl with its import closure
and of compiling its TBox (over --repeat runs), then the rate of indexed (s, p) -> objects lookups
over the store (target: at least 1M lookups/s); then the median CPU time of loading SOMA-ALL.owl
(12 files, py-horned-owl, the extra ``owl2``) without the closure cache and from it (target: at
most 1 s). Loads of the airplane run with the cache as configured (``OWLASSEMBLY_CACHE``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO_ROOT / "src"))

from owlassembly.kb import KnowledgeBase
from owlassembly.tbox import TBox

AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"
LOOKUP_TARGET = 1_000_000


def knowrob_dir(arg: str | None) -> Path:
    if arg:
        return Path(arg)
    env = os.environ.get("OWLASSEMBLY_KNOWROB")
    return Path(env) if env else (REPO_ROOT.parent / "shared" / "knowrob").resolve()


def bench_load(root: Path, repeat: int) -> tuple[list[float], list[float], list[float], KnowledgeBase]:
    loads, cpu, compiles = [], [], []
    kb = None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        kb = KnowledgeBase.from_files([root / AIRPLANE], [str(root)])
        t1, c1 = time.perf_counter(), time.process_time()
        TBox(kb.terms, kb.store)
        t2 = time.perf_counter()
        loads.append(t1 - t0)
        cpu.append(c1 - c0)
        compiles.append(t2 - t1)
    assert kb is not None
    return loads, cpu, compiles, kb


SOMA_TARGET_S = 1.0


def bench_soma(soma: Path, repeat: int) -> dict:
    """CPU seconds of loading the SOMA-ALL closure (TBox compiled too): without the closure cache
    and from a warm one (a private temporary cache directory)."""
    import tempfile

    out: dict = {}
    saved = {k: os.environ.get(k) for k in ("OWLASSEMBLY_CACHE", "OWLASSEMBLY_CACHE_DIR")}
    try:
        with tempfile.TemporaryDirectory() as d:
            for label, env in (("uncached", {"OWLASSEMBLY_CACHE": "0"}),
                               ("cached", {"OWLASSEMBLY_CACHE": "1", "OWLASSEMBLY_CACHE_DIR": d})):
                os.environ.update(env)
                KnowledgeBase.from_files([soma / "SOMA-ALL.owl"])   # warm-up (and fills the cache)
                times, kb = [], None
                for _ in range(repeat):
                    c0 = time.process_time()
                    kb = KnowledgeBase.from_files([soma / "SOMA-ALL.owl"])
                    _ = kb.tbox
                    times.append(time.process_time() - c0)
                assert kb is not None
                s = kb.summary()
                out[label] = {"cpu_median_s": statistics.median(times), "cpu_min_s": min(times)}
                out["closure"] = {"files": s.files, "triples": s.triples, "classes": s.classes,
                                  "properties": s.properties}
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    out["target_s"] = SOMA_TARGET_S
    out["target_met"] = out["uncached"]["cpu_median_s"] <= SOMA_TARGET_S
    return out


def bench_lookups(kb: KnowledgeBase, n_lookups: int) -> tuple[float, int, int]:
    """Lookups/s of store.objects(s, p) over every distinct (s, p) pair, cycled to n_lookups."""
    pairs = list(dict.fromkeys((s, p) for s, p, _ in kb.store.match()))
    work = (pairs * (n_lookups // len(pairs) + 1))[:n_lookups]
    objects = kb.store.objects
    found = 0
    best = float("inf")
    for _ in range(3):  # best of three passes
        t0 = time.perf_counter()
        for s, p in work:
            objects(s, p)
        best = min(best, time.perf_counter() - t0)
    for s, p in pairs:  # every pair must hit (sanity check, not timed)
        found += bool(objects(s, p))
    return n_lookups / best, len(pairs), found


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="load runs (median is reported; default 5)")
    ap.add_argument("--lookups", type=int, default=2_000_000, help="(s, p) lookups per timed pass")
    ap.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    ap.add_argument("--knowrob", metavar="DIR", help="KnowRob fixtures (default: $OWLASSEMBLY_KNOWROB "
                                                     "or ../shared/knowrob next to the repository)")
    ap.add_argument("--soma", metavar="DIR", help="the SOMA owl/ folder (default: ../shared/soma/owl next to "
                                                  "the repository; skipped when missing or without the extra owl2)")
    args = ap.parse_args(argv)
    if args.repeat < 1 or args.lookups < 1:
        ap.error("--repeat and --lookups must be positive")
    root = knowrob_dir(args.knowrob)
    if not (root / AIRPLANE).is_file():
        print(f"error: KnowRob fixtures not found at {root} (set OWLASSEMBLY_KNOWROB or --knowrob)", file=sys.stderr)
        return 1

    loads, cpu, compiles, kb = bench_load(root, args.repeat)
    rate, n_pairs, found = bench_lookups(kb, args.lookups)
    s = kb.summary()
    result = {
        "ontology": AIRPLANE,
        "files": s.files, "triples": s.triples, "classes": s.classes, "properties": s.properties,
        "repeat": args.repeat,
        "load_median_s": statistics.median(loads), "load_min_s": min(loads),
        "load_cpu_median_s": statistics.median(cpu),
        "tbox_median_s": statistics.median(compiles), "tbox_min_s": min(compiles),
        "lookup_pairs": n_pairs, "lookups": args.lookups, "lookups_per_s": rate,
        "lookup_target_per_s": LOOKUP_TARGET, "lookup_target_met": rate >= LOOKUP_TARGET,
        "python": platform.python_version(), "machine": platform.machine(),
    }
    assert found == n_pairs, "an (s, p) pair taken from the store has no objects"

    rows = [
        ("closure", f"{s.files} files, {s.triples} triples, {s.classes} classes, {s.properties} properties"),
        (f"load (median of {args.repeat})", f"{result['load_median_s'] * 1000:8.1f} ms"
                                            f"   (min {result['load_min_s'] * 1000:.1f} ms)"),
        (f"load CPU (median of {args.repeat})", f"{result['load_cpu_median_s'] * 1000:8.1f} ms"),
        (f"TBox compile (median of {args.repeat})", f"{result['tbox_median_s'] * 1000:8.1f} ms"
                                                    f"   (min {result['tbox_min_s'] * 1000:.1f} ms)"),
        ("(s, p) -> objects lookups", f"{rate / 1e6:8.2f} M/s  over {n_pairs} pairs  "
                                      f"(target >= {LOOKUP_TARGET / 1e6:.0f} M/s: "
                                      f"{'met' if result['lookup_target_met'] else 'NOT met'})"),
    ]
    soma = Path(args.soma) if args.soma else (REPO_ROOT.parent / "shared" / "soma" / "owl").resolve()
    try:
        import pyhornedowl  # noqa: F401  (the extra owl2)
        have_owl2 = True
    except ImportError:
        have_owl2 = False
    if (soma / "SOMA-ALL.owl").is_file() and have_owl2:
        sr = result["soma"] = bench_soma(soma, args.repeat)
        c = sr["closure"]
        rows += [
            ("SOMA-ALL closure", f"{c['files']} files, {c['triples']} triples, {c['classes']} classes, "
                                 f"{c['properties']} properties (OWL functional syntax)"),
            (f"SOMA load CPU, no cache (median of {args.repeat})",
             f"{sr['uncached']['cpu_median_s'] * 1000:8.1f} ms   (target <= {SOMA_TARGET_S:g} s: "
             f"{'met' if sr['target_met'] else 'NOT met'})"),
            (f"SOMA load CPU, from the cache (median of {args.repeat})", f"{sr['cached']['cpu_median_s'] * 1000:8.1f} ms"),
        ]
    else:
        rows.append(("SOMA-ALL closure", f"skipped ({'no ' + str(soma) if have_owl2 else 'extra owl2 not installed'})"))
    width = max(len(k) for k, _ in rows)
    print(f"owlassembly load benchmark  (Python {result['python']}, {result['machine']})")
    print("-" * (width + 50))
    for k, v in rows:
        print(f"{k:<{width}}  {v}")
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
