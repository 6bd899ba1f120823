"""Command line: ``owlassembly COMMAND ...``. A front end only: each sub-command parses its
arguments and calls the library's pipeline (:func:`owlassembly.models.sources.load_source`, then
:func:`owlassembly.assembly.planning.plan`, ...). Nothing in the library imports this package.

The sub-commands are listed in :data:`COMMANDS`, in the order of ``--help``; each module of this
package exports its own ``COMMANDS`` list of :class:`~owlassembly.cli.common.Command`.

Exit codes: 0 ok, 1 bad input (an :class:`~owlassembly.errors.OwlAssemblyError`, printed to stderr
without a traceback), 2 usage error (argparse), 3 and 4 as each command documents. Nothing here
calls ``sys.exit``; :func:`main` returns the code.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys

from .. import __version__
from ..errors import OwlAssemblyError
from ..models.sources import NoTargetError
from . import bench, explain, lint, load, perceive, plan, query, serve, simulate, store, validate
from .common import EXIT_BAD_INPUT, EXIT_USAGE, Command

#: every sub-command, in the order they appear in ``--help``
COMMANDS: tuple[Command, ...] = (*load.COMMANDS, *plan.COMMANDS, *lint.COMMANDS, *explain.COMMANDS,
                                 *query.COMMANDS, *bench.COMMANDS, *simulate.COMMANDS, *perceive.COMMANDS,
                                 *serve.COMMANDS, *store.COMMANDS, *validate.COMMANDS)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="owlassembly",
        description="OWL-enabled assembly planning for robotic agents (AAMAS 2018), in Python.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for cmd in COMMANDS:
        doc = (cmd.run.__doc__ or "").strip().splitlines()
        p = sub.add_parser(cmd.name, help=doc[0] if doc else None, description=doc[0] if doc else None)
        cmd.setup(p)
        p.set_defaults(_run=cmd.run)
    return parser


def _version() -> str:
    return __version__


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(argv)
        # files given after options (`query parts A --plan model.yaml`): argparse takes a command's
        # positionals in one run, so a later FILE is left over; it is one of the command's files
        if extra and isinstance(getattr(args, "files", None), list) and not any(x.startswith("-") for x in extra):
            args.files.extend(extra)
        elif extra:
            parser.error("unrecognized arguments: " + " ".join(extra))
    except SystemExit as e:  # argparse: usage errors (2), --help (0)
        return e.code if isinstance(e.code, int) else EXIT_USAGE
    run = getattr(args, "_run", None)
    if run is None:
        parser.print_usage(sys.stderr)
        names = ", ".join(c.name for c in COMMANDS)
        print(f"{parser.prog}: error: a command is required (one of: {names})", file=sys.stderr)
        return EXIT_USAGE
    try:
        return run(args)
    except BrokenPipeError:  # output piped into `head` and the like
        with contextlib.suppress(OSError):
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - stays open until exit
        return 0
    except NoTargetError as e:  # a missing option
        print(f"error: {e}", file=sys.stderr)
        return EXIT_USAGE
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


__all__ = ["COMMANDS", "build_parser", "main"]
