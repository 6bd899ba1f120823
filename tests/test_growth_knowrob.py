"""The growth benchmark's ``wide-knowrob`` shape: the wide product in KnowRob's own modelling,
loaded next to the KnowRob plane world (needs the KnowRob OWL fixtures, see conftest.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

#: KnowRob-sized generated products (seconds each): `make test-slow`
pytestmark = pytest.mark.slow

from owlassembly.assembly.planning import plan
from owlassembly.bench.harness import KNOWROB_TARGET
from owlassembly.models.knowrob_wide import STRATEGY, knowrob_wide, knowrob_wide_kb, namespace


def _validated(p) -> bool:
    """The planner's verdict 'complete', certified by the independent validator (as `owlassembly plan`)."""
    from owlassembly.assembly.actions import designators_json
    from owlassembly.validator import validate_final
    data = p.to_json()
    data["actions"] = designators_json(p)
    report = validate_final(p.kb, data)
    assert report.valid, report.lines()
    return report.valid


def test_generated_text_is_knowrob_modelling():
    text, target, strategy = knowrob_wide(4)
    assert target == namespace(4) + "Screw4FixedOnBase" and strategy == STRATEGY
    assert "owl:imports <package://knowrob_assembly/owl/battat_airplane_test.owl>" in text
    # one `usesConnection exactly 1 (C_4 and linksAssemblage some A_i)` restriction per child
    assert text.count("owl:onProperty knowrob_assembly:linksAssemblage ; owl:someValuesFrom") == 3
    assert text.count('owl:qualifiedCardinality "4"^^xsd:nonNegativeInteger ; owl:onClass w:WideBaseThread') == 1
    assert text.count(" a w:WideScrew , owl:NamedIndividual") == 4
    with pytest.raises(ValueError):
        knowrob_wide(0)


@pytest.mark.parametrize("n", [3, 8])
def test_knowrob_wide_plans_complete_and_validated(knowrob_dir, n):
    kb, target, strategy = knowrob_wide_kb(n, knowrob_dir)
    p = plan(kb, target, strategy=strategy)
    assert p.complete, p.verdict()
    assert _validated(p)
    assert len(p.steps) == 3 * n            # per screw: decompose connection, assemblage; integrate thread
    assert len(p.created) >= 2 * n          # n assemblages and n connections
    # the plane world next to it is undisturbed: its body still plans complete in the same knowledge base
    kb2, _t, _s = knowrob_wide_kb(n, knowrob_dir)
    q = plan(kb2, KNOWROB_TARGET, strategy=strategy)
    assert q.complete and _validated(q)


def test_knowrob_wide_with_a_screw_missing_is_incomplete(knowrob_dir):
    kb, target, strategy = knowrob_wide_kb(4, knowrob_dir, screws=3)
    assert not plan(kb, target, strategy=strategy).complete


def test_growth_bench_wide_knowrob(knowrob_dir, monkeypatch, capsys):
    """`owlassembly bench growth --shape wide-knowrob`: a fresh process per run, every plan complete."""
    from owlassembly.bench import growth
    from owlassembly.cli import main
    assert "wide-knowrob" in growth.SHAPES
    monkeypatch.setenv("OWLASSEMBLY_KNOWROB", str(knowrob_dir))   # the worker process finds the files
    assert main(["bench", "growth", "--shape", "wide-knowrob", "--sizes", "2,4", "--quiet"]) == 0
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.startswith("| wide-knowrob")]
    assert len(rows) == 2 and all(line.rstrip().endswith("| yes |") for line in rows), out
    rec = growth.run_once("wide-knowrob", 3)
    assert rec["complete"] and rec["steps"] == 9 and rec["shape"] == "wide-knowrob"
    assert set(rec) == set(growth.run_once("wide", 3))


def test_a_generated_text_is_written_once_where_its_closure_is_cached(tmp_path, monkeypatch):
    """load_text puts the text at a path named by its hash under the cache directory, so the
    second load of the same text is a closure-cache hit; a file that does not hold the text (a
    partial write, an edit) is written again, never loaded as it is."""
    from owlassembly.models import knowrob_wide as W

    monkeypatch.setenv("OWLASSEMBLY_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("OWLASSEMBLY_CACHE", raising=False)
    with W._text_file("first text", "p.ttl") as a, W._text_file("first text", "p.ttl") as b:
        assert a == b and a.startswith(str(tmp_path / "generated"))
    with open(a, "w", encoding="utf-8") as fh:
        fh.write("edited")
    with W._text_file("first text", "p.ttl") as c:
        assert c == a and Path(c).read_text(encoding="utf-8") == "first text"
    with W._text_file("other text", "p.ttl") as d:
        assert d != a
    monkeypatch.setattr(W, "MAX_GENERATED", 1)
    with W._text_file("third text", "p.ttl") as e:
        assert Path(e).read_text(encoding="utf-8") == "third text"
    assert len(list((tmp_path / "generated").iterdir())) == 1
    monkeypatch.setenv("OWLASSEMBLY_CACHE", "0")
    with W._text_file("first text", "p.ttl") as f:
        assert not f.startswith(str(tmp_path)) and Path(f).read_text(encoding="utf-8") == "first text"
