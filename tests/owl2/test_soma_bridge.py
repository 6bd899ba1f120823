"""The optional alignment with SOMA/DUL (issue 18): `plan --export-result OUT.ttl` writes the final
belief state and the planned actions in the project's vocabulary with the bridge; loaded together
with SOMA it violates none of DUL's and SOMA's disjointness axioms, and it can be queried with
SOMA's terms."""

from __future__ import annotations

from pathlib import Path

import pyoxigraph as ox
import pytest

from owlassembly.cli import main
from owlassembly.kb import KnowledgeBase
from owlassembly.models import ontology_path, product_path
from owlassembly.models.sources import load_files
from owlassembly.ontology.lint import lint
from owlassembly.terms import IRI, BNode
from owlassembly.vocab import ASSEMBLY_NS as OA
from owlassembly.vocab import DUL, PLAN_NS, SOMA, SOMA_BRIDGE_ONTOLOGY

pytestmark = pytest.mark.usefixtures("horned")

PRODUCTS_DIR = Path(__file__).resolve().parents[1] / "products"


def _with_soma(path, soma_dir, model=None) -> KnowledgeBase:
    """``path`` with SOMA (its catalog) and the product model the result imports, if given."""
    return load_files([*([model] if model else []), path], catalog=soma_dir / "catalog-v001.xml", strict=True)


def _model(source: list[str]) -> str:
    return product_path(source[1]) if source[0] == "--product" else source[0]


def test_the_bridge_with_soma_has_no_class_under_disjoint_classes(soma_dir):
    kb = _with_soma(ontology_path("soma-bridge"), soma_dir)
    assert SOMA_BRIDGE_ONTOLOGY in kb.ontologies and "http://www.ease-crc.org/ont/DUL.owl" in kb.ontologies
    findings = lint(kb)
    assert [f for f in findings if f.severity == "error"] == []
    tb = kb.tbox
    for ours, theirs in [("assembly#MechanicalPart", DUL + "PhysicalObject"), ("assembly#Assemblage", DUL + "PhysicalObject"),
                         ("assembly#AssemblyAffordance", SOMA + "Affordance"), ("assembly#Connection", DUL + "Situation"),
                         ("plan#AssembleTwoParts", DUL + "Action"), ("plan#Plan", DUL + "Description")]:
        sup = {kb.text(x.id) for x in tb.supers(tb.expr(kb.iri("http://owlassembly.org/ontology/" + ours)))
               if hasattr(x, "id")}
        assert theirs in sup, ours


def _export(capsys, tmp_path, *source) -> Path:
    out = tmp_path / "result.ttl"
    assert main(["plan", *source, "--export-result", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"to {out}" in err
    return out


@pytest.mark.parametrize("source", [
    pytest.param(["--product", "plane"], id="plane", marks=pytest.mark.slow),
    pytest.param(["--product", "car"], id="car", marks=pytest.mark.slow),
    pytest.param([str(PRODUCTS_DIR / "gearbox.yaml")], id="gearbox"),
    pytest.param([str(PRODUCTS_DIR / "table.yaml")], id="table", marks=pytest.mark.slow)])
def test_the_exported_result_loads_with_soma_and_violates_no_disjointness(source, soma_dir, tmp_path, capsys):
    out = _export(capsys, tmp_path, *source)
    kb = _with_soma(out, soma_dir, _model(source))
    assert SOMA_BRIDGE_ONTOLOGY in kb.ontologies
    assert kb.reports[0].unresolved_imports == []
    errors = [f for f in lint(kb) if f.severity == "error"]
    assert errors == [], errors
    # the actions are there, as SOMA describes them
    acts = _select(kb, f"SELECT ?a WHERE {{ ?a a <{PLAN_NS}AssembleTwoParts> }}")
    assert acts


def test_the_disjointness_check_would_catch_a_wrong_alignment(soma_dir, tmp_path, capsys):
    """The tempting alignment, an action typed as SOMA's Assembling (a task: a concept, a dul:Object),
    contradicts DUL: an action is a dul:Event, and DUL declares Event and Object disjoint."""
    out = _export(capsys, tmp_path, "--product", "car")
    text = out.read_text()
    bad = tmp_path / "bad.ttl"
    bad.write_text(text + f"\n<{_first_action(out)}> a <{SOMA}Assembling> .\n")
    kb = _with_soma(bad, soma_dir, product_path("car"))
    (f,) = [f for f in lint(kb) if f.code == "disjoint-types"]
    assert f.subject == _first_action(out) and f.severity == "error"
    assert "dul:Event" in f.message and "dul:Object" in f.message and "soma:Assembling" in f.message


def _first_action(out: Path) -> str:
    g = list(ox.parse(out.read_bytes(), format=ox.RdfFormat.TURTLE))
    return next(t.subject.value for t in g if t.predicate.value == PLAN_NS + "actionIndex" and t.object.value == "1")


def _store(kb: KnowledgeBase) -> ox.Store:
    def node(tid):
        t = kb.terms.term(tid)
        if type(t) is IRI:
            return ox.NamedNode(t.value)
        if type(t) is BNode:
            return ox.BlankNode("b" + "".join(c if c.isalnum() else "_" for c in t.label))
        return ox.Literal(t.lexical, language=t.language) if t.language else \
            ox.Literal(t.lexical, datatype=ox.NamedNode(t.datatype))

    st = ox.Store()
    st.extend(ox.Quad(node(s), node(p), node(o)) for s, p, o in kb.store.match())
    return st


def _select(kb: KnowledgeBase, query: str) -> list[str]:
    return sorted(str(sol[0].value) for sol in _store(kb).query(query))


@pytest.mark.slow
def test_a_knowrob2_user_queries_the_result_with_somas_terms(soma_dir, tmp_path, capsys):
    out = _export(capsys, tmp_path, "--product", "plane")
    kb = _with_soma(out, soma_dir, product_path("plane"))
    st = _store(kb)
    pre = (f"PREFIX dul: <{DUL}> PREFIX soma: <{SOMA}> PREFIX oap: <{PLAN_NS}> "
           "PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#> ")
    # the planned actions: physical actions that execute an assembling task, with the parts as participants
    rows = list(st.query(pre + "SELECT DISTINCT ?a ?i WHERE { ?a a/rdfs:subClassOf* dul:Action ; dul:executesTask ?t ; "
                         "oap:actionIndex ?i . ?t a/rdfs:subClassOf* soma:Assembling ; a soma:Assembling . }"))
    assert len(rows) == 18 and sorted(int(r[1].value) for r in rows) == list(range(1, 19))
    assert all(bool(st.query(pre + f"ASK {{ <{r[0].value}> soma:hasExecutionState soma:ExecutionState_Pending }}"))
               for r in rows)
    assert not bool(st.query(pre + "ASK { ?a soma:hasExecutionState soma:ExecutionState_Succeeded }"))
    # the parts and assemblages are physical objects; the finished plane has parts (dul:hasPart)
    objects = {str(r[0].value) for r in st.query(pre + "SELECT ?x WHERE { ?x a/rdfs:subClassOf* dul:PhysicalObject }")}
    assert "http://owlassembly.org/products/plane#Chassis_1" in objects
    direct = list(st.query(pre + "SELECT DISTINCT ?p WHERE { ?root ^oap:plansAssemblage ?plan ; ?hp ?p . "
                           "?hp rdfs:subPropertyOf* dul:hasPart . }"))
    assert direct
    parts = list(st.query(pre + f"PREFIX oa: <{OA}> SELECT DISTINCT ?p WHERE {{ ?root ^oap:plansAssemblage ?plan ; "
                          "(oa:hasAtomicPart|dul:hasPart)+ ?p . ?p a/rdfs:subClassOf* oa:AtomicPart }"))
    assert len(parts) == 20      # "made of 20 plastic parts"
    # affordances are SOMA affordances
    affs = list(st.query(pre + "SELECT DISTINCT ?x WHERE { ?x a/rdfs:subClassOf* soma:Affordance }"))
    assert len(affs) > 40
    # grasps execute SOMA grasping tasks, and the actions are in order
    grasps = list(st.query(pre + "SELECT DISTINCT ?g WHERE { ?g dul:executesTask/a soma:Grasping }"))
    assert len(grasps) == 18
    chain = list(st.query(pre + "SELECT ?a WHERE { ?a oap:nextAction ?b }"))
    assert len(chain) == 18 + 18 - 1


def test_the_export_is_deterministic_and_refuses_a_missing_directory(tmp_path, capsys):
    a = _export(capsys, tmp_path, "--product", "car").read_bytes()
    b = _export(capsys, tmp_path, "--product", "car").read_bytes()
    assert a == b
    assert main(["plan", "--product", "car", "--export-result", str(tmp_path / "nope" / "x.ttl")]) == 1
    err = capsys.readouterr().err
    assert "does not exist" in err and "Traceback" not in err
