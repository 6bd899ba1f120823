"""The growth benchmark's ``wide`` product written in KnowRob's own modelling.

:func:`knowrob_wide` writes the same product as :func:`owlassembly.models.generate.wide` -- a base
part with ``n`` identical screws, one assemblage per screw, the target assemblage requiring the
other ``n - 1`` -- but in the vocabulary and style of the KnowRob Battat airplane
(``knowrob_assembly/owl/battat_toys.owl``, ``battat_airplane_simulation.owl``), as an ontology that
imports the KnowRob plane world (``battat_airplane_test.owl``: the plane's classes, its scene and
its agenda strategy ``AgendaStrategy_1``). The modelling follows the plane's bolts
(``BattatBolt``, ``BoltScrewConnection``, ``FrontWingsScrewedOnBody``, ``FrontWingsFixedOnBody``):

* parts (``WidePart ⊑ knowrob_assembly:PlasticPiece``):
  ``WideBase`` -- ``hasAffordance only WideBaseAffordance``, ``hasAffordance exactly n
  WideBaseThread`` (one threaded-hole type offered n times, like the ``BattatBoltHolder``'s five
  slots) and ``exactly 1 WideBaseTopGrasp``; ``WideScrew ⊑ knowrob_assembly:Bolt`` --
  ``exactly 1 WideScrewHeadGrasp`` and ``exactly 1 WideScrewThreadAffordance``. Grasp affordances
  are ``TopGraspAffordance`` with ``graspAt value <GraspSpecification>`` (a ``ps:hasGraspTransform``
  relative to the gripper), like ``BattatBoltHeadGrasp``.
* connections: ``WideScrewConnection ⊑ battat_toys:PartConnection, knowrob_assembly:ScrewConnection``
  with ``consumesAffordance exactly 1 WideScrewThreadAffordance`` (like ``BoltScrewConnection``);
  ``Screw<i>ScrewedOnBase ⊑ WideScrewConnection`` (i = 1..n) with ``needsAffordance only
  (WideScrewAffordance ⊔ WideBaseThread)``, ``consumesAffordance exactly 1 WideBaseThread`` and
  ``usesTransform value Screw<i>OnBaseTransform_1`` (a ``ps:Transform`` with ``relativeTo exactly 1
  WideBase``), like ``FrontWingsScrewedOnBody``.
* assemblages (``WideAssemblage ⊑ knowrob_assembly:Assemblage``): ``Screw<i>FixedOnBase`` with
  ``hasPart only (WideScrew ⊔ WideBase)``, ``hasPart exactly 1`` of each, ``usesConnection only
  Screw<i>ScrewedOnBase`` and, for i < n, ``usesConnection exactly 1 Screw<i>ScrewedOnBase``; the
  target ``Screw<n>FixedOnBase`` has, per child i < n, ``usesConnection exactly 1
  (Screw<n>ScrewedOnBase ⊓ linksAssemblage some Screw<i>FixedOnBase)`` (the plane writes one such
  restriction per assemblage, for its single child).
* scene (like ``battat_airplane_simulation.owl``): ``WideBase_1`` with its ``n`` thread and one grasp
  affordance individuals, ``WideScrew_1 .. WideScrew_n`` with theirs; every part has
  ``ps:hasTransform`` = ``ps:hasInitialTransform`` (a ``ps:Transform``) and an ``srdl2-comp:urdfName``.

:func:`knowrob_wide_kb` loads the text with the KnowRob files (``package://`` IRIs resolved under the
KnowRob package root, as :func:`owlassembly.bench.harness.load_model` does for the plane).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from ..errors import LoadError
from ..kb import KnowledgeBase
from ..ontology.cache import cache_dir
from ..ontology.locations import knowrob_root
from . import KNOWROB_PLANE_FILE

__all__ = ["IMPORTS", "STRATEGY", "knowrob_wide", "knowrob_wide_kb", "load_text", "namespace"]

#: The KnowRob plane world the product is loaded next to (imported by the generated ontology).
IMPORTS = ("package://knowrob_assembly/owl/battat_airplane_test.owl",)
#: The plane's agenda strategy (the only one in the KnowRob plane world).
STRATEGY = "http://knowrob.org/kb/battat_airplane_test.owl#AgendaStrategy_1"

_PREFIXES = """\
@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix knowrob_assembly: <http://knowrob.org/kb/knowrob_assembly.owl#> .
@prefix knowrob_paramserver: <http://knowrob.org/kb/knowrob_paramserver.owl#> .
@prefix battat_toys: <http://knowrob.org/kb/battat_toys.owl#> .
@prefix srdl2-comp: <http://knowrob.org/kb/srdl2-comp.owl#> .
"""


def _ontology(n: int) -> str:
    return f"http://example.org/generated/knowrob_wide_{n}.owl"


def namespace(n: int) -> str:
    """The namespace of the product's classes and individuals for size n."""
    return _ontology(n) + "#"


def _s(text: str) -> str:
    return f'"{text}"^^xsd:string'


def _card(prop: str, n: int, cls: str) -> str:
    return (f"[ a owl:Restriction ; owl:onProperty {prop} ; "
            f'owl:qualifiedCardinality "{n}"^^xsd:nonNegativeInteger ; owl:onClass {cls} ]')


def _only(prop: str, cls: str) -> str:
    return f"[ a owl:Restriction ; owl:onProperty {prop} ; owl:allValuesFrom {cls} ]"


def _value(prop: str, ind: str) -> str:
    return f"[ a owl:Restriction ; owl:onProperty {prop} ; owl:hasValue {ind} ]"


def _cls(name: str, supers: list[str], comment: str | None = None) -> str:
    head = f"w:{name} a owl:Class"
    if comment:
        head += f" ;\n    rdfs:comment {_quote(comment)}"
    return head + " ;\n    rdfs:subClassOf " + " ,\n        ".join(supers) + " .\n"


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _transform(name: str, translation: str, quaternion: str = "0.0 0.0 0.0 1.0", *,
               relative_class: str | None = None) -> str:
    types = "knowrob_paramserver:Transform , owl:NamedIndividual"
    if relative_class:
        types += " ,\n        " + _card("knowrob:relativeTo", 1, relative_class)
    return (f"w:{name} a {types} ;\n    knowrob:quaternion {_s(quaternion)} ;\n"
            f"    knowrob:translation {_s(translation)} .\n")


def _part_individual(name: str, cls: str, affordances: list[tuple[str, str]], pose: str) -> list[str]:
    out = [f"w:{a} a w:{t} , owl:NamedIndividual .\n" for a, t in affordances]
    out.append(_transform(f"{name}InitialTransform", pose))
    affs = " ,\n        ".join(f"w:{a}" for a, _ in affordances)
    out.append(f"w:{name} a w:{cls} , owl:NamedIndividual ;\n"
               f"    knowrob_assembly:hasAffordance {affs} ;\n"
               f"    knowrob_paramserver:hasInitialTransform w:{name}InitialTransform ;\n"
               f"    knowrob_paramserver:hasTransform w:{name}InitialTransform ;\n"
               f"    srdl2-comp:urdfName {_s(name)} .\n")
    return out


def knowrob_wide(n: int, *, screws: int | None = None) -> tuple[str, str, str | None]:
    """``(turtle text, target class IRI, strategy IRI)`` of the wide product with n screws in
    KnowRob's modelling; the ontology imports the KnowRob plane world (:data:`IMPORTS`).

    screws: screw individuals in the scene (default n; fewer leave the target unreachable)."""
    if n < 1:
        raise ValueError("knowrob_wide(n) needs n >= 1")
    screws = n if screws is None else screws
    if screws < 0:
        raise ValueError("screws must not be negative")
    ont = _ontology(n)
    ka, kr = "knowrob_assembly:", "knowrob:"
    out: list[str] = [
        f"# The growth benchmark's wide product (n = {n}) in KnowRob's own modelling; generated by\n"
        "# owlassembly.models.knowrob_wide, do not edit.\n\n",
        _PREFIXES, f"@prefix w: <{namespace(n)}> .\n\n",
        f"<{ont}> a owl:Ontology ;\n"
        + "".join(f"    owl:imports <{i}> ;\n" for i in IMPORTS)
        + f'    rdfs:comment "A base part with {n} identical screws, one assemblage per screw; '
          f'the target requires the other {n - 1}."@en .\n\n',
        "#" * 70 + "\n#    Parts and affordances\n" + "#" * 70 + "\n\n",
        _cls("WidePart", [f"{ka}PlasticPiece"]),
        _cls("WideAffordanceByPart", [f"{ka}AffordanceByPart"]),
        _cls("WideBaseAffordance", ["w:WideAffordanceByPart"]),
        _cls("WideScrewAffordance", ["w:WideAffordanceByPart"]),
        _cls("WideBase", ["w:WidePart", _only(f"{ka}hasAffordance", "w:WideBaseAffordance"),
                          _card(f"{ka}hasAffordance", n, "w:WideBaseThread"),
                          _card(f"{ka}hasAffordance", 1, "w:WideBaseTopGrasp")],
             comment=f"The base: {n} threaded holes of one type."),
        _cls("WideScrew", ["w:WidePart", f"{ka}Bolt", _only(f"{ka}hasAffordance", "w:WideScrewAffordance"),
                           _card(f"{ka}hasAffordance", 1, "w:WideScrewHeadGrasp"),
                           _card(f"{ka}hasAffordance", 1, "w:WideScrewThreadAffordance")]),
        _cls("WideBaseThread", ["w:WideBaseAffordance", f"{ka}ScrewFType"]),
        _cls("WideScrewThreadAffordance", ["w:WideScrewAffordance", f"{ka}ScrewMType"]),
        _cls("WideBaseTopGrasp", ["w:WideBaseAffordance", f"{ka}TopGraspAffordance",
                                  _value(f"{ka}graspAt", "w:TopGraspWideBase_1")]),
        _cls("WideScrewHeadGrasp", ["w:WideScrewAffordance", f"{ka}TopGraspAffordance",
                                    _value(f"{ka}graspAt", "w:TopGraspWideScrewHead_1")]),
    ]
    for name, t, q in (("WideBase", "0.0 0.0 0.03", "0.0 0.7071067811865475 0.0 0.7071067811865475"),
                       ("WideScrewHead", "0.0 0.0 0.012", "0.0 0.7071067811865475 0.0 0.7071067811865475")):
        out.append(f"w:TopGrasp{name}_1 a knowrob_paramserver:GraspSpecification , owl:NamedIndividual ;\n"
                   f"    knowrob_paramserver:hasGraspTransform w:TopGrasp{name}Transform_1 .\n")
        out.append(_transform(f"TopGrasp{name}Transform_1", t, q, relative_class=f"{kr}HolderGripper"))
    out.append("\n" + "#" * 70 + "\n#    Connections\n" + "#" * 70 + "\n\n")
    out.append(_cls("WideScrewConnection", ["battat_toys:PartConnection", f"{ka}ScrewConnection",
                                            _card(f"{ka}consumesAffordance", 1, "w:WideScrewThreadAffordance")]))
    needs = "[ a owl:Class ; owl:unionOf ( w:WideScrewAffordance w:WideBaseThread ) ]"
    for i in range(1, n + 1):
        out.append(_cls(f"Screw{i}ScrewedOnBase", [
            "w:WideScrewConnection", _only(f"{ka}needsAffordance", needs),
            _value(f"{ka}usesTransform", f"w:Screw{i}OnBaseTransform_1"),
            _card(f"{ka}consumesAffordance", 1, "w:WideBaseThread")]))
        out.append(_transform(f"Screw{i}OnBaseTransform_1",
                              f"{0.01 * (i % 10):.2f} {0.01 * (i // 10 % 10):.2f} 0.02",
                              relative_class="w:WideBase"))
    out.append("\n" + "#" * 70 + "\n#    Assemblages\n" + "#" * 70 + "\n\n")
    out.append(_cls("WideAssemblage", [f"{ka}Assemblage"]))
    parts = "[ a owl:Class ; owl:unionOf ( w:WideScrew w:WideBase ) ]"
    for i in range(1, n + 1):
        conn = f"w:Screw{i}ScrewedOnBase"
        supers = ["w:WideAssemblage", _only(f"{ka}hasPart", parts), _only(f"{ka}usesConnection", conn),
                  _card(f"{ka}hasPart", 1, "w:WideScrew"), _card(f"{ka}hasPart", 1, "w:WideBase")]
        if i < n:
            supers.append(_card(f"{ka}usesConnection", 1, conn))
        else:
            for j in range(1, n):
                filler = (f"[ a owl:Class ; owl:intersectionOf ( {conn} [ a owl:Restriction ; "
                          f"owl:onProperty {ka}linksAssemblage ; owl:someValuesFrom w:Screw{j}FixedOnBase ] ) ]")
                supers.append(_card(f"{ka}usesConnection", 1, filler))
            if n == 1:
                supers.append(_card(f"{ka}usesConnection", 1, conn))
        out.append(_cls(f"Screw{i}FixedOnBase", supers,
                        comment="The target: requires every other screw." if i == n and n > 1 else None))
    out.append("\n" + "#" * 70 + "\n#    Scene\n" + "#" * 70 + "\n\n")
    base_affs = [(f"WideBaseThread_{k}", "WideBaseThread") for k in range(1, n + 1)]
    base_affs.append(("WideBaseTopGrasp_1", "WideBaseTopGrasp"))
    out += _part_individual("WideBase_1", "WideBase", base_affs, "0.0 0.0 0.0")
    for k in range(1, screws + 1):
        out += _part_individual(f"WideScrew_{k}", "WideScrew",
                                [(f"WideScrewHeadGrasp_{k}", "WideScrewHeadGrasp"),
                                 (f"WideScrewThreadAffordance_{k}", "WideScrewThreadAffordance")],
                                f"{0.05 * (k % 20):.2f} {0.05 * (k // 20) + 0.2:.2f} 0.01")
    return "".join(out), namespace(n) + f"Screw{n}FixedOnBase", STRATEGY


def load_text(text: str, name: str = "knowrob_wide", knowrob: str | os.PathLike | None = None):
    """Load an ontology text that imports KnowRob files beside the KnowRob plane world
    (``battat_airplane_test.owl``; ``package://`` IRIs resolved under the KnowRob package root,
    default :func:`owlassembly.ontology.locations.knowrob_root`), as ``load_model("knowrob")`` loads the
    plane. Returns the knowledge base."""

    root = Path(knowrob) if knowrob else knowrob_root()
    if root is None:
        raise LoadError("the KnowRob ontologies are not found",
                        hint="set OWLASSEMBLY_KNOWROB to the directory holding knowrob_assembly/")
    with _text_file(text, f"{name}.ttl") as path:
        # the plane world first (as load_model loads it), then the product beside it
        return KnowledgeBase.from_files([root / KNOWROB_PLANE_FILE, path], [str(root)])


#: generated texts kept in the cache directory (the oldest beyond this are removed)
MAX_GENERATED = 32


@contextlib.contextmanager
def _text_file(text: str, filename: str) -> Iterator[str]:
    """A file holding ``text``. With the closure cache on (:func:`owlassembly.ontology.cache.
    cache_dir`) it lives at a path named by the text's hash under the cache directory, so that
    loading the same text again finds its closure cached (a fresh temporary file is a new path,
    hence a cache miss: about 1.5 s of parsing the KnowRob files each time); otherwise, or when
    that directory cannot be used, in a temporary directory removed afterwards."""
    data = text.encode("utf-8")
    base = cache_dir()
    path = None if base is None else _cached_text(os.path.join(base, "generated"), data, filename)
    if path is not None:
        yield path
        return
    with tempfile.TemporaryDirectory(prefix="owlassembly-krwide-") as d:
        path = os.path.join(d, filename)
        with open(path, "wb") as fh:
            fh.write(data)
        yield path


def _cached_text(base: str, data: bytes, filename: str) -> str | None:
    d = os.path.join(base, hashlib.sha256(data).hexdigest()[:24])
    path = os.path.join(d, filename)
    try:
        os.makedirs(d, mode=0o700, exist_ok=True)
        if not _holds(path, data):
            fd, tmp = tempfile.mkstemp(prefix=".text-", dir=d)
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            os.replace(tmp, path)
        if not _holds(path, data):  # what is loaded must be what was generated
            return None
        os.utime(d)
        _evict_generated(base)
    except OSError:
        return None
    return path


def _holds(path: str, data: bytes) -> bool:
    try:
        with open(path, "rb") as fh:
            return fh.read(len(data) + 1) == data
    except OSError:
        return False


def _evict_generated(d: str) -> None:
    with os.scandir(d) as it:
        dirs = sorted(((e.stat().st_mtime_ns, e.name, e.path) for e in it if e.is_dir(follow_symlinks=False)),
                      reverse=True)
    for _m, _n, path in dirs[MAX_GENERATED:]:
        for f in os.listdir(path):
            with contextlib.suppress(OSError):
                os.unlink(os.path.join(path, f))
        with contextlib.suppress(OSError):
            os.rmdir(path)


def knowrob_wide_kb(n: int, knowrob: str | os.PathLike | None = None, *, screws: int | None = None):
    """Generate :func:`knowrob_wide` and load it with the KnowRob plane world (:func:`load_text`):
    ``(kb, target IRI, strategy IRI)``."""
    text, target, strategy = knowrob_wide(n, screws=screws)
    return load_text(text, f"knowrob_wide_{n}", knowrob), target, strategy
