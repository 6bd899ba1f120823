"""Loading YAML products in-process, and planner-independent checks of a belief state.

``load_yaml_product`` compiles a product (a file of the authoring format, or a spec dict from
:mod:`owlassembly.models.generate`) and loads it with the project's ontologies, as
``tests/assembly/test_same_type.py`` does: ``(kb, target class IRI, strategy IRI)``. The compiled
Turtle is written to a file named by its SHA-256 (under ``.pytest_cache/owlassembly/products`` of the
checkout), so loading the same product again -- the validator's fresh knowledge base, the same
Hypothesis example in the next run (the property tests are derandomized) -- finds its closure in the
closure cache (``owlassembly.ontology.cache``, which re-reads and hashes every file) instead of
parsing it again, and the cache does not grow by one entry per load.

The checks read ``kb.store`` triples directly (no reasoner, no planner code): which connection
consumes which affordance, which part has which affordance, and which connection types are holder
connections (their asserted ``rdfs:subClassOf oa:HolderConnection``, as the compiler writes it).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections import Counter, defaultdict
from pathlib import Path

from owlassembly.authoring import load_model
from owlassembly.authoring.compiler import compile_turtle
from owlassembly.kb import KnowledgeBase
from owlassembly.models import ASSEMBLY_NS, DEFAULT_STRATEGY, ontology_catalog, ontology_path
from owlassembly.models.generate import compile_spec, to_yaml

HERE = Path(__file__).parent
#: where the compiled products are written (one file per content, see the module docstring)
PRODUCTS_DIR = HERE.parents[1] / ".pytest_cache" / "owlassembly" / "products"
RDFS_SUBCLASS = "http://www.w3.org/2000/01/rdf-schema#subClassOf"


def product_file(name: str) -> Path:
    """A product of this directory: ``product_file("table")`` is tests/products/table.yaml."""
    return HERE / (name if name.endswith(".yaml") else f"{name}.yaml")


def load_yaml_product(source):
    """``(kb, target IRI, strategy IRI)`` of a product file (path) or a spec dict, compiled with its
    scene and loaded with the assembly and agenda ontologies. The strategy is the agenda ontology's
    ``oag:DefaultAssemblyStrategy``; the target is the product's ``target`` assemblage type."""
    if isinstance(source, dict):
        ttl = _compiled(to_yaml(source), source)
        namespace, target, stem = source["product"]["namespace"], source["target"], source["product"]["name"]
    else:
        path = Path(source)
        model = load_model(path)
        ttl = compile_turtle(model)
        namespace, target, stem = model.namespace, model.target, path.stem
    kb = KnowledgeBase.from_files([_product_file(stem, ttl), ontology_path("agenda")], catalog=ontology_catalog())
    return kb, namespace + target, DEFAULT_STRATEGY


def _product_file(stem: str, ttl: str) -> str:
    """``<PRODUCTS_DIR>/<sha256>/<stem>.ttl`` holding ``ttl`` (written once, atomically: pytest-xdist
    workers may write the same product at the same time)."""
    data = ttl.encode("utf-8")
    d = PRODUCTS_DIR / hashlib.sha256(data).hexdigest()
    out = d / f"{stem}.ttl"
    if not (out.is_file() and out.read_bytes() == data):
        d.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, out)
    return str(out)


_TURTLE: dict[str, str] = {}


def _compiled(key: str, spec: dict) -> str:
    """The Turtle of a spec, remembered for the last few specs (a test often loads one twice: once to
    plan, once fresh for the validator). Same as ``owlassembly.models.generate.to_knowledge_base``."""
    if key not in _TURTLE:
        if len(_TURTLE) > 32:
            _TURTLE.clear()
        _TURTLE[key] = compile_spec(spec)
    return _TURTLE[key]


# ---------------------------------------------------------------------------------- raw triples
def _objects_by_subject(kb, prop: str) -> dict[int, list[int]]:
    p = kb.terms.find_iri(prop)
    out: dict[int, list[int]] = defaultdict(list)
    if p is not None:
        for s, _p, o in kb.store.match(None, p, None):
            out[s].append(o)
    return out


def has_affordance(kb) -> frozenset[tuple[str, str]]:
    """Every asserted ``part oa:hasAffordance affordance`` pair, as IRI texts."""
    return frozenset((kb.text(s), kb.text(o)) for s, objs in _objects_by_subject(kb, ASSEMBLY_NS + "hasAffordance").items()
                     for o in objs)


def _holder_connection_types(kb) -> set[int]:
    sub = kb.terms.find_iri(RDFS_SUBCLASS)
    holder = kb.terms.find_iri(ASSEMBLY_NS + "HolderConnection")
    if sub is None or holder is None:
        return set()
    return {s for s, _p, _o in kb.store.match(None, sub, holder)}


def consumption(kb) -> dict[str, list[str]]:
    """Connection -> the affordances it consumes (every subject of oa:consumesAffordance)."""
    return {kb.text(c): [kb.text(a) for a in affs]
            for c, affs in _objects_by_subject(kb, ASSEMBLY_NS + "consumesAffordance").items()}


def part_connections(kb) -> dict[str, list[str]]:
    """Connections that are not holder connections -> the distinct parts whose affordances they consume
    (in the order consumed)."""
    holder_types = _holder_connection_types(kb)
    types = _objects_by_subject(kb, kb.text(kb.RDF_TYPE))
    owners = defaultdict(list)
    for part, affs in _objects_by_subject(kb, ASSEMBLY_NS + "hasAffordance").items():
        for a in affs:
            owners[a].append(part)
    out: dict[str, list[str]] = {}
    for c, affs in _objects_by_subject(kb, ASSEMBLY_NS + "consumesAffordance").items():
        if any(t in holder_types for t in types.get(c, ())):
            continue
        parts = []
        for a in affs:
            for p in owners.get(a, ()):
                if kb.text(p) not in parts:
                    parts.append(kb.text(p))
        out[kb.text(c)] = parts
    return out


def assemblages_using(kb) -> dict[str, list[str]]:
    """Connection -> the assemblages that use it (``oa:usesConnection``)."""
    out: dict[str, list[str]] = defaultdict(list)
    for a, cs in _objects_by_subject(kb, ASSEMBLY_NS + "usesConnection").items():
        for c in cs:
            out[kb.text(c)].append(kb.text(a))
    return out


def part_usage(kb) -> Counter[str]:
    """Scene part (local name) -> how many part connections consume one of its affordances."""
    return Counter(p.rsplit("#", 1)[-1] for parts in part_connections(kb).values() for p in parts)


def soundness_violations(kb, initial_has_affordance: frozenset | None = None) -> list[str]:
    """What is wrong with the belief state, read from the triples:

    * an affordance consumed by more than one connection;
    * a (non-holder) connection joining fewer than two distinct parts;
    * a connection used by more than one assemblage (each assemblage establishes its own connection);
    * an affordance that belongs to several parts (hasAffordance is inverse-functional);
    * with the initial ``hasAffordance`` pairs given: a part that gained or lost an affordance
      (planning connects parts; it never moves a feature from one part to another).
    """
    short = lambda iri: iri.rsplit("#", 1)[-1]
    out: list[str] = []
    users: dict[str, list[str]] = defaultdict(list)
    for c, affs in consumption(kb).items():
        for a in affs:
            users[a].append(c)
    for a, cs in sorted(users.items()):
        if len(cs) > 1:
            out.append(f"affordance {short(a)} is consumed by {len(cs)} connections: "
                       + ", ".join(sorted(short(c) for c in cs)))
    for c, parts in sorted(part_connections(kb).items()):
        if len(parts) < 2:
            out.append(f"connection {short(c)} joins {len(parts)} distinct part(s): "
                       + (", ".join(short(p) for p in parts) or "none"))
    for c, assemblages in sorted(assemblages_using(kb).items()):
        if len(assemblages) > 1:
            out.append(f"connection {short(c)} is used by {len(assemblages)} assemblages: "
                       + ", ".join(sorted(short(a) for a in assemblages)))
    owners: dict[str, list[str]] = defaultdict(list)
    now = has_affordance(kb)
    for p, a in now:
        owners[a].append(p)
    for a, ps in sorted(owners.items()):
        if len(ps) > 1:
            out.append(f"affordance {short(a)} belongs to {len(ps)} parts: " + ", ".join(sorted(short(p) for p in ps)))
    if initial_has_affordance is not None:
        for p, a in sorted(initial_has_affordance - now):
            out.append(f"part {short(p)} lost its affordance {short(a)}")
        for p, a in sorted(now - initial_has_affordance):
            out.append(f"part {short(p)} gained the affordance {short(a)}")
    return out
