"""Smoke tests of the Figure 7 harness (small n, one repetition; the real runs are in benchmarks/)."""

from __future__ import annotations

import json

import pytest

from optional_extras import need
from owlassembly.bench import add_distractors, part_types
from owlassembly.bench import harness as H
from owlassembly.kb import KnowledgeBase

AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"


@pytest.fixture
def airplane(knowrob_dir):
    kb = KnowledgeBase.from_files([knowrob_dir / AIRPLANE], [knowrob_dir])
    _ = kb.tbox
    return kb


def test_part_types_match_the_papers_triple_range(airplane):
    types = part_types(airplane, H.KNOWROB_NS)
    names = {t.name for t in types}
    assert {"PlaneChassis", "PlaneUpperBody", "BattatBolt", "BattatNut", "PlaneRearWheelLeft"} <= names
    assert not names & {"BattatBoltHolder", "BattatPlaneBody", "PlaneRearWheel", "WoodenPlate"}
    # the paper: "from 8 up to 29 triples for each of the asserted parts"
    assert min(t.triples for t in types) == 8 and max(t.triples for t in types) == 29


def test_distractors_are_added_after_the_data_and_counted(airplane):
    kb = airplane
    before, first = len(kb.store), next(iter(kb.store.subjects(kb.RDF_TYPE, kb.iri("bt:BattatBolt"))))
    rep = add_distractors(kb, 50, seed=3, types=part_types(kb, H.KNOWROB_NS))
    assert len(rep.parts) == 50 and sum(rep.by_type.values()) == 50
    assert rep.triples == len(kb.store) - before
    by_name = {t.name: t for t in part_types(kb, H.KNOWROB_NS)}
    assert rep.triples == sum(by_name[k].triples * v for k, v in rep.by_type.items())
    # original parts keep coming first; distractors carry their affordances
    assert next(iter(kb.store.subjects(kb.RDF_TYPE, kb.iri("bt:BattatBolt")))) == first
    has_aff = kb.iri("ka:hasAffordance")
    assert all(len(kb.store.objects(p, has_aff)) >= 2 for p in rep.parts)


def test_distractors_are_all_or_nothing(airplane):
    kb = airplane
    n_triples = len(kb.store)
    add_distractors(kb, 5, seed=9, types=part_types(kb, H.KNOWROB_NS))
    n2, t2 = len(kb.store), len(kb.terms)
    assert n2 > n_triples
    with pytest.raises(ValueError, match="exists already"):
        add_distractors(kb, 10, seed=9, types=part_types(kb, H.KNOWROB_NS))  # same IRIs again
    assert (len(kb.store), len(kb.terms)) == (n2, t2)


def test_store_add_bulk_rolls_back_on_error():
    from owlassembly.store import TripleStore
    st = TripleStore()
    st.add(1, 2, 3)

    def gen():
        yield (4, 5, 6)
        yield (1, 2, 3)  # already there: not counted
        yield (7, 5, 6)
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError):
        st.add_bulk(gen())
    assert list(st.match()) == [(1, 2, 3)] and len(st) == 1
    assert st.add_bulk([(4, 5, 6), (1, 2, 3), (7, 5, 6)]) == 2
    assert list(st.subjects(5, 6)) == [4, 7] and len(st) == 3


@pytest.mark.slow
def test_distractor_run_record(knowrob_dir):
    rec = H.run_distractors_once("knowrob", 200, seed=1, knowrob=knowrob_dir, freeze_gc=False)
    assert rec["complete"] and rec["n"] == 200 and rec["distractor_triples"] > 200 * 8
    assert {"triples", "load_s", "plan_s", "steps", "transactions", "signature", "peak_rss_mb"} <= set(rec)
    names = {row[0] for row in rec["signature"]}
    assert {"BattatPlaneBody", "RearWingFixedOnBody", "FrontWingsFixedOnBody"} <= names


def test_bundled_plane_distractor_run():
    rec = H.run_distractors_once("plane", 100, seed=1, freeze_gc=False)
    assert rec["complete"] and rec["part_types"] > 5


def test_goal_classes_of_the_airplane(airplane):
    goals = {g.rsplit("#", 1)[1] for g in H.goal_classes(airplane, H.KNOWROB_NS)}
    assert len(goals) == 23
    assert {"BattatPlaneBody", "BottomWingOnChassis", "PropellerFixedOnMotorGrill"} <= goals
    assert not goals & {"BattatPlaneAssemblage", "BattatPlanePartOnHolder"}


@pytest.mark.slow
def test_cli_bench_distractors_and_goals(knowrob_dir, tmp_path, capsys):
    from owlassembly.cli import main
    out = tmp_path / "d.json"
    rc = main(["bench", "distractors", "--sizes", "0,20", "--repeat", "1", "--in-process", "--quiet",
               "--no-gc-freeze", "--knowrob", str(knowrob_dir), "--json", str(out)])
    assert rc == 0
    table = capsys.readouterr().out
    assert "| knowrob | 20 |" in table
    data = json.loads(out.read_text())
    assert [r["n"] for r in data["records"]] == [0, 20] and all(r["identical"] for r in data["records"])
    assert data["meta"]["machine"]["nproc"]
    rc = main(["bench", "goals", "--repeat", "1", "--quiet", "--knowrob", str(knowrob_dir),
               "--goals", "bt:BottomWingOnChassis,bt:RearWingWithRightWheel"])
    assert rc == 0
    assert "BottomWingOnChassis" in capsys.readouterr().out


@pytest.mark.slow
def test_plot_draws_both_panels(tmp_path):
    need("matplotlib")
    from owlassembly.bench.plot import plot_figure7
    recs = [{"bench": "distractors", "model": "knowrob", "n": n, "plan_s": 0.03, "complete": True, "identical": True}
            for n in (0, 100)]
    recs += [{"bench": "goals", "model": "knowrob", "goal": "G", "transactions": 4, "plan_s": 0.004, "complete": True}]
    path = plot_figure7(recs, str(tmp_path / "f.png"))
    assert (tmp_path / "f.png").stat().st_size > 10000 and path.endswith("f.png")


@pytest.mark.slow
def test_pddl_baseline_solves_small():
    need("unified_planning")
    need("up_fast_downward")
    from owlassembly.bench.pddl import run_pddl_once
    rec = run_pddl_once("knowrob", 10, seed=1, timeout=120)
    assert rec["solved"] and rec["plan_length"] == rec["slots"] + rec["connections"]


@pytest.mark.slow
def test_growth_bench_plans_generated_products(capsys):
    """`owlassembly bench growth`: each (shape, N) in a fresh process, a table with every run complete."""
    from owlassembly.cli import main
    assert main(["bench", "growth", "--shape", "wide,deep,mixed", "--sizes", "3", "--quiet"]) == 0
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.startswith(("| wide", "| deep", "| mixed"))]
    assert len(rows) == 3 and all(line.rstrip().endswith("| yes |") for line in rows), out
    assert main(["bench", "growth", "--shape", "tall", "--sizes", "3", "--quiet"]) == 2


@pytest.mark.slow
def test_out_of_memory_is_a_clear_error(tmp_path):
    """A product too large for the memory the process may use: exit 1 and a message, no traceback."""
    import resource
    import subprocess
    import sys

    from owlassembly.models import ontology_path
    from owlassembly.models.generate import compile_spec, wide

    path = tmp_path / "wide.ttl"
    path.write_text(compile_spec(wide(1500)), encoding="utf-8")
    target = wide(1)["product"]["namespace"].replace("Wide1", "Wide1500") + "PanelWithScrew1500"

    def limit() -> None:  # 400 MiB of address space: enough to start, not to plan 1,500 screws
        resource.setrlimit(resource.RLIMIT_AS, (400 * 2**20, 400 * 2**20))

    res = subprocess.run([sys.executable, "-m", "owlassembly", "plan", str(path), ontology_path("agenda"),
                          "--target", target],
                         capture_output=True, text=True, timeout=600, preexec_fn=limit)
    assert res.returncode == 1, res.stderr[-2000:]
    assert "out of memory" in res.stderr
    assert "Traceback" not in res.stderr
