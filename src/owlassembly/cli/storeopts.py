"""The shared-store options of ``plan``, ``simulate``, ``serve`` and ``store``: ``--store URL``
(an Oxigraph-style base URL: ``/query``, ``/update``, ``/store``), ``--store-query``/
``--store-update``/``--store-gsp`` for servers laid out differently, ``--graph IRI`` (the cell's
named graph) and ``--store-retry SECONDS``. Without ``--store`` nothing changes."""

from __future__ import annotations

import argparse
import json
import sys

from ..models.sources import Loaded, load_source
from ..sharedstore import DEFAULT_GRAPH, CellGraphs, EmbeddedEndpoint, Endpoint, connect, endpoint_urls, store_load
from ..sharedstore.replica import Replica
from ..sharedstore.team import run_team
from ..terms import IRI

#: how long an executive retries a store that stopped answering mid-run
STORE_RETRY_S = 60.0


def add_store_args(parser: argparse.ArgumentParser, *, tbox: bool = False) -> None:
    g = parser.add_argument_group("shared world model (a SPARQL 1.1 store; docs/shared-store.md)")
    g.add_argument("--store", metavar="URL", default=None,
                   help="keep the beliefs in this SPARQL 1.1 server (Oxigraph-style base URL: URL/query, "
                        "URL/update, URL/store); FILE.../--product, if given, are loaded into its cell first")
    g.add_argument("--store-query", metavar="URL", default=None, help="the SPARQL query endpoint (default URL/query)")
    g.add_argument("--store-update", metavar="URL", default=None,
                   help="the SPARQL update endpoint (default URL/update)")
    g.add_argument("--store-gsp", metavar="URL", default=None,
                   help="the SPARQL 1.1 Graph Store endpoint (default URL/store)")
    g.add_argument("--graph", metavar="IRI", default=None, help=f"the cell's named graph (default {DEFAULT_GRAPH})")
    g.add_argument("--store-retry", metavar="SECONDS", type=float, default=STORE_RETRY_S,
                   help=f"how long to retry a store that stops answering mid-run (default {STORE_RETRY_S:g})")
    if tbox:
        g.add_argument("--tbox-graph", metavar="IRI", default=None,
                       help="the named graph of the TBox (default GRAPH/tbox)")


def uses_store(args: argparse.Namespace) -> bool:
    return bool(args.store or args.store_query or args.store_update)


def graph_of(args: argparse.Namespace) -> str:
    return args.graph or DEFAULT_GRAPH


def endpoint(args: argparse.Namespace, *, retry: bool = True) -> Endpoint:
    """The HTTP endpoint of the options (the first request fails fast: see :func:`check_reachable`)."""
    urls = endpoint_urls(args.store, args.store_query, args.store_update, args.store_gsp)
    return connect(urls, retry_for=args.store_retry if retry else 0.0,
                   on_outage=lambda msg, _d: print(f"warning: {msg}", file=sys.stderr, flush=True))


def has_sources(args: argparse.Namespace) -> bool:
    return bool(getattr(args, "files", None) or getattr(args, "product", None))


def load_into(ep: Endpoint, args: argparse.Namespace) -> dict:
    """Load FILE.../--product into the cell (``owlassembly store load``)."""
    loaded = load_source(args.files, product=getattr(args, "product", None), package_paths=args.package_path,
                         catalog=getattr(args, "catalog", None), strict=getattr(args, "strict", False),
                         target=getattr(args, "target", None), strategy=getattr(args, "strategy", None))
    return store_load(ep, loaded, CellGraphs.of(graph_of(args), getattr(args, "tbox_graph", None)))


def open_replica(args: argparse.Namespace, *, agent: str = "agent-1") -> tuple[Replica, Loaded]:
    """The cell's replica (loading FILE.../--product into the cell first when given); the first
    contact does not retry, so an unreachable or wrong store is reported at once."""
    first = endpoint(args, retry=False)
    try:
        if has_sources(args):
            load_into(first, args)
        Replica(first, graph_of(args)).remote_version()   # reachable, a SPARQL endpoint, a cell
    finally:
        first.close()
    r = Replica(endpoint(args), graph_of(args), agent=agent)
    loaded = r.open()
    target = getattr(args, "target", None) or loaded.target
    strategy = getattr(args, "strategy", None) or loaded.strategy
    return r, Loaded(loaded.kb, target, strategy)


def embedded_cell(args: argparse.Namespace) -> EmbeddedEndpoint:
    """An in-process SPARQL store holding the cell of FILE.../--product (``--agents N`` without ``--store``)."""
    ep = EmbeddedEndpoint()
    load_into(ep, args)
    return ep


class FaultSpecError(ValueError):
    """A fault names a part or class the cell does not have."""


def simulate_team(args: argparse.Namespace, spec) -> int:
    """``simulate --agents N`` and ``simulate --store URL``: executives on a shared cell."""
    if uses_store(args):
        first = endpoint(args, retry=False)
        try:
            if has_sources(args):
                load_into(first, args)
            Replica(first, graph_of(args)).remote_version()
        finally:
            first.close()

        def make(_name: str) -> Endpoint:
            return endpoint(args)
    else:
        ep = embedded_cell(args)

        def make(_name: str) -> Endpoint:
            return ep

    def check(task) -> None:
        try:
            spec.check(task)
        except ValueError as e:
            raise FaultSpecError(str(e)) from None

    try:
        res = run_team(make, graph_of(args), agents=args.agents, faults=spec, seed=args.seed,
                       max_actions=args.max_actions, target=getattr(args, "target", None),
                       strategy=getattr(args, "strategy", None), max_retries=args.max_retries,
                       retry_budget=args.retry_budget, check_faults=check)
    except FaultSpecError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    conflicts = sum(s["conflicts"] for s in res.stats.values())
    if args.format == "json":
        json.dump(res.to_json(), sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        for line in res.lines:
            print(line)
        print(res.account)
        n = sum(1 for r in res.records if r["kind"] == "action")
        print(f"makespan {res.makespan} action rounds (critical path {res.critical_path}); {n} actions by "
              f"{len(res.agents)} agent(s); store version {res.version}, {conflicts} version conflict(s) resolved")
    return 0 if res.finished else 3


def planning_source(args: argparse.Namespace, load_from_args, plan_fn):
    """``(loaded, plan, store_info)`` for ``owlassembly plan``: without ``--store`` the files'
    knowledge base and the planner as they are; with it the cell's replica, a planner whose
    result is committed to the store as one transaction (recording the task's root when the plan
    is complete), and a function giving the store's side of the JSON."""
    if not uses_store(args):
        return load_from_args(args), plan_fn, None
    replica, loaded = open_replica(args)
    kb = loaded.kb

    def run(kb_, target, *, root=None, **kw):
        root = root or replica.meta_text("taskRoot")
        result = replica.transact(lambda: plan_fn(kb_, target, root=root, **kw), what="plan",
                                  meta=lambda r: {"taskRoot": IRI(kb.text(r.root))} if r.complete else {})
        # continuing the cell's task: what an earlier plan created there is this plan's too (its actions)
        given = {x for x in (kb.terms.find(t) for t in replica.base_subjects) if x is not None}
        m = result.model
        for a in m.assemblages():
            if a not in given and a not in result.created:
                result.created.append(a)
        return result

    def info() -> dict:
        return {"graph": replica.graph, "version": replica.version,
                "transactions": [tx for tx, _v in replica.transactions], **replica.stats.to_json()}

    return loaded, run, info


def serve_store(args: argparse.Namespace) -> tuple:
    """``(make_endpoint, graph)`` for ``serve --store``: the store answers SPARQL now (the cell may
    be loaded later, by the first task)."""
    first = endpoint(args, retry=False)
    try:
        first.ask("ASK {}")
    finally:
        first.close()
    return (lambda _name: endpoint(args)), graph_of(args)
