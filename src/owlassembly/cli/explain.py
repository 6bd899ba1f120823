"""``owlassembly explain``: why an individual is not (yet) an instance of its types or of a class
(satisfied-up-to statements, paper §4.3), one statement per line or JSON."""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING

from ..classexpr import Named
from ..reasoning import Reasoner
from ..reasoning.explain import Classify, Detach, Specify
from ..reasoning.notation import explanation_str, expr_json, expr_str
from .common import Command, add_common_load_args, add_product_arg, load_from_args

if TYPE_CHECKING:
    from ..kb import KnowledgeBase


def _setup(parser: argparse.ArgumentParser) -> None:
    add_common_load_args(parser, files_required=False)
    add_product_arg(parser)
    parser.add_argument("--individual", required=True, metavar="IRI", help="the individual (IRI or prefix:Name)")
    parser.add_argument("--class", dest="cls", metavar="CLASS",
                        help="explain against this named class instead of the individual's own types")


def explain(kb: KnowledgeBase, individual: str, cls: str | None = None) -> list[dict]:
    r = Reasoner(kb)
    x = kb.iri(individual)
    targets = [Named(kb.iri(cls))] if cls else list(r.unsatisfied_restrictions(x))
    out = []
    for t in targets:
        ups = r.up_to(x, t)
        out.append({
            "restriction": t, "satisfied": r.is_instance(x, t), "specializable": r.specializable(x, t),
            "statements": ups,
        })
    return out


def _stmt_json(kb: KnowledgeBase, e) -> dict:
    if type(e) is Classify:
        return {"kind": "classify", "subject": kb.text(e.subject), "class": expr_json(kb, e.cls)}
    if type(e) is Specify:
        return {"kind": "specify", "subject": kb.text(e.subject), "property": kb.text(e.prop if e.prop >= 0 else ~e.prop),
                "inverse": e.prop < 0, "domain": expr_json(kb, e.domain), "count": e.count}
    if type(e) is Detach:
        return {"kind": "detach", "subject": kb.text(e.subject), "property": kb.text(e.prop if e.prop >= 0 else ~e.prop),
                "inverse": e.prop < 0, "value": expr_json(kb, e.value), "count": e.count}
    return {"kind": str(e)}


def _run(args: argparse.Namespace) -> int:
    """Explain why an individual is not (yet) an instance of its types or of --class."""
    kb = load_from_args(args).kb   # FILE... or --product (default: the bundled plane)
    res = explain(kb, args.individual, args.cls)
    if args.format == "json":
        json.dump({"individual": kb.text(kb.iri(args.individual)), "explanations": [
            {"restriction": expr_json(kb, e["restriction"]), "text": expr_str(kb, e["restriction"]),
             "satisfied": e["satisfied"], "specializable": e["specializable"],
             "statements": [_stmt_json(kb, s) for s in e["statements"]]} for e in res]}, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    name = kb.name(kb.iri(args.individual))
    if not res:
        print(f"{name} satisfies all restrictions of its types")
    for e in res:
        head = expr_str(kb, e["restriction"])
        if e["satisfied"]:
            print(f"{name} is an instance of {head}")
            continue
        if not e["specializable"]:
            print(f"{name} cannot be specialized to {head} (no assertion can make it an instance)")
            continue
        print(f"{name} is not yet an instance of {head}, because of:")
        for s in e["statements"]:
            print("  " + explanation_str(kb, s))
    return 0

COMMANDS = [Command("explain", _setup, _run)]
