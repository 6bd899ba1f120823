"""ROS 2 messages of an assembly run, built and CDR-serialised with ``rosbags`` (the ``ros`` extra).

Standard types: ``tf2_msgs/msg/TFMessage`` (``/tf``, ``/tf_static``) and
``visualization_msgs/msg/MarkerArray`` (``/owlassembly/markers``), as ROS 2 Jazzy defines them.
The project's own types, registered in every bag (their definitions are stored with the
connections, so any tool that reads message definitions from the bag decodes them):

* ``owlassembly_msgs/msg/Action`` (``/owlassembly/actions``): an action designator issued or its
  outcome;
* ``owlassembly_msgs/msg/ExecutiveEvent`` (``/owlassembly/events``): one entry of the executive's
  timeline (plans, replans, outcomes, retries, perceptions, ...).
"""

from __future__ import annotations

import json
from typing import Literal

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from .scene import COLOURS, FIXTURE, FIXTURE_BOX, PART_BOX, PartView, Transform

#: visualization_msgs/msg/Marker constants
CUBE, MESH_RESOURCE, ADD = 1, 10, 0
#: the ROS 2 distribution whose message definitions the bags use (rosbag2 format version 9)
STORE = Stores.ROS2_JAZZY
BAG_VERSION: Literal[9] = 9

ACTION = "owlassembly_msgs/msg/Action"
EVENT = "owlassembly_msgs/msg/ExecutiveEvent"
TF = "tf2_msgs/msg/TFMessage"
MARKERS = "visualization_msgs/msg/MarkerArray"

ACTION_MSG = """\
# An action designator of the executive (owlassembly): issued, or its reported outcome.
std_msgs/Header header
# the service's task id (empty for owlassembly simulate)
string task
# the action id (A1, A2, ...) and the attempt (1 = first try)
string id
uint32 attempt
# issued, succeeded or failed
string status
# empty while issued; ok, or the failure reason (grasp-slip, part-missing, wrong-variant, ...)
string outcome
bool replanned
string message
# AssembleTwoParts or Detach
string type
string assemblage
string connection
string part
string[] with_parts
# the designator in the paper's notation, and the whole designator as JSON
string designator
string json
"""

EVENT_MSG = """\
# One entry of the executive's timeline (owlassembly): plan, replan, action, success, failure,
# retry, gave-up, perceive, substitute, repair, strategy, detached, blocked, frames.
std_msgs/Header header
# the service's task id (empty for owlassembly simulate)
string task
# position in the task's timeline
uint32 index
string kind
string text
# the operation that logged it: next_action, report, perceive, switch_strategy (empty: at start)
string operation
# the entry's data as JSON; a perception carries the perceived event under "perception"
string data_json
"""


def typestore() -> Typestore:
    """The Jazzy typestore with the project's message types registered."""
    ts = get_typestore(STORE)
    ts.register({**get_types_from_msg(ACTION_MSG, ACTION), **get_types_from_msg(EVENT_MSG, EVENT)})
    return ts


class Messages:
    """Builds the run's messages in one typestore and serialises them to CDR."""

    def __init__(self, ts: Typestore | None = None) -> None:
        self.ts = ts or typestore()
        T = self.ts.types
        self.Time, self.Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
        self.Duration = T["builtin_interfaces/msg/Duration"]
        self.TransformStamped, self.Transform = T["geometry_msgs/msg/TransformStamped"], T["geometry_msgs/msg/Transform"]
        self.Vector3, self.Quaternion = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]
        self.Point, self.Pose = T["geometry_msgs/msg/Point"], T["geometry_msgs/msg/Pose"]
        self.TFMessage, self.Marker, self.MarkerArray = T[TF], T["visualization_msgs/msg/Marker"], T[MARKERS]
        self.ColorRGBA = T["std_msgs/msg/ColorRGBA"]
        self.CompressedImage, self.MeshFile = T["sensor_msgs/msg/CompressedImage"], T["visualization_msgs/msg/MeshFile"]
        self.Action, self.Event = T[ACTION], T[EVENT]

    def header(self, stamp: int, frame: str = ""):
        return self.Header(stamp=self.Time(sec=stamp // 1_000_000_000, nanosec=stamp % 1_000_000_000), frame_id=frame)

    def serialize(self, msg) -> bytes:
        return bytes(self.ts.serialize_cdr(msg, msg.__msgtype__))

    # ------------------------------------------------------------------ builders
    def tf(self, stamp: int, transforms: list[Transform]):
        out = []
        for t in transforms:
            (x, y, z), (qx, qy, qz, qw) = t.pose.translation, t.pose.quaternion
            out.append(self.TransformStamped(
                header=self.header(stamp, t.parent), child_frame_id=t.child,
                transform=self.Transform(translation=self.Vector3(x=x, y=y, z=z),
                                         rotation=self.Quaternion(x=qx, y=qy, z=qz, w=qw))))
        return self.TFMessage(transforms=out)

    def markers(self, stamp: int, task: str, parts: list[PartView]):
        """One marker per part, in the part's own frame (frame-locked): the class's mesh where the
        model names one, else a box; coloured by state."""

        ms = []
        for i, p in enumerate(parts):
            r, g, b, a = COLOURS[p.state]
            mesh = p.mesh is not None
            sx, sy, sz = (1.0, 1.0, 1.0) if mesh else (FIXTURE_BOX if p.state == FIXTURE else PART_BOX)
            ms.append(self.Marker(
                header=self.header(stamp, p.frame), ns=task or "owlassembly", id=i,
                type=MESH_RESOURCE if mesh else CUBE, action=ADD,
                pose=self.Pose(position=self.Point(x=0.0, y=0.0, z=0.0),
                               orientation=self.Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)),
                scale=self.Vector3(x=sx, y=sy, z=sz), color=self.ColorRGBA(r=r, g=g, b=b, a=a),
                lifetime=self.Duration(sec=0, nanosec=0), frame_locked=True, points=[], colors=[],
                texture_resource="",
                texture=self.CompressedImage(header=self.header(0), format="", data=np.zeros(0, dtype=np.uint8)),
                uv_coordinates=[], text=f"{p.label} ({p.state})", mesh_resource=p.mesh or "",
                mesh_file=self.MeshFile(filename="", data=np.zeros(0, dtype=np.uint8)),
                mesh_use_embedded_materials=False))
        return self.MarkerArray(markers=ms)

    def action(self, stamp: int, task: str, rec: dict):
        d = rec["designator"]
        return self.Action(
            header=self.header(stamp), task=task, id=rec["id"], attempt=int(rec["attempt"]), status=rec["status"],
            outcome=rec["outcome"], replanned=bool(rec["replanned"]), message=rec["message"],
            type=d.get("type", ""), assemblage=d.get("assemblage", ""), connection=d.get("connection", ""),
            part=d.get("part", ""), with_parts=list(d.get("with_parts") or d.get("from_parts") or []),
            designator=d.get("designator", ""), json=json.dumps(d, sort_keys=True))

    def event(self, stamp: int, task: str, rec: dict):
        return self.Event(header=self.header(stamp), task=task, index=int(rec["index"]), kind=rec["kind"],
                          text=rec["text"], operation=rec["operation"], data_json=json.dumps(rec["data"], sort_keys=True))


__all__ = ["ACTION", "ACTION_MSG", "BAG_VERSION", "EVENT", "EVENT_MSG", "MARKERS", "STORE", "TF", "Messages",
           "typestore"]
