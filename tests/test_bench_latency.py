"""`owlassembly bench loop` and `bench service` run and report (no timing is asserted)."""

from __future__ import annotations

import json

import pytest


def test_loop_bench_measures_each_event_kind(tmp_path, capsys):
    from owlassembly.cli import main
    out = tmp_path / "loop.json"
    assert main(["bench", "loop", "--product", "car", "--samples", "10", "--json", str(out)]) == 0
    table = capsys.readouterr().out
    assert "| car | all | 10 |" in table and "| car | pose-changed |" in table
    recs = json.loads(out.read_text())["records"]
    assert len(recs) == 10 and all(r["cpu_s"] >= 0 and r["wall_s"] > 0 for r in recs)
    assert {r["event"] for r in recs} == {"part-appeared", "pose-changed", "part-vanished", "used-part-vanished"}
    # a complete plan is left alone by a spare and by a part it does not use; a used part replans
    assert all(r["replanned"] == (r["event"] == "used-part-vanished") for r in recs)


@pytest.mark.slow
def test_service_bench_runs_cycles_over_http(tmp_path, capsys):
    from owlassembly.cli import main
    out = tmp_path / "service.json"
    assert main(["bench", "service", "--product", "car", "--tasks", "2", "--duration", "2", "--json", str(out)]) == 0
    rec = json.loads(out.read_text())["records"][0]
    assert rec["cycles"] > 0 and rec["p95_ms"] >= rec["median_ms"] > 0 and rec["tasks"] == 2
    assert "| car | 2 |" in capsys.readouterr().out
