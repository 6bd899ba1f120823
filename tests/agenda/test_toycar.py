"""assembly_toycar_step1…22 of knowrob_assembly.plt (reference §4.2): the full toy-car run from
BodyOnChassis_a with assembly_test:AgendaStrategy_1. After each step the sorted agenda is
compared with the expected item list (type, subject or subject type, property, domain)."""

from __future__ import annotations

import pytest

from owlassembly.agenda import Planner, load_knowrob_strategy
from owlassembly.classexpr import Named, inv
from owlassembly.kb import KnowledgeBase

# (kind, subject, property, domain); subject: "map:X" an individual, "X" a new individual of class X;
# property with "-" prefix: inverse; domain None = any.
S = {
    1: [("integrate", "ChassisSnapInConnection", "consumesAffordance", "BodyChassisSnapInF"),
        ("integrate", "ChassisSnapInConnection", "consumesAffordance", "BodyChassisSnapInM"),
        ("integrate", "ChassisSnapInConnection", "needsAffordance", None),
        ("integrate", "ChassisSnapInConnection", "needsAffordance", None)],
    2: [("integrate", "ChassisSnapInConnection", "consumesAffordance", "BodyChassisSnapInM"),
        ("integrate", "ChassisSnapInConnection", "needsAffordance", None)],
    3: [("decompose", "map:Chassis1AxleSnapInFBack", "-needsAffordance", None)],
    4: [("decompose", "AxleSnapInBack", "-usesConnection", "ChassisWithAxles"),
        ("integrate", "AxleSnapInBack", "consumesAffordance", "AxleSnapInM")],
    5: [("decompose", "map:Chassis1AxleSnapInFFront", "-needsAffordance", None),
        ("integrate", "AxleSnapInBack", "consumesAffordance", "AxleSnapInM"),
        ("integrate", "AxleSnapInBack", "needsAffordance", None)],
    6: [("decompose", "AxleSnapInFront", "-usesConnection", None),
        ("integrate", "AxleSnapInFront", "consumesAffordance", "AxleSnapInM"),
        ("integrate", "AxleSnapInBack", "consumesAffordance", "AxleSnapInM"),
        ("integrate", "AxleSnapInBack", "needsAffordance", None)],
    7: [("integrate", "AxleSnapInFront", "consumesAffordance", "AxleSnapInM"),
        ("integrate", "AxleSnapInFront", "needsAffordance", None),
        ("integrate", "AxleSnapInBack", "consumesAffordance", "AxleSnapInM"),
        ("integrate", "AxleSnapInBack", "needsAffordance", None)],
    8: [("decompose", "map:Axle1WheelSnapInMRight", "-needsAffordance", None),
        ("integrate", "AxleSnapInBack", "consumesAffordance", "AxleSnapInM"),
        ("integrate", "AxleSnapInBack", "needsAffordance", None)],
    9: [("decompose", "WheelSnapInOnRight", "-usesConnection", "AxleWithWheels"),
        ("integrate", "WheelSnapInOnRight", "consumesAffordance", "WheelSnapInF"),
        ("integrate", "AxleSnapInBack", "consumesAffordance", "AxleSnapInM"),
        ("integrate", "AxleSnapInBack", "needsAffordance", None)],
    10: [("decompose", "map:Axle1WheelSnapInMLeft", "-needsAffordance", None),
         ("integrate", "WheelSnapInOnRight", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnRight", "needsAffordance", None),
         ("integrate", "AxleSnapInBack", "consumesAffordance", "AxleSnapInM"),
         ("integrate", "AxleSnapInBack", "needsAffordance", None)],
    11: [("decompose", "WheelSnapInOnLeft", "-usesConnection", "AxleWithLeftWheel"),
         ("integrate", "WheelSnapInOnLeft", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnRight", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnRight", "needsAffordance", None),
         ("integrate", "AxleSnapInBack", "consumesAffordance", "AxleSnapInM"),
         ("integrate", "AxleSnapInBack", "needsAffordance", None)],
    12: [("integrate", "WheelSnapInOnLeft", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnLeft", "needsAffordance", None),
         ("integrate", "WheelSnapInOnRight", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnRight", "needsAffordance", None),
         ("integrate", "AxleSnapInBack", "consumesAffordance", "AxleSnapInM"),
         ("integrate", "AxleSnapInBack", "needsAffordance", None)],
    13: [("integrate", "WheelSnapInOnRight", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnRight", "needsAffordance", None),
         ("integrate", "AxleSnapInBack", "consumesAffordance", "AxleSnapInM"),
         ("integrate", "AxleSnapInBack", "needsAffordance", None)],
    14: [("integrate", "AxleSnapInBack", "consumesAffordance", "AxleSnapInM"),
         ("integrate", "AxleSnapInBack", "needsAffordance", None)],
    15: [("decompose", "map:Axle2WheelSnapInMRight", "-needsAffordance", None)],
    16: [("decompose", "WheelSnapInOnRight", "-usesConnection", "AxleWithWheels"),
         ("integrate", "WheelSnapInOnRight", "consumesAffordance", "WheelSnapInF")],
    17: [("decompose", "map:Axle2WheelSnapInMLeft", "-needsAffordance", None),
         ("integrate", "WheelSnapInOnRight", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnRight", "needsAffordance", None)],
    18: [("decompose", "WheelSnapInOnLeft", "-usesConnection", None),
         ("integrate", "WheelSnapInOnLeft", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnRight", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnRight", "needsAffordance", None)],
    19: [("integrate", "WheelSnapInOnLeft", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnLeft", "needsAffordance", None),
         ("integrate", "WheelSnapInOnRight", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnRight", "needsAffordance", None)],
    20: [("integrate", "WheelSnapInOnRight", "consumesAffordance", "WheelSnapInF"),
         ("integrate", "WheelSnapInOnRight", "needsAffordance", None)],
    21: [],
}
# facts that must hold at a state: (state, subject class or map individual, property, object class/individual)
FACTS = {
    2: ("ChassisSnapInConnection", "consumesAffordance", "BodyChassisSnapInF"),
    3: ("ChassisSnapInConnection", "consumesAffordance", "BodyChassisSnapInM"),
    4: ("AxleSnapInBack", "needsAffordance", "map:Chassis1AxleSnapInFBack"),
    6: ("AxleSnapInFront", "consumesAffordance", "map:Chassis1AxleSnapInFFront"),
    9: ("WheelSnapInOnRight", "consumesAffordance", "map:Axle1WheelSnapInMRight"),
    11: ("WheelSnapInOnLeft", "consumesAffordance", "map:Axle1WheelSnapInMLeft"),
    16: ("WheelSnapInOnRight", "consumesAffordance", "map:Axle2WheelSnapInMRight"),
    18: ("WheelSnapInOnLeft", "consumesAffordance", "map:Axle2WheelSnapInMLeft"),
}
KA = "http://knowrob.org/kb/knowrob_assembly.owl#"


def _cls(kb, local):
    for pfx in ("assembly_parts", "assemblages", "ka"):
        try:
            return kb.iri(f"{pfx}:{local}")
        except KeyError:
            continue
    raise KeyError(local)


def _subject_ok(kb, planner, subj, spec):
    if spec.startswith("map:"):
        return subj == kb.iri("assembly_map:" + spec[4:])
    return planner.r.is_instance(subj, Named(_cls(kb, spec))) and subj in planner.created


def _matches(kb, planner, item, exp):
    kind, subj, prop, dom = exp
    if item.kind.value != kind or not _subject_ok(kb, planner, item.subject, subj):
        return False
    p = kb.iri("ka:" + prop.lstrip("-"))
    if (item.prop != (inv(p) if prop.startswith("-") else p)):
        return False
    if dom is not None:
        return item.domain == Named(_cls(kb, dom))
    return True


@pytest.fixture(scope="module")
def run(knowrob_dir):
    kb = KnowledgeBase.from_files([knowrob_dir / "knowrob_assembly/owl/assembly_test.owl"], [knowrob_dir])
    planner = Planner(kb, load_knowrob_strategy(kb, "assembly_test:AgendaStrategy_1"))
    planner.start(kb.iri("assembly_test:BodyOnChassis_a"))
    states = {0: list(planner.agenda)}
    facts = {}
    for n in range(1, 30):
        step = planner.step()
        if step is None:
            break
        states[n] = list(planner.agenda)
        if n in FACTS:
            subj, prop, obj = FACTS[n]
            p = kb.iri("ka:" + prop)
            facts[n] = any(
                _subject_ok(kb, planner, s, subj) and (
                    o == kb.iri("assembly_map:" + obj[4:]) if obj.startswith("map:")
                    else planner.r.is_instance(o, Named(_cls(kb, obj))))
                for s in planner.created for o in planner.r.values(s, p))
    return kb, planner, states, facts


def test_assembly_toycar_step1(run):
    """S0: the reference gives 3 usesConnection items (the test expected 2, see reference §0)."""
    kb, planner, states, _ = run
    items = states[0]
    assert [it.kind.value for it in items] == ["decompose"] * 3
    assert all(it.subject == kb.iri("assembly_test:BodyOnChassis_a") for it in items)
    assert all(it.prop == kb.iri("ka:usesConnection") for it in items)


@pytest.mark.parametrize("n", sorted(S))
def test_assembly_toycar_step(run, n):
    kb, planner, states, facts = run
    assert n in states, f"planning ended before step {n}"
    got = states[n]
    exp = S[n]
    shown = [it.describe(kb) for it in got]
    assert len(got) == len(exp), shown
    for it, e in zip(got, exp, strict=True):
        assert _matches(kb, planner, it, e), (e, shown)
    if n in FACTS:
        assert facts[n], FACTS[n]


def test_toycar_21_performs_and_all_specified(run):
    kb, planner, states, _ = run
    assert max(states) == 21
    assert len(planner.steps) == 21
    from owlassembly.assembly import AssemblyModel
    model = AssemblyModel(kb, planner.r)
    assemblages = [x for x in [*planner.created, kb.iri("assembly_test:BodyOnChassis_a")]
                   if planner.r.is_instance(x, Named(kb.iri("ka:Assemblage")))]
    assert len(assemblages) == 7
    assert all(model.specified(a) for a in assemblages)
