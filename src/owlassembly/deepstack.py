"""Run reasoning at any depth: products nest (a chain of 5,000 dependent assemblages, a
restriction that names the class before it, and so on), and the reasoner follows that nesting by
recursion. Python's default stack (8 MiB, 1,000 frames) would cut it short with a
``RecursionError``; :func:`deep` runs a call in a worker thread with a large stack and a high
recursion limit instead, once per call tree (nested calls run directly). A product nested too deep
even for that gets a :class:`~owlassembly.errors.PlanningError`, never a traceback.
"""

from __future__ import annotations

import functools
import sys
import threading
from collections.abc import Callable
from typing import TypeVar

from .errors import PlanningError

#: stack of the worker thread; virtual memory, only touched pages are used. Where the address
#: space is limited (ulimit -v) a smaller stack is tried, then a smaller one.
STACK_BYTES = 1024 * 1024 * 1024
STACK_FALLBACKS = (256 * 1024 * 1024, 64 * 1024 * 1024)
#: Python frames allowed in the worker with the full stack (about 2.6 KiB of C stack per frame of
#: the reasoner); a smaller stack allows proportionally fewer
RECURSION_LIMIT = 400_000

T = TypeVar("T")
_local = threading.local()
_lock = threading.Lock()
_active = 0
_saved_limit = 1000


def deep(fn: Callable[..., T]) -> Callable[..., T]:
    """Decorator: run ``fn`` on a large stack (see the module documentation)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        if getattr(_local, "deep", False):
            return fn(*args, **kwargs)
        out: dict = {}

        limit = [RECURSION_LIMIT]

        def run() -> None:
            _local.deep = True
            try:
                out["value"] = fn(*args, **kwargs)
            except RecursionError:
                out["error"] = PlanningError(
                    f"the product is nested more than {limit[0]:,} levels deep (restrictions, "
                    "sub-assemblages or linked assemblages); split it into smaller products")
            except BaseException as e:  # re-raised in the caller's thread
                out["error"] = e

        global _active, _saved_limit
        worker = None
        with _lock:  # stack size and recursion limit are process-wide
            old = threading.stack_size()
            try:
                if _active == 0:
                    _saved_limit = sys.getrecursionlimit()
                for size in (STACK_BYTES, *STACK_FALLBACKS):
                    threading.stack_size(size)
                    w = threading.Thread(target=run, name=f"owlassembly-{fn.__name__}", daemon=True)
                    limit[0] = RECURSION_LIMIT * size // STACK_BYTES
                    # raised before the start (the worker may recurse at once), never lowered under
                    # a worker already running
                    floor = sys.getrecursionlimit() if _active else _saved_limit
                    sys.setrecursionlimit(max(floor, limit[0]))
                    try:
                        w.start()
                    except (RuntimeError, MemoryError):  # no room for this stack
                        if _active == 0:
                            sys.setrecursionlimit(_saved_limit)
                        continue
                    worker = w
                    _active += 1
                    break
            finally:
                threading.stack_size(old)
        if worker is None:
            raise PlanningError("out of memory: no room for the reasoning worker's stack (64 MiB); "
                                "raise the memory limit (ulimit -v) or plan a smaller product")
        try:
            worker.join()
        finally:
            with _lock:
                _active -= 1
                if _active == 0:
                    sys.setrecursionlimit(_saved_limit)
        if "error" in out:
            raise out["error"]
        return out["value"]

    return wrapper
