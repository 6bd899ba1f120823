"""``owlassembly load``: load ontologies and their imports; print counts, profile and warnings."""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter

from ..kb import KnowledgeBase
from ..terms import IRI
from ..vocab import OWL, RDF_TYPE
from .common import EXIT_OK, Command, add_common_load_args, load_kb_from_args


def load_summary(kb: KnowledgeBase) -> dict:
    """What ``owlassembly load`` reports, as plain data."""
    s = kb.summary()
    tb = kb.tbox
    reports = kb.reports
    return {
        "files": [f for r in reports for f in r.files],
        "syntaxes": {f: r.syntaxes.get(f, "") for r in reports for f in r.files},
        "counts": {"files": s.files, "triples": s.triples, "classes": s.classes,
                   "properties": s.properties, "individuals": s.individuals},
        "profile": dict(sorted(tb.profile.items())),
        "unsupported": list(tb.unsupported),
        "problems": list(tb.problems),
        "warnings": [w for r in reports for w in r.warnings],
        "unresolved_imports": [{"iri": iri, "importer": imp} for r in reports for iri, imp in r.unresolved_imports],
        "notes": [n for r in reports for n in r.notes],
    }


def _print_list(title: str, items: list, out) -> None:
    print(f"{title} ({len(items)}):" if items else f"{title}: none", file=out)
    for it in items:
        print(f"  {it}", file=out)


def format_load_text(data: dict, out) -> None:
    c = data["counts"]
    print(f"files ({c['files']}):", file=out)
    for f in data["files"]:
        print(f"  {f}", file=out)
    counted = Counter(v for v in data.get("syntaxes", {}).values() if v)
    if counted:
        print("syntaxes:      " + ", ".join(f"{k} ({n})" for k, n in sorted(counted.items())), file=out)
    print(f"triples:       {c['triples']}", file=out)
    print(f"named classes: {c['classes']}", file=out)
    print(f"properties:    {c['properties']}", file=out)
    print(f"individuals:   {c['individuals']}", file=out)
    prof = data["profile"]
    print("profile:" if prof else "profile: none", file=out)
    width = max((len(k) for k in prof), default=0)
    for k, v in prof.items():
        print(f"  {k:<{width}}  {v}", file=out)
    _print_list("unsupported constructs", data["unsupported"], out)
    if data["problems"]:
        _print_list("problems", data["problems"], out)
    _print_list("warnings", data["warnings"], out)
    _print_list("notes", data["notes"], out)


def _setup_load(parser: argparse.ArgumentParser) -> None:
    add_common_load_args(parser)
    parser.add_argument("--list", choices=("classes", "individuals"), default=None,
                        help="print the names of the named classes or individuals instead (prefix:Name, "
                             "one a line, sorted)")


def list_names(kb, what: str) -> list[str]:
    """The named classes (``owl:Class``) or named individuals (``owl:NamedIndividual`` or typed by a
    named class) of a knowledge base, as ``prefix:Name`` where a prefix is known, sorted."""

    rdf_type = kb.terms.find_iri(RDF_TYPE)
    cls = kb.terms.find_iri(OWL + "Class")
    if rdf_type is None or cls is None:
        return []
    classes = {s for s, _p, _o in kb.store.match(None, rdf_type, cls) if type(kb.terms.term(s)) is IRI}
    if what == "classes":
        return sorted(kb.qname(c) for c in classes)
    out = set()
    named = kb.terms.find_iri(OWL + "NamedIndividual")
    for s, _p, o in kb.store.match(None, rdf_type, None):
        if type(kb.terms.term(s)) is IRI and (o == named or o in classes) and s not in classes:
            out.add(s)
    return sorted(kb.qname(x) for x in out)


def _run_load(args: argparse.Namespace) -> int:
    """Load ontologies and their imports; print counts, OWL profile, warnings and notes."""
    kb = load_kb_from_args(args)
    if args.list:
        names = list_names(kb, args.list)
        if args.format == "json":
            json.dump({args.list: names}, sys.stdout, indent=2)
            sys.stdout.write("\n")
        else:
            for n in names:
                print(n)
        return EXIT_OK
    data = load_summary(kb)
    if args.format == "json":
        json.dump(data, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        format_load_text(data, sys.stdout)
    return EXIT_OK


COMMANDS = [Command("load", _setup_load, _run_load)]
