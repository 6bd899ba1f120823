"""``AssemblyModel.specified`` answers from one walk per belief state (Tarjan's, iterative) and
keeps the answer of every assemblage it reaches. It must agree with the definition — a and every
assemblage it requires, recursively, satisfy their restrictions — on any graph of requirements,
cycles included, whatever assemblage is asked first."""

from __future__ import annotations

import random

import pytest

from owlassembly.assembly.model import AssemblyModel
from owlassembly.models.sources import load_source
from owlassembly.reasoning.core import Reasoner


@pytest.fixture(scope="module")
def model():
    loaded = load_source(product="car")
    return AssemblyModel(loaded.kb, Reasoner(loaded.kb))


def _by_definition(graph: dict[int, list[int]], bad: set[int], a: int) -> bool:
    seen, todo = {a}, [a]
    while todo:
        x = todo.pop()
        if x in bad:
            return False
        for y in graph[x]:
            if y not in seen:
                seen.add(y)
                todo.append(y)
    return True


@pytest.mark.parametrize("seed", range(300))
def test_specified_agrees_with_its_definition_on_random_requirement_graphs(model, monkeypatch, seed):
    rng = random.Random(seed)
    n = rng.randint(1, 14)
    graph = {x: rng.sample(range(n), rng.randint(0, min(3, n))) for x in range(n)}
    bad = {x for x in range(n) if rng.random() < 0.2}
    monkeypatch.setattr(model, "required", lambda a: list(graph[a]))
    monkeypatch.setattr(model, "underspecified", lambda a: a in bad)
    model._memo_version = -2  # a fresh belief state for the memos
    asked = list(range(n))
    rng.shuffle(asked)
    for a in asked:  # in any order: later questions reuse what earlier walks settled
        assert model.specified(a) == _by_definition(graph, bad, a), (graph, bad, a)


def test_a_chain_of_ten_thousand_requirements_needs_no_recursion(model, monkeypatch):
    n = 10_000
    monkeypatch.setattr(model, "required", lambda a: [a + 1] if a + 1 < n else [])
    monkeypatch.setattr(model, "underspecified", lambda a: a == n - 1)
    model._memo_version = -2
    assert model.specified(0) is False
    assert model.specified(n // 2) is False
    model._memo_version = -3
    monkeypatch.setattr(model, "underspecified", lambda a: False)
    assert model.specified(0) is True
