"""Shared fixtures: the KnowRob OWL fixtures and small hand-written Turtle knowledge bases.

The KnowRob files are expected at ``../shared/knowrob`` next to the repository root
(override with ``OWLASSEMBLY_KNOWROB``). Tests that need them are skipped when the directory
is missing, unless ``OWLASSEMBLY_REQUIRE_FIXTURES=1`` (CI), in which case they fail.
"""

from __future__ import annotations

import os
import tempfile
import textwrap
from pathlib import Path

import pytest

from owlassembly.kb import KnowledgeBase

REPO_ROOT = Path(__file__).resolve().parents[1]
EX = "http://example.org/t#"

# The tests' closure cache lives beside the other temporary files, not in the user's
# ~/.cache/owlassembly (shared by the xdist workers and by runs; bounded by the cache's LRU).
os.environ.setdefault("OWLASSEMBLY_CACHE_DIR", os.path.join(tempfile.gettempdir(), f"owlassembly-test-cache-{os.getuid()}"))

TTL_PREFIXES = f"""\
@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
@prefix ex: <{EX}> .
"""

AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"
TOYCAR = "knowrob_assembly/owl/assembly_test.owl"
PLANNING = "knowrob_planning/owl/planning_test.owl"


def knowrob_path() -> Path:
    env = os.environ.get("OWLASSEMBLY_KNOWROB")
    return Path(env) if env else (REPO_ROOT.parent / "shared" / "knowrob").resolve()


@pytest.fixture(scope="session")
def knowrob_dir() -> Path:
    path = knowrob_path()
    if not (path / AIRPLANE).is_file():
        msg = (f"KnowRob OWL fixtures not found at {path} "
               "(set OWLASSEMBLY_KNOWROB to the directory holding knowrob_assembly/, knowrob_common/, ...)")
        if os.environ.get("OWLASSEMBLY_REQUIRE_FIXTURES") == "1":
            pytest.fail(msg, pytrace=False)
        pytest.skip(msg)
    return path


def _load(knowrob: Path, rel: str) -> KnowledgeBase:
    return KnowledgeBase.from_files([knowrob / rel], [str(knowrob)])


@pytest.fixture(scope="session")
def airplane_kb(knowrob_dir: Path) -> KnowledgeBase:
    """battat_airplane_test.owl and its import closure. Shared: do not modify it in tests."""
    return _load(knowrob_dir, AIRPLANE)


@pytest.fixture(scope="session")
def toycar_kb(knowrob_dir: Path) -> KnowledgeBase:
    """assembly_test.owl (the toy car) and its import closure. Shared: do not modify it."""
    return _load(knowrob_dir, TOYCAR)


@pytest.fixture(scope="session")
def planning_kb(knowrob_dir: Path) -> KnowledgeBase:
    """knowrob_planning's planning_test.owl and its import closure. Shared: do not modify it."""
    return _load(knowrob_dir, PLANNING)


def _write_ttl(path: Path, body: str, *, prefixes: bool = True) -> Path:
    """Write a Turtle document (the common prefixes rdf/rdfs/owl/xsd/ex are prepended: 5 lines)."""
    text = textwrap.dedent(body)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text((TTL_PREFIXES if prefixes else "") + text, encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def write_ttl():
    """``write_ttl(path, turtle, prefixes=True) -> path`` (ex: is ``http://example.org/t#``).

    A fixture rather than an importable helper: ``from conftest import ...`` is ambiguous once
    sub-directories have their own conftest.py.
    """
    return _write_ttl


@pytest.fixture
def small_kb(tmp_path: Path):
    """``small_kb(turtle, name="t.ttl", **load_kwargs) -> KnowledgeBase``.

    Writes the Turtle text (prefixes ex:, rdf:, rdfs:, owl:, xsd: predeclared) to a file in
    tmp_path and loads it; ``kb.prefixes["ex"]`` is set so ``kb.iri("ex:A")`` works.
    """

    def make(turtle: str, name: str = "t.ttl", **kwargs) -> KnowledgeBase:
        path = _write_ttl(tmp_path / name, turtle)
        kb = KnowledgeBase.from_files([path], **kwargs)
        kb.prefixes["ex"] = EX
        return kb

    return make
