"""``owlassembly validate PLAN.json [FILE... | --product plane|car]``: check a plan made by
``owlassembly plan --format json`` against the ontology, independently of the planner (like VAL for
PDDL). Exit codes: 0 valid, 3 invalid, 1 bad input (unreadable or malformed plan, or a plan that
refers to IRIs the knowledge base lacks), 2 usage error."""

from __future__ import annotations

import argparse
import json
import sys

from ..models import PRODUCTS
from ..models.sources import load_source
from ..validator import PlanInputError, read_plan_file, short, validate_plan
from .common import Command, add_common_load_args, add_product_arg, load_from_args

EXIT_VALID, EXIT_INVALID = 0, 3


def _setup_validate(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("plan", metavar="PLAN.json", help="a plan written by `owlassembly plan --format json`")
    add_common_load_args(parser, files_required=False)
    add_product_arg(parser, help="validate against a bundled product (the default when no FILE is given: the "
                                 "product whose namespace the plan's target is in)")


def _guess_product(plan: dict) -> str:
    """The bundled product whose namespace holds the plan's target."""
    target = plan.get("target")
    for name, ns in PRODUCTS.items():
        if isinstance(target, str) and target.startswith(ns):
            return name
    raise PlanInputError(f"the plan's target {target} is not in a bundled product ({', '.join(PRODUCTS)}); "
                         "give the ontology FILEs it was planned on")


def _run_validate(args: argparse.Namespace) -> int:
    """Validate a plan (JSON from `owlassembly plan`) against the ontology: exit 0 valid, 3 invalid."""

    data = read_plan_file(args.plan)
    if args.files:
        if args.product:
            print("error: give ontology FILEs or --product, not both", file=sys.stderr)
            return 2
        kb = load_from_args(args).kb
    else:
        kb = load_source(product=args.product or _guess_product(data)).kb
    report = validate_plan(kb, data)
    if args.format == "json":
        json.dump(report.to_json(), sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        target = data.get("target", "?")
        root = data.get("root", "?")
        print(f"plan {args.plan}: target {short(str(target))}, root {short(str(root))}, "
              f"{len(data.get('steps') or [])} steps, {len(data.get('actions') or [])} actions")
        for line in report.lines():
            print(line)
    return EXIT_VALID if report.valid else EXIT_INVALID

COMMANDS = [Command("validate", _setup_validate, _run_validate)]
