"""SOMA and DUL, KnowRob 2's upper ontologies, in OWL functional syntax with a Protégé catalog
(issue 18): the whole closure loads with its counts, nothing is lost on the way to the store
(counted against the functional-syntax text itself), `lint` finishes with findings that make
sense, and `explain` works on a SOMA individual."""

from __future__ import annotations

import collections
import json
import re

import pytest

from owlassembly.cli import main
from owlassembly.kb import KnowledgeBase
from owlassembly.ontology.loader import parse_document
from owlassembly.terms import IRI
from owlassembly.vocab import DUL, SOMA

pytestmark = pytest.mark.usefixtures("horned")

RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
RDFS = "http://www.w3.org/2000/01/rdf-schema#"
OWL = "http://www.w3.org/2002/07/owl#"
#: the modules SOMA-ALL imports (with DUL); SOMA-HOME, SOMA-ELAN, SOMA-Allen and USD are not
CLOSURE = ["SOMA-ALL", "SOMA-ACT", "DUL", "SOMA-PROC", "SOMA-OBJ", "SOMA", "SOMA-STATE", "SOMA-AGENT",
           "SOMA-IO", "SOMA-SAY", "SOMA-NEEM", "SOMA-WF"]
MODULES = [*CLOSURE, "SOMA-HOME", "SOMA-ELAN", "SOMA-Allen"]


def test_soma_all_loads_the_whole_closure_with_counts_profile_and_unsupported(soma_dir, capsys):
    assert main(["load", "--format", "json", str(soma_dir / "SOMA-ALL.owl")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["files"] == [str(soma_dir / f"{m}.owl") for m in CLOSURE]
    assert set(data["syntaxes"].values()) == {"OWL functional syntax"}
    assert data["counts"] == {"files": 12, "triples": 7292, "classes": 582, "properties": 360, "individuals": 10}
    assert data["warnings"] == [] and data["unresolved_imports"] == []
    prof = data["profile"]
    assert prof["someValuesFrom"] == 205 and prof["allValuesFrom"] == 145 and prof["disjointWith"] == 85
    assert prof["propertyChainAxiom"] == 21 and prof["qualifiedCardinality"] == 49
    assert sorted(u.split(" ")[0] for u in data["unsupported"]) == ["hasKey", "hasSelf"]
    assert any("dul/DUL.owl#Parthood" in u for u in data["unsupported"])


def test_the_text_summary_names_the_files_and_counts(soma_dir, capsys):
    assert main(["load", str(soma_dir / "SOMA-ALL.owl")]) == 0
    out = capsys.readouterr().out
    assert "files (12):" in out and "syntaxes:      OWL functional syntax (12)" in out and "named classes: 582" in out and "unsupported constructs (2):" in out


# ---------------------------------------------------------------------------------- nothing lost
_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.S)
_RESTRICTION = re.compile(r"\b(?:Object|Data)(?:SomeValuesFrom|AllValuesFrom|HasValue|HasSelf|MinCardinality|"
                          r"MaxCardinality|ExactCardinality)\(")
_DECLARED = {"classes": "Class", "object_properties": "ObjectProperty", "data_properties": "DataProperty",
             "annotation_properties": "AnnotationProperty", "individuals": "NamedIndividual"}
_RDF_KIND = {"classes": "Class", "object_properties": "ObjectProperty", "data_properties": "DatatypeProperty",
             "annotation_properties": "AnnotationProperty", "individuals": "NamedIndividual"}


def text_counts(text: str) -> dict[str, int]:
    """The reference: counts read off the functional-syntax text (literals blanked, comments removed)."""
    t = _STRING.sub('""', text)
    t = re.sub(r"^#.*$", "", t, flags=re.M)
    out = {k: len(set(re.findall(r"Declaration\(" + kw + r"\(([^)\s]+)\)\)", t))) for k, kw in _DECLARED.items()}
    out["restrictions"] = len(_RESTRICTION.findall(t))
    out["annotation_assertions"] = len(re.findall(r"^AnnotationAssertion\(", t, re.M))
    out["annotated_axioms"] = len(re.findall(r"^(?!AnnotationAssertion)\w+\(Annotation\(", t, re.M))
    out["subclass_axioms"] = len(re.findall(r"^SubClassOf\(", t, re.M))
    return out


def store_counts(triples, annotation_properties: set[str]) -> dict[str, int]:
    """The same counts on the triples the loader produced (by the OWL 2 mapping to RDF)."""
    typed = collections.defaultdict(set)
    for s, p, o in triples:
        if p.value == RDF + "type" and type(o) is IRI:
            typed[o.value].add(s)
    out = {k: len({s for s in typed[OWL + kind] if type(s) is IRI}) for k, kind in _RDF_KIND.items()}
    out["restrictions"] = len(typed[OWL + "Restriction"])
    onts = typed[OWL + "Ontology"]
    out["annotation_assertions"] = sum(1 for s, p, _o in triples
                                       if p.value in annotation_properties and type(s) is IRI and s not in onts)
    out["annotated_axioms"] = len(typed[OWL + "Axiom"])
    out["subclass_axioms"] = sum(1 for s, p, _o in triples if p.value == RDFS + "subClassOf"
                                 and s not in typed[OWL + "Axiom"])
    return out


def test_nothing_is_lost_classes_properties_restrictions_annotations(soma_dir):
    docs = {m: parse_document(soma_dir / f"{m}.owl") for m in MODULES}
    aprops = {RDFS + "label", RDFS + "comment", RDFS + "seeAlso", RDFS + "isDefinedBy", OWL + "versionInfo",
              OWL + "deprecated"}
    for d in docs.values():
        aprops |= {s.value for s, p, o in d.triples
                   if p.value == RDF + "type" and o == IRI(OWL + "AnnotationProperty")}
    totals = collections.Counter()
    for m, doc in docs.items():
        expected = text_counts((soma_dir / f"{m}.owl").read_text(encoding="utf-8"))
        got = store_counts(doc.triples, aprops)
        # an axiom asserted twice with different annotations is one triple
        assert {k: v for k, v in got.items() if k != "subclass_axioms"} == \
               {k: v for k, v in expected.items() if k != "subclass_axioms"}, m
        assert got["subclass_axioms"] <= expected["subclass_axioms"], m
        totals.update(expected)
    assert totals["restrictions"] > 400 and totals["annotation_assertions"] > 2000 and totals["classes"] > 1000


def test_the_rdf_round_trip_keeps_every_axiom(soma_dir, horned):
    """py-horned-owl reads back the RDF/XML it wrote for DUL and SOMA.owl: the same axioms."""
    for m in ("DUL", "SOMA"):
        onto = horned.open_ontology_from_file(str(soma_dir / f"{m}.owl"), "ofn")
        again = horned.open_ontology_from_string(onto.save_to_string("rdf"), "rdf")
        assert set(map(str, onto.get_axioms())) == set(map(str, again.get_axioms())), m


def test_soma_vocabulary_is_there(soma_dir):
    kb = KnowledgeBase.from_files([soma_dir / "SOMA-ALL.owl"])
    tb = kb.tbox
    supers = {kb.text(x.id) for x in tb.supers(tb.expr(kb.iri(SOMA + "Assembling"))) if hasattr(x, "id")}
    assert {SOMA + "Constructing", SOMA + "PhysicalTask", DUL + "Task", DUL + "Concept"} <= supers
    assert kb.qname(kb.iri(DUL + "PhysicalObject")) == "dul:PhysicalObject"


# ---------------------------------------------------------------------------------- lint, explain
def test_lint_on_soma_finishes_with_the_one_real_finding(soma_dir, capsys):
    """DUL's Place ⊑ isLocationOf min 1 counts a property with a transitive sub-property (SOMA's
    containsObject): OWL 2 DL's restriction on non-simple properties. Nothing else is wrong."""
    assert main(["lint", "--format", "json", str(soma_dir / "SOMA-ALL.owl")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["counts"] == {"error": 0, "warning": 1, "total": 1}
    (f,) = data["findings"]
    assert f["code"] == "non-simple-cardinality" and f["name"] == "dul:isLocationOf"
    assert "soma:containsObject is transitive" in f["message"] and "dul:Place" in f["message"]


SCENE = """\
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
@prefix soma: <http://www.ease-crc.org/ont/SOMA.owl#> .
@prefix ex: <http://example.org/kitchen#> .

<http://example.org/kitchen> a owl:Ontology ; owl:imports <http://www.ease-crc.org/ont/SOMA-ALL.owl> .
ex:chassisShape a soma:BoxShape, owl:NamedIndividual ; soma:hasHeight "0.04"^^xsd:float .
"""


def test_explain_on_a_soma_individual(soma_dir, tmp_path, capsys):
    """SOMA: BoxShape ⊑ hasHeight exactly 1 float, hasLength exactly 1 float, hasWidth exactly 1 float."""
    scene = tmp_path / "kitchen.ttl"
    scene.write_text(SCENE)
    args = ["explain", str(scene), "--catalog", str(soma_dir / "catalog-v001.xml"),
            "--individual", "http://example.org/kitchen#chassisShape"]
    assert main([*args, "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["individual"] == "http://example.org/kitchen#chassisShape"
    open_ = {e["text"]: e for e in data["explanations"] if not e["satisfied"]}
    assert set(open_) == {"hasLength exactly 1 float", "hasWidth exactly 1 float"}
    for text, e in open_.items():
        assert e["specializable"]
        (stmt,) = e["statements"]
        assert stmt["kind"] == "specify" and stmt["count"] == 1
        assert stmt["property"] == SOMA + text.split()[0]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "chassisShape is not yet an instance of hasWidth exactly 1 float, because of:" in out
    assert "specify(chassisShape, hasWidth, float, 1)" in out
    assert "hasHeight" not in out
