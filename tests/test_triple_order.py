"""Plans do not depend on the order of the triples (issue 18): the loader stores a closure's
triples in a defined order (``ontology/order.py``), so a product whose triples arrive shuffled,
with other blank-node labels, plans exactly like the product as written — the same steps, the same
assertions, the same action designators."""

from __future__ import annotations

import itertools
import random
from pathlib import Path

import pyoxigraph as ox
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from owlassembly.assembly.actions import designators_text
from owlassembly.assembly.planning import plan
from owlassembly.models import product_path
from owlassembly.models.generate import compile_spec, random_product
from owlassembly.models.sources import load_source
from owlassembly.ontology.order import MAX_STRUCTURAL_HEIGHT, canonical_order, natural_key
from owlassembly.terms import IRI, BNode, Literal
from owlassembly.vocab import OWL, RDF, RDFS

EX = "http://example.org/o#"


def _shuffled(triples: list, seed: int) -> list:
    """The triples in another order, every blank node under another label."""
    rng = random.Random(seed)
    labels: dict = {}

    def relabel(t):
        if type(t) is BNode:
            return labels.setdefault(t, BNode(f"z{rng.getrandbits(32):08x}{len(labels)}"))
        return t

    out = [tuple(relabel(x) for x in t) for t in triples]
    rng.shuffle(out)
    return out


def _shape(triples: list) -> list:
    """The triples with blank nodes named by the order they first occur in (label-free)."""
    names: dict = {}
    return [tuple(names.setdefault(x, f"_:{len(names)}") if type(x) is BNode else x for x in t) for t in triples]


def _lst(items, tag):
    """An RDF list of ``items`` (blank cells ``tag0``, ``tag1``, ...)."""
    out, cells = [], [BNode(f"{tag}{i}") for i in range(len(items))]
    for i, (c, x) in enumerate(zip(cells, items, strict=True)):
        out.append((c, IRI(RDF + "first"), x))
        out.append((c, IRI(RDF + "rest"), cells[i + 1] if i + 1 < len(cells) else IRI(RDF + "nil")))
    return cells[0], out


def _graph() -> list:
    """Restrictions (two of them with the same content under different classes), an
    intersection and a union of the same members in another order, a chain of blank nodes deeper
    than the structural bound, a cycle of blank nodes, literals."""
    T, SUB = IRI(RDF + "type"), IRI(RDFS + "subClassOf")
    on, some = IRI(OWL + "onProperty"), IRI(OWL + "someValuesFrom")
    out = []
    for cls, r in (("A", "r1"), ("B", "r2"), ("A", "r3")):
        b = BNode(r)
        out += [(IRI(EX + cls), SUB, b), (b, T, IRI(OWL + "Restriction")), (b, on, IRI(EX + "p")),
                (b, some, IRI(EX + ("C" if r != "r3" else "D")))]
    for name, pred, members in (("i", "intersectionOf", ["C", "D", "E"]), ("u", "intersectionOf", ["E", "D", "C"])):
        head, cells = _lst([IRI(EX + m) for m in members], name)
        node = BNode(name + "x")
        out += [*cells, (IRI(EX + "K" + name), SUB, node), (node, IRI(OWL + pred), head)]
    deep = [BNode(f"d{i}") for i in range(MAX_STRUCTURAL_HEIGHT + 12)]
    out.append((IRI(EX + "Deep"), IRI(EX + "q"), deep[0]))
    out += [(a, IRI(EX + "q"), b) for a, b in itertools.pairwise(deep)]
    out.append((deep[-1], IRI(EX + "v"), Literal("end")))
    out += [(BNode("c1"), IRI(EX + "next"), BNode("c2")), (BNode("c2"), IRI(EX + "next"), BNode("c1")),
            (IRI(EX + "Loop"), IRI(EX + "q"), BNode("c1"))]
    out += [(IRI(EX + f"Bolt_{i}"), T, IRI(EX + "Bolt")) for i in (10, 2, 1)]
    out.append((IRI(EX + "Bolt_1"), IRI(EX + "mass"), Literal("0.5", "http://www.w3.org/2001/XMLSchema#double")))
    return out


def test_natural_key_compares_numbers_by_value():
    names = ["Bolt_10", "Bolt_2", "Bolt_1", "Bolt_02", "Bolt", "Bolt_1a", "Axle_3"]
    assert sorted(names, key=natural_key) == ["Axle_3", "Bolt", "Bolt_1", "Bolt_1a", "Bolt_02", "Bolt_2", "Bolt_10"]


def test_the_order_depends_on_the_graph_only():
    g = _graph()
    ref = _shape(canonical_order(g))
    assert len(ref) == len(set(g))
    for seed in range(8):
        assert _shape(canonical_order(_shuffled(g, seed))) == ref, seed
    # subjects in IRI order, numbers by value; lists keep their members' order
    subjects = [s.value for s, _p, _o in canonical_order(g) if type(s) is IRI]
    assert subjects == sorted(subjects, key=natural_key)
    bolts = [s.value[len(EX):] for s, p, _o in canonical_order(g) if type(s) is IRI and s.value.startswith(EX + "Bolt_")
             and p == IRI(RDF + "type")]
    assert bolts == ["Bolt_1", "Bolt_2", "Bolt_10"]


def test_a_duplicate_triple_is_kept_once():
    g = _graph()
    assert len(canonical_order(g + g[:5])) == len(set(g))


# ---------------------------------------------------------------------------------- plans
def _signature(path) -> tuple:
    loaded = load_source([path])
    p = plan(loaded.kb, loaded.target, strategy=loaded.strategy)
    kb = loaded.kb
    steps = [(s.item, s.outcome.value, [tuple(kb.text(x) for x in t) for t in s.asserted],
              [tuple(kb.text(x) for x in t) for t in s.retracted]) for s in p.steps]
    return p.status.value, steps, designators_text(p)


def _read(path: Path) -> list:
    return list(ox.parse(path.read_bytes(), format=ox.RdfFormat.TURTLE, base_iri=path.resolve().as_uri()))


def _write_shuffled(quads: list, seed: int, out: Path) -> Path:
    rng = random.Random(seed)
    labels: dict = {}

    def relabel(t):
        if isinstance(t, ox.BlankNode):
            return labels.setdefault(t.value, ox.BlankNode(f"z{rng.getrandbits(32):08x}{len(labels)}"))
        return t

    triples = [ox.Triple(relabel(q.subject), q.predicate, relabel(q.object)) for q in quads]
    rng.shuffle(triples)
    out.write_bytes(ox.serialize(triples, format=ox.RdfFormat.N_TRIPLES))
    return out


@pytest.fixture(autouse=True, scope="module")
def _no_closure_cache():
    # every load parses (a cached closure would hide the order the triples arrive in)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("OWLASSEMBLY_CACHE", "0")
        yield


@pytest.mark.parametrize("product", ["plane", "car"])
def test_a_bundled_product_with_its_triples_shuffled_plans_exactly_like_its_turtle(product, tmp_path):
    ttl = Path(product_path(product))
    ref = _signature(ttl)
    assert ref[0] == "complete" and ref[1] and ref[2]
    quads = _read(ttl)
    for seed in (1, 2):
        got = _signature(_write_shuffled(quads, seed, tmp_path / f"{product}-{seed}.nt"))
        assert got == ref, f"seed {seed}"


@settings(max_examples=6, deadline=None, derandomize=True)
@given(st.integers(0, 2**16), st.integers(0, 2**16))
def test_a_random_product_with_its_triples_shuffled_plans_exactly_like_its_turtle(tmp_path_factory, seed, order_seed):
    gp = random_product(random.Random(seed), max_parts=8, spares=seed % 2, decoys=seed % 3)
    d = tmp_path_factory.mktemp("random")
    ttl = d / "product.ttl"
    ttl.write_text(compile_spec(gp.spec), encoding="utf-8")
    ref = _signature(ttl)
    got = _signature(_write_shuffled(_read(ttl), order_seed, d / "shuffled.nt"))
    assert got == ref
