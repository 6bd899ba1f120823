"""Next-free pointers: walk the unmarked positions of a list in order, jumping over runs of
marked ones (a disjoint-set forest over positions, compressed as it is crossed).

A position, once marked, stays marked for as long as the pointers are kept. ``jump[i] == i``
while position i is unmarked; :func:`mark` points it past itself. A walk that crosses k marked
positions costs about k steps the first time and one after, so N walks over a list whose first
positions fill up one by one cost N, not N² (issue 19: the held candidates of a stack of blocks,
the reserved holes of a panel)."""

from __future__ import annotations

from collections.abc import Iterator


def pointers(n: int) -> list[int]:
    """Pointers over n positions, none marked (one more entry: the end)."""
    return list(range(n + 1))


def mark(jump: list[int], i: int) -> None:
    """Mark position i (its pointer goes past it)."""
    jump[i] = i + 1


def first_unmarked(jump: list[int], k: int) -> int:
    """The first unmarked position at or after k (``len(jump) - 1`` when none is left); the
    pointers crossed on the way are pointed straight at it."""
    r = k
    while jump[r] != r:
        r = jump[r]
    while jump[k] != r:
        jump[k], k = r, jump[k]
    return r


def unmarked(jump: list[int]) -> Iterator[int]:
    """The unmarked positions in order; one marked while the walk is under way is left out
    if the walk has not passed it yet."""
    n = len(jump) - 1
    k = first_unmarked(jump, 0)
    while k < n:
        yield k
        k = first_unmarked(jump, k + 1)
