"""A minimal Foxglove WebSocket client for the tests (the ``websockets`` package): connect, take
the advertised channels, subscribe to all, collect messages, decode them independently of
owlassembly — CDR with the ``ros2msg`` schemas the server advertised (``rosbags``), protobuf with the
advertised file descriptors (``protobuf``)."""

from __future__ import annotations

import asyncio
import base64
import json
import struct
import time

from optional_extras import need

websockets = need("websockets")
need("google.protobuf")

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

#: the SDK speaks foxglove.sdk.v1; foxglove.websocket.v1 is the protocol's older name
SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]


async def _collect(url: str, want: set[str], deadline: float, connect_timeout: float, until_closed: bool):
    end_connect = time.monotonic() + connect_timeout
    while True:
        try:
            ws = await websockets.connect(url, subprotocols=SUBPROTOCOLS, max_size=None)
            break
        except OSError:
            if time.monotonic() > end_connect:
                raise
            await asyncio.sleep(0.2)
    channels: dict[int, dict] = {}
    subs: dict[int, dict] = {}
    got: dict[str, list[bytes]] = {}
    try:
        while time.monotonic() < deadline:
            try:
                m = await asyncio.wait_for(ws.recv(), 0.5)
            except TimeoutError:
                if not until_closed and want <= set(got):
                    break
                continue
            except websockets.ConnectionClosed:
                break
            if isinstance(m, str):
                j = json.loads(m)
                if j["op"] == "advertise":
                    new = [c for c in j["channels"] if c["id"] not in channels]
                    for c in new:
                        channels[c["id"]] = c
                        subs[len(subs) + 1] = c
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                        {"id": i, "channelId": c["id"]} for i, c in subs.items() if c in new]}))
                continue
            if m[0] == 1:   # message data: opcode, subscription id, log time, payload
                sid, _stamp = struct.unpack_from("<IQ", m, 1)
                got.setdefault(subs[sid]["topic"], []).append(bytes(m[13:]))
    finally:
        await ws.close()
    return channels, got


def collect(url: str, want: set[str], *, timeout: float = 90.0, connect_timeout: float = 60.0,
            until_closed: bool = False):
    """``(channels by topic, payloads by topic)``: subscribe to everything at ``url`` and collect
    until every topic in ``want`` has a message (or the server closes, with ``until_closed``)."""
    channels, got = asyncio.run(_collect(url, want, time.monotonic() + timeout, connect_timeout, until_closed))
    return {c["topic"]: c for c in channels.values()}, got


def decoder(channel: dict):
    """A function that decodes one payload of ``channel`` as its advertised schema says."""
    if channel["encoding"] == "cdr":
        assert channel["schemaEncoding"] == "ros2msg"
        ts = get_typestore(Stores.ROS2_JAZZY)
        name = channel["schemaName"]
        if name not in ts.types:
            ts.register(get_types_from_msg(channel["schema"], name))
        return lambda data: ts.deserialize_cdr(data, name)
    assert channel["encoding"] == "protobuf" and channel["schemaEncoding"] == "protobuf"
    fds = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(channel["schema"]))
    pool = descriptor_pool.DescriptorPool()
    for f in fds.file:
        pool.Add(f)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(channel["schemaName"]))
    return cls.FromString
