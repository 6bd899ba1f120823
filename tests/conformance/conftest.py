"""Fixtures for the KnowRob-derived conformance suites.

The shared session fixtures of ``tests/conftest.py`` (``knowrob_dir``, ``planning_kb``,
``toycar_kb``, ``airplane_kb``) must not be modified. Tests that add individuals or triples use
the *private* module-scoped copies below together with :class:`Scratch`, which records every
triple it adds and removes them again after the test, so each test sees the file state.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from owlassembly.classexpr import Named
from owlassembly.kb import KnowledgeBase
from owlassembly.reasoning.core import Options, Reasoner

PLANNING = "knowrob_planning/owl/planning_test.owl"
TOYCAR = "knowrob_assembly/owl/assembly_test.owl"
SCRATCH_NS = "http://example.org/scratch#"
_counter = itertools.count(1)


def load_fixture(knowrob: Path, rel: str) -> KnowledgeBase:
    return KnowledgeBase.from_files([knowrob / rel], [str(knowrob)])


class Scratch:
    """Fresh individuals and extra triples on a knowledge base, undone by :meth:`cleanup`.

    ``individual("kr:Container")`` mirrors Prolog's ``rdf_instance_from_class``: a new IRI with
    exactly that one asserted type (``owl:Thing`` included, as the original asserts it too).
    """

    def __init__(self, kb: KnowledgeBase) -> None:
        self.kb = kb
        self.added: list[tuple[int, int, int]] = []

    def cls(self, name: str) -> Named:
        return Named(self.kb.iri(name))

    def individual(self, cls: str | Named, stem: str | None = None) -> int:
        c = cls if isinstance(cls, Named) else self.cls(cls)
        stem = stem or self.kb.name(c.id)
        x = self.kb.terms.iri(f"{SCRATCH_NS}{stem}_{next(_counter)}")
        self.add(x, self.kb.RDF_TYPE, c.id)
        return x

    def add(self, s: int, p: int, o: int) -> None:
        if self.kb.store.add(s, p, o):
            self.added.append((s, p, o))

    def cleanup(self) -> None:
        for t in reversed(self.added):
            self.kb.store.remove(*t)
        self.added.clear()


class World:
    """A knowledge base, a reasoner over it and name helpers (``w.c('kr:Sink')``, ``w.i(...)``)."""

    def __init__(self, kb: KnowledgeBase, options: Options | None = None) -> None:
        self.kb = kb
        self.r = Reasoner(kb, options)
        self.scratch = Scratch(kb)

    def c(self, name: str) -> Named:
        """A named class."""
        return Named(self.kb.iri(name))

    def i(self, name: str) -> int:
        """An individual or a property id."""
        return self.kb.iri(name)

    def fresh(self, cls: str | Named) -> int:
        return self.scratch.individual(cls)


@pytest.fixture(scope="module")
def planning_private(knowrob_dir: Path) -> KnowledgeBase:
    """A private copy of planning_test.owl (+ knowrob.owl) that tests may extend temporarily."""
    return load_fixture(knowrob_dir, PLANNING)


@pytest.fixture
def planning(planning_private: KnowledgeBase):
    """A World on the private planning KB; fresh individuals are removed after the test."""
    n = len(planning_private.store)
    w = World(planning_private)
    yield w
    w.scratch.cleanup()
    assert len(planning_private.store) == n, "a test left triples behind"


@pytest.fixture(scope="module")
def toycar_private(knowrob_dir: Path) -> KnowledgeBase:
    """A private copy of the toy car (assembly_test.owl and its closure)."""
    return load_fixture(knowrob_dir, TOYCAR)


@pytest.fixture
def toycar(toycar_private: KnowledgeBase):
    """A World on the private toy-car KB; scratch triples are removed after the test."""
    n = len(toycar_private.store)
    w = World(toycar_private)
    yield w
    w.scratch.cleanup()
    assert len(toycar_private.store) == n, "a test left triples behind"


@pytest.fixture
def airplane(airplane_kb: KnowledgeBase):
    """A read-only World on the shared airplane KB (nothing may be added)."""
    return World(airplane_kb)
