"""``owlassembly plan``: plan a target class and print the steps and the verdict (a stable
contract: other tools drive it through ``--format json``)."""

from __future__ import annotations

import argparse
import json
import sys
import time

from ..assembly.actions import designators_json, designators_text
from ..assembly.export import write_result
from ..assembly.planning import plan
from ..models.sources import require_target
from ..validator import validate_final
from .common import Command, add_source_args, load_from_args
from .storeopts import add_store_args, planning_source

EXIT_UNREACHABLE = 3
#: the planner called the plan complete, the independent validator rejected it (a bug)
EXIT_INVALID = 4


def _setup_plan(parser: argparse.ArgumentParser) -> None:
    add_source_args(parser)
    parser.add_argument("--root", metavar="INDIVIDUAL", help="start from this existing (partial) assemblage")
    parser.add_argument("--export-result", metavar="OUT.ttl", default=None,
                        help="also write the final belief state (parts, connections, assemblages) and the "
                             "planned actions as Turtle, in the project's vocabulary with the alignment to "
                             "SOMA/DUL (KnowRob 2; load it next to SOMA to query it with SOMA's terms)")
    parser.add_argument("--steps", "-v", action="store_true", dest="steps",
                        help="text output: also print the agenda trace (every step with the triples it "
                             "asserted and retracted)")
    add_store_args(parser)


def _run_plan(args: argparse.Namespace) -> int:
    """Plan a target assemblage class: steps in the paper's notation, then the verdict."""

    t0 = time.perf_counter()
    loaded, run_plan, store_info = planning_source(args, load_from_args, plan)
    kb = loaded.kb
    load_s = time.perf_counter() - t0
    # what `owlassembly load` reports as warnings, here too, and before a missing target (an
    # unresolved import may be why the target is not recorded)
    for r in kb.reports:
        for w in r.warnings:
            if not w.startswith("unresolved import"):   # printed below, with what to do
                print(w if ": warning: " in w else f"warning: {w}", file=sys.stderr)
        for iri, importer in r.unresolved_imports:
            print(f"warning: {importer}: owl:imports {iri} is not resolved (add --package-path DIR or "
                  "--catalog FILE; `owlassembly load` lists what was loaded)", file=sys.stderr)
    target, strategy = require_target(loaded), loaded.strategy
    result = run_plan(kb, target, root=args.root, strategy=strategy, max_steps=args.max_steps)
    result.timing["load_s"] = load_s
    data = result.to_json()
    data["actions"] = designators_json(result)
    if store_info is not None:
        data["store"] = store_info()
    report = None
    if result.complete:
        # the verdict "complete" must be certified by the independent validator
        t1 = time.perf_counter()
        report = validate_final(result.kb, data)
        data["validation"] = report.to_json()
        data["timing"]["validate_s"] = time.perf_counter() - t1
    if args.export_result:
        n = write_result(result, args.export_result)
        print(f"wrote the result ({n} triples) to {args.export_result}", file=sys.stderr)
    if args.format == "json":
        json.dump(data, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        kb_ = result.kb
        print(f"target {kb_.name(result.target)}, root {kb_.name(result.root)}, strategy {result.strategy}")
        if args.steps:
            for line in result.lines():
                print(line)
        acts = designators_text(result)
        if acts:
            print(f"actions ({len(acts)}):")
            for a in acts:
                print("  " + a)
        print(result.verdict())
        if not args.steps and result.steps:
            print(f"({len(result.steps)} agenda steps; --steps prints them)")
        if report is not None and report.valid:
            print("validated: the independent plan validator agrees (0 violations)")
        print(f"(load {load_s:.3f} s, plan {result.timing['plan_s']:.3f} s)")
    if report is not None and not report.valid:
        print("error: the planner calls this plan complete but the independent validator rejects it — "
              "this is a bug in owlassembly, please report it with the files and the command:", file=sys.stderr)
        print("  planner: " + result.verdict().splitlines()[0], file=sys.stderr)
        for line in report.lines():
            print("  validator: " + line, file=sys.stderr)
        return EXIT_INVALID
    return 0 if result.complete else EXIT_UNREACHABLE

COMMANDS = [Command("plan", _setup_plan, _run_plan)]
