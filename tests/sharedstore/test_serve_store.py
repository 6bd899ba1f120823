"""``owlassembly serve --store``: the service's tasks as executives on one shared cell."""

from __future__ import annotations

import pytest

from optional_extras import need
from owlassembly.sharedstore import HttpEndpoint, Replica, endpoint_urls
from owlassembly.validator import validate_plan

pytestmark = pytest.mark.xdist_group("sharedstore")
CELL = "urn:owlassembly:cell"
TOKEN = "t" * 32


def _app(oxigraph, tmp_path, **kw):
    need("fastapi")
    from fastapi.testclient import TestClient

    from owlassembly.service.app import create_app

    app = create_app(tmp_path / "journal.sqlite3", TOKEN, store=(lambda _n: HttpEndpoint(endpoint_urls(oxigraph.url)),
                                                                 CELL), **kw)
    return TestClient(app, headers={"Authorization": f"Bearer {TOKEN}"})


@pytest.mark.slow
def test_two_service_tasks_share_one_cell(oxigraph, tmp_path):
    with _app(oxigraph, tmp_path) as c:
        a = c.post("/tasks", json={"product": "car"}).json()          # loads the cell, plans
        b = c.post("/tasks", json={"product": "car"}).json()          # adopts the cell's task
        assert a["root"] == b["root"]
        ids = [a["id"], b["id"]]
        done, built, rounds = False, [], 0
        while not done and rounds < 40:
            rounds += 1
            acts = {}
            for tid in ids:
                na = c.post(f"/tasks/{tid}/next-action").json()
                if "id" in na:
                    acts[tid] = na
            assert len({na["assemblage"] for na in acts.values()}) == len(acts), "two tasks took one assemblage"
            for tid, na in acts.items():
                r = c.post(f"/tasks/{tid}/report", json={"action_id": na["id"], "success": True})
                assert r.status_code == 200, r.text
                built.append(na["assemblage"])
            done = all(c.get(f"/tasks/{tid}").json()["done"] for tid in ids)
        assert done and len(built) == len(set(built)) == 8
        assert rounds <= 7     # the two tasks worked in parallel (8 actions)
    ep = HttpEndpoint(endpoint_urls(oxigraph.url))
    r = Replica(ep, CELL)
    kb = r.open().kb
    rep = validate_plan(kb, {"target": kb.expand(r.meta_text("target")), "root": a["root"], "complete": True,
                             "steps": []})
    assert rep.valid and not rep.violations, rep.lines()
    assert not ep.ask(f"ASK {{ GRAPH <{CELL}> {{ ?x <http://owlassembly.org/ontology/store#claimedBy> ?a }} }}")


@pytest.mark.slow
def test_a_shared_task_resumes_from_the_store_after_a_restart(oxigraph, tmp_path):
    with _app(oxigraph, tmp_path) as c:
        a = c.post("/tasks", json={"product": "car"}).json()
        na = c.post(f"/tasks/{a['id']}/next-action").json()
        assert c.post(f"/tasks/{a['id']}/report", json={"action_id": na["id"], "success": True}).status_code == 200
        open_action = c.post(f"/tasks/{a['id']}/next-action").json()
    with _app(oxigraph, tmp_path) as c:           # the service restarted: the task comes back from the store
        st = c.get(f"/tasks/{a['id']}").json()
        assert st["resumed"] and not st["done"]
        r = c.post(f"/tasks/{a['id']}/report", json={"action_id": open_action["id"], "success": True})
        assert r.status_code == 409                  # the open action was forgotten (and its claims released)
        for _ in range(20):
            na = c.post(f"/tasks/{a['id']}/next-action").json()
            if "id" not in na:
                break
            assert c.post(f"/tasks/{a['id']}/report", json={"action_id": na["id"], "success": True}).status_code == 200
        assert na["done"], na
        journal = c.get(f"/tasks/{a['id']}/journal").json()
        assert journal["operations"][0]["op"] == "create"
