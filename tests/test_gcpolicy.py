"""Planning raises the cyclic collector's thresholds while it runs and restores them after."""

from __future__ import annotations

import gc
import threading

import pytest

from owlassembly import gcpolicy
from owlassembly.assembly.planning import plan
from owlassembly.models import generate as G
from owlassembly.models.generate import to_knowledge_base


@pytest.fixture
def thresholds():
    saved = gc.get_threshold()
    yield
    gc.set_threshold(*saved)


def test_raised_while_planning_and_restored_after(thresholds):
    gc.set_threshold(700, 10, 10)
    seen = []

    @gcpolicy.fewer_collections
    def inner():
        seen.append(gc.get_threshold())

    inner()
    assert seen == [gcpolicy.PLANNING_THRESHOLDS]
    assert gc.get_threshold() == (700, 10, 10)
    kb, target, strategy = to_knowledge_base(G.wide(3))
    assert plan(kb, target, strategy=strategy).complete
    assert gc.get_threshold() == (700, 10, 10)


def test_nested_and_concurrent_calls_restore_once(thresholds):
    gc.set_threshold(500, 5, 5)
    inside = threading.Event()
    release = threading.Event()
    seen = []

    @gcpolicy.fewer_collections
    def slow():
        inside.set()
        release.wait(10)

    @gcpolicy.fewer_collections
    def nested():
        seen.append(gc.get_threshold())

    t = threading.Thread(target=slow)
    t.start()
    inside.wait(10)
    nested()  # ends while slow() still runs: the raised thresholds stay
    seen.append(gc.get_threshold())
    release.set()
    t.join()
    assert seen == [gcpolicy.PLANNING_THRESHOLDS, gcpolicy.PLANNING_THRESHOLDS]
    assert gc.get_threshold() == (500, 5, 5)


def test_an_application_setting_is_not_lowered_or_switched_on(thresholds):
    seen = []

    @gcpolicy.fewer_collections
    def inner():
        seen.append(gc.get_threshold())

    gc.set_threshold(20_000_000, 5, 500)
    inner()
    gc.set_threshold(0, 10, 10)  # automatic collection switched off
    inner()
    assert seen == [(20_000_000, 50, 500), (0, 10, 10)]
    assert gc.get_threshold() == (0, 10, 10)


def test_restored_when_planning_fails(thresholds):
    gc.set_threshold(700, 10, 10)

    @gcpolicy.fewer_collections
    def failing():
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError):
        failing()
    assert gc.get_threshold() == (700, 10, 10)


def test_what_exists_is_frozen_while_planning_and_what_the_plan_made_is_old_after(thresholds):
    gc.set_threshold(700, 10, 10)
    assert gc.get_freeze_count() == 0
    kb, target, strategy = to_knowledge_base(G.wide(20))
    seen = []

    @gcpolicy.fewer_collections
    def inner():
        seen.append(gc.get_freeze_count())
        return plan(kb, target, strategy=strategy)

    p = inner()
    assert p.complete
    assert seen[0] > 1000  # the knowledge base among them
    # nothing stays frozen, and the plan's objects were moved on, not left young: the young
    # generation holds only what was allocated since
    assert gc.get_freeze_count() == 0
    assert gc.get_count()[0] < 700
    assert gc.get_threshold() == (700, 10, 10)


def test_an_application_that_froze_objects_keeps_them_frozen(thresholds):
    gc.set_threshold(700, 10, 10)
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        seen = []

        @gcpolicy.fewer_collections
        def inner():
            seen.append(gc.get_freeze_count())
            return [object() for _ in range(10)]

        inner()
        # still frozen (not unfrozen at the end), and nothing more frozen (young objects moved)
        # — the count only drifts as frozen objects are freed
        assert frozen > 1000 and abs(seen[0] - frozen) < 100 and abs(gc.get_freeze_count() - frozen) < 100
        assert gc.get_threshold() == (700, 10, 10)
    finally:
        gc.unfreeze()
