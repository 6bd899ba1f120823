"""Connections between two parts of the same type (paper §2.2's stated limitation, lifted)."""

from pathlib import Path

from owlassembly.assembly.actions import plan_actions
from owlassembly.assembly.planning import plan
from owlassembly.authoring import compile_model_file
from owlassembly.kb import KnowledgeBase
from owlassembly.models import ontology_catalog, ontology_path

HERE = Path(__file__).parent


def test_two_blocks_of_the_same_type(tmp_path):
    out = tmp_path / "stack.ttl"
    compile_model_file(HERE / "stack.yaml", out)
    kb = KnowledgeBase.from_files([out, ontology_path("agenda")], catalog=ontology_catalog())
    p = plan(kb, "http://example.org/stack#TwoBlocks")
    assert p.complete, p.verdict()
    m = p.model
    parts = sorted(kb.name(x) for x in m.parts(p.root))
    assert parts == ["Block_1", "Block_2"], "a block is never connected to itself"
    (act,) = plan_actions(p)
    assert act.mobile != act.reference and kb.name(act.reference) in parts
    assert [kb.name(x) for x in act.fixed] == [kb.name(act.reference)]
