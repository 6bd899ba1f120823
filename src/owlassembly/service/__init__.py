"""The executive interface as a service: an HTTP/JSON API (FastAPI) over assembly tasks whose
operations are journalled in SQLite, so that a restart resumes every task with the same beliefs.

* :mod:`.journal` — the SQLite journal of transactions (schema in its docstring);
* :mod:`.tasks` — live tasks, the belief digest, resuming by replay;
* :mod:`.app` — :func:`create_app` (FastAPI; imported lazily, so the journal needs no web stack).

``owlassembly serve`` starts it (loopback only unless ``--allow-remote``).
"""

from __future__ import annotations

from .journal import Journal, JournalError
from .tasks import ResumeError, TaskManager, TaskNotFound, TaskSpec, belief_digest

__all__ = ["Journal", "JournalError", "ResumeError", "TaskManager", "TaskNotFound", "TaskSpec",
           "belief_digest", "create_app"]


def create_app(*args, **kwargs):
    """See :func:`owlassembly.service.app.create_app`."""
    from .app import create_app as _create_app
    return _create_app(*args, **kwargs)
