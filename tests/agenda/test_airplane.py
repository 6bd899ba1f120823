"""Acceptance on the KnowRob airplane (reference §5): final structure, step bounds, the goal-class
table of §5.3, and the reference defects we fix (§6.3)."""

from __future__ import annotations

import pytest

from owlassembly.agenda import PlannerOptions
from owlassembly.assembly.planning import plan
from owlassembly.kb import KnowledgeBase

AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"


@pytest.fixture
def fresh_kb(knowrob_dir):
    return lambda: KnowledgeBase.from_files([knowrob_dir / AIRPLANE], [knowrob_dir])


def _structure(p):
    """{assemblage type: (connection type, sorted part types)} of the assemblages this plan created."""
    kb, m = p.kb, p.model
    out = {}
    for a in m.assemblages():
        if a not in p.created and a != p.root:
            continue
        c = m.connection(a)
        ctype = kb.name(m.r.most_specific_types(c)[0].id)
        parts = sorted(kb.name(m.r.most_specific_types(x)[0].id) for x in m.parts(a))
        out.setdefault(kb.name(m.r.most_specific_types(a)[0].id), []).append((ctype, parts))
    return out


def test_plane_body_without_window_structure(fresh_kb):
    p = plan(fresh_kb(), "bt:BattatPlaneBodyWithoutWindow", strategy="battat_test:AgendaStrategy_1")
    assert p.complete
    assert len(p.steps) <= 31
    s = _structure(p)
    assert s == {
        "BattatPlaneBodyWithoutWindow": [("UpperBodySlideInFrame",
                                          ["PlaneMotorGrill", "PlaneRearWing", "PlaneUnderBody", "PlaneUpperBody"])],
        "MotorGrillOnUnderBody": [("MotorGrillSlideInUnderBody", ["PlaneMotorGrill", "PlaneUnderBody"])],
        "PlaneUnderBodyOnChassis": [("UnderBodySlideInFrame", ["PlaneBottomWing", "PlaneRearWing", "PlaneUnderBody"])],
        "BottomWingOnChassis": [("BottomWingSlideInChassis", ["PlaneBottomWing", "PlaneChassis"])],
        "TopWingLooseOnBody": [("TopWingSlideInBody", ["PlaneTopWing", "PlaneUpperBody"])],
        "FrontWingsFixedOnBody": [("FrontWingsScrewedOnBody", ["BattatBolt", "PlaneUpperBody"])],
        "RearWingFixedOnBody": [("RearWingScrewedOnBody", ["BattatBolt", "PlaneRearWing"])],
    }
    # bolts are freed from the bolt holder: two detach steps, 40 assertions as in the reference
    assert p.planner and sum(len(st.retracted) for st in p.steps) == 2
    assert sum(len(st.asserted) for st in p.steps) == 40
    assert all(p.model.specified(a) for a in p.created if p.model.is_assemblage(a))
    # sub-assemblage relations of reference §2.9
    m, kb = p.model, p.kb
    rel = {kb.name(m.r.most_specific_types(a)[0].id): sorted(kb.name(m.r.most_specific_types(b)[0].id)
                                                             for b in m.subassemblages(a))
           for a in p.created if m.is_assemblage(a)}
    assert rel["BattatPlaneBodyWithoutWindow"] == ["MotorGrillOnUnderBody"]
    assert rel["MotorGrillOnUnderBody"] == ["PlaneUnderBodyOnChassis"]
    assert rel["PlaneUnderBodyOnChassis"] == ["BottomWingOnChassis"]
    assert rel["TopWingLooseOnBody"] == ["BattatPlaneBodyWithoutWindow"]
    assert rel["FrontWingsFixedOnBody"] == ["TopWingLooseOnBody"]
    assert rel["RearWingFixedOnBody"] == ["BattatPlaneBodyWithoutWindow"]


def test_plane_body_structure(fresh_kb):
    p = plan(fresh_kb(), "bt:BattatPlaneBody")
    assert p.complete and len(p.steps) <= 41
    s = _structure(p)
    assert sum(len(v) for v in s.values()) == 9
    assert set(s) >= {"PlaneWindowLooseOnBody", "PlaneWindowFixedOnBody", "FrontWingsFixedOnBody",
                      "RearWingFixedOnBody"}
    assert sum(len(st.retracted) for st in p.steps) == 3   # bolt holders 2, 3, 4 detached
    assert sum(len(st.asserted) for st in p.steps) == 52
    # 14 assemblages specified at the end: 9 new + 5 initial
    assert sum(1 for a in p.model.assemblages() if p.model.specified(a)) == 14


# goal, max steps (the original's), complete; the rear-wing goals already exist (reused), the
# front-wheel and vertical-holder goals cannot be reached from this state (data defects §6.2 #3).
GOALS = [
    ("BottomWingOnChassis", 3, True), ("PlaneUnderBodyOnChassis", 8, True), ("MotorGrillOnUnderBody", 11, True),
    ("PlaneUpperBodyOnUnderBody", 18, True), ("TopWingLooseOnBody", 21, True), ("RearWingFixedOnBody", 23, True),
    ("FrontWingsFixedOnBody", 27, True), ("PlaneWindowLooseOnBody", 31, True), ("PlaneWindowFixedOnBody", 37, True),
    ("PropellerLooseOnMotorGrill", 44, True), ("PropellerFixedOnMotorGrill", 50, True),
    ("FrontWheelLeftLooseOnChassis", 4, False), ("FrontWheelRightFixedOnChassis", 8, False),
    ("PlaneBodyOnVerticalHolder", 3, False),
    ("RearWingWithRightWheel", 0, True), ("RearWingWithLooseWheels", 0, True), ("RearWingWithFixedWheels", 0, True),
    ("PlaneChassisOnHorizontalHolder", 0, True), ("RearWingOnHorizontalHolder", 0, True),
]


#: the goals planned in `make test`: the last of the complete goals (its plan builds nine of the ten
#: intermediate goals as sub-assemblages), the unreachable ones and the reused ones; the intermediate
#: complete goals run in `make test-slow`
FAST_GOALS = {"PropellerFixedOnMotorGrill", "FrontWheelLeftLooseOnChassis", "FrontWheelRightFixedOnChassis",
              "PlaneBodyOnVerticalHolder", "RearWingWithRightWheel", "RearWingWithLooseWheels",
              "RearWingWithFixedWheels", "PlaneChassisOnHorizontalHolder", "RearWingOnHorizontalHolder"}
assert {g[0] for g in GOALS} >= FAST_GOALS


@pytest.mark.parametrize("goal,max_steps,complete", [pytest.param(*g, id=g[0], marks=() if g[0] in FAST_GOALS
                                                                  else pytest.mark.slow) for g in GOALS])
def test_goal_classes(fresh_kb, goal, max_steps, complete):
    p = plan(fresh_kb(), f"bt:{goal}")
    assert p.complete is complete
    assert len(p.steps) <= max_steps
    if not complete:
        # never a silently empty agenda: every open restriction is named with a reason
        assert p.unsatisfied and all(u.reason for u in p.unsatisfied)
        assert "INCOMPLETE" in p.verdict()


def test_existing_assemblage_is_reused_not_given_up(fresh_kb):
    """Defect §6.3 #10: the original gives up on RearWingWithFixedWheels; the assemblage exists."""
    kb = fresh_kb()
    p = plan(kb, "bt:RearWingWithFixedWheels")
    assert p.reused and p.complete and kb.name(p.root) == "RearWingWithFixedWheels_1"
    q = plan(fresh_kb(), "bt:RearWingWithFixedWheels", planner_options=PlannerOptions(reuse_existing=False))
    assert not q.complete  # the original behaviour: a new root whose affordances are all taken


def test_plan_is_deterministic(fresh_kb):
    a = plan(fresh_kb(), "bt:BattatPlaneBody")
    b = plan(fresh_kb(), "bt:BattatPlaneBody")
    assert [s.item for s in a.steps] == [s.item for s in b.steps]
    assert [s.asserted for s in a.steps] != [] and \
        [[tuple(a.kb.text(x) for x in t) for t in s.asserted] for s in a.steps] == \
        [[tuple(b.kb.text(x) for x in t) for t in s.asserted] for s in b.steps]


@pytest.mark.slow
def test_plan_cli_json_contract(knowrob_dir, capsys):
    import json

    from owlassembly.cli import main
    rc = main(["plan", str(knowrob_dir / AIRPLANE), "--package-path", str(knowrob_dir),
               "--target", "bt:BattatPlaneBodyWithoutWindow", "--format", "json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert {"target", "root", "strategy", "steps", "complete", "unsatisfied", "assemblages", "timing"} <= set(d)
    st = d["steps"][0]
    assert {"index", "kind", "subject", "property", "inverse", "domain", "asserted", "retracted", "cause"} <= set(st)
    assert d["complete"] is True and len(d["assemblages"]) == 12
    assert sum(a["created"] for a in d["assemblages"]) == 7
    assert {"iri", "types", "connection", "parts", "subassemblages", "created", "specified"} <= set(d["assemblages"][0])
    assert {"load_s", "plan_s"} <= set(d["timing"])


def test_plan_cli_unreachable_exit_code(knowrob_dir, capsys):
    from owlassembly.cli import main
    rc = main(["plan", str(knowrob_dir / AIRPLANE), "--package-path", str(knowrob_dir),
               "--target", "bt:FrontWheelLeftLooseOnChassis"])
    assert rc == 3
    assert "INCOMPLETE" in capsys.readouterr().out


def test_plan_cli_bad_target(knowrob_dir, capsys):
    from owlassembly.cli import main
    rc = main(["plan", str(knowrob_dir / AIRPLANE), "--package-path", str(knowrob_dir), "--target", "bt:Nope"])
    assert rc == 1
    assert "unknown IRI 'bt:Nope'" in capsys.readouterr().err


def test_ifp_check_after_property_specialisation(fresh_kb):
    """Defect §6.3 #3: the original checks inverse-functionality on needsAffordance (not IFP) and
    then asserts consumesAffordance (IFP through blocksAffordance) on an affordance that the existing
    holder connection already consumes. With the fix, no affordance is ever consumed twice."""
    def double_booked(p):
        kb, m = p.kb, p.model
        for st in p.steps:
            for s, prop, o in st.asserted:
                if kb.name(prop) == "consumesAffordance" and [c for c in m.r.values(o, ~m.consumes) if c != s]:
                    return True
        return False

    old = plan(fresh_kb(), "bt:PlaneChassisOnHorizontalHolder",
               planner_options=PlannerOptions(reuse_existing=False, ifp_after_specialization=False))
    assert double_booked(old)            # the original behaviour: reported complete, affordances taken twice
    new = plan(fresh_kb(), "bt:PlaneChassisOnHorizontalHolder", planner_options=PlannerOptions(reuse_existing=False))
    assert not double_booked(new)
    assert not new.complete and new.unsatisfied   # honest: the chassis already sits on the holder


def test_initial_traversal_of_a_partial_assemblage(fresh_kb):
    """Defect §6.3 #1: planning from an existing, partly specified assemblage must cover the parts
    and connections already linked to it; the original only looked at the root."""
    kb = fresh_kb()
    partial = plan(kb, "bt:BattatPlaneBodyWithoutWindow", max_steps=12)
    assert not partial.complete
    old = plan(kb, "bt:BattatPlaneBodyWithoutWindow", root=partial.root,
               planner_options=PlannerOptions(traverse_initial=False))
    assert not old.complete
    kb2 = fresh_kb()
    partial2 = plan(kb2, "bt:BattatPlaneBodyWithoutWindow", max_steps=12)
    new = plan(kb2, "bt:BattatPlaneBodyWithoutWindow", root=partial2.root)
    assert new.complete, new.verdict()
