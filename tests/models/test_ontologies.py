"""The bundled ontologies (assembly.ttl, agenda.ttl): they parse, load without warnings, use only
constructs the planner supports, and carry the KnowRob axiom patterns (reference report §1.1, §1.2)."""

from __future__ import annotations

from pathlib import Path

import pyoxigraph as ox
import pytest
import rdflib
from models_support import OA, OAG

from owlassembly.classexpr import Card, Named, Only, Some, inv
from owlassembly.kb import KnowledgeBase
from owlassembly.models import (
    AGENDA_ONTOLOGY,
    ASSEMBLY_ONTOLOGY,
    DEFAULT_STRATEGY,
    KNOWROB_EQUIVALENTS,
    ontology_catalog,
    ontology_path,
)
from owlassembly.vocab import PLAN_ONTOLOGY, SOMA_BRIDGE_ONTOLOGY

OWL = "http://www.w3.org/2002/07/owl#"
RDFS = "http://www.w3.org/2000/01/rdf-schema#"


@pytest.fixture(scope="module")
def kb() -> KnowledgeBase:
    kb = KnowledgeBase.from_files([ontology_path("agenda")], catalog=ontology_catalog())
    kb.prefixes["oa"], kb.prefixes["oag"] = OA, OAG
    return kb


@pytest.mark.parametrize("name", ["assembly", "agenda"])
def test_parses_with_rdflib_and_pyoxigraph(name):
    path = ontology_path(name)
    g = rdflib.Graph().parse(path, format="turtle")
    with open(path, "rb") as fh:
        quads = list(ox.parse(fh.read(), format=ox.RdfFormat.TURTLE))
    assert len(g) == len(quads) > 100


def test_catalog_points_to_packaged_files():
    cat = ontology_catalog()
    assert set(cat) == {ASSEMBLY_ONTOLOGY, AGENDA_ONTOLOGY, PLAN_ONTOLOGY, SOMA_BRIDGE_ONTOLOGY}
    assert cat[ASSEMBLY_ONTOLOGY].endswith("models/ontologies/assembly.ttl")
    assert cat[AGENDA_ONTOLOGY].endswith("models/ontologies/agenda.ttl")


def test_load_without_warnings(kb):
    rep = kb.reports[-1]
    assert rep.warnings == [] and rep.unresolved_imports == []
    assert set(rep.ontologies) == {ASSEMBLY_ONTOLOGY, AGENDA_ONTOLOGY}
    assert kb.tbox.unsupported == []
    assert kb.tbox.problems == []


def test_without_catalog_the_import_is_reported_not_fetched(tmp_path):
    copy = tmp_path / "agenda.ttl"
    copy.write_bytes(Path(ontology_path("agenda")).read_bytes())
    kb = KnowledgeBase.from_files([copy])
    assert kb.reports[-1].unresolved_imports == [(ASSEMBLY_ONTOLOGY, str(copy))]


def test_the_catalog_beside_the_bundled_ontologies_is_used_as_protege_does():
    kb = KnowledgeBase.from_files([ontology_path("agenda")], strict=True)
    assert kb.ontologies[ASSEMBLY_ONTOLOGY] == ontology_path("assembly")


@pytest.mark.parametrize("name,iri", [("assembly", ASSEMBLY_ONTOLOGY), ("agenda", AGENDA_ONTOLOGY)])
def test_ontology_header(name, iri):
    g = rdflib.Graph().parse(ontology_path(name), format="turtle")
    o = rdflib.URIRef(iri)
    assert (o, rdflib.RDF.type, rdflib.OWL.Ontology) in g
    assert g.value(o, rdflib.RDFS.label) is not None
    assert g.value(o, rdflib.RDFS.comment) is not None


@pytest.mark.parametrize("name,ns", [("assembly", OA), ("agenda", OAG)])
def test_every_own_term_is_declared_and_labelled(name, ns):
    g = rdflib.Graph().parse(ontology_path(name), format="turtle")
    kinds = {rdflib.OWL.Class, rdflib.OWL.ObjectProperty, rdflib.OWL.DatatypeProperty,
             rdflib.OWL.AnnotationProperty, rdflib.OWL.NamedIndividual}
    used = {t for trip in g for t in trip if isinstance(t, rdflib.URIRef) and str(t).startswith(ns)}
    assert used
    for t in used:
        types = set(g.objects(t, rdflib.RDF.type))
        if name == "agenda" and str(t).startswith(OA):
            continue
        assert types & kinds, f"{t} is used but not declared"
        if types & {rdflib.OWL.Class, rdflib.OWL.ObjectProperty, rdflib.OWL.DatatypeProperty}:
            assert g.value(t, rdflib.RDFS.label) is not None, f"{t} has no rdfs:label"


def test_concepts_of_the_paper(kb):
    tb = kb.tbox
    sub = lambda a, b: tb.is_subclass(Named(kb.iri("oa:" + a)), Named(kb.iri("oa:" + b)))
    for a, b in [("AtomicPart", "MechanicalPart"), ("Assemblage", "MechanicalPart"), ("FixedPart", "AtomicPart"),
                 ("MobilePart", "AtomicPart"), ("PartConnection", "AssemblyConnection"),
                 ("HolderConnection", "AssemblyConnection"), ("SlideInConnection", "AssemblyConnection"),
                 ("ScrewConnection", "AssemblyConnection"), ("SnapInConnection", "AssemblyConnection"),
                 ("GraspingConnection", "Connection"), ("MaleScrewingAffordance", "AssemblyAffordance"),
                 ("FemaleSlidingAffordance", "SlidingAffordance"), ("MaleSnappingAffordance", "SnappingAffordance"),
                 ("CylindricalGrasp", "PowerGrasp"), ("SphericalGrasp", "PowerGrasp"),
                 ("PinchGrasp", "PrecisionGrasp"), ("TripodGrasp", "PrecisionGrasp"),
                 ("PowerGrasp", "GraspingAffordance"), ("TopGrasp", "GraspingAffordance"),
                 ("SideGrasp", "GraspingAffordance"), ("GraspingAffordance", "Affordance")]:
        assert sub(a, b), (a, b)
    assert not sub("GraspingConnection", "AssemblyConnection")


def test_assemblage_uses_exactly_one_connection(kb):
    tb = kb.tbox
    a = kb.iri("oa:Assemblage")
    eq = [tb.expr(o) for o in kb.store.objects(a, kb.iri(OWL + "equivalentClass"))]
    assert eq == [Card(kb.iri("oa:usesConnection"), 1, 1, Named(kb.iri("oa:AssemblyConnection")))]


def test_property_characteristics_as_knowrob(kb):
    tb = kb.tbox
    p = lambda n: kb.iri("oa:" + n)
    assert p("hasAffordance") in tb.inverse_functional
    assert p("blocksAffordance") in tb.inverse_functional
    assert p("needsAffordance") not in tb.inverse_functional
    assert tb.is_subproperty(p("consumesAffordance"), p("needsAffordance"))
    assert tb.is_subproperty(p("consumesAffordance"), p("blocksAffordance"))
    assert tb.is_inverse_functional_any(p("consumesAffordance"))
    assert p("usesConnection") in tb.named_inverses(p("usedByAssemblage"))
    assert p("needsAffordance") in tb.named_inverses(p("neededByConnection"))
    assert p("assemblageEstablished") in tb.datatype_properties


def test_property_chains(kb):
    tb = kb.tbox
    p = lambda n: kb.iri("oa:" + n)
    assert tb.chain(p("hasAtomicPart")) == (p("usesConnection"), p("needsAffordance"), inv(p("hasAffordance")))
    assert tb.chain(p("linksAssemblage")) == (p("needsAffordance"), inv(p("hasAffordance")), inv(p("hasAtomicPart")))
    assert tb.chain(p("linkedByAssemblage")) == (inv(p("linksAssemblage")), inv(p("usesConnection")))


def test_decomposable_properties(kb):
    tb = kb.tbox
    root = kb.iri("oag:decomposableProperty")
    for n in ("usesConnection", "linksAssemblage", "usedByAssemblage", "neededByConnection"):
        assert tb.is_subproperty(kb.iri("oa:" + n), root), n
    for n in ("needsAffordance", "consumesAffordance", "hasAffordance", "hasAtomicPart"):
        assert not tb.is_subproperty(kb.iri("oa:" + n), root), n


def test_default_strategy_mirrors_knowrob_agenda_strategy_1(kb):
    st, tb = kb.store, kb.tbox
    s = kb.iri(DEFAULT_STRATEGY)
    assert kb.iri("oag:Strategy") in set(st.objects(s, kb.RDF_TYPE))
    prio = {}
    for c in st.objects(s, kb.iri("oag:selection")):
        types = {kb.name(t) for t in st.objects(c, kb.RDF_TYPE) if kb.terms.is_iri(t)} - {"NamedIndividual"}
        value = float(kb.terms.term(st.first_object(c, kb.iri("oag:priority"))).lexical)
        prio[kb.name(c)] = (types.pop(), value)
    assert prio == {
        "Selection_inhibition": ("InhibitionSelection", 99.0), "Selection_classify": ("PatternSelection", 19.0),
        "Selection_inverse_usesConnection": ("PatternSelection", 7.0),
        "Selection_inverse_needsAffordance": ("PatternSelection", 6.0),
        "Selection_usesConnection": ("PatternSelection", 5.0), "Selection_continuity": ("ContinuitySelection", 3.0),
        "Selection_depth": ("DepthSelection", 2.0), "Selection_needsAffordance": ("PatternSelection", 1.0)}
    foci = [p for f in st.objects(s, kb.iri("oag:focus")) for p in st.objects(f, kb.iri("oag:pattern"))]
    assert sorted(kb.name(p) for p in foci) == ["Pattern_needsAffordance", "Pattern_usesConnection"]
    about = kb.iri("oag:about")
    pat = kb.iri("oag:Pattern_needsAffordance")
    exprs = {tb.expr(t) for t in st.objects(pat, kb.RDF_TYPE) if kb.terms.is_bnode(t)}
    assert exprs == {Only(about, Named(kb.iri("oa:PartConnection"))),
                     Only(about, Some(kb.iri("oa:needsAffordance"), tb.THING))}
    inv_pat = kb.iri("oag:Pattern_inverse_usesConnection")
    exprs = {tb.expr(t) for t in st.objects(inv_pat, kb.RDF_TYPE) if kb.terms.is_bnode(t)}
    assert exprs == {Only(about, Some(inv(kb.iri("oa:usesConnection")), tb.THING))}
    specs = list(st.objects(s, kb.iri("oag:specification")))
    assert len(specs) == 2
    assert all(st.first_object(x, kb.iri("oag:method")) == kb.iri("oag:JustDoIt") for x in specs)


def test_knowrob_equivalents_name_terms_of_the_assembly_ontology(kb):
    for ours in KNOWROB_EQUIVALENTS:
        assert kb.terms.find_iri(ours) is not None, ours


@pytest.mark.parametrize("folder", ["ontologies", "products"])
def test_protege_catalogs_resolve_the_bundled_iris(folder):
    """catalog-v001.xml next to the files lets Protégé resolve the imports offline."""
    import xml.etree.ElementTree as ET
    from pathlib import Path

    base = Path(ontology_path("assembly")).parent.parent / folder
    root = ET.parse(base / "catalog-v001.xml").getroot()
    uris = {e.get("name"): (base / e.get("uri")).resolve()
            for e in root.iter("{urn:oasis:names:tc:entity:xmlns:xml:catalog}uri")}
    assert set(uris) == ({ASSEMBLY_ONTOLOGY, AGENDA_ONTOLOGY} | ({PLAN_ONTOLOGY, SOMA_BRIDGE_ONTOLOGY}
                                                                if folder == "ontologies" else set()))
    for iri, path in uris.items():
        assert str(path) == str(Path(ontology_catalog()[iri]).resolve())
