"""Soundness of planning on products a user would write (tests/products/*.yaml) and on random
products (owlassembly.models.generate), checked from the raw triples of the belief state.

Properties of every generated case (Hypothesis; ``OWLASSEMBLY_HYPOTHESIS_EXAMPLES`` examples per
test, default 25 — ``make test`` on a developer's machine, about 7 s; CI runs 300, ``.ci/run``.
Hypothesis draws small products first and larger ones later, so 100 examples take about 60 s):

(a) the scene has every needed part -> the plan is complete;
(b) a needed part is missing -> the plan is incomplete;
(c) spare and decoy parts never change the verdict;
(d) in a complete plan every affordance is consumed by at most one connection, every (non-holder)
    connection joins at least two distinct parts, no connection is used by two assemblages, and no
    part gains or loses an affordance (``support.soundness_violations``);
(e) the plan validator (``owlassembly.validator``), given a fresh knowledge base in the initial
    state, agrees with the verdict.

Deterministic: ``derandomize`` and one fixed ``@seed`` for all five properties, no example
database. With the same seed and strategy the five tests draw the same examples, so each generated
product is compiled and planned once per session (``outcome`` remembers the result per spec); a
property test run alone computes what it needs itself.
"""

from __future__ import annotations

import functools
import json
import os
import random
from dataclasses import dataclass

import pytest
from hypothesis import HealthCheck, given, note, seed, settings
from hypothesis import strategies as st
from support import has_affordance, load_yaml_product, part_connections, part_usage, product_file, soundness_violations

from owlassembly.assembly.actions import designators_json
from owlassembly.assembly.planning import plan
from owlassembly.models.generate import MODULE_KINDS, Module, deep, mixed, part_count, random_product, to_yaml, wide
from owlassembly.validator import validate_plan

EXAMPLES = int(os.environ.get("OWLASSEMBLY_HYPOTHESIS_EXAMPLES", "25"))
PROPERTY = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None, print_blob=False,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
MAX_PARTS = 12          # the finished product, base included
#: the property tests draw the same products and remember each outcome (``outcome``): under
#: pytest-xdist (``make test``, ``--dist loadgroup``) they run on one worker, so each generated
#: product is planned once per session, not once per test
SHARED = pytest.mark.xdist_group("soundness-properties")


# ---------------------------------------------------------------------------------- helpers
def run(source):
    """Plan a product (file or spec): (plan, kb after planning, the initial hasAffordance pairs)."""
    kb, target, strategy = load_yaml_product(source)
    initial = has_affordance(kb)
    return plan(kb, target, strategy=strategy), kb, initial


@functools.cache
def planned(name: str):
    """``run`` on tests/products/NAME.yaml, once per process: the tests below only read the plan
    and the knowledge base after planning (``validator_report`` loads a fresh one)."""
    return run(product_file(name))


def plan_json(p) -> dict:
    """The plan as the CLI writes it (``plan --format json``): what the validator reads."""
    return dict(p.to_json(), actions=designators_json(p))


def validator_report(source, p):
    return validate_json(source, plan_json(p))


def validate_json(source, plan: dict):
    kb0, _t, _s = load_yaml_product(source)          # a fresh knowledge base: the initial state
    return validate_plan(kb0, plan)


@dataclass
class Outcome:
    """What planning a generated spec gave (remembered per spec: Hypothesis draws the same small
    products again and again, within a test and across the tests)."""

    complete: bool
    verdict: str
    violations: list[str]
    usage: dict[str, int]
    plan: dict                  # the plan's JSON (``plan_json``), for the validator
    report: object = None       # the validator's report, when asked for


_OUTCOMES: dict[str, Outcome] = {}


def outcome(spec: dict, *, validate: bool = False) -> Outcome:
    key = json.dumps(spec)           # the spec as written (order kept): one key per product
    out = _OUTCOMES.get(key)
    if out is None:
        p, kb, initial = run(spec)
        out = Outcome(p.complete, p.verdict(), soundness_violations(kb, initial), dict(part_usage(kb)), plan_json(p))
        _OUTCOMES[key] = out
    if validate and out.report is None:
        # the plan as planned (remembered as JSON), checked on a fresh knowledge base
        out.report = validate_json(spec, out.plan)
    return out


def _short(iri: str) -> str:
    return iri.rsplit("#", 1)[-1]


# ---------------------------------------------------------------------------------- the user's products
def test_every_product_file_compiles():
    from owlassembly.authoring import compile_model
    for name in ("table", "table_spare", "table_missing", "gearbox", "chain", "diamond"):
        assert compile_model(product_file(name)).startswith("# ")


def test_table_is_complete_with_each_leg_and_bolt_used_once():
    p, kb, initial = planned("table")
    assert p.complete, p.verdict()
    assert soundness_violations(kb, initial) == []
    use = part_usage(kb)
    assert {f"Leg_{i}": use[f"Leg_{i}"] for i in range(1, 5)} == {f"Leg_{i}": 2 for i in range(1, 5)}, \
        "every leg is slid into one socket and fixed by one bolt"
    assert {f"Bolt_{i}": use[f"Bolt_{i}"] for i in range(1, 5)} == {f"Bolt_{i}": 1 for i in range(1, 5)}


def test_table_with_spares_and_decoys():
    p, kb, initial = planned("table_spare")
    assert p.complete, p.verdict()
    assert soundness_violations(kb, initial) == []
    use = part_usage(kb)
    legs = {k: v for k, v in use.items() if k.startswith("Leg_")}
    bolts = {k: v for k, v in use.items() if k.startswith("Bolt_")}
    assert len(legs) == 4 and set(legs.values()) == {2}, legs
    assert len(bolts) == 4 and set(bolts.values()) == {1}, bolts
    assert not [k for k in use if k.split("_")[0] in ("Knob", "WoodScrew", "Shelf")], "decoys stay unused"


def test_table_with_a_missing_bolt_is_incomplete():
    p, kb, initial = planned("table_missing")
    assert not p.complete, "three bolts cannot fix four legs"
    assert p.unsatisfied


def test_gearbox_uses_each_screw_once():
    p, kb, initial = planned("gearbox")
    assert p.complete, p.verdict()
    assert soundness_violations(kb, initial) == []
    use = part_usage(kb)
    assert use["Screw_1"] == 1 and use["Screw_2"] == 1, dict(use)


def test_chain_is_complete():
    p, kb, initial = planned("chain")
    assert p.complete, p.verdict()
    assert soundness_violations(kb, initial) == []
    use = part_usage(kb)
    assert [use[f"Block{i}_1"] for i in range(6)] == [1, 2, 2, 2, 2, 1]


def test_diamond_is_complete_with_one_shared_sub_assemblage():
    p, kb, initial = planned("diamond")
    assert p.complete, p.verdict()
    assert soundness_violations(kb, initial) == []
    posts = [c for c in part_connections(kb) if _short(c).startswith("PostInBase")]
    assert len(posts) == 1, f"D is shared: one post in one base, got {posts}"
    assert part_usage(kb) == {"Base_1": 1, "Post_1": 3, "LeftArm_1": 2, "RightArm_1": 2, "Crossbar_1": 1}


@pytest.mark.parametrize("name", ["table", "table_spare", "table_missing", "gearbox", "chain", "diamond"])
def test_validator_agrees_on_the_product_files(name):
    p, kb, initial = planned(name)
    report = validator_report(product_file(name), p)
    sound = soundness_violations(kb, initial) == []
    assert report.valid == sound, "\n".join(report.lines())
    assert report.complete == p.complete


# ---------------------------------------------------------------------------------- the generators
def test_generators_are_deterministic():
    a = random_product(random.Random(7), spares=2, decoys=2, missing=True)
    b = random_product(random.Random(7), spares=2, decoys=2, missing=True)
    assert to_yaml(a.spec) == to_yaml(b.spec) and a.missing == b.missing
    assert mixed(12, random.Random(3)) == mixed(12, random.Random(3))
    plain = random_product(random.Random(7))
    assert plain.modules == a.modules and plain.needed == a.needed, "the scene knobs never change the product"
    assert plain.complete and not a.complete and a.missing


@pytest.mark.parametrize("spec", [wide(1), wide(4), wide(4, distinct_holes=True), deep(1), deep(2), deep(4)],
                         ids=["wide1", "wide4", "wide4-distinct", "deep1", "deep2", "deep4"])
def test_wide_and_deep_plan_completely_and_soundly(spec):
    p, kb, initial = run(spec)
    assert p.complete, p.verdict()
    assert soundness_violations(kb, initial) == []


# ---------------------------------------------------------------------------------- strategies
@st.composite
def module_lists(draw, budget: int = MAX_PARTS - 1) -> list[Module]:
    out: list[Module] = []
    used = 0
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(list(MODULE_KINDS)))
        lo, hi = MODULE_KINDS[kind]
        m = Module(kind, draw(st.integers(lo, hi)), draw(st.booleans()))
        if used + part_count(m) > budget:
            break
        out.append(m)
        used += part_count(m)
    if not out:
        out.append(Module("legs", 1, False))
    # a chain of identical blocks leaves no single part to build on: only as the last module
    return [Module(m.kind, m.size, False) if (m.kind == "chain" and m.variant and m.size > 1 and i < len(out) - 1)
            else m for i, m in enumerate(out)]


cases = st.fixed_dictionaries({
    "modules": module_lists(),
    "seed": st.integers(0, 63),     # host choices, one or several hole types
    "base_holder": st.booleans(),
    "fastener_tray": st.booleans(),
    "established_holder": st.booleans(),
})

#: One scenario per example: a product (case), and the scene changes (spares, decoys, a missing part).
#: Every property test draws from this same strategy with the same seed, so all of them see the
#: same examples, and each product is planned once (outcomes are remembered per spec).
scenarios = st.tuples(cases, st.integers(0, 3), st.integers(0, 3), st.booleans())
SCENARIO_SEED = 20180710        # AAMAS 2018


def product(case: dict, **scene):
    return random_product(random.Random(case["seed"]), modules=case["modules"], base_holder=case["base_holder"],
                          fastener_tray=case["fastener_tray"], established_holder=case["established_holder"],
                          **scene)


def show(gp, o: Outcome | None = None) -> str:
    note(to_yaml(gp.spec))
    text = gp.describe()
    if o is not None:
        text += "\n" + o.verdict
        if o.violations:
            text += "\nviolations: " + "; ".join(o.violations)
    return text


def scenario_products(scenario):
    """The products of a scenario: as generated, with the part left out, and with the scene changes."""
    case, spares, decoys, missing = scenario
    return {"plain": product(case), "missing": product(case, missing=True),
            "changed": product(case, missing=missing, spares=spares, decoys=decoys)}


# ---------------------------------------------------------------------------------- properties
@SHARED
@seed(SCENARIO_SEED)
@PROPERTY
@given(scenarios)
def test_a_complete_when_the_scene_has_every_part(scenario):
    gp = scenario_products(scenario)["plain"]
    assert gp.complete
    o = outcome(gp.spec)
    assert o.complete, show(gp, o)


@SHARED
@seed(SCENARIO_SEED)
@PROPERTY
@given(scenarios)
def test_b_incomplete_when_a_part_is_missing(scenario):
    gp = scenario_products(scenario)["missing"]
    assert gp.missing is not None
    o = outcome(gp.spec)
    if o.complete:
        note("parts used: " + ", ".join(sorted(k for k, v in o.usage.items() if v)))
    assert o.complete is False, show(gp, o)


@SHARED
@seed(SCENARIO_SEED)
@PROPERTY
@given(scenarios)
def test_c_spares_and_decoys_do_not_change_the_verdict(scenario):
    _case, spares, decoys, missing = scenario
    gps = scenario_products(scenario)
    base, changed = gps["missing" if missing else "plain"], gps["changed"]
    o0, o1 = outcome(base.spec), outcome(changed.spec)
    assert o0.complete == o1.complete, (f"without extras: complete={o0.complete}, with {spares} spare(s) and "
                                        f"{decoys} decoy(s): complete={o1.complete}\n" + show(changed, o1))


@SHARED
@seed(SCENARIO_SEED)
@PROPERTY
@given(scenarios)
def test_d_complete_plans_are_sound(scenario):
    for label, gp in scenario_products(scenario).items():
        o = outcome(gp.spec)
        if o.complete:
            assert o.violations == [], f"{label}: " + show(gp, o)


@SHARED
@seed(SCENARIO_SEED)
@PROPERTY
@given(scenarios)
def test_e_the_validator_agrees(scenario):
    gp = scenario_products(scenario)["changed"]
    o = outcome(gp.spec, validate=True)
    report = o.report
    note("\n".join(report.lines()))
    assert report.complete == o.complete
    if report.valid and report.complete:
        assert gp.complete, "the validator accepts a complete plan for a scene that misses a part\n" + show(gp, o)
    if o.complete:
        # a claimed-complete plan is right iff it is sound and the scene can make the product
        right = o.violations == [] and gp.complete
        assert report.valid == right, (f"validator valid={report.valid}; independent check: "
                                       f"{o.violations or 'sound'}; scene has every part: {gp.complete}\n"
                                       + show(gp, o))
