"""Class expressions as values: the reasoner keys its caches on them, so equality, hashing,
pickling (service task templates) and the text of messages must hold for every kind."""

from __future__ import annotations

import copy
import pickle

import pytest

from owlassembly.classexpr import And, Card, Named, Not, OneOf, Only, Or, Some, Value, and_of, or_of

A, B = Named(1), Named(2)

KINDS = [A, Some(5, A), Only(5, A), Value(5, 7), Card(5, 1, 1, A), Card(5, 1, None, A, qualified_minmax=True),
         And((A, Some(5, B))), Or((A, B)), Not(A), OneOf((7, 8))]


def test_restrictions_of_different_kinds_over_the_same_property_and_filler_differ():
    # they are tuples of (prop, filler, tag): the tag alone tells a Some from an Only
    assert Some(5, A) != Only(5, A) and hash(Some(5, A)) != hash(Only(5, A))
    assert Value(5, 1) != Some(5, 1)  # type: ignore[arg-type]
    assert len({Some(5, A), Only(5, A), Card(5, 1, 1, A), Value(5, 1)}) == 4
    assert Card(5, 1, 1, A) != Card(5, 1, 1, A, qualified_minmax=True)
    assert Card(5, 1, None, A) != Card(5, 1, 1, A)


@pytest.mark.parametrize("e", KINDS, ids=repr)
def test_equal_expressions_are_one_cache_key(e):
    twin = copy.deepcopy(e)
    assert twin == e and twin is not e and hash(twin) == hash(e)
    assert {e: 1}[twin] == 1
    assert all(e != other for other in KINDS if other is not e)


@pytest.mark.parametrize("e", KINDS, ids=repr)
def test_expressions_pickle_to_themselves(e):
    back = pickle.loads(pickle.dumps(e, protocol=pickle.HIGHEST_PROTOCOL))
    assert back == e and type(back) is type(e) and hash(back) == hash(e)


def test_fields_and_text():
    c = Card(5, 2, None, A)
    assert (c.prop, c.min, c.max, c.filler, c.qualified_minmax) == (5, 2, None, A, False)
    assert repr(c) == "Card(prop=5, min=2, max=None, filler=Named(id=1), qualified_minmax=False)"
    assert repr(Some(5, A)) == "Some(prop=5, filler=Named(id=1))" and repr(Value(5, 7)) == "Value(prop=5, value=7)"
    assert repr(A) == "Named(id=1)" and A.id == 1
    assert Some(prop=5, filler=A) == Some(5, A)


def test_a_negative_cardinality_is_refused():
    with pytest.raises(ValueError, match="non-negative"):
        Card(5, -1, None, A)
    with pytest.raises(ValueError, match="non-negative"):
        Card(5, 0, -2, A)


def test_unions_and_intersections_are_flattened_and_deduplicated():
    assert and_of(A, and_of(A, B)) == And((A, B)) and or_of(A) == A
    assert or_of(Or((A, B)), B, Some(5, A)) == Or((A, B, Some(5, A)))
