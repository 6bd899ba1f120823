"""The one home of namespaces and the IRIs the code names: W3C (RDF, RDFS, OWL, XSD), KnowRob and
the project's own ontologies.

Every IRI the code uses is a module constant here (``from owlassembly.vocab import XSD_BOOLEAN``),
so a misspelt name fails at import, and the project's namespaces are :class:`ClosedNamespace`
objects in the spirit of rdflib's ``DefinedNamespace``: ``OA.usesConnection`` is the IRI,
``OA.usesConection`` raises ``AttributeError`` where it is written.
"""

from __future__ import annotations

from collections.abc import Iterable


class ClosedNamespace:
    """A namespace with a fixed set of local names."""

    __slots__ = ("_base", "_names")

    def __init__(self, base: str, names: Iterable[str]) -> None:
        self._base = base
        self._names = frozenset(names)

    def __getattr__(self, name: str) -> str:
        if name.startswith("_"):
            raise AttributeError(name)
        if name not in self._names:
            raise AttributeError(f"{name!r} is not a term of the closed namespace {self._base}")
        return self._base + name

    def __getitem__(self, name: str) -> str:
        return self.__getattr__(name)

    def __contains__(self, iri: object) -> bool:
        return isinstance(iri, str) and iri.startswith(self._base) and iri[len(self._base):] in self._names

    def __str__(self) -> str:
        return self._base

    def __repr__(self) -> str:
        return f"ClosedNamespace({self._base!r}, {len(self._names)} terms)"

    @property
    def names(self) -> frozenset[str]:
        return self._names


RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
RDFS = "http://www.w3.org/2000/01/rdf-schema#"
OWL = "http://www.w3.org/2002/07/owl#"
XSD = "http://www.w3.org/2001/XMLSchema#"

XSD_STRING = XSD + "string"
XSD_BOOLEAN = XSD + "boolean"
RDF_LANGSTRING = RDF + "langString"

KR = "http://knowrob.org/kb/knowrob.owl#"
KA = "http://knowrob.org/kb/knowrob_assembly.owl#"
PL = "http://knowrob.org/kb/knowrob_planning.owl#"
PS = "http://knowrob.org/kb/knowrob_paramserver.owl#"

RDF_TYPE = RDF + "type"
RDF_FIRST = RDF + "first"
RDF_REST = RDF + "rest"
RDF_NIL = RDF + "nil"

RDFS_SUBCLASSOF = RDFS + "subClassOf"
RDFS_SUBPROPERTYOF = RDFS + "subPropertyOf"
RDFS_DOMAIN = RDFS + "domain"
RDFS_RANGE = RDFS + "range"
RDFS_LABEL = RDFS + "label"

OWL_THING = OWL + "Thing"
OWL_NOTHING = OWL + "Nothing"
OWL_CLASS = OWL + "Class"
OWL_RESTRICTION = OWL + "Restriction"
OWL_ONTOLOGY = OWL + "Ontology"
OWL_IMPORTS = OWL + "imports"
OWL_NAMED_INDIVIDUAL = OWL + "NamedIndividual"
OWL_OBJECT_PROPERTY = OWL + "ObjectProperty"
OWL_DATATYPE_PROPERTY = OWL + "DatatypeProperty"
OWL_ANNOTATION_PROPERTY = OWL + "AnnotationProperty"
OWL_FUNCTIONAL = OWL + "FunctionalProperty"
OWL_INVERSE_FUNCTIONAL = OWL + "InverseFunctionalProperty"
OWL_TRANSITIVE = OWL + "TransitiveProperty"
OWL_SYMMETRIC = OWL + "SymmetricProperty"
OWL_ASYMMETRIC = OWL + "AsymmetricProperty"
OWL_IRREFLEXIVE = OWL + "IrreflexiveProperty"
OWL_REFLEXIVE = OWL + "ReflexiveProperty"
OWL_EQUIVALENT_CLASS = OWL + "equivalentClass"
OWL_EQUIVALENT_PROPERTY = OWL + "equivalentProperty"
OWL_DISJOINT_WITH = OWL + "disjointWith"
OWL_ALL_DISJOINT_CLASSES = OWL + "AllDisjointClasses"
OWL_MEMBERS = OWL + "members"
OWL_INVERSE_OF = OWL + "inverseOf"
OWL_PROPERTY_CHAIN = OWL + "propertyChainAxiom"
OWL_ON_PROPERTY = OWL + "onProperty"
OWL_ON_CLASS = OWL + "onClass"
OWL_ON_DATARANGE = OWL + "onDataRange"
OWL_SOME = OWL + "someValuesFrom"
OWL_ALL = OWL + "allValuesFrom"
OWL_HAS_VALUE = OWL + "hasValue"
OWL_CARDINALITY = OWL + "cardinality"
OWL_MIN_CARDINALITY = OWL + "minCardinality"
OWL_MAX_CARDINALITY = OWL + "maxCardinality"
OWL_QUALIFIED_CARDINALITY = OWL + "qualifiedCardinality"
OWL_MIN_QUALIFIED_CARDINALITY = OWL + "minQualifiedCardinality"
OWL_MAX_QUALIFIED_CARDINALITY = OWL + "maxQualifiedCardinality"
OWL_INTERSECTION_OF = OWL + "intersectionOf"
OWL_UNION_OF = OWL + "unionOf"
OWL_COMPLEMENT_OF = OWL + "complementOf"
OWL_ONE_OF = OWL + "oneOf"
OWL_SAME_AS = OWL + "sameAs"
OWL_HAS_SELF = OWL + "hasSelf"

#: the project's assembly ontology (paper §2) and agenda ontology (paper §5)
ASSEMBLY_ONTOLOGY = "http://owlassembly.org/ontology/assembly"
ASSEMBLY_NS = ASSEMBLY_ONTOLOGY + "#"
AGENDA_ONTOLOGY = "http://owlassembly.org/ontology/agenda"
AGENDA_NS = AGENDA_ONTOLOGY + "#"
#: the prefix of every ontology the project itself defines (products may not use it)
PROJECT_ONTOLOGIES = "http://owlassembly.org/ontology/"
#: the project's vocabulary of planned and executed actions (what `plan --export-result` writes)
PLAN_ONTOLOGY = "http://owlassembly.org/ontology/plan"
PLAN_NS = PLAN_ONTOLOGY + "#"
#: the optional alignment of the project's vocabulary with SOMA and DUL (KnowRob 2)
SOMA_BRIDGE_ONTOLOGY = "http://owlassembly.org/ontology/soma-bridge"
#: KnowRob 2's upper ontologies: DOLCE+DnS UltraLite and SOMA (the IRIs SOMA imports them by)
DUL = "http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#"
DUL_ONTOLOGY = "http://www.ease-crc.org/ont/DUL.owl"
SOMA = "http://www.ease-crc.org/ont/SOMA.owl#"
SOMA_ALL_ONTOLOGY = "http://www.ease-crc.org/ont/SOMA-ALL.owl"

#: the terms ``models/ontologies/assembly.ttl`` declares (a test keeps the two equal)
OA = ClosedNamespace(ASSEMBLY_NS, (
    "Affordance", "Assemblage", "AssemblyAffordance", "AssemblyConnection", "AtomicPart", "Connection",
    "CylindricalGrasp", "FemaleScrewingAffordance", "FemaleSlidingAffordance", "FemaleSnappingAffordance",
    "FixedPart", "GraspSpecification", "GraspingAffordance", "GraspingConnection", "HolderConnection",
    "MaleScrewingAffordance", "MaleSlidingAffordance", "MaleSnappingAffordance", "MechanicalPart",
    "MobilePart", "PartConnection", "PinchGrasp", "PowerGrasp", "PrecisionGrasp", "ScrewConnection",
    "ScrewingAffordance", "SideGrasp", "SlideInConnection", "SlidingAffordance", "SnapInConnection",
    "SnappingAffordance", "SphericalGrasp", "TopGrasp", "Transform", "TripodGrasp", "assemblageEstablished",
    "blocksAffordance", "cadModel", "consumesAffordance", "contactPoint", "graspAt", "graspForce",
    "graspPose", "gripperOpening", "hasAffordance", "hasAtomicPart", "hasPose", "linkedByAssemblage",
    "linksAssemblage", "mainColour", "neededByConnection", "needsAffordance", "preGraspPose", "quaternion",
    "relativeTo", "targetAssemblage", "translation", "usedByAssemblage", "usesConnection", "usesTransform"))
#: the terms ``models/ontologies/agenda.ttl`` declares
OAG = ClosedNamespace(AGENDA_NS, (
    "Agenda", "AgendaItem", "AgendaPattern", "AttentionKnowledge", "ClassifyItem", "ContinuitySelection",
    "ControlKnowledge", "DecomposeItem", "DefaultAssemblyStrategy", "DepthSelection", "DetachItem",
    "Focus_needsAffordance", "Focus_usesConnection", "InhibitionSelection", "IntegrateItem", "JustDoIt",
    "PatternFocus", "PatternSelection", "Pattern_classify", "Pattern_inverse_needsAffordance",
    "Pattern_inverse_usesConnection", "Pattern_needsAffordance", "Pattern_usesConnection", "PropertyItem",
    "SelectionCriterion", "Selection_classify", "Selection_continuity", "Selection_depth",
    "Selection_inhibition", "Selection_inverse_needsAffordance", "Selection_inverse_usesConnection",
    "Selection_needsAffordance", "Selection_usesConnection", "SpecificationKnowledge", "SpecificationMethod",
    "Specification_needsAffordance", "Specification_usesConnection", "Strategy", "about", "causedBy",
    "decomposable", "decomposableProperty", "focus", "hasItem", "inhibition", "itemCardinality", "itemDepth",
    "itemDomain", "itemProperty", "method", "pattern", "priority", "selection", "specification",
    "usesStrategy"))

#: the shared world model on a SPARQL store (``owlassembly.sharedstore``): the cell graph's
#: metadata (its version, TBox graph, target), the transaction log, and the agents' claims
STORE_NS = PROJECT_ONTOLOGIES + "store#"
OAS = ClosedNamespace(STORE_NS, (
    "agent", "beliefVersion", "claimedBy", "fixedBy", "heldBy", "initialGraph", "logGraph", "prefixes", "strategy",
    "target", "taskRoot", "tboxGraph", "Transaction"))

WELL_KNOWN_PREFIXES = {
    "rdf": RDF, "rdfs": RDFS, "owl": OWL, "xsd": XSD,
    "knowrob": KR, "kr": KR, "knowrob_assembly": KA, "ka": KA,
    "knowrob_planning": PL, "pl": PL, "paramserver": PS, "ps": PS,
    "battat_toys": "http://knowrob.org/kb/battat_toys.owl#",
    "bt": "http://knowrob.org/kb/battat_toys.owl#",
    "sim": "http://knowrob.org/kb/battat_airplane_simulation.owl#",
    "battat_test": "http://knowrob.org/kb/battat_airplane_test.owl#",
    "assembly_test": "http://knowrob.org/kb/assembly_test.owl#",
    "assembly_map": "http://knowrob.org/kb/assembly_map_test.owl#",
    "assembly_parts": "http://knowrob.org/kb/assembly_parts_test.owl#",
    "assemblages": "http://knowrob.org/kb/assemblages_test.owl#",
    "planning_test": "http://knowrob.org/kb/planning_test.owl#",
    "dul": DUL, "soma": SOMA, "oap": PLAN_NS,
}
