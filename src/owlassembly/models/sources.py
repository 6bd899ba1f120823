"""One loader for every front end: "a bundled product or ontology files → (knowledge base, target,
strategy)".

The command line, the service, the simulator and the benchmark harness all call
:func:`load_source`; what they add is only how they read their arguments. The target defaults to
the product's recorded ``oa:targetAssemblage`` (the authoring compiler writes it, the bundled
products have one) and the strategy to the agenda ontology's ``oag:DefaultAssemblyStrategy`` for
bundled products (for files: the planner's own choice, see
:func:`owlassembly.assembly.planning.find_strategy`).
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import NamedTuple

from ..errors import LoadError, OwlAssemblyError
from ..kb import KnowledgeBase
from ..ontology.loader import CLI_POLICY, FilePolicy
from ..ontology.locations import default_package_paths, read_catalog
from . import ASSEMBLY_NS, DEFAULT_STRATEGY, PRODUCTS, ontology_catalog, ontology_path, product_path

#: the bundled product planned when neither a product nor files are given
DEFAULT_PRODUCT = "plane"


class Loaded(NamedTuple):
    """A loaded knowledge base with the target class and strategy to plan it with (IRIs or
    ``prefix:Name`` texts; ``None`` where neither the caller nor the model names one)."""

    kb: KnowledgeBase
    target: str | None
    strategy: str | None


def recorded_targets(kb: KnowledgeBase) -> list[str]:
    """The classes the loaded models record as their target (``oa:targetAssemblage``), sorted."""
    p = kb.terms.find_iri(ASSEMBLY_NS + "targetAssemblage")
    if p is None:
        return []
    return sorted({kb.text(o) for _s, _p, o in kb.store.match(None, p, None)})


def bundled_product(name: str = DEFAULT_PRODUCT) -> Loaded:
    """A bundled product with the agenda ontology: target its ``oa:targetAssemblage``, strategy
    ``oag:DefaultAssemblyStrategy``."""
    if name not in PRODUCTS:
        raise LoadError(f"unknown bundled product {name!r}", hint=f"one of: {', '.join(PRODUCTS)}")
    kb = KnowledgeBase.from_files([product_path(name), ontology_path("agenda")], catalog=ontology_catalog())
    targets = recorded_targets(kb)
    if not targets:
        raise LoadError(f"bundled product {name!r} names no oa:targetAssemblage", file=product_path(name))
    return Loaded(kb, targets[0], DEFAULT_STRATEGY)


def load_files(files: Iterable[str | os.PathLike], *, package_paths: Iterable[str] | None = None,
               catalog: str | os.PathLike | dict[str, str] | None = None, strict: bool = False,
               policy: FilePolicy | None = None) -> KnowledgeBase:
    """Ontology files and their import closure. ``package_paths`` defaults to
    :func:`~owlassembly.ontology.locations.default_package_paths`; ``catalog`` is a catalog file
    (read within ``policy``) or an already read mapping."""
    roots = list(package_paths) if package_paths else default_package_paths()
    if catalog is not None and not isinstance(catalog, dict):
        catalog = read_catalog(catalog, policy)
    return KnowledgeBase.from_files(list(files), roots, catalog=catalog, strict=strict,
                                    policy=policy if policy is not None else CLI_POLICY)


def load_source(files: Iterable[str | os.PathLike] = (), *, product: str | None = None,
                package_paths: Iterable[str] | None = None,
                catalog: str | os.PathLike | dict[str, str] | None = None, strict: bool = False,
                target: str | None = None, strategy: str | None = None,
                policy: FilePolicy | None = None) -> Loaded:
    """Load a bundled ``product`` (default: the plane, when no file is given either) or ontology
    ``files``; the TBox is compiled here, as part of loading.

    ``target``/``strategy`` override the product's. For files without ``target``, the target is
    the class the files record as ``oa:targetAssemblage`` when there is exactly one; otherwise it
    stays ``None`` and the caller asks for one (:func:`require_target`).
    """
    files = [os.fspath(f) for f in files]
    if files and product:
        raise LoadError("give either a bundled product or ontology files, not both")
    if files:
        kb = load_files(files, package_paths=package_paths, catalog=catalog, strict=strict, policy=policy)
        if target is None:
            recorded = recorded_targets(kb)
            target = recorded[0] if len(recorded) == 1 else None
        loaded = Loaded(kb, target, strategy)
    else:
        b = bundled_product(product or DEFAULT_PRODUCT)
        loaded = Loaded(b.kb, target or b.target, strategy or b.strategy)
    _ = loaded.kb.tbox
    return loaded


class NoTargetError(OwlAssemblyError, ValueError):
    """Ontology files were given without a target class, and they record none (or several)."""


def require_target(loaded: Loaded) -> str:
    """The target class, or a :class:`NoTargetError` saying how to name one."""
    if loaded.target:
        return loaded.target
    recorded = recorded_targets(loaded.kb)
    if recorded:
        raise NoTargetError("--target CLASS is required: the files record several targets "
                            "(oa:targetAssemblage): " + ", ".join(recorded))
    raise NoTargetError("--target CLASS is required when ontology files are given and they record no "
                        "oa:targetAssemblage (name the target assemblage class: an IRI or prefix:Name)")


__all__ = ["DEFAULT_PRODUCT", "Loaded", "NoTargetError", "bundled_product", "load_files", "load_source", "recorded_targets",
           "require_target"]
