"""Hostile documents in the OWL 2 syntaxes py-horned-owl reads (issue 18): functional syntax,
OWL/XML, Manchester syntax. The same guarantees as for RDF/XML and Turtle — refused with exit 1
and an ``error:`` line naming the file (and the line), no traceback, bounded time and memory —
and, since py-horned-owl parses by recursion in native code, no document may crash the process:
the nesting is bounded on the bytes before it runs (each bomb runs in a child process)."""

from __future__ import annotations

import pytest
from hostile_support import PEAK_MB, assert_refused, run_limited

from optional_extras import need
from owlassembly.cli import main

MiB = 1024 * 1024
OFN = "Prefix(:=<http://e/>)\nOntology(<http://e/o>\n{}\n)\n"
OMN = "Prefix: : <http://e/>\nOntology: <http://e/o>\nObjectProperty: :p\nClass: :A\nClass: :B\n  SubClassOf: {}\n"
OWX = ('<?xml version="1.0"?>\n{dtd}<Ontology xmlns="http://www.w3.org/2002/07/owl#" ontologyIRI="http://e/o">\n'
       "{body}\n</Ontology>\n")


def laughs(levels: int = 9) -> str:
    ents = ['<!ENTITY l0 "lol">'] + [f'<!ENTITY l{i} "{f"&l{i - 1};" * 10}">' for i in range(1, levels + 1)]
    return "<!DOCTYPE Ontology [\n" + "\n".join(ents) + "\n]>\n"


#: name -> (file name, content, what the message says); each would crash or exhaust the parser
BAD = {
    "ofn-deep-complement": ("deep.owl", OFN.format("SubClassOf(:A " + "ObjectComplementOf(" * 50_000 + ":B"
                                                   + ")" * 50_000 + ")"), "nest deeper than 256"),
    "ofn-deep-unclosed": ("open.ofn", OFN.format("SubClassOf(:A " + "ObjectIntersectionOf(" * 100_000), "nest deeper"),
    "omn-some-chain": ("chain.omn", OMN.format(":p some " * 50_000 + ":A"), "nest deeper than 256"),
    "omn-not-chain": ("not.omn", OMN.format("not " * 50_000 + ":A"), "nest deeper than 256"),
    "omn-parentheses": ("par.omn", OMN.format("(" * 50_000 + ":A" + ")" * 50_000), "nest deeper than 256"),
    "ofn-literal-2MiB": ("lit.ofn", OFN.format('AnnotationAssertion(:note :A "' + "x" * (2 * MiB) + '")'), "literal"),
    "ofn-iri-2MiB": ("iri.ofn", OFN.format("Declaration(Class(<http://e/" + "a" * (2 * MiB) + ">))"), "IRI"),
    "omn-literal-2MiB": ("lit.omn", OMN.format(":A") + '  Annotations: :note "' + "y" * (2 * MiB) + '"\n', "literal"),
    "owx-billion-laughs": ("laughs.owx", OWX.format(dtd=laughs(), body='<Declaration><Class IRI="&l9;"/></Declaration>'),
                           "refused"),
    "owx-external-entity": ("xxe.owx", OWX.format(dtd='<!DOCTYPE Ontology [<!ENTITY x SYSTEM "file:///etc/passwd">]>\n',
                                                  body="<Annotation>&x;</Annotation>"), "external entity"),
    "owx-deep": ("deep.owx", OWX.format(dtd="", body="<SubClassOf><Class IRI='http://e/A'/>"
                                        + "<ObjectComplementOf>" * 50_000 + "<Class IRI='http://e/B'/>"
                                        + "</ObjectComplementOf>" * 50_000 + "</SubClassOf>"), "nest deeper"),
    "owx-literal-2MiB": ("lit.owx", OWX.format(dtd="", body="<AnnotationAssertion><AnnotationProperty IRI='http://e/n'/>"
                                               "<IRI>http://e/A</IRI><Literal>" + "z" * (2 * MiB)
                                               + "</Literal></AnnotationAssertion>"), "literal"),
    "owx-iri-2MiB": ("iri.owx", OWX.format(dtd="", body="<Declaration><Class IRI='http://e/" + "a" * (2 * MiB)
                                           + "'/></Declaration>"), "IRI"),
    "ofn-binary-after-header": ("bin.ofn", "Ontology(<http://e/o>\n" + "\x01\x02\x03" * 100 + "\n)", "malformed OWL functional syntax"),
    "ofn-truncated": ("trunc.owl", "Prefix(:=<http://e/>)\nOntology(<http://e/o>\nSubClassOf(:A", "malformed OWL functional syntax"),
    "omn-garbage-frame": ("g.omn", "Ontology: <http://e/o>\nClass: :A\n  SubClassOf: ) ( ]\n", "malformed Manchester syntax"),
}


@pytest.fixture(scope="module", autouse=True)
def _extra():
    need("pyhornedowl")


#: one document per syntax in `make test`, the others in `make test-slow` (a child process each)
FAST_BAD = {"ofn-truncated", "omn-garbage-frame", "owx-external-entity"}
assert set(BAD) >= FAST_BAD


@pytest.mark.parametrize("case", [pytest.param(c, marks=() if c in FAST_BAD else pytest.mark.slow)
                                  for c in sorted(BAD)])
def test_hostile_owl2_document_is_refused_in_a_child_process(case, tmp_path):
    name, content, says = BAD[case]
    path = tmp_path / name
    path.write_text(content, encoding="utf-8")
    r = run_limited(["load", str(path)])
    assert r.code != -11, f"{case}: the parser crashed the process"
    assert_refused(r.code, r.err, names=name, says=says)
    assert r.peak_mb < PEAK_MB, f"{case}: peak RSS {r.peak_mb:.0f} MB"


@pytest.mark.parametrize("case, line", [("ofn-deep-complement", 3), ("omn-some-chain", 6), ("ofn-literal-2MiB", 3)])
def test_the_refusal_names_the_line(case, line, tmp_path, capsys):
    name, content, says = BAD[case]
    path = tmp_path / name
    path.write_text(content, encoding="utf-8")
    assert main(["load", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"error: {path}:{line}:") and says in err
