"""The perception–action loop: executive interface and the simulated cell (issue 6)."""

from __future__ import annotations

import pytest

from owlassembly.errors import BeliefConflictError
from owlassembly.kb import KnowledgeBase
from owlassembly.loop import AssemblyTask, FaultSpec, NoAction, simulate
from owlassembly.models.sources import bundled_product


def _task(product="plane"):
    kb, target, strategy = bundled_product(product)
    return AssemblyTask(kb, target, strategy=strategy)


@pytest.mark.parametrize("product", ["plane", "car"])
def test_simulated_cell_without_faults_finishes(product):
    t = _task(product)
    ok, lines = simulate(t, None, seed=0)
    assert ok, "\n".join(lines)
    assert t.done() and t.account().startswith("finished")


@pytest.mark.slow
def test_knowrob_plane_in_the_cell(knowrob_dir):
    kb = KnowledgeBase.from_files([knowrob_dir / "knowrob_assembly/owl/battat_airplane_test.owl"], [knowrob_dir])
    t = AssemblyTask(kb, "bt:BattatPlaneBody")
    ok, lines = simulate(t, "slip=0.2", seed=4)
    assert ok, "\n".join(lines)
    ok2, _ = simulate(AssemblyTask(KnowledgeBase.from_files(
        [knowrob_dir / "knowrob_assembly/owl/battat_airplane_test.owl"], [knowrob_dir]), "bt:BattatPlaneBody"),
        "slip=0.2", seed=4)
    assert ok2


@pytest.mark.parametrize("seed", [pytest.param(1, marks=pytest.mark.slow), 2, pytest.param(3, marks=pytest.mark.slow)])
def test_grasp_slips_are_retried_with_other_grasps_and_finish(seed):
    t = _task()
    ok, lines = simulate(t, "slip=0.25", seed=seed)
    assert ok, "\n".join(lines)
    assert any("grasp-slip" in line for line in lines)


@pytest.mark.slow
def test_same_seed_same_timeline():
    a = simulate(_task(), "slip=0.3", seed=7)[1]
    b = simulate(_task(), "slip=0.3", seed=7)[1]
    assert a == b


def test_missing_bolt_gives_a_clear_account():
    t = _task()
    ok, lines = simulate(t, "missing=Bolt_2", seed=0)
    assert not ok
    acc = t.account()
    assert "no free BoltThread is present" in acc and "Bolt" in acc


def test_part_appearing_mid_task_lets_the_plan_finish():
    t = _task()
    ok, lines = simulate(t, "missing=Bolt_2,appear=Bolt_6:plane:Bolt@20", seed=0)
    assert ok, "\n".join(lines)
    assert any("Bolt_6" in line and "AssembleTwoParts" in line for line in lines)


def test_wrong_variant_is_retyped_and_replanned():
    t = _task()
    ok, lines = simulate(t, "variant=StraightWing_1:plane:BacksweptWing", seed=0)
    assert ok, "\n".join(lines)
    kb = t.kb
    wing = kb.iri("plane:StraightWing_1")
    assert t.model.r.is_instance(wing, __import__("owlassembly.classexpr", fromlist=["Named"]).Named(
        kb.iri("plane:BacksweptWing")))


def test_perception_invalidates_an_earlier_decision():
    """A planned (not yet executed) decision uses a part; the part vanishes: the decision is taken
    back and another part is planned."""
    t = _task()
    kb, m = t.kb, t.model
    bolt_conns = {}
    for a in t.scope:
        c = m.connection(a)
        for p in m.connection_parts(c) if c is not None else ():
            if kb.name(p).startswith("Bolt_"):
                bolt_conns[kb.name(p)] = a
    used = sorted(bolt_conns)
    assert used, "the plan uses bolts"
    # someone else brings a spare bolt, then one planned bolt disappears
    t.perceive({"kind": "part-appeared", "part": "SpareBolt", "type": "plane:Bolt"})
    victim = used[-1]
    res = t.perceive({"kind": "part-vanished", "part": f"plane:{victim}"})
    assert res.replanned
    m = t.model
    parts = {kb.name(p) for a in t.scope for p in m.parts(a)}
    assert victim not in parts and "SpareBolt" in parts
    ok, lines = simulate(t, None, seed=0)
    assert ok, "\n".join(lines)


def test_someone_else_connects_parts():
    """Someone else makes a connection with affordances the plan meant for another connection: the
    planned consumption is taken back, and planning continues around the new fact."""
    t = _task("car")
    kb, m = t.kb, t.model
    req = t.next_action()
    act = req.action
    affs = [kb.text(a) for a in m.consumed(act.connection)]
    conn_type = kb.text(act.connection_type)
    res = t.perceive({"kind": "connected", "type": conn_type, "affordances": affs, "connection": "car:ByHand_1"})
    assert res.replanned and "taken back" in res.message
    assert not m.consumed(act.connection) or set(kb.text(a) for a in m.consumed(act.connection)) != set(affs)
    assert {kb.text(a) for a in t.model.consumed(kb.iri("car:ByHand_1"))} == set(affs)


def test_bad_reports_are_rejected_and_change_nothing():
    t = _task()
    n = len(t.kb.store)
    with pytest.raises(BeliefConflictError):
        t.report("A99", True)
    req = t.next_action()
    assert not isinstance(req, NoAction)
    with pytest.raises(BeliefConflictError):
        t.report(req.id, False, {"reason": "teleported"})
    with pytest.raises(BeliefConflictError):   # a part that is not in the action
        t.report(req.id, False, {"reason": "grasp-slip", "part": t.kb.text(t.root)})
    with pytest.raises(BeliefConflictError):   # an unknown part
        t.report(req.id, False, {"reason": "grasp-slip", "part": "plane:Nope"})
    with pytest.raises(BeliefConflictError):
        t.perceive({"kind": "part-appeared", "part": "X", "type": "plane:NoSuchClass"})
    with pytest.raises(BeliefConflictError):
        t.perceive({"kind": "levitated"})
    assert len(t.kb.store) == n
    assert t.report(req.id, True).accepted
    with pytest.raises(BeliefConflictError):
        t.report(req.id, True)


def _slip_part(t, part, until):
    """Run the task: every action on ``part`` slips, every other action succeeds, until ``until(t)``
    or no action is left. Returns (slips, last answer)."""
    slips = 0
    while not until(t):
        req = t.next_action()
        if isinstance(req, NoAction):
            return slips, req
        if req.action.mobile == part:
            t.report(req.id, False, {"reason": "grasp-slip"})
            slips += 1
        else:
            t.report(req.id, True)
    return slips, None


@pytest.mark.slow
def test_repeated_slips_without_alternative_keep_trying_then_stop_honestly():
    """Transient failures on the only usable part: never avoided, retried up to --max-retries
    (backing off behind other ready actions), then an account that says so (never 'missing')."""
    t = _task()
    t.max_retries = 4
    req = t.next_action()
    part = req.action.mobile
    name = t.kb.name(part)
    t.report(req.id, False, {"reason": "grasp-slip"})
    slips, last = _slip_part(t, part, lambda t: False)
    assert slips + 1 == t.max_retries + 1
    assert part not in t.avoided
    assert isinstance(last, NoAction) and not last.done
    acc = t.account()
    assert acc.startswith(f"not finished: {name}: 5 grasp slips, no other ") and "retry budget" in acc
    assert "missing" not in acc and "no free" not in acc


def test_repeated_slips_with_a_spare_avoid_the_part():
    """A suspect part (failed with every grasp) is exchanged when an equivalent part exists."""
    t = _task("car")
    req = t.next_action()
    part = req.action.mobile
    kb = t.kb
    spare = f"Spare{kb.name(part)}"
    t.perceive({"kind": "part-appeared", "part": spare, "type": kb.text(req.action.mobile_type)})
    slips, _ = _slip_part(t, part, lambda t: part in t.avoided)
    assert part in t.avoided and slips == t.suspect_after
    ok, lines = simulate(t, None)
    assert ok, "\n".join(lines)
    used = {kb.name(p) for a in t.scope for p in t.model.parts(a)}
    assert spare in used and kb.name(part) not in used


def test_strategy_switch_mid_task():
    t = _task()
    t.switch_strategy("http://owlassembly.org/ontology/agenda#DefaultAssemblyStrategy")
    assert any(e.kind == "strategy" for e in t.timeline)


def test_fault_spec_parsing():
    f = FaultSpec.parse("slip=0.5,missing=A+B,variant=C:x:D,appear=E:x:F@3,vanish=G@2,delay=1")
    assert f.slip == 0.5 and f.missing == ["A", "B"] and f.variant == {"C": "x:D"}
    assert f.appear == [("E", "x:F", 3)] and f.vanish == [("G", 2)] and f.delay == 1
    with pytest.raises(ValueError):
        FaultSpec.parse("slip=2")
    with pytest.raises(ValueError):
        FaultSpec.parse("nonsense")


@pytest.mark.slow
def test_simulate_cli(capsys):
    from owlassembly.cli import main
    assert main(["simulate", "--product", "car", "--seed", "1"]) == 0
    assert "finished: ToyCar_1" in capsys.readouterr().out
    assert main(["simulate", "--faults", "missing=Bolt_2"]) == 3
    assert "no free BoltThread" in capsys.readouterr().out
    assert main(["simulate", "--faults", "bogus"]) == 2


def test_frames_follow_executed_actions():
    """§3: after an action the mobile part is fixed relative to the reference part; pose events
    come only from frame changes."""
    t = _task()
    req = t.next_action()
    act = req.action
    fr = t.beliefs.frames
    mobile, ref = t.beliefs.frame(act.mobile), t.beliefs.frame(act.reference)
    assert not fr.are_connected(mobile, ref)
    n = len(t.pose_events)
    t.report(req.id, True)
    assert fr.are_connected(mobile, ref)
    assert len(t.pose_events) > n
    m_pose = fr.transform(ref, mobile)
    assert m_pose.translation == pytest.approx(act.transform[0], abs=1e-9)
    # a perceived pose change without a frame change publishes nothing
    n = len(t.pose_events)
    t.perceive({"kind": "pose-changed", "part": t.kb.text(act.reference),
                "pose": {"translation": [0.1, 0.2, 0.0], "quaternion": [0, 0, 0, 1]}})
    assert len(t.pose_events) == n
    assert t.world_pose(t.kb.text(act.reference)).translation == pytest.approx((0.1, 0.2, 0.0))
    # parts connected to it moved with it
    assert fr.transform(ref, mobile).translation == pytest.approx(act.transform[0], abs=1e-9)
    with pytest.raises(BeliefConflictError):
        t.perceive({"kind": "pose-changed", "part": t.kb.text(act.reference), "pose": {"translation": ["x"]}})


def test_knowrob_plane_without_faults(knowrob_dir):
    kb = KnowledgeBase.from_files([knowrob_dir / "knowrob_assembly/owl/battat_airplane_test.owl"], [knowrob_dir])
    t = AssemblyTask(kb, "bt:BattatPlaneBody")
    ok, lines = simulate(t, None)
    assert ok, "\n".join(lines)
    assert len([x for x in lines if "AssembleTwoParts" in x]) == 9
