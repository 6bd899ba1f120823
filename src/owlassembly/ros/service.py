"""Recordings and the live view of the service's tasks (``serve --record DIR --foxglove``).

:class:`ServiceRos` is the service's task watcher (:class:`~owlassembly.service.TaskManager`
calls :meth:`ServiceRos.attach` whenever it holds a task object — after creating it and after
resuming it by replay — and :meth:`ServiceRos.forget` when the task is deleted). Each task is
recorded into its own bag ``DIR/<task id>``; the bag is closed (``metadata.yaml`` written) when
the task is finished or has given up, when it is deleted and when the service stops. A task that
is operated on again after that, or after a restart of the service, continues in a new bag
``DIR/<task id>.2``, ``.3``, … that starts with the whole belief state.
"""

from __future__ import annotations

import functools
import logging
import os
import threading
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import OwlAssemblyError
from .bag import BagSink, RecordError
from .live import LiveServer
from .scene import Sink, TaskWatch, wall_clock

if TYPE_CHECKING:
    from ..loop.executive import AssemblyTask, TaskUpdate

log = logging.getLogger("owlassembly.service")


def check_bag_root(path: str | os.PathLike) -> Path:
    """The directory the service writes its tasks' bags into: created if missing; it must be a
    writable directory (bags of earlier runs in it stay)."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise RecordError(f"--record {p}: cannot create the directory ({e.strerror or e})") from None
    if not p.is_dir():
        raise RecordError(f"--record {p}: not a directory")
    if not os.access(p, os.W_OK | os.X_OK):
        raise RecordError(f"--record {p}: the directory cannot be written")
    return p


class ServiceRos:
    """Per task: a bag under ``record`` (if given) and the task on the ``live`` server (if given)."""

    def __init__(self, record: str | os.PathLike | None = None, live: LiveServer | None = None) -> None:
        self.root = check_bag_root(record) if record is not None else None
        self.live = live
        self.lock = threading.Lock()
        self.watches: dict[str, TaskWatch] = {}
        self.segments: dict[str, int] = {}
        self._tasks: dict[str, AssemblyTask] = {}
        self._removers: dict[str, object] = {}
        self._specs: dict[str, dict] = {}

    def _bag_path(self, task_id: str) -> Path:
        assert self.root is not None
        k = self.segments.get(task_id, 0)
        while True:
            k += 1
            p = self.root / (task_id if k == 1 else f"{task_id}.{k}")
            if not p.exists():
                self.segments[task_id] = k
                return p

    def _sinks(self, task_id: str, task: AssemblyTask) -> list[Sink]:
        sinks: list[Sink] = []
        if self.root is not None:
            source = {"task": task_id, **self._specs.get(task_id, {"target": task.target})}
            sinks.append(BagSink(self._bag_path(task_id), source=source))
        if self.live is not None:
            sinks.append(self.live.sink())
        return sinks

    def attach(self, task_id: str, task: AssemblyTask, spec: dict | None = None) -> None:
        """Follow the task object ``task`` (new, or resumed by replay); ``spec``: how it was
        created (the service's task spec), recorded in the bag as its source."""
        with self.lock:
            if spec is not None:
                self._specs[task_id] = dict(spec)
            old = self._removers.pop(task_id, None)
            if callable(old):
                old()
            w = self.watches.get(task_id)
            try:
                if w is not None and not w.closed:
                    w.attach(task)
                else:
                    sinks = self._sinks(task_id, task)
                    # the timeline so far goes into the task's first bag only (later ones continue it)
                    first = self.root is None or self.segments.get(task_id) == 1
                    self.watches[task_id] = TaskWatch(task, sinks, task_id=task_id, clock=wall_clock,
                                                      history=first, observe=False)
            except (OSError, OwlAssemblyError) as e:   # the task goes on; its recording does not
                log.error("task %s: cannot record: %s", task_id, e)
                self._drop(task_id)
            self._tasks[task_id] = task
            self._removers[task_id] = task.observe(functools.partial(self._update, task_id))

    def _update(self, task_id: str, task: AssemblyTask, update: TaskUpdate) -> None:
        """Runs inside the service's operation: a recording that fails (a full disk) is stopped
        and logged, never failing the operation."""
        with self.lock:
            try:
                w = self.watches.get(task_id)
                if w is None or w.closed:
                    if not update.events:
                        return
                    w = self.watches[task_id] = TaskWatch(task, self._sinks(task_id, task), task_id=task_id,
                                                          clock=wall_clock, history=False, observe=False)
                w.update(task, update)
                if task.done() or task.gave_up:
                    w.close()   # the recording of the finished task is complete
            except (OSError, OwlAssemblyError) as e:
                log.error("task %s: recording stopped: %s", task_id, e)
                self._drop(task_id)

    def _drop(self, task_id: str) -> None:
        w = self.watches.pop(task_id, None)
        if w is not None:
            try:
                w.close()
            except (OSError, OwlAssemblyError) as e:
                log.error("task %s: closing its recording: %s", task_id, e)

    def forget(self, task_id: str) -> None:
        """The task was deleted: close its recording, take it off the live view."""
        with self.lock:
            rm = self._removers.pop(task_id, None)
            if callable(rm):
                rm()
            w = self.watches.pop(task_id, None)
            self._tasks.pop(task_id, None)
        if w is not None:
            w.close()
        if self.live is not None:
            self.live.forget(task_id)

    def close(self) -> None:
        """The service stops: close every recording and the live server."""
        with self.lock:
            watches = list(self.watches.values())
            self.watches.clear()
        for w in watches:
            w.close()
        if self.live is not None:
            self.live.stop()


__all__ = ["ServiceRos", "check_bag_root"]
