"""Fixtures of the OWL 2 syntax and SOMA tests: the SOMA/DUL copy in ``../shared/soma`` (override
with ``OWLASSEMBLY_SOMA``; skipped when missing, a failure in CI) and conversions made with
py-horned-owl (the extra ``owl2``)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from optional_extras import need

REPO_ROOT = Path(__file__).resolve().parents[2]


def soma_path() -> Path:
    env = os.environ.get("OWLASSEMBLY_SOMA")
    return Path(env) if env else (REPO_ROOT.parent / "shared" / "soma" / "owl").resolve()


@pytest.fixture(scope="session")
def soma_dir() -> Path:
    path = soma_path()
    if not (path / "SOMA-ALL.owl").is_file():
        msg = f"SOMA/DUL not found at {path} (set OWLASSEMBLY_SOMA to the folder holding SOMA-ALL.owl)"
        if os.environ.get("OWLASSEMBLY_REQUIRE_FIXTURES") == "1":
            pytest.fail(msg, pytrace=False)
        pytest.skip(msg)
    return path


@pytest.fixture(scope="session")
def horned():
    """py-horned-owl (the extra ``owl2``)."""
    return need("pyhornedowl")
