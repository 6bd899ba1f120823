"""Hostile HTTP requests to the service on 127.0.0.1: each answered with the documented status and
a JSON ``{"error": ...}`` (no traceback, no quoted file content), the journal unchanged, the server
still answering, its memory bounded."""

from __future__ import annotations

import json
import os
import sqlite3
from pathlib import Path

import pytest
from hostile_support import PEAK_MB, TOKEN, _svc, peak_rss_mb

SECRET = "SECRET-CONTENT-0815"


@pytest.fixture(scope="module")
def env(tmp_path_factory, knowrob_dir):
    d = tmp_path_factory.mktemp("hostile-bodies")
    root = d / "root"
    root.mkdir()
    (d / "secret.ttl").write_text(f"{SECRET}\n")
    (root / "bad.ttl").write_text(f"@prefix ex: <http://e/> .\nex:a ex:b {SECRET} .\n")
    os.mkfifo(root / "fifo.ttl")
    (root / "escape.ttl").symlink_to(d / "secret.ttl")
    (root / "sub").mkdir()
    s = _svc.ServerThread(_svc.create_app(d / "j.sqlite3", TOKEN, data_roots=[root, knowrob_dir]), TOKEN).start()
    with s.client() as c:
        tid = c.post("/tasks", json={"product": "car"}).json()["id"]
        action = c.post(f"/tasks/{tid}/next-action").json()["id"]
    yield {"server": s, "root": root, "dir": d, "tid": tid, "action": action, "db": d / "j.sqlite3"}
    s.stop()


def _rows(db):
    con = sqlite3.connect(db)
    try:
        return (con.execute("SELECT * FROM tasks ORDER BY id").fetchall(),
                con.execute("SELECT * FROM operations ORDER BY task_id, seq").fetchall(),
                con.execute("SELECT * FROM meta ORDER BY key").fetchall())
    finally:
        con.close()


J = {"Content-Type": "application/json"}
BIG = 2 * 1024 * 1024


def cases(e):
    tid, a, root, d = e["tid"], e["action"], e["root"], e["dir"]
    T = f"/tasks/{tid}"
    return {
        # ------------------------------------------------------------------ auth first
        "no-token-big-body": ("POST", "/tasks", {"content": b"x" * BIG, "headers": J, "token": None}, 401, None),
        "no-token-bad-json": ("POST", "/tasks", {"content": b"{nope", "headers": J, "token": None}, 401, None),
        "no-token-deep-json": ("POST", "/tasks", {"content": b"[" * 100_000, "headers": J, "token": None}, 401, None),
        "wrong-token": ("POST", "/tasks", {"json": {"product": "car"}, "token": "wrong"}, 401, None),
        "basic-auth": ("GET", "/tasks", {"headers": {"Authorization": f"Basic {TOKEN}"}, "token": None}, 401, None),
        "token-prefix": ("GET", "/tasks", {"token": TOKEN[:-1]}, 401, None),
        "no-token-delete": ("DELETE", T, {"token": None}, 401, None),
        # ------------------------------------------------------------------ size and syntax
        "body-2MiB": ("POST", "/tasks", {"content": b'{"product": "car", "x": "' + b"a" * BIG + b'"}', "headers": J},
                      413, "larger than"),
        "deep-json": ("POST", "/tasks", {"content": b"[" * 50_000 + b"]" * 50_000, "headers": J}, 422, "nests too deeply"),
        "deep-json-objects": ("POST", f"{T}/perceive", {"content": b'{"a":' * 20_000 + b"1" + b"}" * 20_000,
                                                        "headers": J}, 422, "nests too deeply"),
        "nan": ("POST", "/tasks", {"content": b'{"product": "car", "max_retries": NaN}', "headers": J}, 422, "NaN"),
        "infinity": ("POST", "/tasks", {"content": b'{"product": "car", "max_retries": Infinity}', "headers": J},
                     422, "Infinity"),
        "nan-in-pose": ("POST", f"{T}/perceive", {"content": b'{"event": {"kind": "pose-changed", "part": "car:Seat_1", '
                                                            b'"pose": {"translation": [NaN, 0, 0]}}}', "headers": J},
                        422, None),
        "nan-string-in-pose": ("POST", f"{T}/perceive", {"json": {"event": {"kind": "pose-changed", "part": "car:Seat_1",
                                                                            "pose": {"translation": ["nan", 0, 0]}}}},
                               422, None),
        "huge-number": ("POST", "/tasks", {"content": b'{"product": "car", "max_retries": 1' + b"0" * 5000 + b"}",
                                           "headers": J}, 422, None),
        "not-utf8": ("POST", "/tasks", {"content": b'{"product": "\xff\xfe"}', "headers": J}, 422, None),
        "malformed-json": ("POST", "/tasks", {"content": b"{nope", "headers": J}, 422, None),
        "empty-body": ("POST", f"{T}/report", {"content": b"", "headers": J}, 422, None),
        "json-array": ("POST", f"{T}/report", {"json": [1, 2]}, 422, None),
        "json-null": ("POST", "/tasks", {"content": b"null", "headers": J}, 422, None),
        # ------------------------------------------------------------------ unknown fields, wrong types
        "unknown-create-field": ("POST", "/tasks", {"json": {"product": "car", "admin": True}}, 422, None),
        "unknown-report-field": ("POST", f"{T}/report", {"json": {"action_id": a, "success": True, "x": 1}}, 422, None),
        "unknown-details-field": ("POST", f"{T}/report", {"json": {"action_id": a, "success": False,
                                                                   "details": {"reason": "other", "note": "x" * 10}}},
                                  422, None),
        "unknown-event-field": ("POST", f"{T}/perceive", {"json": {"event": {"kind": "part-vanished", "part": "car:Seat_1",
                                                                             "why": "gone"}}}, 422, None),
        "unknown-pose-field": ("POST", f"{T}/perceive", {"json": {"event": {"kind": "pose-changed", "part": "car:Seat_1",
                                                                            "pose": {"translation": [0, 0, 0],
                                                                                     "scale": 2}}}}, 422, None),
        "unknown-strategy-field": ("POST", f"{T}/strategy", {"json": {"iri": "x", "force": True}}, 422, None),
        "success-as-text": ("POST", f"{T}/report", {"json": {"action_id": a, "success": "true"}}, 422, None),
        "part-as-number": ("POST", f"{T}/perceive", {"json": {"event": {"kind": "part-vanished", "part": 5}}}, 422, None),
        "huge-iri": ("POST", f"{T}/strategy", {"json": {"iri": "x" * 5000}}, 422, None),
        "too-many-files": ("POST", "/tasks", {"json": {"files": ["a.ttl"] * 300, "target": "ex:X"}}, 422, None),
        "too-many-affordances": ("POST", f"{T}/perceive", {"json": {"event": {"kind": "connected", "type": "car:X",
                                                                              "affordances": ["a"] * 300}}}, 422, None),
        "max-retries-nan-text": ("POST", "/tasks", {"json": {"product": "car", "max_retries": "NaN"}}, 422, None),
        "events-timeout-nan": ("GET", f"{T}/events", {"params": {"timeout": "nan"}}, 422, None),
        "events-limit-negative": ("GET", f"{T}/events", {"params": {"limit": -1}}, 422, None),
        # ------------------------------------------------------------------ server paths
        "file-outside-roots": ("POST", "/tasks", {"json": {"files": [str(d / "secret.ttl")], "target": "ex:X"}},
                               400, "outside the data roots"),
        "etc-passwd": ("POST", "/tasks", {"json": {"files": ["/etc/passwd"], "target": "ex:X"}}, 400, "outside"),
        "proc-environ": ("POST", "/tasks", {"json": {"files": ["/proc/self/environ"], "target": "ex:X"}}, 400, "outside"),
        "dev-zero": ("POST", "/tasks", {"json": {"files": ["/dev/zero"], "target": "ex:X"}}, 400, "outside"),
        "dot-dot": ("POST", "/tasks", {"json": {"files": [f"{root}/../secret.ttl"], "target": "ex:X"}}, 400, "outside"),
        "relative-path": ("POST", "/tasks", {"json": {"files": ["../../etc/passwd"], "target": "ex:X"}}, 400, "outside"),
        "symlink-escape": ("POST", "/tasks", {"json": {"files": [str(root / "escape.ttl")], "target": "ex:X"}},
                           400, "outside"),
        "fifo": ("POST", "/tasks", {"json": {"files": [str(root / "fifo.ttl")], "target": "ex:X"}}, 400, "not a regular"),
        "directory": ("POST", "/tasks", {"json": {"files": [str(root / "sub")], "target": "ex:X"}}, 400, "directory"),
        "missing-inside": ("POST", "/tasks", {"json": {"files": [str(root / "nope.ttl")], "target": "ex:X"}},
                           400, "no such file"),
        "malformed-inside": ("POST", "/tasks", {"json": {"files": [str(root / "bad.ttl")], "target": "ex:X"}},
                             400, "malformed turtle"),
        "catalog-outside": ("POST", "/tasks", {"json": {"files": [str(root / "bad.ttl")], "target": "ex:X",
                                                        "catalog": "/etc/passwd"}}, 400, "outside"),
        "package-path-outside": ("POST", "/tasks", {"json": {"files": [str(root / "bad.ttl")], "target": "ex:X",
                                                             "package_paths": ["/"]}}, 400, "outside"),
        "nul-in-path": ("POST", "/tasks", {"json": {"files": [str(root / "a\x00b.ttl")], "target": "ex:X"}}, 400, None),
        # ------------------------------------------------------------------ unknown things
        "unknown-task": ("GET", "/tasks/../../etc/passwd", {}, 404, None),
        "unknown-task-delete": ("DELETE", "/tasks/nope", {}, 404, None),
        "unknown-route": ("POST", "/admin", {"json": {}}, 404, None),
        "wrong-method": ("PUT", "/tasks", {"json": {}}, 405, None),
    }


CASE_NAMES = sorted(cases({"tid": "t", "action": "A1", "root": Path("/r"), "dir": Path("/d")}))


@pytest.mark.parametrize("case", CASE_NAMES)
def test_hostile_request(env, case):
    method, path, kw, status, says = cases(env)[case]
    kw = dict(kw)
    token = kw.pop("token", "")
    s = env["server"]
    before = _rows(env["db"])
    base = peak_rss_mb()
    with s.client(token=token) as c:
        content = kw.get("content")
        if isinstance(content, bytes) and len(content) > 1024 * 1024:
            # answered before the body is read: announce it and send none (a whole body races
            # with the early answer, see early_answer)
            code, raw = _svc.early_answer(s.port, path, len(content), TOKEN if token == "" else token)
            assert code == status, (case, code, raw[:500])
            body, text = json.loads(raw), raw.decode("utf-8", "replace")
        else:
            r = c.request(method, path, **kw)
            assert r.status_code == status, (case, r.status_code, r.text[:500])
            body, text = r.json(), r.text
        assert isinstance(body.get("error") or body.get("detail"), (str, list)), body
        assert "Traceback" not in text and SECRET not in text
        if says:
            assert says in body["error"], (case, body["error"])
        assert c.get("/health").status_code == 200
    assert _rows(env["db"]) == before, case
    assert peak_rss_mb() - base < PEAK_MB


@pytest.mark.parametrize("length, status", [("99999999999", 413), ("abc", 400), ("-5", 400)])
def test_a_lying_content_length_is_refused_before_reading(env, length, status):
    """Raw HTTP: a declared body far over the cap is refused from the header alone (nothing is
    read); a malformed Content-Length is a 400."""
    import socket

    s = env["server"]
    before = _rows(env["db"])
    with socket.create_connection(("127.0.0.1", s.port), timeout=10) as sock:
        sock.sendall((f"POST /tasks HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {TOKEN}\r\n"
                      f"Content-Type: application/json\r\nContent-Length: {length}\r\n\r\n{{}}").encode())
        head = sock.recv(4096).decode("latin-1")
    assert head.startswith(f"HTTP/1.1 {status}"), head
    assert "Traceback" not in head
    assert _rows(env["db"]) == before
    with s.client() as c:
        assert c.get("/health").status_code == 200


def test_the_task_still_works_after_the_hostile_requests(env):
    s = env["server"]
    with s.client() as c:
        a = c.post(f"/tasks/{env['tid']}/next-action").json()
        assert a["id"] == env["action"]   # the same open action: nothing was issued meanwhile
        r = c.post(f"/tasks/{env['tid']}/report", json={"action_id": a["id"], "success": True})
        assert r.status_code == 200, r.text
        assert json.loads(r.text)["accepted"]
