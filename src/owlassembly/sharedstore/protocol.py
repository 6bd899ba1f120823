"""The SPARQL 1.1 Protocol, as a client: Query (``POST`` a query, JSON results), Update (``POST``
an update) and the Graph Store HTTP Protocol (``GET``/``PUT`` a named graph as N-Triples).

Any conforming server works (Oxigraph, Apache Jena Fuseki, GraphDB, Virtuoso, Amazon Neptune);
:func:`endpoint_urls` derives the three URLs from an Oxigraph-style base URL (``/query``,
``/update``, ``/store``) and takes explicit URLs for servers laid out differently.
:class:`EmbeddedEndpoint` speaks the same interface to an in-process :mod:`pyoxigraph` store
(``simulate --agents N`` without ``--store``).

Failures are told apart, because the callers act differently on them:

* :class:`StoreUnavailableError` — nothing answered (connection refused, reset, timed out, or a
  502/503/504 from a proxy): the request is retried with exponential backoff for
  ``retry_for`` seconds (the ``on_outage`` callback hears of each wait), then raised;
* :class:`StoreRejectedError` — the server answered and refused the request (HTTP 400/500: a
  malformed or unsupported query/update); a rejected update changed nothing (one SPARQL Update
  request is atomic);
* :class:`StoreProtocolError` — something answered that is not a SPARQL endpoint (HTTP 404/405,
  an HTML page, JSON that is not SPARQL results), or refused access (401/403).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import pyoxigraph as ox

from ..errors import OwlAssemblyError

N_TRIPLES = "application/n-triples"
RESULTS_JSON = "application/sparql-results+json"


class StoreError(OwlAssemblyError, RuntimeError):
    """The shared belief store could not be used; the message says what to do."""


class StoreUnavailableError(StoreError):
    """The store did not answer (after retrying for the configured time)."""


class StoreRejectedError(StoreError):
    """The store answered and refused the request; nothing was changed."""


class StoreProtocolError(StoreError):
    """The server does not speak the SPARQL 1.1 Protocol at this URL."""


@dataclass(frozen=True)
class EndpointURLs:
    query: str
    update: str
    store: str

    def describe(self) -> str:
        return f"query {self.query}, update {self.update}, graph store {self.store}"


def endpoint_urls(base: str | None, query: str | None = None, update: str | None = None,
                  store: str | None = None) -> EndpointURLs:
    """The three endpoint URLs: ``BASE/query``, ``BASE/update``, ``BASE/store`` (Oxigraph's layout),
    each replaced by the explicit URL when one is given."""
    b = (base or "").rstrip("/")
    if not b and not (query and update):
        raise StoreError("a shared store needs --store URL (an Oxigraph-style base URL), or --store-query URL "
                         "and --store-update URL")
    for what, url in (("--store", base), ("--store-query", query), ("--store-update", update)):
        if url is not None and not url.startswith(("http://", "https://")):
            raise StoreError(f"{what} {url!r}: expected an http:// or https:// URL")
    q = query or f"{b}/query"
    u = update or f"{b}/update"
    s = store or (f"{b}/store" if b else q.rsplit("/", 1)[0] + "/store")
    return EndpointURLs(q, u, s)


OutageFn = Callable[[str, float], None]


class Endpoint:
    """What the shared store needs of a SPARQL server."""

    name = "store"

    def select(self, query: str) -> list[dict[str, dict]]:
        """The bindings of a SELECT query (SPARQL 1.1 Query Results JSON)."""
        raise NotImplementedError

    def ask(self, query: str) -> bool:
        raise NotImplementedError

    def update(self, update: str) -> None:
        raise NotImplementedError

    def get_graph(self, graph: str) -> str | None:
        """A named graph as N-Triples; None if the store has no such graph."""
        raise NotImplementedError

    def put_graph(self, graph: str, ntriples: str) -> None:
        """Replace a named graph (Graph Store Protocol PUT)."""
        raise NotImplementedError

    def close(self) -> None:
        return None


def _results(data: Any, url: str) -> dict:
    if not isinstance(data, dict) or not ("boolean" in data or "results" in data):
        raise StoreProtocolError(f"{url} answered JSON that is not SPARQL query results")
    return data


class HttpEndpoint(Endpoint):
    """A SPARQL 1.1 Protocol server over HTTP (:mod:`httpx`)."""

    def __init__(self, urls: EndpointURLs, *, timeout: float = 30.0, retry_for: float = 60.0,
                 on_outage: OutageFn | None = None, on_resume: Callable[[float], None] | None = None,
                 headers: dict[str, str] | None = None) -> None:
        import httpx  # the `store` extra

        self._httpx = httpx
        self.urls = urls
        self.name = urls.query.rsplit("/", 1)[0]
        self.retry_for = retry_for
        self.on_outage = on_outage
        self.on_resume = on_resume
        self.outages = 0
        self.requests = 0
        self._client = httpx.Client(timeout=timeout, headers=headers or {}, follow_redirects=False)

    def close(self) -> None:
        self._client.close()

    def _send(self, method: str, url: str, *, retry: bool = True, **kw):
        httpx = self._httpx
        delay, waited, down_since = 0.05, 0.0, None
        while True:
            try:
                self.requests += 1
                r = self._client.request(method, url, **kw)
                if r.status_code in (502, 503, 504):
                    raise _Down(f"HTTP {r.status_code}")
            except (httpx.TransportError, _Down) as e:
                if not retry or waited >= self.retry_for:
                    extra = f" for {waited:.1f} s" if waited else ""
                    raise StoreUnavailableError(
                        f"the SPARQL store at {url} does not answer{extra} ({type(e).__name__}: {e}); start it "
                        f"(e.g. `oxigraph serve --location DIR --bind HOST:PORT`) or check --store") from None
                if down_since is None:
                    down_since = time.monotonic()
                    self.outages += 1
                if self.on_outage is not None:
                    self.on_outage(f"the store at {url} does not answer ({type(e).__name__}); retrying in "
                                   f"{delay:.2f} s", delay)
                time.sleep(delay)
                waited += delay
                delay = min(delay * 2, 2.0, max(0.05, self.retry_for - waited))
                continue
            if down_since is not None and self.on_resume is not None:
                self.on_resume(time.monotonic() - down_since)
            return r

    def _check(self, r, url: str, what: str) -> None:
        if r.status_code < 300:
            return
        body = r.text[:300].strip().replace("\n", " ")
        if r.status_code in (401, 403):
            raise StoreProtocolError(f"{url} refused the {what} (HTTP {r.status_code}): the store needs credentials "
                                     "this client does not send")
        if r.status_code in (404, 405, 406, 415, 501) or "html" in r.headers.get("content-type", ""):
            raise StoreProtocolError(
                f"{url} is not a SPARQL 1.1 {what} endpoint (HTTP {r.status_code}); give the server's base URL "
                "with --store (Oxigraph layout: /query, /update, /store) or its endpoints with --store-query "
                "and --store-update")
        raise StoreRejectedError(f"the store rejected the {what} (HTTP {r.status_code}: {body}); nothing was changed")

    def _query(self, query: str) -> dict:
        url = self.urls.query
        r = self._send("POST", url, content=query.encode("utf-8"),
                       headers={"Content-Type": "application/sparql-query", "Accept": RESULTS_JSON})
        self._check(r, url, "query")
        ctype = r.headers.get("content-type", "")
        if "json" not in ctype:
            raise StoreProtocolError(f"{url} answered {ctype or 'no content type'}, not SPARQL results: it is not a "
                                     "SPARQL endpoint (check --store / --store-query)")
        try:
            return _results(r.json(), url)
        except ValueError:
            raise StoreProtocolError(f"{url} answered malformed JSON, not SPARQL results") from None

    def select(self, query: str) -> list[dict[str, dict]]:
        data = self._query(query)
        try:
            return list(data["results"]["bindings"])
        except (KeyError, TypeError):
            raise StoreProtocolError(f"{self.urls.query} answered an ASK result to a SELECT query") from None

    def ask(self, query: str) -> bool:
        data = self._query(query)
        b = data.get("boolean")
        if not isinstance(b, bool):
            raise StoreProtocolError(f"{self.urls.query} answered a SELECT result to an ASK query")
        return b

    def update(self, update: str) -> None:
        url = self.urls.update
        r = self._send("POST", url, content=update.encode("utf-8"),
                       headers={"Content-Type": "application/sparql-update"})
        self._check(r, url, "update")

    def get_graph(self, graph: str) -> str | None:
        url = self.urls.store
        r = self._send("GET", url, params={"graph": graph}, headers={"Accept": N_TRIPLES})
        if r.status_code == 404:
            # the Graph Store Protocol's answer for a graph that does not exist, or no graph store at all
            return None
        self._check(r, url, "graph store request")
        ctype = r.headers.get("content-type", "")
        if "n-triples" not in ctype and "text/plain" not in ctype:
            raise StoreProtocolError(f"{url} answered {ctype or 'no content type'} to a request for N-Triples: "
                                     "it is not a SPARQL 1.1 Graph Store endpoint (give it with --store)")
        return r.text

    def put_graph(self, graph: str, ntriples: str) -> None:
        url = self.urls.store
        r = self._send("PUT", url, params={"graph": graph}, content=ntriples.encode("utf-8"),
                       headers={"Content-Type": N_TRIPLES})
        self._check(r, url, "graph store request")


class _Down(Exception):
    pass


class EmbeddedEndpoint(Endpoint):
    """The same interface over an in-process :class:`pyoxigraph.Store` (thread-safe; one
    ``update`` call is one transaction)."""

    name = "embedded store"

    def __init__(self) -> None:
        self._ox = ox
        self.store = ox.Store()
        self.requests = 0
        self.outages = 0

    def _run_query(self, query: str):
        try:
            return self.store.query(query)
        except (SyntaxError, ValueError, OSError) as e:
            raise StoreRejectedError(f"the store rejected the query ({e})") from None

    def select(self, query: str) -> list[dict[str, dict]]:
        self.requests += 1
        res = self._run_query(query)
        out = json.loads(res.serialize(format=self._ox.QueryResultsFormat.JSON))
        return list(out["results"]["bindings"])

    def ask(self, query: str) -> bool:
        self.requests += 1
        return bool(self._run_query(query))

    def update(self, update: str) -> None:
        self.requests += 1
        try:
            self.store.update(update)
        except (SyntaxError, ValueError, OSError) as e:
            raise StoreRejectedError(f"the store rejected the update ({e}); nothing was changed") from None

    def get_graph(self, graph: str) -> str | None:
        self.requests += 1
        g = self._ox.NamedNode(graph)
        if not self.store.contains_named_graph(g):
            return None
        data = self.store.dump(format=self._ox.RdfFormat.N_TRIPLES, from_graph=g)
        return data.decode("utf-8") if isinstance(data, bytes) else str(data)

    def put_graph(self, graph: str, ntriples: str) -> None:
        self.requests += 1
        g = self._ox.NamedNode(graph)
        quads = [self._ox.Quad(t.subject, t.predicate, t.object, g)
                 for t in self._ox.parse(ntriples.encode("utf-8"), format=self._ox.RdfFormat.N_TRIPLES)]
        if self.store.contains_named_graph(g):
            self.store.remove_graph(g)
        self.store.add_graph(g)
        self.store.extend(quads)


__all__ = ["EmbeddedEndpoint", "Endpoint", "EndpointURLs", "HttpEndpoint", "StoreError", "StoreProtocolError",
           "StoreRejectedError", "StoreUnavailableError", "endpoint_urls"]
