"""The independent plan validator (``owlassembly.validator``, ``owlassembly validate``).

Plans are made here with the planner (on one knowledge base) and validated against a second,
freshly loaded knowledge base in its initial state. Each mutation of a valid plan must be caught
with its own violation code. Individuals the planner creates (``..._15``) are looked up through
the plan's ``actions`` / ``assemblages``; scene individuals come from the product files.
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from owlassembly.assembly.actions import designators_json
from owlassembly.assembly.planning import plan
from owlassembly.authoring import compile_model_file
from owlassembly.cli import main
from owlassembly.kb import KnowledgeBase
from owlassembly.models import ontology_catalog, ontology_path
from owlassembly.models.sources import bundled_product
from owlassembly.validator import ALL_CODES, STRUCTURAL_CODES, PlanInputError, Report, validate_plan, validate_plan_file

OA = "http://owlassembly.org/ontology/assembly#"
KA = "http://knowrob.org/kb/knowrob_assembly.owl#"
PL = "http://owlassembly.org/products/plane#"
CAR = "http://owlassembly.org/products/car#"
RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"
BATTAT_BODY = "http://knowrob.org/kb/battat_toys.owl#BattatPlaneBody"


def plan_json(kb, target: str, strategy: str | None = None, **kw) -> dict:
    """What `owlassembly plan --format json` prints, as parsed JSON."""
    p = plan(kb, target, strategy=strategy, **kw)
    data = p.to_json()
    data["actions"] = designators_json(p)
    return json.loads(json.dumps(data))


def bundled(name: str, **kw) -> tuple[KnowledgeBase, dict]:
    """(a fresh knowledge base in its initial state, a plan made on another copy)."""
    kb, target, strategy = bundled_product(name)
    data = plan_json(kb, target, strategy, **kw)
    return bundled_product(name)[0], data


@pytest.fixture(scope="module")
def plane() -> tuple[KnowledgeBase, dict]:
    return bundled("plane")


@pytest.fixture(scope="module")
def car() -> tuple[KnowledgeBase, dict]:
    return bundled("car")


@pytest.fixture(scope="module")
def battat_plan(knowrob_dir) -> dict:
    """A plan for KnowRob's BattatPlaneBody, made on a private copy of the airplane fixture."""
    planning_kb = KnowledgeBase.from_files([knowrob_dir / AIRPLANE], [str(knowrob_dir)])
    return plan_json(planning_kb, BATTAT_BODY)


def codes(report: Report) -> set[str]:
    return set(report.codes())


def check(kb, data: dict) -> Report:
    report = validate_plan(kb, data)
    assert set(report.codes()) <= ALL_CODES
    return report


def action(data: dict, *, part: str | None = None, assemblage_type: str | None = None) -> dict:
    for a in data["actions"]:
        if (part is None or a["part"] == part) and \
                (assemblage_type is None or a["assemblage_type"] == assemblage_type):
            return a
    raise AssertionError(f"no action with part={part} assemblage_type={assemblage_type}")


def assemblage(data: dict, type_iri: str) -> dict:
    for a in data["assemblages"]:
        if type_iri in a["types"]:
            return a
    raise AssertionError(f"no assemblage of type {type_iri} in the plan")


def consumed(data: dict, connection: str, ns: str = OA) -> list[str]:
    return [o for st in data["steps"] for s, p, o in st["asserted"]
            if s == connection and p == ns + "consumesAffordance"]


def add_step(data: dict, *asserted: list[str]) -> None:
    data["steps"].append({"index": len(data["steps"]) + 1, "kind": "integrate", "asserted": [list(t) for t in asserted],
                          "retracted": []})


def drop_asserted(data: dict, pred) -> int:
    n = 0
    for st in data["steps"]:
        keep = [t for t in st["asserted"] if not pred(t)]
        n += len(st["asserted"]) - len(keep)
        st["asserted"] = keep
    return n


# ---------------------------------------------------------------------------------- valid plans
def test_bundled_plane_plan_is_valid(plane):
    kb, data = plane
    assert data["complete"] and data["actions"]
    before = (len(kb.store), kb.store.version)
    report = check(kb, data)
    assert report.valid, report.lines()
    assert report.violations == [] and report.complete
    assert report.to_json() == {"valid": True, "violations": []}
    assert (len(kb.store), kb.store.version) == before, "the validator must not change the knowledge base"


def test_bundled_car_plan_is_valid(car):
    kb, data = car
    report = check(kb, data)
    assert report.valid, report.lines()


def test_knowrob_battat_plane_body_plan_is_valid(battat_plan, airplane_kb):
    data = battat_plan
    assert data["complete"]
    report = check(airplane_kb, data)          # read only: the shared fixture stays untouched
    assert report.valid, report.lines()
    # the KnowRob vocabulary was used: a mutation in KnowRob terms is caught
    act = data["actions"][0]
    bad = copy.deepcopy(data)
    other = data["actions"][1]["connection"]
    add_step(bad, [other, KA + "consumesAffordance", consumed(data, act["connection"], KA)[0]])
    assert "affordance-reused" in codes(check(airplane_kb, bad))


def test_validator_is_independent_of_the_planner_reasoning():
    # (the CLI module imports the loader, which compiles TBoxes; the library itself does not)
    code = ("import sys, owlassembly.validator; "
            "print(' '.join(m for m in sys.modules if m.startswith('owlassembly')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    forbidden = [m for m in out if m.startswith(("owlassembly.reasoning", "owlassembly.agenda", "owlassembly.tbox",
                                                 "owlassembly.assembly", "owlassembly.assembly.planning"))]
    assert forbidden == []


# ---------------------------------------------------------------------------------- mutations
def test_affordance_consumed_by_a_second_connection(plane):
    kb, data = plane
    bad = copy.deepcopy(data)
    first, second = data["actions"][0], data["actions"][1]
    aff = consumed(data, first["connection"])[0]
    add_step(bad, [second["connection"], OA + "consumesAffordance", aff])
    report = check(kb, bad)
    assert not report.valid
    hits = [v for v in report.violations if v.code == "affordance-reused"]
    assert [v.subject for v in hits] == [aff]
    assert "consumed by 2 connections" in hits[0].message


def test_connection_used_by_two_assemblages(plane):
    kb, data = plane
    first, second = data["actions"][0], data["actions"][1]
    bad = copy.deepcopy(data)
    add_step(bad, [second["assemblage"], OA + "usesConnection", first["connection"]])
    report = check(kb, bad)
    hits = [v for v in report.violations if v.code == "connection-reused"]
    assert [v.subject for v in hits] == [first["connection"]]
    bad["complete"] = False            # structural: reported for incomplete plans too
    assert "connection-reused" in codes(check(kb, bad))


def test_missing_consume_triple(plane):
    kb, data = plane
    act = action(data, part=PL + "BottomWing_1")
    conn = act["connection"]
    aff = PL + "BottomWing_1_BottomWingSlideInChassisF_1"
    assert aff in consumed(data, conn)
    bad = copy.deepcopy(data)
    assert drop_asserted(bad, lambda t: t == [conn, OA + "consumesAffordance", aff]) == 1
    report = check(kb, bad)
    assert {"connection-consumes", "connection-parts"} <= codes(report)
    msgs = [v.message for v in report.violations if v.code == "connection-consumes" and v.subject == conn]
    assert any("consumesAffordance exactly 1 BottomWingSlideInChassisF" in m for m in msgs), msgs


def test_parent_action_before_child(plane):
    kb, data = plane
    pos = {a["assemblage"]: i for i, a in enumerate(data["actions"])}
    pair = next((a["iri"], b) for a in data["assemblages"] for b in a["subassemblages"]
                if a["iri"] in pos and b in pos)
    parent, child = pair
    bad = copy.deepcopy(data)
    acts = bad["actions"]
    acts[pos[parent]], acts[pos[child]] = acts[pos[child]], acts[pos[parent]]
    report = check(kb, bad)
    hits = [v for v in report.violations if v.code == "action-order"]
    assert hits and hits[0].subject == parent
    assert codes(report) == {"action-order"}


def test_release_from_fixtures_dropped(plane):
    kb, data = plane
    act = next(a for a in data["actions"] if a["release_from_fixtures"])
    holder = act["release_from_fixtures"][0]["connection"]
    bad = copy.deepcopy(data)
    next(a for a in bad["actions"] if a["index"] == act["index"])["release_from_fixtures"] = []
    report = check(kb, bad)
    assert codes(report) == {"fixture-not-released"}
    assert report.violations[0].subject == holder


def test_take_out_of_holder_is_optional_when_the_plan_retracts_the_link(plane):
    kb, data = plane
    act = next(a for a in data["actions"] if a["take_out_of_holder"])
    bad = copy.deepcopy(data)
    next(a for a in bad["actions"] if a["index"] == act["index"])["take_out_of_holder"] = []
    assert check(kb, bad).valid, "the plan's detach step already retracted the holder link"


@pytest.mark.parametrize("affordance,words", [
    (PL + "BottomWing_1_BottomWingSlideInChassisF_1", "consumes"),            # consumed by the action
    (PL + "BottomWing_1_BottomWingSlideInUnderBodyM_1", "not a GraspingAffordance"),
    (PL + "Window_1_WindowGrasp_1", "not an affordance of BottomWing_1"),    # another part's grasp
])
def test_bad_grasp_affordance(plane, affordance, words):
    kb, data = plane
    bad = copy.deepcopy(data)
    act = action(bad, part=PL + "BottomWing_1")
    act["grasp"]["affordance"] = affordance
    report = check(kb, bad)
    assert codes(report) == {"not-graspable"}
    assert any(words in v.message for v in report.violations), report.lines()


def test_grasp_blocked_by_an_established_connection(plane):
    kb, data = plane
    wheel = action(data, part=PL + "FrontWheel_2")        # the second front wheel
    first = action(data, part=PL + "FrontWheel_1")
    assert first["index"] < wheel["index"]
    # the first wheel's connection (built earlier) blocks the second wheel's grasp: violation
    bad = copy.deepcopy(data)
    add_step(bad, [first["connection"], OA + "blocksAffordance", wheel["grasp"]["affordance"]])
    report = check(kb, bad)
    assert codes(report) == {"not-graspable"}
    assert "blocks" in report.violations[0].message
    # the second wheel's connection blocks the first wheel's grasp, but it is made later: fine
    ok = copy.deepcopy(data)
    add_step(ok, [wheel["connection"], OA + "blocksAffordance", first["grasp"]["affordance"]])
    assert check(kb, ok).valid


def test_grasp_through_a_rigidly_connected_part(car):
    kb, data = car
    acts = data["actions"]
    # an action whose mobile part was connected to another part by an earlier action
    k, act, other = next((k, a, q) for k, a in enumerate(acts) for b in acts[:k]
                         for q in [b["part"], *b["with_parts"]]
                         if a["part"] in [b["part"], *b["with_parts"]] and q != a["part"]
                         and q not in a["with_parts"])
    grasp = next(str(kb.text(o)) for _s, _p, o in kb.store.match(kb.iri(other), kb.iri(OA + "hasAffordance"), None)
                 if "Grasp" in kb.text(o))
    good = copy.deepcopy(data)
    good["actions"][k]["grasp"].update(affordance=grasp, via=other)
    assert check(kb, good).valid, check(kb, good).lines()
    bad = copy.deepcopy(data)
    bad["actions"][k]["grasp"].update(affordance=CAR + "Seat_1_SeatGrasp_1", via=None)
    assert codes(check(kb, bad)) == {"not-graspable"}


def test_subassemblage_without_connection(plane):
    kb, data = plane
    child = assemblage(data, PL + "RearWingWithLeftWheel")
    parent = assemblage(data, PL + "RearWingWithWheels")
    bad = copy.deepcopy(data)
    assert drop_asserted(bad, lambda t: t[0] == child["iri"] and t[1] == OA + "usesConnection") == 1
    report = check(kb, bad)
    hits = [v for v in report.violations if v.code == "restriction"]
    assert parent["iri"] in {v.subject for v in hits}
    assert any("linksAssemblage some RearWingWithLeftWheel" in v.message for v in hits)


@pytest.fixture(scope="module")
def plane_body() -> tuple[KnowledgeBase, dict]:
    """A plan of the plane's PlaneBody, a goal in the middle of the tree named by its parent."""
    kb, _target, strategy = bundled_product("plane")
    return bundled_product("plane")[0], plan_json(kb, PL + "PlaneBody", strategy)


def without_partner(data: dict) -> dict:
    """The PlaneBody plan without TopWingFixedOnBody (a linkedByAssemblage partner PlaneBody requires)
    and the TopWingOnBody it is built on."""
    gone = set()
    for t in ("TopWingFixedOnBody", "TopWingOnBody"):
        partner = assemblage(data, PL + t)
        gone |= {partner["iri"], partner["connection"]}
    bad = copy.deepcopy(data)
    drop_asserted(bad, lambda t: t[0] in gone)
    bad["actions"] = [a for a in bad["actions"] if a["assemblage"] not in gone]
    return bad


def test_complete_claim_without_required_linked_by_partner(plane_body):
    kb, data = plane_body
    bad = without_partner(data)
    report = check(kb, bad)
    assert codes(report) == {"restriction", "target-not-reached"}
    root = data["root"]
    assert {v.subject for v in report.violations} == {root}
    assert any("linkedByAssemblage exactly 1 TopWingFixedOnBody" in v.message for v in report.violations)


def test_incomplete_plan_gets_structural_checks_only(plane_body):
    kb, data = plane_body
    partial = without_partner(data)
    partial["complete"] = False
    report = check(kb, partial)
    assert report.valid and not report.complete
    assert any("incomplete" in n for n in report.notes)
    # ... but a structural violation is still one
    act = data["actions"][0]
    aff = consumed(data, act["connection"])[0]
    add_step(partial, [data["actions"][1]["connection"], OA + "consumesAffordance", aff])
    report = check(kb, partial)
    assert not report.valid and codes(report) <= STRUCTURAL_CODES and "affordance-reused" in codes(report)


def test_genuinely_incomplete_plan_is_valid_as_far_as_it_goes():
    kb0, data = bundled("plane", max_steps=20)
    assert not data["complete"]
    report = check(kb0, data)
    assert report.valid and not report.complete, report.lines()


STACK_YAML = """\
product:
  name: Stack
  namespace: http://example.org/stack#
  prefix: stack
parts:
  Block:
    affordances:
      - {name: BlockTopF, type: SlideInAffordanceF}
      - {name: BlockBottomM, type: SlideInAffordanceM}
      - {name: BlockGrasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.04}}
connections:
  BlockOnBlock:
    kind: slide
    consumes: [BlockTopF, BlockBottomM]
    transform: {reference: Block, translation: 0 0 0.05}
assemblages:
  TwoBlocks:
    connection: BlockOnBlock
    parts: [{type: Block, count: 2}]
target: TwoBlocks
scene:
  parts:
    Block_1: {type: Block, pose: 0 0 0}
    Block_2: {type: Block, pose: 0.2 0 0}
"""


def test_part_filling_two_roles(tmp_path):
    S = "http://example.org/stack#"
    src = tmp_path / "stack.yaml"
    src.write_text(textwrap.dedent(STACK_YAML), encoding="utf-8")
    ttl = compile_model_file(src, tmp_path / "stack.ttl")

    def load() -> KnowledgeBase:
        return KnowledgeBase.from_files([ttl, ontology_path("agenda")], catalog=ontology_catalog())

    data = plan_json(load(), S + "TwoBlocks")
    kb = load()
    assert check(kb, data).valid
    (act,) = data["actions"]
    other = act["with_parts"][0]
    bad = copy.deepcopy(data)
    for st in bad["steps"]:           # the connection takes both affordances from the mobile block
        for t in st["asserted"]:
            if t[1] == OA + "consumesAffordance" and t[2].startswith(other + "_"):
                t[2] = t[2].replace(other + "_", act["part"] + "_")
    bad["actions"][0]["with_parts"] = [act["part"]]
    report = check(kb, bad)
    hits = [v for v in report.violations if v.code == "part-reused"]
    assert [v.subject for v in hits] == [act["part"]]
    assert "hasAtomicPart exactly 2 Block" in hits[0].message
    bad["complete"] = False            # structural: reported for incomplete plans too
    assert "part-reused" in codes(check(kb, bad))


# ---------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("mutate,words", [
    (lambda d: d.pop("steps"), "no 'steps'"),
    (lambda d: d.update(complete="yes"), "'complete'"),
    (lambda d: d["steps"][0].update(asserted=[["a", "b"]]), "triple"),
    (lambda d: d["actions"][0].pop("assemblage"), "'assemblage'"),
])
def test_malformed_plans_are_rejected(plane, mutate, words):
    kb, data = plane
    bad = copy.deepcopy(data)
    mutate(bad)
    with pytest.raises(PlanInputError, match=words):
        validate_plan(kb, bad)
    with pytest.raises(PlanInputError):
        validate_plan(kb, [])             # type: ignore[arg-type]


def test_plan_for_another_knowledge_base_is_rejected(plane, car):
    _kb, data = plane
    car_kb, _ = car
    with pytest.raises(PlanInputError, match=r"does not contain|not in the knowledge base"):
        validate_plan(car_kb, data)
    kb, _ = plane
    bad = copy.deepcopy(data)
    bad["actions"][0]["grasp"]["affordance"] = PL + "NoSuchAffordance"
    with pytest.raises(PlanInputError, match="NoSuchAffordance"):
        validate_plan(kb, bad)


def test_retracting_an_absent_triple_is_rejected(plane):
    kb, data = plane
    bad = copy.deepcopy(data)
    bad["steps"][0]["retracted"] = [[PL + "Chassis_1", OA + "hasAffordance", PL + "Window_1_WindowGrasp_1"]]
    with pytest.raises(PlanInputError, match="retracts"):
        validate_plan(kb, bad)


def test_validate_plan_file(plane, tmp_path):
    kb, data = plane
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    assert validate_plan_file(kb, path).valid
    (tmp_path / "broken.json").write_text("{", encoding="utf-8")
    with pytest.raises(PlanInputError, match="not valid JSON"):
        validate_plan_file(kb, tmp_path / "broken.json")
    with pytest.raises(PlanInputError, match="no such plan file"):
        validate_plan_file(kb, tmp_path / "missing.json")


# ---------------------------------------------------------------------------------- CLI
def write(tmp_path: Path, name: str, data: object) -> str:
    path = tmp_path / name
    path.write_text(json.dumps(data), encoding="utf-8")
    return str(path)


def test_cli_validate(plane, car, tmp_path, capsys):
    _kb, data = plane
    good = write(tmp_path, "plane.json", data)
    assert main(["validate", good, "--product", "plane"]) == 0
    assert "VALID: 0 violations" in capsys.readouterr().out
    assert main(["validate", write(tmp_path, "car.json", car[1])]) == 0   # product guessed from the target
    capsys.readouterr()
    bad = copy.deepcopy(data)
    next(a for a in bad["actions"] if a["release_from_fixtures"])["release_from_fixtures"] = []
    assert main(["validate", write(tmp_path, "bad.json", bad), "--format", "json"]) == 3
    out = json.loads(capsys.readouterr().out)
    assert out["valid"] is False and [v["code"] for v in out["violations"]] == ["fixture-not-released"]
    assert set(out["violations"][0]) == {"code", "subject", "message"}


def test_cli_validate_bad_input(plane, tmp_path, capsys):
    _kb, data = plane
    broken = tmp_path / "broken.json"
    broken.write_text("{not json", encoding="utf-8")
    assert main(["validate", str(broken)]) == 1
    err = capsys.readouterr().err
    assert "not valid JSON" in err and "Traceback" not in err
    assert main(["validate", str(tmp_path / "nope.json")]) == 1
    capsys.readouterr()
    assert main(["validate", write(tmp_path, "plane.json", data), "--product", "car"]) == 1
    assert "not in the knowledge base" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_validate_knowrob(knowrob_dir, battat_plan, tmp_path, capsys):
    path = write(tmp_path, "battat.json", battat_plan)
    rc = main(["validate", path, str(knowrob_dir / AIRPLANE), "--package-path", str(knowrob_dir)])
    assert rc == 0, capsys.readouterr().out
    capsys.readouterr()
    assert main(["validate", path]) == 1          # no FILEs, and not a bundled product's plan
    assert "give the ontology FILEs" in capsys.readouterr().err
