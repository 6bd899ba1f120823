"""``owlassembly store load``: put a cell's beliefs (and the TBox) into a SPARQL 1.1 store."""

from __future__ import annotations

import argparse
import json
import sys

from .common import Command, add_source_args
from .storeopts import add_store_args, graph_of, has_sources, load_into, uses_store
from .storeopts import endpoint as store_endpoint


def _setup(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="store_command", metavar="ACTION")
    p = sub.add_parser("load", help="load ontology files or a bundled product into the store as a cell: the TBox "
                                    "into GRAPH/tbox, the individuals into GRAPH (replacing what they held)")
    add_source_args(p, max_steps=False)
    add_store_args(p, tbox=True)


def _run(args: argparse.Namespace) -> int:
    """Load a cell into a shared SPARQL 1.1 store (`store load FILE... --store URL`)."""
    if args.store_command != "load":
        print("error: a store action is required: owlassembly store load [FILE...] [--product P] --store URL",
              file=sys.stderr)
        return 2
    if not uses_store(args):
        print("error: store load needs --store URL (or --store-query and --store-update)", file=sys.stderr)
        return 2
    if not has_sources(args):
        args.product = "plane"
    ep = store_endpoint(args, retry=False)
    try:
        info = load_into(ep, args)
    finally:
        ep.close()
    if args.format == "json":
        json.dump(info, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(f"loaded cell <{graph_of(args)}> into {ep.name}: {info['cell_triples']} belief triples, "
              f"TBox <{info['tbox_graph']}>: {info['tbox_triples']} triples"
              + (f"; target {info['target']}" if info["target"] else ""))
    return 0

COMMANDS = [Command("store", _setup, _run)]
