"""Command line: ``owlassembly COMMAND ...``.

Subcommands live in :data:`COMMANDS`: ``name -> (setup_fn, run_fn)``. ``setup_fn(parser)`` adds
the subcommand's arguments to its own ``argparse`` sub-parser; ``run_fn(args) -> int`` does the
work and returns the exit code (the first line of its docstring is the sub-command's help).
Commands that read ontologies call :func:`add_common_load_args` in their setup and
:func:`load_kb_from_args` in their run function.

Exit codes: 0 ok, 1 bad input (an :class:`~owlassembly.errors.OwlAssemblyError`, printed to stderr
without a traceback), 2 usage error (argparse). Nothing here calls ``sys.exit``; ``main`` returns.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path

from .errors import LoadError, OwlAssemblyError
from .kb import KnowledgeBase

EXIT_OK, EXIT_BAD_INPUT, EXIT_USAGE = 0, 1, 2

SetupFn = Callable[[argparse.ArgumentParser], None]
RunFn = Callable[[argparse.Namespace], int]

#: the sub-command registry, in the order they appear in ``--help``
COMMANDS: dict[str, tuple[SetupFn, RunFn]] = {}


def register(name: str, setup: SetupFn, run: RunFn) -> None:
    """Add (or replace) a sub-command."""
    COMMANDS[name] = (setup, run)


# ---------------------------------------------------------------------------------- shared options
def _repo_root() -> Path:
    return Path(__file__).resolve().parents[2]


def default_package_paths() -> list[str]:
    """``$OWLASSEMBLY_PACKAGE_PATH`` (split on os.pathsep), else ``../shared/knowrob`` next to the
    repository root if it exists, else the current directory."""
    env = os.environ.get("OWLASSEMBLY_PACKAGE_PATH")
    if env:
        return [p for p in env.split(os.pathsep) if p]
    shared = _repo_root().parent / "shared" / "knowrob"
    if shared.is_dir():
        return [str(shared)]
    return [os.getcwd()]


def add_common_load_args(parser: argparse.ArgumentParser, files_required: bool = True) -> None:
    """FILE..., --package-path DIR (repeatable), --catalog FILE, --strict, --format text|json."""
    parser.add_argument("files", nargs="+" if files_required else "*", metavar="FILE", help="ontology files (RDF/XML or Turtle)")
    parser.add_argument("--package-path", action="append", dest="package_path", metavar="DIR", default=None,
                        help="root searched for package://PKG/PATH imports, in the order given (repeatable; "
                             "default: $OWLASSEMBLY_PACKAGE_PATH, else ../shared/knowrob next to the repository, "
                             "else the current directory)")
    parser.add_argument("--catalog", metavar="FILE", default=None,
                        help="file of 'IRI PATH' lines mapping import IRIs to local files "
                             "(relative paths are relative to the catalog file; # starts a comment)")
    parser.add_argument("--strict", action="store_true", help="an unresolved owl:imports is an error")
    parser.add_argument("--format", choices=("text", "json"), default="text", help="output format")


def read_catalog(path: str | os.PathLike, policy=None) -> dict[str, str]:
    """Parse a catalog file: one ``IRI <whitespace> PATH`` per line; blank lines and # comments skipped."""
    from .limits import MAX_CATALOG_BYTES
    from .ontology.loader import CLI_POLICY, read_bounded

    path = os.fspath(path)
    data = read_bounded(path, policy or CLI_POLICY, what="catalog file", max_bytes=MAX_CATALOG_BYTES)
    try:
        lines = data.decode("utf-8").splitlines()
    except UnicodeDecodeError as e:
        raise LoadError(f"not UTF-8 text (byte {data[e.start]:#04x})", file=path,
                        line=data[:e.start].count(b"\n") + 1, hint="save the catalog as UTF-8") from None
    base = os.path.dirname(os.path.abspath(path))
    out: dict[str, str] = {}
    for lineno, raw in enumerate(lines, 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split(None, 1)
        if len(parts) != 2:
            raise LoadError("expected 'IRI PATH'", file=path, line=lineno)
        iri, target = parts[0], parts[1].strip()
        out[iri] = target if os.path.isabs(target) else os.path.join(base, target)
    return out


def load_kb_from_args(args: argparse.Namespace) -> KnowledgeBase:
    """A knowledge base from the common load options. Raises :class:`LoadError` on bad input."""
    package_paths = args.package_path if args.package_path else default_package_paths()
    catalog = read_catalog(args.catalog) if getattr(args, "catalog", None) else None
    return KnowledgeBase.from_files(args.files, package_paths, catalog=catalog,
                                    strict=getattr(args, "strict", False))


# ---------------------------------------------------------------------------------- load
def _setup_load(parser: argparse.ArgumentParser) -> None:
    add_common_load_args(parser)


def load_summary(kb: KnowledgeBase) -> dict:
    """What ``owlassembly load`` reports, as plain data."""
    s = kb.summary()
    tb = kb.tbox
    reports = kb.reports
    return {
        "files": [f for r in reports for f in r.files],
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


def _run_load(args: argparse.Namespace) -> int:
    """Load ontologies and their imports; print counts, OWL profile, warnings and notes."""
    kb = load_kb_from_args(args)
    data = load_summary(kb)
    if args.format == "json":
        json.dump(data, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        format_load_text(data, sys.stdout)
    return EXIT_OK


register("load", _setup_load, _run_load)

# ---------------------------------------------------------------------------------- more commands
# `plan`, `explain` and `lint` are registered here by their modules, e.g.
#     register("plan", _setup_plan, _run_plan)
# with setup functions that call add_common_load_args(parser) and run functions that call
# load_kb_from_args(args) and return an exit code.
from . import cli_plan as _cli_plan  # noqa: E402,F401  (registers `plan`)
from . import cli_lint as _cli_lint  # noqa: E402,F401  (registers `lint`)
from . import cli_explain as _cli_explain  # noqa: E402,F401  (registers `explain`)
from . import cli_query as _cli_query  # noqa: E402,F401
from . import cli_bench as _cli_bench  # noqa: E402,F401  (registers `bench`)
from . import cli_simulate as _cli_simulate  # noqa: E402,F401  (registers `simulate`)
from . import cli_serve as _cli_serve  # noqa: E402,F401
from . import cli_validate as _cli_validate  # noqa: E402,F401  (registers `validate`)


# ---------------------------------------------------------------------------------- entry point
def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="owlassembly",
        description="OWL-enabled assembly planning for robotic agents (AAMAS 2018), in Python.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (setup, run) in COMMANDS.items():
        doc = (run.__doc__ or "").strip().splitlines()
        p = sub.add_parser(name, help=doc[0] if doc else None, description=doc[0] if doc else None)
        setup(p)
        p.set_defaults(_run=run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse: usage errors (2), --help (0)
        return e.code if isinstance(e.code, int) else EXIT_USAGE
    run = getattr(args, "_run", None)
    if run is None:
        parser.print_usage(sys.stderr)
        print(f"{parser.prog}: error: a command is required (one of: {', '.join(COMMANDS)})", file=sys.stderr)
        return EXIT_USAGE
    try:
        return run(args)
    except BrokenPipeError:  # output piped into `head` and the like
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0
    except OwlAssemblyError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except RecursionError:  # a safety net: the readers bound nesting before this can happen
        print("error: the input nests too deeply to be read", file=sys.stderr)
        return EXIT_BAD_INPUT
    except MemoryError:
        print("error: out of memory: the knowledge base or the plan does not fit in the memory this "
              "process may use; plan a smaller product (or one sub-assemblage at a time), or raise "
              "the memory limit", file=sys.stderr)
        return EXIT_BAD_INPUT
