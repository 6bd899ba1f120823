"""Summarise the last mutmut run (``make mutate``): the mutation score per package and per file,
and the surviving mutants by name (``mutmut show NAME`` prints a mutant's diff).

Score = killed / checked, where a timeout counts as killed (the mutant made the tests hang) and
"no tests" as survived (no fast test reaches the mutated code). Mutants not checked yet (a run
that was stopped, or scoped with MUTANTS=...) are counted apart and not in the score.

Usage: python tools/mutation_report.py [--mutants DIR] [--survivors N]
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter, defaultdict
from pathlib import Path

KILLED = {"killed", "timeout", "caught by type check"}
SURVIVED = {"survived", "no tests", "suspicious", "segfault"}


def status(code) -> str:
    try:
        from mutmut.stats import status_by_exit_code
    except ImportError:  # the names mutmut 3 uses, for reading results without it installed
        table = {1: "killed", 3: "killed", 0: "survived", 5: "no tests", 33: "no tests", 34: "skipped",
                 36: "timeout", 37: "caught by type check", -24: "timeout", 24: "timeout", 152: "timeout",
                 255: "timeout", None: "not checked"}
        return table.get(code, "suspicious")
    return status_by_exit_code[code]


def package(rel: str) -> str:
    """``owlassembly/reasoning/core.py`` -> ``reasoning/``; a top-level module keeps its name."""
    parts = rel.split("/")[1:]
    return parts[0] + "/" if len(parts) > 1 else parts[0]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mutants", default="mutants", help="mutmut's working directory (default: mutants)")
    ap.add_argument("--survivors", type=int, default=200, help="list at most this many survivors")
    args = ap.parse_args(argv)
    root = Path(args.mutants) / "src"
    metas = sorted(root.rglob("*.py.meta"))
    if not metas:
        print(f"no mutmut results under {root}: run `make mutate` first", file=sys.stderr)
        return 1
    by_file: dict[str, Counter] = {}
    survivors: list[tuple[str, str]] = []
    for meta in metas:
        rel = meta.relative_to(root).as_posix()[: -len(".meta")]
        codes = json.loads(meta.read_text(encoding="utf-8")).get("exit_code_by_key", {})
        c = by_file.setdefault(rel, Counter())
        for name, code in sorted(codes.items()):
            st = status(code)
            c[st] += 1
            if st in SURVIVED:
                survivors.append((name, st))

    def line(label: str, c: Counter) -> str:
        k = sum(c[s] for s in KILLED)
        s = sum(c[s] for s in SURVIVED)
        n = sum(c.values())
        todo = n - k - s
        score = f"{100 * k / (k + s):5.1f} %" if k + s else "   -   "
        return f"{label:36} {score}  killed {k:5}  survived {s:4}  not checked {todo:5}  ({n} mutants)"

    packages: dict[str, Counter] = defaultdict(Counter)
    for rel, c in by_file.items():
        packages[package(rel)].update(c)
    total = Counter()
    for c in by_file.values():
        total.update(c)
    print("mutation score (killed / checked) by package")
    for name in sorted(packages):
        print("  " + line(name, packages[name]))
    print("  " + line("all", total))
    print("by file")
    for rel in sorted(by_file):
        if sum(by_file[rel].values()):
            print("  " + line(rel.removeprefix("owlassembly/"), by_file[rel]))
    print(f"surviving mutants ({len(survivors)}; `mutmut show NAME` prints one)")
    for name, st in survivors[: args.survivors]:
        print(f"  {name}" + (f"  [{st}]" if st != "survived" else ""))
    if len(survivors) > args.survivors:
        print(f"  ... and {len(survivors) - args.survivors} more")
    return 0


if __name__ == "__main__":
    sys.exit(main())
