"""The live Foxglove view (issue 16): ``simulate --foxglove PORT`` serves the run's channels on a
Foxglove WebSocket server on loopback; a WebSocket client subscribes and decodes messages of every
channel; a port in use is refused with exit 1."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import threading

import pytest

from optional_extras import need

need("rosbags")
need("foxglove")

from foxglove_client import collect, decoder
from test_bag import read_bag

from owlassembly.cli import main
from owlassembly.loop import AssemblyTask, simulate
from owlassembly.models.sources import load_source
from owlassembly.ros.live import LiveServer
from owlassembly.ros.scene import TaskWatch

TOPICS = {"/tf", "/tf_static", "/owlassembly/markers", "/owlassembly/actions", "/owlassembly/events",
          "/owlassembly/scene"}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def check_channels(channels: dict, got: dict, frames: set[str]) -> None:
    assert set(channels) == TOPICS
    assert set(got) >= TOPICS, f"no messages on {TOPICS - set(got)}"
    assert channels["/tf"]["schemaName"] == "tf2_msgs/msg/TFMessage"
    assert channels["/owlassembly/scene"]["schemaName"] == "foxglove.SceneUpdate"
    # every action and event; of the state topics (published at each change and every second) the
    # first and the last 10
    decoded = {t: [decoder(channels[t])(d) for d in (got[t] if t in ("/owlassembly/actions", "/owlassembly/events")
                                                     else got[t][:10] + got[t][-10:])] for t in TOPICS}
    seen = {x.child_frame_id for m in decoded["/tf"] + decoded["/tf_static"] for x in m.transforms}
    assert seen <= frames and seen
    assert all(m.markers for m in decoded["/owlassembly/markers"])
    assert all(json.loads(a.json)["designator"] == a.designator for a in decoded["/owlassembly/actions"])
    assert {a.status for a in decoded["/owlassembly/actions"]} >= {"issued", "succeeded"}
    assert {e.kind for e in decoded["/owlassembly/events"]} >= {"action", "success"}
    ents = [e for u in decoded["/owlassembly/scene"] for e in u.entities]
    assert ents and {e.frame_id for e in ents} <= frames and all(e.cubes and e.texts for e in ents)


@pytest.mark.slow
def test_simulate_foxglove_cli(tmp_path):
    """The command as a user runs it, in its own process: the client connects, subscribes, the
    run starts (--foxglove-wait) and every channel's messages decode."""
    port = free_port()
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([sys.executable, "-c", "import sys; from owlassembly.cli import main; sys.exit(main())", "simulate", "--product", "plane",
                             "--faults", "slip=0.3", "--seed", "2", "--foxglove", str(port), "--foxglove-wait", "60",
                             "--pace", "0", "--foxglove-hold", "1.5", "--record", str(tmp_path / "bag")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        channels, got = collect(f"ws://127.0.0.1:{port}", TOPICS, until_closed=True, timeout=120)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert f"ws://127.0.0.1:{port}" in err
    # the run's bag (--record) carries the same messages as the live view
    recorded = read_bag(tmp_path / "bag")
    frames = {x.child_frame_id for topic, _t, _s, m in recorded if topic in ("/tf", "/tf_static") for x in m.transforms}
    assert "gripper" in frames
    check_channels(channels, got, frames)
    events = [decoder(channels["/owlassembly/events"])(d) for d in got["/owlassembly/events"]]
    bag_events = [m for topic, _t, _s, m in recorded if topic == "/owlassembly/events"]
    assert [e.text for e in events] == [e.text for e in bag_events], "every event, live"
    assert {e.kind for e in events} >= {"plan", "failure", "success"}
    actions = [decoder(channels["/owlassembly/actions"])(d) for d in got["/owlassembly/actions"]]
    assert [a.id for a in actions] == [m.id for topic, _t, _s, m in recorded if topic == "/owlassembly/actions"]


@pytest.mark.slow  # in `make test-slow` (CI runs both parts)
def test_live_server_in_process_republishes_for_late_viewers():
    """A viewer that connects after the run still gets the state (republished every second)."""
    server = LiveServer(0)
    try:
        loaded = load_source(product="plane")
        task = AssemblyTask(loaded.kb, loaded.target)
        watch = TaskWatch(task, [server.sink()], task_id="t1")
        t = threading.Thread(target=simulate, args=(task,), kwargs={"seed": 0})
        t.start()
        t.join(timeout=120)
        watch.close()
        channels, got = collect(server.url, {"/tf", "/tf_static", "/owlassembly/markers", "/owlassembly/scene"},
                                timeout=30)
    finally:
        server.stop()
    assert {"/tf", "/tf_static", "/owlassembly/markers", "/owlassembly/scene"} <= set(got)
    f = task.beliefs.frames
    tf = decoder(channels["/tf"])(got["/tf"][-1])
    latest = {x.child_frame_id: x for x in tf.transforms}
    for name, x in latest.items():
        assert x.header.frame_id == f.parent(name)
        assert x.transform.translation.x == pytest.approx(f.pose(name).translation[0], abs=1e-9)
    markers = decoder(channels["/owlassembly/markers"])(got["/owlassembly/markers"][-1])
    assert {m.ns for m in markers.markers} == {"t1"}
    assert {m.header.frame_id for m in markers.markers} == set(f.objects())


def test_port_in_use(capsys):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        assert main(["simulate", "--foxglove", str(port)]) == 1
    err = capsys.readouterr().err
    assert f"--foxglove {port}" in err and "in use" in err and "Traceback" not in err
    assert main(["simulate", "--foxglove", "70000"]) == 2   # argparse: not a port
