"""``owlassembly perceive --from-bag DIR``: replay the perceptions recorded in a rosbag2 bag into a
new task and re-plan it offline (the ``ros`` extra; docs/ros.md)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..loop import AssemblyTask, NoAction
from ..models.sources import require_target
from .common import Command, add_source_args, load_from_args
from .ros import RosExtraMissing


def _setup(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--from-bag", metavar="DIR", required=True,
                        help="a rosbag2 bag (e.g. of `simulate --record DIR`); its perceptions are replayed in order")
    parser.add_argument("--topic", metavar="TOPIC", default=None,
                        help="the topic to read perceptions from (default /owlassembly/events: the perceive events "
                             "of a recording); a topic of std_msgs/msg/String carries one perception as JSON each")
    add_source_args(parser, max_steps=False)


def _run(args: argparse.Namespace) -> int:
    """Replay the perceptions recorded in a rosbag2 bag into a task and re-plan it offline."""
    try:
        from ..ros.replay import read_perceptions, recorded_model, replay
    except ImportError as e:
        raise RosExtraMissing(f"perceive --from-bag needs the 'ros' extra ({e.name or e}): "
                              "pip install 'owlassembly[ros]'") from None
    recorded = read_perceptions(args.from_bag, args.topic)
    if args.files or args.product:
        loaded, source = load_from_args(args), "the command line"
    else:
        loaded = recorded_model(args.from_bag, target=args.target, strategy=args.strategy)
        source = "the bag's metadata (owlassembly.source)"
    task = AssemblyTask(loaded.kb, require_target(loaded), strategy=loaded.strategy)
    results: list[dict[str, Any]] = replay(task, recorded)
    nxt = task.next_action()
    nxt_json = {"done": nxt.done, "reason": nxt.reason} if isinstance(nxt, NoAction) else nxt.to_json(task.kb)
    accepted = sum(1 for r in results if r["accepted"])
    if args.format == "json":
        json.dump({"bag": args.from_bag, "model": source, "perceptions": results, "accepted": accepted,
                   "rejected": len(results) - accepted, "replans": task.replans,
                   "plan": {"complete": task.plan.complete, "steps": len(task.plan.steps),
                            "verdict": task.plan.verdict()},
                   "next_action": nxt_json, "account": task.account()}, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    print(f"{len(results)} perception(s) from {args.from_bag} (model from {source})")
    for r in results:
        ev = r["perception"]
        what = ev.get("part") or ev.get("connection") or ev.get("type") or ""
        state = ("replanned: " if r["replanned"] else "") + r["message"] if r["accepted"] else "rejected: " + r["message"]
        print(f"  {ev.get('kind')} {what}: {state}")
    print(f"{accepted} accepted, {len(results) - accepted} rejected; {task.replans} replan(s)")
    print(task.plan.verdict().splitlines()[0])
    if isinstance(nxt, NoAction):
        print(("done: " if nxt.done else "no action: ") + nxt.reason.splitlines()[0])
    else:
        print(f"next action: {nxt.id} {nxt.action.summary(task.kb)}")
    return 0


COMMANDS = [Command("perceive", _setup, _run)]
