"""Pluggable specification methods (paper §5.2): pick, restrict or defer."""

from __future__ import annotations

import dataclasses

import pytest

from owlassembly.agenda import (
    Defer,
    Pattern,
    Pick,
    Restrict,
    load_knowrob_strategy,
    register_specification_method,
)
from owlassembly.agenda.items import ItemKind
from owlassembly.assembly.planning import plan
from owlassembly.classexpr import Named
from owlassembly.errors import PlanningError
from owlassembly.kb import KnowledgeBase

AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"


@pytest.fixture
def kb(knowrob_dir):
    return KnowledgeBase.from_files([knowrob_dir / AIRPLANE], [knowrob_dir])


def _with_method(kb, name):
    s = load_knowrob_strategy(kb, "battat_test:AgendaStrategy_1")
    integrate = Pattern("integrate-any", (ItemKind.INTEGRATE,), prop=kb.iri("ka:needsAffordance"))
    return dataclasses.replace(s, perform=(*s.perform, (integrate, name)))


def test_pick_method_chooses_the_part(knowrob_dir):
    """A method may pick the value: the Porsche body instead of the first body in store order."""
    kb = KnowledgeBase.from_files([knowrob_dir / "knowrob_assembly/owl/assembly_test.owl"], [knowrob_dir])
    porsche = kb.iri("assembly_map:PorscheBody1ChassisSnapInF")

    def prefer_porsche(planner, item, prop, domain, taken):
        return Pick(porsche) if planner.r.is_instance(porsche, domain) else None

    register_specification_method("test_prefer_porsche", prefer_porsche)
    s = load_knowrob_strategy(kb, "assembly_test:AgendaStrategy_1")
    pat = Pattern("integrate-any", (ItemKind.INTEGRATE,), prop=kb.iri("ka:needsAffordance"))
    strat = dataclasses.replace(s, perform=(*s.perform, (pat, "test_prefer_porsche")))
    p = plan(kb, "assemblages:BodyOnChassis", strategy=strat)
    assert p.complete, p.verdict()
    used = {kb.name(o) for st in p.steps for _s, _p, o in st.asserted}
    assert "PorscheBody1ChassisSnapInF" in used and "CamaroBody1ChassisSnapInF" not in used
    default = plan(KnowledgeBase.from_files([knowrob_dir / "knowrob_assembly/owl/assembly_test.owl"],
                                            [knowrob_dir]), "assemblages:BodyOnChassis", strategy=s)
    assert "CamaroBody1ChassisSnapInF" in {kb.name(o) for st in default.steps for _s, _p, o in st.asserted}


def test_defer_method_postpones_an_item(kb):
    deferred = []

    def defer_first(planner, item, prop, domain, taken):
        if not deferred:
            deferred.append(item.serial)
            return Defer("not reachable yet")
        return None

    register_specification_method("test_defer_first", defer_first)
    p = plan(kb, "bt:BattatPlaneBodyWithoutWindow", strategy=_with_method(kb, "test_defer_first"))
    assert p.complete, p.verdict()
    assert [st.outcome.value for st in p.steps].count("deferred") == 1
    assert "deferred: not reachable yet" in [st.note for st in p.steps]


def test_restrict_method(kb):
    def only_chassis_side(planner, item, prop, domain, taken):
        return None if type(domain) is not Named else Restrict(domain)

    register_specification_method("test_restrict", only_chassis_side)
    assert plan(kb, "bt:BattatPlaneBodyWithoutWindow", strategy=_with_method(kb, "test_restrict")).complete


def test_unknown_method_is_a_clear_error(kb):
    with pytest.raises(PlanningError, match="unknown specification method 'NoSuchMethod'"):
        plan(kb, "bt:BattatPlaneBodyWithoutWindow", strategy=_with_method(kb, "NoSuchMethod"))
