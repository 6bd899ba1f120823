"""The reasoner (paper §4; reference §2.0–2.4) as units on tiny TBoxes written in the test: values
(owl_has), instances, ranges (§4.1), cardinalities, decomposability and specializability (§4.2)
and satisfied-up-to (§4.3). Part of the fast test set of ``make mutate``."""

from __future__ import annotations

import pytest

from owlassembly.classexpr import And, Card, Named, Not, OneOf, Only, Or, Some, Value, inv
from owlassembly.reasoning.core import Options, Reasoner
from owlassembly.reasoning.explain import Classify, Individual, Specify

TBOX = """\
ex:p a owl:ObjectProperty .
ex:q a owl:ObjectProperty ; rdfs:subPropertyOf ex:p .
ex:pInv a owl:ObjectProperty ; owl:inverseOf ex:p .
ex:sym a owl:ObjectProperty, owl:SymmetricProperty .
ex:trans a owl:ObjectProperty, owl:TransitiveProperty .
ex:r a owl:ObjectProperty .
ex:s a owl:ObjectProperty .
ex:rs a owl:ObjectProperty ; owl:propertyChainAxiom ( ex:r ex:s ) .
ex:f a owl:ObjectProperty, owl:FunctionalProperty .
ex:ranged a owl:ObjectProperty ; rdfs:range ex:B .
ex:dp a owl:DatatypeProperty .
ex:A a owl:Class .
ex:B a owl:Class .
ex:C a owl:Class ; rdfs:subClassOf ex:B .
ex:D a owl:Class ; rdfs:subClassOf ex:B .
ex:E a owl:Class ; owl:equivalentClass [ a owl:Restriction ; owl:onProperty ex:p ; owl:someValuesFrom ex:B ] .
ex:HV a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:r ; owl:hasValue ex:v ] .
ex:OnlyB a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:allValuesFrom ex:B ] .
ex:OnlyC a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:allValuesFrom ex:C ] .
ex:ValB a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:hasValue ex:b1 ] .
ex:OneC a owl:Class ; rdfs:subClassOf ex:OnlyB,
    [ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:C ] .
ex:TwoB a owl:Class ; rdfs:subClassOf
    [ a owl:Restriction ; owl:onProperty ex:p ; owl:maxQualifiedCardinality "2"^^xsd:nonNegativeInteger ; owl:onClass ex:B ],
    [ a owl:Restriction ; owl:onProperty ex:q ; owl:minQualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:C ] .
ex:ExTwoB a owl:Class ; rdfs:subClassOf
    [ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality "2"^^xsd:nonNegativeInteger ; owl:onClass ex:B ],
    [ a owl:Restriction ; owl:onProperty ex:q ; owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:C ] .
ex:Sat a owl:Class ; rdfs:subClassOf
    [ a owl:Restriction ; owl:onProperty ex:p ; owl:allValuesFrom [ owl:unionOf ( ex:C ex:D ) ] ],
    [ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:C ],
    [ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:D ] .
ex:NeedsB a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:someValuesFrom ex:B ] .
"""

ABOX = """\
ex:a1 a ex:A, owl:NamedIndividual ; ex:p ex:b1 ; ex:q ex:c1 ; ex:dp "text" .
ex:b1 a ex:B .
ex:c1 a ex:C .
ex:d1 a ex:D .
ex:x1 ex:sym ex:y1 .
ex:t1 ex:trans ex:t2 . ex:t2 ex:trans ex:t3 .
ex:m0 ex:r ex:m1 . ex:m1 ex:s ex:m2 . ex:m3 ex:r ex:m4 .
ex:h1 a ex:HV .
ex:z1 ex:ranged ex:w1 .
ex:f1 ex:f ex:c1 .
ex:u1 a ex:A .
"""


@pytest.fixture
def rk(small_kb):
    """``rk(extra="", options=None) -> (kb, reasoner, name -> id, name -> Named)``."""
    def make(extra: str = "", options: Options | None = None, base: str = TBOX + ABOX):
        kb = small_kb(base + extra)
        r = Reasoner(kb, options)
        return kb, r, (lambda n: kb.iri(f"ex:{n}")), (lambda n: Named(kb.iri(f"ex:{n}")))
    return make


# ------------------------------------------------------------------------------------- values
def test_values_through_sub_properties_and_inverses(rk):
    kb, r, i, _N = rk()
    p, q = i("p"), i("q")
    assert r.values(i("a1"), p) == (i("b1"), i("c1")) == r.asserted_values(i("a1"), p)
    assert r.values(i("a1"), q) == (i("c1"),) == r.asserted_values(i("a1"), q)
    assert r.values(i("b1"), inv(p)) == (i("a1"),) == r.asserted_values(i("b1"), inv(p))
    assert r.values(i("c1"), inv(p)) == (i("a1"),)          # the inverse of p holds q's triples too
    assert r.values(i("b1"), i("pInv")) == (i("a1"),)       # a named inverse
    assert r.values(i("a1"), inv(i("pInv"))) == (i("b1"), i("c1"))
    assert r.values(i("b1"), p) == () and r.asserted_values(i("b1"), p) == ()


def test_values_of_symmetric_transitive_and_chain_properties(rk):
    kb, r, i, _N = rk()
    assert r.values(i("x1"), i("sym")) == (i("y1"),)
    assert r.values(i("y1"), i("sym")) == (i("x1"),)
    assert r.values(i("y1"), inv(i("sym"))) == (i("x1"),)
    assert r.values(i("x1"), inv(i("sym"))) == (i("y1"),)
    assert r.values(i("t1"), i("trans")) == (i("t2"), i("t3"))
    assert r.values(i("t3"), inv(i("trans"))) == (i("t2"), i("t1"))
    assert r.values(i("m0"), i("rs")) == (i("m2"),)
    assert r.values(i("m3"), i("rs")) == ()                 # the chain breaks off at m4
    assert r.values(i("m2"), inv(i("rs"))) == (i("m0"),)
    assert r.asserted_values(i("m0"), i("rs")) == ()        # told values only: no chains


def test_class_level_values(rk):
    """``HV ⊑ r value v``: every HV has v as a value of r (and of no other property)."""
    kb, r, i, N = rk()
    assert r.values(i("h1"), i("r")) == (i("v"),)
    assert r.values(i("h1"), i("s")) == () and r.values(i("v"), inv(i("r"))) == ()
    assert r.is_instance(i("h1"), Value(i("r"), i("v")))


def test_values_follow_the_beliefs(rk):
    kb, r, i, _N = rk()
    p = i("p")
    assert r.values(i("b1"), p) == ()
    assert r.is_instance(i("b1"), Only(p, Named(i("A"))))
    kb.store.add(i("b1"), p, i("c1"))
    assert r.values(i("b1"), p) == (i("c1"),) and r.asserted_values(i("b1"), p) == (i("c1"),)
    assert not r.is_instance(i("b1"), Only(p, Named(i("A"))))
    m5, t4 = kb.iri("ex:m5", create=True), kb.iri("ex:t4", create=True)
    kb.store.add(i("m1"), i("s"), m5)
    assert r.values(i("m0"), i("rs")) == (i("m2"), m5)
    kb.store.add(i("t3"), i("trans"), t4)
    assert r.values(i("t1"), i("trans")) == (i("t2"), i("t3"), t4)


# ---------------------------------------------------------------------------------- instances
def test_told_types_and_their_super_classes(rk):
    kb, r, i, N = rk()
    assert r.types(i("a1")) == (N("A"),)                    # owl:NamedIndividual left out
    assert r.types(i("m0")) == ()
    assert r.most_specific_types(i("c1")) == [N("C")] and r.most_specific_types(i("m0")) == []
    assert r.is_instance(i("c1"), N("C")) and r.is_instance(i("c1"), N("B"))
    assert not r.is_instance(i("c1"), N("D")) and not r.is_instance(i("b1"), N("C"))
    assert r.is_instance(i("m0"), r.THING)


def test_literals(rk):
    kb, r, i, N = rk()
    lit = r.values(i("a1"), i("dp"))[0]
    assert not r.is_instance(lit, r.THING)
    assert r.is_instance(lit, Named(kb.iri("http://www.w3.org/2000/01/rdf-schema#Literal", create=True)))
    assert r.is_instance(lit, Named(kb.iri("http://www.w3.org/2001/XMLSchema#string", create=True)))
    assert not r.is_instance(lit, N("B"))


def test_definitions_and_range_typing(rk):
    """An equivalent-class definition makes its instances (a1 has a B value: an E); the range of
    a property types the values it is used with (w1 is the ``ranged`` value of z1: a B)."""
    kb, r, i, N = rk()
    assert r.is_instance(i("a1"), N("E")) and not r.is_instance(i("u1"), N("E"))
    assert r.is_instance(i("w1"), N("B")) and not r.is_instance(i("z1"), N("B"))
    assert not r.is_instance(i("w1"), N("C"))


def test_class_constructors(rk):
    kb, r, i, N = rk()
    c1 = i("c1")
    assert r.is_instance(c1, And((N("B"), N("C")))) and not r.is_instance(c1, And((N("B"), N("D"))))
    assert r.is_instance(c1, Or((N("D"), N("C")))) and not r.is_instance(c1, Or((N("D"), N("A"))))
    assert r.is_instance(c1, Not(N("D"))) and not r.is_instance(c1, Not(N("B")))
    assert r.is_instance(c1, OneOf((i("b1"), c1))) and not r.is_instance(c1, OneOf((i("b1"),)))


def test_restrictions_with_closed_world_counting(rk):
    kb, r, i, N = rk()
    a1, p, q = i("a1"), i("p"), i("q")
    assert r.satisfies(a1, Some(p, N("C"))) and not r.satisfies(a1, Some(p, N("D")))
    assert r.satisfies(a1, Only(p, N("B"))) and not r.satisfies(a1, Only(p, N("C")))
    assert r.satisfies(a1, Value(p, i("b1"))) and not r.satisfies(a1, Value(q, i("b1")))
    assert r.satisfies(a1, Card(p, 2, 2, N("B"))) and not r.satisfies(a1, Card(p, 3, None, N("B")))
    assert r.satisfies(a1, Card(p, 1, 1, N("C"))) and not r.satisfies(a1, Card(p, 0, 1, N("B")))
    assert r.satisfies(a1, Card(p, 2, 2, r.THING)) and r.count(a1, p, r.THING) == 2 and r.count(a1, p, N("C")) == 1
    assert r.satisfies(a1, N("A")) and not r.satisfies(a1, N("B"))
    # owl:min/maxQualifiedCardinality are not checked (the reference), unless enforced
    assert r.satisfies(a1, Card(p, 5, None, N("B"), True))
    kb, r, i, N = rk(options=Options(qualified_minmax="enforce"))
    assert not r.satisfies(i("a1"), Card(i("p"), 5, None, N("B"), True))
    assert r.satisfies(i("a1"), Card(i("p"), 1, None, N("B"), True))


def test_unsatisfied_restrictions_of_the_told_types(rk):
    kb, r, i, N = rk("ex:o1 a ex:OneC ; ex:p ex:b1 .\nex:o2 a ex:OneC ; ex:p ex:c1 .\n")
    p = i("p")
    assert r.unsatisfied_restrictions(i("o1")) == (Card(p, 1, 1, N("C")),)
    assert r.unsatisfied_restrictions(i("o2")) == ()
    assert r.unsatisfied_restrictions(i("m0")) == ()


def test_instances_in_store_order(rk):
    kb, r, i, N = rk()
    assert sorted(r.instances_of(N("B"))) == sorted([i("b1"), i("c1"), i("d1")])
    assert r.instances_of(N("C")) == [i("c1")]
    assert sorted(r.instances_of(And((N("B"), Not(N("C")))))) == sorted([i("b1"), i("d1")])
    assert r.instances_of(Some(i("p"), N("C"))) == [i("a1")]
    assert r.instances_of(Or((N("C"), N("D")))) == [i("c1"), i("d1")]      # in store order
    assert r.instances_of(N("B")) == list(r.iter_instances(N("B")))
    # a subject typed only by an anonymous class is found too
    kb, r, i, N = rk("ex:k1 a [ a owl:Restriction ; owl:onProperty ex:p ; owl:someValuesFrom ex:B ] ; ex:p ex:b1 .\n")
    assert sorted(r.instances_of(Some(i("p"), N("B")))) == sorted([i("k1"), i("a1")])


def test_instance_of_any_of_many_named_classes(rk):
    kb, r, i, N = rk()
    lit = r.values(i("a1"), i("dp"))[0]
    for classes in ((N("C"), N("D"), N("A")), (N("C"), N("A"))):
        test = r.instance_of_any(classes)
        assert test(i("c1")) and test(i("a1")) and not test(i("b1")) and not test(lit) and not test(i("m0"))
    test = r.instance_of_any((N("C"), N("D"), N("B")))
    assert test(i("w1"))                                     # by the range of an incoming property
    assert not test(i("z1"))
    string = Named(kb.iri("http://www.w3.org/2001/XMLSchema#string", create=True))
    assert r.instance_of_any((N("C"), N("D"), string))(lit)
    assert r.instance_of_any((N("C"), N("E"), N("D")))(i("a1"))   # E has a definition


# ------------------------------------------------------------------------------------- ranges
def test_ranges_from_restrictions_and_declarations(rk):
    kb, r, i, N = rk()
    p = i("p")
    assert r.range_on_class(r.THING, p) == (r.THING,) and r.range_on_class(r.THING, i("ranged")) == (r.THING,)
    assert r.range_on_class(N("A"), p) == (r.THING,)
    assert r.range_on_class(N("OnlyB"), p) == (N("B"),)
    assert r.range_on_class(N("OnlyB"), i("q")) == (r.THING,)
    assert r.range_on_class(N("ValB"), p) == (OneOf((i("b1"),)),)
    assert r.range_on_class(N("A"), i("ranged")) == (N("B"),)
    assert r.range_on_class(And((N("OnlyB"), N("OnlyC"))), p) == (N("C"),)
    assert r.range_on_class(Or((N("OnlyB"), N("OnlyC"))), p) == (Or((N("B"), N("C"))),)
    assert r.range_on_class(Or((N("OnlyB"), N("A"))), p) == (r.THING,)   # A says nothing about p
    assert r.ranges(N("OnlyB"), p) == (N("B"),)


def test_range_refined_by_cardinality(rk):
    """Reference §2.1 step 2: of the leaves C and D of the range B, those whose cardinality on the
    class must be positive are kept (``p exactly 1 C``: a value of p is a C)."""
    kb, r, i, N = rk()
    assert r.range_on_class(N("OneC"), i("p")) == (N("C"),)
    assert r.range_on_class(Only(i("r"), N("OneC")), i("p")) == (r.THING,)
    kb, r, i, N = rk("ex:OneCD a owl:Class ; rdfs:subClassOf ex:OneC, [ a owl:Restriction ; owl:onProperty ex:p ;"
                     ' owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:D ] .\n')
    assert r.range_on_class(N("OneCD"), i("p")) == (N("B"),)   # both leaves kept: B itself


def test_range_of_a_value_on_an_individual(rk):
    kb, r, i, N = rk("ex:o1 a ex:OnlyB, ex:ValB .\nex:f2 a ex:A .\n")
    assert r.range_on_subject(i("f1"), i("f")) == (N("C"),)      # functional: the value's types
    assert r.range_on_subject(i("f2"), i("f")) == (r.THING,)
    assert r.range_on_subject(i("o1"), i("p")) == (N("B"), OneOf((i("b1"),)))
    assert r.range_on_subject(i("a1"), i("p")) == (r.THING,)
    assert r.ranges(i("o1"), i("p")) == r.range_on_subject(i("o1"), i("p"))


def test_range_through_the_filler_of_another_restriction(rk):
    """``Hub ⊑ s some Spoke`` and ``Spoke ⊑ s⁻ only HubKind``: a Hub is a HubKind for what its
    p values must be (``HubKind ⊑ p only B``); without a range of p there, a value of p is
    something that p⁻ relates to a HubKind."""
    extra = ("ex:Hub a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:s ; owl:someValuesFrom ex:Spoke ] .\n"
             "ex:Spoke a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:s ] ;"
             " owl:allValuesFrom ex:HubKind ] .\n"
             "ex:HubKind a owl:Class ; rdfs:subClassOf ex:OnlyB .\n")
    kb, r, i, N = rk(extra)
    assert r.range_on_class(N("Hub"), i("p")) == (N("B"),)
    assert r.range_on_class(N("Hub"), i("q")) == (Some(inv(i("q")), N("HubKind")),)


# --------------------------------------------------------------------------------- cardinality
def test_cardinalities_on_classes(rk):
    kb, r, i, N = rk()
    p, q = i("p"), i("q")
    assert r.card_on_class(N("OneC"), p, N("C")) == (1, 1)
    assert r.card_on_class(N("OneC"), p, N("D")) == (0, None)
    assert r.card_on_class(N("A"), i("f"), N("C")) == (0, 1)          # functional
    assert r.card_on_class(N("ExTwoB"), p, N("C")) == (1, 1)          # the q restriction counts for p
    assert r.card_on_class(N("ExTwoB"), q, N("B")) == (0, None)       # not the other way round
    assert r.card_on_class(N("ExTwoB"), p, N("D")) == (0, 1)          # siblings: 2 B, of them 1 C
    assert r.card_on_class(And((N("OneC"), N("A"))), p, N("C")) == (1, 1)
    # owl:min/maxQualifiedCardinality are ignored unless enforced
    assert r.card_on_class(N("TwoB"), p, N("B")) == (0, None)
    kb, r, i, N = rk(options=Options(qualified_minmax="enforce"))
    assert r.card_on_class(N("TwoB"), i("p"), N("B")) == (0, 2)
    assert r.card_on_class(N("TwoB"), i("p"), N("C")) == (1, 2)


def test_cardinalities_on_individuals(rk):
    kb, r, i, N = rk("ex:o1 a ex:OneC, ex:ExTwoB .\n")
    assert r.card_on_subject(i("o1"), i("p"), N("C")) == (1, 1)
    assert r.card_on_subject(i("o1"), i("p"), N("B")) == (2, 2)
    assert r.card_on_subject(i("m0"), i("p"), N("B")) == (0, None)


def test_decomposable_within_the_maximum(rk):
    kb, r, i, N = rk("ex:o1 a ex:OneC .\nex:o2 a ex:OneC ; ex:p ex:c1 .\nex:o3 a ex:ExTwoB ; ex:p ex:c1 .\n")
    p = i("p")
    assert r.decomposable(i("o1"), p, N("C"), 1) and not r.decomposable(i("o1"), p, N("C"), 2)
    assert not r.decomposable(i("o2"), p, N("C"), 1)
    assert r.decomposable(i("o2"), p, N("D"), 5)                     # no maximum on D
    assert r.decomposable(i("o3"), p, N("B"), 1) and not r.decomposable(i("o3"), p, N("B"), 2)
    assert r.decomposable(N("OneC"), p, N("C"), 1) and not r.decomposable(N("OneC"), p, N("C"), 2)


def test_no_new_value_where_forbidden_hooked_or_saturated(rk):
    kb, r, i, N = rk("ex:o1 a ex:Sat ; ex:p ex:c1, ex:d1 .\nex:o2 a ex:Sat ; ex:p ex:c1 .\n")
    p = i("p")
    assert r.takes_no_value(i("o1"), p) and not r.decomposable(i("o1"), p, N("A"), 1)
    assert not r.takes_no_value(i("o2"), p) and r.decomposable(i("o2"), p, N("D"), 1)
    assert not r.takes_no_value(i("o1"), i("r"))                     # another property
    assert r.takes_no_value(i("o1"), i("q"))                         # a sub-property of the universal's
    r.forbidden = frozenset({(i("o2"), p)})
    assert r.takes_no_value(i("o2"), p) and not r.decomposable(i("o2"), p, N("D"), 1)
    r.forbidden = frozenset()
    r.no_new_value = lambda s, prop: s == i("a1")
    assert r.takes_no_value(i("a1"), p) and not r.takes_no_value(i("u1"), p)
    assert r.decomposable(N("Sat"), p, N("D"), 1)                    # a class is never taken


# ----------------------------------------------------------------------------- specializability
def test_an_individual_is_specializable_to_a_subclass_of_its_type(rk):
    kb, r, i, N = rk()
    b1, c1 = i("b1"), i("c1")
    assert r.specializable(b1, N("B")) and r.specializable(b1, N("C")) and r.specializable(c1, N("B"))
    assert not r.specializable(c1, N("D")) and not r.specializable(b1, N("A"))
    assert not r.specializable(i("m0"), N("A"))                      # untyped: nothing to specialize
    assert r.specializable(b1, OneOf((b1,))) and not r.specializable(b1, OneOf((c1,)))
    assert r.specializable(c1, And((N("B"), N("C")))) and not r.specializable(c1, And((N("B"), N("D"))))
    assert r.specializable(c1, Or((N("D"), N("C")))) and not r.specializable(c1, Or((N("D"), N("A"))))
    assert r.specializable(c1, Not(N("D"))) and not r.specializable(c1, Not(N("B")))


def test_classes_are_specializable_along_subsumption(rk):
    kb, r, i, N = rk()
    assert r.specializable(N("B"), N("C")) and r.specializable(N("C"), N("B")) and r.specializable(N("C"), N("C"))
    assert not r.specializable(N("C"), N("D")) and not r.specializable(N("A"), N("B"))
    assert r.specializable(r.THING, N("A")) and r.specializable(r.THING, Some(i("p"), N("A")))
    assert r.specializable(And((N("B"), N("C"))), N("C")) and not r.specializable(And((N("B"), N("A"))), N("C"))
    assert r.specializable(Or((N("A"), N("B"))), N("C")) and not r.specializable(Or((N("A"), N("D"))), N("C"))
    assert r.specializable(OneOf((i("b1"),)), N("C")) and not r.specializable(OneOf((i("c1"),)), N("D"))
    assert r.specializable(N("B"), OneOf((i("c1"),))) and not r.specializable(N("A"), OneOf((i("c1"),)))
    assert r.specializable(N("B"), Not(N("A"))) and not r.specializable(N("C"), Not(N("B")))
    assert r.specializable(N("A"), Only(i("p"), N("B")))


def test_restrictions_are_specializable_to_narrower_restrictions(rk):
    kb, r, i, N = rk()
    p, q, B, C = i("p"), i("q"), N("B"), N("C")
    assert r.specializable(Some(p, B), Some(q, C)) and not r.specializable(Some(q, B), Some(p, B))
    assert not r.specializable(Some(p, C), Some(p, N("D"))) and not r.specializable(Some(p, B), Only(p, B))
    assert r.specializable(Value(p, i("b1")), Value(q, i("b1"))) and not r.specializable(Value(p, i("b1")), Value(p, i("c1")))
    assert r.specializable(Card(p, 1, 3, B), Card(p, 2, 2, C))
    assert not r.specializable(Card(p, 2, 3, B), Card(p, 1, 3, B))       # min below the general one
    assert not r.specializable(Card(p, 1, 2, B), Card(p, 1, 3, B))       # max above it
    assert not r.specializable(Card(p, 1, 2, B), Card(p, 1, None, B))
    assert r.specializable(Card(p, 1, None, B), Card(p, 1, None, B))
    assert r.specializable(Only(p, B), Only(p, C)) and r.specializable(Only(p, C), Only(p, B))   # a C is a B
    assert not r.specializable(Only(p, C), Only(p, N("D"))) and not r.specializable(Only(p, N("A")), Only(p, B))


def test_a_restriction_class_is_specializable_to_a_named_class_by_ranges(rk):
    """``p some B ≫ OnlyB`` holds as ρ(p, OnlyB) = B fits the filler; ``p some A ≫ OnlyB`` does not."""
    kb, r, i, N = rk()
    p = i("p")
    assert r.specializable(Some(p, N("B")), N("OnlyB")) and not r.specializable(Some(p, N("A")), N("OnlyB"))
    assert r.specializable(Some(p, N("C")), N("OnlyB"))
    assert r.specializable(Card(p, 1, None, N("A")), N("A"))             # A says nothing of p
    assert not r.specializable(Card(p, 1, None, N("A")), N("OnlyB"))
    assert r.specializable(Card(p, 0, 1, N("A")), N("OnlyB")) is False   # min 0: a plain class test


def test_an_individual_is_specializable_to_restrictions(rk):
    kb, r, i, N = rk("ex:o1 a ex:OneC .\nex:o2 a ex:OneC ; ex:p ex:c1 .\nex:e1 a ex:A ; ex:p ex:c1, ex:b1 .\n")
    p, o1, o2 = i("p"), i("o1"), i("o2")
    assert r.specializable(o1, Some(p, N("C")))                      # room for a C
    assert r.specializable(o2, Some(p, N("C")))                      # c1 already is one
    assert not r.specializable(o1, Some(p, N("A")))                  # ρ(p, o1) = C: an A does not fit
    assert r.specializable(i("u1"), Only(p, N("A")))                 # no values: nothing against it
    assert r.specializable(i("a1"), Only(p, N("B"))) and not r.specializable(i("a1"), Only(p, N("A")))
    assert r.specializable(i("e1"), Only(p, N("C")))                 # b1 can become a C
    assert not r.specializable(i("e1"), Only(p, N("D")))             # c1 cannot become a D
    assert r.specializable(o1, Card(p, 1, 1, N("C"))) and not r.specializable(o1, Card(p, 2, None, N("C")))
    assert not r.specializable(i("a1"), Card(p, 0, 1, N("B")))       # two values already
    assert r.specializable(i("a1"), Card(p, 1, 3, N("B")))


def test_an_individual_is_specializable_to_a_value(rk):
    kb, r, i, N = rk("ex:o1 a ex:OneC .\nex:o2 a ex:OneC ; ex:p ex:c1 .\nex:c2 a ex:C .\n")
    p = i("p")
    assert r.specializable(i("a1"), Value(p, i("b1")))               # already
    assert r.specializable(i("o1"), Value(p, i("c1")))
    assert not r.specializable(i("o2"), Value(p, i("c2")))           # the one C is taken
    assert r.specializable(i("o1"), Value(p, i("b1")))               # ρ(p, o1) = C: b1 can become one
    assert not r.specializable(i("o1"), Value(p, i("u1")))           # u1, an A, cannot
    # the other side must have room: c1 is f1's only f value, and f is functional
    kb, r, i, N = rk("ex:g1 a ex:A .\n")
    assert not r.specializable(i("g1"), Value(inv(i("f")), i("f1")))
    assert r.specializable(i("g1"), Value(i("f"), i("c1")))


# ---------------------------------------------------------------------------- satisfied up to
def test_up_to_classify_and_not_specializable(rk):
    kb, r, i, N = rk()
    assert r.up_to(i("b1"), N("C")) == [Classify(i("b1"), N("C"))]
    assert r.up_to(i("c1"), N("C")) == []                            # satisfied
    assert r.up_to(i("c1"), N("D")) == []                            # not specializable
    assert r.up_to(i("b1"), And((N("C"), N("B")))) == [Classify(i("b1"), N("C"))]
    assert r.up_to(i("b1"), Or((N("C"), N("D")))) == [Classify(i("b1"), N("C")), Classify(i("b1"), N("D"))]
    assert r.up_to(i("c1"), Or((N("C"), N("D")))) == []


def test_up_to_missing_values(rk):
    kb, r, i, N = rk("ex:o1 a ex:OneC .\nex:e1 a ex:A ; ex:p ex:b1 .\n")
    p = i("p")
    assert r.up_to(i("o1"), Some(p, N("C"))) == [Specify(i("o1"), p, N("C"), 1)]
    assert r.up_to(i("o1"), Value(p, i("c1"))) == [Specify(i("o1"), p, Individual(i("c1")), 1)]
    assert r.up_to(i("e1"), Some(p, N("C"))) == [Classify(i("b1"), N("C"))]   # b1 can be the C
    assert r.up_to(i("e1"), Only(p, N("C"))) == [Classify(i("b1"), N("C"))]
    assert r.up_to(i("o1"), Card(p, 1, 1, N("C"))) == [Specify(i("o1"), p, N("C"), 1)]
    assert r.up_to(i("e1"), Card(p, 3, None, N("B"))) == [Specify(i("e1"), p, N("B"), 2)]
    assert r.up_to(i("e1"), Card(p, 2, None, N("C"))) == [Classify(i("b1"), N("C")), Specify(i("e1"), p, N("C"), 1)]
    assert r.up_to(i("a1"), Card(p, 2, 2, N("B"))) == []


def test_up_to_too_many_values(rk):
    kb, r, i, N = rk("ex:o1 a ex:A ; ex:p ex:c1, ex:b1, ex:d1 .\n")
    p = i("p")
    # not specializable (three B, at most one): up_to is empty; the restriction as a part of the
    # type checked by the planner gives the detach statement
    assert r.up_to(i("o1"), Card(p, 0, 1, N("B"))) == []
    assert r.up_to_local(i("o1"), Card(p, 0, 1, N("B")), nested=True) == []


def test_up_to_local_names_the_conjunct(rk):
    kb, r, i, N = rk("ex:o1 a ex:A .\n")
    p, o1 = i("p"), i("o1")
    d = And((Some(p, N("C")), Some(i("r"), N("A")), N("A")))
    got = r.up_to_local(o1, d)
    assert got == [(Specify(o1, p, N("C"), 1), (o1, Some(p, N("C")))),
                   (Specify(o1, i("r"), N("A"), 1), (o1, Some(i("r"), N("A"))))]
    assert r.up_to_local(o1, Some(p, N("C"))) == [(Specify(o1, p, N("C"), 1), (o1, Some(p, N("C"))))]
    assert r.up_to(o1, d) == [e for e, _ in got]
    assert r.up_to_routes(o1, Some(p, N("C"))) == [(Specify(o1, p, N("C"), 1), (o1, Some(p, N("C"))), None)]


def test_nested_existentials_stand_for_one_value(rk):
    """At the top level every candidate value is kept (the reference); nested, the first value
    that can be specialised stands for all, and its route is recorded."""
    kb, r, i, N = rk("ex:o1 a ex:A ; ex:r ex:n1 .\nex:n1 a ex:A ; ex:p ex:b1, ex:b2 .\nex:b2 a ex:B .\n")
    p, o1 = i("p"), i("o1")
    top = r.up_to(i("n1"), Some(p, N("C")))
    assert top == [Classify(i("b1"), N("C")), Classify(i("b2"), N("C"))]
    nested = r.up_to_routes(o1, Some(i("r"), Some(p, N("C"))))
    assert [e for e, _l, _in in nested] == [Classify(i("b1"), N("C"))]
    assert nested[0][2] == (i("b1"), N("C"))
    r2 = Reasoner(kb)
    r2.reverse_alternatives = True
    assert r2.up_to(o1, Some(i("r"), Some(p, N("C")))) == [Classify(i("b2"), N("C"))]
    assert r2.up_to(i("n1"), Some(p, N("C"))) == [Classify(i("b2"), N("C")), Classify(i("b1"), N("C"))]
    r3 = Reasoner(kb)
    r3.reserved = {i("b1"): 1}
    assert r3.up_to(o1, Some(i("r"), Some(p, N("C")))) == [Classify(i("b2"), N("C"))]
    # a nested existential one value already meets needs nothing
    kb.store.add(i("b2"), kb.tbox.RDF_TYPE, i("C"))
    assert Reasoner(kb).up_to(o1, Some(i("r"), Some(p, N("C")))) == []


def test_up_to_on_a_chain_property(rk):
    """A restriction on a chain property is unwrapped into nested existentials (reference §2.4)."""
    kb, r, i, N = rk("ex:o1 a ex:A ; ex:r ex:n1 .\nex:n1 a ex:A .\n")
    rs, o1 = i("rs"), i("o1")
    assert r.expand_chain(rs) == [i("r"), i("s")] and r.expand_chain(i("p")) == [i("p")]
    assert r.unwrap_chain(Some(rs, N("B"))) == Some(i("r"), Some(i("s"), N("B")))
    assert r.unwrap_chain(Only(rs, N("B"))) == Some(i("r"), Only(i("s"), N("B")))
    assert r.unwrap_chain(Value(rs, i("b1"))) == Some(i("r"), Value(i("s"), i("b1")))
    assert r.unwrap_chain(Card(rs, 1, 1, N("B"))) == Some(i("r"), Card(i("s"), 1, 1, N("B")))
    assert r.unwrap_chain(Card(rs, 2, None, N("B"))) == Some(i("r"), Card(i("s"), 2, None, N("B")))
    assert r.up_to(o1, Some(rs, N("B"))) == [Specify(i("n1"), i("s"), N("B"), 1)]
    assert not r.is_instance(o1, Some(rs, N("B")))
    kb.store.add(i("n1"), i("s"), i("b1"))
    assert r.is_instance(o1, Some(rs, N("B"))) and r.up_to(o1, Some(rs, N("B"))) == []


def test_a_count_on_a_chain_goes_where_the_chain_branches(rk):
    """``rs min 2 B`` with a functional last step: the two values are needed on the first step."""
    kb, r, i, N = rk("ex:fs a owl:ObjectProperty, owl:FunctionalProperty .\n"
                     "ex:rfs a owl:ObjectProperty ; owl:propertyChainAxiom ( ex:r ex:fs ) .\n")
    assert r.unwrap_chain(Card(i("rfs"), 2, None, N("B"))) == Card(i("r"), 2, None, Some(i("fs"), N("B")))
    assert r.unwrap_chain(Card(i("rfs"), 2, None, N("B"), True)) == Some(i("r"), Card(i("fs"), 2, None, N("B"), True))


def test_chain_existentials_searched_from_both_ends(rk):
    """``o r some (s some B)`` is met by o -r-> n -s-> b with b a B, found from either end."""
    kb, r, i, N = rk("ex:o1 a ex:A ; ex:r ex:n1, ex:n2 .\nex:n1 ex:s ex:b1 .\nex:o2 a ex:A ; ex:r ex:n3 .\n"
                     "ex:n3 ex:s ex:u1 .\n")
    rr, s = i("r"), i("s")
    assert r.is_instance(i("o1"), Some(rr, Some(s, N("B"))))
    assert not r.is_instance(i("o2"), Some(rr, Some(s, N("B"))))
    assert r.is_instance(i("o2"), Some(rr, Some(s, N("A"))))
    assert r.is_instance(i("m0"), Some(i("rs"), r.THING)) and not r.is_instance(i("m3"), Some(i("rs"), r.THING))
    assert r.is_instance(i("o1"), Some(i("rs"), N("B"))) and not r.is_instance(i("o2"), Some(i("rs"), N("B")))
    assert not r.is_instance(i("o1"), Some(rr, Some(s, N("C"))))


def test_chain_existentials_see_what_the_backward_search_cannot(rk):
    """The search from the filler's instances backwards is only taken where it sees everything:
    not for told values of the chain property, fillers typed by a range or a definition, or steps
    with class-level values (hasValue)."""
    kb, r, i, N = rk("ex:o1 a ex:A ; ex:rs ex:b1 .\n"                       # a told chain value
                     "ex:o2 a ex:A ; ex:r ex:n2 .\nex:n2 ex:s ex:w1 .\n"     # w1 is a B by range only
                     "ex:o3 a ex:HV .\nex:v ex:s ex:c1 .\n"                  # o3 r v by its class
                     "ex:o4 a ex:A ; ex:r ex:n4 .\nex:n4 ex:s ex:a1 .\n")    # a1 is an E by definition
    rr, s = i("r"), i("s")
    assert r.is_instance(i("o1"), Some(i("rs"), N("B")))
    assert r.is_instance(i("o2"), Some(rr, Some(s, N("B")))) and r.is_instance(i("o2"), Some(i("rs"), N("B")))
    assert r.is_instance(i("o3"), Some(rr, Some(s, N("C"))))
    assert r.is_instance(i("o4"), Some(rr, Some(s, N("E"))))
    assert not r.is_instance(i("o4"), Some(rr, Some(s, N("B"))))


def test_chain_existentials_over_many_instances(rk):
    """With more instances of the filler than the backward search takes, the forward walk answers."""
    many = "".join(f"ex:k{j} a ex:C .\n" for j in range(70))
    kb, r, i, N = rk(many + "ex:o1 a ex:A ; ex:r ex:n1 .\nex:n1 ex:s ex:k69 .\nex:o2 a ex:A ; ex:r ex:n2 .\n")
    assert r.is_instance(i("o1"), Some(i("r"), Some(i("s"), N("C"))))
    assert not r.is_instance(i("o2"), Some(i("r"), Some(i("s"), N("C"))))
    assert r.is_instance(i("o1"), Some(i("rs"), N("B")))


def test_up_to_an_alternative(rk):
    """An alternative: nothing when one member holds, else every specializable member's frontier."""
    kb, r, i, N = rk("ex:o1 a ex:A ; ex:p ex:b1 .\nex:o2 a ex:A ; ex:p ex:n1 .\nex:n1 a ex:NeedsB .\n")
    p = i("p")
    assert r.up_to(i("o1"), Or((Some(p, N("C")), Some(p, N("D"))))) == [Classify(i("b1"), N("C")), Classify(i("b1"), N("D"))]
    assert r.up_to(i("o1"), Or((Some(p, N("B")), Some(p, N("D"))))) == []
    assert r.up_to(i("o1"), Or((N("A"), Some(p, N("D"))))) == []
    assert r.up_to(i("o2"), Card(p, 1, 1, N("NeedsB"))) == []     # met: n1 is a NeedsB
    assert r.up_to(i("o2"), Card(p, 1, 1, N("A"))) == [Specify(i("o2"), p, N("A"), 1)]   # n1 is no A: a new value


CHAIN = """\
ex:u a owl:ObjectProperty .
ex:w a owl:ObjectProperty .
ex:uw a owl:ObjectProperty ; owl:propertyChainAxiom ( ex:u ex:w ) .
ex:Goal a owl:Class .
"""


@pytest.mark.parametrize("distractors", [0, 3, 70], ids=["few", "some", "many"])
def test_chain_existentials_from_both_ends(rk, distractors):
    """``o : u some (w some Goal)`` (and ``uw some Goal``, uw = u ∘ w): met through any of o's u
    values, searched forwards from o and backwards from the Goals (few Goals) or forwards only
    (more than the backward search takes)."""
    goals = "".join(f"ex:g{j} a ex:Goal .\n" for j in range(distractors))
    kb, r, i, N = rk(CHAIN + goals + "ex:t a ex:Goal .\n"
                     "ex:o1 ex:u ex:n0, ex:n1 .\nex:n1 ex:w ex:t .\nex:n0 ex:w ex:m0 .\n"
                     "ex:o2 ex:u ex:n2 .\nex:n2 ex:w ex:m0 .\n"
                     "ex:o3 ex:u ex:n3 .\n"
                     "ex:o4 ex:w ex:t .\n")
    u, w, goal = i("u"), i("w"), N("Goal")
    for p_some in (Some(u, Some(w, goal)), Some(i("uw"), goal)):
        assert r.is_instance(i("o1"), p_some)
        assert not r.is_instance(i("o2"), p_some) and not r.is_instance(i("o3"), p_some)
        assert not r.is_instance(i("o4"), p_some) and not r.is_instance(i("t"), p_some)
    assert r.is_instance(i("o2"), Some(u, Some(w, r.THING))) and not r.is_instance(i("o3"), Some(u, Some(w, r.THING)))
    assert r.values(i("o1"), i("uw")) == (i("m0"), i("t"))


def test_a_told_chain_value_is_seen(rk):
    kb, r, i, N = rk(CHAIN + "ex:t a ex:Goal .\nex:o1 ex:uw ex:t .\nex:o2 ex:u ex:n2 .\nex:n2 ex:w ex:t .\n")
    assert r.is_instance(i("o1"), Some(i("uw"), N("Goal")))
    assert r.is_instance(i("o2"), Some(i("uw"), N("Goal")))
    assert r.values(i("o1"), i("uw")) == (i("t"),)


def test_a_cyclic_range_definition_ends(rk):
    """ρ(p, Loop) where Loop's restriction leads back to Loop (Loop ⊑ s some Loop2, Loop2 ⊑ s⁻ only
    Loop): the recursion is cut, and a value of p is something p⁻ relates to a Loop."""
    kb, r, i, N = rk("ex:Loop a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:s ;"
                     " owl:someValuesFrom ex:Loop2 ] .\n"
                     "ex:Loop2 a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:s ] ;"
                     " owl:allValuesFrom ex:Loop ] .\n")
    assert r.range_on_class(N("Loop"), i("p")) == (Some(inv(i("p")), N("Loop")),)
    assert r.range_on_class(N("Loop"), i("s")) == (r.THING,)      # an existential gives no range


def test_answers_follow_the_beliefs(rk):
    """Every answer is for the current belief state: a new type, value or removal is seen by the
    next question (the caches are per store version and per node)."""
    kb, r, i, N = rk("ex:o1 a ex:OneC .\n")
    st, rdf_type, p = kb.store, kb.tbox.RDF_TYPE, i("p")
    o1, b1 = i("o1"), i("b1")
    assert not r.is_instance(b1, N("C")) and r.types(b1) == (N("B"),)
    assert r.up_to(o1, Card(p, 1, 1, N("C"))) == [Specify(o1, p, N("C"), 1)]
    assert r.unsatisfied_restrictions(o1) == (Card(p, 1, 1, N("C")),)
    st.add(b1, rdf_type, i("C"))
    assert r.is_instance(b1, N("C")) and r.types(b1) == (N("B"), N("C")) and r.most_specific_types(b1) == [N("C")]
    assert b1 in r.instances_of(N("C"))
    st.add(o1, p, b1)
    assert r.up_to(o1, Card(p, 1, 1, N("C"))) == [] and r.unsatisfied_restrictions(o1) == ()
    assert not r.decomposable(o1, p, N("C"), 1) and r.count(o1, p, N("C")) == 1
    assert r.range_on_subject(o1, p) == (N("C"),)
    st.remove(o1, p, b1)
    assert r.decomposable(o1, p, N("C"), 1) and r.values(o1, p) == ()
    st.remove(b1, rdf_type, i("C"))
    assert not r.is_instance(b1, N("C")) and b1 not in r.instances_of(N("C"))
    assert r.specializable(b1, N("C")) and not r.specializable(i("c1"), N("D"))


def test_functional_values_give_the_range(rk):
    kb, r, i, N = rk("ex:f3 ex:f ex:m0 .\n")
    assert r.range_on_subject(i("f3"), i("f")) == (r.THING,)             # the value has no type
    assert r.range_on_subject(i("f1"), i("f")) == (N("C"),)
    assert r.ranges(i("f1"), i("f")) == (N("C"),)


def test_many_leaves_are_not_refined(rk):
    """The cardinality refinement looks at ranges with 2 to 19 leaves only."""
    leaves = "".join(f"ex:L{j} a owl:Class ; rdfs:subClassOf ex:Wide .\n" for j in range(20))
    extra = ("ex:Wide a owl:Class .\n" + leaves +
             "ex:OneL a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:allValuesFrom ex:Wide ],"
             ' [ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:L0 ] .\n')
    kb, r, i, N = rk(extra)
    assert r.range_on_class(N("OneL"), i("p")) == (N("Wide"),)
    kb, r, i, N = rk(extra.replace("ex:L19 a owl:Class ; rdfs:subClassOf ex:Wide .\n", ""))
    assert r.range_on_class(N("OneL"), i("p")) == (N("L0"),)          # 19 leaves: refined
    # a range with a single leaf is not refined either
    kb, r, i, N = rk("ex:Narrowest a owl:Class ; rdfs:subClassOf ex:C .\n"
                     "ex:OnlyC1 a owl:Class ; rdfs:subClassOf ex:OnlyC, [ a owl:Restriction ; owl:onProperty ex:p ;"
                     ' owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:Narrowest ] .\n')
    assert r.range_on_class(N("OnlyC1"), i("p")) == (N("C"),)


def test_siblings_bound_a_cardinality_only_under_a_named_maximum(rk):
    """``p exactly 2 B`` and ``p exactly 1 C`` leave room for one D; without a maximum on B
    (``p min 2 B``) nothing bounds D."""
    kb, r, i, N = rk("ex:MinB a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ;"
                     ' owl:minCardinality "2"^^xsd:nonNegativeInteger ] ,'
                     ' [ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:C ] .\n')
    assert r.card_on_class(N("ExTwoB"), i("p"), N("D")) == (0, 1)
    assert r.card_on_class(N("MinB"), i("p"), N("D")) == (0, None)
    assert r.card_on_class(N("MinB"), i("p"), N("C")) == (1, 1)
    assert r.card_on_class(N("ExTwoB"), i("p"), N("B")) == (2, 2)


def test_saturation_needs_named_fillers_at_their_maximum(rk):
    kb, r, i, N = rk("ex:SatX a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ;"
                     " owl:allValuesFrom [ owl:unionOf ( ex:C [ a owl:Restriction ; owl:onProperty ex:q ;"
                     " owl:someValuesFrom ex:D ] ) ] ],"
                     ' [ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:C ] .\n'
                     "ex:o1 a ex:SatX ; ex:p ex:c1 .\n"
                     "ex:SatC a owl:Class ; rdfs:subClassOf ex:OneC, ex:OnlyC .\nex:o2 a ex:SatC ; ex:p ex:c1 .\n"
                     "ex:o3 a ex:SatC .\n")
    assert not r.takes_no_value(i("o1"), i("p"))      # a filler that is no named class: never saturated
    assert r.takes_no_value(i("o2"), i("p"))          # p only C, p exactly 1 C, one C: nothing more
    assert not r.takes_no_value(i("o3"), i("p"))


def test_specializable_to_values_of_literals_and_complements(rk):
    kb, r, i, N = rk("ex:o1 a ex:A .\n")
    lit = r.values(i("a1"), i("dp"))[0]
    assert r.specializable(i("a1"), Value(i("dp"), lit))              # already
    assert r.specializable(N("A"), Not(N("B"))) and not r.specializable(N("C"), Not(N("B")))
    assert r.specializable(i("o1"), Not(N("B"))) and not r.specializable(i("c1"), Not(N("B")))


def test_an_existential_finds_a_free_value_again(rk):
    """``s ≫ p some C`` through any value that can become a C, also after the one found first
    has become unable to; with no such value and no room for a new one (``f`` is functional),
    not at all."""
    kb, r, i, N = rk("ex:o1 a ex:A ; ex:f ex:x1 .\nex:x1 a ex:B .\n"
                     "ex:Y a owl:Class ; rdfs:subClassOf ex:OnlyB, [ a owl:Restriction ; owl:onProperty ex:p ;"
                     ' owl:qualifiedCardinality "2"^^xsd:nonNegativeInteger ; owl:onClass ex:B ] .\n'
                     "ex:o2 a ex:Y ; ex:p ex:x2, ex:x3 .\nex:x2 a ex:B .\nex:x3 a ex:B .\n")
    rdf_type = kb.tbox.RDF_TYPE
    assert r.specializable(i("o1"), Some(i("f"), N("C")))
    kb.store.add(i("x1"), rdf_type, i("D"))
    assert not r.specializable(i("o1"), Some(i("f"), N("C")))
    o2, d = i("o2"), Some(i("p"), N("C"))
    assert r.takes_no_value(o2, i("p"))                     # two B, at most two, only B: no new value
    assert r.specializable(o2, d)
    kb.store.add(i("x2"), rdf_type, i("D"))                 # x2 can no longer become a C
    assert r.specializable(o2, d)                           # x3 can
    kb.store.add(i("x3"), rdf_type, i("D"))
    assert not r.specializable(o2, d)
    kb.store.remove(i("x2"), rdf_type, i("D"))
    assert r.specializable(o2, d)
    kb.store.remove(i("x3"), rdf_type, i("D"))
    kb.store.add(i("x2"), rdf_type, i("D"))
    assert r.specializable(o2, d)


def test_up_to_on_chain_restrictions_of_every_kind(rk):
    kb, r, i, N = rk(CHAIN + "ex:o1 a ex:A ; ex:u ex:n1 .\nex:n1 a ex:A ; ex:w ex:b1 .\nex:t a ex:Goal .\n")
    uw, o1, n1 = i("uw"), i("o1"), i("n1")
    assert r.up_to(o1, Value(uw, i("t"))) == [Specify(n1, i("w"), Individual(i("t")), 1)]
    assert r.up_to(o1, Only(uw, N("C"))) == [Classify(i("b1"), N("C"))]
    assert r.up_to(o1, Card(uw, 2, None, N("B"))) == [Specify(n1, i("w"), N("B"), 1)]
    assert r.up_to(o1, Some(uw, N("B"))) == []
    assert r.up_to(o1, Card(uw, 1, None, N("B"), True)) == []     # min qualified: not checked


def test_expanding_chains_of_chains_and_inverses(rk):
    kb, r, i, N = rk(CHAIN + "ex:uwr a owl:ObjectProperty ; owl:propertyChainAxiom ( ex:uw [ owl:inverseOf ex:r ] ) .\n")
    assert r.expand_chain(i("uwr")) == [i("u"), i("w"), inv(i("r"))]
    assert r.unwrap_chain(Some(i("uwr"), N("B"))) == Some(i("u"), Some(i("w"), Some(inv(i("r")), N("B"))))
    # every step functional: the count stays on the last step
    kb, r, i, N = rk("ex:f2 a owl:ObjectProperty, owl:FunctionalProperty .\n"
                     "ex:ff a owl:ObjectProperty ; owl:propertyChainAxiom ( ex:f ex:f2 ) .\n")
    assert r.unwrap_chain(Card(i("ff"), 2, None, N("B"))) == Some(i("f"), Card(i("f2"), 2, None, N("B")))
    assert r.unwrap_chain(Card(i("ff"), 1, None, N("B"))) == Some(i("f"), Card(i("f2"), 1, None, N("B")))


# ------------------------------------------------------------------ fourth pass (issue 20)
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


def test_the_sibling_rule_reads_every_parent_with_a_maximum(rk):
    """K ⊑ p exactly 2 Zp ⊓ p exactly 1 Q, Q ⊑ Zp; X ⊑ Other (on which K has no maximum), X ⊑ Zp and X ⊑ (r some A): at most 2 − 1 = 1 p value of K is an X (the sibling rule,
    reference §2.1, through the parent that has a maximum)."""
    kb, r, i, N = rk("ex:X a owl:Class ; rdfs:subClassOf ex:Other, ex:Zp, "
                     "[ a owl:Restriction ; owl:onProperty ex:r ; owl:someValuesFrom ex:A ] .\n"
                     "ex:Other a owl:Class .\nex:Aaa a owl:Class ; rdfs:subClassOf ex:Other .\nex:Zp a owl:Class .\nex:Q a owl:Class ; rdfs:subClassOf ex:Zp .\n"
                     "ex:K a owl:Class ; rdfs:subClassOf "
                     "[ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality \"2\"^^xsd:nonNegativeInteger ; owl:onClass ex:Zp ], "
                     "[ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality \"1\"^^xsd:nonNegativeInteger ; owl:onClass ex:Q ] .\n")
    # Other first (the store lists super-classes in the order they are first used as one: Aaa's)
    assert [kb.name(x) for x in kb.tbox._up[i("X")] if kb.terms.is_iri(x)] == ["Other", "Zp"]
    assert r.card_on_class(N("K"), i("p"), N("X")) == (0, 1)
    assert r.card_on_class(N("K"), i("p"), N("Q")) == (1, 1)


def test_a_chain_existential_through_class_level_values_is_searched_forwards(rk):
    """m5 −r→ m6a, m6b, m6c, m6a an HVS (HVS ⊑ s value v), v the only X: m5 : rs some X (rs = r∘s)
    through m6a's class-level value, which a backward search from v (its told s⁻ values: none)
    would not see."""
    kb, r, i, N = rk("ex:HVS a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:s ; owl:hasValue ex:v ] .\n"
                     "ex:X a owl:Class .\nex:v a ex:X .\nex:m5 ex:r ex:m6a, ex:m6b, ex:m6c .\nex:m6a a ex:HVS .\n")
    assert r.values(i("m5"), i("rs")) == (i("v"),)
    assert r.is_instance(i("m5"), Some(i("rs"), N("X")))
    assert r.is_instance(i("m5"), Some(i("r"), Some(i("s"), N("X"))))
    assert not r.is_instance(i("m6b"), Some(i("s"), N("X")))


def test_a_chain_existential_to_a_defined_class_is_met_by_a_defined_instance(rk):
    """g0 −u→ g1, g1b, g1c and g1 −w→ g2, g2 −p→ b1 (a B): g2 is an E (E ≡ p some B) by its
    definition only, so g0 : uw some E (uw = u∘w, properties without class-level values) — the
    filler's told instances (none) are not all its instances."""
    kb, r, i, N = rk("ex:u a owl:ObjectProperty .\nex:w a owl:ObjectProperty .\n"
                     "ex:uw a owl:ObjectProperty ; owl:propertyChainAxiom ( ex:u ex:w ) .\n"
                     "ex:g0 ex:u ex:g1, ex:g1b, ex:g1c .\nex:g1 ex:w ex:g2 .\nex:g2 ex:p ex:b1 .\n"
                     "ex:g7 ex:u ex:g8 .\nex:g8 ex:w ex:g9 .\n")
    assert r.is_instance(i("g2"), N("E")) and not list(kb.store.subjects(kb.RDF_TYPE, i("E")))
    assert r.is_instance(i("g0"), Some(i("uw"), N("E")))
    assert r.is_instance(i("g0"), Some(i("u"), Some(i("w"), N("E"))))
    assert not r.is_instance(i("g7"), Some(i("uw"), N("E")))


LEAVES = """\
ex:has a owl:ObjectProperty ; rdfs:range ex:Part .
ex:other a owl:ObjectProperty .
ex:mounted a owl:ObjectProperty .
ex:Part a owl:Class .
ex:Wheel a owl:Class ; rdfs:subClassOf ex:Part .
ex:Seat a owl:Class ; rdfs:subClassOf ex:Part .
ex:Kart a owl:Class ; rdfs:subClassOf
    [ a owl:Restriction ; owl:onProperty ex:has ; owl:qualifiedCardinality "4"^^xsd:nonNegativeInteger ; owl:onClass ex:Wheel ],
    [ a owl:Restriction ; owl:onProperty ex:other ; owl:qualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:Seat ] .
ex:Loose a owl:Class ; rdfs:subClassOf
    [ a owl:Restriction ; owl:onProperty ex:has ; owl:minQualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:Wheel ] .
ex:Engine a owl:Class ; rdfs:subClassOf
    [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:mounted ] ; owl:allValuesFrom ex:Kart ] .
"""


def test_the_range_refinement_reads_positive_minima_of_the_property_only(rk):
    """ρ(has, Kart) = Wheel: Seat, the other leaf of Part, has a minimum on another property only
    (reference §2.1 step 2). A minQualifiedCardinality is no minimum under the reference's
    reading (Options.qualified_minmax='ignore') and one under 'enforce'."""
    kb, r, i, N = rk(base=LEAVES)
    assert r.range_on_class(N("Kart"), i("has")) == (N("Wheel"),)
    assert r.range_on_class(N("Loose"), i("has")) == (N("Part"),)
    assert Reasoner(kb, Options(qualified_minmax="enforce")).range_on_class(N("Loose"), i("has")) == (N("Wheel"),)


def test_the_range_refinement_of_a_restriction_class_reads_its_fillers_subjects(rk):
    """ρ(has, mounted some Engine): what an Engine is mounted on is a Kart (Engine ⊑ mounted⁻ only
    Kart), so the range is refined on Kart: Wheel."""
    kb, r, i, N = rk(base=LEAVES)
    assert r.range_on_class(Some(i("mounted"), N("Engine")), i("has")) == (N("Wheel"),)
    # a restriction that asks for no value (mounted max 1 Engine) gives no candidate range of its
    # own (reference §2.1: some, only, or card with min > 0); has's declared range Part is refined
    # all the same on ρ(mounted⁻, Engine) = Kart (§2.1 step 2, "or on ρ(Q⁻, D) when C is a
    # restriction on Q"): the reference's reading, kept
    at_most = Card(i("mounted"), 0, 1, N("Engine"))
    assert r.range_on_class(at_most, i("has")) == (N("Wheel"),)
    assert r.range_on_class(Card(i("mounted"), 0, 1, kb.tbox.THING), i("has")) == (N("Part"),)


def test_a_value_of_a_more_specific_type_is_no_way_for_an_existential_under_the_inner_rule(rk):
    """The reference's inner rule (reference §2.3, §2.4): x7's only p value c1 is a B through its
    type C only, so it is not a way to x7 : p some B — up-to asks for a new value even though x7
    is an instance; a value of the exact type is one (b1, no frontier). Nested in another
    requirement (inner), x7 with no room for a second p value cannot be specialised to it."""
    kb, r, i, N = rk("ex:x7 ex:p ex:c1 .\nex:x6 ex:p ex:b1 .\nex:Full a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; "
                     "owl:onProperty ex:p ; owl:qualifiedCardinality \"1\"^^xsd:nonNegativeInteger ; owl:onClass ex:B ] .\nex:x5 a ex:Full ; ex:p ex:c1 .\n")
    x7, p, B = i("x7"), i("p"), N("B")
    assert r.is_instance(x7, Some(p, B)) and r.up_to(x7, Some(p, B)) == [Specify(x7, p, B, 1)]
    assert r.up_to(i("x6"), Some(p, B)) == []
    assert r.specializable(i("x5"), Some(p, B)) and not r.specializable(i("x5"), Some(p, B), outer=False)
    assert r.specializable(x7, Some(p, B), outer=False)  # room for a new B


def test_a_satisfied_value_restriction_inside_a_conjunction_asks_for_nothing(rk):
    """a1 has p b1 already: up-to of (p value b1 ⊓ q some D) is the q part only."""
    kb, r, i, N = rk()
    a1 = i("a1")
    assert r.up_to(a1, And((Value(i("p"), i("b1")), Some(i("q"), N("D"))))) == [Specify(a1, i("q"), N("D"), 1)]
    assert r.up_to(a1, And((Value(i("p"), i("d1")), Some(i("q"), N("D"))))) == [
        Specify(a1, i("p"), Individual(i("d1")), 1), Specify(a1, i("q"), N("D"), 1)]


def test_an_ignored_qualified_minimum_leaves_the_other_cardinalities_of_its_filler(rk):
    """K1 and K2 ⊑ p min 1 B (minQualifiedCardinality: ignored by default) and p exactly 2 B, in
    either order: card(K, p, B) = (2, 2)."""
    mq = '[ a owl:Restriction ; owl:onProperty ex:p ; owl:minQualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:B ]'
    ex2 = '[ a owl:Restriction ; owl:onProperty ex:p ; owl:qualifiedCardinality "2"^^xsd:nonNegativeInteger ; owl:onClass ex:B ]'
    kb, r, i, N = rk(f"ex:K1 a owl:Class ; rdfs:subClassOf {mq}, {ex2} .\nex:K2 a owl:Class ; rdfs:subClassOf {ex2}, {mq} .\n")
    assert r.card_on_class(N("K1"), i("p"), N("B")) == (2, 2) == r.card_on_class(N("K2"), i("p"), N("B"))


def test_requirements_are_followed_down_to_the_nesting_bound(rk):
    """x0 −p→ x1 −p→ … −p→ x40, and x0 asked for p some (p some … (p some C)), 41 levels: the
    frontier is x40's, at depth 40, the deepest _up explores (reference §2.4's recursion, bounded:
    one level more is not explored)."""
    from owlassembly.reasoning.core import _MAX_DEPTH

    assert _MAX_DEPTH == 40
    chain = "".join(f"ex:x{k} ex:r ex:x{k + 1} .\n" for k in range(41))
    kb, r, i, N = rk(chain)
    rr = i("r")

    def nest(n):
        d = N("C")
        for _ in range(n):
            d = Some(rr, d)
        return d
    assert r.up_to(i("x0"), nest(41)) == [Specify(i("x40"), rr, N("C"), 1)]
    assert r.up_to(i("x0"), nest(42)) == []


def test_inner_specializability_of_universals_values_and_cardinalities(rk):
    """Nested in another requirement (outer=False, the reference's inner rule): x7, whose p value
    c1 is a B through C only, cannot be specialised to p only B (c1 ≫ B is false inside); a1,
    which has p b1, can be to p value b1; a class whose instances take no p B (K0 ⊑ p exactly
    0 B) cannot be to p exactly 1 B."""
    kb, r, i, N = rk("ex:x7 ex:p ex:c1 .\nex:K0 a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; "
                     "owl:qualifiedCardinality \"0\"^^xsd:nonNegativeInteger ; owl:onClass ex:B ] .\n")
    p, B = i("p"), N("B")
    assert r.specializable(i("x7"), Only(p, B)) and not r.specializable(i("x7"), Only(p, B), outer=False)
    assert r.specializable(i("x7"), Only(p, N("C")), outer=False)
    assert r.specializable(i("a1"), Value(p, i("b1")), outer=False)
    assert not r.specializable(N("K0"), Card(p, 1, 1, B)) and r.specializable(N("A"), Card(p, 1, 1, B))


def test_the_instances_of_an_expression_without_a_named_class_are_the_typed_individuals_once(rk):
    """instances_of(p some B): the typed individuals with a p value in B, each once however many
    types it has (x6, untyped, is not listed: the store lists typed individuals only)."""
    kb, r, i, N = rk("ex:x6 ex:p ex:b1 .\nex:a9 a ex:A, ex:D ; ex:p ex:b1 .\n")
    assert r.is_instance(i("x6"), Some(i("p"), N("B")))
    assert r.instances_of(Some(i("p"), N("B"))) == [i("a1"), i("a9")]


def test_values_through_other_individuals_follow_a_change_of_those_individuals(rk):
    """Values read beyond s's own triples (transitive, inverse-transitive, chain) are not kept by
    s's node version: t1's trans values after t3 −trans→ t4, t3's trans⁻ values after t0 −trans→
    t1, m0's rs values after m1 −s→ m2b (none of which touches the subject's own triples)."""
    kb, r, i, _N = rk("ex:t4 a ex:A .\nex:t0 a ex:A .\nex:m2b a ex:A .\n")
    trans, rs = i("trans"), i("rs")

    def add(s, p, o):
        with kb.store.transaction():
            kb.store.add(i(s), p, i(o))
    assert r.values(i("t1"), trans) == (i("t2"), i("t3"))
    add("t3", trans, "t4")
    assert set(r.values(i("t1"), trans)) == {i("t2"), i("t3"), i("t4")}
    assert set(r.values(i("t3"), inv(trans))) == {i("t2"), i("t1")}
    add("t0", trans, "t1")
    assert set(r.values(i("t3"), inv(trans))) == {i("t2"), i("t1"), i("t0")}
    assert r.values(i("m0"), rs) == (i("m2"),)
    add("m1", i("s"), "m2b")
    assert set(r.values(i("m0"), rs)) == {i("m2"), i("m2b")}


def test_a_property_chain_through_itself_ends(rk):
    """anc holds par and anc∘par (a chain that names itself): anc's values are computed once per belief
    state, the chain guarded against its own recursion, and follow a new par triple."""
    kb, r, i, _N = rk("ex:par a owl:ObjectProperty ; rdfs:subPropertyOf ex:anc .\n"
                      "ex:anc a owl:ObjectProperty ; owl:propertyChainAxiom ( ex:anc ex:par ) .\n"
                      "ex:k0 ex:par ex:k1 . ex:k1 ex:par ex:k2 . ex:k3 a ex:A .\n")
    k0, anc = i("k0"), i("anc")
    assert i("k1") in r.values(k0, anc)
    with kb.store.transaction():
        kb.store.add(k0, i("par"), i("k3"))
    assert {i("k1"), i("k3")} <= set(r.values(k0, anc))


# ------------------------------------------------------------------ fifth pass (issue 20)
def _first_of(r, o1, i, N):
    """The value the nested existential o1 : r some (p some C) is built around (its Classify),
    asked in a new belief state (a triple elsewhere: a planning step), as the planner asks it."""
    kb = r.kb
    with kb.store.transaction():
        kb.store.add(kb.terms.iri("http://example.org/t#tick"), i("s"), kb.terms.iri(f"http://example.org/t#t{kb.store.version}"))
    got = r.up_to(o1, Some(i("r"), Some(i("p"), N("C"))))
    assert len(got) == 1 and type(got[0]) is Classify
    return got[0].subject


def test_the_first_unreserved_value_follows_reservations_made_and_released(rk):
    """Reasoner._first_unreserved: a nested existential is built around the first value no
    agenda item has reserved; reservations that grow are jumped over, and a release
    (reserved_epoch bumped, or a new reservation table) or a change of the values themselves
    makes the values met before candidates again."""
    kb, r, i, N = rk("ex:o1 a ex:A ; ex:r ex:n1 .\nex:n1 a ex:A ; ex:p ex:b1, ex:b2, ex:b3 .\n"
                     "ex:b2 a ex:B .\nex:b3 a ex:B .\n")
    o1, n1, b1, b2, b3 = i("o1"), i("n1"), i("b1"), i("b2"), i("b3")
    res = {b1: 1}
    r.reserved = res
    assert _first_of(r, o1, i, N) == b2
    res[b2] = 1  # reservations only grew: b1 and b2 are passed
    assert _first_of(r, o1, i, N) == b3
    res[b1] = 0  # b1 released; the planner bumps the epoch when it does
    r.reserved_epoch += 1
    assert _first_of(r, o1, i, N) == b1
    res[b1] = 1
    assert _first_of(r, o1, i, N) == b3
    r.reserved = {b3: 1}  # a new table: nothing met before counts
    assert _first_of(r, o1, i, N) == b1
    # every value reserved: the first one that can be specialised stands for all, as without
    r.reserved = {b1: 1, b2: 1, b3: 1}
    assert _first_of(r, o1, i, N) == b1
    r.reserved = res  # {b1: 1, b2: 1}, marked before under another table
    assert _first_of(r, o1, i, N) == b3
    # n1's values change (b1 removed: the positions shift); the marks of the old tuple go
    r.reserved = res = {b2: 1}
    assert _first_of(r, o1, i, N) == b1
    with kb.store.transaction():
        kb.store.remove(n1, i("p"), b1)
    assert _first_of(r, o1, i, N) == b3
    res[b3] = 1
    assert _first_of(r, o1, i, N) == b2  # all reserved: the first


def test_the_first_unreserved_value_is_one_that_can_be_specialised(rk):
    """A reserved value is passed, and so is an unreserved one that cannot be specialised to the
    filler (d1 : D, and C ⋢ D); in the reversed order the same, from the end, with marks of
    their own."""
    kb, r, i, N = rk("ex:o1 a ex:A ; ex:r ex:n1 .\nex:n1 a ex:A ; ex:p ex:d1, ex:b1, ex:b2, ex:b3 .\n"
                     "ex:b2 a ex:B .\nex:b3 a ex:B .\n")
    o1, b1, b2, b3, d1 = i("o1"), i("b1"), i("b2"), i("b3"), i("d1")
    assert not r.specializable(d1, N("C"), outer=False)
    r.reserved = {b1: 1}
    assert _first_of(r, o1, i, N) == b2  # d1 cannot be a C; b1 reserved
    r.reverse_alternatives = True
    assert _first_of(r, o1, i, N) == b3
    r.reserved[b3] = 1
    assert _first_of(r, o1, i, N) == b2
    r.reverse_alternatives = False
    assert _first_of(r, o1, i, N) == b2
