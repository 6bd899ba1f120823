"""Author products in YAML and compile them to OWL (Turtle).

Much quicker than Protégé (paper §7 reports 4 hours for the toy plane): a part type lists its
affordances, a connection type the affordances it consumes, an assemblage type its connection,
parts and required sub-assemblages. The compiler writes the KnowRob axiom patterns in the
owlassembly vocabulary (``models/ontologies/assembly.ttl``); the format is described in
:mod:`owlassembly.authoring.schema`.

    >>> from owlassembly.authoring import compile_model
    >>> from owlassembly.models import product_path
    >>> compile_model(product_path("car", "yaml")).startswith("# ")
    True
"""

from __future__ import annotations

import os

from ..models import ontology_catalog
from .compiler import compile_turtle
from .reading import parse_model, read_model
from .schema import Model


def load_model(path: str | os.PathLike) -> Model:
    """Read and validate a product file (raises :class:`~owlassembly.errors.LoadError`)."""
    return read_model(path)


def compile_model(path: str | os.PathLike, *, include_scene: bool = True) -> str:
    """The Turtle text of a product file. Deterministic: the same YAML gives the same bytes."""
    return compile_turtle(read_model(path), include_scene=include_scene)


def compile_model_file(path: str | os.PathLike, out_path: str | os.PathLike, *,
                       include_scene: bool = True) -> str:
    """Compile a product file and write the Turtle to out_path (written only if compilation succeeds)."""
    text = compile_model(path, include_scene=include_scene)
    out_path = os.fspath(out_path)
    tmp = out_path + ".tmp"
    with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)
    os.replace(tmp, out_path)
    return out_path


__all__ = ["Model", "compile_model", "compile_model_file", "compile_turtle", "load_model", "ontology_catalog",
           "parse_model"]
