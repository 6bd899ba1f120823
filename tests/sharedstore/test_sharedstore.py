"""The shared world model on a SPARQL 1.1 store (issue 15): beliefs round-trip through a real
`oxigraph serve`, version conflicts are detected and resolved, nothing acknowledged is lost, two
or more executives share a cell without taking the same part, a store restarted mid-run changes
nothing, and bad stores are reported clearly (exit 1)."""

from __future__ import annotations

import json
import random
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from owlassembly import vocab as V
from owlassembly.cli import main
from owlassembly.loop.simulation import FaultSpec
from owlassembly.models import KNOWROB_PLANE_FILE, KNOWROB_PLANE_TARGET
from owlassembly.models.generate import random_product, to_yaml
from owlassembly.models.sources import load_source
from owlassembly.sharedstore import (
    CellGraphs,
    EmbeddedEndpoint,
    GraphNotFoundError,
    HttpEndpoint,
    Replica,
    StoreError,
    StoreUnavailableError,
    endpoint_urls,
    store_load,
)
from owlassembly.sharedstore.replica import StoreRaceError, canonical
from owlassembly.sharedstore.team import run_team
from owlassembly.terms import IRI, BNode
from owlassembly.validator import validate_plan
from owlassembly.vocab import ASSEMBLY_NS

pytestmark = pytest.mark.xdist_group("sharedstore")

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "docs" / "examples").glob("*.yaml"))
EST = ASSEMBLY_NS + "assemblageEstablished"
CELL = "urn:owlassembly:cell"


def http(server, **kw) -> HttpEndpoint:
    return HttpEndpoint(endpoint_urls(server.url), **kw)


def loaded_cell(ep, *, product=None, files=(), graph=CELL):
    loaded = load_source(list(files), product=product)
    store_load(ep, loaded, CellGraphs.of(graph))
    return loaded


def triples_without_bnodes(kb):
    t = kb.terms.term
    return {(canonical(t(s)), t(p), canonical(t(o))) for s, p, o in kb.store.match()
            if not any(type(t(x)) is BNode for x in (s, p, o))}


def certify(ep, graph=CELL):
    """The final beliefs in the store, read by a fresh replica, certified by the independent validator."""
    r = Replica(ep, graph)
    loaded = r.open()
    kb = loaded.kb
    root = r.meta_text("taskRoot")
    assert root is not None
    rep = validate_plan(kb, {"target": kb.expand(loaded.target), "root": root, "complete": True, "steps": []})
    assert rep.valid and not rep.violations, rep.lines()
    return r


# ------------------------------------------------------------------------------ round trip
def test_beliefs_round_trip_through_oxigraph(oxigraph):
    ep = http(oxigraph)
    loaded = loaded_cell(ep, product="car")
    r = Replica(ep, CELL)
    replica = r.open()
    assert triples_without_bnodes(replica.kb) == triples_without_bnodes(loaded.kb)
    assert len(replica.kb.store) == len(loaded.kb.store)
    assert replica.target == loaded.kb.expand(loaded.target)
    # a change committed by one replica is what a second replica reads
    kb = replica.kb
    x = kb.terms.iri("http://example.org/x")
    lit = kb.terms.literal("true", "http://www.w3.org/2001/XMLSchema#boolean")
    r.transact(lambda: kb.store.add(x, kb.terms.iri(EST), lit), what="test")
    assert r.version == 1 and r.stats.commits == 1
    other = Replica(http(oxigraph), CELL).open()
    assert (IRI("http://example.org/x"), IRI(EST), kb.terms.term(lit)) in triples_without_bnodes(other.kb)


def test_conflict_loses_version_check_refreshes_and_continues(oxigraph):
    ep_a, ep_b = http(oxigraph), http(oxigraph)
    loaded_cell(ep_a, product="car")
    a, b = Replica(ep_a, CELL, agent="a"), Replica(ep_b, CELL, agent="b")
    ka, kbb = a.open().kb, b.open().kb
    p = "http://example.org/p"
    a.transact(lambda: ka.store.add(ka.terms.iri("urn:x:1"), ka.terms.iri(p), ka.terms.literal("a")), what="a")
    calls = []

    def op():
        calls.append(len(kbb.store))
        kbb.store.add(kbb.terms.iri("urn:x:2"), kbb.terms.iri(p), kbb.terms.literal("b"))

    b.transact(op, what="b")            # computed on version 0: loses, refreshes, runs again on version 1
    assert b.stats.conflicts == 1 and b.stats.refreshes == 1 and len(calls) == 2
    assert calls[1] == calls[0] + 1      # the second run saw a's triple
    assert b.version == 2
    # nothing acknowledged is lost: both writes are in the store, and in the log
    fresh = Replica(http(oxigraph), CELL).open().kb
    got = triples_without_bnodes(fresh)
    assert (IRI("urn:x:1"), IRI(p), ka.terms.term(ka.terms.literal("a"))) in got
    assert (IRI("urn:x:2"), IRI(p), kbb.terms.term(kbb.terms.literal("b"))) in got
    rows = ep_a.select(f"SELECT ?tx WHERE {{ GRAPH <{CELL}/transactions> {{ ?tx ?p ?o }} }}")
    assert len({r["tx"]["value"] for r in rows}) == 2


@pytest.mark.slow
def test_concurrent_writers_on_one_cell_lose_nothing(oxigraph):
    """Threads writing at once: every acknowledged write is in the store and the version counts them."""
    ep0 = http(oxigraph)
    loaded_cell(ep0, product="car")
    n_agents, n_writes = 4, 8
    replicas = [Replica(http(oxigraph), CELL, agent=f"w{i}") for i in range(n_agents)]
    for r in replicas:
        r.open()

    def writer(i: int) -> None:
        r = replicas[i]
        kb = r.kb
        for j in range(n_writes):
            r.transact(lambda j=j: kb.store.add(kb.terms.iri(f"urn:w:{i}:{j}"), kb.terms.iri("urn:p"),
                                                 kb.terms.literal(str(j))), what=f"w{i}")

    threads = [threading.Thread(target=writer, args=(i,)) for i in range(n_agents)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    fresh = Replica(http(oxigraph), CELL)
    kb = fresh.open().kb
    written = {s.value for s, p, _o in triples_without_bnodes(kb) if p == IRI("urn:p")}
    assert written == {f"urn:w:{i}:{j}" for i in range(n_agents) for j in range(n_writes)}
    assert fresh.version == n_agents * n_writes


def test_two_commits_of_one_version_are_caught(oxigraph):
    """A store that applies two version-checked updates at once (agents in two processes on a store
    without serializable updates) leaves two transactions at one version: the writer that sees
    the other one stops with a clear error instead of going on over a cell holding both."""
    ep = http(oxigraph)
    loaded_cell(ep, product="car")
    r = Replica(ep, CELL)
    kb = r.open().kb
    # another process's commit of the next version, applied on the same snapshot as ours
    ep.update(f"INSERT DATA {{ GRAPH <{r.graphs.log}> {{ <urn:uuid:rival> <{V.OAS.beliefVersion}> {r.version + 1} }} }}")
    with pytest.raises(StoreRaceError, match=r"two version-checked updates.*urn:uuid:rival"):
        r.transact(lambda: kb.store.add(kb.terms.iri("urn:w"), kb.terms.iri("urn:p"), kb.terms.literal("1")))


def test_rejected_request_changes_nothing(oxigraph):
    ep = http(oxigraph)
    loaded_cell(ep, product="car")
    r = Replica(ep, CELL)
    kb = r.open().kb
    before = len(kb.store)
    bnode = kb.terms.bnode("local")
    with pytest.raises(StoreError, match="blank node"):
        r.transact(lambda: kb.store.add(bnode, kb.terms.iri("urn:p"), kb.terms.literal("x")))
    assert len(kb.store) == before and r.version == 0       # the replica rolled back too
    # one update request is atomic on the server: the failing LOAD takes the INSERT with it
    with pytest.raises(StoreError):
        ep.update(f"INSERT DATA {{ GRAPH <{CELL}> {{ <urn:a> <urn:b> <urn:c> }} }} ; "
                  "LOAD <http://127.0.0.1:9/nothing> INTO GRAPH <urn:t>")
    assert not ep.ask(f"ASK {{ GRAPH <{CELL}> {{ <urn:a> ?p ?o }} }}")


# ------------------------------------------------------------------------------ agents
def _check_team(res, agents: int, rebuilt: bool = False) -> None:
    acts = [r for r in res.records if r["kind"] == "action"]
    by_round: dict[int, list[dict]] = {}
    for r in acts:
        by_round.setdefault(r["round"], []).append(r)
    for rnd, rs in by_round.items():
        assert len({r["agent"] for r in rs}) == len(rs), f"round {rnd}: an agent acted twice"
        for i, x in enumerate(rs):
            for y in rs[i + 1:]:
                # no part is taken by two arms, and no arm builds on a part another arm moves
                assert not set(x["takes"]) & set(y["takes"]), (rnd, x, y)
                assert not set(x["takes"]) & set(y["builds_on"]), (rnd, x, y)
                assert not set(y["takes"]) & set(x["builds_on"]), (rnd, x, y)
                assert x["assemblage"] != y["assemblage"]
    built = [r["assemblage"] for r in acts if r["outcome"] == "ok" and r["type"] == "AssembleTwoParts"]
    # an assemblage is built once, unless a detach took it apart (a defective part)
    assert rebuilt or len(built) == len(set(built)), "an assemblage was established twice"
    assert res.makespan >= res.critical_path or not res.finished
    assert len(res.agents) == agents


def _team(ep, agents: int, **kw):
    return run_team(lambda _name: ep, CELL, agents=agents, **kw)


@pytest.mark.slow  # in `make test-slow` (CI runs both parts)
def test_two_agents_car_on_oxigraph_cli_and_sparql_shows_every_assemblage(oxigraph, capsys):
    code = main(["simulate", "--agents", "2", "--store", oxigraph.url, "--product", "car", "--format", "json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["finished"]
    assert out["makespan"] == out["critical_path"] == 6 and out["actions"] == 8
    assert set(out["actions_by_agent"]) == {"agent-1", "agent-2"} and all(out["actions_by_agent"].values())
    assert {r["agent"] for r in out["timeline"] if r["kind"] == "action"} == {"agent-1", "agent-2"}
    ep = http(oxigraph)
    rows = ep.select(f"SELECT ?a WHERE {{ GRAPH <{CELL}> {{ ?a <{EST}> true }} }}")
    established = {r["a"]["value"] for r in rows}
    built = {r["assemblage"] for r in out["timeline"] if r["kind"] == "action"}
    assert built <= established and out["root"] in established
    # no claims are left over, and the validator certifies the final beliefs in the store
    assert not ep.ask(f"ASK {{ GRAPH <{CELL}> {{ ?x <http://owlassembly.org/ontology/store#heldBy> ?a }} }}")
    certify(ep)


@pytest.mark.parametrize("source,agents", [
    # `make test`: two agents on the car and on the table with a bolt short; the rest in `make test-slow`
    pytest.param(source, agents, marks=() if (agents == 2 and source in ("car", "table_three_bolts.yaml"))
                 else pytest.mark.slow)
    for source in ["car", "plane", *[p.name for p in EXAMPLES]] for agents in [1, 2, 3]])
def test_agents_never_take_the_same_part(source, agents):
    ep = EmbeddedEndpoint()
    if source.endswith(".yaml"):
        loaded_cell(ep, files=[next(p for p in EXAMPLES if p.name == source)])
    else:
        loaded_cell(ep, product=source)
    res = _team(ep, agents)
    _check_team(res, agents)
    n = sum(1 for r in res.records if r["kind"] == "action")
    if agents == 1:
        assert res.makespan == n      # one arm: one action per round
    if source == "table_three_bolts.yaml":   # three bolts for four legs: an honest account, as with one agent
        assert not res.finished and "no Bolt is left" in res.account
        return
    assert res.finished, res.account
    certify(ep)


@pytest.mark.parametrize("seed", [pytest.param(s, marks=() if s == 3 else pytest.mark.slow) for s in [1, 2, 3, 5, 8]])
def test_agents_on_generated_products(seed, tmp_path):
    gp = random_product(random.Random(seed), max_parts=10)
    path = tmp_path / f"random{seed}.yaml"
    path.write_text(to_yaml(gp.spec))
    ep = EmbeddedEndpoint()
    loaded_cell(ep, files=[path])
    one = _team(ep, 1)
    assert one.finished, one.account
    certify(ep)
    ep2 = EmbeddedEndpoint()
    loaded_cell(ep2, files=[path])
    two = _team(ep2, 2)
    assert two.finished, two.account
    _check_team(two, 2)
    assert two.critical_path == one.critical_path
    assert two.critical_path <= two.makespan <= one.makespan
    certify(ep2)


@pytest.mark.parametrize("product,agents", [("car", 2), pytest.param("car", 4, marks=pytest.mark.slow),
                                            pytest.param("plane", 2, marks=pytest.mark.slow)])
def test_enough_arms_reach_the_critical_path(product, agents):
    ep = EmbeddedEndpoint()
    loaded_cell(ep, product=product)
    res = _team(ep, agents)
    assert res.finished and res.makespan == res.critical_path
    _check_team(res, agents)


@pytest.mark.parametrize("faults,seed", [
    ("spare=car:Wheel,missing=Wheel_2", 0),
    *[pytest.param(f, s, marks=pytest.mark.slow) for f, s in [
        ("slip=0.3", 1), ("slip=0.3", 4), ("spare=car:Axle,defective=Axle_1@3", 0), ("vanish=Seat_1@1", 0)]]])
def test_faults_with_two_agents(faults, seed):
    ep = EmbeddedEndpoint()
    loaded_cell(ep, product="car")
    res = _team(ep, 2, faults=FaultSpec.parse(faults), seed=seed)
    _check_team(res, 2, rebuilt="defective" in faults)
    if "vanish=Seat" in faults:      # no other seat: an honest account, not a finished car
        assert not res.finished and "Seat" in res.account
        return
    assert res.finished, res.account
    certify(ep)


# ------------------------------------------------------------------------------ outage
def _cell_beliefs(ep):
    r = Replica(ep, CELL)
    r.open()
    return r.mirror, r.version


@pytest.mark.slow
def test_store_restarted_mid_run_resumes_with_identical_beliefs(oxigraph):
    loaded_cell(http(oxigraph), product="car")
    ref = _team(http(oxigraph), 2, faults=FaultSpec.parse("slip=0.2"), seed=2)
    ref_beliefs, ref_version = _cell_beliefs(http(oxigraph))
    assert ref.finished
    loaded_cell(http(oxigraph), product="car")
    updates = [0]

    class Flaky(HttpEndpoint):
        def update(self, update: str) -> None:
            updates[0] += 1
            if updates[0] == 9:          # mid-run: the server stops, and comes back 1.5 s later
                oxigraph.stop()
                threading.Timer(1.5, oxigraph.start).start()
            super().update(update)

    def make(_name):
        return Flaky(endpoint_urls(oxigraph.url), retry_for=60.0)

    res = run_team(make, CELL, agents=2, faults=FaultSpec.parse("slip=0.2"), seed=2)
    time.sleep(0.1)
    assert res.finished
    assert any("does not answer" in line for line in res.lines), "the outage was not reported"
    assert any("answers again" in line for line in res.lines)
    beliefs, version = _cell_beliefs(http(oxigraph))
    assert beliefs == ref_beliefs and version == ref_version      # the same beliefs as without the outage
    assert [r["outcome"] for r in res.records if r["kind"] == "action"] == \
        [r["outcome"] for r in ref.records if r["kind"] == "action"]


# ------------------------------------------------------------------------------ bad input
def test_unreachable_store_is_a_clear_error(capsys):
    code = main(["plan", "--store", "http://127.0.0.1:9", "--product", "car"])
    err = capsys.readouterr().err
    assert code == 1 and "does not answer" in err and "Traceback" not in err
    code = main(["simulate", "--agents", "2", "--store", "http://127.0.0.1:9"])
    assert code == 1 and "does not answer" in capsys.readouterr().err
    code = main(["serve", "--store", "http://127.0.0.1:9", "--db", "/nonexistent/x.sqlite3", "--token", "t" * 32])
    assert code == 1 and "does not answer" in capsys.readouterr().err
    code = main(["store", "load", "--store", "ftp://127.0.0.1:9"])
    assert code == 1 and "expected an http://" in capsys.readouterr().err


def test_non_sparql_server_is_a_clear_error(tmp_path, capsys):
    (tmp_path / "index.html").write_text("<html>not a store</html>")
    with __import__("socket").socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-m", "http.server", str(port), "--bind", "127.0.0.1"],
                            cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(100):
            try:
                __import__("httpx").get(f"http://127.0.0.1:{port}/", timeout=1)
                break
            except Exception:
                time.sleep(0.05)
        code = main(["plan", "--store", f"http://127.0.0.1:{port}", "--product", "car"])
        err = capsys.readouterr().err
        assert code == 1 and "not a SPARQL" in err and "Traceback" not in err
    finally:
        proc.terminate()
        proc.wait()


def test_wrong_graph_is_a_clear_error(oxigraph, capsys):
    assert main(["store", "load", "--product", "car", "--store", oxigraph.url]) == 0
    capsys.readouterr()
    code = main(["plan", "--store", oxigraph.url, "--graph", "urn:owlassembly:other"])
    err = capsys.readouterr().err
    assert code == 1 and "has no graph <urn:owlassembly:other>" in err and "store load" in err
    code = main(["plan", "--store", oxigraph.url, "--graph", "not an iri"])
    assert code == 1 and "not an absolute IRI" in capsys.readouterr().err
    # a graph that exists but is no cell
    http(oxigraph).update("INSERT DATA { GRAPH <urn:plain> { <urn:a> <urn:b> <urn:c> } }")
    code = main(["simulate", "--store", oxigraph.url, "--graph", "urn:plain"])
    assert code == 1 and "not an owlassembly cell" in capsys.readouterr().err
    with pytest.raises(GraphNotFoundError):
        Replica(http(oxigraph), "urn:nothing").open()


@pytest.mark.slow
def test_plan_with_store_is_committed_and_continued(oxigraph, capsys):
    assert main(["plan", "--store", oxigraph.url, "--product", "car", "--format", "json"]) == 0
    first = json.loads(capsys.readouterr().out)
    assert first["complete"] and first["validation"]["valid"] and first["store"]["version"] == 1
    assert main(["plan", "--store", oxigraph.url, "--format", "json"]) == 0   # the cell's task, continued
    again = json.loads(capsys.readouterr().out)
    assert again["root"] == first["root"] and again["validation"]["valid"]
    assert again["store"]["version"] == 1 and len(again["actions"]) == len(first["actions"])
    # and the executives take over the planned task
    assert main(["simulate", "--agents", "2", "--store", oxigraph.url, "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["finished"] and out["root"] == first["root"]


def test_without_store_nothing_changes(capsys):
    assert main(["simulate", "--product", "car", "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "makespan" not in out and "store" not in out


def test_unreachable_during_retry_budget_raises():
    ep = HttpEndpoint(endpoint_urls("http://127.0.0.1:9"), retry_for=0.3)
    t0 = time.monotonic()
    with pytest.raises(StoreUnavailableError, match="does not answer for"):
        ep.ask("ASK {}")
    assert time.monotonic() - t0 < 5


@pytest.mark.slow
def test_knowrob_plane_one_and_two_agents_on_oxigraph(oxigraph, knowrob_dir):
    """The KnowRob BattatPlaneBody (the paper's plane, 27,000 triples) through a real server."""
    loaded = load_source([knowrob_dir / KNOWROB_PLANE_FILE], package_paths=[str(knowrob_dir)],
                         target=KNOWROB_PLANE_TARGET)
    runs = {}
    for agents in (1, 2):
        store_load(http(oxigraph), loaded, CellGraphs.of(CELL))
        res = run_team(lambda _n: http(oxigraph), CELL, agents=agents)
        assert res.finished, res.account
        _check_team(res, agents)
        runs[agents] = res
        certify(http(oxigraph))
    assert runs[1].makespan == 9 and runs[2].makespan == runs[2].critical_path == 8


def test_an_update_whose_answer_is_lost_is_applied_once(oxigraph):
    """The server applied the update but the answer never came: the update is sent again, its version
    check fails, the transaction log says it was applied — it counts once."""
    import httpx

    ep = http(oxigraph)
    loaded_cell(ep, product="car")
    r = Replica(http(oxigraph, retry_for=10.0), CELL)
    kb = r.open().kb
    real = r.endpoint._client.request
    lost = []

    def request(method, url, **kw):
        resp = real(method, url, **kw)
        if url.endswith("/update") and not lost:
            lost.append(url)
            raise httpx.ReadError("the answer was lost")
        return resp

    r.endpoint._client.request = request
    r.transact(lambda: kb.store.add(kb.terms.iri("urn:x:once"), kb.terms.iri("urn:p"), kb.terms.literal("1")))
    assert lost and r.version == 1 and r.stats.commits == 1
    assert r.remote_version() == 1     # applied once: the resent update changed nothing
    fresh = Replica(http(oxigraph), CELL)
    fresh.open()
    assert fresh.mirror == r.mirror
