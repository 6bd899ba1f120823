"""add_distractors builds its triples as arrays and interns its IRIs in one go: the result must be
the triples, the order and the term ids the one-by-one loop gives (the loop is kept here as the
reference), with the dict store and with the compacted array-backed one."""

from __future__ import annotations

import random

import pytest

from owlassembly.assembly.vocabulary import detect
from owlassembly.bench.distractors import DISTRACTOR_NS, add_distractors, part_types
from owlassembly.models.sources import bundled_product
from owlassembly.store import TripleStore


def reference(kb, n, seed, types):
    """The loop add_distractors used to run, triple by triple."""
    rng = random.Random(seed)
    terms = kb.terms
    rdf_type, named_ind = kb.RDF_TYPE, kb.tbox.NAMED_INDIVIDUAL
    has_aff = terms.iri(detect(kb).hasAffordance)
    prefix = DISTRACTOR_NS + f"s{seed}_"
    out = []
    for i in range(n):
        pt = types[rng.randrange(len(types))]
        part = terms.iri(f"{prefix}{pt.name}_{i}")
        out += [(part, rdf_type, pt.cls), (part, rdf_type, named_ind)]
        j = 0
        for acls, _aname, k in pt.affordances:
            for _ in range(k):
                j += 1
                aff = terms.iri(f"{prefix}a{i}_{j}")
                out += [(aff, rdf_type, acls), (aff, rdf_type, named_ind), (part, has_aff, aff)]
    return out


def state(kb):
    st = kb.store
    typed = list(st.subjects_of_property(kb.RDF_TYPE))
    # (blank node labels differ between two loads of the same file; their ids do not)
    texts = ["_:" if kb.terms.is_bnode(i) else kb.terms.text(i) for i in range(len(kb.terms))]
    return (len(st), list(st.match()), texts,
            [list(st.objects(x, kb.RDF_TYPE)) for x in typed[-50:]],
            [list(st.incoming(x)) for x in typed[-50:]], typed[-200:])


@pytest.mark.parametrize("compact", [False, True])
def test_bulk_distractors_equal_the_one_by_one_loop(monkeypatch, compact):
    if compact:
        monkeypatch.setattr(TripleStore, "COMPACT_MIN", 100)
    kb_a, _t, _s = bundled_product("plane")
    kb_b, _t, _s = bundled_product("plane")
    types = part_types(kb_a)
    triples = reference(kb_a, 300, 7, types)
    kb_a.store.add_bulk(triples, compact=compact)
    rep = add_distractors(kb_b, 300, 7, part_types(kb_b))
    assert (type(kb_b.store).__name__ == "_LayeredStore") == compact
    assert state(kb_a) == state(kb_b)
    assert rep.triples == len(triples) and len(rep.parts) == 300
    has_aff = kb_a.terms.find_iri(detect(kb_a).hasAffordance)
    owners = list(dict.fromkeys(s for s, p, _o in triples if p == has_aff))
    assert [p for p in rep.parts if p in set(owners)] == owners
    assert sum(rep.by_type.values()) == 300


def test_same_seed_twice_is_refused_and_changes_nothing():
    kb, _t, _s = bundled_product("plane")
    add_distractors(kb, 20, 3)
    before = (len(kb.terms), list(kb.store.match()))
    with pytest.raises(ValueError, match="exists already"):
        add_distractors(kb, 20, 3)
    assert (len(kb.terms), list(kb.store.match())) == before
