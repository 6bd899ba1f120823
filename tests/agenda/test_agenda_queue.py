"""The agenda as a priority queue: best selection vector first, FIFO among equals, O(log n)
removal, an item pushed again takes its new place (paper §5.3)."""

from __future__ import annotations

import dataclasses
import random

import pytest

from owlassembly.agenda import Agenda, Item, ItemKind
from owlassembly.agenda.items import Desc
from owlassembly.agenda.strategy import Criterion, CriterionKind


def _item(serial: int) -> Item:
    return Item(serial, ItemKind.DECOMPOSE, serial, 1, None, 1, 0, ("cause", serial))


def _order(vector: tuple, seq: int) -> tuple:
    return (Desc(vector), seq)


def test_best_vector_first_and_fifo_among_equals():
    a = Agenda()
    for serial, vector in ((1, (0, 1)), (2, (1, 0)), (3, (0, 1)), (4, (1, 0))):
        a.push(_item(serial), _order(vector, serial))
    assert [it.serial for it in a] == [2, 4, 1, 3]
    assert [a.pop().serial for _ in range(4)] == [2, 4, 1, 3]
    assert not a and len(a) == 0
    with pytest.raises(IndexError):
        a.pop()


def test_discard_retain_and_push_again():
    a = Agenda()
    x, y, z = _item(1), _item(2), _item(3)
    for it, v in ((x, 5), (y, 3), (z, 1)):
        a.push(it, _order((v,), it.serial))
    assert a.discard(y) and not a.discard(y) and y not in a
    assert [it.serial for it in a] == [1, 3]
    a.push(x, _order((0,), 9))  # x pushed again with a worse vector: its old entry is skipped
    assert len(a) == 2 and [a.pop().serial for _ in range(2)] == [3, 1]
    for it, v in ((x, 5), (y, 3), (z, 1)):
        a.push(it, _order((v,), 10 + it.serial))
    a.retain(lambda it: it.serial != 1)
    assert a == [y, z] and len(a) == 2


def test_items_are_immutable_and_a_new_version_takes_the_old_place():
    a = Agenda()
    x, y = _item(1), _item(2)
    a.push(x, _order((5,), 1))
    a.push(y, _order((3,), 2))
    with pytest.raises(AttributeError):
        x.card = 2  # type: ignore[misc]
    x2 = x.evolve(card=2)
    assert (x2.serial, x2.card, x.card) == (1, 2, 1) and x2 is not x
    a.swap(x2)
    assert x2 in a and x not in a and a.current(1) is x2 and len(a) == 2
    assert a.order(x2) == _order((5,), 1)
    assert a.pop() is x2 and a.pop() is y and not a  # the old version's entry is skipped
    with pytest.raises(ValueError, match="positive cardinality"):
        x.evolve(card=0)



def test_evolve_is_replace_for_every_field():
    # Item.evolve spells out the fields (the planner evolves an item on every pop): a field added
    # to Item and forgotten there would be dropped silently
    x = Item(7, ItemKind.DECOMPOSE, 3, -4, None, 2, 1, (3, None), inhibition=1, local=(3, None), inner=(5, None))
    values = {"serial": 8, "kind": ItemKind.DETACH, "subject": 9, "prop": 10, "domain": "D", "card": 3,
              "depth": 2, "cause": (1, None), "inhibition": 4, "local": (2, None), "inner": (6, None)}
    assert set(values) == {f.name for f in dataclasses.fields(Item)}
    assert repr(x.evolve()) == repr(dataclasses.replace(x))
    for name, value in values.items():
        assert repr(x.evolve(**{name: value})) == repr(dataclasses.replace(x, **{name: value})), name
    # every field at once (a new item in all but the class)
    assert repr(x.evolve(**values)) == repr(dataclasses.replace(x, **values))
    with pytest.raises(TypeError, match="no field 'bogus'"):
        x.evolve(bogus=1)

def test_same_order_as_a_sorted_list_on_random_operations():
    rng = random.Random(7)
    a, ref, seq = Agenda(), [], 0
    orders: dict = {}
    for serial in range(1, 400):
        op = rng.random()
        if op < 0.5 or not ref:
            seq += 1
            it = _item(serial)
            orders[serial] = _order((rng.randrange(3), rng.randrange(3)), seq)
            a.push(it, orders[serial])
            ref.append(it)
        elif op < 0.65:
            victim = rng.choice(ref)
            ref.remove(victim)
            assert a.discard(victim)
        elif op < 0.8:
            old = rng.choice(ref)  # a new version keeps the place
            new = old.evolve(card=old.card + 1)
            a.swap(new)
            ref[ref.index(old)] = new
        else:
            ref.sort(key=lambda i: orders[i.serial])
            assert a.pop() is ref.pop(0)
        assert len(a) == len(ref)
    assert list(a) == sorted(ref, key=lambda i: orders[i.serial])


def test_criterion_kinds_are_an_enum():
    assert Criterion("depth", 1.0).kind is CriterionKind.DEPTH
    with pytest.raises(ValueError, match="unknown selection criterion kind 'deepness'"):
        Criterion("deepness", 1.0)
