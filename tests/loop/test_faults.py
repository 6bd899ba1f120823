"""The executive under faults (issue 12): transient failures are retried, every replaceable part
can be replaced, every fault kind of ``simulate --help`` ends with an honest account.

Finished runs are checked with the independent validator (``owlassembly.validator``) on the final
state: the product is an instance of the target, no affordance or connection is used twice, no
assemblage the goal requires is left unestablished. Robustness rates over many seeds are measured
by ``owlassembly bench faults``, not here.
"""

from __future__ import annotations

import json
import re

import pytest

from owlassembly.cli import main
from owlassembly.kb import KnowledgeBase
from owlassembly.loop import AssemblyTask, FaultSpec, NoAction, simulate
from owlassembly.loop.failures import DetachAction
from owlassembly.models.sources import bundled_product
from owlassembly.validator import validate_plan

#: ``make test-slow`` (CI runs it after ``make test``): the rest of the matrices below; ``make test``
#: keeps one case of each kind of check (every fault kind on the car, one replacement per test)
SLOW = pytest.mark.slow


def _task(product="plane", **kw):
    kb, target, strategy = bundled_product(product)
    return AssemblyTask(kb, target, strategy=strategy, **kw)


def _knowrob_task(knowrob_dir, **kw):
    kb = KnowledgeBase.from_files([knowrob_dir / "knowrob_assembly/owl/battat_airplane_test.owl"], [knowrob_dir])
    return AssemblyTask(kb, "bt:BattatPlaneBody", **kw)


def _run(t, faults, seed=0):
    cells: list = []
    ok, lines = simulate(t, faults, seed=seed, cell_out=cells)
    return ok, lines, cells[0]


def _final_violations(t) -> list[str]:
    kb = t.kb
    rep = validate_plan(kb, {"target": kb.text(t.plan.target), "root": kb.text(t.root), "complete": True,
                             "steps": []})
    return [f"{v.code}: {v.message}" for v in rep.violations]


def _used_parts(t) -> set[str]:
    return {t.kb.name(p) for a in t.scope for p in t.model.parts(a)}


def _assert_finished(t, ok, lines):
    assert ok, "\n".join(lines) + "\n" + t.account()
    assert t.account().startswith("finished")
    assert _final_violations(t) == []


# ------------------------------------------------------------------ transient failures
@pytest.mark.parametrize("product,seed", [("plane", 11), pytest.param("plane", 5, marks=SLOW), ("car", 2),
                                          pytest.param("car", 7, marks=SLOW)])
def test_slips_on_the_only_usable_part_are_retried_to_the_end(product, seed):
    """The issue's repro (plane, seed 11, slip 0.3) gave up on Bolt_5 after three slips; slips are
    transient, so the run finishes, no part is avoided without an alternative."""
    t = _task(product)
    ok, lines, cell = _run(t, "slip=0.3", seed)
    _assert_finished(t, ok, lines)
    assert cell.outcomes["grasp-slip"] > 0 or seed != 11
    for p in t.avoided:   # only ever avoided with a replacement: the car's two bodies
        assert t.kb.name(p) in ("CoupeBody_1", "CabrioBody_1") and t.kb.name(p) not in _used_parts(t)


def test_issue_repro_slips_counted_and_budget_respected():
    t = _task()
    ok, lines, cell = _run(t, "slip=0.3", 11)
    assert ok
    s = cell.summary(ok)
    slips = sum(1 for r in cell.records if r["kind"] == "action" and r["outcome"] == "grasp-slip")
    assert s["failures"] == {"grasp-slip": slips} and s["failed_attempts"] == slips
    assert max(r["retries"] for r in cell.records if r["kind"] == "action") <= t.max_retries


def test_per_action_budget_gives_an_honest_account():
    """slip=1: nothing ever succeeds; the first action's part has no alternative, the executive
    stops after --max-retries retries and says exactly that."""
    t = _task(max_retries=3)
    ok, lines, cell = _run(t, "slip=1")
    assert not ok
    acc = t.account()
    m = re.match(r"not finished: (\w+): 4 grasp slips, no other (\w+); gave up after the retry budget", acc)
    assert m, acc
    assert "missing" not in acc and "no free" not in acc
    slipped = [r for r in cell.records if r["kind"] == "action" and r["part"].endswith("#" + m.group(1))]
    assert len(slipped) == 4 and all(r["outcome"] == "grasp-slip" for r in slipped)
    assert t.gave_up and not t.avoided


def test_per_task_budget_stops_the_run():
    t = _task(retry_budget=5)
    ok, lines, cell = _run(t, "slip=0.5", 3)
    assert not ok
    acc = t.account()
    assert "retry budget is spent (6 failed attempts, --retry-budget 5)" in acc, acc
    assert sum(t.failure_kinds.values()) == 6


def test_suspect_part_is_exchanged_only_for_an_equivalent_one():
    """The car accepts either body: a body that slipped with every grasp is exchanged; a wheel
    (all four are needed) never is, however often it slips. (The plan takes CabrioBody_1, the
    first of the two interchangeable bodies in IRI order: ontology/order.py.)"""
    t = _task("car", max_retries=6)
    kb = t.kb
    slipped: dict[str, int] = {}
    while True:
        req = t.next_action()
        if isinstance(req, NoAction):
            break
        name = kb.name(req.action.mobile)
        if name in ("CabrioBody_1", "Wheel_2") and slipped.get(name, 0) < 5:
            slipped[name] = slipped.get(name, 0) + 1
            t.report(req.id, False, {"reason": "grasp-slip"})
        else:
            t.report(req.id, True)
    assert t.done(), t.account()
    used = _used_parts(t)
    assert "CoupeBody_1" in used and "CabrioBody_1" not in used and kb.iri("car:CabrioBody_1") in t.avoided
    assert slipped["CabrioBody_1"] == t.suspect_after
    assert "Wheel_2" in used and slipped["Wheel_2"] == 5
    assert _final_violations(t) == []


def test_least_failed_grasp_is_tried_first():
    t = _task()
    kb = t.kb
    # the bottom wing has two grasps (left and right)
    req = t.next_action()
    assert kb.name(req.action.mobile) == "BottomWing_1"
    g1 = req.action.grasp.affordance
    t.report(req.id, False, {"reason": "grasp-slip"})
    req2 = t.next_action()
    assert req2.action.mobile == req.action.mobile and req2.attempt == 2
    assert req2.action.grasp.affordance != g1


def test_back_off_lets_other_ready_actions_go_first():
    t = _task()
    req = t.next_action()
    for _ in range(2):
        t.report(req.id, False, {"reason": "grasp-slip"})
        nxt = t.next_action()
        if nxt.action.assemblage != req.action.assemblage:
            break
        req = nxt
    assert nxt.action.assemblage != req.action.assemblage
    assert nxt.attempt == 1


# ------------------------------------------------------------------ replacing parts
PLANE_HUBS = ["UpperBody_1", "UnderBody_1", "MotorGrill_1", "Chassis_1", "RearWing_1"]
PLANE_LEAVES = ["Bolt_1", "Nut_2", "FrontWheel_1", "Window_1", "StraightWing_1"]
CAR_PARTS = ["Chassis_1", "Axle_1", "Axle_2", "Wheel_1", "Wheel_4", "Seat_1", "CoupeBody_1"]


def _cls(t, name):
    p = t.kb.iri(f"{t.kb.text(t.root).rsplit('#', 1)[0]}#{name}")
    return t.kb.text(t._type_id(p))


def _points(t):
    n = len(t.order)
    return {"start": 0, "middle": n // 2, "late": n - 2}


def _replace(product, kind, part, point):
    t = _task(product)
    at = _points(t)[point]
    ok, lines, cell = _run(t, f"spare={_cls(t, part)},{kind}={part}@{at}")
    _assert_finished(t, ok, lines)
    assert part not in _used_parts(t)
    return t, cell, at


def _cases(parts, points, fast):
    """(part, point) pairs; all but the ``fast`` one run in ``make test-slow``."""
    return [pytest.param(part, point, marks=() if (part, point) == fast else SLOW)
            for part in parts for point in points]


@pytest.mark.parametrize("part,point", _cases(PLANE_HUBS, ["start", "middle", "late"], ("UpperBody_1", "middle")))
def test_plane_hub_found_defective_is_taken_out_and_replaced(part, point):
    t, cell, at = _replace("plane", "defective", part, point)
    _check_detaches(t, cell, part, at)


@pytest.mark.parametrize("part,point", _cases(PLANE_LEAVES, ["middle", "late"], ("Nut_2", "middle")))
def test_plane_leaf_found_defective_is_replaced(part, point):
    t, cell, at = _replace("plane", "defective", part, point)
    _check_detaches(t, cell, part, at)


@pytest.mark.parametrize("part", [pytest.param(p, marks=() if p == "UpperBody_1" else SLOW)
                                  for p in [*PLANE_HUBS, "Bolt_1", "Nut_1", "RearWheel_2"]])
def test_plane_part_vanishing_mid_run_is_replaced_by_the_spare(part):
    _replace("plane", "vanish", part, "middle")


@pytest.mark.parametrize("kind", ["vanish", "defective"])
@pytest.mark.parametrize("part,point", [
    pytest.param(part, point, marks=() if (point == "middle" and part in ("Chassis_1", "Wheel_1", "CoupeBody_1"))
                 else SLOW) for part in CAR_PARTS for point in ["start", "middle", "late"]])
def test_car_parts_are_replaced(part, point, kind):
    t, cell, at = _replace("car", kind, part, point)
    if kind == "defective":
        _check_detaches(t, cell, part, at)


def _check_detaches(t, cell, part, at):
    """Detach designators only where needed: exactly the connections that joined the defective part
    when it was found defective, last established first, and nothing else."""
    acts = [r for r in cell.records if r["kind"] == "action"]
    built = [r for r in acts[:at] if r["outcome"] == "ok" and f"[name: '{part}']" in r["designator"]]
    detached = [r for r in acts if r["type"] == "Detach"]
    assert len(detached) == len(built)
    assert [r["assemblage"] for r in detached] == [r["assemblage"] for r in reversed(built)]
    assert all(r["part"].endswith("#" + part) for r in detached)


@pytest.mark.slow
def test_no_stale_or_duplicate_assemblages_after_a_hub_is_replaced():
    t, _cell, _at = _replace("plane", "vanish", "UpperBody_1", "late")
    m, kb = t.model, t.kb
    types = [kb.name(t._type_id(a)) for a in t.scope]
    # one assemblage per assemblage type of the plane (each is built once)
    assert len(types) == len(set(types)) == 18
    assert all(m.established(a) for a in t.scope)


def test_defective_part_without_spare_is_reported_not_missing():
    t = _task()
    ok, lines, cell = _run(t, "defective=UpperBody_1@14")   # after it is built in (action 13)
    assert not ok
    acc = t.account()
    assert "no UpperBody is left" in acc and "UpperBody_1 is defective" in acc, acc
    assert any(r["type"] == "Detach" for r in cell.records if r["kind"] == "action")


# ------------------------------------------------------------------ every fault kind, three products
PLANE_CASES = [
    ("missing=Bolt_2", False, ["no Bolt is left", "Bolt_2 vanished"]),
    ("missing=Bolt_2,spare=plane:Bolt", True, []),
    ("vanish=Bolt_1@0", False, ["no Bolt is left", "Bolt_1 vanished"]),
    ("vanish=UpperBody_1@10,spare=plane:UpperBody", True, []),
    ("missing=Bolt_2,appear=Bolt_6:plane:Bolt@20", True, []),
    ("variant=StraightWing_1:plane:BacksweptWing", True, []),
    ("retype=StraightWing_1:plane:BacksweptWing@3", True, []),
    ("retype=Bolt_3:plane:Nut@2", False, ["no Bolt is left", "Bolt_3 turned out to be a Nut"]),
    ("defective=Window_1@15,spare=plane:Window", True, []),
    ("detach=Bolt_1@12", True, []),
    ("detach=Chassis_1@6", True, []),
    ("move=UpperBody_1@5", True, []),
    ("delay=2,vanish=Bolt_4@5,spare=plane:Bolt", True, []),
    ("slip=0.3,vanish=MotorGrill_1@8,spare=plane:MotorGrill", True, []),
]
CAR_CASES = [
    ("missing=Wheel_2", False, ["no Wheel is left", "Wheel_2 vanished"]),
    ("missing=Axle_1,spare=car:Axle", True, []),
    ("vanish=Axle_2@0", False, ["no Axle is left", "Axle_2 vanished"]),
    ("vanish=Chassis_1@3,spare=car:Chassis", True, []),
    ("missing=Wheel_2,appear=Wheel_9:car:Wheel@3", True, []),
    ("variant=CoupeBody_1:car:CabrioBody", True, []),
    ("retype=Wheel_1:car:Seat@2", False, ["no Wheel is left", "Wheel_1 turned out to be a Seat"]),
    ("retype=CoupeBody_1:car:CabrioBody@1", True, []),
    ("defective=Axle_1@4,spare=car:Axle", True, []),
    ("detach=Wheel_1@3", True, []),
    ("move=Axle_1@2", True, []),
    ("delay=1,vanish=Wheel_3@2,spare=car:Wheel", True, []),
    ("slip=0.5,defective=Seat_1@5,spare=car:Seat", True, []),
]


@pytest.mark.parametrize("faults,finishes,account",
                         # every fault kind is in CAR_CASES: the plane's cases run in ``make test-slow``
                         [pytest.param(*c, marks=SLOW) for c in PLANE_CASES] + [("car:" + f, x, a) for f, x, a in CAR_CASES])
def test_every_fault_kind_on_the_bundled_products(faults, finishes, account):
    product = "plane"
    if faults.startswith("car:"):
        product, faults = "car", faults[4:]
    t = _task(product)
    ok, lines, cell = _run(t, faults, seed=1)
    acc = t.account()
    if finishes:
        _assert_finished(t, ok, lines)
    else:
        assert not ok and acc.startswith("not finished: "), acc
        for text in account:
            assert text in acc, acc
        assert "gave up" not in acc
    perceptions = [r for r in cell.records if r["kind"] == "perception"]
    assert all(r["accepted"] for r in perceptions), perceptions
    kinds = {k.split("=")[0] for k in faults.split(",")} - {"slip", "missing", "variant", "spare", "delay"}
    assert len(perceptions) >= len(kinds)


KNOWROB_CASES = [
    ("slip=0.3", 3, True, []),
    ("slip=0.5", 4, True, []),
    ("missing=BattatBolt_3", 0, True, []),
    ("vanish=BattatBolt_2@4,spare=bt:BattatBolt", 0, True, []),
    ("defective=PlaneUpperBody_1@5,spare=bt:PlaneUpperBody", 0, True, []),
    ("defective=PlaneChassis_1@6,spare=bt:PlaneChassis", 0, True, []),
    ("detach=BattatBolt_2@6", 0, True, []),
    ("move=PlaneUpperBody_1@2", 0, True, []),
    ("appear=Extra:bt:BattatBolt@3,missing=BattatBolt_4", 0, True, []),
    ("delay=2,vanish=BattatBolt_3@2,spare=bt:BattatBolt", 0, True, []),
    ("retype=PlaneTopWing_1:bt:PlaneWindow@2", 0, False, ["no PlaneTopWing is left",
                                                          "PlaneTopWing_1 turned out to be a PlaneWindow"]),
    ("vanish=PlaneUpperBody_1@3", 0, False, ["no PlaneUpperBody is left", "PlaneUpperBody_1 vanished"]),
]


@pytest.mark.parametrize("faults,seed,finishes,account",
                         [pytest.param(*c, marks=() if c[0] == "vanish=PlaneUpperBody_1@3" else SLOW)
                                  for c in KNOWROB_CASES])
def test_every_fault_kind_on_the_knowrob_plane(knowrob_dir, faults, seed, finishes, account):
    t = _knowrob_task(knowrob_dir)
    ok, lines, _cell = _run(t, faults, seed)
    if finishes:
        _assert_finished(t, ok, lines)
    else:
        acc = t.account()
        assert not ok, "\n".join(lines)
        for text in account:
            assert text in acc, acc


@pytest.mark.slow
def test_impossible_fault_exits_3_naming_the_missing_part_type(capsys):
    """The only free bolt for a connection vanishes (all five are needed): exit 3 and an account
    that names the part type."""
    assert main(["simulate", "--product", "plane", "--faults", "vanish=Bolt_5@0"]) == 3
    out = capsys.readouterr().out
    last = [x for x in out.splitlines() if x.startswith("not finished")]
    assert last and "no Bolt is left" in last[0] and "Bolt_5 vanished" in last[0], out


# ------------------------------------------------------------------ CLI: checks, budgets, JSON
@pytest.mark.parametrize("faults,needle", [
    ("missing=NoSuchPart", "unknown part 'NoSuchPart'"),
    ("vanish=Nope@2", "unknown part 'Nope'"),
    ("defective=Nope@1", "unknown part 'Nope'"),
    ("retype=Bolt_1:plane:NoClass@1", "unknown class 'plane:NoClass'"),
    ("spare=plane:NoClass", "unknown class 'plane:NoClass'"),
    ("slip=2", "from 0 to 1"),
    ("slip=-0.1", "from 0 to 1"),
    ("slip=abc", "from 0 to 1"),
    ("vanish=Bolt_1@x", "integer >= 0"),
    ("vanish=Bolt_1", "vanish=PART@N"),
    ("appear=Bolt_9@3", "appear=PART:CLASS@N"),
    ("levitate=Bolt_1", "unknown fault 'levitate'"),
])
def test_bad_fault_specs_exit_2_with_the_reason(capsys, faults, needle):
    assert main(["simulate", "--product", "plane", "--faults", faults]) == 2
    captured = capsys.readouterr()
    assert needle in captured.err and "Traceback" not in captured.err
    assert captured.out == ""


def test_appearing_part_may_be_named_by_later_faults():
    spec = FaultSpec.parse("appear=Bolt_9:plane:Bolt@0,vanish=Bolt_9@3")
    spec.check(_task())


@pytest.mark.slow
def test_budgets_on_the_command_line(capsys):
    assert main(["simulate", "--faults", "slip=1", "--max-retries", "2"]) == 3
    out = capsys.readouterr().out
    assert "3 grasp slips, no other" in out and "--max-retries 2" in out
    assert main(["simulate", "--faults", "slip=0.5", "--seed", "3", "--retry-budget", "1"]) == 3
    assert "--retry-budget 1" in capsys.readouterr().out
    assert main(["simulate", "--max-retries", "-1"]) == 2


@pytest.mark.slow
def test_simulate_json_timeline_and_summary(capsys):
    assert main(["simulate", "--product", "plane", "--seed", "11", "--format", "json",
                 "--faults", "slip=0.3,spare=plane:Window,defective=Window_1@20"]) == 0
    data = json.loads(capsys.readouterr().out)
    s = data["summary"]
    acts = [r for r in data["timeline"] if r["kind"] == "action"]
    assert s["finished"] is True and data["finished"] is True
    assert s["actions"] == len(acts) and [r["step"] for r in acts] == list(range(1, len(acts) + 1))
    for r in acts:
        assert {"id", "designator", "outcome", "retries", "replans", "type"} <= set(r)
        assert r["designator"].startswith("[an, action, [type: '" + r["type"] + "']")
    fails: dict[str, int] = {}
    for r in acts:
        if r["outcome"] != "ok":
            fails[r["outcome"]] = fails.get(r["outcome"], 0) + 1
    assert s["failures"] == fails and fails.get("grasp-slip", 0) > 0
    assert s["detach_actions"] == sum(1 for r in acts if r["type"] == "Detach") >= 1
    assert s["replans"] == max(r["replans"] for r in data["timeline"]) >= 1
    per = [r for r in data["timeline"] if r["kind"] == "perception"]
    assert {r["perception"] for r in per} == {"part-appeared", "part-defective"}


def test_detach_designator_json():
    t = _task()
    t.perceive({"kind": "part-appeared", "part": "SpareBolt", "type": "plane:Bolt"})
    ok, lines, _ = _run(t, None)
    assert ok
    t2 = _task()
    t2.perceive({"kind": "part-appeared", "part": "SpareNut", "type": "plane:Nut"})
    for _ in range(6):
        req = t2.next_action()
        t2.report(req.id, True)
    res = t2.perceive({"kind": "part-defective", "part": "plane:Nut_1", "reason": "cracked thread"})
    assert not res.replanned and "to take apart first" in res.message
    req = t2.next_action()
    assert isinstance(req.action, DetachAction)
    j = req.to_json(t2.kb)
    assert j["type"] == "Detach" and j["part"].endswith("#Nut_1") and "cracked thread" in j["why"]
    assert t2.report(req.id, True).replanned
    ok, lines = simulate(t2, None)
    assert ok, "\n".join(lines)
    assert "Nut_1" not in _used_parts(t2) and "SpareNut" in _used_parts(t2)


def test_bench_faults_cli(capsys):
    assert main(["bench", "faults", "--product", "car", "--slip", "0.3", "--seeds", "2", "--quiet"]) == 0
    out = capsys.readouterr().out
    row = [x for x in out.splitlines() if x.startswith("| car | 0.3 |")]
    assert row and row[0].split("|")[3].strip() == "2"
    assert main(["bench", "faults", "--product", "boat", "--seeds", "1", "--quiet"]) == 2
    assert main(["bench", "faults", "--slip", "1.5"]) == 2
