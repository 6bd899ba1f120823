"""The validator's ``action-bodies`` check: an action joins two bodies, not more.

Three legs are each bolted to a tabletop, and every bolting (``LegFixedA``, ``LegFixedB``, the
``Table``) requires ``some LegInserted``. The ontology lets one inserted leg satisfy several of those
requirements (the bolt's connection links every assemblage holding the tabletop), and the planner
takes that: it inserts two legs and bolts the third without inserting it, so one action holds a
loose leg and the tabletop together while the bolt goes in. The validator must say so. With one
required class per copy (``repeat:``), the same table is valid, and so is a chain of steps that
requires one sub-assemblage twice on purpose (a cover, then two screws in it: the generated
products of tests/products/test_soundness.py).
"""

from __future__ import annotations

import json

from owlassembly.assembly.actions import designators_json
from owlassembly.assembly.planning import plan
from owlassembly.cli import main
from owlassembly.models.sources import load_source
from owlassembly.validator import ALL_CODES, validate_plan

HEAD = """\
product: {name: Table, namespace: "http://example.org/reuse#", prefix: t}
parts:
  Tabletop:
    affordances:
      - {name: SocketF, type: SlideInAffordanceF, count: 3}
      - {name: ThreadF, type: ScrewAffordanceF, count: 3}
      - {name: TopGrasp, grasp: {kind: PowerGrasp, force: 40, opening: 0.05}}
  Leg:
    affordances:
      - {name: LegTopM, type: SlideInAffordanceM}
      - {name: LegHoleF, type: ScrewAffordanceF}
      - {name: LegGrasp, grasp: {kind: CylindricalGrasp, force: 20, opening: 0.06}}
  Bolt:
    affordances:
      - {name: BoltM, type: ScrewAffordanceM}
      - {name: BoltGrasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.015}}
connections:
  LegInSocket: {kind: slide, consumes: [LegTopM, SocketF], transform: {reference: Tabletop}}
  LegBolted: {kind: screw, consumes: [BoltM, LegHoleF, ThreadF], transform: {reference: Tabletop}}
assemblages:
  LegInserted: {connection: LegInSocket}
"""
TAIL = """\
target: Table
scene:
  parts:
    Tabletop_1: {type: Tabletop}
    Leg: {type: Leg, count: 3}
    Bolt: {type: Bolt, count: 3}
"""
SHARED = HEAD + """\
  LegFixedA: {connection: LegBolted, requires: [LegInserted]}
  LegFixedB: {connection: LegBolted, requires: [LegInserted, LegFixedA]}
  Table: {connection: LegBolted, requires: [LegInserted, LegFixedB]}
""" + TAIL
COPIES = HEAD + """\
  LegFixed: {connection: LegBolted, requires: [LegInserted]}
  Table: {repeat: LegFixed, count: 3}
""" + TAIL


def _plan(path):
    loaded = load_source([str(path)])
    p = plan(loaded.kb, loaded.target, strategy=loaded.strategy)
    data = json.loads(json.dumps({**p.to_json(), "actions": designators_json(p)}))
    return p, data, load_source([str(path)]).kb


def test_a_shared_sub_assemblage_is_reported(tmp_path):
    src = tmp_path / "shared.yaml"
    src.write_text(SHARED, encoding="utf-8")
    p, data, fresh = _plan(src)
    assert p.complete                      # the planner thinks it is done ...
    report = validate_plan(fresh, data)
    assert "action-bodies" in ALL_CODES
    assert report.codes() == ["action-bodies"], report.lines()
    text = report.violations[0].message
    assert "joins 3 bodies, not two" in text and "Leg_3" in text and "Tabletop_1" in text
    # ... but a leg is bolted that no LegInserted holds
    inserted = {x for a in data["assemblages"] if a["types"][0].endswith("#LegInserted") for x in a["parts"]}
    bolted = {x for a in data["assemblages"] if "LegInserted" not in a["types"][0] for x in a["parts"]}
    assert {x for x in bolted if "#Leg_" in x} - inserted


def test_the_cli_rejects_the_planners_complete(tmp_path, capsys):
    src = tmp_path / "shared.yaml"
    src.write_text(SHARED, encoding="utf-8")
    assert main(["plan", str(src)]) == 4
    err = capsys.readouterr().err
    assert "independent validator rejects it" in err and "action-bodies" in err


def test_copies_of_the_required_class_are_valid(tmp_path):
    src = tmp_path / "copies.yaml"
    src.write_text(COPIES, encoding="utf-8")
    p, data, fresh = _plan(src)
    assert p.complete
    report = validate_plan(fresh, data)
    assert report.valid, report.lines()
    legs = [x for a in data["assemblages"] for x in a["parts"] if "#Leg_" in x]
    assert sorted(set(legs)) == [f"http://example.org/reuse#Leg_{i}" for i in (1, 2, 3)]



CHAIN = """\
product: {name: Box, namespace: "http://example.org/box#", prefix: b}
parts:
  Base:
    affordances:
      - {name: BaseRimM, type: SlideInAffordanceM}
      - {name: BaseThreadF, type: ScrewAffordanceF, count: 2}
      - {name: BaseGrasp, grasp: {kind: PowerGrasp, force: 20, opening: 0.1}}
  Cover:
    affordances:
      - {name: CoverRimF, type: SlideInAffordanceF}
      - {name: CoverHoleF, type: ScrewAffordanceF, count: 2}
      - {name: CoverGrasp, grasp: {kind: TopGrasp, force: 10, opening: 0.1}}
  Screw:
    affordances:
      - {name: ScrewM, type: ScrewAffordanceM}
      - {name: ScrewGrasp, grasp: {kind: PinchGrasp, force: 3, opening: 0.01}}
connections:
  CoverOn: {kind: slide, consumes: [CoverRimF, BaseRimM], transform: {reference: Base}}
  Screwed: {kind: screw, consumes: [ScrewM, CoverHoleF, BaseThreadF], transform: {reference: Base}}
assemblages:
  Covered: {connection: CoverOn}
  OneScrew: {connection: Screwed, requires: [Covered]}
  Box: {connection: Screwed, requires: [Covered, OneScrew]}
target: Box
scene:
  parts:
    Base_1: {type: Base}
    Cover_1: {type: Cover}
    Screw: {type: Screw, count: 2}
"""


def test_a_chain_that_requires_one_sub_assemblage_twice_is_valid(tmp_path):
    """Box requires Covered and OneScrew, which requires Covered too: one cover, meant to be shared."""
    src = tmp_path / "box.yaml"
    src.write_text(CHAIN, encoding="utf-8")
    p, data, fresh = _plan(src)
    assert p.complete
    report = validate_plan(fresh, data)
    assert report.valid, report.lines()


def test_with_parts_held_by_fixtures_are_one_body(tmp_path):
    """The bundled plane slides the under body over the chassis and the rear wing, which are two
    sub-assemblies held by one fixture: valid. Without the fixture connections they are two loose bodies."""
    loaded = load_source(product="plane")
    p = plan(loaded.kb, loaded.target, strategy=loaded.strategy)
    data = json.loads(json.dumps({**p.to_json(), "actions": designators_json(p)}))
    fresh = load_source(product="plane").kb
    assert validate_plan(fresh, data).valid
    act = next(a for a in data["actions"] if a["connection_type"].endswith("#UnderBodySlideInFrame"))
    assert len(act["with_parts"]) == 3
    # drop the holder links of the chassis and the rear wing from the initial state
    pl = "http://owlassembly.org/products/plane#"
    for c in ("Chassis_1_OnHolder", "RearWing_1_OnHolder"):
        kb = fresh
        cid = kb.iri(pl + c)
        for t in list(kb.store.match(cid, None, None)):
            kb.store.remove(*t)
    report = validate_plan(fresh, data)
    assert "action-bodies" in report.codes(), report.lines()
