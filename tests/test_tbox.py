"""The compiled TBox: class expressions, closures, chains, characteristics, profile; KnowRob checks."""

from __future__ import annotations

import pytest

from owlassembly.classexpr import INF, And, Card, Named, Not, OneOf, Only, Or, Some, Value, inv
from owlassembly.kb import KnowledgeBase
from owlassembly.tbox import TBox

ONTOLOGY = """
ex:A a owl:Class .
ex:B a owl:Class ; rdfs:subClassOf ex:A .
ex:C owl:equivalentClass ex:B .
ex:D rdfs:subClassOf ex:C .
ex:E a owl:Class .
ex:F a owl:Class .

ex:p a owl:ObjectProperty .
ex:q a owl:ObjectProperty ; rdfs:subPropertyOf ex:p .
ex:r a owl:ObjectProperty ; rdfs:subPropertyOf ex:q .
ex:s a owl:ObjectProperty ; rdfs:subPropertyOf ex:p .
ex:pInv owl:inverseOf ex:p .
ex:dp a owl:DatatypeProperty .
ex:i1 a owl:NamedIndividual . ex:i2 a owl:NamedIndividual .

ex:SomeC rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:someValuesFrom ex:A ] .
ex:OnlyC rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:allValuesFrom ex:B ] .
ex:ValueC rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:dp ; owl:hasValue 3 ] .
ex:ValueI rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:hasValue ex:i1 ] .
ex:ExactC rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ;
                            owl:cardinality "2"^^xsd:nonNegativeInteger ] .
ex:MinC rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:minCardinality 1 ] .
ex:MaxC rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:maxCardinality 4 ] .
ex:QExactC rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:q ; owl:onClass ex:E ;
                             owl:qualifiedCardinality "3"^^xsd:nonNegativeInteger ] .
ex:QMinC rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:q ; owl:onClass ex:E ;
                           owl:minQualifiedCardinality 1 ] .
ex:QMaxC rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:q ; owl:onClass ex:E ;
                           owl:maxQualifiedCardinality 2 ] .
ex:InvC rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:q ] ;
                          owl:someValuesFrom ex:E ] .

ex:AndC owl:equivalentClass [ a owl:Class ; owl:intersectionOf ( ex:A ex:E ) ] .
ex:NestedAnd owl:equivalentClass [ owl:intersectionOf ( ex:A [ owl:intersectionOf ( ex:E ex:F ex:A ) ] ) ] .
ex:OrC rdfs:subClassOf [ a owl:Class ; owl:unionOf ( ex:E ex:F ) ] .
ex:NotC rdfs:subClassOf [ a owl:Class ; owl:complementOf ex:E ] .
ex:OneC owl:equivalentClass [ a owl:Class ; owl:oneOf ( ex:i1 ex:i2 ) ] .
ex:Mixed rdfs:subClassOf [ owl:intersectionOf ( ex:E [ a owl:Restriction ; owl:onProperty ex:p ;
                                                      owl:someValuesFrom [ owl:unionOf ( ex:A ex:F ) ] ] ) ] .

ex:h a owl:ObjectProperty ; owl:propertyChainAxiom ( ex:p [ owl:inverseOf ex:q ] ex:r ) .
ex:hInv owl:inverseOf ex:h .

ex:f a owl:ObjectProperty , owl:FunctionalProperty .
ex:g a owl:ObjectProperty , owl:InverseFunctionalProperty .
ex:t a owl:TransitiveProperty .
"""


EX = "http://example.org/t#"


@pytest.fixture(scope="module")
def kb(tmp_path_factory, write_ttl):
    path = write_ttl(tmp_path_factory.mktemp("tbox") / "onto.ttl", ONTOLOGY)
    kb = KnowledgeBase.from_files([path])
    kb.prefixes["ex"] = EX
    return kb


@pytest.fixture(scope="module")
def tb(kb) -> TBox:
    return kb.tbox


@pytest.fixture(scope="module")
def n(kb):
    """ex:Name -> term id."""
    return lambda name: kb.iri("ex:" + name)


def N(n, name):
    return Named(n(name))


def restrictions_of(tb, n, cls):
    return [r for r in tb.restrictions(Named(n(cls)))]


# ---------------------------------------------------------------------------------- expressions
def test_some_only_value(tb, n):
    assert restrictions_of(tb, n, "SomeC") == [Some(n("p"), N(n, "A"))]
    assert restrictions_of(tb, n, "OnlyC") == [Only(n("p"), N(n, "B"))]
    (v,) = restrictions_of(tb, n, "ValueC")
    assert type(v) is Value and v.prop == n("dp")
    assert tb.terms.term(v.value).python_value() == 3
    assert restrictions_of(tb, n, "ValueI") == [Value(n("p"), n("i1"))]


def test_cardinalities(tb, n):
    thing = tb.THING
    assert restrictions_of(tb, n, "ExactC") == [Card(n("p"), 2, 2, thing)]
    assert restrictions_of(tb, n, "MinC") == [Card(n("p"), 1, INF, thing)]
    assert restrictions_of(tb, n, "MaxC") == [Card(n("p"), 0, 4, thing)]
    e = N(n, "E")
    assert restrictions_of(tb, n, "QExactC") == [Card(n("q"), 3, 3, e, qualified_minmax=False)]
    assert restrictions_of(tb, n, "QMinC") == [Card(n("q"), 1, INF, e, qualified_minmax=True)]
    assert restrictions_of(tb, n, "QMaxC") == [Card(n("q"), 0, 2, e, qualified_minmax=True)]


def test_anonymous_inverse_property_is_negated(tb, n):
    (r,) = restrictions_of(tb, n, "InvC")
    assert r == Some(~n("q"), N(n, "E"))
    assert r.prop == inv(n("q")) < 0


def test_boolean_class_expressions(tb, n):
    A, E, F = N(n, "A"), N(n, "E"), N(n, "F")
    assert And((A, E)) in tb.supers(N(n, "AndC"))
    assert And((A, E, F)) in tb.supers(N(n, "NestedAnd"))  # flattened, duplicates dropped, order kept
    assert Or((E, F)) in tb.supers(N(n, "OrC"))
    assert Not(E) in tb.supers(N(n, "NotC"))
    assert OneOf((n("i1"), n("i2"))) in tb.supers(N(n, "OneC"))
    assert And((E, Some(n("p"), Or((A, F))))) in tb.supers(N(n, "Mixed"))


def test_equivalent_anonymous_class_has_the_named_class_as_super(tb, n):
    and_ae = And((N(n, "A"), N(n, "E")))
    assert N(n, "AndC") in tb.supers(and_ae)
    assert tb.is_subclass(and_ae, N(n, "AndC"))
    assert tb.is_subclass(and_ae, N(n, "A"))  # an intersection is a sub-class of each member


def test_restrictions_are_inherited(tb, n):
    assert tb.restrictions(N(n, "D")) == ()
    assert tb.restrictions(Some(n("p"), N(n, "A"))) == (Some(n("p"), N(n, "A")),)


# ---------------------------------------------------------------------------------- closures
def test_subclass_closure_counts_equivalence_both_ways(tb, n):
    A, B, C, D = (N(n, x) for x in "ABCD")
    assert tb.supers(B)[0] == B
    assert set(tb.supers(B)) == {A, B, C}
    assert set(tb.supers(C)) == {A, B, C}
    assert set(tb.supers(D)) == {A, B, C, D}
    assert tb.THING not in tb.supers(D)
    assert tb.is_subclass(C, B) and tb.is_subclass(B, C)
    assert tb.is_subclass(D, A) and tb.is_subclass(D, tb.THING)
    assert not tb.is_subclass(A, B)
    assert not tb.is_subclass(A, N(n, "E"))
    # told closure only: AndC ≡ A ⊓ E is a sub-class of A for is_subclass, not a told named sub-class
    assert set(tb.named_subclasses(n("A"))) == {n("A"), n("B"), n("C"), n("D")}
    assert n("D") in tb.leaves(n("A"))


def test_subproperty_closure(tb, n):
    p, q, r, s = (n(x) for x in "pqrs")
    assert tb.superprops(r)[0] == r
    assert set(tb.superprops(r)) == {p, q, r}
    assert set(tb.subprops(p)) == {p, q, r, s}
    assert set(tb.subprops(q)) == {q, r}
    assert tb.subprops(r) == (r,)
    assert set(tb.superprops(~r)) == {~p, ~q, ~r}
    assert tb.is_subproperty(r, p)
    assert tb.is_subproperty(~r, ~p)
    assert not tb.is_subproperty(p, r)
    assert not tb.is_subproperty(s, q)
    assert not tb.is_subproperty(r, ~p)


def test_named_inverses(tb, n):
    p, r, pinv = n("p"), n("r"), n("pInv")
    assert tb.named_inverses(p) == [pinv]
    assert tb.named_inverses(pinv) == [p]
    assert set(tb.equivalent_forms(~p)) == {~p, pinv}
    assert tb.is_subproperty(~r, pinv)   # r ⊑ p, so r⁻ ⊑ p⁻ ≡ pInv
    assert tb.is_subproperty(pinv, ~p) and tb.is_subproperty(~p, pinv)


def test_chain_and_its_inverse(tb, n):
    p, q, r, h = (n(x) for x in ("p", "q", "r", "h"))
    assert tb.chain(h) == (p, ~q, r)
    # h⁻ = r⁻ ∘ q ∘ p⁻: reversed, each element inverted
    assert tb.chain(~h) == (~r, q, ~p)
    # hInv ≡ h⁻, so the inverse of hInv is h itself
    assert tb.chain(~n("hInv")) == (p, ~q, r)
    assert tb.chain(p) is None and tb.chain(~p) is None


def test_functional_and_inverse_functional(tb, n):
    f, g, p = n("f"), n("g"), n("p")
    assert tb.is_functional(f) and not tb.is_inverse_functional(f)
    assert tb.is_inverse_functional(~f) and not tb.is_functional(~f)
    assert tb.is_inverse_functional(g) and not tb.is_functional(g)
    assert tb.is_functional(~g)
    assert not tb.is_functional(p) and not tb.is_inverse_functional(p)
    assert n("t") in tb.transitive


def test_property_sets(tb, n):
    assert {n("p"), n("q"), n("r"), n("s"), n("dp"), n("f"), n("g"), n("t"), n("h")} <= set(tb.properties)
    assert n("dp") in tb.datatype_properties and n("dp") not in tb.object_properties
    assert n("p") in tb.object_properties


def test_most_specific(tb, n):
    A, B, C, D, E = (N(n, x) for x in "ABCDE")
    assert tb.most_specific([A, B, tb.THING]) == [B]
    assert tb.most_specific([D, A, B]) == [D]
    assert tb.most_specific([A, E]) == [A, E]
    assert tb.most_specific([E, A]) == [E, A]           # list order kept
    # equivalent classes: the first is kept (whether the other one is too is not pinned here)
    assert tb.most_specific([B, C])[0] == B and set(tb.most_specific([B, C])) <= {B, C}
    assert tb.most_specific([C, B])[0] == C
    assert tb.most_specific([A, B, C]) [0] == B and A not in tb.most_specific([A, B, C])
    assert tb.most_specific([tb.THING]) == [tb.THING]
    assert tb.most_specific([A, A, E]) == [A, E]


def test_named_parts(tb, n):
    assert tb.named_parts(N(n, "A")) == [n("A")]
    assert tb.named_parts(And((N(n, "A"), Some(n("p"), N(n, "E")), N(n, "E")))) == [n("A"), n("E")]
    assert tb.named_parts(Some(n("p"), N(n, "E"))) == []


def test_profile_counts(tb):
    prof = tb.profile
    assert prof["someValuesFrom"] == 3        # SomeC, InvC, inside Mixed
    assert prof["allValuesFrom"] == 1
    assert prof["hasValue"] == 2
    assert prof["cardinality"] == 1
    assert prof["minCardinality"] == 1
    assert prof["maxCardinality"] == 1
    assert prof["qualifiedCardinality"] == 1
    assert prof["minQualifiedCardinality"] == 1
    assert prof["maxQualifiedCardinality"] == 1
    assert prof["intersectionOf"] == 4        # AndC, NestedAnd (outer + inner), Mixed
    assert prof["unionOf"] == 2
    assert prof["complementOf"] == 1
    assert prof["oneOf"] == 1
    assert prof["equivalentClass"] == 4
    assert prof["anonymous inverse property"] == 2   # InvC, the chain of h
    assert prof["propertyChainAxiom"] == 1
    assert prof["inverseOf"] == 2
    assert prof["FunctionalProperty"] == 1 and prof["InverseFunctionalProperty"] == 1
    assert prof["TransitiveProperty"] == 1


def test_well_formed_ontology_has_no_problems(tb):
    assert tb.problems == []
    assert tb.unsupported == []


# ---------------------------------------------------------------------------------- unsupported
def test_unsupported_constructs_are_listed(small_kb):
    kb = small_kb("""
        ex:Narcissist rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:loves ; owl:hasSelf true ] .
        ex:Selfie rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:likes ; owl:hasSelf true ] .
        ex:U owl:disjointUnionOf ( ex:V ex:W ) .
        ex:X owl:disjointUnionOf ( ex:Y ex:Z ) .
        ex:K owl:hasKey ( ex:id ) .
        """)
    tb = kb.tbox
    unsupported = tb.unsupported
    assert sum("hasSelf" in u for u in unsupported) == 2
    assert any("hasSelf" in u and "loves" in u for u in unsupported)
    assert any("hasSelf" in u and "likes" in u for u in unsupported)
    assert sum("disjoint union" in u for u in unsupported) == 2
    assert any(u.startswith("disjoint union") and u.endswith("#U") for u in unsupported)
    assert any(u.startswith("disjoint union") and u.endswith("#X") for u in unsupported)
    assert sum("hasKey" in u for u in unsupported) == 1
    assert len(unsupported) == 5
    # the class itself still compiles: the restriction stays an opaque node
    (sup,) = [x for x in tb.supers(Named(kb.iri("ex:Narcissist"))) if x != Named(kb.iri("ex:Narcissist"))]
    assert type(sup) is Named and kb.terms.is_bnode(sup.id)


def test_malformed_list_and_restriction_are_problems(small_kb):
    kb = small_kb("""
        ex:Bad rdfs:subClassOf [ owl:intersectionOf ex:notAList ] .
        ex:Empty rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ] .
        ex:NaN rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:cardinality "many" ] .
        """)
    problems = kb.tbox.problems
    assert sum("rdf:List" in p for p in problems) == 1
    assert any("has no someValuesFrom" in p for p in problems)
    assert any("not a number" in p for p in problems)


def test_tbox_is_rebuilt_after_a_load(small_kb, tmp_path, write_ttl):
    kb = small_kb("ex:B rdfs:subClassOf ex:A .\n")
    first = kb.tbox
    assert first.is_subclass(Named(kb.iri("ex:B")), Named(kb.iri("ex:A")))
    kb.load([write_ttl(tmp_path / "more.ttl", "ex:C rdfs:subClassOf ex:B .\n")])
    assert kb.tbox is not first
    assert kb.tbox.is_subclass(Named(kb.iri("ex:C")), Named(kb.iri("ex:A")))


# ---------------------------------------------------------------------------------- KnowRob
KA = "knowrob_assembly:"


def test_airplane_haspart_chain(airplane_kb):
    kb, tb = airplane_kb, airplane_kb.tbox
    i = lambda name: kb.iri(KA + name)
    assert tb.chain(i("hasPart")) == (i("usesConnection"), i("needsAffordance"), ~i("hasAffordance"))
    assert tb.chain(~i("hasPart")) == (i("hasAffordance"), ~i("needsAffordance"), ~i("usesConnection"))
    assert tb.chain(i("linksAssemblage")) == (i("needsAffordance"), ~i("hasAffordance"), ~i("hasPart"))
    assert tb.chain(i("linkedByAssemblage")) == (~i("linksAssemblage"), ~i("usesConnection"))


def test_airplane_affordance_properties(airplane_kb):
    kb, tb = airplane_kb, airplane_kb.tbox
    i = lambda name: kb.iri(KA + name)
    consumes = i("consumesAffordance")
    assert tb.is_subproperty(consumes, i("needsAffordance"))
    assert tb.is_subproperty(consumes, i("blocksAffordance"))
    assert not tb.is_subproperty(i("needsAffordance"), consumes)
    assert {i("needsAffordance"), i("blocksAffordance")} <= set(tb.superprops(consumes))
    assert consumes in tb.subprops(i("needsAffordance"))
    assert tb.is_inverse_functional(i("hasAffordance"))
    assert tb.is_functional(~i("hasAffordance"))


def test_knowrob_tboxes_compile_cleanly(airplane_kb, toycar_kb, planning_kb):
    for kb in (airplane_kb, toycar_kb, planning_kb):
        tb = kb.tbox
        assert tb.problems == []
        assert tb.profile["someValuesFrom"] > 100
    # the assembly closure holds KnowRob's five property chains; the planning test world none
    assert airplane_kb.tbox.profile["propertyChainAxiom"] == 5
    assert toycar_kb.tbox.profile["propertyChainAxiom"] == 5
    assert "propertyChainAxiom" not in planning_kb.tbox.profile
    assert any("disjoint union" in u and "PermanentAssemblyConnection" in u for u in airplane_kb.tbox.unsupported)
    assert planning_kb.tbox.unsupported == []


def test_most_specific_many_agrees_with_pairwise_definition(airplane_kb):
    """Beyond 8 classes most_specific takes one pass over closures; it must give what the pairwise
    definition gives (each e that no other listed class is a strict sub-class of), on random lists
    of the KnowRob plane's named and anonymous classes, intersections and unions included."""
    import random

    tb = airplane_kb.tbox
    pool = list(tb.named_classes)[:400]
    pool += [x for c in pool[:200] for x in tb.supers(Named(c) if isinstance(c, int) else c)][:400]
    pool = [x if not isinstance(x, int) else Named(x) for x in pool]
    rng = random.Random(7)
    for _ in range(60):
        xs = rng.sample(pool, rng.randint(9, 40))
        xs += [And(tuple(rng.sample(pool, 2))), Or(tuple(rng.sample(pool, 2))), tb.THING]
        rng.shuffle(xs)
        want = [e for e in dict.fromkeys(xs) if e != tb.THING and not any(
            o != e and tb.is_subclass(o, e) and not tb.is_subclass(e, o) for o in dict.fromkeys(xs))]
        if not want:
            nonthing = [e for e in dict.fromkeys(xs) if e != tb.THING]
            want = nonthing[:1] or [tb.THING]
        assert tb.most_specific(xs) == want


def test_caches_are_per_instance_and_freed_with_the_tbox(small_kb):
    """Issue 11: ``@lru_cache`` on the methods kept every TBox (and its store) alive for the
    process; the caches now belong to the instance and go with it."""
    import gc
    import weakref

    kb = small_kb("ex:A a owl:Class . ex:B a owl:Class ; rdfs:subClassOf ex:A .\n")
    tb = kb.tbox
    a, b = (Named(kb.iri(x)) for x in ("ex:A", "ex:B"))
    assert tb.is_subclass(b, a) and not tb.is_subclass(a, b) and a in tb.supers(b)
    other = small_kb("ex:C a owl:Class .\n", name="other.ttl").tbox
    assert tb.supers.cache_info().currsize >= 1 and other.supers.cache_info().currsize == 0
    refs = [weakref.ref(tb), weakref.ref(kb)]
    del tb, kb
    gc.collect()
    assert [r() for r in refs] == [None, None]
