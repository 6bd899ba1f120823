"""A live view of assembly tasks in Foxglove (``simulate --foxglove``, ``serve --foxglove``): a
Foxglove WebSocket server (``foxglove-sdk``, loopback only) publishing the channels of a
recording — ``/tf``, ``/tf_static``, ``/owlassembly/markers``, ``/owlassembly/actions``,
``/owlassembly/events`` as CDR with their ROS 2 message definitions (``ros2msg`` schemas) — plus
``/owlassembly/scene``, a ``foxglove.SceneUpdate`` of the parts (a box each, coloured by state,
with a label). The latest state of every task (every frame, the markers, the scene) is published
again every second, so a viewer that connects late sees the assembly as it is.
"""

from __future__ import annotations

import errno
import socket
import threading
import time

import foxglove
from foxglove import Channel, Context, Schema
from foxglove.channels import SceneUpdateChannel
from foxglove.messages import (
    Color,
    CubePrimitive,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    TextPrimitive,
    Timestamp,
    Vector3,
)
from foxglove.messages import Pose as FPose
from foxglove.websocket import ChannelView, Client, ServerListener

from ..errors import OwlAssemblyError
from .messages import ACTION, EVENT, MARKERS, TF, Messages
from .scene import (
    COLOURS,
    FIXTURE,
    FIXTURE_BOX,
    PART_BOX,
    TOPIC_ACTIONS,
    TOPIC_EVENTS,
    TOPIC_MARKERS,
    TOPIC_SCENE,
    TOPIC_TF,
    TOPIC_TF_STATIC,
    PartView,
    Transform,
)

#: the default port (Foxglove's own default, 8765, is the service's HTTP port)
DEFAULT_PORT = 8766
HOST = "127.0.0.1"
REPUBLISH_S = 1.0


class LiveError(OwlAssemblyError, RuntimeError):
    """The live view cannot start (the port is in use or out of range)."""


def check_port(port: int, host: str = HOST) -> None:
    """Refuse a port out of range or in use before anything runs."""
    if not 0 <= port <= 65535:
        raise LiveError(f"--foxglove {port}: the port is out of range (0..65535)")
    if port == 0:
        return
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((host, port))
        except OSError as e:
            why = "is in use" if e.errno == errno.EADDRINUSE else f"cannot be bound ({e.strerror})"
            raise LiveError(f"--foxglove {port}: port {port} on {host} {why}; choose another port "
                            "(--foxglove PORT)") from None


class _Listener(ServerListener):
    """Counts the subscriptions (for :meth:`LiveServer.wait_for_client`)."""

    def __init__(self) -> None:
        self.subscribed = threading.Event()
        self.count = 0

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        self.count += 1
        self.subscribed.set()

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        self.count = max(0, self.count - 1)


def _ts(stamp: int) -> Timestamp:
    return Timestamp(sec=stamp // 1_000_000_000, nsec=stamp % 1_000_000_000)


class LiveServer:
    """One Foxglove WebSocket server for the tasks of a process; :meth:`sink` gives a task's sink."""

    def __init__(self, port: int = DEFAULT_PORT, *, name: str = "owlassembly", messages: Messages | None = None,
                 republish: float = REPUBLISH_S) -> None:
        check_port(port)
        self.msgs = messages or Messages()
        self.ctx = Context()
        self.listener = _Listener()
        try:
            self.server = foxglove.start_server(name=name, host=HOST, port=port, context=self.ctx,
                                                server_listener=self.listener)
        except Exception as e:  # the SDK raises its own error types for bind failures
            raise LiveError(f"--foxglove {port}: the Foxglove server cannot start: {e}") from None
        self.port = self.server.port
        self.channels: dict[str, Channel] = {}
        for topic, msgtype in ((TOPIC_TF, TF), (TOPIC_TF_STATIC, TF), (TOPIC_MARKERS, MARKERS),
                               (TOPIC_ACTIONS, ACTION), (TOPIC_EVENTS, EVENT)):
            msgdef, _ = self.msgs.ts.generate_msgdef(msgtype, ros_version=2)
            self.channels[topic] = Channel(topic, message_encoding="cdr", context=self.ctx,
                                           schema=Schema(name=msgtype, encoding="ros2msg", data=msgdef.encode()))
        self.scene = SceneUpdateChannel(TOPIC_SCENE, context=self.ctx)
        self.lock = threading.Lock()
        #: the latest state per task: frames, static frames, parts
        self.frames: dict[str, dict[str, Transform]] = {}
        self.static: dict[str, list[Transform]] = {}
        self.parts: dict[str, list[PartView]] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._republish, args=(republish,), name="foxglove-republish",
                                        daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        return f"ws://{HOST}:{self.port}"

    def sink(self, pace: float = 0.0) -> LiveSink:
        return LiveSink(self, pace)

    def wait_for_client(self, timeout: float) -> bool:
        """Wait until a client subscribes to a channel (True) or ``timeout`` seconds pass (False);
        then half a second more, for the client's other subscriptions."""
        ok = self.listener.subscribed.wait(timeout)
        if ok:
            time.sleep(0.5)
        return ok

    # ------------------------------------------------------------------ publishing
    def _log(self, topic: str, stamp: int, msg) -> None:
        self.channels[topic].log(self.msgs.serialize(msg), log_time=stamp)

    def publish_transforms(self, stamp: int, task: str, changed: list[Transform], static: list[Transform] | None):
        with self.lock:
            mine = self.frames.setdefault(task, {})
            for t in changed:
                mine[t.child] = t
            if static is not None:
                self.static[task] = list(static)
                for t in static:
                    mine.pop(t.child, None)
            if static is not None:
                self._log(TOPIC_TF_STATIC, stamp, self.msgs.tf(stamp, static))
            if changed:
                self._log(TOPIC_TF, stamp, self.msgs.tf(stamp, changed))

    def publish_parts(self, stamp: int, task: str, parts: list[PartView]) -> None:
        with self.lock:
            self.parts[task] = list(parts)
            self._log(TOPIC_MARKERS, stamp, self.msgs.markers(stamp, task, parts))
            self.scene.log(self.scene_update(stamp, task, parts), log_time=stamp)

    def publish(self, topic: str, stamp: int, msg) -> None:
        with self.lock:
            self._log(topic, stamp, msg)

    def scene_update(self, stamp: int, task: str, parts: list[PartView]) -> SceneUpdate:
        ents = []
        for p in parts:
            r, g, b, a = COLOURS[p.state]
            sx, sy, sz = FIXTURE_BOX if p.state == FIXTURE else PART_BOX
            origin = FPose(position=Vector3(x=0.0, y=0.0, z=0.0), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))
            above = FPose(position=Vector3(x=0.0, y=0.0, z=sz + 0.01),
                          orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))
            ents.append(SceneEntity(
                timestamp=_ts(stamp), frame_id=p.frame, id=f"{task}/{p.frame}" if task else p.frame,
                frame_locked=True,
                cubes=[CubePrimitive(pose=origin, size=Vector3(x=sx, y=sy, z=sz), color=Color(r=r, g=g, b=b, a=a))],
                texts=[TextPrimitive(pose=above, billboard=True, font_size=12.0, scale_invariant=True,
                                     color=Color(r=1.0, g=1.0, b=1.0, a=1.0), text=f"{p.label} ({p.state})")]))
        return SceneUpdate(entities=ents)

    def _republish(self, every: float) -> None:
        while not self._stop.wait(every):
            stamp = time.time_ns()
            with self.lock:
                for task, frames in self.frames.items():
                    if frames:
                        self._log(TOPIC_TF, stamp, self.msgs.tf(stamp, list(frames.values())))
                    if self.static.get(task):
                        self._log(TOPIC_TF_STATIC, stamp, self.msgs.tf(stamp, self.static[task]))
                for task, parts in self.parts.items():
                    self._log(TOPIC_MARKERS, stamp, self.msgs.markers(stamp, task, parts))
                    self.scene.log(self.scene_update(stamp, task, parts), log_time=stamp)

    def forget(self, task: str) -> None:
        with self.lock:
            self.frames.pop(task, None)
            self.static.pop(task, None)
            self.parts.pop(task, None)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.server.stop()


class LiveSink:
    """A task's sink on a :class:`LiveServer`. ``pace``: seconds to wait after each reported
    action, so a viewer can follow a simulated run (0: as fast as it runs)."""

    def __init__(self, server: LiveServer, pace: float = 0.0) -> None:
        self.server, self.pace = server, pace

    def transforms(self, stamp: int, task: str, changed: list[Transform], static: list[Transform] | None) -> None:
        self.server.publish_transforms(stamp, task, changed, static)

    def parts(self, stamp: int, task: str, parts: list[PartView]) -> None:
        self.server.publish_parts(stamp, task, parts)

    def action(self, stamp: int, task: str, record: dict) -> None:
        self.server.publish(TOPIC_ACTIONS, stamp, self.server.msgs.action(stamp, task, record))
        if self.pace > 0 and record["status"] != "issued":
            time.sleep(self.pace)

    def event(self, stamp: int, task: str, record: dict) -> None:
        self.server.publish(TOPIC_EVENTS, stamp, self.server.msgs.event(stamp, task, record))

    def close(self) -> None:
        """The task's state stays on the server (republished) until :meth:`LiveServer.forget`."""


__all__ = ["DEFAULT_PORT", "HOST", "LiveError", "LiveServer", "LiveSink", "check_port"]
