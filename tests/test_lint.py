"""TBox lint: each check on a small hand-made ontology, a clean ontology, the KnowRob airplane
closure (regression findings) and the ``owlassembly lint`` command."""

from __future__ import annotations

import json

import pytest

from owlassembly.cli import main
from owlassembly.ontology.lint import Finding, datatype_fits, lint

EX = "http://example.org/t#"
XSD = "http://www.w3.org/2001/XMLSchema#"
KA = "http://knowrob.org/kb/knowrob_assembly.owl#"
KR = "http://knowrob.org/kb/knowrob.owl#"
BT = "http://knowrob.org/kb/battat_toys.owl#"
AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"

CLEAN = """
ex:Part a owl:Class .
ex:Affordance a owl:Class ; owl:disjointWith ex:Connection .
ex:Connection a owl:Class .
ex:Hole a owl:Class ; rdfs:subClassOf ex:Affordance .
ex:Bolt a owl:Class ; rdfs:subClassOf ex:Part ,
    [ a owl:Restriction ; owl:onProperty ex:hasAffordance ; owl:someValuesFrom ex:Hole ] ,
    [ a owl:Restriction ; owl:onProperty ex:hasAffordance ; owl:cardinality "1"^^xsd:nonNegativeInteger ] ,
    [ a owl:Restriction ; owl:onProperty ex:color ; owl:hasValue "red" ] .
ex:Screw a owl:Class ; rdfs:subClassOf ex:Bolt .
ex:hasAffordance a owl:ObjectProperty ; rdfs:range ex:Affordance .
ex:color a owl:DatatypeProperty ; rdfs:range xsd:string .
ex:size a owl:DatatypeProperty ; rdfs:range xsd:int .
ex:within a owl:ObjectProperty , owl:TransitiveProperty .
ex:b1 a ex:Bolt ; ex:color "blue" ; ex:size "3"^^xsd:integer ; ex:hasAffordance ex:h1 .
ex:h1 a ex:Hole .
"""


def codes(findings):
    return [(f.code, f.subject.rsplit("#", 1)[-1]) for f in findings]


def test_clean_ontology_has_no_findings(small_kb):
    assert lint(small_kb(CLEAN)) == []


def test_disjoint_superclasses(small_kb):
    kb = small_kb("""
    ex:A a owl:Class . ex:B a owl:Class . ex:C a owl:Class .
    [] a owl:AllDisjointClasses ; owl:members ( ex:A ex:B ex:C ) .
    ex:A1 rdfs:subClassOf ex:A .
    ex:Bad rdfs:subClassOf ex:A1 , ex:B .
    ex:WorseChild rdfs:subClassOf ex:Bad .
    ex:Fine rdfs:subClassOf ex:A1 .
    """)
    fs = lint(kb)
    assert codes(fs) == [("disjoint-superclasses", "Bad")]  # the sub-class inherits it, not reported again
    f = fs[0]
    assert f.severity == "error" and f.subject == EX + "Bad"
    assert "ex:A" in f.message and "ex:B" in f.message and "disjoint" in f.message and "ex:A1" in f.message
    assert f.hint


def test_disjoint_superclasses_new_conflict_in_subclass_is_reported(small_kb):
    kb = small_kb("""
    ex:A owl:disjointWith ex:B . ex:A a owl:Class . ex:B a owl:Class . ex:C owl:disjointWith ex:D .
    ex:Bad rdfs:subClassOf ex:A , ex:B .
    ex:Worse rdfs:subClassOf ex:Bad , ex:C , ex:D .
    """)
    assert codes(lint(kb)) == [("disjoint-superclasses", "Bad"), ("disjoint-superclasses", "Worse")]


def test_filler_kind(small_kb):
    kb = small_kb("""
    ex:Affordance a owl:Class ; owl:disjointWith ex:Connection .
    ex:Connection a owl:Class .
    ex:SlideIn rdfs:subClassOf ex:Connection ,
        [ a owl:Restriction ; owl:onProperty ex:needsAffordance ; owl:allValuesFrom ex:SlideIn ] .
    ex:SlideIn1 rdfs:subClassOf ex:SlideIn .
    ex:Other rdfs:subClassOf ex:Connection ,
        [ a owl:Restriction ; owl:onProperty ex:needsAffordance ; owl:someValuesFrom ex:Unrelated ] .
    ex:Unrelated a owl:Class .
    ex:needsAffordance a owl:ObjectProperty ; rdfs:subPropertyOf ex:usesAffordance .
    ex:usesAffordance a owl:ObjectProperty ; rdfs:range ex:Affordance .
    """)
    fs = lint(kb)
    assert codes(fs) == [("filler-kind", "SlideIn")]  # the range comes from the super-property
    assert "ex:needsAffordance only ex:SlideIn" in fs[0].message and "ex:Affordance" in fs[0].message
    assert fs[0].severity == "error"


@pytest.mark.parametrize("body, reason", [
    ("ex:p a owl:ObjectProperty , owl:DatatypeProperty .", "declared as an object property and as a datatype"),
    ("ex:p a owl:ObjectProperty . ex:x ex:p \"lit\" .", "literal values"),
    ("ex:p a owl:DatatypeProperty . ex:C rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; "
     "owl:hasValue ex:i ] .", "individuals or classes"),
    ("ex:p a owl:DatatypeProperty , owl:AnnotationProperty .", "annotation property"),
])
def test_property_kind(small_kb, body, reason):
    fs = lint(small_kb(body))
    assert codes(fs) == [("property-kind", "p")]
    assert reason in fs[0].message and fs[0].severity == "error"


def test_property_kind_undeclared_mixed_use_is_a_warning(small_kb):
    fs = lint(small_kb('ex:x ex:p "lit" . ex:y ex:p ex:z .'))
    assert codes(fs) == [("property-kind", "p")] and fs[0].severity == "warning"


def test_datatype_range_hasvalue_and_abox(small_kb):
    kb = small_kb("""
    ex:cad a owl:DatatypeProperty ; rdfs:subPropertyOf ex:model .
    ex:model a owl:DatatypeProperty ; rdfs:range xsd:string .
    ex:Bolt rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:cad ;
                              owl:hasValue "package://m/Bolt.stl"^^xsd:anyURI ] .
    ex:b1 ex:cad "package://m/b1.stl"^^xsd:anyURI .
    ex:b2 ex:cad "fine" .
    ex:n a owl:DatatypeProperty ; rdfs:range xsd:byte .
    ex:b1 ex:n "300"^^xsd:integer .
    ex:b2 ex:n "12"^^xsd:integer .
    """)
    fs = lint(kb)
    assert codes(fs) == [("datatype-range", "cad"), ("datatype-range", "n")]
    cad = fs[0]
    assert "xsd:anyURI" in cad.message and "xsd:string" in cad.message
    assert "ex:Bolt" in cad.message and "ex:b1" in cad.message and "ex:b2" not in cad.message
    assert "ex:b1" in fs[1].message and "ex:b2" not in fs[1].message


def test_datatype_fits():
    assert datatype_fits(XSD + "token", None, XSD + "string")
    assert not datatype_fits(XSD + "anyURI", None, XSD + "string")
    assert datatype_fits(XSD + "integer", None, XSD + "int", "5")
    assert not datatype_fits(XSD + "integer", None, XSD + "float", "5")
    assert datatype_fits(XSD + "anyURI", None, "http://www.w3.org/2000/01/rdf-schema#Literal")
    assert not datatype_fits(XSD + "string", "en", XSD + "string")


def test_non_simple_cardinality(small_kb):
    kb = small_kb("""
    ex:hasPart a owl:ObjectProperty ; owl:propertyChainAxiom ( ex:usesConnection ex:linksPart ) .
    ex:partOf a owl:ObjectProperty , owl:TransitiveProperty ; rdfs:subPropertyOf ex:related .
    ex:related a owl:ObjectProperty .
    ex:simple a owl:ObjectProperty .
    ex:Asm rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:hasPart ;
                             owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:Wheel ] .
    ex:Asm2 rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:related ; owl:maxCardinality "2"^^xsd:nonNegativeInteger ] .
    ex:Asm3 rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:simple ; owl:cardinality "2"^^xsd:nonNegativeInteger ] .
    """)
    fs = lint(kb)
    assert codes(fs) == [("non-simple-cardinality", "hasPart"), ("non-simple-cardinality", "related")]
    assert all(f.severity == "warning" for f in fs)
    assert "ex:hasPart exactly 1 ex:Wheel" in fs[0].message and "chain" in fs[0].message
    assert "still evaluates" in fs[0].message
    assert "ex:partOf" in fs[1].message and "transitive" in fs[1].message


def test_findings_are_sorted_and_frozen(small_kb):
    kb = small_kb("""
    ex:p a owl:ObjectProperty , owl:DatatypeProperty .
    ex:A owl:disjointWith ex:B . ex:Z rdfs:subClassOf ex:A , ex:B . ex:Y rdfs:subClassOf ex:A , ex:B .
    """)
    fs = lint(kb)
    assert [(f.code, f.subject) for f in fs] == sorted((f.code, f.subject) for f in fs)
    assert codes(fs) == [("disjoint-superclasses", "Y"), ("disjoint-superclasses", "Z"), ("property-kind", "p")]
    with pytest.raises(AttributeError):
        fs[0].code = "x"  # type: ignore[misc]
    assert isinstance(fs[0], Finding)


# ------------------------------------------------------------------------------ KnowRob airplane
@pytest.fixture(scope="module")
def airplane_findings(airplane_kb):
    return lint(airplane_kb)


def test_airplane_regressions(airplane_findings):
    got = {(f.code, f.subject) for f in airplane_findings}
    for code, subject in [("disjoint-superclasses", BT + "PlaneRearWingSlideInUnderBodyM"),
                          ("filler-kind", BT + "BoltSlideInHolder"),
                          ("property-kind", KR + "mainColorOfObject"),
                          ("datatype-range", KR + "pathToCadModel"),
                          ("non-simple-cardinality", KA + "hasPart")]:
        assert (code, subject) in got, (code, subject)
    by = {(f.code, f.subject): f for f in airplane_findings}
    d = by[("disjoint-superclasses", BT + "PlaneRearWingSlideInUnderBodyM")]
    assert "SideGraspAffordance" in d.message and "AssemblyAffordance" in d.message
    assert "GraspingAffordance" in d.message
    fk = by[("filler-kind", BT + "BoltSlideInHolder")]
    assert "needsAffordance only" in fk.message and "Affordance" in fk.message
    # inherited by BoltSlideInHolder1..: reported once, where it is stated
    assert not any(f.code == "filler-kind" and f.subject.startswith(BT + "BoltSlideInHolder") and
                   f.subject != BT + "BoltSlideInHolder" for f in airplane_findings)
    assert "xsd:anyURI" in by[("datatype-range", KR + "pathToCadModel")].message
    assert by[("non-simple-cardinality", KA + "hasPart")].severity == "warning"
    assert by[("property-kind", KR + "mainColorOfObject")].severity == "error"


def test_airplane_deterministic(airplane_kb, airplane_findings):
    assert lint(airplane_kb) == airplane_findings


# ------------------------------------------------------------------------------ command line
def test_cli_text_and_exit_codes(tmp_path, write_ttl, capsys):
    clean = write_ttl(tmp_path / "clean.ttl", CLEAN)
    assert main(["lint", str(clean)]) == 0
    assert capsys.readouterr().out.strip().endswith("0 findings: 0 errors, 0 warnings")
    warn = write_ttl(tmp_path / "warn.ttl", """
    ex:hasPart owl:propertyChainAxiom ( ex:a ex:b ) .
    ex:C rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:hasPart ; owl:minCardinality "1"^^xsd:nonNegativeInteger ] .
    """)
    assert main(["lint", str(warn)]) == 0  # warnings only
    assert f"warning non-simple-cardinality {EX}hasPart: " in capsys.readouterr().out
    bad = write_ttl(tmp_path / "bad.ttl", "ex:A owl:disjointWith ex:B . ex:Z rdfs:subClassOf ex:A , ex:B .\n")
    assert main(["lint", str(bad)]) == 3
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith(f"error disjoint-superclasses {EX}Z: ") and "(hint: " in out[0]
    assert out[-1] == "1 finding: 1 error, 0 warnings"
    assert main(["lint", str(tmp_path / "missing.ttl")]) == 1


def test_cli_json(tmp_path, write_ttl, capsys):
    bad = write_ttl(tmp_path / "bad.ttl", "ex:p a owl:ObjectProperty , owl:DatatypeProperty .\n")
    assert main(["lint", str(bad), "--format", "json"]) == 3
    data = json.loads(capsys.readouterr().out)
    assert data["counts"] == {"error": 1, "warning": 0, "total": 1}
    f = data["findings"][0]
    assert f["code"] == "property-kind" and f["subject"] == EX + "p" and f["severity"] == "error"
    assert f["message"] and f["hint"]


@pytest.mark.slow
def test_cli_airplane(knowrob_dir, capsys):
    rc = main(["lint", str(knowrob_dir / AIRPLANE), "--package-path", str(knowrob_dir)])
    assert rc == 3
    out = capsys.readouterr().out
    assert "error disjoint-superclasses " in out and "PlaneRearWingSlideInUnderBodyM: " in out
