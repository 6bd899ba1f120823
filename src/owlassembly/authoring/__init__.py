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
from .schema import Model, parse_model, read_model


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


__all__ = ["Model", "bundled_product", "compile_model", "compile_model_file", "compile_turtle", "load_model", "ontology_catalog",
           "parse_model"]


def bundled_product(name: str = "plane"):
    """Load a bundled product: ``(kb, target class IRI, strategy IRI)``.

    The target is the product's ``oa:targetAssemblage``; the strategy is the agenda ontology's
    ``oag:DefaultAssemblyStrategy``.
    """
    from ..kb import KnowledgeBase
    from ..models import ASSEMBLY_NS, DEFAULT_STRATEGY, ontology_catalog, ontology_path, product_path

    kb = KnowledgeBase.from_files([product_path(name), ontology_path("agenda")], catalog=ontology_catalog())
    target = None
    p = kb.terms.find_iri(ASSEMBLY_NS + "targetAssemblage")
    if p is not None:
        for _s, _p, o in kb.store.match(None, p, None):
            target = kb.text(o)
            break
    if target is None:
        from ..errors import LoadError
        raise LoadError(f"bundled product {name!r} names no oa:targetAssemblage", file=product_path(name))
    return kb, target, DEFAULT_STRATEGY
