"""A rosbag2 recording of an assembly run (``simulate --record DIR``, ``serve --record DIR``):
a directory with ``metadata.yaml`` and one MCAP file of CDR messages, written with ``rosbags``.

Topics: ``/tf`` and ``/tf_static`` (``tf2_msgs/msg/TFMessage``; fixtures posed in the world are
static, latched), ``/owlassembly/markers`` (``visualization_msgs/msg/MarkerArray``),
``/owlassembly/actions`` and ``/owlassembly/events`` (the project's types, see :mod:`.messages`).
The bag's ``custom_data`` names the run's source (``owlassembly.source``: product or files,
target, strategy) so ``owlassembly perceive --from-bag`` can load the same model.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import yaml
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError

from .. import __version__
from ..errors import OwlAssemblyError
from .messages import ACTION, BAG_VERSION, EVENT, MARKERS, TF, Messages
from .scene import TOPIC_ACTIONS, TOPIC_EVENTS, TOPIC_MARKERS, TOPIC_TF, TOPIC_TF_STATIC, PartView, Transform

SOURCE_KEY = "owlassembly.source"


class RecordError(OwlAssemblyError, ValueError):
    """The recording cannot be written where asked (the directory exists and is not empty, or it
    cannot be created)."""


def _qos(durability: QosDurability, depth: int) -> Qos:
    zero = QosTime(0, 0)
    return Qos(QosHistory.KEEP_LAST, depth, QosReliability.RELIABLE, durability, zero, zero,
               QosLiveliness.AUTOMATIC, zero, False)


def check_record_dir(path: str | os.PathLike, what: str = "--record") -> Path:
    """The bag directory ``path`` (to be created): refuse an existing file or non-empty directory
    and a place that cannot be written, before anything runs."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise RecordError(f"{what} {p}: a file of that name exists; give a new directory (a rosbag2 bag is a "
                          "directory)")
    if p.is_dir() and any(p.iterdir()):
        raise RecordError(f"{what} {p}: the directory exists and is not empty; give a new directory "
                          "(a recording never overwrites)")
    parent = (p if p.is_dir() else p.parent).resolve()
    ancestor = parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir() or not os.access(ancestor, os.W_OK | os.X_OK):
        raise RecordError(f"{what} {p}: {ancestor} cannot be written")
    return p


class BagSink:
    """Writes what a :class:`~owlassembly.ros.scene.TaskWatch` hands it into a new rosbag2 bag."""

    def __init__(self, path: str | os.PathLike, *, source: dict | None = None, messages: Messages | None = None) -> None:
        p = check_record_dir(path)
        if p.is_dir():
            p.rmdir()   # an empty directory: rosbags creates it itself
        self.path = p
        self.msgs = messages or Messages()
        self.writer = Writer(p, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        self.writer.set_custom_data("owlassembly.version", __version__)
        if source is not None:
            self.writer.set_custom_data(SOURCE_KEY, json.dumps(source, sort_keys=True))
        try:
            self.writer.open()
        except (OSError, WriterError) as e:
            raise RecordError(f"--record {p}: cannot create the bag: {e}") from None
        ts = self.msgs.ts
        volatile, latched = _qos(QosDurability.VOLATILE, 100), _qos(QosDurability.TRANSIENT_LOCAL, 1)
        add = self.writer.add_connection
        self.conn = {
            TOPIC_TF: add(TOPIC_TF, TF, typestore=ts, offered_qos_profiles=[volatile]),
            TOPIC_TF_STATIC: add(TOPIC_TF_STATIC, TF, typestore=ts, offered_qos_profiles=[latched]),
            TOPIC_MARKERS: add(TOPIC_MARKERS, MARKERS, typestore=ts, offered_qos_profiles=[latched]),
            TOPIC_ACTIONS: add(TOPIC_ACTIONS, ACTION, typestore=ts, offered_qos_profiles=[volatile]),
            TOPIC_EVENTS: add(TOPIC_EVENTS, EVENT, typestore=ts, offered_qos_profiles=[volatile]),
        }
        self.counts = dict.fromkeys(self.conn, 0)
        self.closed = False

    def _write(self, topic: str, stamp: int, msg) -> None:
        try:
            self.writer.write(self.conn[topic], stamp, self.msgs.serialize(msg))
        except OSError as e:
            raise RecordError(f"--record {self.path}: cannot write: {e}") from None
        self.counts[topic] += 1

    def transforms(self, stamp: int, task: str, changed: list[Transform], static: list[Transform] | None) -> None:
        if static is not None:
            self._write(TOPIC_TF_STATIC, stamp, self.msgs.tf(stamp, static))
        if changed:
            self._write(TOPIC_TF, stamp, self.msgs.tf(stamp, changed))

    def parts(self, stamp: int, task: str, parts: list[PartView]) -> None:
        self._write(TOPIC_MARKERS, stamp, self.msgs.markers(stamp, task, parts))

    def action(self, stamp: int, task: str, record: dict) -> None:
        self._write(TOPIC_ACTIONS, stamp, self.msgs.action(stamp, task, record))

    def event(self, stamp: int, task: str, record: dict) -> None:
        self._write(TOPIC_EVENTS, stamp, self.msgs.event(stamp, task, record))

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self.writer.close()


def read_source(path: str | os.PathLike) -> dict | None:
    """The ``owlassembly.source`` a bag's metadata records, if any."""
    meta = Path(path) / "metadata.yaml"
    try:
        info = yaml.safe_load(meta.read_text(encoding="utf-8"))["rosbag2_bagfile_information"]
    except (OSError, yaml.YAMLError, KeyError, TypeError) as e:
        raise RecordError(f"{path}: not a rosbag2 bag ({meta}: {e})") from None
    text = (info.get("custom_data") or {}).get(SOURCE_KEY)
    try:
        return json.loads(text) if text else None
    except json.JSONDecodeError:
        return None


__all__ = ["SOURCE_KEY", "BagSink", "RecordError", "check_record_dir", "read_source"]
