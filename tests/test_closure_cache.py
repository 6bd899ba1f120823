"""The closure cache: a fresh knowledge base loaded from it is the one a parse gives; a changed
file, a corrupt or foreign cache file, or a different request is a miss, never an error."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from owlassembly.kb import KnowledgeBase
from owlassembly.ontology import cache as C
from owlassembly.ontology import loader as L

EX = "http://example.org/cc#"


def state(kb: KnowledgeBase):
    """Everything observable; blank node labels left out (a parser labels anonymous nodes at
    random, so two parses of one file differ in them and only in them)."""
    st = kb.store
    terms = ["_:" if kb.terms.is_bnode(i) else kb.terms.term(i) for i in range(len(kb.terms))]
    return (terms, list(st.match()), st.version,
            dict(st.node_version), [vars(r) for r in kb.reports], dict(kb.ontologies), dict(kb.prefixes),
            kb.summary())


@pytest.fixture
def cachedir(tmp_path, monkeypatch):
    d = tmp_path / "cache"
    monkeypatch.setenv("OWLASSEMBLY_CACHE_DIR", str(d))
    monkeypatch.delenv("OWLASSEMBLY_CACHE", raising=False)
    monkeypatch.setattr(C, "MIN_BYTES", 0)
    return d


@pytest.fixture
def closure(tmp_path):
    root = tmp_path / "root" / "pkg"
    root.mkdir(parents=True)
    (root / "imp.ttl").write_text(f"""@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix ex: <{EX}> .
<http://example.org/imp> a owl:Ontology .
ex:A a owl:Class . ex:B a owl:Class ; rdfs:subClassOf ex:A , [ a owl:Restriction ; owl:onProperty ex:p ;
owl:someValuesFrom ex:A ] .
ex:b1 a ex:B ; rdfs:label "b one"@en , "2"^^<http://www.w3.org/2001/XMLSchema#int> .
""")
    main = tmp_path / "main.ttl"
    main.write_text(f"""@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix ex: <{EX}> .
<http://example.org/main> a owl:Ontology ; owl:imports <package://pkg/imp.ttl> , <http://example.org/none> .
ex:C a owl:Class ; <http://www.w3.org/2000/01/rdf-schema#subClassOf> ex:B . _:x ex:p ex:b1 .
""")
    return main, [str(tmp_path / "root")]


def parses(monkeypatch) -> list:
    seen: list = []
    orig = L.parse_document

    def counting(path, *a, **kw):
        seen.append(path)
        return orig(path, *a, **kw)
    monkeypatch.setattr(L, "parse_document", counting)
    return seen


def test_second_load_comes_from_the_cache_and_is_identical(cachedir, closure, monkeypatch):
    main, pkg = closure
    seen = parses(monkeypatch)
    first = KnowledgeBase.from_files([main], pkg)
    assert len(seen) == 2 and len(list(cachedir.glob("closure-*.json"))) == 1
    second = KnowledgeBase.from_files([main], pkg)
    assert len(seen) == 2  # nothing parsed
    assert state(first) == state(second)
    assert first.reports[0].warnings and "unresolved import" in first.reports[0].warnings[0]
    f = next(cachedir.glob("closure-*.json"))
    assert (f.stat().st_mode & 0o777) == 0o600 and (cachedir.stat().st_mode & 0o777) == 0o700


def test_a_changed_file_is_a_miss(cachedir, closure, monkeypatch):
    main, pkg = closure
    KnowledgeBase.from_files([main], pkg)
    imp = Path(pkg[0]) / "pkg" / "imp.ttl"
    imp.write_text(imp.read_text() + f"<{EX}D> a <http://www.w3.org/2002/07/owl#Class> .\n")
    seen = parses(monkeypatch)
    kb = KnowledgeBase.from_files([main], pkg)
    assert len(seen) == 2 and kb.terms.find_iri(EX + "D") is not None
    again = KnowledgeBase.from_files([main], pkg)
    assert len(seen) == 2 and state(again) == state(kb)


def test_a_new_file_that_shadows_an_import_is_a_miss(cachedir, closure, tmp_path, monkeypatch):
    main, pkg = closure
    KnowledgeBase.from_files([main], [str(tmp_path / "first"), *pkg])
    (tmp_path / "first" / "pkg").mkdir(parents=True)
    (tmp_path / "first" / "pkg" / "imp.ttl").write_text(f"<{EX}E> a <http://www.w3.org/2002/07/owl#Class> .\n")
    kb = KnowledgeBase.from_files([main], [str(tmp_path / "first"), *pkg])
    assert kb.terms.find_iri(EX + "E") is not None and kb.terms.find_iri(EX + "A") is None


@pytest.mark.parametrize("damage", ["garbage", "truncated", "wrong shape", "bad index", "group writable"])
def test_a_corrupt_cache_file_is_ignored(cachedir, closure, monkeypatch, damage):
    main, pkg = closure
    ref = state(KnowledgeBase.from_files([main], pkg))
    f = next(cachedir.glob("closure-*.json"))
    text = f.read_text()
    if damage == "garbage":
        f.write_bytes(b"\x00\xff not json")
    elif damage == "truncated":
        f.write_text(text[: len(text) // 2])
    elif damage == "wrong shape":
        entry = json.loads(text)
        entry["terms"] = {"not": "a list"}
        f.write_text(json.dumps(entry))
    elif damage == "bad index":
        entry = json.loads(text)
        entry["triples"][0] = 10 ** 9
        f.write_text(json.dumps(entry))
    else:
        os.chmod(f, 0o664)
    seen = parses(monkeypatch)
    kb = KnowledgeBase.from_files([main], pkg)
    assert len(seen) == 2 and state(kb) == ref


def test_cached_terms_that_do_not_fit_leave_a_normal_load(cachedir, closure, monkeypatch):
    main, pkg = closure
    ref = state(KnowledgeBase.from_files([main], pkg))
    f = next(cachedir.glob("closure-*.json"))
    entry = json.loads(f.read_text())
    entry["terms"][0], entry["terms"][1] = entry["terms"][1], entry["terms"][0]
    entry["terms"].append(entry["terms"][0])  # a repeated term: ids no longer fit
    entry["triples"][:3] = entry["triples"][3:6]  # a repeated triple
    f.write_text(json.dumps(entry))
    os.chmod(f, 0o600)
    assert state(KnowledgeBase.from_files([main], pkg)) == ref


def test_switched_off_and_non_fresh_loads_do_not_use_it(cachedir, closure, monkeypatch):
    main, pkg = closure
    monkeypatch.setenv("OWLASSEMBLY_CACHE", "0")
    KnowledgeBase.from_files([main], pkg)
    assert not cachedir.exists()
    monkeypatch.setenv("OWLASSEMBLY_CACHE", "1")
    kb = KnowledgeBase.from_files([main], pkg)
    seen = parses(monkeypatch)
    kb.load([main], pkg)  # not fresh: parsed again
    assert len(seen) == 2 and len(kb.reports) == 2


@pytest.mark.slow
def test_the_knowrob_closure_round_trips(cachedir, knowrob_dir):
    files = [knowrob_dir / "knowrob_assembly/owl/battat_airplane_test.owl"]
    a = KnowledgeBase.from_files(files, [str(knowrob_dir)])
    b = KnowledgeBase.from_files(files, [str(knowrob_dir)])
    assert state(a) == state(b)
    assert a.tbox.named_classes == b.tbox.named_classes


def test_the_cache_is_bounded_least_recently_used_first(cachedir, closure, tmp_path, monkeypatch):
    """Writing a closure beyond MAX_ENTRIES removes the least recently used one; a hit is a use."""
    main, pkg = closure
    monkeypatch.setattr(C, "MAX_ENTRIES", 2)
    roots = []
    for i in range(3):  # three requests (different package-path lists): three cache entries
        extra = tmp_path / f"extra{i}"
        extra.mkdir()
        roots.append([str(extra), *pkg])
    KnowledgeBase.from_files([main], roots[0])
    KnowledgeBase.from_files([main], roots[1])
    files = sorted(cachedir.glob("closure-*.json"), key=lambda f: f.stat().st_mtime_ns)
    assert len(files) == 2
    first, second = files
    os.utime(first, ns=(1, 1))
    os.utime(second, ns=(2, 2))
    seen = parses(monkeypatch)
    KnowledgeBase.from_files([main], roots[0])  # a hit: roots[0]'s entry is now the newest
    assert not seen and first.stat().st_mtime_ns > second.stat().st_mtime_ns
    KnowledgeBase.from_files([main], roots[2])  # a new entry: the least recently used goes
    left = set(cachedir.glob("closure-*.json"))
    assert len(left) == 2 and first in left and second not in left
    monkeypatch.setattr(C, "MAX_BYTES", 1)  # only the one just written survives a tiny budget
    KnowledgeBase.from_files([main], [str(tmp_path), *pkg])
    assert len(list(cachedir.glob("closure-*.json"))) == 1
