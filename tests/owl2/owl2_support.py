"""Helpers of the OWL 2 syntax tests."""

from __future__ import annotations


def convert(horned, rdfxml: bytes | str, serialization: str) -> str:
    """An RDF/XML document in another OWL 2 syntax (``ofn``, ``owx``, ``omn``), by py-horned-owl."""
    text = rdfxml.decode("utf-8") if isinstance(rdfxml, bytes) else rdfxml
    return horned.open_ontology_from_string(text, "rdf").save_to_string(serialization)
