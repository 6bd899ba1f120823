"""Fewer cyclic garbage collections while planning (and while a load's triples are put in their
defined order, :mod:`owlassembly.ontology.order`).

A plan allocates many small objects that live as long as the plan does (agenda items, steps,
cache entries: about 80 per step). With CPython's default thresholds (700, 10, 10) every 25 % of
growth of the heap triggers a full collection, which walks every tracked object of the process —
the whole knowledge base included — and took 20–25 % of the plan time of a 1,000-part product
(measured with ``gc.callbacks``: 4 full collections, 0.9 s of a 4–5 s plan). The cyclic garbage a
plan leaves is small (tens of objects per step; the reference counts free everything else), so
:func:`fewer_collections` raises the thresholds while a plan runs and restores them when the last
plan running in the process ends. Collections still happen, only rarely; nothing is disabled.
"""

from __future__ import annotations

import functools
import gc
import threading
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")

#: thresholds while planning: a young collection every 100,000 net allocations (instead of 700),
#: the older generations after 50 and 100 of those
PLANNING_THRESHOLDS = (100_000, 50, 100)

_lock = threading.Lock()
_active = 0
_saved: tuple[int, int, int] = gc.get_threshold()


def fewer_collections(fn: Callable[..., T]) -> Callable[..., T]:
    """Decorator: run ``fn`` with :data:`PLANNING_THRESHOLDS` (see the module documentation).
    Process-wide, so nested and concurrent calls share one setting; the thresholds found at the
    first entry are restored at the last exit."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        global _active, _saved
        with _lock:
            if _active == 0:
                _saved = gc.get_threshold()
                if _saved[0]:  # 0: the application has switched automatic collection off
                    # never lower a threshold the application has raised itself
                    gc.set_threshold(*(max(a, b) for a, b in zip(PLANNING_THRESHOLDS, _saved, strict=True)))
            _active += 1
        try:
            return fn(*args, **kwargs)
        finally:
            with _lock:
                _active -= 1
                if _active == 0:
                    gc.set_threshold(*_saved)

    return wrapper
