"""``owlassembly lint FILE...``: TBox lint (see :mod:`owlassembly.ontology.lint`).

Prints one finding per line, ``SEVERITY CODE SUBJECT: MESSAGE (hint: HINT)``, then a count line.
``--format json`` prints ``{"findings": [...], "counts": {"error": N, "warning": M, "total": N+M}}``.

Exit codes: 0 no errors (warnings allowed), 3 at least one error finding, 1 bad input
(the ontology could not be loaded), 2 usage error.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING

from ..ontology.lint import count_by_severity, lint
from .common import EXIT_OK, Command, add_common_load_args, load_kb_from_args

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

EXIT_LINT_ERRORS = 3


def _setup_lint(parser: argparse.ArgumentParser) -> None:
    add_common_load_args(parser)
    parser.epilog = "exit status: 0 no errors (warnings allowed), 3 errors found, 1 bad input, 2 usage error"


def _subject(kb: KnowledgeBase, iri: str) -> str:
    tid = kb.terms.find_iri(iri)
    return kb.qname(tid) if tid is not None else iri


def _run_lint(args: argparse.Namespace) -> int:
    """Lint the TBox and ABox: disjoint super-classes, individuals of disjoint classes, wrong filler kinds, property kinds, datatype ranges, non-simple cardinalities."""

    kb = load_kb_from_args(args)
    findings = lint(kb)
    counts = count_by_severity(findings)
    if args.format == "json":
        data = {"findings": [dict(f.to_json(), name=_subject(kb, f.subject)) for f in findings],
                "counts": {**counts, "total": len(findings)}}
        json.dump(data, sys.stdout, indent=2, ensure_ascii=False)
        sys.stdout.write("\n")
    else:
        for f in findings:
            print(f"{f.severity} {f.code} {_subject(kb, f.subject)}: {f.message} (hint: {f.hint})")
        print(f"{len(findings)} finding{'s' if len(findings) != 1 else ''}: "
              f"{counts['error']} error{'s' if counts['error'] != 1 else ''}, "
              f"{counts['warning']} warning{'s' if counts['warning'] != 1 else ''}")
    return EXIT_LINT_ERRORS if counts["error"] else EXIT_OK

COMMANDS = [Command("lint", _setup_lint, _run_lint)]
