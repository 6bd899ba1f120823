"""Consistency strategies as data (paper §5.2): focus patterns, prioritized selection criteria and
specification methods, read from a strategy individual of either vocabulary (KnowRob's pl:, the
project's oag:), on tiny hand-written strategies. Part of the fast test set of ``make mutate``."""

from __future__ import annotations

import pytest

from owlassembly.agenda.items import ItemKind
from owlassembly.agenda.specification import (
    SPECIFICATION_METHODS,
    Defer,
    Pick,
    Restrict,
    just_do_it,
    register_specification_method,
    resolve,
)
from owlassembly.agenda.strategy import (
    Criterion,
    CriterionKind,
    Pattern,
    Strategy,
    load_knowrob_strategy,
    load_owlassembly_strategy,
    load_strategy,
    strategy_individuals,
)
from owlassembly.classexpr import Named, Some, Value
from owlassembly.errors import PlanningError

PREFIXES = """\
@prefix oag: <http://owlassembly.org/ontology/agenda#> .
@prefix pl: <http://knowrob.org/kb/knowrob_planning.owl#> .
"""

OAG = PREFIXES + """\
ex:hasPart a owl:ObjectProperty .
ex:Conn a owl:Class .
ex:Wing a owl:Class .
ex:c1 a ex:Conn .
ex:S a oag:Strategy, owl:NamedIndividual ;
    oag:focus ex:F1, ex:F2 ;
    oag:selection ex:Sel_depth, ex:Sel_inh, ex:Sel_cont, ex:Sel_pat ;
    oag:specification ex:Spec1, ex:Spec_nomethod .
ex:F1 oag:pattern ex:P_decompose .
ex:F2 oag:pattern ex:P_about, ex:P_value, ex:P_card .
ex:P_decompose a oag:AgendaPattern, oag:DecomposeItem, owl:NamedIndividual,
    [ a owl:Restriction ; owl:onProperty oag:about ;
      owl:allValuesFrom [ a owl:Restriction ; owl:onProperty ex:hasPart ; owl:someValuesFrom ex:Wing ] ],
    [ a owl:Restriction ; owl:onProperty oag:about ; owl:allValuesFrom ex:Conn ] ,
    [ a owl:Restriction ; owl:onProperty ex:hasPart ; owl:allValuesFrom ex:Wing ] .
ex:DecomposeItem a owl:Class .
ex:P_about a oag:PropertyItem, oag:PatternFocus, ex:DecomposeItem ;
    oag:about ex:c1 ;
    a [ a owl:Restriction ; owl:onProperty oag:about ;
        owl:allValuesFrom [ a owl:Restriction ; owl:onProperty ex:hasPart ; owl:allValuesFrom owl:Thing ] ] .
ex:P_value a oag:IntegrateItem ;
    a [ a owl:Restriction ; owl:onProperty oag:about ;
        owl:allValuesFrom [ a owl:Restriction ; owl:onProperty ex:hasPart ; owl:hasValue ex:c1 ] ] .
ex:P_classify a oag:AgendaPattern, oag:ClassifyItem .
ex:P_card a oag:AgendaPattern ;
    a [ a owl:Restriction ; owl:onProperty oag:about ;
        owl:allValuesFrom [ a owl:Restriction ; owl:onProperty ex:hasPart ; owl:minCardinality "1"^^xsd:nonNegativeInteger ] ] .
ex:Sel_depth a oag:DepthSelection ; oag:priority "2.0"^^xsd:float .
ex:Sel_inh a oag:InhibitionSelection ; oag:priority "99"^^xsd:float .
ex:Sel_cont a oag:ContinuitySelection ; oag:priority "3.5"^^xsd:float .
ex:Sel_pat a oag:PatternSelection ; oag:pattern ex:P_classify ; oag:priority "19.0"^^xsd:float .
ex:Spec1 oag:pattern ex:P_decompose ; oag:method oag:JustDoIt .
ex:Spec_nomethod oag:pattern ex:P_about .
"""

KNOWROB = PREFIXES + """\
ex:K a pl:AgendaStrategy ;
    pl:focus ex:KF ;
    pl:selection ex:KSel ;
    pl:performPattern ex:KPerform .
ex:KF pl:pattern ex:KP .
ex:KP a pl:AgendaPattern, pl:DetachAgendaItem, pl:ClassifyAgendaItem .
ex:KSel a pl:DepthSelection ; pl:selectionPriority "4.0"^^xsd:float .
ex:KPerform pl:pattern ex:KP ; pl:perform ex:AgendaPerform_JustDoIt .
ex:AgendaPerform_JustDoIt a owl:NamedIndividual .
"""


@pytest.fixture
def oag_kb(small_kb):
    return small_kb(OAG)


def test_an_owlassembly_strategy_is_read_with_its_patterns(oag_kb):
    kb = oag_kb
    s = load_owlassembly_strategy(kb, "ex:S")
    hp, wing, conn, c1 = kb.iri("ex:hasPart"), Named(kb.iri("ex:Wing")), Named(kb.iri("ex:Conn")), kb.iri("ex:c1")
    assert s.name == "S"
    assert s.decomposable == (kb.terms.iri("http://owlassembly.org/ontology/agenda#decomposableProperty"),)
    assert [f.name for f in s.focus] == ["P_decompose", "P_about", "P_value", "P_card"]
    dec, about, val, card = s.focus
    # the item kind, the subject's class and the property and domain, each from its own type
    assert dec == Pattern("P_decompose", (ItemKind.DECOMPOSE,), None, (conn,), hp, wing)
    # a subject individual, both item kinds of PropertyItem, and owl:Thing as "any domain"
    assert about == Pattern("P_about", (ItemKind.DECOMPOSE, ItemKind.INTEGRATE), c1, (), hp, None)
    # a hasValue restriction is the domain itself
    assert val == Pattern("P_value", (ItemKind.INTEGRATE,), None, (), hp, Value(hp, c1))
    # types that are no item kind of the vocabulary (another namespace's DecomposeItem, a class of
    # the vocabulary that is no item kind) and a cardinality about the subject say nothing
    assert card == Pattern("P_card", None, None, (), None, None)
    assert s.perform == ((dec, "JustDoIt"),)   # a specification without a method is left out


def test_selection_criteria_are_sorted_by_priority_highest_first(oag_kb):
    s = load_owlassembly_strategy(oag_kb, "ex:S")
    assert [(c.kind, c.priority, c.name) for c in s.selection] == [
        (CriterionKind.INHIBITION, 99.0, "Sel_inh"), (CriterionKind.PATTERN, 19.0, "Sel_pat"),
        (CriterionKind.CONTINUITY, 3.5, "Sel_cont"), (CriterionKind.DEPTH, 2.0, "Sel_depth")]
    pat = s.selection[1].pattern
    assert pat == Pattern("P_classify", (ItemKind.CLASSIFY,), None, (), None, None)
    assert all(c.pattern is None for c in s.selection if c.kind is not CriterionKind.PATTERN)


def test_a_knowrob_strategy_is_read_in_its_vocabulary(small_kb):
    kb = small_kb(KNOWROB)
    s = load_knowrob_strategy(kb, "ex:K")
    assert s.name == "K"
    assert s.decomposable == (kb.terms.iri("http://knowrob.org/kb/knowrob_planning.owl#decomposablePredicate"),)
    assert [set(f.kinds or ()) for f in s.focus] == [{ItemKind.DETACH, ItemKind.CLASSIFY}]
    assert [(c.kind, c.priority) for c in s.selection] == [(CriterionKind.DEPTH, 4.0)]
    assert [(p.name, m) for p, m in s.perform] == [("KP", "AgendaPerform_JustDoIt")]
    assert load_strategy(kb, "ex:K") == s
    assert load_strategy(kb, kb.iri("ex:K")) == s


def test_strategy_individuals_of_both_vocabularies(small_kb):
    kb = small_kb(OAG + KNOWROB.replace(PREFIXES, "") + "[] a oag:Strategy .\n")
    assert sorted(kb.name(x) for x in strategy_individuals(kb)) == ["K", "S"]   # blank nodes are not
    assert load_strategy(kb, "ex:S").selection[0].kind is CriterionKind.INHIBITION   # read as oag:
    assert load_strategy(kb, "ex:K").selection[0].kind is CriterionKind.DEPTH      # read as pl:
    assert strategy_individuals(small_kb("ex:A a owl:Class .\n", name="empty.ttl")) == []


def _broken(small_kb, old: str, new: str):
    assert old in OAG
    return small_kb(OAG.replace(old, new), name="broken.ttl")


def test_a_criterion_without_priority_is_a_clear_error(small_kb):
    kb = _broken(small_kb, 'ex:Sel_depth a oag:DepthSelection ; oag:priority "2.0"^^xsd:float .',
                 "ex:Sel_depth a oag:DepthSelection .")
    with pytest.raises(PlanningError, match=r"^selection criterion ex:Sel_depth has no priority \(priority\)$"):
        load_owlassembly_strategy(kb, "ex:S")


def test_a_priority_that_is_not_a_literal_is_a_clear_error(small_kb):
    kb = _broken(small_kb, 'ex:Sel_depth a oag:DepthSelection ; oag:priority "2.0"^^xsd:float .',
                 "ex:Sel_depth a oag:DepthSelection ; oag:priority ex:c1 .")
    with pytest.raises(PlanningError, match=r"^selection criterion ex:Sel_depth: the priority http://example\.org/t#c1 is not a literal$"):
        load_owlassembly_strategy(kb, "ex:S")


def test_a_pattern_selection_without_pattern_is_a_clear_error(small_kb):
    kb = _broken(small_kb, "ex:Sel_pat a oag:PatternSelection ; oag:pattern ex:P_classify ;",
                 "ex:Sel_pat a oag:PatternSelection ;")
    with pytest.raises(PlanningError, match=r"^selection ex:Sel_pat has no pattern$"):
        load_owlassembly_strategy(kb, "ex:S")


def test_an_unknown_criterion_type_is_a_clear_error(small_kb):
    kb = _broken(small_kb, "ex:Sel_depth a oag:DepthSelection ;", "ex:Sel_depth a oag:DeepSelection ;")
    with pytest.raises(PlanningError, match=r"^selection criterion ex:Sel_depth has an unknown type \['DeepSelection'\]$"):
        load_owlassembly_strategy(kb, "ex:S")


def test_an_untyped_strategy_is_a_clear_error(small_kb):
    kb = _broken(small_kb, "ex:S a oag:Strategy, owl:NamedIndividual ;", "ex:S ")
    with pytest.raises(PlanningError, match=r"^strategy ex:S has no type; is it a strategy individual\?$"):
        load_owlassembly_strategy(kb, "ex:S")


# ------------------------------------------------------------------------------ criteria
def test_criteria_check_what_they_need():
    assert Criterion("inhibition", 1).kind is CriterionKind.INHIBITION
    assert Criterion(CriterionKind.CONTINUITY, 1).kind is CriterionKind.CONTINUITY
    with pytest.raises(ValueError, match=r"^unknown selection criterion kind 'x'; one of: inhibition, continuity, depth, pattern, custom$"):
        Criterion("x", 1)
    with pytest.raises(ValueError, match=r"^a pattern criterion needs a pattern$"):
        Criterion(CriterionKind.PATTERN, 1)
    assert Criterion(CriterionKind.PATTERN, 1, Pattern("p")).pattern == Pattern("p")
    with pytest.raises(ValueError, match=r"^a custom criterion needs a function item -> number$"):
        Criterion(CriterionKind.CUSTOM, 1)
    f = Criterion(CriterionKind.CUSTOM, 1, func=len)
    assert f.func is len and f == Criterion(CriterionKind.CUSTOM, 1, func=abs)   # functions not compared


def test_a_strategy_orders_its_criteria_by_priority():
    a, b, c = Criterion("depth", 2), Criterion("inhibition", 9), Criterion("continuity", -1)
    s = Strategy("s", (1,), (), (a, c, b))
    assert s.selection == (b, a, c) and s.perform == ()
    # equal priorities keep their order (a stable sort)
    d = Criterion("continuity", 2)
    assert Strategy("s", (1,), (), (d, a)).selection == (d, a)


def test_a_pattern_matches_anything_by_default():
    p = Pattern()
    assert (p.name, p.kinds, p.subject, p.subject_classes, p.prop, p.domain) == ("", None, None, (), None, None)


# -------------------------------------------------------------------- specification methods
def test_specification_methods_are_registered_and_resolved():
    assert resolve("JustDoIt") is just_do_it and resolve("AgendaPerform_JustDoIt") is just_do_it
    assert just_do_it(None, None, 1, Named(1), ()) is None

    def mine(planner, item, prop, domain, taken):
        return Pick(5)
    register_specification_method("test_core_mine", mine)
    try:
        assert resolve("test_core_mine") is mine
        with pytest.raises(TypeError, match=r"^a specification method must be callable$"):
            register_specification_method("test_core_bad", 3)  # type: ignore[arg-type]
        assert "test_core_bad" not in SPECIFICATION_METHODS
        with pytest.raises(PlanningError, match=r"^unknown specification method 'Nope'; known: AgendaPerform_JustDoIt, "
                           r"JustDoIt(, \w+)* \(register one with owlassembly\.agenda\.register_specification_method\)$"):
            resolve("Nope")
    finally:
        SPECIFICATION_METHODS.pop("test_core_mine", None)


def test_decisions_carry_their_value():
    assert Pick(3).individual == 3 and Restrict(Named(2)).domain == Named(2) and Defer("later").reason == "later"
    assert Pick(3) == Pick(3) and Pick(3) != Pick(4)
    with pytest.raises(AttributeError):
        Pick(3).individual = 4  # type: ignore[misc]
    assert Some(1, Named(2)) != Restrict(Some(1, Named(2)))
