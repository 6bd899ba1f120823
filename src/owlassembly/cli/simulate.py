"""``owlassembly simulate``: run a whole assembly in the simulated cell and print the timeline."""

from __future__ import annotations

import argparse
import json
import sys

from ..loop import AssemblyTask, FaultSpec, simulate
from ..loop.failures import MAX_RETRIES, RETRY_BUDGET
from ..loop.simulation import FAULT_HELP
from ..models.sources import require_target
from . import ros
from .common import Command, add_source_args, load_from_args
from .storeopts import add_store_args, simulate_team, uses_store

EXIT_UNFINISHED = 3


def _natural(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, not {text!r}")
    return n


def _setup(parser: argparse.ArgumentParser) -> None:
    add_source_args(parser, max_steps=False, output=False)
    parser.add_argument("--faults", metavar="SPEC", default=None, help=FAULT_HELP)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--max-actions", type=int, default=200)
    parser.add_argument("--max-retries", type=_natural, default=MAX_RETRIES, metavar="N",
                        help=f"retries of one action after transient failures (grasp slips) before giving up on it "
                             f"when no equivalent part can take over (default {MAX_RETRIES})")
    parser.add_argument("--retry-budget", type=_natural, default=RETRY_BUDGET, metavar="N",
                        help=f"failed attempts over the whole task before the executive stops (default {RETRY_BUDGET})")
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="json: the timeline (action id, designator, outcome, retries, replans) and a summary "
                             "(finished, actions, failures by kind)")
    parser.add_argument("--agents", type=int, default=1, metavar="N",
                        help="executives (arms) sharing the cell, each on its own thread and replica of the shared "
                             "beliefs (default 1); the JSON adds the makespan in action rounds and the critical path")
    add_store_args(parser)
    ros.add_ros_args(parser)


def _run(args: argparse.Namespace) -> int:
    """Run an assembly in the simulated cell (seeded faults) and print the timeline."""

    try:
        spec = FaultSpec.parse(args.faults)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.agents < 1:
        print("error: --agents must be at least 1", file=sys.stderr)
        return 2
    if args.agents > 1 or uses_store(args):
        if args.record is not None or args.foxglove is not None:
            print("error: --record and --foxglove follow one executive on the embedded store; "
                  "leave them out with --agents or --store", file=sys.stderr)
            return 2
        return simulate_team(args, spec)
    live = ros.prepare(args)   # --record / --foxglove: checked before anything is loaded
    try:
        loaded = load_from_args(args)
        kb, target, strategy = loaded.kb, require_target(loaded), loaded.strategy
        task = AssemblyTask(kb, target, strategy=strategy, max_retries=args.max_retries,
                            retry_budget=args.retry_budget)
        try:
            spec.check(task)
        except ValueError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        cells: list = []
        if live is not None:
            live.start(task, ros.source_of(args, target, strategy))
        ok, lines = simulate(task, spec, seed=args.seed, max_actions=args.max_actions, cell_out=cells)
    finally:
        if live is not None:
            live.finish()
    if args.format == "json":
        cell = cells[0]
        json.dump({"finished": ok, "account": task.account(), "summary": cell.summary(ok),
                   "timeline": cell.records, "lines": lines,
                   "events": [{"kind": e.kind, "text": e.text} for e in task.timeline]}, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        for line in lines:
            print(line)
        print(task.account())
    return 0 if ok else EXIT_UNFINISHED

COMMANDS = [Command("simulate", _setup, _run)]
