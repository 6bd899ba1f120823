"""The validator's mirror of a task's beliefs (issue 17: replanning latency): the string graph the
independent validator checks a repair on is built once per task and then follows the store by
each operation's changes. It must always equal a graph built afresh from the store, give the same
verdicts as a check without it, survive rolled-back repairs and rejected operations, and rebuild
itself whenever it cannot follow."""

from __future__ import annotations

from pathlib import Path

import pytest

from owlassembly.errors import BeliefConflictError, PlanningError
from owlassembly.loop import ActionRequest, AssemblyTask, simulate
from owlassembly.loop import repair as repair_module
from owlassembly.loop.repair import check_remaining, remaining_plan_json
from owlassembly.models.sources import bundled_product, load_source, require_target
from owlassembly.validator import (
    RDF_TYPE,
    SUBCLASS,
    Graph,
    Mirror,
    PlanInputError,
    Report,
    Violation,
    graph_from_kb,
    validate_final,
)

ROOT = Path(__file__).resolve().parents[2]


def _task(product: str) -> AssemblyTask:
    loaded = bundled_product(product) if not product.endswith(".yaml") else load_source([product])
    return AssemblyTask(loaded.kb, require_target(loaded), strategy=loaded.strategy)


def _triples(g: Graph) -> set:
    return set(g.triples())


def _assert_follows(t: AssemblyTask) -> None:
    """The mirror, where it claims to be current, holds exactly the store's triples."""
    mirror = t.mirror
    assert mirror is not None and mirror.graph is not None
    if mirror.version == t.kb.store.version:
        assert _triples(mirror.graph) == _triples(graph_from_kb(t.kb))
        assert mirror.graph.size == len(t.kb.store)


def _spare_then_vanish(t: AssemblyTask, name: str):
    req = t.next_action()
    assert isinstance(req, ActionRequest)
    t.perceive({"kind": "part-appeared", "part": name, "type": t.kb.text(req.action.mobile_type)})
    return t.perceive({"kind": "part-vanished", "part": t.kb.text(req.action.mobile)})


@pytest.mark.parametrize("product", ["plane", "car", str(ROOT / "docs/examples/gearbox.yaml"),
                                     str(ROOT / "tests/products/table.yaml")],
                         ids=lambda p: Path(p).stem)
def test_the_mirror_follows_the_store_through_a_run_with_repairs(product):
    t = _task(product)
    k = 0
    while True:
        req = t.next_action()
        if not isinstance(req, ActionRequest):
            break
        k += 1
        if k <= 3:   # (a part vanishing at every action would take built assemblages apart for ever)
            res = _spare_then_vanish(t, f"MirrorSpare{k}")
            assert res.replanned
            _assert_follows(t)
            # a spare the plan does not use appears (no repair: the mirror follows)
            t.perceive({"kind": "part-appeared", "part": f"Extra{k}", "type": t.kb.text(req.action.mobile_type)})
            _assert_follows(t)
        req = t.next_action()
        if isinstance(req, ActionRequest):
            t.report(req.id, True)
            _assert_follows(t)
    assert t.repairs >= 1 and k < 60
    # built once (at the first repair check), then kept up to date
    assert t.mirror is not None and t.mirror.rebuilds == 1, t.mirror.rebuilds
    assert t.done()


def test_a_check_on_the_mirror_gives_the_verdict_of_a_fresh_graph_at_every_step():
    t = _task("plane")
    seen_invalid = False
    while True:
        data = remaining_plan_json(t)
        for plan in (data, {**data, "actions": data["actions"][1:]}, {**data, "actions": data["actions"][::-1]}):
            with_mirror = check_remaining(t) if plan is data else validate_final(
                t.kb, plan, mirror=repair_module.mirror_of(t))
            fresh = validate_final(t.kb, plan)
            assert (with_mirror.valid, with_mirror.complete) == (fresh.valid, fresh.complete)
            assert sorted(map(str, with_mirror.violations)) == sorted(map(str, fresh.violations))
            seen_invalid |= not fresh.valid
            _assert_follows(t)   # a validation leaves the mirror as it found it
        req = t.next_action()
        if not isinstance(req, ActionRequest):
            break
        t.report(req.id, True)
    assert seen_invalid, "the altered plans must give violations, or the comparison proves little"


def test_a_repair_the_validator_refuses_is_taken_back_in_the_mirror_too(monkeypatch):
    """The check runs on the mirror (with the substitution in it) and refuses: the substitution
    is rolled back in the store and in the mirror, the task replans, and the mirror still
    follows without a rebuild."""
    real = repair_module.validate_final

    def refuse(kb, plan_json, *, mirror=None):
        real(kb, plan_json, mirror=mirror)
        return Report(False, [Violation("restriction", "x", "made up for the test")], True, [])

    t = _task("plane")
    res = _spare_then_vanish(t, "Warmup")   # builds the mirror
    assert "plan repaired" in res.message
    monkeypatch.setattr(repair_module, "validate_final", refuse)
    res = _spare_then_vanish(t, "Refused")
    assert res.replanned and "plan repaired" not in res.message
    assert any("the validator disagrees" in e.text for e in t.timeline if e.kind == "repair")
    _assert_follows(t)
    assert t.mirror is not None and t.mirror.rebuilds == 1
    monkeypatch.undo()
    res = _spare_then_vanish(t, "Accepted")
    assert "plan repaired" in res.message
    _assert_follows(t)
    ok, lines = simulate(t, None, seed=0)
    assert ok, "\n".join(lines)


def test_a_rejected_operation_leaves_a_mirror_that_rebuilds():
    t = _task("plane")
    _spare_then_vanish(t, "First")
    mirror = t.mirror
    assert mirror is not None and mirror.version == t.kb.store.version
    with pytest.raises(BeliefConflictError):
        t.report("A999", True)
    with pytest.raises(BeliefConflictError):
        t.perceive({"kind": "part-vanished", "part": "http://example.org/no-such-part"})
    # a change made outside any operation: the mirror cannot follow it and says so
    st = t.kb.store
    st.add(t.root, t.kb.iri(RDF_TYPE), t.kb.iri(RDF_TYPE))
    assert mirror.version != st.version
    st.remove(t.root, t.kb.iri(RDF_TYPE), t.kb.iri(RDF_TYPE))
    res = _spare_then_vanish(t, "Second")
    assert "plan repaired" in res.message
    assert mirror.rebuilds == 2
    _assert_follows(t)


def test_a_validation_that_raises_leaves_no_half_changed_mirror():
    t = _task("car")
    _spare_then_vanish(t, "First")
    mirror = repair_module.mirror_of(t)
    data = remaining_plan_json(t)
    root, target = t.kb.text(t.root), t.kb.text(t.plan.target)
    # undoing the step takes a triple of the store out of the graph; then the check refuses the
    # plan (an IRI the knowledge base lacks)
    bad = {**data, "steps": [{"index": 1, "asserted": [[root, RDF_TYPE, target],
                                                       [root, RDF_TYPE, "http://example.org/NotThere"]],
                              "retracted": []}]}
    with pytest.raises(PlanInputError, match="does not contain"):
        validate_final(t.kb, bad, mirror=mirror)
    g = mirror.current(t.kb)
    assert _triples(g) == _triples(graph_from_kb(t.kb))


def test_the_mirror_drops_its_ontology_when_a_change_touches_the_schema():
    t = _task("car")
    mirror = Mirror()
    g = mirror.current(t.kb)
    onto = mirror.ontology()
    assert mirror.ontology() is onto
    kb, st = t.kb, t.kb.store
    a, b = kb.iri("http://example.org/A", create=True), kb.iri("http://example.org/B", create=True)
    v0 = st.version
    st.add(a, kb.iri(RDF_TYPE), b)
    assert mirror.advance(kb, [(True, (a, kb.iri(RDF_TYPE), b))], v0, st.version)
    assert mirror.ontology() is onto    # an ABox triple: the ontology stays
    v1 = st.version
    sub = kb.iri(SUBCLASS)
    st.add(a, sub, b)
    assert mirror.advance(kb, [(True, (a, sub, b))], v1, st.version)
    assert mirror.ontology() is not onto
    assert "http://example.org/B" in mirror.ontology().class_closure("http://example.org/A")[0]
    # changes that do not start where the mirror is: it will not apply them
    assert not mirror.advance(kb, [(False, (a, sub, b))], v1, st.version)
    assert mirror.version is None
    assert mirror.current(kb) is not g and mirror.rebuilds == 2


def test_an_operation_that_raises_keeps_what_its_transactions_did_and_drops_the_mirror(monkeypatch):
    """The outermost operation's store transaction (which feeds the mirror) takes back nothing on
    an error: what the operation's own transactions committed stays, as before; the mirror, which
    cannot know, rebuilds when next used."""
    t = _task("plane")
    _spare_then_vanish(t, "First")   # a repair: the mirror is built
    assert t.mirror is not None and t.mirror.version == t.kb.store.version
    req = t.next_action()
    assert isinstance(req, ActionRequest)
    part = req.action.mobile

    def broken(why):
        raise PlanningError("replanning failed (made up for the test)")

    monkeypatch.setattr(t, "replan", broken)
    with pytest.raises(PlanningError):   # no spare: the vanished part makes the task replan
        t.perceive({"kind": "part-vanished", "part": t.kb.text(part)})
    assert not any(True for _ in t.kb.store.match(part, None, None)), "the part left the beliefs"
    assert t.mirror.version is None
    monkeypatch.undo()
    g = t.mirror.current(t.kb)
    assert _triples(g) == _triples(graph_from_kb(t.kb)) and t.mirror.rebuilds == 2
