"""The robot's cycle answered by the request guard (issue 17: service throughput):
``POST /tasks/{id}/next-action`` and a valid ``POST /tasks/{id}/report`` skip FastAPI's routing, and
must answer exactly as the routes do — the same bodies and statuses for a whole task with
failures, the same errors — behind the same token and body checks."""

from __future__ import annotations

import pytest

from optional_extras import need

need("fastapi")
need("uvicorn")


def _run(server, failures: bool) -> list:
    """Every answer of one task of the car driven to the end (a few failed reports on the way)."""
    out = []
    with server.client() as c:
        r = c.post("/tasks", json={"product": "car"})
        assert r.status_code == 201
        tid = r.json()["id"]
        n = 0
        while True:
            r = c.post(f"/tasks/{tid}/next-action")
            out.append((r.status_code, r.json()))
            a = r.json()
            if "id" not in a:
                break
            n += 1
            body = ({"action_id": a["id"], "success": False, "details": {"reason": "grasp-slip"}}
                    if failures and n % 3 == 1 else {"action_id": a["id"], "success": True})
            r = c.post(f"/tasks/{tid}/report", json=body)
            out.append((r.status_code, r.json()))
            # the errors a robot may meet: the same report twice, an unknown action
            r = c.post(f"/tasks/{tid}/report", json=body)
            out.append((r.status_code, r.json()))
        r = c.post(f"/tasks/{tid}/report", json={"action_id": "A999", "success": True})
        out.append((r.status_code, r.json()))
        r = c.post("/tasks/nosuchtask/next-action")
        out.append((r.status_code, r.json()))
        r = c.post("/tasks/nosuchtask/report", json={"action_id": "A1", "success": True})
        out.append((r.status_code, r.json()))
    return out


@pytest.mark.parametrize("failures", [False, True])
def test_the_guard_answers_the_cycle_as_the_routes_do(start_server, tmp_path, failures):
    fast = start_server(tmp_path / "fast.sqlite3")
    routes = start_server(tmp_path / "routes.sqlite3", fast_cycle=False)
    got, want = _run(fast, failures), _run(routes, failures)
    assert got == want
    assert {s for s, _ in got} >= {200, 409, 404}


def test_the_fast_cycle_keeps_the_token_body_and_validation_checks(start_server, tmp_path, early):
    s = start_server(tmp_path / "j.sqlite3", max_body=4096)
    with s.client() as c:
        tid = c.post("/tasks", json={"product": "car"}).json()["id"]
        for path in (f"/tasks/{tid}/next-action", f"/tasks/{tid}/report"):
            with s.client(token=None) as anon:
                assert anon.post(path, json={"action_id": "A1", "success": True}).status_code == 401
            with s.client(token="wrong-token-0123456789") as bad:
                assert bad.post(path, json={"action_id": "A1", "success": True}).status_code == 401
            assert early(s.port, path, 10_000, s.token)[0] == 413
        a = c.post(f"/tasks/{tid}/next-action").json()
        # bodies that do not validate are the routes' 422s, with their locations
        r = c.post(f"/tasks/{tid}/report", json={"success": True})
        assert r.status_code == 422 and "body.action_id" in r.json()["error"]
        r = c.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": "yes"})
        assert r.status_code == 422
        r = c.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": True, "extra": 1})
        assert r.status_code == 422
        r = c.post(f"/tasks/{tid}/report", content=b'{"action_id": "A1", "success": NaN}',
                   headers={"Content-Type": "application/json"})
        assert r.status_code == 422
        # nothing was recorded by the refused requests; a valid report still works
        ops = c.get(f"/tasks/{tid}/journal").json()["operations"]
        assert [o["op"] for o in ops] == ["create", "next_action"]
        r = c.post(f"/tasks/{tid}/report", json={"action_id": a["id"], "success": True})
        assert r.status_code == 200 and r.json()["accepted"] is True
