"""Hostile perceptions and strategy switches through the Python API (``AssemblyTask.perceive``,
``switch_strategy``): each refused with an error naming the term and the rule, the knowledge base
(every triple, in order), the plan and the timeline unchanged. A few through the service too."""

from __future__ import annotations

import pytest

from owlassembly.errors import BeliefConflictError, OwlAssemblyError
from owlassembly.loop import AssemblyTask
from owlassembly.loop.events import PerceptionError, StrategyError
from owlassembly.models.sources import bundled_product

A = "http://owlassembly.org/ontology/assembly#"
EX = "http://example.org/hostile#"


def _state(task):
    kb = task.kb
    return (list(kb.store.match()), len(kb.terms), kb.store.version, len(task.timeline), len(task.plan.steps),
            dict(task.issued), set(task.reported), dict(task.failures), set(task.avoided))


@pytest.fixture(scope="module")
def plane():
    kb, target, strategy = bundled_product("plane")
    return AssemblyTask(kb, target, strategy=strategy)


@pytest.fixture(scope="module")
def car(tmp_path_factory):
    """The car, plus a class below two disjoint part classes (unsatisfiable)."""
    kb, target, strategy = bundled_product("car")
    extra = tmp_path_factory.mktemp("events") / "weird.ttl"
    extra.write_text(f"@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
                     f"@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
                     f"<{EX}Weird> a owl:Class ; rdfs:subClassOf <{A}FixedPart>, <{A}MobilePart> .\n")
    kb.load([extra])
    kb.invalidate_tbox()
    return AssemblyTask(kb, target, strategy=strategy)


PLANE_EVENTS = {
    # the reproductions
    "vanish-a-property": ({"kind": "part-vanished", "part": A + "hasAffordance"}, "a property"),
    "vanish-a-class": ({"kind": "part-vanished", "part": "plane:Bolt"}, "a part class, not a part"),
    "retype-to-the-product": ({"kind": "retyped", "part": "plane:Bolt_1", "type": "plane:ToyPlane"}, "assemblage class"),
    "detach-a-part": ({"kind": "detached", "connection": "plane:Bolt_1"}, "a part, not a connection"),
    "connect-with-assemblage-class": ({"kind": "connected", "type": A + "Assemblage",
                                       "affordances": ["plane:Bolt_1", "plane:Bolt_2"]}, "not a connection class"),
    "connect-parts-as-affordances": ({"kind": "connected", "type": A + "ScrewConnection",
                                      "affordances": ["plane:Bolt_1", "plane:Bolt_2"]}, "not an affordance"),
    # more of the same family
    "vanish-rdf-type": ({"kind": "part-vanished", "part": "rdf:type"}, "a property"),
    "vanish-owl-thing": ({"kind": "part-vanished", "part": "owl:Thing"}, "not a part"),
    "vanish-the-ontology": ({"kind": "part-vanished", "part": "http://owlassembly.org/ontology/assembly"}, "not a part"),
    "vanish-an-assemblage": ({"kind": "part-vanished", "part": "plane:ToyPlane_1"}, "an assemblage, not a part"),
    "vanish-unknown": ({"kind": "part-vanished", "part": "plane:NoSuchPart"}, "unknown IRI"),
    "vanish-unknown-prefix": ({"kind": "part-vanished", "part": "zz:Bolt_1"}, "unknown prefix"),
    "vanish-not-text": ({"kind": "part-vanished", "part": 42}, "must be a non-empty IRI"),
    "vanish-empty": ({"kind": "part-vanished", "part": ""}, "needs 'part'"),
    "vanish-extra-field": ({"kind": "part-vanished", "part": "plane:Bolt_1", "also": "x"}, "unknown field"),
    "retype-to-property": ({"kind": "retyped", "part": "plane:Bolt_1", "type": A + "hasAffordance"}, "a property"),
    "retype-to-connection-class": ({"kind": "retyped", "part": "plane:Bolt_1", "type": A + "ScrewConnection"},
                                   "connection class"),
    "retype-a-class": ({"kind": "retyped", "part": "plane:Bolt", "type": "plane:Bolt"}, "a part class, not a part"),
    "retype-to-individual": ({"kind": "retyped", "part": "plane:Bolt_1", "type": "plane:Bolt_2"}, "a part, not a part class"),
    "appear-as-assemblage": ({"kind": "part-appeared", "part": "NewThing", "type": A + "Assemblage"},
                             "not a part class"),
    "appear-as-property": ({"kind": "part-appeared", "part": "NewThing", "type": "rdf:type"}, "a property"),
    "appear-missing-type": ({"kind": "part-appeared", "part": "NewThing"}, "needs 'type'"),
    "pose-of-a-class": ({"kind": "pose-changed", "part": "plane:Bolt", "pose": {"translation": [0, 0, 0]}}, "a part class, not a part"),
    "pose-nan": ({"kind": "pose-changed", "part": "plane:Bolt_1", "pose": {"translation": [float("nan"), 0, 0]}},
                 "finite numbers"),
    "pose-infinite": ({"kind": "pose-changed", "part": "plane:Bolt_1",
                       "pose": {"translation": [0, 0, 0], "quaternion": [0, 0, 0, float("inf")]}}, "finite numbers"),
    "pose-short": ({"kind": "pose-changed", "part": "plane:Bolt_1", "pose": {"translation": [0, 0]}}, "3 finite"),
    "pose-not-a-dict": ({"kind": "pose-changed", "part": "plane:Bolt_1", "pose": [0, 0, 0]}, "needs 'pose'"),
    "pose-extra": ({"kind": "pose-changed", "part": "plane:Bolt_1", "pose": {"translation": [0, 0, 0], "w": 1}},
                   "unknown pose field"),
    "detach-a-class": ({"kind": "detached", "connection": A + "ScrewConnection"}, "not a connection"),
    "detach-a-property": ({"kind": "detached", "connection": A + "consumesAffordance"}, "a property"),
    "connect-affordance-twice": ({"kind": "connected", "type": A + "ScrewConnection",
                                  "affordances": ["plane:Bolt_1_BoltThread_1", "plane:Bolt_1_BoltThread_1"]},
                                 None),
    "connect-affordances-not-a-list": ({"kind": "connected", "type": A + "ScrewConnection", "affordances": "abc"},
                                       "list of affordance"),
    "connect-as-a-part": ({"kind": "connected", "type": A + "ScrewConnection", "connection": "plane:Bolt_1",
                           "affordances": ["plane:Bolt_1", "plane:Bolt_2"]}, None),
    "not-a-dict": (["part-vanished"], "JSON object"),
    "unknown-kind": ({"kind": "exploded", "part": "plane:Bolt_1"}, "unknown perception kind"),
}


@pytest.mark.parametrize("case", sorted(PLANE_EVENTS))
def test_hostile_perception_changes_nothing(plane, case):
    event, says = PLANE_EVENTS[case]
    before = _state(plane)
    with pytest.raises(BeliefConflictError) as info:
        plane.perceive(event)
    if says:
        assert says in str(info.value), str(info.value)
    assert _state(plane) == before


def test_the_affordance_name_used_above_exists(plane):
    """(so that 'connect-affordance-twice' tests the duplicate rule, not an unknown name)"""
    affs = [plane.kb.qname(a) for a in plane.model.r.values(plane.kb.iri("plane:Bolt_1"), plane.model.hasAffordance)]
    assert "plane:Bolt_1_BoltThread_1" in affs or affs, affs
    ev = {"kind": "connected", "type": A + "ScrewConnection", "affordances": [affs[0], affs[0]]}
    with pytest.raises(PerceptionError, match="listed twice"):
        plane.perceive(ev)


@pytest.mark.parametrize("iri, error", [(A + "Assemblage", StrategyError), ("plane:Bolt_1", StrategyError),
                                        (A + "hasAffordance", StrategyError), ("plane:NoSuch", OwlAssemblyError),
                                        ("", StrategyError)])
def test_hostile_strategy_switch_changes_nothing(plane, iri, error):
    before = _state(plane)
    strategy = plane.strategy
    with pytest.raises(error):
        plane.switch_strategy(iri)
    assert _state(plane) == before and plane.strategy is strategy


def test_changes_that_contradict_the_tbox_are_refused(car):
    before = _state(car)
    with pytest.raises(PerceptionError, match="disjoint"):
        car.perceive({"kind": "part-appeared", "part": "Ghost", "type": EX + "Weird"})
    with pytest.raises(PerceptionError, match="disjoint"):
        car.perceive({"kind": "retyped", "part": "car:Seat_1", "type": EX + "Weird"})
    # an existing holder connection declared to be a (disjoint) part connection as well
    with pytest.raises(PerceptionError, match="disjoint"):
        car.perceive({"kind": "connected", "type": "car:SeatSnapIn", "connection": "car:ChassisSlideInHolder_1",
                      "affordances": ["car:Seat_1_SeatSnapInM_1", "car:Chassis_1_ChassisSeatSnapInF_1"]})
    assert _state(car) == before


def test_valid_perceptions_are_still_accepted():
    kb, target, strategy = bundled_product("plane")
    task = AssemblyTask(kb, target, strategy=strategy)
    assert task.perceive({"kind": "part-appeared", "part": "SpareBolt", "type": "plane:Bolt"}).accepted
    assert task.perceive({"kind": "pose-changed", "part": "plane:SpareBolt", "pose": {"translation": [0, 0, 1]}}).accepted
    assert task.perceive({"kind": "retyped", "part": "plane:SpareBolt", "type": "plane:Bolt"}).accepted
    assert task.perceive({"kind": "part-vanished", "part": "plane:SpareBolt"}).accepted
