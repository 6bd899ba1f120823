"""The project's own ontologies and example products (package data).

* ``ontologies/assembly.ttl``: the assembly upper ontology (paper §2), namespace :data:`ASSEMBLY_NS`.
* ``ontologies/agenda.ttl``: the consistency-agenda ontology with the example strategy
  ``oag:DefaultAssemblyStrategy`` (paper §5), namespace :data:`AGENDA_NS`.
* ``products/*.yaml``: products in the authoring format (:mod:`owlassembly.authoring`), each with
  its compiled Turtle next to it.

Load a product with its imports resolved from the package::

    from owlassembly.kb import KnowledgeBase
    from owlassembly.models import ontology_catalog, product_path
    kb = KnowledgeBase.from_files([product_path("plane")], catalog=ontology_catalog())
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from ..vocab import AGENDA_NS, AGENDA_ONTOLOGY, ASSEMBLY_NS, ASSEMBLY_ONTOLOGY, OAG, PLAN_ONTOLOGY, SOMA_BRIDGE_ONTOLOGY

DEFAULT_STRATEGY = OAG.DefaultAssemblyStrategy

#: Products bundled in ``products/`` (name -> namespace).
PRODUCTS = {
    "plane": "http://owlassembly.org/products/plane#",
    "car": "http://owlassembly.org/products/car#",
}

#: The KnowRob plane world (paper §7), relative to the KnowRob location
#: (:func:`owlassembly.ontology.locations.knowrob_root`), and its target assemblage.
KNOWROB_PLANE_FILE = "knowrob_assembly/owl/battat_airplane_test.owl"
KNOWROB_PLANE_NS = "http://knowrob.org/kb/battat_toys.owl#"
KNOWROB_PLANE_TARGET = KNOWROB_PLANE_NS + "BattatPlaneBody"

#: owlassembly assembly vocabulary -> the KnowRob (paper-era knowrob_assembly.owl) term with the
#: same role, for code that handles both (reference report §1.1). ``hasAtomicPart`` is KnowRob's
#: ``hasPart``; the KnowRob grasp classes are TopGraspAffordance / SideGraspAffordance.
KNOWROB_EQUIVALENTS = {
    ASSEMBLY_NS + local: "http://knowrob.org/kb/knowrob_assembly.owl#" + kr
    for local, kr in {
        "MechanicalPart": "MechanicalPart", "AtomicPart": "AtomicPart", "FixedPart": "FixedPart",
        "MobilePart": "BasicMechanicalPart", "Assemblage": "Assemblage",
        "AssemblyConnection": "AssemblyConnection", "GraspingConnection": "GraspingConnection",
        "SlideInConnection": "SlideInConnection", "ScrewConnection": "ScrewConnection",
        "SnapInConnection": "SnapInConnection", "Affordance": "Affordance",
        "AssemblyAffordance": "AssemblyAffordance", "GraspingAffordance": "GraspingAffordance",
        "TopGrasp": "TopGraspAffordance", "SideGrasp": "SideGraspAffordance",
        "hasAffordance": "hasAffordance", "needsAffordance": "needsAffordance",
        "blocksAffordance": "blocksAffordance", "consumesAffordance": "consumesAffordance",
        "usesConnection": "usesConnection", "hasAtomicPart": "hasPart", "linksAssemblage": "linksAssemblage",
        "linkedByAssemblage": "linkedByAssemblage", "graspAt": "graspAt", "usesTransform": "usesTransform",
        "assemblageEstablished": "assemblageEstablished",
    }.items()
}


def _data_dir() -> Path:
    return Path(str(resources.files(__name__)))


def ontology_path(name: str) -> str:
    """Path of a bundled ontology file: ``assembly``, ``agenda``, ``plan`` (the vocabulary of a plan's
    actions) or ``soma-bridge`` (the optional alignment with SOMA/DUL)."""
    path = _data_dir() / "ontologies" / f"{name}.ttl"
    if not path.is_file():
        raise KeyError(f"unknown bundled ontology {name!r}; known: assembly, agenda, plan, soma-bridge")
    return str(path)


def ontology_catalog() -> dict[str, str]:
    """Bundled ontology IRIs -> packaged files, for ``KnowledgeBase.from_files(..., catalog=...)``."""
    return {ASSEMBLY_ONTOLOGY: ontology_path("assembly"), AGENDA_ONTOLOGY: ontology_path("agenda"),
            PLAN_ONTOLOGY: ontology_path("plan"), SOMA_BRIDGE_ONTOLOGY: ontology_path("soma-bridge")}


def product_path(name: str, kind: str = "ttl") -> str:
    """Path of a bundled product's compiled Turtle (``kind="ttl"``) or its YAML source (``"yaml"``)."""
    if name not in PRODUCTS or kind not in ("ttl", "yaml"):
        raise KeyError(f"unknown bundled product {name!r}/{kind!r}; products: {', '.join(PRODUCTS)}")
    return str(_data_dir() / "products" / f"{name}.{kind}")


__all__ = ["AGENDA_NS", "AGENDA_ONTOLOGY", "ASSEMBLY_NS", "ASSEMBLY_ONTOLOGY", "DEFAULT_STRATEGY",
           "KNOWROB_EQUIVALENTS", "KNOWROB_PLANE_FILE", "KNOWROB_PLANE_NS", "KNOWROB_PLANE_TARGET", "PRODUCTS", "ontology_catalog", "ontology_path", "product_path"]
