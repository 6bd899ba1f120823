"""Closed namespaces used by the loader, the TBox compiler and the planner."""

from __future__ import annotations

RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
RDFS = "http://www.w3.org/2000/01/rdf-schema#"
OWL = "http://www.w3.org/2002/07/owl#"
XSD = "http://www.w3.org/2001/XMLSchema#"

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
}
