"""Fewer cyclic garbage collections while planning (and while a load's triples are put in their
defined order, :mod:`owlassembly.ontology.order`).

A plan allocates many small objects that live as long as the plan does (agenda items, steps,
cache entries: about 100 per step). With CPython's default thresholds (700, 10, 10) every 25 % of
growth of the heap triggers a full collection, which walks every tracked object of the process —
the whole knowledge base included — and took 20–25 % of the plan time of a 1,000-part product
(measured with ``gc.callbacks``: 4 full collections, 0.9 s of a 4–5 s plan). Young collections
cost too: each walks the objects allocated since the last one, and what a plan allocates mostly
stays alive, so they find little (a 1,000-part product: 383,000 objects walked in 0.2 s of a
2.2 s plan, 40,000 of them cyclic garbage). The cyclic garbage a plan leaves is small (about a
tenth of what it allocates; the reference counts free everything else), so while the first plan
of the process runs, :func:`fewer_collections`

- raises the thresholds (a young collection every 10,000,000 net allocations: none for a
  5,000-part product, which allocates about 2,000,000 objects that stay alive; a stack of 5,000
  blocks spent 1.1 s of 13 s in two young collections at 1,000,000);
- freezes what exists already (``gc.freeze``: the knowledge base, just loaded and still young, is
  not walked by the collections the plan triggers);
- when the last plan running in the process ends, moves what the plan allocated to the oldest
  generation with the rest, unwalked (``gc.freeze`` then ``gc.unfreeze``), and restores the
  thresholds. The next full collection sees all of it, cyclic garbage included.

Collections still happen, only rarely; nothing is disabled. An application that froze objects
itself (a pre-fork server) keeps them frozen: then nothing is frozen or moved, only the
thresholds are raised.
"""

from __future__ import annotations

import functools
import gc
import threading
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")

#: thresholds while planning: a young collection every 10,000,000 net allocations (instead of
#: 700), the older generations after 50 and 100 of those
PLANNING_THRESHOLDS = (10_000_000, 50, 100)

_lock = threading.Lock()
_active = 0
_saved: tuple[int, int, int] = gc.get_threshold()
_froze = False


def fewer_collections(fn: Callable[..., T]) -> Callable[..., T]:
    """Decorator: run ``fn`` with :data:`PLANNING_THRESHOLDS` and the objects that exist when it
    starts frozen (see the module documentation). Process-wide, so nested and concurrent calls
    share one setting; the thresholds found at the first entry are restored at the last exit."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        global _active, _saved, _froze
        with _lock:
            if _active == 0:
                _saved = gc.get_threshold()
                if _saved[0]:  # 0: the application has switched automatic collection off
                    # never lower a threshold the application has raised itself
                    gc.set_threshold(*(max(a, b) for a, b in zip(PLANNING_THRESHOLDS, _saved, strict=True)))
                # never touch what an application froze itself
                _froze = gc.get_freeze_count() == 0
                if _froze:
                    gc.freeze()
            _active += 1
        try:
            return fn(*args, **kwargs)
        finally:
            with _lock:
                _active -= 1
                if _active == 0:
                    if _froze:
                        gc.freeze()    # what the plan allocated joins the frozen objects …
                        gc.unfreeze()  # … and all of them the oldest generation
                        _froze = False
                    gc.set_threshold(*_saved)

    return wrapper
