"""The planning loop on the small products of tests/products (a table of four identical legs,
the same with spare parts and decoys, a diamond of sub-assemblages, a chain of six blocks): the
products where one decision is shared by several same-cause items (a tabletop's four sockets),
where candidates are held by other connections, and where assemblages nest. Each plan is checked
step by step — the planner's indexes against its agenda (test_core_planner_steps.check_indexes),
the independent validator on the result — and its steps are pinned by their kind, outcome,
subject, property and selected values. Each plan takes tens of milliseconds. Part of the fast
test set of ``make mutate``."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from owlassembly.agenda.planner import Planner
from owlassembly.assembly.actions import designators_json
from owlassembly.assembly.model import AssemblyModel
from owlassembly.assembly.planning import PlanStatus, find_strategy, plan
from owlassembly.models.sources import load_source
from owlassembly.reasoning.core import Reasoner
from owlassembly.validator import validate_final

from .test_core_planner_steps import _prop, run_checked

PRODUCTS = Path(__file__).resolve().parents[1] / "products"

#: product -> (steps, outcomes, items made)
EXPECTED = {
    "table": (36, {"STEP": 32, "NO_VALUE": 4}, 65),
    "table_spare": (32, {"STEP": 30, "NO_VALUE": 2}, 61),
    "diamond": (14, {"STEP": 14}, 28),
    "chain": (15, {"STEP": 15}, 28),
}


def _load(name: str):
    loaded = load_source([PRODUCTS / f"{name}.yaml"])
    return loaded.kb, loaded.target, loaded.strategy


def _summary(kb, steps) -> list[str]:
    return [f"{s.kind.name} {s.outcome.name} {kb.name(s.subject)} {_prop(kb, s.prop)} "
            f"{','.join(kb.name(x) for x in s.selection)}" for s in steps]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_small_products_are_planned_and_valid(name):
    kb, target, strategy = _load(name)
    p = plan(kb, target, strategy=strategy)
    n, outcomes, serial = EXPECTED[name]
    assert p.status is PlanStatus.COMPLETE, p.verdict()
    assert len(p.steps) == n and dict(Counter(s.outcome.name for s in p.steps)) == outcomes
    assert p.planner.serial == serial and p.timing["attempts"] == 1
    assert [s.index for s in p.steps] == list(range(1, n + 1))
    data = p.to_json()
    data["actions"] = designators_json(p)
    report = validate_final(p.kb, data)
    assert report.valid, report.lines()
    # every step that found values asserted them; no value is selected twice by one step
    for s in p.steps:
        assert (s.outcome.name == "STEP") == bool(s.selection) == bool(s.asserted or s.retracted)
        assert len(set(s.selection)) == len(s.selection)


def _stepwise(kb, target: str, strategy) -> tuple[Planner, AssemblyModel, int]:
    r = Reasoner(kb)
    m = AssemblyModel(kb, r)
    pl = Planner(kb, find_strategy(kb, strategy), r)
    pl.value_filter = m.distinct_part_filter
    pl.value_preference = m.preferred_affordances
    pl.value_defer = m.joined_alike
    return pl, m, run_checked(kb, pl, target)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_the_indexes_follow_the_agenda_on_small_products(name):
    kb, target, strategy = _load(name)
    pl, m, root = _stepwise(kb, target, strategy)
    assert m.specified(root) and not pl.agenda
    assert len(pl.steps) == EXPECTED[name][0]


#: the table: bolts lie in holders (outside the focus) and are detached when a bolted connection
#: needs one; the legs' sockets and threads of the one tabletop are decomposed one by one
TABLE = [
    'DECOMPOSE STEP Table_1 usesConnection Leg4Bolted_2',
    'INTEGRATE NO_VALUE Leg4Bolted_2 consumesAffordance ',
    'DETACH STEP Bolt_1_InHolder consumesAffordance Bolt_1_BoltThread_1',
    'INTEGRATE STEP Leg4Bolted_2 consumesAffordance Leg_1_LegBoltHoleF_1',
    'DECOMPOSE STEP Leg_1_LegTopM_1 needsAffordance⁻ Leg4InSocket_3',
    'DECOMPOSE STEP Leg4InSocket_3 usesConnection⁻ TabletopWithLeg4_4',
    'INTEGRATE STEP Leg4Bolted_2 consumesAffordance Tabletop_1_TabletopThread4_1',
    'DECOMPOSE STEP Tabletop_1_TabletopThread1_1 needsAffordance⁻ Leg1Bolted_5',
    'DECOMPOSE STEP Leg1Bolted_5 usesConnection⁻ TabletopWithLeg1Fixed_6',
    'DECOMPOSE STEP Tabletop_1_TabletopSocket1F_1 needsAffordance⁻ Leg1InSocket_7',
    'DECOMPOSE STEP Leg1InSocket_7 usesConnection⁻ TabletopWithLeg1_8',
    'DECOMPOSE STEP Tabletop_1_TabletopThread2_1 needsAffordance⁻ Leg2Bolted_9',
    'DECOMPOSE STEP Leg2Bolted_9 usesConnection⁻ TabletopWithLeg2Fixed_10',
    'DECOMPOSE STEP Tabletop_1_TabletopSocket2F_1 needsAffordance⁻ Leg2InSocket_11',
    'DECOMPOSE STEP Leg2InSocket_11 usesConnection⁻ TabletopWithLeg2_12',
    'DECOMPOSE STEP Tabletop_1_TabletopThread3_1 needsAffordance⁻ Leg3Bolted_13',
    'DECOMPOSE STEP Leg3Bolted_13 usesConnection⁻ TabletopWithLeg3Fixed_14',
    'DECOMPOSE STEP Tabletop_1_TabletopSocket3F_1 needsAffordance⁻ Leg3InSocket_15',
    'DECOMPOSE STEP Leg3InSocket_15 usesConnection⁻ TabletopWithLeg3_16',
    'INTEGRATE STEP Leg1InSocket_7 consumesAffordance Leg_2_LegTopM_1',
    'INTEGRATE STEP Leg2InSocket_11 consumesAffordance Leg_3_LegTopM_1',
    'INTEGRATE STEP Leg3InSocket_15 consumesAffordance Leg_4_LegTopM_1',
    'INTEGRATE STEP Leg4InSocket_3 consumesAffordance Tabletop_1_TabletopSocket4F_1',
    'INTEGRATE STEP Leg1Bolted_5 consumesAffordance Bolt_1_BoltThread_1',
    'INTEGRATE STEP Leg1Bolted_5 consumesAffordance Leg_2_LegBoltHoleF_1',
    'INTEGRATE NO_VALUE Leg2Bolted_9 consumesAffordance ',
    'DETACH STEP Bolt_2_InHolder consumesAffordance Bolt_2_BoltThread_1',
    'INTEGRATE STEP Leg2Bolted_9 consumesAffordance Leg_3_LegBoltHoleF_1',
    'INTEGRATE STEP Leg2Bolted_9 needsAffordance Bolt_2_BoltThread_1',
    'INTEGRATE NO_VALUE Leg3Bolted_13 consumesAffordance ',
    'DETACH STEP Bolt_3_InHolder consumesAffordance Bolt_3_BoltThread_1',
    'INTEGRATE STEP Leg3Bolted_13 consumesAffordance Leg_4_LegBoltHoleF_1',
    'INTEGRATE STEP Leg3Bolted_13 needsAffordance Bolt_3_BoltThread_1',
    'INTEGRATE NO_VALUE Leg4Bolted_2 needsAffordance ',
    'DETACH STEP Bolt_4_InHolder consumesAffordance Bolt_4_BoltThread_1',
    'INTEGRATE STEP Leg4Bolted_2 consumesAffordance Bolt_4_BoltThread_1',
]


def test_the_steps_of_the_table():
    kb, target, strategy = _load("table")
    p = plan(kb, target, strategy=strategy)
    assert _summary(kb, p.steps) == TABLE
    parts = {kb.name(x) for x in p.model.all_parts(p.root)}
    assert parts == {"Tabletop_1", *(f"Leg_{k}" for k in range(1, 5)), *(f"Bolt_{k}" for k in range(1, 5))}
