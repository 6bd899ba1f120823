"""Hostile ontology, catalog and plan files on the command line: each refused with exit 1 and an
``error:`` line naming the file (no traceback), in bounded time and memory; the bombs run in a
child process under RLIMIT_AS with their peak RSS measured. A refused load leaves the knowledge
base it was loading into unchanged."""

from __future__ import annotations

import os
import time

import pytest
from hostile_support import PEAK_MB, assert_refused, peak_rss_mb, run_limited

from owlassembly.cli import main
from owlassembly.errors import LoadError
from owlassembly.kb import KnowledgeBase

RDF = ('<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
       'xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">')
DESC = '<rdf:Description rdf:about="http://e/x"><rdfs:label>{}</rdfs:label></rdf:Description></rdf:RDF>\n'


def xml(dtd: str, label: str) -> str:
    return f'<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [\n{dtd}\n]>\n{RDF}\n{DESC.format(label)}'


def billion_laughs(levels: int = 9) -> str:
    ents = ['<!ENTITY l0 "lol">'] + [f'<!ENTITY l{i} "{f"&l{i - 1};" * 10}">' for i in range(1, levels + 1)]
    return xml("\n".join(ents), f"&l{levels};")


MiB = 1024 * 1024

#: name -> (file name, content (text or bytes), what the message says)
BAD_FILES = {
    "billion-laughs": ("laughs.owl", billion_laughs(), "refused"),
    "billion-laughs-shallow": ("laughs6.owl", billion_laughs(6), "refused"),
    "quadratic-blowup": ("quad.owl", xml(f'<!ENTITY e "{"x" * 100_000}">', "&e;" * 2000), "refused"),
    "entity-in-attributes": ("attr.owl", f'<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [<!ENTITY e "{"y" * 50_000}">]>\n'
                             f'{RDF}<rdf:Description rdf:about="http://e/x" rdfs:label="{"&e;" * 3000}"/></rdf:RDF>\n',
                             "refused"),
    "one-huge-entity": ("bigent.owl", xml(f'<!ENTITY e "{"z" * (2 * MiB)}">', "&e;"), "refused"),
    "external-entity-file": ("xxe.owl", xml('<!ENTITY x SYSTEM "file:///etc/passwd">', "&x;"), "external entity"),
    "external-entity-http": ("xxe2.owl", xml('<!ENTITY x SYSTEM "http://127.0.0.1:9/x">', "&x;"), "external entity"),
    "external-parameter-entity": ("xxe3.owl", xml('<!ENTITY % x SYSTEM "file:///etc/passwd"> %x;', "a"),
                                  "external entity"),
    "public-entity": ("pub.owl", xml('<!ENTITY x PUBLIC "-//X//Y" "file:///etc/hostname">', "&x;"), "external entity"),
    "parameter-entity-bomb": ("pbomb.owl", xml('<!ENTITY % a "' + "&#x25;b;" * 0 + 'x' * (2 * MiB) + '">', "a"),
                              "refused"),
    "undefined-entity": ("undef.owl", xml('<!ENTITY a "x">', "&nope;"), "malformed RDF/XML"),
    "deep-xml": ("deep.owl", '<?xml version="1.0"?>\n' + RDF + '<rdf:Description rdf:about="http://e/x">'
                 + "<rdfs:seeAlso><rdf:Description>" * 50_000 + "</rdf:Description></rdfs:seeAlso>" * 50_000
                 + "</rdf:Description></rdf:RDF>", "nest deeper"),
    "deep-turtle-lists": ("deepl.ttl", "@prefix ex: <http://e/> .\nex:a ex:b " + "(" * 50_000 + ")" * 50_000 + " .\n",
                          "nest deeper"),
    "deep-turtle-bnodes": ("deepb.ttl", "@prefix ex: <http://e/> .\nex:a ex:b " + "[ ex:c " * 50_000 + "1 "
                           + "]" * 50_000 + " .\n", "nest deeper"),
    "literal-2MiB-turtle": ("lit.ttl", '<http://e/a> <http://e/b> "' + "y" * (2 * MiB) + '" .\n', "literal"),
    "literal-17MiB-turtle": ("lit17.ttl", '<http://e/a> <http://e/b> "' + "y" * (17 * MiB) + '" .\n', "literal"),
    "literal-2MiB-ntriples": ("lit.nt", '<http://e/a> <http://e/b> "' + "y" * (2 * MiB) + '" .\n', "literal"),
    "literal-2MiB-xml": ("lit.owl", f'<?xml version="1.0"?>\n{RDF}\n' + DESC.format("w" * (2 * MiB)), "literal"),
    "long-iri": ("iri.ttl", "<http://e/" + "a" * (2 * MiB) + "> <http://e/b> <http://e/c> .\n", "IRI"),
    "binary-garbage": ("bin.owl", bytes(range(256)) * 64, "malformed"),
    "nul-bytes": ("nul.ttl", b"\x00" * 4096, "malformed"),
    "bad-utf8-turtle": ("u.ttl", b'<http://e/a> <http://e/b> "\xff\xfe" .\n', "malformed"),
    "utf16-xml": ("u16.owl", ('<?xml version="1.0" encoding="UTF-16"?>' + RDF + DESC.format("x")).encode("utf-16"),
                  "malformed"),
    "empty-xml": ("empty.owl", b"", "malformed RDF/XML"),
    "truncated-xml": ("trunc.owl", f'<?xml version="1.0"?>\n{RDF}\n<rdf:Description rdf:about="http://e/x">', "malformed"),
    "mismatched-tags": ("mis.owl", f'<?xml version="1.0"?>\n{RDF}\n<a></b></rdf:RDF>', "mismatched tag"),
    "unknown-prefix": ("pfx.ttl", "nope:a nope:b nope:c .\n", "malformed turtle"),
    "bad-iri": ("biri.ttl", "<http://e/a b> <http://e/b> <http://e/c> .\n", "malformed turtle"),
    "unterminated-string": ("str.ttl", '<http://e/a> <http://e/b> "never ends\n', "malformed turtle"),
    "lone-brackets": ("br.ttl", "[[[[ ]]]]\n" * 10, "malformed turtle"),
}


def _write(tmp_path, name, content):
    p = tmp_path / name
    if isinstance(content, str):
        p.write_text(content, encoding="utf-8")
    else:
        p.write_bytes(content)
    return p


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_hostile_ontology_file_is_refused(case, tmp_path, capsys):
    name, content, says = BAD_FILES[case]
    path = _write(tmp_path, name, content)
    base = peak_rss_mb()
    t0 = time.monotonic()
    code = main(["load", str(path)])
    err = capsys.readouterr().err
    assert_refused(code, err, names=name, says=says)
    assert time.monotonic() - t0 < 20
    assert peak_rss_mb() - base < PEAK_MB


BOMBS = ["billion-laughs", "quadratic-blowup", "entity-in-attributes", "deep-xml", "literal-17MiB-turtle"]


@pytest.mark.parametrize("case", [pytest.param(c, marks=() if c == "billion-laughs" else pytest.mark.slow)
                                  for c in BOMBS])
def test_bombs_stay_under_200_MB_in_a_fresh_process(case, tmp_path):
    name, content, says = BAD_FILES[case]
    path = _write(tmp_path, name, content)
    r = run_limited(["load", str(path)])
    assert_refused(r.code, r.err, names=name, says=says)
    assert r.peak_mb < PEAK_MB, f"{case}: peak RSS {r.peak_mb:.0f} MB"
    assert r.seconds < 20


def test_dev_zero_and_a_sparse_huge_file_are_refused_by_size(tmp_path, capsys):
    huge = tmp_path / "huge.ttl"
    with open(huge, "wb") as fh:
        fh.truncate(65 * MiB)     # sparse: refused from its size, nothing is read
    base = peak_rss_mb()
    assert main(["load", str(huge)]) == 1
    assert "larger than 64 MiB" in capsys.readouterr().err
    r = run_limited(["load", "/dev/zero"])
    assert_refused(r.code, r.err, names="/dev/zero", says="larger than 64 MiB")
    assert r.peak_mb < PEAK_MB
    assert peak_rss_mb() - base < PEAK_MB


@pytest.mark.parametrize("case", ["quadratic-blowup", "literal-2MiB-turtle", "deep-turtle-lists",
                                  "external-entity-file", "truncated-xml"])
def test_a_refused_file_leaves_the_knowledge_base_unchanged(case, tmp_path, write_ttl):
    good = write_ttl(tmp_path / "good.ttl", "ex:A a owl:Class . ex:a a ex:A .\n")
    kb = KnowledgeBase.from_files([good])
    state = (len(kb.store), len(kb.terms), kb.store.version, set(kb.store.match()), len(kb.reports))
    name, content, _says = BAD_FILES[case]
    with pytest.raises(LoadError):
        kb.load([_write(tmp_path, name, content)])
    assert (len(kb.store), len(kb.terms), kb.store.version, set(kb.store.match()), len(kb.reports)) == state


# ====================================================================================== catalogs, plans
BAD_CATALOGS = {
    "catalog-not-utf8": (b"http://x/a \xff\xfe.owl\n", "not UTF-8"),
    "catalog-one-column": (b"http://x/a\n", "expected 'IRI PATH'"),
    "catalog-binary": (bytes(range(1, 256)), "not UTF-8"),
}


@pytest.mark.parametrize("case", sorted(BAD_CATALOGS))
def test_hostile_catalog_is_refused(case, tmp_path, capsys, write_ttl):
    good = write_ttl(tmp_path / "good.ttl", "ex:A a owl:Class .\n")
    content, says = BAD_CATALOGS[case]
    cat = tmp_path / "cat.txt"
    cat.write_bytes(content)
    assert_refused(main(["load", str(good), "--catalog", str(cat)]), capsys.readouterr().err, names="cat.txt",
                   says=says)


def test_huge_catalog_is_refused_by_size(tmp_path, capsys, write_ttl):
    good = write_ttl(tmp_path / "good.ttl", "ex:A a owl:Class .\n")
    cat = tmp_path / "cat.txt"
    with open(cat, "wb") as fh:
        fh.truncate(5 * MiB)
    assert_refused(main(["load", str(good), "--catalog", str(cat)]), capsys.readouterr().err, names="cat.txt",
                   says="larger than 4 MiB")


BAD_PLANS = {
    "plan-deep-json": ("[" * 50_000 + "]" * 50_000, "nests too deeply"),
    "plan-deep-objects": ('{"a":' * 50_000 + "1" + "}" * 50_000, "nests too deeply"),
    "plan-nan": ('{"target": NaN}', "NaN"),
    "plan-infinity": ('{"target": "x", "steps": [Infinity]}', "Infinity"),
    "plan-not-utf8": (b'{"target": "\xff"}', "not valid JSON"),
    "plan-list": ("[1, 2, 3]", "expected a JSON object"),
    "plan-garbage": ("{not json", "not valid JSON"),
}


@pytest.mark.parametrize("case", sorted(BAD_PLANS))
def test_hostile_plan_file_is_refused(case, tmp_path, capsys):
    content, says = BAD_PLANS[case]
    p = tmp_path / "plan.json"
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content)
    assert_refused(main(["validate", str(p), "--product", "car"]), capsys.readouterr().err, names="plan.json",
                   says=says)


def test_graph_output_into_a_missing_directory_is_refused(tmp_path, capsys):
    out = tmp_path / "no" / "such" / "dir" / "x.svg"
    assert_refused(main(["graph", "--product", "car", "-o", str(out)]), capsys.readouterr().err,
                   names=str(out.parent), says="does not exist")
    assert not (tmp_path / "no").exists()
    os.makedirs(out.parent)
    assert main(["graph", "--product", "car", "-o", str(out)]) == 0
