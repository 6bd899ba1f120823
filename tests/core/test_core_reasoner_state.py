"""The reasoner's answers as the beliefs change under it, and the ways a planning attempt rules
out (issue 20, fourth pass): the caches of values kept per individual, forbid/allow, and the
cardinality sibling rule through a class with anonymous super-classes. Part of the fast test set
of ``make mutate``."""

from __future__ import annotations

from owlassembly.classexpr import Named, Some, inv
from owlassembly.reasoning.explain import Specify

from .test_core_reasoner import rk  # noqa: F401  (the fixture)


def test_values_follow_a_change_of_the_subjects_own_triples(rk):
    """a1's p values, asked, then a triple more and one less; u1, whose triples never changed
    since loading, asked before and after its first p value."""
    kb, r, i, _N = rk()
    a1, u1, p = i("a1"), i("u1"), i("p")
    assert r.values(a1, p) == (i("b1"), i("c1"))
    with kb.store.transaction():
        kb.store.add(a1, p, i("d1"))
    assert sorted(r.values(a1, p)) == sorted((i("b1"), i("c1"), i("d1")))
    with kb.store.transaction():
        kb.store.remove(a1, p, i("b1"))
    assert sorted(r.values(a1, p)) == sorted((i("c1"), i("d1")))
    assert r.values(u1, p) == ()
    with kb.store.transaction():
        kb.store.add(u1, p, i("b1"))
    assert r.values(u1, p) == (i("b1"),) and r.values(i("b1"), inv(p)) == (u1,)


def test_a_forbidden_way_takes_no_value_until_it_is_allowed_again(rk):
    """forbid(s, p): s takes no new p value in this attempt (what was derived before is derived
    again); allow(s, p) takes it back."""
    kb, r, i, N = rk("ex:n1 a ex:NeedsB .\n")
    n1, p = i("n1"), i("p")
    need = Some(p, N("B"))
    assert r.up_to(n1, need) == [Specify(n1, p, N("B"), 1)] and r.decomposable(n1, p, N("B"), 1)
    r.forbid(n1, p)
    assert r.takes_no_value(n1, p) and not r.decomposable(n1, p, N("B"), 1)
    assert r.forbidden == {(n1, p)} and not r.takes_no_value(n1, i("r"))
    r.forbid(n1, i("r"))
    r.allow(n1, p)
    assert r.forbidden == {(n1, i("r"))}
    assert not r.takes_no_value(n1, p) and r.decomposable(n1, p, N("B"), 1)
    assert r.up_to(n1, need) == [Specify(n1, p, N("B"), 1)]
    r.allow(n1, p)  # not forbidden: nothing changes
    assert r.forbidden == {(n1, i("r"))}


def test_the_sibling_rule_reads_the_named_parents_past_anonymous_ones(rk):
    """K ⊑ p exactly 2 P ⊓ p exactly 1 Q, X ⊑ P and Q ⊑ P, X with an anonymous super-class read
    before P: at most 2 − 1 = 1 p value of K is an X (the sibling rule, reference §2.1)."""
    kb, r, i, N = rk("ex:X a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:r ; owl:someValuesFrom ex:A ] .\n"
                     "ex:X rdfs:subClassOf ex:P .\nex:P a owl:Class .\nex:Q a owl:Class ; rdfs:subClassOf ex:P .\n"
                     "ex:K a owl:Class ; rdfs:subClassOf "
                     "[ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality \"2\"^^xsd:nonNegativeInteger ; owl:onClass ex:P ], "
                     "[ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality \"1\"^^xsd:nonNegativeInteger ; owl:onClass ex:Q ] .\n")
    assert kb.tbox.is_subclass(N("X"), N("P"))
    assert r.card_on_class(N("K"), i("p"), N("X")) == (0, 1)
    assert r.card_on_class(N("K"), i("p"), N("Q")) == (1, 1)
