"""Agenda items and the agenda (paper §5.1, §5.3) as units: an item's identity and key, its text
in the reference notation, and the agenda's order under push, pop, discard, retain and swap.

Part of the fast test set of ``make mutate`` (issue 20): every test builds what it needs in a
few milliseconds."""

from __future__ import annotations

import pytest

from owlassembly.agenda.items import Agenda, Desc, Item, ItemKind, is_individual_domain
from owlassembly.classexpr import Named
from owlassembly.reasoning.explain import Individual, Individuals

TTL = """\
ex:hasPart a owl:ObjectProperty .
ex:Wing a owl:Class .
ex:plane a ex:Wing .
"""


def _item(serial: int, kind=ItemKind.DECOMPOSE, *, subject=1, prop=2, domain=None, card=1, cause=None) -> Item:
    return Item(serial, kind, subject, prop, domain, card, 0, ("cause", serial) if cause is None else cause)


def _order(v, seq):
    return (Desc(v), seq)


# ------------------------------------------------------------------------------------- items
def test_an_item_needs_a_positive_cardinality():
    assert _item(1, card=1).card == 1
    with pytest.raises(ValueError, match=r"^an agenda item needs a positive cardinality$"):
        _item(1, card=0)
    with pytest.raises(ValueError, match=r"^an agenda item needs a positive cardinality$"):
        _item(1, card=-1)


def test_evolve_keeps_the_serial_and_changes_only_what_is_asked():
    it = Item(7, ItemKind.INTEGRATE, 3, 4, Named(5), 2, 1, (3, Named(6)), inhibition=1)
    new = it.evolve(card=1, inhibition=2)
    assert (new.serial, new.kind, new.subject, new.prop, new.domain, new.depth, new.cause) == \
        (7, ItemKind.INTEGRATE, 3, 4, Named(5), 1, (3, Named(6)))
    assert (new.card, new.inhibition) == (1, 2) and (it.card, it.inhibition) == (2, 1)
    assert it.local is None and it.inner is None and Item(1, ItemKind.DETACH, 1, 1, None, 1, 0, None).inhibition == 0


def test_key_identifies_the_item_by_what_it_is_about_not_its_serial():
    a = Item(1, ItemKind.DECOMPOSE, 3, 4, Named(5), 1, 0, (3, Named(9)))
    b = Item(2, ItemKind.DECOMPOSE, 3, 4, Named(5), 2, 3, (3, Named(9)))
    assert a.key() == b.key() == (ItemKind.DECOMPOSE, 3, 4, Named(5), (3, Named(9)))
    assert a.key() != Item(3, ItemKind.INTEGRATE, 3, 4, Named(5), 1, 0, (3, Named(9))).key()
    assert a.key() != Item(3, ItemKind.DECOMPOSE, 8, 4, Named(5), 1, 0, (3, Named(9))).key()
    assert a.key() != Item(3, ItemKind.DECOMPOSE, 3, 8, Named(5), 1, 0, (3, Named(9))).key()
    assert a.key() != Item(3, ItemKind.DECOMPOSE, 3, 4, Named(8), 1, 0, (3, Named(9))).key()
    # an item caused by another item is keyed by its cause's serial
    child = Item(4, ItemKind.CLASSIFY, 3, 0, Named(5), 1, 0, a)
    assert child.key() == (ItemKind.CLASSIFY, 3, 0, Named(5), ("item", 1))
    assert child.key() == Item(5, ItemKind.CLASSIFY, 3, 0, Named(5), 1, 0, a.evolve(card=3)).key()
    with pytest.raises(AssertionError, match=r"^a probe item has no key$"):
        Item(6, ItemKind.CLASSIFY, 3, 0, Named(5), 1, 0, None).key()


def test_describe_speaks_the_reference_notation(small_kb):
    kb = small_kb(TTL)
    plane, has_part, wing = kb.iri("ex:plane"), kb.iri("ex:hasPart"), Named(kb.iri("ex:Wing"))
    assert Item(1, ItemKind.CLASSIFY, plane, has_part, wing, 1, 0, None).describe(kb) == "classify plane Wing"
    assert Item(1, ItemKind.DECOMPOSE, plane, has_part, wing, 1, 0, None).describe(kb) == \
        "decompose plane −hasPart→ Wing"
    assert Item(1, ItemKind.INTEGRATE, plane, ~has_part, wing, 2, 0, None).describe(kb) == \
        "integrate plane −hasPart⁻→ Wing ×2"
    assert Item(1, ItemKind.DETACH, plane, has_part, Individual(plane), 3, 0, None).describe(kb) == \
        "detach plane −hasPart→ plane ×3"


def test_individual_domains_are_told_apart_from_class_expressions():
    assert is_individual_domain(Individual(1)) and is_individual_domain(Individuals((1, 2)))
    assert not is_individual_domain(Named(1)) and not is_individual_domain(1) and not is_individual_domain(None)


# ------------------------------------------------------------------------------------ vectors
def test_selection_vectors_sort_descending():
    assert Desc((2, 0)) < Desc((1, 9)) and not Desc((1, 9)) < Desc((2, 0))
    assert not Desc((1,)) < Desc((1,))
    assert Desc((1, 2)) == Desc((1, 2)) and Desc((1, 2)) != Desc((1, 3)) and Desc((1,)) != (1,)
    assert sorted([Desc((0,)), Desc((5,)), Desc((3,))], key=lambda d: d)[0].v == (5,)
    with pytest.raises(TypeError):
        hash(Desc((1,)))


# ------------------------------------------------------------------------------------- agenda
def test_pop_takes_the_best_item_and_fifo_among_equals():
    a = Agenda()
    assert not a and len(a) == 0 and list(a) == []
    a.push(_item(1), _order((1,), 1))
    a.push(_item(2), _order((3,), 2))
    a.push(_item(3), _order((3,), 3))
    assert a and len(a) == 3
    assert [x.serial for x in a] == [2, 3, 1]
    assert a.pop().serial == 2 and a.pop().serial == 3 and a.pop().serial == 1
    with pytest.raises(IndexError, match=r"^pop from an empty agenda$"):
        a.pop()


def test_an_item_pushed_again_is_popped_once_at_its_new_place():
    a = Agenda()
    x, y = _item(1), _item(2)
    a.push(x, _order((5,), 1))
    a.push(y, _order((3,), 2))
    a.push(x, _order((1,), 3))       # deferred: now behind y
    assert len(a) == 2 and a.order(x) == _order((1,), 3)
    assert a.pop() is y and a.pop() is x
    with pytest.raises(IndexError):
        a.pop()                       # x's old entry does not come back


def test_swap_keeps_the_place_and_the_old_version_is_gone():
    a = Agenda()
    x, y = _item(1), _item(2)
    a.push(x, _order((5,), 1))
    a.push(y, _order((3,), 2))
    x2 = x.evolve(card=4)
    a.swap(x2)
    assert a.current(1) is x2 and a.current(2) is y and a.current(9) is None
    assert x2 in a and x not in a and len(a) == 2
    assert a.pop() is x2 and a.pop() is y and not a
    with pytest.raises(KeyError):
        a.swap(_item(9))              # not on the agenda


def test_contains_is_about_this_version_of_this_item():
    a = Agenda()
    x = _item(1)
    a.push(x, _order((0,), 1))
    assert x in a and _item(1) not in a and "x" not in a and 1 not in a and _item(2) not in a


def test_discard_removes_any_version_once():
    a = Agenda()
    x, y = _item(1), _item(2)
    a.push(x, _order((2,), 1))
    a.push(y, _order((1,), 2))
    assert a.discard(x.evolve(card=2)) is True      # another version of x: x goes
    assert a.discard(x) is False and len(a) == 1 and x not in a
    assert a.pop() is y and not a


def test_many_discards_leave_the_order_intact():
    """Discarding most items (the heap is compacted on the way) keeps the rest in order."""
    a = Agenda()
    items = [_item(i) for i in range(200)]
    for it in items:
        a.push(it, _order((it.serial % 7,), it.serial))
    for it in items:
        if it.serial % 10:
            assert a.discard(it)
    assert len(a._heap) < 200          # compacted: the discarded entries are not kept for ever
    left = [it for it in items if not it.serial % 10]
    want = sorted(left, key=lambda it: (-(it.serial % 7), it.serial))
    assert list(a) == want
    assert [a.pop() for _ in range(len(want))] == want and not a


def test_few_discards_do_not_compact():
    a = Agenda()
    for i in range(80):
        a.push(_item(i), _order((0,), i))
    for i in range(10):
        a.discard(_item(i))
    assert len(a._heap) == 80 and len(a) == 70   # lazy deletion: stale entries stay until popped
    assert [a.pop().serial for _ in range(70)] == list(range(10, 80))


def test_retain_keeps_order_and_drops_the_rest():
    a = Agenda()
    for i, v in ((1, 1), (2, 3), (3, 2), (4, 5)):
        a.push(_item(i), _order((v,), i))
    a.retain(lambda it: it.serial % 2 == 0)
    assert [x.serial for x in a] == [4, 2] and len(a) == 2
    assert a.pop().serial == 4 and a.pop().serial == 2 and not a


def test_agendas_compare_by_their_items_in_order():
    a, b = Agenda(), Agenda()
    x, y = _item(1), _item(2)
    a.push(x, _order((2,), 1))
    a.push(y, _order((1,), 2))
    b.push(y, _order((1,), 2))
    assert a == [x, y] and a != [y, x] and a != b
    b.push(x, _order((2,), 1))
    assert a == b and a.__ne__(b) is False
    assert (a == 3) is False and a.__eq__(3) is NotImplemented
    with pytest.raises(TypeError):
        hash(a)
