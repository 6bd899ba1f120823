"""Issue 11, the service: untrusted input over real HTTP on 127.0.0.1. Server paths (data roots,
regular files, size cap, read timeout, no quoted content), auth before the body, body cap, unknown
fields, term-kind checks of perceptions and strategy switches, corrupt journals quarantined, empty
journals refused, DELETE and eviction, idempotent next-action, ``--host [::1]``."""

from __future__ import annotations

import gc
import os
import socket
import sqlite3
import subprocess
import sys
import threading
import time
import weakref

import httpx
import pytest

from owlassembly.service.journal import Journal, JournalError

A = "http://owlassembly.org/ontology/assembly#"
SECRET = "TOPSECRET-4711"


def _create(c, **body) -> str:
    r = c.post("/tasks", json=body or {"product": "car"})
    assert r.status_code == 201, r.text
    return r.json()["id"]


def _journal_rows(db) -> list:
    con = sqlite3.connect(db)
    try:
        return [con.execute("SELECT * FROM tasks ORDER BY id").fetchall(),
                con.execute("SELECT task_id, seq, op, args, result, digest FROM operations ORDER BY task_id, seq").fetchall()]
    finally:
        con.close()


@pytest.fixture
def roots(tmp_path, knowrob_dir):
    root = tmp_path / "root"
    root.mkdir()
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.ttl").write_text(f"{SECRET} is not turtle\n")
    return root, outside


@pytest.fixture
def rooted(start_server, tmp_path, roots, knowrob_dir):
    root, _outside = roots
    return start_server(tmp_path / "j.sqlite3", data_roots=[root, knowrob_dir], read_timeout=5.0)


# ====================================================================================== server paths
def test_files_outside_the_data_roots_are_refused_alike(rooted, roots, tmp_path):
    root, outside = roots
    with rooted.client() as c:
        answers = {}
        for p in [outside / "secret.ttl", outside / "nope.ttl", outside, "/etc/passwd", "/dev/zero",
                  str(root) + "/../outside/secret.ttl"]:
            r = c.post("/tasks", json={"files": [str(p)], "target": "ex:X"})
            assert r.status_code == 400, (p, r.text)
            err = r.json()["error"]
            assert SECRET not in err and "outside the data roots" in err, err
            answers[str(p)] = err.replace(os.path.abspath(p), "PATH")
        # the same answer whether the file exists, is missing or is a directory: no oracle
        assert len(set(answers.values())) == 1, answers
        (root / "link.ttl").symlink_to(outside / "secret.ttl")
        r = c.post("/tasks", json={"files": [str(root / "link.ttl")], "target": "ex:X"})
        assert r.status_code == 400 and "outside the data roots" in r.json()["error"]
        for body in ({"files": [str(root / "x.ttl")], "target": "ex:X", "catalog": str(outside / "secret.ttl")},
                     {"files": [str(root / "x.ttl")], "target": "ex:X", "package_paths": [str(outside)]}):
            r = c.post("/tasks", json=body)
            assert r.status_code == 400 and "outside the data roots" in r.json()["error"], r.text
        assert c.get("/tasks").json() == {"tasks": []}


def test_parse_errors_never_quote_file_content(rooted, roots):
    root, _ = roots
    (root / "bad.ttl").write_text(f"@prefix ex: <http://e/> .\nex:a ex:b {SECRET}-with-more .\n")
    (root / "bad.owl").write_text(f'<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
                                  f'<{SECRET}>\n</rdf:RDF>\n')
    with rooted.client() as c:
        for name in ("bad.ttl", "bad.owl"):
            r = c.post("/tasks", json={"files": [str(root / name)], "target": "ex:X"})
            assert r.status_code == 400, r.text
            err = r.json()["error"]
            assert SECRET not in err and name in err and "malformed" in err, err


@pytest.mark.slow
def test_fifos_devices_and_big_or_slow_files_are_refused(start_server, tmp_path, roots):
    root, _ = roots
    fifo = root / "pipe.ttl"
    os.mkfifo(fifo)
    (root / "big.ttl").write_bytes(b"# padding\n" * 300_000)   # 3 MB
    s = start_server(tmp_path / "j.sqlite3", data_roots=[root], max_file_bytes=1_000_000)
    with s.client() as c:
        t0 = time.monotonic()
        results = []

        def hit():
            with s.client() as cc:
                results.append(cc.post("/tasks", json={"files": [str(fifo)], "target": "ex:X"}).status_code)

        threads = [threading.Thread(target=hit) for _ in range(45)]
        for th in threads:
            th.start()
        for th in threads:
            th.join(30)
        assert results == [400] * 45
        assert time.monotonic() - t0 < 30
        assert c.get("/health").status_code == 200  # the thread pool is not exhausted
        r = c.post("/tasks", json={"files": [str(fifo)], "target": "ex:X"})
        assert "not a regular" in r.json()["error"]
        r = c.post("/tasks", json={"files": [str(root / "big.ttl")], "target": "ex:X"})
        assert r.status_code == 400 and "larger than" in r.json()["error"]
    slow = start_server(tmp_path / "j2.sqlite3", data_roots=[root], read_timeout=1e-9)
    with slow.client() as c:
        r = c.post("/tasks", json={"files": [str(root / "big.ttl")], "target": "ex:X"})
        assert r.status_code == 400 and "took longer than" in r.json()["error"], r.text


def test_a_huge_literal_is_a_400_not_a_500(rooted, roots):
    root, _ = roots
    (root / "lit.ttl").write_text('<http://e/a> <http://e/b> "' + "y" * (17 * 1024 * 1024) + '" .\n')
    with rooted.client() as c:
        r = c.post("/tasks", json={"files": [str(root / "lit.ttl")], "target": "ex:X"})
        assert r.status_code == 400 and "literal" in r.json()["error"] and "yyyy" not in r.json()["error"]
        assert c.get("/health").status_code == 200


@pytest.mark.slow
def test_files_inside_the_roots_still_work(rooted, knowrob_dir):
    with rooted.client() as c:
        tid = _create(c, files=[str(knowrob_dir / "knowrob_assembly/owl/battat_airplane_test.owl")],
                      package_paths=[str(knowrob_dir)], target="bt:BattatPlaneBody")
        assert c.post(f"/tasks/{tid}/next-action").json()["id"] == "A1"


# ====================================================================================== bodies
def test_auth_comes_before_the_body(server, early):
    big = 2 * 1024 * 1024
    # without a token: 401 before the body is read
    status, body = early(server.port, "/tasks", big, None)
    assert status == 401 and b"error" in body
    with server.client(token=None) as anon:
        for content in (b"{not json", b"[" * 50_000):  # whole small bodies: the same answer
            r = anon.post("/tasks", content=content, headers={"Content-Type": "application/json"})
            assert r.status_code == 401 and r.headers["www-authenticate"] == "Bearer", r.text
    # with a token, a body announced over the cap is refused before it is read
    status, body = early(server.port, "/tasks", big, server.token)
    assert status == 413 and b"larger than" in body
    # no Content-Length: the cap holds on a streamed body too (exactly one byte over the cap is
    # sent, so the server has read all of it when it answers)
    from owlassembly.limits import MAX_BODY_BYTES
    head = (f"POST /tasks HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
            f"Authorization: Bearer {server.token}\r\nTransfer-Encoding: chunked\r\n\r\n").encode()
    with socket.create_connection(("127.0.0.1", server.port), timeout=10) as sock:
        sock.sendall(head)
        left = MAX_BODY_BYTES + 1
        while left:
            n = min(left, 65536)
            sock.sendall(b"%x\r\n" % n + b" " * n + b"\r\n")
            left -= n
        data = b""
        while b"\r\n\r\n" not in data:
            chunk = sock.recv(65536)
            assert chunk, "the server closed the connection without an answer"
            data += chunk
    assert data.split(b" ", 2)[1] == b"413"
    with server.client() as c:
        r = c.post("/tasks", content=b'{"product": "car", "x": "' + b"a" * 64 + b'"}',
                   headers={"Content-Type": "application/json"})
        assert r.status_code == 422  # under the cap: read, and refused for the unknown field
        assert c.get("/tasks").json() == {"tasks": []}


def test_unknown_fields_nan_and_deep_nesting_are_422(client, server):
    tid = _create(client)
    a = client.post(f"/tasks/{tid}/next-action").json()
    before = _journal_rows(server.app.state.journal.path)
    bad = [
        (f"/tasks/{tid}/report", {"action_id": a["id"], "success": False, "details": {"reason": "other", "x": 1}}),
        (f"/tasks/{tid}/perceive", {"event": {"kind": "part-vanished", "part": "car:Seat_1", "note": "hi"}}),
        (f"/tasks/{tid}/perceive", {"event": {"kind": "pose-changed", "part": "car:Seat_1",
                                              "pose": {"translation": [0, 0, 0], "frame": "x"}}}),
        (f"/tasks/{tid}/perceive", {"event": {"kind": "pose-changed", "part": "car:Seat_1",
                                              "pose": {"translation": ["nan", 0, 0]}}}),
        ("/tasks", {"product": "car", "files_": ["x"]}),
    ]
    for path, body in bad:
        r = client.post(path, json=body)
        assert r.status_code == 422, (body, r.text)
        assert all(set(d) == {"type", "loc", "msg"} for d in r.json()["detail"])   # the input is not echoed
    for raw in (b'{"product": "car", "max_retries": NaN}', b'{"product": "car", "max_retries": Infinity}',
                b'{"event": {"kind": "pose-changed", "part": "car:Seat_1", "pose": {"translation": [-Infinity, 0, 0]}}}',
                b"[" * 50_000 + b"]" * 50_000):
        path = f"/tasks/{tid}/perceive" if b"event" in raw else "/tasks"
        r = client.post(path, content=raw, headers={"Content-Type": "application/json"})
        assert r.status_code == 422, (raw[:60], r.text)
        assert r.json()["error"].startswith("invalid request")
    assert _journal_rows(server.app.state.journal.path) == before
    assert client.get("/health").status_code == 200


# ====================================================================================== events
PLANE_BAD_EVENTS = [
    ({"kind": "part-vanished", "part": A + "hasAffordance"}, "property"),
    ({"kind": "part-vanished", "part": "plane:Bolt"}, "class"),
    ({"kind": "retyped", "part": "plane:Bolt_1", "type": "plane:ToyPlane"}, "assemblage class"),
    ({"kind": "detached", "connection": "plane:Bolt_1"}, "not a connection"),
    ({"kind": "connected", "type": A + "Assemblage", "affordances": ["plane:Bolt_1", "plane:Bolt_2"]},
     "not a connection class"),
]


def test_perceptions_and_strategies_are_checked_against_the_kind_of_term(client, server):
    tid = _create(client, product="plane")
    before = _journal_rows(server.app.state.journal.path)
    st = client.get(f"/tasks/{tid}").json()
    conn_cls = "plane:BoltOnBody"
    plan = client.get(f"/tasks/{tid}/plan").json()
    assert plan["complete"]
    events = [
        *PLANE_BAD_EVENTS,
        ({"kind": "connected", "type": "assembly:ScrewConnection", "affordances": ["plane:Bolt_1", "plane:Bolt_2"]},
         "not an affordance"),
    ]
    for ev, rule in events:
        r = client.post(f"/tasks/{tid}/perceive", json={"event": ev})
        assert r.status_code == 409, (ev, r.text)
        err = r.json()["error"]
        assert rule in err, (ev, err)
        named = ev.get("part") if ev["kind"] != "connected" else ev["type"]
        if ev["kind"] == "connected" and rule == "not an affordance":
            named = "plane:Bolt_1"
        if ev["kind"] == "detached":
            named = ev["connection"]
        assert named in err, (named, err)
    r = client.post(f"/tasks/{tid}/strategy", json={"iri": A + "Assemblage"})
    assert r.status_code == 400 and "not a strategy" in r.json()["error"], r.text
    r = client.post("/tasks", json={"product": "plane", "strategy": A + "Assemblage"})
    assert r.status_code == 400 and "not a strategy" in r.json()["error"]
    after = client.get(f"/tasks/{tid}").json()
    for k in ("digest", "store_size", "operations", "timeline"):
        assert after[k] == st[k], k
    assert _journal_rows(server.app.state.journal.path) == before
    del conn_cls


# ====================================================================================== journals
def _two_tasks(start_server, db):
    s = start_server(db)
    with s.client() as c:
        a, b = _create(c), _create(c)
        c.post(f"/tasks/{a}/next-action").raise_for_status()
        c.post(f"/tasks/{b}/next-action").raise_for_status()
    s.stop()
    return a, b


@pytest.mark.parametrize("corrupt", ["args", "spec", "spec-shape"])
def test_a_corrupt_task_is_quarantined_and_the_others_serve(start_server, tmp_path, corrupt):
    db = tmp_path / "j.sqlite3"
    a, b = _two_tasks(start_server, db)
    con = sqlite3.connect(db)
    with con:
        if corrupt == "args":
            con.execute("UPDATE operations SET args='{not json' WHERE task_id=? AND seq=1", (a,))
        elif corrupt == "spec":
            con.execute("UPDATE tasks SET spec='garbage' WHERE id=?", (a,))
        else:
            con.execute("UPDATE tasks SET spec='{\"product\": 5, \"files\": 7}' WHERE id=?", (a,))
    con.close()
    s = start_server(db)
    with s.client() as c:
        listed = {t["id"]: t for t in c.get("/tasks").json()["tasks"]}
        assert set(listed) == {a, b}
        r = c.get(f"/tasks/{a}")
        assert r.status_code == 409 and "quarantined" in r.json()["error"], r.text
        assert c.post(f"/tasks/{a}/next-action").status_code == 409
        listed = {t["id"]: t for t in c.get("/tasks").json()["tasks"]}
        assert listed[a]["quarantined"] is True and "quarantined" in listed[a]["error"]
        assert not listed[b].get("quarantined")
        assert c.get(f"/tasks/{b}").status_code == 200
        assert c.post(f"/tasks/{b}/next-action").json()["id"] == "A1"   # the open action, again
        if corrupt == "args":
            assert c.get(f"/tasks/{a}/journal").status_code == 409
        assert c.delete(f"/tasks/{a}").json() == {"deleted": a}
        assert [t["id"] for t in c.get("/tasks").json()["tasks"]] == [b]
        assert c.get(f"/tasks/{a}").status_code == 404


def test_bad_schema_version_and_empty_journals_are_refused(tmp_path, capsys):
    from owlassembly.cli import main

    db = tmp_path / "j.sqlite3"
    Journal(db).close()
    con = sqlite3.connect(db)
    with con:
        con.execute("UPDATE meta SET value='abc' WHERE key='schema_version'")
    con.close()
    with pytest.raises(JournalError, match="schema_version 'abc' is not a number"):
        Journal(db)
    assert main(["serve", "--db", str(db), "--token", "t"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "schema_version" in err and "Traceback" not in err

    zero = tmp_path / "zero.sqlite3"
    zero.write_bytes(b"")
    assert main(["serve", "--db", str(zero), "--token", "t"]) == 1
    err = capsys.readouterr().err
    assert "empty" in err and "--init" in err
    assert zero.read_bytes() == b""             # nothing was written to it
    Journal(zero, init=True).close()             # --init accepts it
    assert Journal(zero).tasks() == []


def test_an_emptied_journal_is_refused_unless_init(start_server, tmp_path):
    db = tmp_path / "j.sqlite3"
    _two_tasks(start_server, db)
    con = sqlite3.connect(db)
    with con:
        con.execute("DELETE FROM operations")
        con.execute("DELETE FROM tasks")
    con.close()
    with pytest.raises(JournalError, match="records 2 task"):
        Journal(db)
    s = start_server(db, init=True)
    with s.client() as c:
        assert c.get("/tasks").json() == {"tasks": []}
    s.stop()
    Journal(db).close()  # re-initialised: accepted from now on


# ====================================================================================== memory, idempotency
def test_delete_a_task(client, server):
    tid, other = _create(client), _create(client)
    assert client.delete(f"/tasks/{tid}").json() == {"deleted": tid}
    assert client.get(f"/tasks/{tid}").status_code == 404
    assert client.delete(f"/tasks/{tid}").status_code == 404
    assert [t["id"] for t in client.get("/tasks").json()["tasks"]] == [other]
    assert _journal_rows(server.app.state.journal.path)[1][0][0] == other
    with server.client(token=None) as anon:
        assert anon.delete(f"/tasks/{other}").status_code == 401
    assert client.get(f"/tasks/{other}").status_code == 200


@pytest.mark.slow
def test_idle_tasks_are_evicted_and_resume_from_the_journal(start_server, tmp_path):
    s = start_server(tmp_path / "j.sqlite3", max_live_tasks=2)
    manager = s.app.state.manager
    with s.client() as c:
        ids = [_create(c) for _ in range(3)]
        first = c.get(f"/tasks/{ids[0]}").json()
        kb_ref = weakref.ref(manager.peek(ids[0]).task.kb)
        c.get(f"/tasks/{ids[1]}")
        c.get(f"/tasks/{ids[2]}")
        loaded = {t["id"]: t["loaded"] for t in c.get("/tasks").json()["tasks"]}
        assert sum(loaded.values()) == 2 and loaded[ids[0]] is False
        gc.collect()
        assert kb_ref() is None                  # the evicted task's knowledge base is freed
        again = c.get(f"/tasks/{ids[0]}").json()
        assert again["resumed"] is True and again["digest"] == first["digest"]
        assert len(manager._live) <= 2


@pytest.mark.slow  # in `make test-slow` (CI runs both parts)
def test_next_action_is_idempotent_until_reported(start_server, tmp_path):
    db = tmp_path / "j.sqlite3"
    s = start_server(db)
    with s.client() as c:
        tid = _create(c)
        answers = [c.post(f"/tasks/{tid}/next-action").json() for _ in range(50)]
        assert {a["id"] for a in answers} == {"A1"} and answers[0] == answers[-1]
        ops = c.get(f"/tasks/{tid}/journal").json()["operations"]
        assert [o["op"] for o in ops] == ["create", "next_action"]
        c.post(f"/tasks/{tid}/report", json={"action_id": "A1", "success": True}).raise_for_status()
        assert c.post(f"/tasks/{tid}/next-action").json()["id"] == "A2"
    s.stop()
    s2 = start_server(db)
    with s2.client() as c:     # after a restart the open action is still the one answered
        assert c.post(f"/tasks/{tid}/next-action").json()["id"] == "A2"
        assert len(c.get(f"/tasks/{tid}/journal").json()["operations"]) == 4


# ====================================================================================== the CLI
@pytest.mark.slow
def test_host_in_brackets_binds_the_ipv6_loopback(tmp_path):
    from owlassembly.cli.serve import bind_host, is_loopback

    assert bind_host("[::1]") == "::1" and bind_host(" 127.0.0.1 ") == "127.0.0.1"
    assert is_loopback("[::1]") and not is_loopback("[::]")
    try:
        with socket.socket(socket.AF_INET6) as sock:
            sock.bind(("::1", 0))
            port = sock.getsockname()[1]
    except OSError:
        pytest.skip("no IPv6 loopback here")
    proc = subprocess.Popen([sys.executable, "-m", "owlassembly", "serve", "--host", "[::1]", "--port", str(port),
                             "--db", str(tmp_path / "j.sqlite3"), "--token", "t"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 30
        while True:
            try:
                r = httpx.get(f"http://[::1]:{port}/health", timeout=2)
                break
            except httpx.TransportError:
                assert proc.poll() is None, proc.stderr.read()
                assert time.monotonic() < deadline, "serve did not come up on [::1]"
                time.sleep(0.05)
        assert r.status_code == 200
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:  # pragma: no cover
            proc.kill()
            proc.wait(5)


def test_event_stream_follows_an_evicted_task_and_ends_when_it_is_deleted(start_server, tmp_path):
    s = start_server(tmp_path / "j.sqlite3", max_live_tasks=1)
    with s.client() as c:
        tid = _create(c)
        n = len(c.get(f"/tasks/{tid}").json()["timeline"])
        got: list = []

        def listen():
            with c.stream("GET", f"/tasks/{tid}/events", params={"since": n, "timeout": 20}) as resp:
                for line in resp.iter_lines():
                    got.append(line)
                    if line.startswith("data:") and len(got) > 1 and got[-2].startswith("event: end"):
                        break

        th = threading.Thread(target=listen)
        th.start()
        time.sleep(0.3)
        _create(c)                       # evicts tid (one live task at most)
        a = c.post(f"/tasks/{tid}/next-action").json()
        deadline = time.monotonic() + 10
        while not any(a["id"] in line for line in got) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert any(a["id"] in line for line in got), got
        c.delete(f"/tasks/{tid}").raise_for_status()
        th.join(15)
        assert not th.is_alive()
        assert any('"reason": "gone"' in line for line in got), got[-6:]
