"""``owlassembly plan``: plan a target class and print the steps and the verdict (a stable
contract: other tools drive it through ``--format json``)."""

from __future__ import annotations

import argparse
import json
import sys
import time

from .cli import add_common_load_args, load_kb_from_args, register
from .errors import LoadError

EXIT_UNREACHABLE = 3
#: the planner called the plan complete, the independent validator rejected it (a bug)
EXIT_INVALID = 4
BUNDLED = ("plane", "car")


def _setup_plan(parser: argparse.ArgumentParser) -> None:
    add_common_load_args(parser, files_required=False)
    parser.add_argument("--target", metavar="CLASS", help="target assemblage class (IRI or prefix:Name)")
    parser.add_argument("--root", metavar="INDIVIDUAL", help="start from this existing (partial) assemblage")
    parser.add_argument("--strategy", metavar="IRI", help="consistency strategy individual")
    parser.add_argument("--product", choices=BUNDLED, default=None,
                        help="plan a bundled product (the default when no FILE is given: plane)")
    parser.add_argument("--max-steps", type=int, default=None,
                        help="stop after this many steps (default: 10,000 or the number of triples "
                             "loaded, whichever is larger)")


def _bundled(args) -> tuple[object, str, str | None]:
    try:
        from .authoring import bundled_product
    except ImportError as e:  # pragma: no cover - the models ship with the package
        raise LoadError(f"bundled products are not available: {e}") from None
    return bundled_product(args.product or "plane")


def _run_plan(args: argparse.Namespace) -> int:
    """Plan a target assemblage class: steps in the paper's notation, then the verdict."""
    from .planning import plan

    t0 = time.perf_counter()
    if args.files:
        kb = load_kb_from_args(args)
        target, strategy = args.target, args.strategy
        if not target:
            print("error: --target CLASS is required when ontology files are given", file=sys.stderr)
            return 2
    else:
        kb, target, strategy = _bundled(args)
        target = args.target or target
        strategy = args.strategy or strategy
    _ = kb.tbox
    load_s = time.perf_counter() - t0
    result = plan(kb, target, root=args.root, strategy=strategy, max_steps=args.max_steps)
    result.timing["load_s"] = load_s
    from .assembly.actions import designators_json
    data = result.to_json()
    data["actions"] = designators_json(result)
    report = None
    if result.complete:
        # the verdict "complete" must be certified by the independent validator
        from .validate import validate_final
        t1 = time.perf_counter()
        report = validate_final(result.kb, data)
        data["validation"] = report.to_json()
        data["timing"]["validate_s"] = time.perf_counter() - t1
    if args.format == "json":
        json.dump(data, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        kb_ = result.kb
        print(f"target {kb_.name(result.target)}, root {kb_.name(result.root)}, strategy {result.strategy}")
        for line in result.lines():
            print(line)
        try:
            from .assembly.actions import designators_text
            acts = designators_text(result)
            if acts:
                print("actions:")
                for a in acts:
                    print("  " + a)
        except ImportError:
            pass
        print(result.verdict())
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


register("plan", _setup_plan, _run_plan)
