"""Hostile-input suite (issue 11): the service fixtures of tests/service; the helpers are in
hostile_support.py."""

from __future__ import annotations

from hostile_support import start_server  # noqa: F401  (the fixture)
