"""Soundness of the verdict (issue 10): a plan called complete is one a robot can build.

Each case here was a plan the planner called complete although it was not: one affordance
consumed by several connections (four identical table legs, two identical gearbox screws), a
verdict that ignored the assemblages the target links to, an atomic part accepted as root, a step
limit reported as an empty agenda, and stale sub-assemblages after a hub part was replaced.
"""

from __future__ import annotations

import json
from collections import Counter

import pytest
from support import load_yaml_product, product_file

from owlassembly.assembly.actions import designators_json
from owlassembly.assembly.planning import plan
from owlassembly.cli import main
from owlassembly.errors import PlanningError, UnknownTermError
from owlassembly.kb import KnowledgeBase
from owlassembly.validator import validate_final

OA = "http://owlassembly.org/ontology/assembly#"
AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"


def _consumers(kb) -> Counter:
    """How many connections consume each affordance (read from the triples, no reasoner)."""
    out: Counter = Counter()
    for _s, p, o in kb.store.match(None, None, None):
        if kb.text(p) == OA + "consumesAffordance":
            out[kb.text(o)] += 1
    return out


def _certified(p) -> None:
    data = p.to_json()
    data["actions"] = designators_json(p)
    report = validate_final(p.kb, data)
    assert report.valid, report.lines()


@pytest.mark.parametrize("name", ["table", "table_spare", "gearbox"])
def test_repeated_identical_parts_are_each_used_once(name):
    kb, target, strategy = load_yaml_product(product_file(name))
    p = plan(kb, target, strategy=strategy)
    assert p.complete, p.verdict()
    consumers = _consumers(kb)
    assert consumers and max(consumers.values()) == 1, [a for a, n in consumers.items() if n > 1]
    acts = designators_json(p)
    fasteners = [a["part"].rsplit("#", 1)[1] for a in acts if a["part_type"].endswith(("#Bolt", "#Screw"))]
    assert len(fasteners) == len(set(fasteners)), fasteners  # a bolt or screw is driven once
    if name.startswith("table"):
        legs = {x.rsplit("#", 1)[1] for a in acts for x in [a["part"], *a["with_parts"]] if "#Leg_" in x}
        assert len(legs) == 4, legs
    _certified(p)


def test_missing_bolt_table_is_incomplete_and_says_why():
    kb, target, strategy = load_yaml_product(product_file("table_missing"))
    p = plan(kb, target, strategy=strategy)
    assert not p.complete
    assert any("Bolt" in kb.name(u.individual) or "Bolt" in u.reason for u in p.unsatisfied)
    assert max(_consumers(kb).values()) == 1


def _airplane(knowrob_dir, drop_bolts=()):
    kb = KnowledgeBase.from_files([knowrob_dir / AIRPLANE], [str(knowrob_dir)])
    st = kb.store
    gone = {f"BattatBolt_{n}" for n in drop_bolts} | {f"BattatBoltThreadAffordance_{n}" for n in drop_bolts}
    drop = [t for t in st.match(None, None, None) if kb.name(t[0]) in gone or kb.name(t[2]) in gone]
    with st.transaction():
        for t in drop:
            st.remove(*t)
    return kb


@pytest.mark.slow
def test_verdict_covers_the_assemblages_the_target_links_to(knowrob_dir):
    """BattatPlaneBody ⊑ linkedByAssemblage exactly 1 RearWingFixedOnBody: without a free bolt for it
    the plan is incomplete and says which assemblage and restriction is open."""
    kb = _airplane(knowrob_dir, drop_bolts=(4, 5))
    p = plan(kb, "bt:BattatPlaneBody")
    assert not p.complete
    assert "INCOMPLETE" in p.verdict()
    named = {kb.name(u.individual).rsplit("_", 1)[0] for u in p.unsatisfied}
    assert "RearWingFixedOnBody" in named
    assert any("BattatBolt" in u.reason for u in p.unsatisfied)
    # the model's own test agrees: the target's required closure is not fully specified
    assert not p.model.specified(p.root)


def test_full_plane_body_still_plans_and_validates(knowrob_dir):
    p = plan(_airplane(knowrob_dir), "bt:BattatPlaneBody")
    assert p.complete and len(p.steps) <= 41
    _certified(p)


def test_root_must_be_able_to_become_the_target(capsys):
    with pytest.raises(PlanningError, match=r"disjoint|not an assemblage"):
        from owlassembly.models.sources import bundled_product
        kb, target, strategy = bundled_product("plane")
        plan(kb, target, strategy=strategy, root="http://owlassembly.org/products/plane#Bolt_1")
    assert main(["plan", "--root", "http://owlassembly.org/products/plane#Bolt_1"]) == 1
    err = capsys.readouterr().err
    assert "Bolt_1" in err and "Traceback" not in err
    with pytest.raises(UnknownTermError):
        kb, target, strategy = bundled_product("plane")
        plan(kb, target, strategy=strategy, root="http://owlassembly.org/products/plane#NoSuchThing")


def test_strategy_must_be_a_strategy_individual(capsys):
    """`--strategy` naming a part class (or any non-strategy) is bad input, not a strategy."""
    assert main(["plan", "--product", "car", "--strategy", "car:Chassis"]) == 1
    err = capsys.readouterr().err
    assert "car:Chassis is not a strategy individual" in err and "Traceback" not in err
    from owlassembly.models.sources import bundled_product
    kb, target, _strategy = bundled_product("car")
    with pytest.raises(PlanningError, match="not a strategy individual"):
        plan(kb, target, strategy="http://owlassembly.org/products/car#Chassis")
    assert main(["plan", "--product", "car"]) == 0


def test_step_limit_is_reported_as_such(capsys):
    assert main(["plan", "--max-steps", "5", "--format", "json"]) == 3
    data = json.loads(capsys.readouterr().out)
    assert data["step_limit"] is True and not data["complete"]
    assert all("step limit" in u["reason"] for u in data["unsatisfied"])
    assert "validation" not in data


def test_plan_json_carries_the_validators_verdict(capsys):
    assert main(["plan", "--product", "car", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["complete"] and data["validation"] == {"valid": True, "violations": []}


def test_a_complete_plan_the_validator_rejects_exits_4(monkeypatch, capsys):
    """Planner and validator disagreeing is a bug: exit 4 with both messages."""
    import owlassembly.cli.plan as cli_plan
    import owlassembly.validator as V

    real = V.validate_final

    def broken(kb, data):
        data = dict(data)
        data["actions"] = list(reversed(data["actions"]))  # parents before children
        return real(kb, data)

    monkeypatch.setattr(cli_plan, "validate_final", broken)  # the validator as `plan` calls it
    assert main(["plan"]) == 4
    err = capsys.readouterr().err
    assert "planner: complete" in err and "validator: INVALID" in err and "action-order" in err


@pytest.mark.parametrize("product,faults", [
    ("plane", "missing=UpperBody_1,appear=UpperBody_9:plane:UpperBody@5"),
    *[pytest.param(product, faults, marks=pytest.mark.slow) for product, faults in [
        ("plane", "missing=MotorGrill_1,appear=MotorGrill_9:plane:MotorGrill@5"),
        ("plane", "missing=UnderBody_1,appear=UnderBody_9:plane:UnderBody@5"),
        ("car", "missing=Axle_1,appear=Axle_9:car:Axle@2")]],
])
def test_hub_part_replaced_in_the_loop_finishes(product, faults, capsys):
    """A vanished hub part takes back the planned sub-assemblages around it; with the replacement
    the run finishes instead of competing duplicates holding the bolts."""
    assert main(["simulate", "--product", product, "--faults", faults]) == 0
    out = capsys.readouterr().out
    assert "finished:" in out
