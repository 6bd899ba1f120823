"""Optional extras in the tests: skipped where an extra is not installed on a developer's machine,
a failure in CI (``OWLASSEMBLY_REQUIRE_FIXTURES=1``), where ``make test`` installs every extra."""

from __future__ import annotations

import importlib
import os

import pytest


def need(module: str):
    """Import an optional extra's module (see the module docstring)."""
    if os.environ.get("OWLASSEMBLY_REQUIRE_FIXTURES") == "1":
        return importlib.import_module(module)
    return pytest.importorskip(module)
