"""The way back from a bag (``owlassembly perceive --from-bag DIR``): the perceptions recorded in a
rosbag2 bag, in order, to replay into a task so a recorded run can be re-planned offline.

Two shapes are read:

* ``owlassembly_msgs/msg/ExecutiveEvent`` (``/owlassembly/events`` of a recording): the entries of
  kind ``perceive``, whose ``data_json`` carries the perceived event under ``"perception"``;
* ``std_msgs/msg/String`` on a topic of the user's (``--topic``): ``data`` is one perception as
  JSON, in the shape ``POST /tasks/{id}/perceive`` takes — ``{"kind": "part-vanished", "part":
  "plane:Bolt_2"}``, ``{"kind": "pose-changed", "part": …, "pose": {"translation": [x, y, z],
  "quaternion": [x, y, z, w]}}``, … (README "Perceptions").

Message types are decoded with the definitions stored in the bag (any ROS 2 tool's recording of
those types works), with the Jazzy typestore for the standard ones.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

from rosbags.rosbag2 import Reader, ReaderError
from rosbags.typesys import get_types_from_msg

from ..errors import OwlAssemblyError
from ..loop.executive import AssemblyTask
from ..models.sources import Loaded, load_source
from .bag import read_source
from .messages import EVENT, typestore
from .scene import TOPIC_EVENTS

STRING = "std_msgs/msg/String"


class BagReadError(OwlAssemblyError, ValueError):
    """The bag cannot be read, or its perceptions are not of a known shape."""


@dataclass(frozen=True)
class RecordedPerception:
    stamp: int          # ns, the bag's log time
    topic: str
    event: dict         # the perception, as ``AssemblyTask.perceive`` takes it


def read_perceptions(path: str | os.PathLike, topic: str | None = None) -> list[RecordedPerception]:
    """The perceptions in the bag at ``path``: from ``topic`` (default ``/owlassembly/events``),
    in log-time order."""
    topic = topic or TOPIC_EVENTS
    p = Path(path)
    if not (p / "metadata.yaml").is_file():
        raise BagReadError(f"--from-bag {p}: not a rosbag2 bag (no metadata.yaml in it)")
    ts = typestore()
    out: list[RecordedPerception] = []
    try:
        with Reader(p) as r:
            conns = [c for c in r.connections if c.topic == topic]
            if not conns:
                topics = ", ".join(sorted({c.topic for c in r.connections})) or "none"
                raise BagReadError(f"--from-bag {p}: no topic {topic} in the bag (topics: {topics})")
            for c in conns:
                if c.msgtype not in (EVENT, STRING):
                    raise BagReadError(f"--from-bag {p}: {topic} is {c.msgtype}; perceptions are read from "
                                       f"{EVENT} or {STRING} (a perception as JSON)")
                if c.msgtype not in ts.types and c.msgdef.data:
                    ts.register(get_types_from_msg(c.msgdef.data, c.msgtype))
            for c, stamp, raw in r.messages(connections=conns):
                msg = ts.deserialize_cdr(raw, c.msgtype)
                ev = _perception(msg, c.msgtype, stamp)
                if ev is not None:
                    out.append(RecordedPerception(stamp, c.topic, ev))
    except ReaderError as e:
        raise BagReadError(f"--from-bag {p}: the bag cannot be read: {e}") from None
    return out


def _perception(msg, msgtype: str, stamp: int) -> dict | None:
    where = f"the message at {stamp} ns"
    if msgtype == EVENT:
        if msg.kind != "perceive":
            return None
        try:
            data = json.loads(msg.data_json or "{}")
        except json.JSONDecodeError as e:
            raise BagReadError(f"{where}: data_json is not JSON ({e})") from None
        ev = data.get("perception") if isinstance(data, dict) else None
        if not isinstance(ev, dict):
            raise BagReadError(f"{where}: a perceive event without its perception (recorded by an older "
                               "owlassembly?)")
        return ev
    try:
        ev = json.loads(msg.data)
    except json.JSONDecodeError as e:
        raise BagReadError(f"{where}: std_msgs/String data is not a perception as JSON ({e})") from None
    if not isinstance(ev, dict) or not isinstance(ev.get("kind"), str):
        raise BagReadError(f"{where}: a perception is a JSON object with a 'kind', got {msg.data[:200]!r}")
    return ev


def recorded_model(path: str | os.PathLike, *, target: str | None = None, strategy: str | None = None) -> Loaded:
    """The model a bag was recorded with (its ``owlassembly.source``), loaded."""
    src = read_source(path) or {}
    if not (src.get("product") or src.get("files")):
        raise BagReadError(f"--from-bag {path}: the bag does not say which model it was recorded with; give "
                           "FILE... or --product (and --target)")
    return load_source(src.get("files") or (), product=src.get("product"),
                       package_paths=src.get("package_paths") or None, catalog=src.get("catalog"),
                       target=target or src.get("target"), strategy=strategy or src.get("strategy"))


def replay(task: AssemblyTask, recorded: list[RecordedPerception]) -> list[dict]:
    """Feed the perceptions to the task in order; one result each (a rejected one is reported and
    the replay goes on): ``{stamp, perception, accepted, replanned, message}``."""
    out: list[dict] = []
    for rp in recorded:
        try:
            res = task.perceive(dict(rp.event))
            out.append({"stamp": rp.stamp, "perception": rp.event, "accepted": True, "replanned": res.replanned,
                        "message": res.message})
        except OwlAssemblyError as e:
            out.append({"stamp": rp.stamp, "perception": rp.event, "accepted": False, "replanned": False,
                        "message": str(e)})
    return out


__all__ = ["BagReadError", "RecordedPerception", "read_perceptions", "recorded_model", "replay"]
