"""``owlassembly bench``: the paper's Figure 7 experiments (§7) and a closed-world baseline.

    owlassembly bench distractors --sizes 0,100,1000 --repeat 3 --seed 1 --model all --json d.json
    owlassembly bench goals --repeat 5 --json g.json
    owlassembly bench pddl --sizes 0,100,1000 --json p.json
    owlassembly bench plot d.json g.json p.json --out figure7.png
    owlassembly bench growth --shape wide,deep,mixed --sizes 10,100,1000 --json growth.json --plot growth.png
    owlassembly bench faults --product plane,car --slip 0.1,0.3,0.5 --seeds 100 --replace --json faults.json
    owlassembly bench loop --product plane --samples 300 --json loop.json
    owlassembly bench service --product plane --tasks 10 --duration 20 --json service.json

Progress goes to stderr, tables to stdout; ``--json`` writes one record per run.
"""

from __future__ import annotations

import argparse
import json
import sys

from ..bench import faults, growth, pddl
from ..bench import harness as H
from ..bench import loop as bench_loop
from ..bench import service as bench_service
from ..bench import sharedstore as bench_store
from ..bench.harness import MODELS, machine
from ..bench.plot import plot_figure7
from .common import EXIT_OK, Command

DEFAULT_SIZES = "0,100,1000,10000,38000,100000,500000"


def _sizes(text: str) -> list[int]:
    try:
        out = [int(x.replace("_", "")) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--sizes wants comma-separated integers, not {text!r}") from None
    if any(n < 0 for n in out):
        raise argparse.ArgumentTypeError("--sizes must not be negative")
    return out


def _probabilities(text: str) -> list[float]:
    try:
        out = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--slip wants comma-separated probabilities, not {text!r}") from None
    if not out or any(not 0 <= p <= 1 for p in out):
        raise argparse.ArgumentTypeError("--slip probabilities must be from 0 to 1")
    return out


def _models(text: str) -> list[str]:
    if text == "all":
        return list(MODELS)
    out = [m for m in text.split(",") if m]
    bad = [m for m in out if m not in MODELS]
    if bad:
        raise argparse.ArgumentTypeError(f"unknown model {bad[0]!r}; known: {', '.join(MODELS)}, all")
    return out


def _common(p: argparse.ArgumentParser, sizes: bool = True) -> None:
    if sizes:
        p.add_argument("--sizes", type=_sizes, default=_sizes(DEFAULT_SIZES), metavar="N,N,...",
                       help=f"numbers of distractor parts (default {DEFAULT_SIZES})")
        p.add_argument("--seed", type=int, default=1, help="seed of run 0 (run r uses seed + r)")
    p.add_argument("--repeat", type=int, default=3, help="runs per configuration")
    p.add_argument("--model", type=_models, default=["knowrob"], metavar="knowrob|plane|all",
                   help="the KnowRob airplane files, the bundled plane, or both (default knowrob)")
    p.add_argument("--knowrob", metavar="DIR", default=None,
                   help="KnowRob package root (default $OWLASSEMBLY_KNOWROB, else ../shared/knowrob)")
    p.add_argument("--json", metavar="FILE", help="write one JSON record per run to FILE")
    p.add_argument("--plot", metavar="FILE.png", help="draw both Figure 7 panels (needs the 'bench' extra)")
    p.add_argument("--with", dest="with_json", action="append", default=[], metavar="FILE",
                   help="records of earlier runs to draw beside these (repeatable)")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def _setup(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="bench_command", metavar="SUITE")
    d = sub.add_parser("distractors", help="Figure 7 left: plan time with n random extra parts")
    _common(d)
    d.add_argument("--in-process", action="store_true",
                   help="run everything in this process (faster; peak memory is then cumulative)")
    d.add_argument("--no-gc-freeze", action="store_true",
                   help="leave the cyclic garbage collector alone while adding distractors (no gc.freeze(); "
                        "measures what the collector costs)")
    g = sub.add_parser("goals", help="Figure 7 right: every goal class from the initial state")
    _common(g, sizes=False)
    g.add_argument("--goals", metavar="CLASS,...", default=None,
                   help="these goal classes instead of every concrete assemblage class")
    p = sub.add_parser("pddl", help="closed-world baseline: the plane as PDDL, solved by Fast Downward")
    _common(p)
    p.set_defaults(repeat=1)
    p.add_argument("--timeout", type=float, default=300.0, help="give up on a size after this many seconds")
    gr = sub.add_parser("growth", help="plan time against product size (wide, deep, mixed generated products)")
    gr.add_argument("--shape", default="wide,deep", metavar="wide|deep|mixed|wide-knowrob,...",
                    help="product shapes (comma-separated; default wide,deep; wide-knowrob is the wide product "
                         "in KnowRob's modelling next to the KnowRob plane world)")
    gr.add_argument("--sizes", type=_sizes, default=_sizes("10,20,50,100"), metavar="N,N,...",
                    help="product sizes N (default 10,20,50,100)")
    gr.add_argument("--repeat", type=int, default=1, help="runs per (shape, N)")
    gr.add_argument("--seed", type=int, default=1, help="seed of the mixed shape (run r uses seed + r)")
    gr.add_argument("--timeout", type=float, default=600.0, help="give up on one run after this many seconds")
    gr.add_argument("--json", metavar="FILE", help="write one JSON record per run to FILE")
    gr.add_argument("--plot", metavar="FILE.png", help="log-log plot of plan time against N (needs matplotlib)")
    gr.add_argument("--quiet", action="store_true", help="no progress output")
    fa = sub.add_parser("faults", help="the executive under faults: finish rate, actions and replans per slip "
                                       "probability; --replace: every part replaced at three points")
    fa.add_argument("--product", default="plane,car", metavar="plane|car,...",
                    help="bundled products (comma-separated; default plane,car)")
    fa.add_argument("--slip", type=_probabilities, default=_probabilities("0.1,0.3,0.5"), metavar="P,P,...",
                    help="grasp-slip probabilities (default 0.1,0.3,0.5)")
    fa.add_argument("--seeds", type=int, default=100, help="runs (seeds) per setting (default 100)")
    fa.add_argument("--seed", type=int, default=0, help="seed of run 0 (run r uses seed + r)")
    fa.add_argument("--max-retries", type=int, default=None, metavar="N", help="executive's per-action retry budget")
    fa.add_argument("--retry-budget", type=int, default=None, metavar="N", help="executive's per-task retry budget")
    fa.add_argument("--replace", action="store_true",
                    help="also replace every part (vanish, defective) at the start, middle and end of the run, "
                         "with one spare present")
    fa.add_argument("--json", metavar="FILE", help="write one JSON record per run to FILE")
    fa.add_argument("--quiet", action="store_true", help="no progress output")
    lo = sub.add_parser("loop", help="replanning latency: a perception event until the next action is known")
    lo.add_argument("--product", default="plane", metavar="plane|car,...", help="bundled products (default plane)")
    lo.add_argument("--samples", type=int, default=300, help="timed events per product (default 300)")
    lo.add_argument("--json", metavar="FILE", help="write one JSON record per event to FILE")
    sv = sub.add_parser("service", help="HTTP throughput: next-action + report cycles with concurrent tasks")
    sv.add_argument("--product", default="plane", metavar="plane|car", help="bundled product (default plane)")
    sv.add_argument("--tasks", type=int, default=10, help="concurrent tasks, one client each (default 10)")
    sv.add_argument("--duration", type=float, default=20.0, help="seconds measured (default 20)")
    sv.add_argument("--json", metavar="FILE", help="write the record to FILE")
    ss = sub.add_parser("store", help="the shared store: plan time on a replica, makespans, concurrent tasks")
    ss.add_argument("--url", default=None, help="an Oxigraph-style store (default: start `oxigraph serve` here)")
    ss.add_argument("--model", default="knowrob", help="what `plan` measures (default knowrob: BattatPlaneBody)")
    ss.add_argument("--repeat", type=int, default=5, help="runs of the plan measurement (default 5)")
    ss.add_argument("--tasks", type=int, default=10, help="concurrent tasks (default 10)")
    ss.add_argument("--json", metavar="FILE", help="write the record to FILE")
    pl = sub.add_parser("plot", help="draw Figure 7 from JSON records")
    pl.add_argument("files", nargs="+", metavar="FILE.json")
    pl.add_argument("--out", required=True, metavar="FILE.png")


def _write_json(path: str, records: list[dict], meta: dict) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        json.dump({"meta": meta, "records": records}, fh, indent=1)
        fh.write("\n")


def read_records(path: str) -> list[dict]:
    with open(path, encoding="utf-8") as fh:
        data = json.load(fh)
    return data["records"] if isinstance(data, dict) else data


def _meta(args) -> dict:
    import datetime

    return {"command": "owlassembly " + " ".join(sys.argv[1:]) if sys.argv and sys.argv[0].endswith("owlassembly")
            else None, "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
            "machine": machine()}


def _finish(args, records: list[dict]) -> int:
    if args.json:
        _write_json(args.json, records, _meta(args))
    if args.plot:
        extra = [r for f in args.with_json for r in read_records(f)]
        plot_figure7(records + extra, args.plot)
        print(f"plot written to {args.plot}", file=sys.stderr)
    return EXIT_OK


def _listed(text: str, known, what: str) -> list[str] | None:
    """The comma-separated names of ``text``; ``None`` (after an error message) when one is unknown."""
    names = [x for x in text.split(",") if x]
    bad = [x for x in names if x not in known]
    if bad:
        print(f"error: unknown {what} {bad[0]!r}; one of {', '.join(known)}", file=sys.stderr)
        return None
    return names


def _run(args: argparse.Namespace) -> int:
    """Benchmarks of the paper's Figure 7 (distractors, goals), a PDDL baseline and the plot."""
    cmd = args.bench_command
    if cmd is None:
        print("usage: owlassembly bench {distractors,goals,pddl,growth,faults,loop,service,plot} ... (see --help)",
              file=sys.stderr)
        return 2
    if cmd == "plot":
        plot_figure7([r for f in args.files for r in read_records(f)], args.out)
        print(f"plot written to {args.out}", file=sys.stderr)
        return EXIT_OK
    if cmd == "distractors":
        recs = H.distractor_suite(args.model, args.sizes, args.repeat, args.seed, args.knowrob,
                                  in_process=args.in_process, progress=not args.quiet,
                                  freeze_gc=not args.no_gc_freeze)
        print(H.distractor_table(H.summarize_distractors(recs)))
        return _finish(args, recs)
    if cmd == "goals":
        goals = [g for g in args.goals.split(",") if g] if args.goals else None
        recs = H.goal_suite(args.model, args.repeat, args.knowrob, goals, progress=not args.quiet)
        print(H.goal_table(H.summarize_goals(recs)))
        return _finish(args, recs)
    if cmd == "growth":
        shapes = _listed(args.shape, growth.SHAPES, "shape")
        if shapes is None:
            return 2
        recs = growth.growth_suite(shapes, args.sizes, args.repeat, args.seed, args.timeout, progress=not args.quiet)
        rows = growth.summarize(recs)
        print(growth.table(rows))
        if args.json:
            _write_json(args.json, recs, _meta(args))
        if args.plot:
            growth.plot(rows, args.plot)
            print(f"plot written to {args.plot}", file=sys.stderr)
        return EXIT_OK
    if cmd == "faults":
        products = _listed(args.product, faults.PRODUCTS, "product")
        if products is None:
            return 2
        if args.seeds < 1:
            print("error: --seeds must be at least 1", file=sys.stderr)
            return 2
        kw = {k: v for k, v in (("max_retries", args.max_retries), ("retry_budget", args.retry_budget))
              if v is not None}
        recs = faults.slip_suite(products, args.slip, args.seeds, args.seed, progress=not args.quiet, **kw)
        print(faults.slip_table(faults.summarize_slips(recs)))
        if args.replace:
            reps = faults.replace_suite(products, progress=not args.quiet)
            print()
            print(faults.replace_table(faults.summarize_replacements(reps)))
            recs = recs + reps
        if args.json:
            _write_json(args.json, recs, _meta(args))
        return EXIT_OK
    if cmd == "loop":
        recs = []
        for product in [x for x in args.product.split(",") if x]:
            recs += bench_loop.run(product, args.samples)
        rows = [r for p in dict.fromkeys(r["product"] for r in recs)
                for r in bench_loop.summarize([x for x in recs if x["product"] == p])]
        print(bench_loop.table(rows))
        if args.json:
            _write_json(args.json, recs, _meta(args))
        return EXIT_OK
    if cmd == "store":
        srec = bench_store.run(args.url, model=args.model, repeat=args.repeat, tasks=args.tasks)
        print(bench_store.table(srec))
        if args.json:
            _write_json(args.json, [srec], _meta(args))
        return EXIT_OK
    if cmd == "service":
        rec = bench_service.run(args.product, args.tasks, args.duration)
        print(bench_service.table(rec))
        if args.json:
            _write_json(args.json, [rec], _meta(args))
        return EXIT_OK
    if cmd == "pddl":
        recs = pddl.pddl_suite(args.model, args.sizes, args.repeat, args.seed, args.knowrob,
                               timeout=args.timeout, progress=not args.quiet)
        print(pddl.pddl_table(recs))
        return _finish(args, recs)
    return 2  # pragma: no cover - argparse restricts the choices

COMMANDS = [Command("bench", _setup, _run)]
