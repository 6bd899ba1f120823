"""Next-free pointers (owlassembly.nextfree): the unmarked positions in order, runs of marked
ones jumped over and compressed."""

from __future__ import annotations

import random

from owlassembly.nextfree import first_unmarked, mark, pointers, unmarked


def test_unmarked_positions_in_order():
    jump = pointers(6)
    assert list(unmarked(jump)) == [0, 1, 2, 3, 4, 5]
    for i in (0, 1, 2, 4):
        mark(jump, i)
    assert list(unmarked(jump)) == [3, 5]
    # the run 0..2 is compressed as it is crossed: each points to the first unmarked one
    assert jump[0] == jump[1] == jump[2] == 3 and jump[4] == 5
    mark(jump, 3)
    mark(jump, 5)
    assert list(unmarked(jump)) == []
    assert first_unmarked(jump, 0) == 6 and jump[0] == 6  # the end
    assert list(unmarked(pointers(0))) == []


def test_a_walk_under_way_leaves_out_what_is_marked_ahead_of_it():
    jump = pointers(4)
    walk = unmarked(jump)
    assert next(walk) == 0
    mark(jump, 1)
    mark(jump, 0)  # behind the walk: no effect on it
    assert list(walk) == [2, 3]


def test_agrees_with_a_plain_scan_on_random_markings():
    rng = random.Random(5)
    for _ in range(200):
        n = rng.randrange(0, 40)
        jump, marked = pointers(n), set()
        for _ in range(rng.randrange(0, 60)):
            if rng.random() < 0.6 and n:
                i = rng.randrange(n)
                mark(jump, i)
                marked.add(i)
            else:
                k = rng.randrange(n + 1)
                assert first_unmarked(jump, k) == next((i for i in range(k, n) if i not in marked), n)
        assert list(unmarked(jump)) == [i for i in range(n) if i not in marked]
