"""The agenda as a priority queue: best selection vector first, FIFO among equals, O(log n)
removal, an item pushed again takes its new place (paper §5.3)."""

from __future__ import annotations

import random

import pytest

from owlassembly.agenda import Agenda, Item, ItemKind
from owlassembly.agenda.items import Desc
from owlassembly.agenda.strategy import Criterion, CriterionKind


def _item(serial: int, vector: tuple, seq: int) -> Item:
    it = Item(serial, ItemKind.DECOMPOSE, serial, 1, None, 1, 0, ("cause", serial))
    it.vector = vector
    it.order = (Desc(vector), seq)
    return it


def test_best_vector_first_and_fifo_among_equals():
    a = Agenda()
    items = [_item(1, (0, 1), 1), _item(2, (1, 0), 2), _item(3, (0, 1), 3), _item(4, (1, 0), 4)]
    for it in items:
        a.push(it)
    assert [it.serial for it in a] == [2, 4, 1, 3]
    assert [a.pop().serial for _ in range(4)] == [2, 4, 1, 3]
    assert not a and len(a) == 0
    with pytest.raises(IndexError):
        a.pop()


def test_discard_replace_and_push_again():
    a = Agenda()
    x, y, z = _item(1, (5,), 1), _item(2, (3,), 2), _item(3, (1,), 3)
    for it in (x, y, z):
        a.push(it)
    assert a.discard(y) and not a.discard(y) and y not in a
    assert [it.serial for it in a] == [1, 3]
    x.order = (Desc((0,)), 9)  # x pushed again with a worse vector: its old entry is skipped
    a.push(x)
    assert len(a) == 2 and [a.pop().serial for _ in range(2)] == [3, 1]
    a.replace([z, y])
    assert a == [y, z] and len(a) == 2


def test_same_order_as_a_sorted_list_on_random_operations():
    rng = random.Random(7)
    a, ref, seq = Agenda(), [], 0
    for serial in range(1, 400):
        op = rng.random()
        if op < 0.6 or not ref:
            seq += 1
            it = _item(serial, (rng.randrange(3), rng.randrange(3)), seq)
            a.push(it)
            ref.append(it)
        elif op < 0.8:
            victim = rng.choice(ref)
            ref.remove(victim)
            assert a.discard(victim)
        else:
            ref.sort(key=lambda i: i.order)
            assert a.pop() is ref.pop(0)
        assert len(a) == len(ref)
    assert list(a) == sorted(ref, key=lambda i: i.order)


def test_criterion_kinds_are_an_enum():
    assert Criterion("depth", 1.0).kind is CriterionKind.DEPTH
    with pytest.raises(ValueError, match="unknown selection criterion kind 'deepness'"):
        Criterion("deepness", 1.0)
