"""Explicit upper bounds on untrusted input (README, "Security model").

Every reader of input that may come from someone else — ontology files, catalogs, product
(YAML) files, plan (JSON) files, the service's request bodies — checks one of these bounds
*before* the expensive work, and refuses the input with a message that names the file (and the
line where there is one), the bound and what to do. None of them is close to what the bundled
products, the KnowRob ontologies or the benchmarks need.
"""

from __future__ import annotations

MiB = 1024 * 1024

#: an ontology file (RDF/XML, Turtle, N-Triples) is at most this many bytes
MAX_ONTOLOGY_BYTES = 64 * MiB
#: one RDF literal is at most this many characters
MAX_LITERAL_CHARS = 1 * MiB
#: one IRI is at most this many characters
MAX_IRI_CHARS = 64 * 1024
#: RDF/XML elements, and Turtle's [ ] and ( ), nest at most this deep
MAX_NESTING = 256
#: the text an RDF/XML document's DTD entities expand to, over the whole document, may exceed
#: the document's own size by at most this many characters (billion laughs, quadratic blowup)
MAX_ENTITY_EXPANSION = 16 * MiB
#: one DTD entity's replacement text (after expanding the entities it refers to) is at most this
MAX_ENTITY_CHARS = 1 * MiB
#: a catalog file ('IRI PATH' lines) is at most this many bytes
MAX_CATALOG_BYTES = 4 * MiB
#: a product (YAML) file is at most this many bytes
MAX_PRODUCT_BYTES = 4 * MiB
#: YAML mappings and lists nest at most this deep
MAX_YAML_DEPTH = 64
#: a ``count:`` in a product file is at most this
MAX_COUNT = 10_000
#: the counts of a product file (affordances, consumed affordances, parts) add up to at most this
MAX_TOTAL_COUNT = 100_000
#: counted sub-assemblies (``requires: [{type: X, count: n}]``, ``repeat: X, count: n``) make at most
#: this many copies of assemblage types in one product file (each one an OWL class)
MAX_ASSEMBLAGE_COPIES = 1_000
#: the parts of a product's scene have at most this many affordances in all (each one an individual)
MAX_SCENE_AFFORDANCES = 100_000
#: a plan (JSON) file is at most this many bytes
MAX_PLAN_BYTES = 64 * MiB
# the service (``owlassembly serve``; each one an option)
#: a request body is at most this many bytes (``--max-body``)
MAX_BODY_BYTES = 1 * MiB
#: reading one ontology file takes at most this many seconds (``--read-timeout``)
READ_TIMEOUT_S = 10.0
#: tasks held in memory at once; the least recently used one beyond it is evicted and resumed
#: from the journal when it is next used (``--max-live-tasks``)
MAX_LIVE_TASKS = 16


def reject_constant(name: str):
    """``parse_constant`` for :func:`json.loads`: NaN and ±Infinity are not JSON."""
    raise ValueError(f"{name} is not a valid JSON number (write a finite number)")
