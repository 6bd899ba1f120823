"""Repairing a plan in place when a part it uses vanishes (issue 17: replanning latency; paper §9,
taking back decisions): a spare of the same types takes the part's place in the connections that
needed it, every other decision stays, and the result counts as complete only when the model and
the independent validator agree; otherwise the executive takes back every unexecuted decision and
replans, as before."""

from __future__ import annotations

from pathlib import Path

import pytest

from owlassembly.assembly.actions import plan_actions
from owlassembly.errors import PlanningError
from owlassembly.loop import ActionRequest, AssemblyTask, simulate
from owlassembly.loop import executive as executive_module
from owlassembly.loop.repair import check_remaining, remaining_plan_json
from owlassembly.models.sources import bundled_product, load_source, require_target
from owlassembly.validator import Report, Violation

ROOT = Path(__file__).resolve().parents[2]
#: products whose plan is complete from the start (table_three_bolts lacks a bolt: see below)
PRODUCTS = ["plane", "car", *(str(p) for p in sorted((ROOT / "docs/examples").glob("*.yaml"))
                              if p.stem != "table_three_bolts"),
            *(str(ROOT / "tests/products" / n) for n in ("chain.yaml", "diamond.yaml", "gearbox.yaml", "table.yaml"))]


def _task(product: str) -> AssemblyTask:
    loaded = bundled_product(product) if not product.endswith(".yaml") else load_source([product])
    return AssemblyTask(loaded.kb, require_target(loaded), strategy=loaded.strategy)


def _decisions(t: AssemblyTask) -> dict:
    """Every planned assemblage with its connection and that connection's parts."""
    m = t.model
    return {a: (m.connection(a), tuple(m.connection_parts(m.connection(a))) if m.connection(a) else ())
            for a in t.scope}


def _spare_then_vanish(t: AssemblyTask, name: str = "Spare"):
    """A spare of the type the next action moves appears; then the moved part vanishes."""
    req = t.next_action()
    assert isinstance(req, ActionRequest)
    mobile = req.action.mobile
    t.perceive({"kind": "part-appeared", "part": name, "type": t.kb.text(req.action.mobile_type)})
    before = _decisions(t)
    res = t.perceive({"kind": "part-vanished", "part": t.kb.text(mobile)})
    return mobile, before, res


def test_the_validator_agrees_with_the_executive_at_every_step_of_a_run():
    t = _task("plane")
    while True:
        report = check_remaining(t)
        assert report.valid and report.complete, report.lines()
        req = t.next_action()
        if not isinstance(req, ActionRequest):
            assert req.done
            break
        t.report(req.id, True)


def test_a_used_part_that_vanishes_is_replaced_in_place_on_the_plane():
    t = _task("plane")
    replans = t.replans
    mobile, before, res = _spare_then_vanish(t)
    spare = t.kb.iri("plane:Spare")
    assert res.replanned and "plan repaired" in res.message, res.message
    assert t.repairs == 1 and t.replans == replans + 1 and t.plan.complete
    after = _decisions(t)
    # the same assemblages and connections; only the vanished part's place is taken by the spare
    assert after.keys() == before.keys()
    for a, (c, parts) in before.items():
        assert after[a][0] == c
        assert set(after[a][1]) == {spare if p == mobile else p for p in parts}
    assert any(spare in parts for _c, parts in after.values())
    req = t.next_action()
    assert isinstance(req, ActionRequest) and spare in (req.action.mobile, *req.action.fixed)
    report = check_remaining(t)
    assert report.valid and report.complete
    # the repaired plan's designators (GET /tasks/{id}/plan, queries on the planned state) are
    # those of every assemblage still to build, the spare among their parts
    acts = plan_actions(t.plan)
    assert {a.assemblage for a in acts} == {a for a in t.scope if not t.model.established(a)}
    assert any(spare in (a.mobile, *a.fixed) for a in acts)
    ok, lines = simulate(t, None, seed=0)
    assert ok, "\n".join(lines)


@pytest.mark.parametrize("product", PRODUCTS, ids=lambda p: Path(p).stem)
def test_repair_on_other_products_runs_to_the_end(product):
    t = _task(product)
    # a used part vanishes at the start, and again after two actions
    for k in range(2):
        req = t.next_action()
        if not isinstance(req, ActionRequest):
            break
        mobile, before, res = _spare_then_vanish(t, f"Spare{k}")
        assert res.replanned
        if "plan repaired" in res.message:
            assert _decisions(t).keys() == before.keys()
        assert t.plan.complete, t.plan.verdict()
        for _ in range(2):
            req = t.next_action()
            if isinstance(req, ActionRequest):
                t.report(req.id, True)
    assert t.repairs >= 1, [e.text for e in t.timeline if e.kind == "repair"]
    ok, lines = simulate(t, None, seed=0)
    assert ok, "\n".join(lines)


def test_an_incomplete_plan_is_not_repaired_in_place():
    """With a bolt short the plan is incomplete: a vanished part cannot be patched over, the task
    replans (and stays incomplete, with an honest verdict)."""
    t = _task(str(ROOT / "docs/examples/table_three_bolts.yaml"))
    assert not t.plan.complete
    _mobile, _before, res = _spare_then_vanish(t)
    assert res.replanned and "plan repaired" not in res.message and t.repairs == 0


def test_without_a_spare_the_executive_replans_from_scratch():
    t = _task("plane")
    req = t.next_action()
    assert isinstance(req, ActionRequest)
    res = t.perceive({"kind": "part-vanished", "part": t.kb.text(req.action.mobile)})
    assert res.replanned and "plan repaired" not in res.message and "taken back" in res.message
    assert t.repairs == 0
    assert any(e.kind == "repair" and "no repair in place" in e.text for e in t.timeline)


def test_the_repair_is_taken_back_when_the_validator_disagrees(monkeypatch):
    """The validator is the gate: a report with a violation makes the repair fall back to the full
    replan, with the substitution undone."""
    def disagree(task, asserted=(), retracted=()):
        return Report(False, [Violation("restriction", "x", "made up for the test")], True, [])

    monkeypatch.setattr(executive_module, "check_remaining", disagree)
    t = _task("plane")
    mobile, _before, res = _spare_then_vanish(t)
    assert res.replanned and "plan repaired" not in res.message and t.repairs == 0
    assert any("the validator disagrees" in e.text for e in t.timeline if e.kind == "repair")
    assert t.plan.complete and mobile not in {p for a in t.scope for p in t.model.parts(a)}
    ok, lines = simulate(t, None, seed=0)
    assert ok, "\n".join(lines)


def test_the_remaining_plan_json_names_the_repair_and_every_action_left():
    t = _task("car")
    req = t.next_action()
    t.report(req.id, True)
    data = remaining_plan_json(t)
    pending = [a for a in t.scope if not t.model.established(a)]
    assert data["complete"] is True and len(data["actions"]) == len(pending)
    assert {a["assemblage"] for a in data["actions"]} == {t.kb.text(a) for a in pending}
    assert data["steps"] == [{"index": 1, "kind": "repair", "asserted": [], "retracted": []}]


def test_repair_is_deterministic():
    def run():
        t = _task("plane")
        _spare_then_vanish(t)
        ok, lines = simulate(t, None, seed=3)
        return ok, lines, [(e.kind, e.text) for e in t.timeline]

    assert run() == run()


@pytest.mark.parametrize("faults", ["vanish=Bolt_1@3,spare=plane:Bolt", "missing=Bolt_2,spare=plane:Bolt+plane:Bolt",
                                    "slip=0.2,vanish=Bolt_3@1,spare=plane:Bolt"])
def test_the_simulated_cell_with_faults_finishes_with_repairs(faults):
    t = _task("plane")
    ok, lines = simulate(t, faults, seed=1)
    assert ok, "\n".join(lines)
    assert t.repairs >= 1, "\n".join(lines)


def test_a_check_that_cannot_run_falls_back_to_the_full_replan(monkeypatch):
    def broken(task, asserted=(), retracted=()):
        raise PlanningError("no movable part (made up for the test)")

    monkeypatch.setattr(executive_module, "check_remaining", broken)
    t = _task("car")
    _mobile, _before, res = _spare_then_vanish(t)
    assert res.accepted and res.replanned and t.repairs == 0 and t.plan.complete
    assert any("the check could not run" in e.text for e in t.timeline if e.kind == "repair")
