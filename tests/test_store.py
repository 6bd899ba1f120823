"""TripleStore: index lookups, insertion-order enumeration, version counter, transactions."""

from __future__ import annotations

import itertools

import pytest

from owlassembly.store import Change, Op, TripleStore

# a small graph with shared subjects, predicates and objects, in a fixed insertion order
TRIPLES = [
    (1, 10, 100), (1, 10, 101), (1, 11, 100), (2, 10, 100),
    (2, 11, 102), (3, 12, 101), (1, 12, 103), (3, 10, 100),
]


@pytest.fixture
def store() -> TripleStore:
    st = TripleStore()
    for t in TRIPLES:
        assert st.add(*t)
    return st


def snapshot(st: TripleStore):
    """Everything observable about a store's content, including enumeration order of every index."""
    subjects = sorted({s for s, _, _ in TRIPLES} | {s for s, _, _ in st.match()})
    preds = sorted({p for _, p, _ in TRIPLES} | {p for _, p, _ in st.match()})
    objs = sorted({o for _, _, o in TRIPLES} | {o for _, _, o in st.match()})
    out = [len(st), list(st.match())]
    for s in subjects:
        out.append(list(st.match(s, None, None)))
        out.append(list(st.properties_of(s)))
        for p in preds:
            out.append(list(st.objects(s, p)))
    for p in preds:
        out.append(list(st.match(None, p, None)))
        out.append(list(st.subjects_of_property(p)))
        for o in objs:
            out.append(list(st.subjects(p, o)))
    for o in objs:
        out.append(list(st.match(None, None, o)))
        out.append(list(st.incoming(o)))
        for s in subjects:
            out.append(list(st.predicates(s, o)))
    return out


# ---------------------------------------------------------------------------------- matching
@pytest.mark.parametrize("mask", list(itertools.product([False, True], repeat=3)),
                         ids=lambda m: "".join("spo"[i] if b else "_" for i, b in enumerate(m)))
def test_match_every_wildcard_combination(store, mask):
    for probe in [*TRIPLES, (1, 10, 999), (9, 10, 100), (1, 99, 100)]:
        pattern = [v if bound else None for v, bound in zip(probe, mask, strict=True)]
        expected = [t for t in TRIPLES
                    if all(q is None or q == v for q, v in zip(pattern, t, strict=True))]
        got = list(store.match(*pattern))
        assert sorted(got) == sorted(expected), pattern
        assert len(got) == len(set(got))


def test_match_enumerates_in_insertion_order(store):
    assert list(store.match()) == [  # grouped by subject, then predicate, in first-seen order
        (1, 10, 100), (1, 10, 101), (1, 11, 100), (1, 12, 103),
        (2, 10, 100), (2, 11, 102), (3, 12, 101), (3, 10, 100)]
    assert list(store.match(1, 10, None)) == [(1, 10, 100), (1, 10, 101)]
    assert list(store.match(None, 10, 100)) == [(1, 10, 100), (2, 10, 100), (3, 10, 100)]
    assert list(store.match(None, None, 100)) == [(1, 10, 100), (1, 11, 100), (2, 10, 100), (3, 10, 100)]
    assert list(store.objects(1, 10)) == [100, 101]
    assert list(store.subjects(10, 100)) == [1, 2, 3]
    assert list(store.predicates(1, 100)) == [10, 11]
    assert list(store.properties_of(1)) == [10, 11, 12]
    assert list(store.subjects_of_property(10)) == [1, 2, 3]
    assert list(store.incoming(101)) == [(1, 10), (3, 12)]
    assert store.first_object(1, 10) == 100
    assert store.first_object(1, 99) is None


def test_insertion_order_is_independent_of_value_order():
    st = TripleStore()
    for o in (50, 7, 30, 1):
        st.add(5, 1, o)
    assert list(st.objects(5, 1)) == [50, 7, 30, 1]


def test_lookups_of_unknown_keys_are_empty(store):
    assert list(store.objects(42, 10)) == []
    assert list(store.subjects(10, 42)) == []
    assert list(store.predicates(42, 100)) == []
    assert list(store.properties_of(42)) == []
    assert list(store.incoming(42)) == []
    assert list(store.subjects_of_property(42)) == []


# ---------------------------------------------------------------------------------- changes
def test_add_and_remove_are_idempotent(store):
    n, v = len(store), store.version
    assert store.add(1, 10, 100) is False
    assert (len(store), store.version) == (n, v)
    assert store.remove(1, 10, 100) is True
    assert (1, 10, 100) not in store
    assert store.remove(1, 10, 100) is False
    assert store.remove(77, 77, 77) is False
    assert len(store) == n - 1
    assert store.add(1, 10, 100) is True
    assert (1, 10, 100) in store
    assert len(store) == n


def test_remove_updates_every_index(store):
    store.remove(3, 12, 101)
    assert list(store.match(3, None, None)) == [(3, 10, 100)]
    assert list(store.match(None, 12, None)) == [(1, 12, 103)]
    assert list(store.match(None, None, 101)) == [(1, 10, 101)]
    assert list(store.predicates(3, 101)) == []


def test_removing_everything_leaves_an_empty_store(store):
    for t in TRIPLES:
        assert store.remove(*t)
    assert len(store) == 0
    assert list(store.match()) == []
    for t in reversed(TRIPLES):
        store.add(*t)
    assert sorted(store.match()) == sorted(TRIPLES)


def test_add_many_counts_new_triples():
    st = TripleStore()
    assert st.add_many([(1, 2, 3), (1, 2, 3), (4, 5, 6)]) == 2
    assert len(st) == 2


def test_version_counts_effective_changes(store):
    v = store.version
    assert v == len(TRIPLES)
    store.add(1, 10, 100)      # already there
    store.remove(9, 9, 9)      # not there
    assert store.version == v
    store.add(9, 9, 9)
    assert store.version == v + 1
    store.remove(9, 9, 9)
    assert store.version == v + 2


# ---------------------------------------------------------------------------------- transactions
def test_transaction_commit_returns_change_log(store):
    v0 = store.version
    with store.transaction() as changes:
        store.add(4, 10, 100)
        store.remove(1, 10, 100)
        store.add(1, 10, 100)      # back again: two log entries
        store.add(4, 10, 100)      # no-op: not logged
    assert changes == [
        Change(Op.ASSERT, (4, 10, 100), v0 + 1),
        Change(Op.RETRACT, (1, 10, 100), v0 + 2),
        Change(Op.ASSERT, (1, 10, 100), v0 + 3),
    ]
    assert (4, 10, 100) in store and (1, 10, 100) in store
    assert store.version == v0 + 3


def test_nested_commit_logs_inner_changes_in_both(store):
    with store.transaction() as outer:
        store.add(4, 1, 1)
        with store.transaction() as inner:
            store.add(4, 1, 2)
        store.add(4, 1, 3)
    assert [c.triple for c in inner] == [(4, 1, 2)]
    assert [c.triple for c in outer] == [(4, 1, 1), (4, 1, 2), (4, 1, 3)]


def test_changes_outside_transactions_are_not_logged(store):
    with store.transaction() as changes:
        pass
    store.add(5, 5, 5)
    with store.transaction() as later:
        store.add(6, 6, 6)
    assert changes == []
    assert [c.triple for c in later] == [(6, 6, 6)]


class Boom(Exception):
    pass


def _churn(st: TripleStore) -> None:
    """Every kind of change, including emptying whole index entries and re-adding removed triples."""
    st.add(4, 10, 100)
    st.add(1, 13, 104)
    st.remove(1, 10, 100)       # first object of (1, 10), first subject of (10, 100)
    st.remove(3, 12, 101)
    st.remove(3, 10, 100)       # subject 3 disappears entirely
    st.remove(1, 12, 103)       # object 103 and (1, 12) disappear
    st.add(3, 12, 101)          # re-added, so it would now sit at the end
    st.remove(2, 11, 102)


def test_rollback_restores_the_store_exactly(store):
    before = snapshot(store)
    with pytest.raises(Boom), store.transaction() as changes:
        _churn(store)
        raise Boom
    assert snapshot(store) == before
    assert changes == []


def test_rollback_after_many_removals_and_readds(store):
    before = snapshot(store)
    with pytest.raises(Boom), store.transaction():
        for t in TRIPLES:
            store.remove(*t)
        for t in TRIPLES[::2]:
            store.add(*t)
        for t in TRIPLES[1::2]:
            store.add(*t)
        raise Boom
    assert snapshot(store) == before


def test_nested_rollback_undoes_only_the_inner_block(store):
    with store.transaction() as outer:
        store.add(4, 10, 100)
        mid = snapshot(store)
        with pytest.raises(Boom), store.transaction():
            _churn(store)
            raise Boom
        assert snapshot(store) == mid
        store.add(4, 10, 101)
    assert [c.triple for c in outer] == [(4, 10, 100), (4, 10, 101)]
    assert (4, 10, 100) in store and (4, 10, 101) in store


def test_outer_rollback_undoes_committed_inner_blocks(store):
    before = snapshot(store)
    with pytest.raises(Boom), store.transaction():
        store.remove(2, 10, 100)
        with store.transaction() as inner:
            _churn(store)
        assert inner
        raise Boom
    assert snapshot(store) == before


def test_store_is_usable_after_rollback(store):
    with pytest.raises(Boom), store.transaction():
        store.remove(1, 10, 100)
        raise Boom
    with store.transaction() as changes:
        store.add(8, 8, 8)
    assert [c.triple for c in changes] == [(8, 8, 8)]
    assert (1, 10, 100) in store
