"""What the sub-commands share: exit codes, the load options and the one way they load.

Every command that reads ontologies adds :func:`add_common_load_args` (or
:func:`add_source_args`, which adds ``--product``/``--target``/``--strategy``/``--max-steps``) and
loads through :func:`load_from_args`, which calls the library's single loader
:func:`owlassembly.models.sources.load_source`.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import NamedTuple

from ..kb import KnowledgeBase
from ..models import PRODUCTS
from ..models.sources import Loaded, load_files, load_source

EXIT_OK, EXIT_BAD_INPUT, EXIT_USAGE = 0, 1, 2

SetupFn = Callable[[argparse.ArgumentParser], None]
RunFn = Callable[[argparse.Namespace], int]


class Command(NamedTuple):
    """A sub-command: ``setup(parser)`` adds its arguments, ``run(args)`` does the work and returns
    the exit code; the first line of ``run``'s docstring is its help."""

    name: str
    setup: SetupFn
    run: RunFn


def add_common_load_args(parser: argparse.ArgumentParser, files_required: bool = True, *,
                         output: bool = True) -> None:
    """FILE..., --package-path DIR (repeatable), --catalog FILE, --strict (and --format text|json)."""
    parser.add_argument("files", nargs="+" if files_required else "*", metavar="FILE",
                        help="ontology files in any OWL 2 syntax, told from the content (RDF/XML, Turtle, "
                             "N-Triples; OWL functional syntax, OWL/XML and Manchester syntax with the extra "
                             "owl2) or product models in the authoring format (.yaml, compiled in memory; "
                             "docs/authoring.md)")
    parser.add_argument("--package-path", action="append", dest="package_path", metavar="DIR", default=None,
                        help="root searched for package://PKG/PATH imports, in the order given (repeatable; "
                             "default: $OWLASSEMBLY_PACKAGE_PATH, else $OWLASSEMBLY_KNOWROB, else — in a "
                             "development checkout only — ../shared/knowrob beside it, else the current directory)")
    parser.add_argument("--catalog", metavar="FILE", default=None,
                        help="catalog mapping import IRIs to local files: a Protégé catalog-v001.xml "
                             "(<uri name=IRI uri=PATH/>) or a text file of 'IRI PATH' lines (# starts a "
                             "comment); relative paths are relative to the catalog file. Without it, a "
                             "catalog-v001.xml beside an importing file is used, as Protégé does")
    parser.add_argument("--strict", action="store_true", help="an unresolved owl:imports is an error")
    if output:
        parser.add_argument("--format", choices=("text", "json"), default="text", help="output format")


def add_product_arg(parser: argparse.ArgumentParser, help: str | None = None) -> None:
    parser.add_argument("--product", choices=tuple(PRODUCTS), default=None,
                        help=help or "use a bundled product (the default when no FILE is given: plane)")


def add_source_args(parser: argparse.ArgumentParser, *, max_steps: bool = True, output: bool = True) -> None:
    """FILE... and the load options, plus --product, --target, --strategy (and --max-steps)."""
    add_common_load_args(parser, files_required=False, output=output)
    add_product_arg(parser)
    parser.add_argument("--target", metavar="CLASS",
                        help="target assemblage class (IRI or prefix:Name; default: the product's "
                             "oa:targetAssemblage)")
    parser.add_argument("--strategy", metavar="IRI", help="consistency strategy individual")
    if max_steps:
        parser.add_argument("--max-steps", type=int, default=None,
                            help="stop after this many steps (default: 10,000 or the number of triples "
                                 "loaded, whichever is larger)")


def load_kb_from_args(args: argparse.Namespace) -> KnowledgeBase:
    """The knowledge base of ``FILE... --package-path --catalog --strict``."""
    return load_files(args.files, package_paths=args.package_path, catalog=getattr(args, "catalog", None),
                      strict=getattr(args, "strict", False))


def load_from_args(args: argparse.Namespace) -> Loaded:
    """``(kb, target, strategy)`` from the files, or from the bundled product when none is given."""
    return load_source(args.files, product=getattr(args, "product", None), package_paths=args.package_path,
                       catalog=getattr(args, "catalog", None), strict=getattr(args, "strict", False),
                       target=getattr(args, "target", None), strategy=getattr(args, "strategy", None))
