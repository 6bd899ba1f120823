"""Loading: bad input gives a LoadError naming file/line/column and leaves the KB unchanged;
imports (package roots, catalogs, cycles, unresolved); the real KnowRob closures."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from owlassembly.errors import ImportResolutionError, LoadError
from owlassembly.kb import KnowledgeBase
from owlassembly.ontology import loader as loader_mod
from owlassembly.ontology.loader import Resolver, parse_document
from owlassembly.terms import IRI, BNode, Literal

EX = "http://example.org/t#"
AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"
TOYCAR = "knowrob_assembly/owl/assembly_test.owl"
PLANNING = "knowrob_planning/owl/planning_test.owl"

RDFXML_HEAD = """<?xml version="1.0"?>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
         xmlns:owl="http://www.w3.org/2002/07/owl#"
         xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">
"""


def ontology_ttl(iri: str, *imports: str, extra: str = "") -> str:
    imps = "".join(f" ; owl:imports <{i}>" for i in imports)
    return f"<{iri}> a owl:Ontology{imps} .\n<{iri}#C> a owl:Class .\n{extra}"


@pytest.fixture
def base_kb(tmp_path: Path, write_ttl) -> KnowledgeBase:
    """A KB that already holds data (including a blank node), to check failed loads change nothing."""
    path = write_ttl(tmp_path / "base.ttl", """
        ex:A a owl:Class .
        ex:B a owl:Class ; rdfs:subClassOf ex:A , [ a owl:Restriction ; owl:onProperty ex:p ;
                                                   owl:someValuesFrom ex:A ] .
        ex:b1 a ex:B ; rdfs:label "b one"@en .
        """)
    return KnowledgeBase.from_files([path])


def state(kb: KnowledgeBase):
    return (len(kb.store), len(kb.terms), list(kb.store.match()), [kb.terms.term(i) for i in range(len(kb.terms))],
            dict(kb.ontologies), len(kb.reports))


def assert_fails_cleanly(kb: KnowledgeBase, files, *, names: Path, line: int | None = None,
                         column: int | None = None, exc=LoadError, **kwargs) -> LoadError:
    before = state(kb)
    with pytest.raises(exc) as info:
        kb.load([str(f) for f in files], **kwargs)
    err = info.value
    assert str(names) in str(err), str(err)
    assert err.file == str(names)
    if line is not None:
        assert err.line == line, str(err)
        assert f"{names}:{line}" in str(err)
    if column is not None:
        assert err.column == column, str(err)
        assert f"{names}:{line}:{column}" in str(err)
    assert state(kb) == before
    return err


# ---------------------------------------------------------------------------------- bad input
def test_malformed_xml_names_file_line_and_column(base_kb, tmp_path):
    bad = tmp_path / "bad.owl"
    bad.write_text(RDFXML_HEAD + '  <owl:Class rdf:about="http://example.org/t#X">\n</rdf:RDF>\n')
    err = assert_fails_cleanly(base_kb, [bad], names=bad, line=6)
    assert err.column is not None
    assert "malformed RDF/XML" in str(err)


def test_truncated_xml_document(base_kb, tmp_path):
    """pyoxigraph alone would accept this (it streams); the load must still fail."""
    bad = tmp_path / "truncated.owl"
    bad.write_text(RDFXML_HEAD + '  <owl:Class rdf:about="http://example.org/t#X"/>\n')
    err = assert_fails_cleanly(base_kb, [bad], names=bad)
    assert err.line is not None


def test_malformed_turtle_names_file_line_and_column(base_kb, tmp_path, write_ttl):
    bad = write_ttl(tmp_path / "bad.ttl", "ex:a ex:b ex:c .\nex:a ex:b\n  ex:c ex:d .\n")
    # pyoxigraph: 1-based line and column of the offending token (ex:d on line 3 after 5 prefix lines)
    err = assert_fails_cleanly(base_kb, [bad], names=bad, line=8, column=8)
    assert "malformed turtle" in str(err)


def test_invalid_iri_in_turtle(base_kb, tmp_path, write_ttl):
    bad = write_ttl(tmp_path / "badiri.ttl", "ex:a ex:b <http://example.org/has space> .\n")
    prefix_lines = 5
    err = assert_fails_cleanly(base_kb, [bad], names=bad, line=prefix_lines + 1, column=11)
    assert "IRI" in str(err)


def test_missing_file(base_kb, tmp_path):
    missing = tmp_path / "nope.owl"
    err = assert_fails_cleanly(base_kb, [missing], names=missing)
    assert "no such file" in str(err)


def test_directory_is_not_an_ontology(base_kb, tmp_path):
    assert_fails_cleanly(base_kb, [tmp_path], names=tmp_path)


def test_no_files():
    with pytest.raises(LoadError):
        KnowledgeBase().load([])


def test_import_of_malformed_file_fails_the_whole_load(base_kb, tmp_path, write_ttl):
    pkg = tmp_path / "root" / "pkg"
    pkg.mkdir(parents=True)
    bad = pkg / "bad.owl"
    bad.write_text(RDFXML_HEAD + "<owl:Class>\n</rdf:RDF>\n")
    good = write_ttl(tmp_path / "good.ttl", ontology_ttl("http://example.org/good", "package://pkg/bad.owl",
                                                         extra="ex:New a owl:Class .\n"))
    err = assert_fails_cleanly(base_kb, [good], names=bad, package_paths=[str(tmp_path / "root")])
    assert err.line is not None
    assert base_kb.terms.find_iri(EX + "New") is None


def test_later_malformed_file_fails_earlier_good_files_too(base_kb, tmp_path, write_ttl):
    good = write_ttl(tmp_path / "good.ttl", "ex:New a owl:Class .\n")
    bad = write_ttl(tmp_path / "bad.ttl", "ex:a ex:b .\n")
    assert_fails_cleanly(base_kb, [good, bad], names=bad)
    assert base_kb.terms.find_iri(EX + "New") is None


def test_failure_while_adding_rolls_back_store_and_terms(base_kb, tmp_path, monkeypatch):
    """Even an error after parsing (while triples go into the store) leaves the KB as it was."""
    path = tmp_path / "odd.ttl"
    path.write_text("")
    doc = loader_mod.Document(str(path), [
        (IRI(EX + "fresh1"), IRI(EX + "p"), IRI(EX + "fresh2")),
        (BNode("x"), IRI(EX + "p"), IRI(EX + "A")),
        (IRI(EX + "fresh3"), Literal("not a predicate"), IRI(EX + "fresh4")),
    ], [], [], "test")
    monkeypatch.setattr(loader_mod, "parse_document", lambda p, doc_tag="d0", **kw: doc)
    err = assert_fails_cleanly(base_kb, [path], names=path)
    assert "not an IRI" in str(err)
    assert base_kb.terms.find_iri(EX + "fresh1") is None


def test_successful_load_after_failed_one(base_kb, tmp_path, write_ttl):
    bad = write_ttl(tmp_path / "bad.ttl", "ex:a ex:b .\n")
    with pytest.raises(LoadError):
        base_kb.load([bad])
    n = len(base_kb.store)
    good = write_ttl(tmp_path / "good.ttl", "ex:C rdfs:subClassOf ex:A .\n")
    report = base_kb.load([good])
    assert report.triples_added == 1
    assert len(base_kb.store) == n + 1


def test_load_error_is_a_value_error(tmp_path):
    with pytest.raises(ValueError):
        parse_document(tmp_path / "missing.ttl")


# ---------------------------------------------------------------------------------- blank nodes
def test_blank_nodes_of_separate_loads_stay_distinct(tmp_path):
    a = tmp_path / "a.ttl"
    a.write_text("_:x <http://example.org/t#p> <http://example.org/t#A> .\n")
    b = tmp_path / "b.ttl"
    b.write_text("_:x <http://example.org/t#p> <http://example.org/t#B> .\n")
    kb = KnowledgeBase()
    kb.load([a])
    kb.load([b])
    subjects = {s for s, _, _ in kb.store.match()}
    assert len(subjects) == 2


def test_blank_nodes_of_files_in_one_load_stay_distinct(tmp_path):
    a = tmp_path / "a.ttl"
    a.write_text("_:x <http://example.org/t#p> <http://example.org/t#A> .\n")
    b = tmp_path / "b.ttl"
    b.write_text("_:x <http://example.org/t#p> <http://example.org/t#B> .\n")
    kb = KnowledgeBase.from_files([a, b])
    assert len({s for s, _, _ in kb.store.match()}) == 2


# ---------------------------------------------------------------------------------- imports
def test_unresolved_import_is_a_warning(tmp_path, write_ttl):
    main = write_ttl(tmp_path / "main.ttl", ontology_ttl("http://example.org/main", "http://example.org/nowhere"))
    kb = KnowledgeBase()
    report = kb.load([main])
    assert report.unresolved_imports == [("http://example.org/nowhere", str(main))]
    assert len(report.warnings) == 1
    assert "http://example.org/nowhere" in report.warnings[0]
    assert str(main) in report.warnings[0]
    assert report.files == [str(main)]
    assert kb.terms.find_iri("http://example.org/main#C") is not None


def test_unresolved_import_in_strict_mode_raises(base_kb, tmp_path, write_ttl):
    main = write_ttl(tmp_path / "main.ttl", ontology_ttl("http://example.org/main", "http://example.org/nowhere"))
    err = assert_fails_cleanly(base_kb, [main], names=main, exc=ImportResolutionError, strict=True)
    assert "http://example.org/nowhere" in str(err)
    assert isinstance(err, LoadError)


def test_unresolved_package_import(tmp_path, write_ttl):
    main = write_ttl(tmp_path / "main.ttl", ontology_ttl("http://example.org/main", "package://nopkg/x.owl"))
    report = KnowledgeBase().load([main], [str(tmp_path)])
    assert report.unresolved_imports == [("package://nopkg/x.owl", str(main))]


def test_import_cycle_loads_each_file_once(tmp_path, write_ttl):
    a = write_ttl(tmp_path / "a.ttl", ontology_ttl("http://example.org/a", "http://example.org/b"))
    b = write_ttl(tmp_path / "b.ttl", ontology_ttl("http://example.org/b", "http://example.org/a"))
    catalog = {"http://example.org/a": str(a), "http://example.org/b": str(b)}
    kb = KnowledgeBase()
    report = kb.load([a], catalog=catalog)
    assert report.files == [str(a), str(b)]
    assert report.warnings == [] and report.unresolved_imports == []
    assert len(report.notes) == 1
    assert "cycle" in report.notes[0] and str(a) in report.notes[0]
    assert set(report.ontologies) == {"http://example.org/a", "http://example.org/b"}
    assert kb.terms.find_iri("http://example.org/b#C") is not None


def test_self_import_is_a_note(tmp_path, write_ttl):
    a = write_ttl(tmp_path / "a.ttl", ontology_ttl("http://example.org/a", "http://example.org/a"))
    report = KnowledgeBase().load([a], catalog={"http://example.org/a": str(a)})
    assert report.files == [str(a)]
    assert len(report.notes) == 1 and "cycle" in report.notes[0]


def test_cycle_is_accepted_in_strict_mode(tmp_path, write_ttl):
    a = write_ttl(tmp_path / "a.ttl", ontology_ttl("http://example.org/a", "http://example.org/a"))
    report = KnowledgeBase().load([a], catalog={"http://example.org/a": str(a)}, strict=True)
    assert report.files == [str(a)] and report.notes


def test_diamond_import_loads_shared_file_once_without_notes(tmp_path, write_ttl):
    root = tmp_path / "root"
    for name, imports in {"top": ["left", "right"], "left": ["base"], "right": ["base"], "base": []}.items():
        (root / "pkg").mkdir(parents=True, exist_ok=True)
        write_ttl(root / "pkg" / f"{name}.ttl",
                  ontology_ttl(f"http://example.org/{name}", *[f"package://pkg/{i}.ttl" for i in imports]))
    report = KnowledgeBase().load([root / "pkg" / "top.ttl"], [str(root)])
    assert [Path(f).stem for f in report.files] == ["top", "left", "base", "right"]
    assert report.notes == []


def test_package_roots_are_searched_in_order(tmp_path, write_ttl):
    first, second = tmp_path / "first", tmp_path / "second"
    for root, tag in ((first, "First"), (second, "Second")):
        (root / "pkg").mkdir(parents=True)
        write_ttl(root / "pkg" / "shared.ttl", f"ex:{tag} a owl:Class .\n")
    write_ttl(second / "pkg" / "only2.ttl", "ex:OnlySecond a owl:Class .\n")
    main = write_ttl(tmp_path / "main.ttl",
                     ontology_ttl("http://example.org/main", "package://pkg/shared.ttl", "package://pkg/only2.ttl"))
    kb = KnowledgeBase()
    report = kb.load([main], [str(first), str(second)])
    assert report.files == [str(main), str(first / "pkg" / "shared.ttl"), str(second / "pkg" / "only2.ttl")]
    assert kb.terms.find_iri(EX + "First") is not None
    assert kb.terms.find_iri(EX + "Second") is None
    assert kb.terms.find_iri(EX + "OnlySecond") is not None


def test_resolver_package_and_catalog(tmp_path):
    (tmp_path / "r1" / "p").mkdir(parents=True)
    (tmp_path / "r2" / "p").mkdir(parents=True)
    (tmp_path / "r2" / "p" / "x.owl").write_text("")
    other = tmp_path / "other.owl"
    other.write_text("")
    res = Resolver([tmp_path / "r1", tmp_path / "r2"], {"http://example.org/o": str(other)})
    assert res.resolve("package://p/x.owl") == str(tmp_path / "r2" / "p" / "x.owl")
    assert res.resolve("package://p/missing.owl") is None
    assert res.resolve("http://example.org/o") == str(other)
    assert res.resolve("http://example.org/unknown") is None
    assert res.resolve(other.as_uri()) == str(other)


def test_catalog_maps_iris_to_files(tmp_path, write_ttl):
    (tmp_path / "elsewhere").mkdir()
    lib = write_ttl(tmp_path / "elsewhere" / "lib.ttl", ontology_ttl("http://example.org/lib", extra="ex:Lib a owl:Class .\n"))
    main = write_ttl(tmp_path / "main.ttl", ontology_ttl("http://example.org/main", "http://example.org/lib.owl"))
    kb = KnowledgeBase()
    report = kb.load([main], catalog={"http://example.org/lib.owl": str(lib)})
    assert report.files == [str(main), str(lib)]
    assert report.unresolved_imports == []
    assert kb.terms.find_iri(EX + "Lib") is not None


def test_import_of_an_already_loaded_ontology_is_not_unresolved(tmp_path, write_ttl):
    lib = write_ttl(tmp_path / "lib.ttl", ontology_ttl("http://example.org/lib"))
    main = write_ttl(tmp_path / "main.ttl", ontology_ttl("http://example.org/main", "http://example.org/lib"))
    kb = KnowledgeBase()
    kb.load([lib])
    report = kb.load([main])
    assert report.unresolved_imports == [] and report.warnings == []


def test_rdfxml_and_turtle_give_the_same_triples(tmp_path, write_ttl):
    ttl = write_ttl(tmp_path / "x.ttl", "ex:B rdfs:subClassOf ex:A .\nex:B rdfs:label \"b\"@en .\n")
    xml = tmp_path / "x.owl"
    xml.write_text(RDFXML_HEAD + '<owl:Class rdf:about="http://example.org/t#B">\n'
                   '  <rdfs:subClassOf rdf:resource="http://example.org/t#A"/>\n'
                   '  <rdfs:label xml:lang="en">b</rdfs:label>\n</owl:Class>\n</rdf:RDF>\n')
    t1 = set(parse_document(ttl).triples)
    t2 = set(parse_document(xml).triples)
    assert t1 <= t2
    assert t2 - t1 == {(IRI(EX + "B"), IRI("http://www.w3.org/1999/02/22-rdf-syntax-ns#type"),
                        IRI("http://www.w3.org/2002/07/owl#Class"))}


# ---------------------------------------------------------------------------------- KnowRob
# (files, triples, named classes, properties, individuals) observed for each closure; a change
# here means the loader or the TBox compiler changed what it reads.
KNOWROB_COUNTS = {
    AIRPLANE: (28, 27117, 1784, 628, 1842),
    TOYCAR: (27, 24595, 1556, 536, 1803),
    PLANNING: (22, 21239, 1324, 467, 1554),
}


@pytest.mark.parametrize("rel", [pytest.param(r, id=Path(r).stem, marks=() if r == AIRPLANE else pytest.mark.slow)
                                 for r in KNOWROB_COUNTS])
def test_knowrob_closure_loads(knowrob_dir, rel):
    kb = KnowledgeBase.from_files([knowrob_dir / rel], [str(knowrob_dir)], strict=True)
    (report,) = kb.reports
    s = kb.summary()
    assert (s.files, s.triples, s.classes, s.properties, s.individuals) == KNOWROB_COUNTS[rel]
    assert report.triples_added == s.triples
    assert report.unresolved_imports == [] and report.warnings == []   # web imports are in XML comments
    assert len(report.files) == len(set(report.files))
    assert report.files[0] == str(knowrob_dir / rel)
    # real cycles of the closure are notes: dimension.owl imports itself, knowrob.owl <-> knowrob_units.owl
    assert any(re.search(r"cycle through \S*dimension\.owl \(imported by \S*dimension\.owl\)", n)
               for n in report.notes)
    assert all("cycle" in n for n in report.notes)
    assert kb.tbox.problems == []


@pytest.mark.slow
def test_knowrob_closures_share_the_common_files(airplane_kb, toycar_kb, planning_kb):
    common = set(planning_kb.reports[0].files) - {planning_kb.reports[0].files[0]}
    assert common <= set(airplane_kb.reports[0].files)
    assert common <= set(toycar_kb.reports[0].files)
    assert any(f.endswith("knowrob_common/owl/knowrob.owl") for f in common)


def test_knowrob_airplane_ontologies_and_prefixes(airplane_kb):
    assert "http://knowrob.org/kb/knowrob_assembly.owl" in airplane_kb.ontologies
    assert airplane_kb.expand("knowrob_assembly:hasPart") == "http://knowrob.org/kb/knowrob_assembly.owl#hasPart"
    airplane_kb.iri("knowrob_assembly:hasPart")  # known


def test_knowrob_rdfxml_with_single_quoted_dtd_falls_back_to_rdflib(knowrob_dir):
    parsers = {}
    for f in sorted((knowrob_dir).glob("*/owl/*.owl")):
        parsers[f.name] = parse_document(f).parser
    assert set(parsers.values()) <= {"pyoxigraph", "rdflib"}
    # the two files whose DTD uses single-quoted entity values (pyoxigraph rejects those)
    assert {f for f, p in parsers.items() if p == "rdflib"} <= {"action-effects.owl", "srdl2.owl"}
    assert "pyoxigraph" in parsers.values()


def test_rdflib_fallback_keeps_document_order_across_hash_seeds(knowrob_dir):
    """Triple order decides enumeration order: it must not depend on PYTHONHASHSEED."""
    import os
    import subprocess
    import sys

    path = knowrob_dir / "knowrob_actions/owl/action-effects.owl"
    code = ("import sys\nfrom owlassembly.ontology.loader import parse_document\n"
            "from owlassembly.terms import BNode\n"
            "d = parse_document(sys.argv[1])\nlabels = {}\n"
            "canon = lambda t: ('_:%d' % labels.setdefault(t, len(labels))) if type(t) is BNode else str(t)\n"
            "print(d.parser)\nprint(d.imports)\nprint([tuple(map(canon, t)) for t in d.triples])\n")
    outs = []
    for seed in ("1", "2", "3"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        res = subprocess.run([sys.executable, "-c", code, str(path)], env=env, capture_output=True, text=True,
                             check=True)
        outs.append(res.stdout)
    assert outs[0].startswith("rdflib\n")
    assert outs[0] == outs[1] == outs[2]
    assert "['package://knowrob_common/owl/knowrob.owl', 'package://knowrob_actions/owl/action-effects-devices.owl'" \
        in outs[0]
