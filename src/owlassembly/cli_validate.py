"""``owlassembly validate PLAN.json [FILE... | --product plane|car]``: check a plan made by
``owlassembly plan --format json`` against the ontology, independently of the planner (like VAL for
PDDL). Exit codes: 0 valid, 3 invalid, 1 bad input (unreadable or malformed plan, or a plan that
refers to IRIs the knowledge base lacks), 2 usage error."""

from __future__ import annotations

import argparse
import json
import sys

from .cli import add_common_load_args, load_kb_from_args, register
from .errors import LoadError

EXIT_VALID, EXIT_INVALID = 0, 3
BUNDLED = ("plane", "car")


def _setup_validate(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("plan", metavar="PLAN.json", help="a plan written by `owlassembly plan --format json`")
    add_common_load_args(parser, files_required=False)
    parser.add_argument("--product", choices=BUNDLED, default=None,
                        help="validate against a bundled product (the default when no FILE is given: the "
                             "product whose namespace the plan's target is in)")


def _bundled_kb(name: str):
    try:
        from .authoring import bundled_product
    except ImportError as e:  # pragma: no cover - the models ship with the package
        raise LoadError(f"bundled products are not available: {e}") from None
    return bundled_product(name)[0]


def _guess_product(plan: dict) -> str:
    """The bundled product whose namespace holds the plan's target."""
    from .models import PRODUCTS
    from .validate import PlanInputError
    target = plan.get("target")
    for name, ns in PRODUCTS.items():
        if isinstance(target, str) and target.startswith(ns) and name in BUNDLED:
            return name
    raise PlanInputError(f"the plan's target {target} is not in a bundled product ({', '.join(BUNDLED)}); "
                         "give the ontology FILEs it was planned on")


def _run_validate(args: argparse.Namespace) -> int:
    """Validate a plan (JSON from `owlassembly plan`) against the ontology: exit 0 valid, 3 invalid."""
    from .validate import read_plan_file, validate_plan

    data = read_plan_file(args.plan)
    if args.files:
        if args.product:
            print("error: give ontology FILEs or --product, not both", file=sys.stderr)
            return 2
        kb = load_kb_from_args(args)
    else:
        kb = _bundled_kb(args.product or _guess_product(data))
    report = validate_plan(kb, data)
    if args.format == "json":
        json.dump(report.to_json(), sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        target = data.get("target", "?")
        root = data.get("root", "?")
        from .validate import short
        print(f"plan {args.plan}: target {short(str(target))}, root {short(str(root))}, "
              f"{len(data.get('steps') or [])} steps, {len(data.get('actions') or [])} actions")
        for line in report.lines():
            print(line)
    return EXIT_VALID if report.valid else EXIT_INVALID


register("validate", _setup_validate, _run_validate)
