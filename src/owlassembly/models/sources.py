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

import dataclasses
import os
import re
import shutil
import tempfile
from collections.abc import Iterable
from typing import NamedTuple

from ..authoring import compile_turtle, parse_model
from ..errors import LoadError, OwlAssemblyError
from ..kb import KnowledgeBase
from ..limits import MAX_PRODUCT_BYTES
from ..ontology.loader import CLI_POLICY, FilePolicy, read_bounded
from ..ontology.locations import default_package_paths, read_catalog
from ..vocab import AGENDA_ONTOLOGY, ASSEMBLY_ONTOLOGY
from . import ASSEMBLY_NS, DEFAULT_STRATEGY, PRODUCTS, ontology_catalog, ontology_path, product_path

#: file name endings read as product models in the authoring format (compiled in memory)
YAML_SUFFIXES = (".yaml", ".yml")
#: ``@prefix p: <ns> .`` declarations of a Turtle file (its head is scanned for them)
_TTL_PREFIX = re.compile(rb"^[ \t]*@prefix[ \t]+([A-Za-z][\w\-]*):[ \t]*<([^<>\s]+)>[ \t]*\.", re.M)
_PREFIX_SCAN_BYTES = 64 * 1024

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


def is_yaml_model(path: str | os.PathLike) -> bool:
    """Is ``path`` a product model in the authoring format (by its name: ``.yaml``/``.yml``)?"""
    return os.fspath(path).lower().endswith(YAML_SUFFIXES)


def _turtle_prefixes(path: str, policy: FilePolicy) -> dict[str, str]:
    """The ``@prefix`` declarations at the head of a Turtle file (the compiled model's own prefix
    among them), so that ``--target prefix:Name`` works as written in the file."""
    if not path.lower().endswith((".ttl", ".turtle")):
        return {}
    try:
        policy.check(path)
        if not os.path.isfile(path):
            return {}   # the load itself reports the problem
        with open(path, "rb") as fh:
            data = fh.read(_PREFIX_SCAN_BYTES)
    except (LoadError, OSError):
        return {}   # the load itself reports the problem
    out: dict[str, str] = {}
    for m in _TTL_PREFIX.finditer(data):
        try:
            out.setdefault(m.group(1).decode("ascii"), m.group(2).decode("utf-8"))
        except UnicodeDecodeError:
            continue
    return out


def load_files(files: Iterable[str | os.PathLike], *, package_paths: Iterable[str] | None = None,
               catalog: str | os.PathLike | dict[str, str] | None = None, strict: bool = False,
               policy: FilePolicy | None = None) -> KnowledgeBase:
    """Ontology files and their import closure. ``package_paths`` defaults to
    :func:`~owlassembly.ontology.locations.default_package_paths`; ``catalog`` is a catalog file
    (read within ``policy``) or an already read mapping.

    * A product model in the authoring format (``.yaml``/``.yml``) is read and compiled in memory
      (:mod:`owlassembly.authoring`) and its Turtle loaded from a private temporary file; its
      ``prefix:`` is registered, so ``--target prefix:Name`` works.
    * The project's own ontologies (the assembly and agenda ontologies) resolve by IRI from the
      installed package (:func:`~owlassembly.models.ontology_catalog`, merged under every catalog).
    * A model in the project's vocabulary (it imports the assembly ontology) gets the agenda
      ontology too, so the default strategy ``oag:DefaultAssemblyStrategy`` is found.
    """
    policy = policy if policy is not None else CLI_POLICY
    roots = list(package_paths) if package_paths else default_package_paths()
    if catalog is not None and not isinstance(catalog, dict):
        catalog = read_catalog(catalog, policy)
    merged = {**ontology_catalog(), **(catalog or {})}
    files = [os.fspath(f) for f in files]
    prefixes: dict[str, str] = {}
    sources: dict[str, str] = {}     # compiled temporary file -> the product file it came from
    warnings: list[str] = []
    tmpdir: str | None = None
    try:
        paths: list[str] = []
        for f in files:
            if not is_yaml_model(f):
                prefixes.update({k: v for k, v in _turtle_prefixes(f, policy).items() if k not in prefixes})
                paths.append(f)
                continue
            data = read_bounded(f, policy, what="product file", max_bytes=MAX_PRODUCT_BYTES)
            try:
                text = data.decode("utf-8")
            except UnicodeDecodeError as e:
                raise LoadError(f"not UTF-8 text (byte {data[e.start]:#04x})", file=f,
                                line=data[:e.start].count(b"\n") + 1, hint="save the file as UTF-8") from None
            model = parse_model(text, f)
            if tmpdir is None:
                tmpdir = tempfile.mkdtemp(prefix="owlassembly-")
            out = os.path.join(tmpdir, f"{len(paths)}-{os.path.basename(f)}.ttl")
            with open(out, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(compile_turtle(model))
            prefixes.setdefault(model.prefix, model.namespace)
            sources[out] = f
            warnings += model.warnings
            paths.append(out)
        load_policy = policy
        if tmpdir is not None and policy.roots is not None:
            load_policy = dataclasses.replace(policy, roots=(*policy.roots, os.path.realpath(tmpdir)))
        kb = KnowledgeBase.from_files(paths, roots, catalog=merged, strict=strict, policy=load_policy)
    finally:
        if tmpdir is not None:
            shutil.rmtree(tmpdir, ignore_errors=True)
    # a product's own prefix (YAML prefix:, or the compiled Turtle's @prefix of its target's namespace)
    targets = recorded_targets(kb)
    for pfx, ns in prefixes.items():
        if any(t.startswith(ns) for t in targets):
            kb.prefixes.setdefault(pfx, ns)
    if sources:   # report the product file, not the temporary file it was compiled to
        for r in kb.reports:
            r.files = [sources.get(x, x) for x in r.files]
            r.ontologies = {k: sources.get(v, v) for k, v in r.ontologies.items()}
            r.unresolved_imports = [(i, sources.get(x, x)) for i, x in r.unresolved_imports]
            r.syntaxes = {sources.get(k, k): ("YAML product model" if k in sources else v) for k, v in r.syntaxes.items()}
        kb.ontologies.update({k: sources.get(v, v) for k, v in kb.ontologies.items()})
        kb.reports[0].warnings[:0] = warnings
    if ASSEMBLY_ONTOLOGY in kb.ontologies and AGENDA_ONTOLOGY not in kb.ontologies:
        # what is loaded already is not read again (an import of a known ontology is skipped)
        kb.load([ontology_path("agenda")], roots, strict=strict, policy=CLI_POLICY,
                catalog={k: v for k, v in merged.items() if k not in kb.ontologies})
    return kb


def load_source(files: Iterable[str | os.PathLike] = (), *, product: str | None = None,
                package_paths: Iterable[str] | None = None,
                catalog: str | os.PathLike | dict[str, str] | None = None, strict: bool = False,
                target: str | None = None, strategy: str | None = None,
                policy: FilePolicy | None = None, compile_tbox: bool = True) -> Loaded:
    """Load a bundled ``product`` (default: the plane, when no file is given either) or ontology
    ``files``; the TBox is compiled here, as part of loading (``compile_tbox=False``: when it is
    first used — the service's task creation, which may copy a task planned before instead).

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
    if compile_tbox:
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


__all__ = ["DEFAULT_PRODUCT", "YAML_SUFFIXES", "Loaded", "NoTargetError", "bundled_product", "is_yaml_model",
           "load_files", "load_source", "recorded_targets", "require_target"]
