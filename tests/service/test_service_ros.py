"""``serve --record DIR --foxglove`` (issue 16): each task of the service is recorded into its own
rosbag2 bag (closed when the task is finished), a failed operation records nothing, a task that
is evicted and resumed by replay keeps recording into the same bag, a restart continues in a new
bag; the live view carries the task id."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from optional_extras import need

need("rosbags")
need("foxglove")

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ros"))

from foxglove_client import collect, decoder
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from owlassembly.cli import main
from owlassembly.ros.live import LiveServer
from owlassembly.ros.service import ServiceRos

MAX_STEPS = 200


def read_bag(path: Path) -> list[tuple[str, object]]:
    ts = get_typestore(Stores.ROS2_JAZZY)
    with Reader(path) as r:
        for c in r.connections:
            if c.msgtype not in ts.types:
                ts.register(get_types_from_msg(c.msgdef.data, c.msgtype))
        return [(c.topic, ts.deserialize_cdr(raw, c.msgtype)) for c, _s, raw in r.messages()]


def drive(c, tid, fail_first: bool = False) -> None:
    failed = False
    for _ in range(MAX_STEPS):
        a = c.post(f"/tasks/{tid}/next-action").json()
        if "id" not in a:
            assert a["done"], a
            return
        if fail_first and not failed:
            failed = True
            r = c.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": False,
                                                      "details": {"reason": "grasp-slip"}})
        else:
            r = c.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": True})
        assert r.status_code == 200, r.text
    raise AssertionError("the task did not finish")


@pytest.mark.slow
def test_each_task_is_recorded_and_shown_live(start_server, tmp_path):
    bags = tmp_path / "bags"
    live = LiveServer(0)
    watcher = ServiceRos(bags, live)
    server = start_server(tmp_path / "journal.sqlite3", watcher=watcher, max_live_tasks=1)
    with server.client() as c:
        tid = c.post("/tasks", json={"product": "plane"}).json()["id"]
        a = c.post(f"/tasks/{tid}/next-action").json()
        # a rejected operation records nothing
        assert c.post(f"/tasks/{tid}/report", json={"action_id": "A99", "success": True}).status_code == 409
        assert c.post(f"/tasks/{tid}/perceive", json={"event": {"kind": "part-vanished",
                                                                 "part": "plane:Nope"}}).status_code == 409
        c.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": False,
                                             "details": {"reason": "grasp-slip"}})
        # another task evicts the first (max_live_tasks=1); it resumes by replay and records on
        other = c.post("/tasks", json={"product": "car"}).json()["id"]
        r = c.post(f"/tasks/{tid}/perceive", json={"event": {"kind": "pose-changed", "part": "plane:Nut_1",
                                                             "pose": {"translation": [0.4, 0.2, 0.003]}}})
        assert r.status_code == 200, r.text
        channels, got = collect(live.url, {"/owlassembly/markers", "/owlassembly/scene"}, timeout=30)
        drive(c, tid)
        state = c.get(f"/tasks/{tid}").json()
        assert state["done"]
        timeline = state["timeline"]
        assert c.delete(f"/tasks/{other}").status_code in (200, 204)
    markers = decoder(channels["/owlassembly/markers"])
    assert {m.ns for d in got["/owlassembly/markers"] for m in markers(d).markers} <= {tid, other}
    bag = bags / tid
    assert (bag / "metadata.yaml").is_file(), "the bag of a finished task is closed"
    msgs = read_bag(bag)
    events = [m for t, m in msgs if t == "/owlassembly/events"]
    assert {e.task for e in events} == {tid}
    assert [(e.index, e.kind, e.text) for e in events] == [(e["index"], e["kind"], e["text"]) for e in timeline]
    perceived = [json.loads(e.data_json)["perception"] for e in events if e.kind == "perceive"]
    assert perceived == [{"kind": "pose-changed", "part": "plane:Nut_1",
                          "pose": {"translation": [0.4, 0.2, 0.003]}}]
    actions = [m for t, m in msgs if t == "/owlassembly/actions"]
    assert [a.outcome for a in actions if a.status == "failed"] == ["grasp-slip"]
    assert (bags / other / "metadata.yaml").is_file(), "a deleted task's bag is closed"


@pytest.mark.slow
def test_restart_continues_in_a_new_bag(start_server, tmp_path):
    bags, db = tmp_path / "bags", tmp_path / "journal.sqlite3"
    s1 = start_server(db, watcher=ServiceRos(bags))
    with s1.client() as c:
        tid = c.post("/tasks", json={"product": "plane"}).json()["id"]
        a = c.post(f"/tasks/{tid}/next-action").json()
        c.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": True})
    s1.stop()   # the service stops: the bag is closed
    assert (bags / tid / "metadata.yaml").is_file()
    s2 = start_server(db, watcher=ServiceRos(bags))
    with s2.client() as c:
        drive(c, tid)
    s2.stop()
    first, second = read_bag(bags / tid), read_bag(bags / f"{tid}.2")
    assert [m.kind for t, m in first if t == "/owlassembly/events"][:2] == ["plan", "action"]
    kinds = [m.kind for t, m in second if t == "/owlassembly/events"]
    assert kinds and kinds[0] == "action" and "plan" not in kinds[:1]
    assert any(t == "/tf_static" for t, _m in second), "a new bag starts with the whole belief state"


def test_serve_refuses_bad_options(tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert main(["serve", "--db", str(tmp_path / "j.sqlite3"), "--record", str(afile)]) == 1
    assert "--record" in capsys.readouterr().err
    assert main(["serve", "--db", str(tmp_path / "j.sqlite3"), "--port", "9999", "--foxglove", "9999"]) == 1
    assert "--foxglove 9999 is the service's --port" in capsys.readouterr().err


@pytest.mark.slow
def test_a_failing_recording_never_fails_an_operation(start_server, tmp_path, monkeypatch, caplog):
    from owlassembly.ros import bag as bagmod

    def full(self, *a, **k):
        raise bagmod.RecordError("--record: cannot write: No space left on device")

    monkeypatch.setattr(bagmod.BagSink, "action", full)
    server = start_server(tmp_path / "journal.sqlite3", watcher=ServiceRos(tmp_path / "bags"))
    with server.client() as c:
        tid = c.post("/tasks", json={"product": "plane"}).json()["id"]
        for _ in range(3):
            a = c.post(f"/tasks/{tid}/next-action").json()
            assert c.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": True}).status_code == 200
        assert len(c.get(f"/tasks/{tid}").json()["assemblages"]) > 3
    assert "recording stopped" in caplog.text and "No space left" in caplog.text
