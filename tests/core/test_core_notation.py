"""The paper's notation for class expressions and satisfied-up-to statements (paper §4.3), and
their JSON form, as units on a tiny vocabulary. Part of the fast test set of ``make mutate``."""

from __future__ import annotations

import pytest

from owlassembly.classexpr import And, Card, Named, Not, OneOf, Only, Or, Some, Value, inv
from owlassembly.reasoning.explain import Classify, Detach, Individual, Individuals, Specify
from owlassembly.reasoning.notation import explanation_str, expr_json, expr_str, prop_str

TTL = """\
ex:hasPart a owl:ObjectProperty .
ex:A a owl:Class .
ex:B a owl:Class .
ex:a1 a ex:A .
ex:b1 a ex:B .
"""
EX = "http://example.org/t#"


@pytest.fixture
def v(small_kb):
    kb = small_kb(TTL)
    ids = {n: kb.iri(f"ex:{n}") for n in ("hasPart", "A", "B", "a1", "b1")}
    return kb, ids


def test_properties_and_their_inverses(v):
    kb, i = v
    assert prop_str(kb, i["hasPart"]) == "hasPart"
    assert prop_str(kb, inv(i["hasPart"])) == "hasPart⁻"
    assert prop_str(kb, 0) == kb.name(0)        # term 0 is a property, not an inverse


def test_expressions_in_manchester_like_notation(v):
    kb, i = v
    p, A, B = i["hasPart"], Named(i["A"]), Named(i["B"])
    thing = Named(kb.tbox.THING_ID)
    assert expr_str(kb, A) == "A" and expr_str(kb, i["A"]) == "A"
    assert expr_str(kb, Individual(i["a1"])) == "a1"
    assert expr_str(kb, Individuals((i["a1"], i["b1"]))) == "[a1, b1]"
    assert expr_str(kb, And((A, B))) == "A and B"
    assert expr_str(kb, Or((A, B))) == "A or B"
    assert expr_str(kb, And((A, Or((A, B))))) == "A and (A or B)"
    assert expr_str(kb, And((A, B)), top=False) == "(A and B)"
    assert expr_str(kb, Not(A)) == "not A"
    assert expr_str(kb, Not(And((A, B)))) == "not (A and B)"
    assert expr_str(kb, OneOf((i["a1"], i["b1"]))) == "{a1, b1}"
    assert expr_str(kb, Some(p, A)) == "hasPart some A"
    assert expr_str(kb, Some(inv(p), Some(p, B))) == "hasPart⁻ some (hasPart some B)"
    assert expr_str(kb, Only(p, A)) == "hasPart only A"
    assert expr_str(kb, Only(p, A), top=False) == "(hasPart only A)"
    assert expr_str(kb, Only(p, And((A, B)))) == "hasPart only (A and B)"
    assert expr_str(kb, Card(p, 1, None, Or((A, B)))) == "hasPart min 1 (A or B)"
    assert expr_str(kb, Value(p, i["b1"])) == "hasPart value b1"
    assert expr_str(kb, Card(p, 2, 2, A)) == "hasPart exactly 2 A"
    assert expr_str(kb, Card(p, 2, 2, thing)) == "hasPart exactly 2"
    assert expr_str(kb, Card(p, 1, None, A)) == "hasPart min 1 A"
    assert expr_str(kb, Card(p, 0, 3, A)) == "hasPart max 3 A"
    assert expr_str(kb, Card(p, 0, 0, A)) == "hasPart exactly 0 A"
    assert expr_str(kb, Card(p, 1, 3, thing)) == "hasPart min 1 and hasPart max 3"
    assert expr_str(kb, Card(p, 1, 3, B)) == "hasPart min 1 B and hasPart max 3 B"
    assert expr_str(kb, And((A, Card(p, 1, 3, B)))) == "A and (hasPart min 1 B and hasPart max 3 B)"
    assert expr_str(kb, "something else") == "something else"


def test_names_and_properties_printed_by_the_caller(v):
    """``lint`` prints qualified names: ``name`` applies to terms, and to properties unless
    ``prop`` is given."""
    kb, i = v
    p, A = i["hasPart"], Named(i["A"])
    q = kb.qname
    kb.prefixes["ex"] = EX
    assert expr_str(kb, Some(p, A), name=q) == "ex:hasPart some ex:A"
    assert expr_str(kb, Some(inv(p), A), name=q) == "ex:hasPart⁻ some ex:A"
    assert expr_str(kb, Only(inv(p), A), name=q, prop=lambda x: f"inverse({q(~x)})" if x < 0 else q(x)) == \
        "inverse(ex:hasPart) only ex:A"
    assert expr_str(kb, Some(p, A), prop=lambda x: "P") == "P some A"
    assert expr_str(kb, Some(0, A), name=q) == f"{q(0)} some ex:A"            # property 0 is no inverse
    assert expr_str(kb, Some(inv(0), A), name=q) == f"{q(0)}⁻ some ex:A"


def test_satisfied_up_to_statements(v):
    kb, i = v
    p, A = i["hasPart"], Named(i["A"])
    assert explanation_str(kb, Classify(i["a1"], A)) == "classify(a1, A)"
    assert explanation_str(kb, Specify(i["a1"], p, Some(p, A), 2)) == "specify(a1, hasPart, hasPart some A, 2)"
    assert explanation_str(kb, Specify(i["a1"], inv(p), Individual(i["b1"]), 1)) == "specify(a1, hasPart⁻, b1, 1)"
    assert explanation_str(kb, Detach(i["a1"], p, Individual(i["b1"]), 3)) == "detach(a1, hasPart, b1, 3)"
    assert explanation_str(kb, "other") == "other"


def test_statements_need_a_class_and_positive_counts():
    with pytest.raises(ValueError, match=r"^classify needs a class$"):
        Classify(1, None)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^specify needs a positive count$"):
        Specify(1, 2, Named(3), 0)
    with pytest.raises(ValueError, match=r"^detach needs a positive count$"):
        Detach(1, 2, Named(3), 0)
    assert Specify(1, 2, Named(3), 1).count == 1 and Detach(1, 2, Named(3), 1).count == 1
    assert Classify(1, Named(3)) == Classify(1, Named(3)) and hash(Individual(1)) == hash(Individual(1))
    assert Individuals((1, 2)).ids == (1, 2)


def test_expressions_as_json(v):
    kb, i = v
    p, A, B = i["hasPart"], Named(i["A"]), Named(i["B"])
    P, a1 = EX + "hasPart", EX + "a1"
    assert expr_json(kb, A) == EX + "A"
    assert expr_json(kb, Individual(i["a1"])) == {"individual": a1}
    assert expr_json(kb, Individuals((i["a1"], i["b1"]))) == {"individuals": [a1, EX + "b1"]}
    assert expr_json(kb, And((A, B))) == {"and": [EX + "A", EX + "B"]}
    assert expr_json(kb, Or((A, B))) == {"or": [EX + "A", EX + "B"]}
    assert expr_json(kb, Not(A)) == {"not": EX + "A"}
    assert expr_json(kb, OneOf((i["a1"],))) == {"oneOf": [a1]}
    assert expr_json(kb, Some(p, A)) == {"some": P, "filler": EX + "A"}
    assert expr_json(kb, Some(inv(p), A)) == {"some": {"inverse": P}, "filler": EX + "A"}
    assert expr_json(kb, Only(p, B)) == {"only": P, "filler": EX + "B"}
    assert expr_json(kb, Value(inv(p), i["a1"])) == {"value": {"inverse": P}, "individual": a1}
    assert expr_json(kb, Card(p, 1, None, A)) == {"card": P, "min": 1, "max": None, "filler": EX + "A"}
    assert expr_json(kb, Card(p, 0, 2, A))["max"] == 2
    assert expr_json(kb, 42) == "42"
    # property ids are term ids: 0 is a named property (the first term), not an inverse
    rdf_type = kb.text(0)
    assert expr_json(kb, Some(0, A)) == {"some": rdf_type, "filler": EX + "A"}
    assert expr_json(kb, Some(inv(0), A)) == {"some": {"inverse": rdf_type}, "filler": EX + "A"}
