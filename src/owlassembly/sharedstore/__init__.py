"""The shared world model (issue 15): a cell's beliefs in a SPARQL 1.1 store that several agents
(executives, planners, services) read and write, each on its own in-memory replica.

* :mod:`.protocol` — the SPARQL 1.1 Protocol client (Query, Update, Graph Store) and an in-process
  endpoint over :mod:`pyoxigraph` with the same interface;
* :mod:`.replica` — the cell's layout in named graphs, ``store load``, and :class:`Replica`: the
  replica filled from the store, every transaction written back as one version-checked SPARQL
  Update, conflicts refreshed and retried;
* :mod:`.team` — several executives on one cell (``simulate --agents N``).
"""

from .protocol import (
    EmbeddedEndpoint,
    Endpoint,
    EndpointURLs,
    HttpEndpoint,
    StoreError,
    StoreProtocolError,
    StoreRejectedError,
    StoreUnavailableError,
    endpoint_urls,
)
from .replica import DEFAULT_GRAPH, CellGraphs, GraphNotFoundError, Replica, connect, store_load

__all__ = ["DEFAULT_GRAPH", "CellGraphs", "EmbeddedEndpoint", "Endpoint", "EndpointURLs", "GraphNotFoundError",
           "HttpEndpoint", "Replica", "StoreError", "StoreProtocolError", "StoreRejectedError",
           "StoreUnavailableError", "connect", "endpoint_urls", "store_load"]
