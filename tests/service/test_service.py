"""The executive service over real HTTP on 127.0.0.1 (issue 6): token auth, the executive
operations, bad requests rejected without changing anything, restart-and-resume from the SQLite
journal with the same beliefs, the Server-Sent-Events timeline, the OpenAPI description."""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
import threading

import pytest

from owlassembly.loop import AssemblyTask
from owlassembly.models.sources import bundled_product
from owlassembly.service.tasks import belief_digest

MAX_STEPS = 60


def _create(c, **body) -> str:
    r = c.post("/tasks", json=body or {"product": "car"})
    assert r.status_code == 201, r.text
    return r.json()["id"]


def _state(c, tid) -> dict:
    r = c.get(f"/tasks/{tid}")
    assert r.status_code == 200, r.text
    return r.json()


def _finish(c, tid) -> list[str]:
    ids = []
    for _ in range(MAX_STEPS):
        a = c.post(f"/tasks/{tid}/next-action").json()
        if "id" not in a:
            assert a["done"], a
            return ids
        ids.append(a["id"])
        r = c.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": True})
        assert r.status_code == 200, r.text
    raise AssertionError("the task did not finish")


def _sse(lines) -> list[tuple[str, dict]]:
    """(event, data) pairs from an SSE line iterator (until the stream ends)."""
    out, event, data = [], None, []
    for line in lines:
        if line == "":
            if data:
                out.append((event or "message", json.loads("\n".join(data))))
            event, data = None, []
        elif line.startswith("event:"):
            event = line[6:].strip()
        elif line.startswith("data:"):
            data.append(line[5:].strip())
    return out


# ====================================================================================== auth
def test_health_needs_no_token_everything_else_does(server):
    with server.client(token=None) as anon:
        r = anon.get("/health")
        assert r.status_code == 200 and r.json()["status"] == "ok"
        for method, path in [("GET", "/tasks"), ("POST", "/tasks"), ("GET", "/tasks/x"),
                             ("POST", "/tasks/x/next-action"), ("GET", "/tasks/x/events"),
                             ("GET", "/openapi.json")]:
            r = anon.request(method, path, json={"product": "car"} if method == "POST" else None)
            assert r.status_code == 401, (method, path, r.status_code)
            assert "token" in r.json()["error"]
            assert r.headers["www-authenticate"] == "Bearer"
        r = anon.get("/tasks", headers={"Authorization": f"Basic {server.token}"})
        assert r.status_code == 401
    with server.client(token="wrong-token") as bad:
        assert bad.get("/tasks").status_code == 401
        assert bad.post("/tasks", json={"product": "car"}).status_code == 401
    with server.client() as ok:
        assert ok.get("/tasks").json() == {"tasks": []}  # the refused create made nothing


def test_openapi_lists_the_endpoints(client):
    spec = client.get("/openapi.json").json()
    paths = spec["paths"]
    for p in ["/health", "/tasks", "/tasks/{task_id}", "/tasks/{task_id}/next-action", "/tasks/{task_id}/report",
              "/tasks/{task_id}/perceive", "/tasks/{task_id}/strategy", "/tasks/{task_id}/plan",
              "/tasks/{task_id}/events", "/tasks/{task_id}/queries/parts", "/tasks/{task_id}/queries/why"]:
        assert p in paths, p
    assert "post" in paths["/tasks/{task_id}/report"]
    assert "text/event-stream" in json.dumps(paths["/tasks/{task_id}/events"])
    assert "HTTPBearer" in spec["components"]["securitySchemes"]


# ====================================================================================== operations
def test_bundled_car_is_driven_to_completion(client):
    tid = _create(client, product="car")
    st = _state(client, tid)
    assert not st["done"] and st["pending"] and st["timeline"][0]["kind"] == "plan"
    plan = client.get(f"/tasks/{tid}/plan").json()
    assert plan["complete"] and plan["steps"] and plan["root"] == st["root"]
    first = client.post(f"/tasks/{tid}/next-action").json()
    assert first["id"] == "A1" and first["type"] == "AssembleTwoParts" and first["grasp"] is not None
    assert {"assemblage", "connection", "part", "with_parts", "transform", "designator"} <= set(first)
    r = client.post(f"/tasks/{tid}/report", json={"action_id": "A1", "success": True}).json()
    assert r["accepted"] and "established" in r["message"] and r["changes"]
    ids = _finish(client, tid)
    assert ids[0] == "A2"
    st = _state(client, tid)
    assert st["done"] and st["account"].startswith("finished") and st["pending"] == []
    again = client.post(f"/tasks/{tid}/next-action").json()
    assert again["done"] is True and "assembled" in again["reason"]
    listed = client.get("/tasks").json()["tasks"]
    assert [t["id"] for t in listed] == [tid] and listed[0]["done"] is True
    ops = client.get(f"/tasks/{tid}/journal").json()["operations"]
    assert [o["op"] for o in ops[:3]] == ["create", "next_action", "report"]
    assert [o["seq"] for o in ops] == list(range(len(ops)))
    assert ops[-1]["digest"] == st["digest"]


def test_failures_perceptions_strategy_and_queries(client):
    tid = _create(client, product="plane")
    a = client.post(f"/tasks/{tid}/next-action").json()
    r = client.post(f"/tasks/{tid}/report",
                    json={"action_id": a["id"], "success": False, "details": {"reason": "grasp-slip"}}).json()
    assert r["accepted"] and "retry" in r["message"]
    b = client.post(f"/tasks/{tid}/next-action").json()
    assert b["assemblage"] == a["assemblage"] and b["attempt"] == 2
    r = client.post(f"/tasks/{tid}/perceive",
                    json={"event": {"kind": "part-appeared", "part": "SpareBolt", "type": "plane:Bolt"}})
    # the plan is complete: the spare changes nothing in it (no replan), but it is in the beliefs
    assert r.status_code == 200 and not r.json()["replanned"] and r.json()["changes"]
    assert "the plan still holds" in r.json()["message"]
    r = client.post(f"/tasks/{tid}/perceive", json={"event": {"kind": "pose-changed", "part": "plane:Bolt_1",
                                                              "pose": {"translation": [0, 0, 0.1]}}})
    assert r.status_code == 200 and "moved" in r.json()["message"]
    st = _state(client, tid)
    r = client.post(f"/tasks/{tid}/strategy", json={"iri": st["spec"]["strategy"] or
                                                    "http://owlassembly.org/ontology/agenda#DefaultAssemblyStrategy"})
    assert r.status_code == 200, r.text
    kinds = [e["kind"] for e in _state(client, tid)["timeline"]]
    assert {"plan", "action", "failure", "perceive", "strategy", "replan"} <= set(kinds)
    # queries over the beliefs
    parts = client.get(f"/tasks/{tid}/queries/parts", params={"recursive": True})
    assert parts.status_code == 200 and parts.json()["query"] == "parts" and parts.json()["parts"]
    why = client.get(f"/tasks/{tid}/queries/why")
    assert why.status_code == 200 and why.json()["query"] == "why"
    r = client.get(f"/tasks/{tid}/queries/parts", params={"assemblage": "plane:NoSuchThing"})
    assert r.status_code == 400 and "NoSuchThing" in r.json()["error"]
    r = client.post(f"/tasks/{tid}/report", json={"action_id": b["id"], "success": True})
    assert r.status_code == 200 and "established" in r.json()["message"]


# ====================================================================================== rejected requests
def test_bad_requests_are_rejected_and_change_nothing(client):
    tid = _create(client, product="car")
    a = client.post(f"/tasks/{tid}/next-action").json()
    before = _state(client, tid)

    def unchanged():
        now = _state(client, tid)
        for k in ("digest", "store_size", "operations", "timeline", "open_actions", "issued", "failures", "pending"):
            assert now[k] == before[k], k

    bad = [
        # malformed bodies: 422
        (("post", f"/tasks/{tid}/report"), {"content": b"{not json", "headers": {"Content-Type": "application/json"}}, 422),
        (("post", f"/tasks/{tid}/report"), {"json": {"success": True}}, 422),
        (("post", f"/tasks/{tid}/report"), {"json": {"action_id": a["id"], "success": "maybe"}}, 422),
        (("post", f"/tasks/{tid}/report"), {"json": {"action_id": a["id"], "success": True, "extra": 1}}, 422),
        (("post", f"/tasks/{tid}/perceive"), {"json": {"kind": "part-vanished"}}, 422),
        (("post", f"/tasks/{tid}/perceive"), {"json": {"event": {"kind": "pose-changed", "part": "car:Seat_1",
                                                                  "pose": {"translation": [1, 2]}}}}, 422),
        (("post", f"/tasks/{tid}/strategy"), {"json": {}}, 422),
        (("post", "/tasks"), {"json": {"product": "car", "files": ["x.owl"]}}, 422),
        (("post", "/tasks"), {"json": {"product": "submarine"}}, 422),
        (("post", "/tasks"), {"json": {"files": ["x.owl"]}}, 422),
        # conflicts with the beliefs: 409
        (("post", f"/tasks/{tid}/report"), {"json": {"action_id": "A99", "success": True}}, 409),
        (("post", f"/tasks/{tid}/report"), {"json": {"action_id": a["id"], "success": False,
                                                      "details": {"reason": "gremlins"}}}, 409),
        # a wrong-variant failure without actual_type: the engine raises half-way; still nothing changes
        (("post", f"/tasks/{tid}/report"), {"json": {"action_id": a["id"], "success": False,
                                                      "details": {"reason": "wrong-variant"}}}, 409),
        (("post", f"/tasks/{tid}/perceive"), {"json": {"event": {"kind": "teleported", "part": "car:Seat_1"}}}, 409),
        (("post", f"/tasks/{tid}/perceive"), {"json": {"event": {"kind": "part-vanished", "part": "car:Nope"}}}, 409),
        (("post", f"/tasks/{tid}/perceive"), {"json": {"event": {"kind": "connected", "type": "car:Nope",
                                                                  "affordances": []}}}, 409),
        # bad input: 400; unknown task: 404
        (("post", f"/tasks/{tid}/strategy"), {"json": {"iri": "http://example.org/NoStrategy"}}, 400),
        (("post", "/tasks"), {"json": {"files": ["/nonexistent/x.owl"], "target": "ex:X"}}, 400),
        (("post", "/tasks"), {"json": {"product": "car", "target": "car:NoSuchClass"}}, 400),
        (("get", "/tasks/nosuchtask"), {}, 404),
        (("post", "/tasks/nosuchtask/next-action"), {}, 404),
    ]
    for (method, path), kw, status in bad:
        r = client.request(method.upper(), path, **kw)
        assert r.status_code == status, (path, kw, r.status_code, r.text)
        assert r.json()["error"], r.text
        unchanged()
    r = client.post(f"/tasks/{tid}/report", json={"action_id": "A99", "success": True})
    assert "unknown action id" in r.json()["error"]
    r = client.post(f"/tasks/{tid}/perceive", json={"event": {"kind": "teleported"}})
    assert "unknown perception kind" in r.json()["error"]
    assert [t["id"] for t in client.get("/tasks").json()["tasks"]] == [tid]
    # the open action can still be reported, once
    assert client.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": True}).status_code == 200
    r = client.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": True})
    assert r.status_code == 409 and "already reported" in r.json()["error"]


# ====================================================================================== restart and resume
SCRIPT = [
    ("next_action", {}),
    ("report", {"action_id": "A1", "success": True}),
    ("next_action", {}),
    ("report", {"action_id": "A2", "success": False, "details": {"reason": "grasp-slip"}}),
    ("perceive", {"event": {"kind": "part-appeared", "part": "SpareWheel", "type": "car:Wheel"}}),
    ("next_action", {}),
    ("report", {"action_id": "A3", "success": True}),
]


def _http(c, tid, op, args):
    path = {"next_action": "next-action", "report": "report", "perceive": "perceive"}[op]
    r = c.post(f"/tasks/{tid}/{path}", json=args if op != "next_action" else None)
    assert r.status_code == 200, r.text
    return r.json()


def _reference():
    """The same operations in process, without the service: what the task would do next."""
    kb, target, strategy = bundled_product("car")
    base = frozenset(kb.store.match())
    t = AssemblyTask(kb, target, strategy=strategy)
    for op, args in SCRIPT:
        if op == "next_action":
            t.next_action()
        elif op == "report":
            t.report(args["action_id"], args["success"], args.get("details"))
        else:
            t.perceive(args["event"])
    digest = belief_digest(kb, base)
    nxt = t.next_action()
    return digest, nxt.id, kb.text(nxt.action.assemblage)


@pytest.mark.slow
def test_restart_and_resume_keeps_the_beliefs(start_server, tmp_path):
    db = tmp_path / "tasks.sqlite3"
    a = start_server(db)
    with a.client() as c:
        tid = _create(c, product="car")
        other = _create(c, product="plane")
        for i, (op, args) in enumerate(SCRIPT):
            _http(c, tid, op, args)
            if i == 2:  # rejected requests in between leave no trace in the beliefs or the journal
                for body in ({"action_id": "A2", "success": False, "details": {"reason": "wrong-variant"}},
                             {"action_id": "A7", "success": True}):
                    assert c.post(f"/tasks/{tid}/report", json=body).status_code == 409
                assert c.post(f"/tasks/{tid}/perceive", json={"event": {"kind": "x"}}).status_code == 409
        before = _state(c, tid)
    a.stop()

    ref_digest, ref_id, ref_assemblage = _reference()
    assert before["digest"] == ref_digest

    b = start_server(db)
    with b.client() as c:
        assert {t["id"] for t in c.get("/tasks").json()["tasks"]} == {tid, other}
        after = _state(c, tid)
        assert after["resumed"] is True
        for k in ("digest", "store_size", "pending", "assemblages", "issued", "open_actions", "failures",
                  "timeline", "account", "done", "operations", "root"):
            assert after[k] == before[k], k
        nxt = c.post(f"/tasks/{tid}/next-action").json()
        assert (nxt["id"], nxt["assemblage"]) == (ref_id, ref_assemblage)
        c.post(f"/tasks/{tid}/report", json={"action_id": nxt["id"], "success": True}).raise_for_status()
        _finish(c, tid)
        assert _state(c, tid)["done"]
        assert _state(c, other)["resumed"] and not _state(c, other)["done"]
        final = _state(c, tid)
    b.stop()

    # a new process (another hash seed) resumes the finished task to the same digest
    code = ("import sys, json; from owlassembly.service import Journal, TaskManager; "
            "m = TaskManager(Journal(sys.argv[1])); live = m.get(sys.argv[2]); "
            "print(json.dumps([live.digest, live.task.done()]))")
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code, str(db), tid], capture_output=True, text=True,
                         timeout=60, env=env)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) == [final["digest"], True]


def test_resume_refuses_a_journal_that_does_not_replay(start_server, tmp_path):
    db = tmp_path / "tasks.sqlite3"
    a = start_server(db)
    with a.client() as c:
        tid = _create(c, product="car")
        for op, args in SCRIPT[:2]:
            _http(c, tid, op, args)
    a.stop()
    con = sqlite3.connect(db)
    with con:
        con.execute("UPDATE operations SET digest='0000' WHERE task_id=? AND seq=2", (tid,))
    con.close()
    b = start_server(db)
    with b.client() as c:
        r = c.get(f"/tasks/{tid}")
        assert r.status_code == 409
        assert "cannot resume" in r.json()["error"] and "digest" in r.json()["error"]
        r = c.post(f"/tasks/{tid}/next-action")
        assert r.status_code == 409
        assert [t["id"] for t in c.get("/tasks").json()["tasks"]] == [tid]
        ops = c.get(f"/tasks/{tid}/journal").json()["operations"]
        assert len(ops) == 3  # nothing was appended to the refused task


@pytest.mark.slow
def test_ontology_files_task_resumes(start_server, tmp_path, knowrob_dir):
    """A task on ontology files with package paths (the KnowRob plane), resumed after a restart."""
    db = tmp_path / "tasks.sqlite3"
    body = {"files": [str(knowrob_dir / "knowrob_assembly/owl/battat_airplane_test.owl")],
            "package_paths": [str(knowrob_dir)], "target": "bt:BattatPlaneBody"}
    a = start_server(db)
    with a.client() as c:
        tid = _create(c, **body)
        x = c.post(f"/tasks/{tid}/next-action").json()
        c.post(f"/tasks/{tid}/report", json={"action_id": x["id"], "success": True}).raise_for_status()
        before = _state(c, tid)
        assert before["spec"]["files"] == body["files"]
    a.stop()
    b = start_server(db)
    with b.client() as c:
        after = _state(c, tid)
        assert after["resumed"] and after["digest"] == before["digest"] and after["pending"] == before["pending"]
        y = c.post(f"/tasks/{tid}/next-action").json()
        assert y["id"] == "A2"


# ====================================================================================== events
def test_events_stream_yields_timeline_entries(client):
    tid = _create(client, product="car")
    for _ in range(2):
        a = client.post(f"/tasks/{tid}/next-action").json()
        client.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": True}).raise_for_status()
    n = len(_state(client, tid)["timeline"])
    assert n >= 5
    with client.stream("GET", f"/tasks/{tid}/events", params={"limit": 3, "timeout": 10}) as r:
        assert r.status_code == 200 and r.headers["content-type"].startswith("text/event-stream")
        evs = _sse(r.iter_lines())
    assert [e for e, _ in evs] == ["timeline"] * 3 + ["end"]
    assert [d["index"] for _, d in evs[:3]] == [0, 1, 2] and evs[0][1]["kind"] == "plan"
    assert evs[-1][1] == {"reason": "limit", "sent": 3}

    # live: a client waits from the end of the timeline; an action is issued; the event arrives
    got: list = []

    def listen():
        with client.stream("GET", f"/tasks/{tid}/events",
                           params={"since": n, "limit": 1, "timeout": 10, "kinds": "action"}) as resp:
            got.extend(_sse(resp.iter_lines()))

    th = threading.Thread(target=listen)
    th.start()
    import time
    time.sleep(0.3)
    a = client.post(f"/tasks/{tid}/next-action").json()
    th.join(15)
    assert not th.is_alive()
    assert got[0][0] == "timeline" and got[0][1]["kind"] == "action" and got[0][1]["data"]["id"] == a["id"]
    assert got[-1][1]["reason"] == "limit"

    # bounded by time when nothing happens
    with client.stream("GET", f"/tasks/{tid}/events", params={"since": 10_000, "timeout": 0.3}) as r:
        evs = _sse(r.iter_lines())
    assert evs == [("end", {"reason": "timeout", "sent": 0})]
    assert client.get("/tasks/nope/events").status_code == 404
    assert client.get(f"/tasks/{tid}/events", params={"limit": 0}).status_code == 422


# ====================================================================================== the CLI
def test_serve_refuses_a_remote_bind_without_allow_remote(capsys):
    from owlassembly.cli import main
    from owlassembly.cli.serve import is_loopback

    assert main(["serve", "--host", "0.0.0.0", "--token", "x"]) == 2
    assert "--allow-remote" in capsys.readouterr().err
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("::1")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.2") and not is_loopback("example.org")


@pytest.mark.slow
def test_serve_command_prints_a_generated_token_and_serves(tmp_path):
    import socket

    import httpx

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = {k: v for k, v in os.environ.items() if k != "OWLASSEMBLY_TOKEN"}
    proc = subprocess.Popen([sys.executable, "-m", "owlassembly", "serve", "--port", str(port),
                             "--db", str(tmp_path / "j.sqlite3")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stdout.readline()
        assert line.startswith("token: "), line
        token = line.split(": ", 1)[1].strip()
        import time
        deadline = time.monotonic() + 20
        while True:
            try:
                r = httpx.get(f"http://127.0.0.1:{port}/health", timeout=2)
                break
            except httpx.TransportError:
                assert time.monotonic() < deadline and proc.poll() is None, "serve did not come up"
                time.sleep(0.05)
        assert r.status_code == 200
        assert httpx.get(f"http://127.0.0.1:{port}/tasks", timeout=5).status_code == 401
        r = httpx.get(f"http://127.0.0.1:{port}/tasks", headers={"Authorization": f"Bearer {token}"}, timeout=5)
        assert r.status_code == 200 and r.json() == {"tasks": []}
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:  # pragma: no cover
            proc.kill()
            proc.wait(5)
