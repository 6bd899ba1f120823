"""``owlassembly bench store``: the cost of the shared world model (issue 15), measured against a
real ``oxigraph serve`` on loopback (started here in a temporary directory unless ``--url``).

* **plan**: the KnowRob BattatPlaneBody (or a bundled product) planned on the embedded store and
  on a replica of the cell in the store, the plan committed as one version-checked SPARQL Update;
  CPU-time medians of this process (the server's CPU is not in them) and wall-clock medians;
* **makespan**: one, two and four agents on each bundled product (makespan in action rounds,
  critical path, actions);
* **concurrent**: ``tasks`` single-agent simulations at once, each on its own cell of one store:
  committed updates per second and the p95 latency of a commit (update + log check).
"""

from __future__ import annotations

import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from functools import partial
from pathlib import Path

from ..assembly.planning import plan
from ..models.sources import Loaded, load_source
from ..sharedstore import CellGraphs, EmbeddedEndpoint, HttpEndpoint, Replica, endpoint_urls, store_load
from ..sharedstore.team import run_team
from .harness import load_model


class LocalOxigraph:
    """``oxigraph serve`` on a free loopback port, data in a temporary directory."""

    def __init__(self) -> None:
        exe = Path(sys.executable).parent / "oxigraph"
        found = str(exe) if exe.exists() else shutil.which("oxigraph")
        if found is None:
            raise RuntimeError("the `oxigraph` server is not installed (pip install 'owlassembly[store]')")
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            self.port = s.getsockname()[1]
        self.dir = tempfile.mkdtemp(prefix="owlassembly-bench-oxigraph-")
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc = subprocess.Popen([found, "serve", "--location", self.dir, "--bind", f"127.0.0.1:{self.port}"],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        ep = HttpEndpoint(endpoint_urls(self.url), retry_for=30.0)
        ep.ask("ASK {}")
        ep.close()

    def close(self) -> None:
        self.proc.terminate()
        self.proc.wait(10)
        shutil.rmtree(self.dir, ignore_errors=True)


def _same(ep, _name: str):
    return ep


def _med(xs: list[float]) -> float:
    return statistics.median(xs) if xs else float("nan")


def plan_cost(url: str, model: str = "knowrob", repeat: int = 5) -> dict:
    kb0, target, strategy, _ns = load_model(model)
    graph = "urn:owlassembly:bench:plan"
    emb_cpu, emb_wall, st_cpu, st_wall, open_cpu, open_wall, commit_wall = [], [], [], [], [], [], []
    for _ in range(repeat):
        kb, target, strategy, _ns = load_model(model)
        c0, w0 = time.process_time(), time.perf_counter()
        p = plan(kb, target, strategy=strategy)
        emb_cpu.append(time.process_time() - c0)
        emb_wall.append(time.perf_counter() - w0)
        assert p.complete
        ep = HttpEndpoint(endpoint_urls(url))
        store_load(ep, Loaded(kb0, target, strategy), CellGraphs.of(graph))
        c0, w0 = time.process_time(), time.perf_counter()
        r = Replica(ep, graph)
        loaded = r.open()
        open_cpu.append(time.process_time() - c0)
        open_wall.append(time.perf_counter() - w0)
        c0, w0 = time.process_time(), time.perf_counter()
        q = r.transact(partial(plan, loaded.kb, target, strategy=strategy), what="plan")
        st_cpu.append(time.process_time() - c0)
        st_wall.append(time.perf_counter() - w0)
        commit_wall.append(r.stats.write_s[-1])
        assert q.complete and len(q.steps) == len(p.steps)
        ep.close()
    return {"model": model, "repeat": repeat, "steps": len(p.steps),
            "embedded_plan_cpu_ms": _med(emb_cpu) * 1e3, "embedded_plan_wall_ms": _med(emb_wall) * 1e3,
            "store_plan_cpu_ms": _med(st_cpu) * 1e3, "store_plan_wall_ms": _med(st_wall) * 1e3,
            "commit_wall_ms": _med(commit_wall) * 1e3,
            "replica_open_cpu_ms": _med(open_cpu) * 1e3, "replica_open_wall_ms": _med(open_wall) * 1e3,
            "ratio_cpu": _med(st_cpu) / _med(emb_cpu), "ratio_wall": _med(st_wall) / _med(emb_wall)}


def makespans(products=("plane", "car"), agents=(1, 2, 4)) -> list[dict]:
    out = []
    for product in products:
        for n in agents:
            ep = EmbeddedEndpoint()
            store_load(ep, load_source(product=product), CellGraphs.of())
            res = run_team(partial(_same, ep), "urn:owlassembly:cell", agents=n)
            out.append({"product": product, "agents": n, "finished": res.finished, "makespan": res.makespan,
                        "critical_path": res.critical_path,
                        "actions": sum(1 for r in res.records if r["kind"] == "action"),
                        "conflicts": sum(s["conflicts"] for s in res.stats.values())})
    return out


def concurrent(url: str, tasks: int = 10, product: str = "car") -> dict:
    loaded = load_source(product=product)
    graphs = [f"urn:owlassembly:bench:cell{i}" for i in range(tasks)]
    ep = HttpEndpoint(endpoint_urls(url))
    for g in graphs:
        store_load(ep, loaded, CellGraphs.of(g))
    ep.close()
    results: list = [None] * tasks
    latencies: list[float] = []
    lock = threading.Lock()

    def one(i: int) -> None:
        eps: list[HttpEndpoint] = []

        def make(_name: str) -> HttpEndpoint:
            e = HttpEndpoint(endpoint_urls(url))
            eps.append(e)
            return e

        res = run_team(make, graphs[i], agents=1)
        results[i] = res
        with lock:
            latencies.extend(res_latencies.pop(i, []))

    res_latencies: dict[int, list[float]] = {}
    # the replicas' write latencies: collected through run_team's stats (commit count) and the
    # write timings the replica keeps
    orig = Replica._write

    def timed(self, changes, what, meta):
        t0 = time.perf_counter()
        orig(self, changes, what, meta)
        with lock:
            latencies.append(time.perf_counter() - t0)

    Replica._write = timed   # type: ignore[method-assign]
    try:
        t0 = time.perf_counter()
        threads = [threading.Thread(target=one, args=(i,)) for i in range(tasks)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        wall = time.perf_counter() - t0
    finally:
        Replica._write = orig   # type: ignore[method-assign]
    commits = sum(s["commits"] for r in results for s in r.stats.values())
    lat = sorted(latencies)
    p95 = lat[min(len(lat) - 1, int(0.95 * len(lat)))] if lat else float("nan")
    return {"tasks": tasks, "product": product, "finished": sum(1 for r in results if r.finished),
            "commits": commits, "wall_s": wall, "updates_per_s": commits / wall,
            "p50_ms": _med(lat) * 1e3, "p95_ms": p95 * 1e3}


def run(url: str | None = None, *, model: str = "knowrob", repeat: int = 5, tasks: int = 10) -> dict:
    server = None if url else LocalOxigraph()
    try:
        u = url or server.url   # type: ignore[union-attr]
        return {"plan": plan_cost(u, model, repeat), "makespan": makespans(), "concurrent": concurrent(u, tasks)}
    finally:
        if server is not None:
            server.close()


def table(rec: dict) -> str:
    p = rec["plan"]
    lines = [f"plan {p['model']} ({p['steps']} steps, {p['repeat']} runs, medians): embedded "
             f"{p['embedded_plan_cpu_ms']:.1f} ms CPU / {p['embedded_plan_wall_ms']:.1f} ms wall; on the store's replica "
             f"+ commit {p['store_plan_cpu_ms']:.1f} ms CPU / {p['store_plan_wall_ms']:.1f} ms wall "
             f"(×{p['ratio_cpu']:.2f} CPU, ×{p['ratio_wall']:.2f} wall; the commit {p['commit_wall_ms']:.1f} ms); "
             f"filling the replica {p['replica_open_cpu_ms']:.0f} ms CPU / {p['replica_open_wall_ms']:.0f} ms wall",
             "", "| product | agents | finished | makespan (rounds) | critical path | actions | conflicts |",
             "|---|---|---|---|---|---|---|"]
    for m in rec["makespan"]:
        lines.append(f"| {m['product']} | {m['agents']} | {m['finished']} | {m['makespan']} | {m['critical_path']} | "
                     f"{m['actions']} | {m['conflicts']} |")
    c = rec["concurrent"]
    lines += ["", f"{c['tasks']} concurrent tasks ({c['product']}, one cell each): {c['finished']} finished, "
                  f"{c['commits']} commits in {c['wall_s']:.2f} s = {c['updates_per_s']:.1f} updates/s; commit latency "
                  f"p50 {c['p50_ms']:.1f} ms, p95 {c['p95_ms']:.1f} ms"]
    return "\n".join(lines)
