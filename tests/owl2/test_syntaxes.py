"""Every standard OWL 2 syntax (issue 18): told from the content, loaded to the same triples, errors
that name the syntax tried with advice for it, Protégé catalogs beside an ontology, the closure
cache, and the bundled products in functional syntax and OWL/XML planned like their Turtle."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pyoxigraph as ox
import pytest
from owl2_support import convert

from owlassembly.assembly.actions import designators_text
from owlassembly.assembly.planning import plan
from owlassembly.cli import main
from owlassembly.errors import LoadError
from owlassembly.kb import KnowledgeBase
from owlassembly.models import product_path
from owlassembly.ontology import owl2
from owlassembly.ontology.loader import parse_document
from owlassembly.ontology.syntax import Syntax, detect
from owlassembly.terms import IRI, BNode

FUNCTIONAL = """\
Prefix(:=<http://example.org/s#>)
Prefix(owl:=<http://www.w3.org/2002/07/owl#>)
Prefix(rdfs:=<http://www.w3.org/2000/01/rdf-schema#>)
Prefix(xsd:=<http://www.w3.org/2001/XMLSchema#>)

Ontology(<http://example.org/s>
Annotation(rdfs:comment "a small ontology in every syntax")
Declaration(Class(:Part))
Declaration(Class(:Wheel))
Declaration(Class(:Affordance))
Declaration(ObjectProperty(:hasAffordance))
Declaration(DataProperty(:mass))
Declaration(AnnotationProperty(:note))
Declaration(NamedIndividual(:w1))
SubClassOf(:Wheel :Part)
SubClassOf(Annotation(rdfs:comment "axiom annotation") :Wheel ObjectSomeValuesFrom(:hasAffordance :Affordance))
SubClassOf(:Wheel ObjectExactCardinality(2 :hasAffordance :Affordance))
SubClassOf(:Part DataSomeValuesFrom(:mass xsd:double))
DisjointClasses(:Part :Affordance)
ObjectPropertyDomain(:hasAffordance :Part)
ClassAssertion(:Wheel :w1)
DataPropertyAssertion(:mass :w1 "0.25"^^xsd:double)
AnnotationAssertion(rdfs:label :Wheel "wheel"@en)
AnnotationAssertion(:note :Wheel "round")
)
"""


def _ground(triples) -> set:
    """The triples without blank nodes (their labels differ between parsers)."""
    return {t for t in triples if not any(type(x) is BNode for x in t)}


@pytest.fixture(scope="module")
def documents(horned, tmp_path_factory):
    """The ontology above in all six syntaxes, each under a misleading name (``.owl`` or ``.txt``)."""
    d = tmp_path_factory.mktemp("syntaxes")
    rdfxml = horned.open_ontology_from_string(FUNCTIONAL, "ofn").save_to_string("rdf")
    graph = list(ox.parse(rdfxml.encode(), format=ox.RdfFormat.RDF_XML))
    texts = {
        Syntax.FUNCTIONAL: FUNCTIONAL,
        Syntax.OWL_XML: convert(horned, rdfxml, "owx"),
        Syntax.MANCHESTER: convert(horned, rdfxml, "omn"),
        Syntax.RDF_XML: rdfxml,
        Syntax.TURTLE: ox.serialize(graph, format=ox.RdfFormat.TURTLE,
                                    prefixes={"s": "http://example.org/s#"}).decode(),
        Syntax.NTRIPLES: ox.serialize(graph, format=ox.RdfFormat.N_TRIPLES).decode(),
    }
    out = {}
    for i, (syntax, text) in enumerate(texts.items()):
        p = d / f"doc{i}.{'owl' if i % 2 else 'txt'}"
        p.write_text(text, encoding="utf-8")
        out[syntax] = p
    return out


@pytest.mark.parametrize("syntax", list(Syntax), ids=lambda s: s.name)
def test_the_syntax_is_told_from_the_content(documents, syntax):
    data = documents[syntax].read_bytes()
    assert detect(data, str(documents[syntax])) == (syntax, True)
    doc = parse_document(documents[syntax])
    assert doc.syntax == syntax.title
    assert doc.parser == ("py-horned-owl" if syntax.horned else "pyoxigraph")


def test_all_six_syntaxes_load_the_same_triples(documents):
    reference = parse_document(documents[Syntax.RDF_XML])
    ground = _ground(reference.triples)
    assert len(ground) >= 16 and len(reference.triples) > 30
    for syntax, path in documents.items():
        doc = parse_document(path)
        assert doc.ontology_iris == ["http://example.org/s"], syntax
        got = _ground(doc.triples)
        if syntax is Syntax.MANCHESTER:
            # Manchester syntax has no declarations of its own: what is used is declared
            assert got >= ground, (syntax, ground - got)
        else:
            assert got == ground, (syntax, ground - got, got - ground)
            assert len(doc.triples) == len(reference.triples), syntax


def test_functional_syntax_restrictions_and_annotations_reach_the_store(documents):
    kb = KnowledgeBase.from_files([documents[Syntax.FUNCTIONAL]])
    tb = kb.tbox
    assert tb.profile["someValuesFrom"] == 2 and tb.profile["qualifiedCardinality"] == 1
    assert kb.summary().individuals == 1
    wheel = kb.iri("http://example.org/s#Wheel")
    part = kb.iri("http://example.org/s#Part")
    assert part in {s.id for s in tb.supers(tb.expr(wheel)) if hasattr(s, "id")}
    labels = {kb.text(o) for _s, _p, o in kb.store.match(wheel, None, None) if kb.literal(o) is not None}
    assert {'"wheel"@en', '"round"'} <= labels
    # the annotated axiom is reified as an owl:Axiom
    axiom = kb.terms.find_iri("http://www.w3.org/2002/07/owl#Axiom")
    assert axiom is not None and len(list(kb.store.match(None, kb.RDF_TYPE, axiom))) == 1


@pytest.mark.parametrize("head, syntax", [
    (b"\xef\xbb\xbfPrefix(:=<http://e/>)\nOntology()", Syntax.FUNCTIONAL),
    (b"# a comment\n\nOntology(<http://e/o>)\n", Syntax.FUNCTIONAL),
    (b"Prefix: : <http://e/>\nOntology: <http://e/o>\n", Syntax.MANCHESTER),
    (b"Ontology: <http://e/o>\nClass: A\n", Syntax.MANCHESTER),
    (b'<?xml version="1.0"?>\n<Ontology xmlns="http://www.w3.org/2002/07/owl#" ontologyIRI="http://e/o"/>',
     Syntax.OWL_XML),
    (b'<?xml version="1.0"?>\n<!-- c -->\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"/>',
     Syntax.RDF_XML),
    (b'<owl:Ontology xmlns:owl="http://www.w3.org/2002/07/owl#" '
     b'xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" rdf:about="http://e/o"/>', Syntax.RDF_XML),
    (b"@prefix ex: <http://e/> .\nex:a ex:b ex:c .\n", Syntax.TURTLE),
    (b"PREFIX ex: <http://e/>\nex:a ex:b ex:c .\n", Syntax.TURTLE),
    (b"<http://e/a> <http://e/b> [ <http://e/c> 1 ] .\n", Syntax.TURTLE),
    (b"<http://e/a> <http://e/b> <http://e/c> .\n<http://e/a> <http://e/b> \"x\"@en .\n", Syntax.NTRIPLES),
], ids=["functional-bom", "functional-comment", "manchester", "manchester-no-prefix", "owl-xml", "rdf-xml",
        "rdf-xml-node-root", "turtle", "turtle-sparql-prefix", "turtle-iri-first", "n-triples"])
def test_detection_examples(head, syntax):
    assert detect(head, "x.owl") == (syntax, True)


def test_content_that_looks_like_no_syntax_is_tried_by_its_name():
    assert detect(b"", "x.ttl") == (Syntax.TURTLE, False)
    assert detect(b"\x00\x01", "x.owl") == (Syntax.RDF_XML, False)
    assert detect(b"\x00\x01", "x.ofn") == (Syntax.FUNCTIONAL, False)


# ---------------------------------------------------------------------------------- errors
def _err(tmp_path, name: str, text: str) -> LoadError:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    with pytest.raises(LoadError) as e:
        parse_document(p)
    return e.value


def test_the_issue_report_functional_syntax_in_an_owl_file_is_read(tmp_path, horned):
    """`SOMA-ALL.owl:1:6: malformed RDF/XML` was the answer: the file is functional syntax."""
    p = tmp_path / "x.owl"
    p.write_text('Prefix(:=<http://e/>)\nOntology(<http://e/o>\nDeclaration(Class(:A))\n)\n')
    doc = parse_document(p)
    assert doc.syntax == "OWL functional syntax" and doc.ontology_iris == ["http://e/o"]


def test_a_functional_syntax_error_names_syntax_line_column_and_advice(tmp_path, horned):
    e = _err(tmp_path, "bad.owl", "Prefix(:=<http://e/>)\nOntology(<http://e/o>\nDeclaration(Klass(:A))\n)\n")
    assert (e.line, e.column) == (3, 13)
    assert "malformed OWL functional syntax: expected entity" in str(e)
    assert "parentheses" in e.hint and "RDF/XML" not in str(e)


def test_a_missing_parenthesis_in_functional_syntax(tmp_path, horned):
    e = _err(tmp_path, "bad.ofn", "Prefix(:=<http://e/>)\nOntology(<http://e/o>\nSubClassOf(:A :B\n)\n")
    assert (e.line, e.column) == (4, 2) and "OWL functional syntax" in str(e)


def test_an_owl_xml_error_names_the_syntax_and_position(tmp_path, horned):
    e = _err(tmp_path, "bad.owl", '<?xml version="1.0"?>\n<Ontology xmlns="http://www.w3.org/2002/07/owl#" '
             'ontologyIRI="http://e/o">\n<Declaration><Clas IRI="http://e/A"/></Declaration>\n</Ontology>\n')
    assert "malformed OWL/XML" in str(e) and "Clas" in str(e)
    assert e.line == 3 and "OWL/XML schema" in e.hint


def test_malformed_xml_in_owl_xml_is_reported_as_owl_xml(tmp_path, horned):
    e = _err(tmp_path, "bad.owx", '<?xml version="1.0"?>\n<Ontology xmlns="http://www.w3.org/2002/07/owl#">\n'
             "<Declaration>\n</Ontology>\n")
    assert "malformed OWL/XML: mismatched tag" in str(e) and e.line == 4


def test_a_manchester_error_names_the_syntax_and_what_was_expected(tmp_path, horned):
    e = _err(tmp_path, "bad.omn", "Prefix: : <http://e/>\nOntology: <http://e/o>\nClass: :A\n  SubClassOf: :B and\n")
    assert (e.line, e.column) == (4, 21)
    assert "malformed Manchester syntax: expected primary" in str(e)
    assert "SubClassOf:" in e.hint


def test_turtle_error_still_names_turtle(tmp_path):
    e = _err(tmp_path, "bad.owl", "@prefix ex: <http://e/> .\nex:a ex:b .\n")
    assert "malformed turtle" in str(e) and e.line == 2


def test_unrecognisable_content_says_what_was_tried_and_what_is_supported(tmp_path):
    p = tmp_path / "junk.owl"
    p.write_bytes(b"\x00\x01\x02 not an ontology")
    with pytest.raises(LoadError) as e:
        parse_document(p)
    assert "malformed RDF/XML" in str(e.value) and "looks like no OWL 2 syntax" in str(e.value)
    assert "Manchester syntax" in str(e.value)


def test_without_the_extra_the_error_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyhornedowl", None)   # import fails
    e = _err(tmp_path, "x.owl", "Prefix(:=<http://e/>)\nOntology(<http://e/o>)\n")
    assert "OWL functional syntax" in str(e) and "owlassembly[owl2]" in e.hint


def test_cli_load_error_is_exit_1_without_traceback(tmp_path, capsys, horned):
    p = tmp_path / "bad.owl"
    p.write_text("Ontology(<http://e/o>\nSubClassOf(\n")
    assert main(["load", str(p)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: ") and f"{p}:" in err and "OWL functional syntax" in err
    assert "Traceback" not in err


def test_the_service_policy_does_not_quote_content(tmp_path, horned):
    from owlassembly.ontology.files import FilePolicy

    p = tmp_path / "bad.owx"
    p.write_text('<?xml version="1.0"?>\n<Ontology xmlns="http://www.w3.org/2002/07/owl#">\n'
                 '<Declaration><SecretName IRI="http://e/A"/></Declaration>\n</Ontology>\n')
    with pytest.raises(LoadError) as e:
        parse_document(p, policy=FilePolicy.inside([tmp_path]))
    assert "SecretName" not in str(e.value) and e.value.line == 3


def test_prescan_refuses_before_parsing(tmp_path, monkeypatch, horned):
    """Nesting and sizes are checked on the bytes: the parser is never called."""
    monkeypatch.setattr(owl2, "to_rdfxml", lambda *a, **k: pytest.fail("parsed"))
    deep = "ObjectComplementOf(" * 300 + ":B" + ")" * 300
    e = _err(tmp_path, "deep.owl", f"Prefix(:=<http://e/>)\nOntology(<http://e/o>\nSubClassOf(:A {deep})\n)\n")
    assert "nest deeper than 256" in str(e) and e.line == 3
    chain = ":p some " * 300 + ":A"
    e = _err(tmp_path, "chain.omn", f"Prefix: : <http://e/>\nOntology: <http://e/o>\nClass: :B\n SubClassOf: {chain}\n")
    assert "nest deeper than 256" in str(e) and e.line == 4


def test_long_flat_expressions_are_not_refused(tmp_path, horned):
    """Conjunctions and lists are flat: 2,000 members pass the nesting pre-scan."""
    members = " and ".join(f"(:p some :C{i})" for i in range(2000))
    p = tmp_path / "wide.omn"
    p.write_text(f"Prefix: : <http://e/>\nOntology: <http://e/o>\nObjectProperty: :p\nClass: :B\n SubClassOf: {members}\n")
    doc = parse_document(p)
    assert len(doc.triples) > 2000 * 3


# ---------------------------------------------------------------------------------- catalogs
CATALOG = """<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<catalog prefer="public" xmlns="urn:oasis:names:tc:entity:xmlns:xml:catalog">
    <uri id="User Edited Redirect" name="http://example.org/lib" uri="{target}"/>
</catalog>
"""


def _two_files(d, horned, target="lib.owl"):
    (d / "main.owl").write_text("Prefix(:=<http://example.org/main#>)\nOntology(<http://example.org/main>\n"
                                "Import(<http://example.org/lib>)\nDeclaration(Class(:M))\n)\n")
    (d / target).write_text("Prefix(:=<http://example.org/lib#>)\nOntology(<http://example.org/lib>\n"
                            "Declaration(Class(:L))\n)\n")


def test_a_protege_catalog_beside_the_ontology_resolves_its_imports(tmp_path, horned):
    (tmp_path / "sub").mkdir()
    _two_files(tmp_path, horned, "sub/lib-file.owl")
    (tmp_path / "catalog-v001.xml").write_text(CATALOG.format(target="sub/lib-file.owl"))
    kb = KnowledgeBase.from_files([tmp_path / "main.owl"], strict=True)
    assert kb.ontologies["http://example.org/lib"] == str(tmp_path / "sub" / "lib-file.owl")


def test_without_the_catalog_the_import_is_unresolved(tmp_path, horned):
    _two_files(tmp_path, horned)
    kb = KnowledgeBase.from_files([tmp_path / "main.owl"])
    assert kb.reports[0].unresolved_imports == [("http://example.org/lib", str(tmp_path / "main.owl"))]
    with pytest.raises(LoadError, match=r"catalog-v001\.xml beside the importing file"):
        KnowledgeBase.from_files([tmp_path / "main.owl"], strict=True)


def test_an_explicit_catalog_wins_over_the_one_beside_the_file(tmp_path, horned):
    _two_files(tmp_path, horned)
    (tmp_path / "other.owl").write_text((tmp_path / "lib.owl").read_text())
    (tmp_path / "catalog-v001.xml").write_text(CATALOG.format(target="lib.owl"))
    kb = KnowledgeBase.from_files([tmp_path / "main.owl"], catalog={"http://example.org/lib": str(tmp_path / "other.owl")})
    assert kb.ontologies["http://example.org/lib"] == str(tmp_path / "other.owl")


def test_a_catalog_beside_the_file_is_read_within_the_service_policy(tmp_path, horned):
    from owlassembly.ontology.files import FilePolicy

    inside, outside = tmp_path / "in", tmp_path / "out"
    inside.mkdir()
    outside.mkdir()
    _two_files(inside, horned)
    (outside / "lib.owl").write_text((inside / "lib.owl").read_text())
    (inside / "catalog-v001.xml").write_text(CATALOG.format(target=str(outside / "lib.owl")))
    with pytest.raises(LoadError, match="outside the data roots"):
        KnowledgeBase.from_files([inside / "main.owl"], policy=FilePolicy.inside([inside]))


# ---------------------------------------------------------------------------------- closure cache
@pytest.mark.slow
def test_the_closure_cache_serves_functional_syntax_and_sees_catalog_changes(tmp_path, monkeypatch, soma_dir, horned):
    monkeypatch.setenv("OWLASSEMBLY_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("OWLASSEMBLY_CACHE", raising=False)
    work = tmp_path / "soma"
    work.mkdir()
    for f in soma_dir.iterdir():
        (work / f.name).write_bytes(f.read_bytes())
    first = KnowledgeBase.from_files([work / "SOMA-ALL.owl"])
    calls = []
    real = owl2.to_rdfxml
    monkeypatch.setattr(owl2, "to_rdfxml", lambda *a, **k: calls.append(a[1]) or real(*a, **k))
    second = KnowledgeBase.from_files([work / "SOMA-ALL.owl"])
    assert calls == []       # a hit: nothing parsed
    assert len(second.store) == len(first.store) and second.summary() == first.summary()
    # the catalog beside the files now maps DUL elsewhere: a miss, and the new file is read
    (work / "DUL2.owl").write_bytes((work / "DUL.owl").read_bytes())
    cat = (work / "catalog-v001.xml").read_text().replace('uri="DUL.owl"', 'uri="DUL2.owl"')
    (work / "catalog-v001.xml").write_text(cat)
    third = KnowledgeBase.from_files([work / "SOMA-ALL.owl"])
    assert str(work / "DUL2.owl") in calls
    assert third.ontologies["http://www.ease-crc.org/ont/DUL.owl"] == str(work / "DUL2.owl")
    # an edited file: a miss
    calls.clear()
    (work / "SOMA-NEEM.owl").write_text((work / "SOMA-NEEM.owl").read_text().replace(
        "Declaration(", "Declaration(Class(SOMA:NewClass))\nDeclaration(", 1))
    fourth = KnowledgeBase.from_files([work / "SOMA-ALL.owl"])
    assert str(work / "SOMA-NEEM.owl") in calls
    assert fourth.summary().classes == first.summary().classes + 1


# ---------------------------------------------------------------------------------- products
def _plan(capsys, path) -> dict:
    assert main(["plan", "--format", "json", str(path)]) == 0
    data = json.loads(capsys.readouterr().out)
    for k in ("timing",):
        data.pop(k, None)
    return data




@pytest.mark.parametrize("product", [pytest.param("plane", marks=pytest.mark.slow), "car"])
def test_a_product_in_functional_syntax_and_owl_xml_plans_like_its_turtle(product, tmp_path, capsys, horned):
    ttl = product_path(product)
    graph = list(ox.parse(Path(ttl).read_bytes(), format=ox.RdfFormat.TURTLE, base_iri="file://" + ttl))
    rdfxml = ox.serialize(graph, format=ox.RdfFormat.RDF_XML)
    reference = _plan(capsys, ttl)
    assert reference["complete"] and reference["validation"]["valid"]
    converted = {}
    for ser in ("ofn", "owx"):
        path = tmp_path / f"{product}.owl"      # the same name for both: the content tells the syntax
        path.write_text(convert(horned, rdfxml, ser), encoding="utf-8")
        assert parse_document(path).syntax == ("OWL functional syntax" if ser == "ofn" else "OWL/XML")
        converted[ser] = _plan(capsys, path)
    # the two OWL syntaxes and the Turtle give the very same plan: the same steps (items,
    # assertions, retractions), the same action designators in the same order, the same verdict.
    # py-horned-owl writes the axioms sorted, not in the Turtle's order; the store's order is the
    # loader's own (ontology/order.py), whatever the order of the triples
    assert converted["ofn"] == reference
    assert converted["owx"] == reference
    assert len(reference["steps"]) == {"plane": 75, "car": 24}[product]
    # ... and so does a Turtle holding the same triples in the order py-horned-owl gives them
    doc = parse_document(tmp_path / f"{product}.owl")
    same_order = tmp_path / f"{product}-same-order.nt"
    same_order.write_bytes(ox.serialize([ox.Triple(*(_ox(t) for t in tr)) for tr in doc.triples],
                                        format=ox.RdfFormat.N_TRIPLES))
    assert _plan(capsys, same_order) == reference


def _ox(t):
    if type(t) is IRI:
        return ox.NamedNode(t.value)
    if type(t) is BNode:
        return ox.BlankNode(t.label.replace(".", "_"))
    return ox.Literal(t.lexical, language=t.language) if t.language else ox.Literal(t.lexical, datatype=ox.NamedNode(t.datatype))


@pytest.mark.slow  # in `make test-slow` (CI runs both parts)
def test_the_knowrob_plane_world_in_functional_syntax_plans_exactly_like_its_rdf_xml(knowrob_dir, tmp_path, horned,
                                                                                     monkeypatch):
    """All 28 files of the KnowRob plane world (paper §7) written in functional syntax by
    py-horned-owl (which drops a few non-OWL triples and sorts the axioms): the same 41 steps,
    assertions and action designators as from KnowRob's RDF/XML."""
    monkeypatch.setenv("OWLASSEMBLY_CACHE", "0")
    top = "knowrob_assembly/owl/battat_airplane_test.owl"

    def signature(root: Path) -> tuple:
        kb = KnowledgeBase.from_files([root / top], [str(root)])
        p = plan(kb, "http://knowrob.org/kb/battat_toys.owl#BattatPlaneBody")
        steps = [(s.item, [tuple(kb.text(x) for x in t) for t in s.asserted],
                  [tuple(kb.text(x) for x in t) for t in s.retracted]) for s in p.steps]
        return p.status.value, steps, designators_text(p), kb

    *reference, kb = signature(knowrob_dir)
    assert reference[0] == "complete" and len(reference[1]) == 41
    for f in kb.reports[0].files:
        doc = parse_document(f)     # some KnowRob DTDs are beyond py-horned-owl's RDF/XML reader
        rdfxml = ox.serialize([ox.Triple(*(_ox(x) for x in t)) for t in doc.triples], format=ox.RdfFormat.RDF_XML)
        out = tmp_path / Path(f).resolve().relative_to(knowrob_dir.resolve())
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(convert(horned, rdfxml, "ofn"), encoding="utf-8")
    *got, kb2 = signature(tmp_path)
    assert set(kb2.reports[0].syntaxes.values()) == {"OWL functional syntax"}
    assert got == reference
