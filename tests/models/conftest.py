"""Fixtures for the bundled ontologies, the bundled products and the authoring format."""

from __future__ import annotations

from pathlib import Path

import pytest
from models_support import load_product

from owlassembly.kb import KnowledgeBase
from owlassembly.models import ontology_catalog, ontology_path


@pytest.fixture(scope="session")
def catalog() -> dict[str, str]:
    return ontology_catalog()


@pytest.fixture(scope="session")
def plane_kb() -> KnowledgeBase:
    """plane.ttl with the assembly ontology. Shared: do not modify it."""
    return load_product("plane")


@pytest.fixture(scope="session")
def car_kb() -> KnowledgeBase:
    """car.ttl with the assembly ontology. Shared: do not modify it."""
    return load_product("car")


@pytest.fixture
def product_file(tmp_path: Path):
    """``product_file(text, name="p.yaml") -> Path``: write a product file into tmp_path."""

    def make(text: str, name: str = "p.yaml") -> Path:
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return make


def agenda_ontology() -> str:
    return ontology_path("agenda")
