"""The ROS 2 options of ``simulate`` and ``serve`` (the ``ros`` extra): ``--record DIR`` (a rosbag2
recording) and ``--foxglove [PORT]`` (a live Foxglove view); see :mod:`owlassembly.ros`.

Not a command: :mod:`.simulate` and :mod:`.serve` add these options and call :func:`prepare`
before they load anything, so a bad directory or a port in use is refused at once (exit 1).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Any

from ..errors import OwlAssemblyError

DEFAULT_FOXGLOVE_PORT = 8766   # Foxglove's usual 8765 is the service's HTTP port
LIVE_PACE = 0.5


class RosExtraMissing(OwlAssemblyError, ImportError):
    """--record / --foxglove without the ``ros`` extra installed."""


def _port(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = -1
    if not 0 <= n <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port number 0..65535, not {text!r}")
    return n


def _seconds(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        x = -1.0
    if not 0 <= x < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a number of seconds >= 0, not {text!r}")
    return x


def add_ros_args(parser: argparse.ArgumentParser, *, service: bool = False) -> None:
    g = parser.add_argument_group("ROS 2 (the 'ros' extra: pip install 'owlassembly[ros]'; docs/ros.md)")
    if service:
        g.add_argument("--record", metavar="DIR", default=None,
                       help="record each task into a rosbag2 bag DIR/<task id> (metadata.yaml + MCAP; /tf, "
                            "/tf_static, /owlassembly/markers, /owlassembly/actions, /owlassembly/events); DIR is "
                            "created if missing; a bag is closed when its task is finished or deleted")
    else:
        g.add_argument("--record", metavar="DIR", default=None,
                       help="record the run into a new rosbag2 bag DIR (metadata.yaml + MCAP; /tf, /tf_static, "
                            "/owlassembly/markers, /owlassembly/actions, /owlassembly/events); DIR must not exist "
                            "or be empty")
    g.add_argument("--foxglove", metavar="PORT", nargs="?", type=_port, const=DEFAULT_FOXGLOVE_PORT, default=None,
                   help=f"serve a live view on ws://127.0.0.1:PORT (default {DEFAULT_FOXGLOVE_PORT}) for Foxglove "
                        "(Open connection → Foxglove WebSocket): the same topics plus /owlassembly/scene")
    if not service:
        g.add_argument("--pace", metavar="SECONDS", type=_seconds, default=None,
                       help=f"with --foxglove: wait this long after each reported action, so a viewer can follow "
                            f"(default {LIVE_PACE:g})")
        g.add_argument("--foxglove-wait", metavar="SECONDS", type=_seconds, default=0.0,
                       help="with --foxglove: wait up to this long for a viewer to subscribe before the run starts")
        g.add_argument("--foxglove-hold", metavar="SECONDS", type=_seconds, default=0.0,
                       help="with --foxglove: keep serving the final state this long after the run")


class RosRun:
    """What ``--record`` / ``--foxglove`` asked for in one ``simulate`` run."""

    def __init__(self, args: argparse.Namespace) -> None:
        ros: Any = _import()
        self.args = args
        self.record = ros.bag.check_record_dir(args.record) if args.record else None
        self.live = None
        self.watch = None
        if args.foxglove is not None:
            self.live = ros.live.LiveServer(args.foxglove)
            print(f"Foxglove live view on {self.live.url} (Foxglove: Open connection → Foxglove WebSocket)",
                  file=sys.stderr, flush=True)
        self.ros = ros

    def start(self, task, source: dict) -> None:
        ros, args = self.ros, self.args
        sinks: list = []
        if self.record is not None:
            sinks.append(ros.bag.BagSink(self.record, source=source))
        if self.live is not None:
            wait = getattr(args, "foxglove_wait", 0.0)
            if wait and not self.live.wait_for_client(wait):
                print(f"no Foxglove viewer subscribed within {wait:g} s; running without waiting",
                      file=sys.stderr, flush=True)
            pace = args.pace if getattr(args, "pace", None) is not None else LIVE_PACE
            sinks.append(self.live.sink(pace))
        # a recording of a simulated run is deterministic (a logical clock) unless it is also live
        clock = ros.scene.wall_clock if self.live is not None else ros.scene.LogicalClock()
        self.watch = ros.scene.TaskWatch(task, sinks, clock=clock)

    def finish(self) -> None:
        try:
            if self.watch is not None:
                self.watch.close()
                if self.record is not None:
                    print(f"recorded {os.fspath(self.record)} (rosbag2: metadata.yaml + MCAP)", file=sys.stderr)
            hold = getattr(self.args, "foxglove_hold", 0.0)
            if self.live is not None and hold:
                time.sleep(hold)
        finally:
            if self.live is not None:
                self.live.stop()


def _import():
    try:
        import owlassembly.ros.bag
        import owlassembly.ros.live
        import owlassembly.ros.scene
        import owlassembly.ros.service
    except ImportError as e:
        raise RosExtraMissing(f"--record and --foxglove need the 'ros' extra ({e.name or e}): "
                              "pip install 'owlassembly[ros]'") from None
    return owlassembly.ros


def source_of(args: argparse.Namespace, target: str, strategy: str | None) -> dict:
    """How the run's model was loaded, for the bag's metadata (``perceive --from-bag`` reads it)."""
    files = [os.path.abspath(f) for f in args.files or ()]
    return {"product": None if files else (args.product or "plane"), "files": files,
            "package_paths": [os.path.abspath(p) for p in args.package_path or ()],
            "catalog": os.path.abspath(args.catalog) if args.catalog else None,
            "target": target, "strategy": strategy}


def prepare(args: argparse.Namespace) -> RosRun | None:
    """Check the options and start the live server; None when neither option is given."""
    if args.record is None and args.foxglove is None:
        return None
    return RosRun(args)


def service_watcher(args: argparse.Namespace):
    """The service's task watcher for ``serve --record/--foxglove`` (None without them)."""
    if args.record is None and args.foxglove is None:
        return None
    ros: Any = _import()
    root = ros.service.check_bag_root(args.record) if args.record else None
    live = None
    if args.foxglove is not None:
        live = ros.live.LiveServer(args.foxglove)
        print(f"Foxglove live view on {live.url} (Foxglove: Open connection → Foxglove WebSocket)",
              file=sys.stderr, flush=True)
    return ros.service.ServiceRos(root, live)


__all__ = ["DEFAULT_FOXGLOVE_PORT", "RosExtraMissing", "RosRun", "add_ros_args", "prepare", "service_watcher"]
