"""The array-backed store (TripleStore after a compacting add_bulk) against the plain dict store.

Random sequences of additions, removals, bulk additions and (nested, committed or rolled back)
transactions run on both; after every operation everything observable must agree: content,
every enumeration order, version, removals, epoch and node versions.
"""

from __future__ import annotations

import itertools

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from owlassembly.store import TripleStore

V = st.integers(min_value=0, max_value=5)
TRIPLE = st.tuples(V, V, V)


def observe(store: TripleStore, ids=range(7)) -> list:
    out = [len(store), list(store.match()), store.version, store.removals, store.epoch,
           dict(store.node_version)]
    for a in ids:
        out.append(list(store.match(a, None, None)))
        out.append(list(store.match(None, a, None)))
        out.append(list(store.match(None, None, a)))
        out.append(list(store.properties_of(a)))
        out.append(list(store.incoming(a)))
        out.append(list(store.subjects_of_property(a)))
        for b in ids:
            out.append(list(store.objects(a, b)))
            out.append(store.first_object(a, b))
            out.append(list(store.subjects(a, b)))
            out.append(list(store.predicates(a, b)))
            out.append(list(store.match(a, b, None)))
            out.append(list(store.match(a, None, b)))
            out.append(list(store.match(None, a, b)))
            for c in ids:
                out.append((a, b, c) in store)
                out.append(list(store.match(a, b, c)))
    return out


class Boom(Exception):
    pass


# an operation: ("add", t) | ("remove", t) | ("bulk", [t...]) | ("tx", [ops...], raise?)
OPS = st.deferred(lambda: st.one_of(
    st.tuples(st.just("add"), TRIPLE),
    st.tuples(st.just("remove"), TRIPLE),
    st.tuples(st.just("bulk"), st.lists(TRIPLE, max_size=12)),
    st.tuples(st.just("tx"), st.lists(OPS, max_size=6), st.booleans()),
))


def apply(store: TripleStore, op, compact: bool, depth: int = 0):
    kind = op[0]
    if kind == "add":
        return store.add(*op[1])
    if kind == "remove":
        return store.remove(*op[1])
    if kind == "bulk":
        return store.add_bulk(op[1], compact=compact) if depth == 0 else store.add_bulk(op[1])
    _, body, fail = op
    results = []
    try:
        with store.transaction() as changes:
            for inner in body:
                results.append(apply(store, inner, compact, depth + 1))
            if fail:
                raise Boom
    except Boom:
        results.append("rolled back")
    else:
        results.append([(c.op, c.triple, c.version) for c in changes])
    return results


@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(TRIPLE, max_size=15), st.lists(TRIPLE, max_size=25), st.lists(OPS, max_size=12))
def test_compacted_store_behaves_like_the_dict_store(first, bulk, ops):
    ref, new = TripleStore(), TripleStore()
    for t in first:
        assert ref.add(*t) == new.add(*t)
    assert ref.add_bulk(bulk, compact=False) == new.add_bulk(bulk, compact=True)
    assert type(new).__name__ == "_LayeredStore"
    assert observe(ref) == observe(new)
    for op in ops:
        assert apply(ref, op, False) == apply(new, op, True), op
        assert observe(ref) == observe(new), op


@pytest.mark.slow
@settings(max_examples=100, deadline=None)
@given(st.lists(TRIPLE, max_size=25), st.lists(OPS, max_size=8), st.lists(TRIPLE, max_size=25),
       st.lists(OPS, max_size=8))
def test_compacting_twice_keeps_every_order(bulk1, ops1, bulk2, ops2):
    ref, new = TripleStore(), TripleStore()
    ref.add_bulk(bulk1, compact=False)
    new.add_bulk(bulk1, compact=True)
    for op in ops1:
        apply(ref, op, False)
        apply(new, op, False)
    assert ref.add_bulk(bulk2, compact=False) == new.add_bulk(bulk2, compact=True)
    assert observe(ref) == observe(new)
    for op in ops2:
        assert apply(ref, op, False) == apply(new, op, True)
        assert observe(ref) == observe(new)


def test_compacted_store_answers_big_groups_with_views():
    ref, new = TripleStore(), TripleStore()
    data = [(s, 1, 2) for s in range(3, 2000)] + [(2, 1, o) for o in range(3, 1000)]
    ref.add_bulk(data, compact=False)
    new.add_bulk(data, compact=True)
    assert list(new.subjects(1, 2)) == list(ref.subjects(1, 2))
    assert 1500 in new.subjects(1, 2) and 2 not in new.subjects(1, 2) and len(new.subjects(1, 2)) == 1997
    assert 999 in new.objects(2, 1) and 1000 not in new.objects(2, 1)
    for st_ in (ref, new):
        with pytest.raises(Boom), st_.transaction():
            st_.remove(7, 1, 2)
            st_.add(7, 1, 2)
            st_.add(1, 1, 2)
            raise Boom
        st_.remove(5, 1, 2)
        st_.add(5, 1, 2)
    ids = list(itertools.chain(range(8), [1500, 1999, 999]))
    assert observe(ref, ids) == observe(new, ids)


def test_bulk_that_raises_adds_nothing_to_a_compacted_store():
    st_ = TripleStore()
    st_.add_bulk([(1, 2, 3), (4, 5, 6)], compact=True)

    def gen():
        yield (7, 8, 9)
        raise Boom

    before = observe(st_, range(10))
    with pytest.raises(Boom):
        st_.add_bulk(gen(), compact=True)
    assert observe(st_, range(10)) == before


@settings(max_examples=100, deadline=None)
@given(st.lists(TRIPLE, max_size=30), st.lists(TRIPLE, max_size=30))
def test_add_flat_is_add_one_by_one(first, flat):
    ref, new = TripleStore(), TripleStore()
    for t in first:
        ref.add(*t)
        new.add(*t)
    n = sum(ref.add(*t) for t in flat)
    assert new.add_flat([v for t in flat for v in t]) == n
    assert observe(ref) == observe(new)
