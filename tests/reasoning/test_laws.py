"""Algebraic laws of the reasoner, checked with Hypothesis on small generated ontologies and on
the planning fixtures.

The laws hold for the reference semantics (reference §2.3–2.4) with one documented exception:
``up(s, P some F)`` looks only at values that are specializable to F under the *inner* rule, so a
restriction that s already satisfies can still produce statements (a value typed with a strict
sub-class of F is skipped and a new value is asked for; other values that could become F are
classified). The "satisfied ⇒ nothing to explain" law is therefore stated for the expressions whose
satisfaction cannot reach an existential (:func:`no_existential`); the existential quirk is pinned
by ``test_satisfied_existential_quirk`` and by the conformance suite.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from owlassembly.classexpr import And, Card, Named, Not, OneOf, Only, Or, Some, Value, and_of, or_of
from owlassembly.kb import KnowledgeBase
from owlassembly.reasoning.core import Options, Reasoner
from owlassembly.reasoning.explain import Classify, Specify
from owlassembly.reasoning.notation import explanation_str, expr_str

EX = "http://example.org/g#"
PREFIXES = f"""\
@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
@prefix ex: <{EX}> .
"""
N_CLASSES = 6
N_PROPS = 2
N_INDIVIDUALS = 5
#: generated ontologies per law: 20 in a developer's `make test`, 80 in CI (.ci/run)
LAW_EXAMPLES = int(os.environ.get("OWLASSEMBLY_LAW_EXAMPLES", "20"))
LAW_SETTINGS = settings(max_examples=LAW_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# ---------------------------------------------------------------- generated ontologies

def _nn(n: int) -> str:
    return f'"{n}"^^xsd:nonNegativeInteger'


@st.composite
def restriction_ttl(draw, depth: int = 1) -> str:
    """A restriction in Turtle: on p_j or on its inverse, with a named or (once) nested filler."""
    j = draw(st.integers(0, N_PROPS - 1))
    p = f"[ owl:inverseOf ex:p{j} ]" if draw(st.integers(0, 4)) == 0 else f"ex:p{j}"
    if depth > 0 and draw(st.integers(0, 3)) == 0:
        filler = draw(restriction_ttl(depth=depth - 1))
    else:
        filler = f"ex:C{draw(st.integers(0, N_CLASSES - 1))}"
    kind = draw(st.sampled_from(["some", "only", "value", "exact", "min", "max"]))
    head = f"[ a owl:Restriction ; owl:onProperty {p} ; "
    if kind == "some":
        return head + f"owl:someValuesFrom {filler} ]"
    if kind == "only":
        return head + f"owl:allValuesFrom {filler} ]"
    if kind == "value":
        return head + f"owl:hasValue ex:i{draw(st.integers(0, N_INDIVIDUALS - 1))} ]"
    n = draw(st.integers(0, 2))
    prop = {"exact": "owl:qualifiedCardinality", "min": "owl:minCardinality", "max": "owl:maxCardinality"}[kind]
    return head + f"{prop} {_nn(n)} ; owl:onClass {filler} ]"


@st.composite
def ontologies(draw) -> str:
    """A class forest with some multiple inheritance, restrictions on classes, and an ABox."""
    lines = [f"ex:p{j} a owl:ObjectProperty ." for j in range(N_PROPS)]
    if draw(st.booleans()):
        lines.append("ex:p1 a owl:FunctionalProperty .")
    for i in range(N_CLASSES):
        lines.append(f"ex:C{i} a owl:Class .")
        parents = draw(st.sets(st.integers(0, i - 1), max_size=2)) if i else set()
        for par in sorted(parents):
            lines.append(f"ex:C{i} rdfs:subClassOf ex:C{par} .")
        for r in draw(st.lists(restriction_ttl(), max_size=2)):
            lines.append(f"ex:C{i} rdfs:subClassOf {r} .")
    for k in range(N_INDIVIDUALS):
        lines.append(f"ex:i{k} a owl:NamedIndividual .")
        for c in sorted(draw(st.sets(st.integers(0, N_CLASSES - 1), max_size=2))):
            lines.append(f"ex:i{k} a ex:C{c} .")
    edges = draw(st.sets(st.tuples(st.integers(0, N_INDIVIDUALS - 1), st.integers(0, N_PROPS - 1),
                                   st.integers(0, N_INDIVIDUALS - 1)), max_size=8))
    for s, p, o in sorted(edges):
        lines.append(f"ex:i{s} ex:p{p} ex:i{o} .")
    return PREFIXES + "\n".join(lines) + "\n"


def load_ttl(text: str) -> KnowledgeBase:
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "g.ttl"
        path.write_text(text, encoding="utf-8")
        kb = KnowledgeBase.from_files([path])
    kb.prefixes["ex"] = EX
    return kb


def individuals(kb: KnowledgeBase) -> list[int]:
    return [kb.iri(f"ex:i{k}") for k in range(N_INDIVIDUALS)]


def type_restrictions(r: Reasoner, s: int) -> list:
    out: dict = {}
    for t in r.types(s):
        for res in r.tbox.restrictions(t):
            out[res] = None
    return list(out)


def no_existential(e) -> bool:
    """Expressions whose satisfied-up-to recursion never meets a ``some`` (see module docstring)."""
    t = type(e)
    if t in (Named, Only, Value, Or, OneOf, Not):
        return True  # Only/Or stop when satisfied; Not and OneOf explain nothing
    if t is Card:
        return no_existential(e.filler)
    if t is And:
        return all(no_existential(m) for m in e.members)
    return False


def show(kb, r, s, d, got) -> str:
    return (f"s={kb.name(s)} d={expr_str(kb, d)} -> " + "; ".join(explanation_str(kb, x) for x in got))


# ---------------------------------------------------------------- satisfied-up-to laws

@LAW_SETTINGS
@given(ontologies())
def test_satisfied_restrictions_explain_nothing(ttl):
    kb = load_ttl(ttl)
    r = Reasoner(kb)
    for s in individuals(kb):
        for res in type_restrictions(r, s):
            if r.is_instance(s, res) and no_existential(res):
                got = r.up_to(s, res)
                assert got == [], show(kb, r, s, res, got)


@LAW_SETTINGS
@given(ontologies())
def test_unsatisfied_specializable_restrictions_explain_something(ttl):
    kb = load_ttl(ttl)
    r = Reasoner(kb)
    for s in individuals(kb):
        for res in r.unsatisfied_restrictions(s):
            assert not r.is_instance(s, res)
            if r.specializable(s, res):
                assert r.up_to(s, res), f"s={kb.name(s)} d={expr_str(kb, res)}: specializable but no frontier"
            else:
                assert r.up_to(s, res) == []


@LAW_SETTINGS
@given(ontologies())
def test_unsatisfied_restrictions_are_type_restrictions(ttl):
    kb = load_ttl(ttl)
    r = Reasoner(kb)
    for s in individuals(kb):
        tr = type_restrictions(r, s)
        unsat = r.unsatisfied_restrictions(s)
        assert set(unsat) == {x for x in tr if not r.satisfies(s, x)}


@LAW_SETTINGS
@given(ontologies())
def test_classified_individual_explains_nothing_for_its_types(ttl):
    kb = load_ttl(ttl)
    r = Reasoner(kb)
    for s in individuals(kb):
        for t in r.types(s):
            for sup in r.tbox.supers(t):
                if type(sup) is Named:
                    assert r.is_instance(s, sup)
                    assert r.up_to(s, sup) == []


# ---------------------------------------------------------------- specializability over And / Or (Figure 2)

def class_exprs(kb: KnowledgeBase):
    cs = [Named(kb.iri(f"ex:C{i}")) for i in range(N_CLASSES)]
    ps = [kb.iri(f"ex:p{j}") for j in range(N_PROPS)]
    atoms = st.sampled_from(cs) | st.builds(Some, st.sampled_from(ps), st.sampled_from(cs)) | \
        st.builds(Only, st.sampled_from(ps), st.sampled_from(cs))
    return atoms


@pytest.mark.slow
@LAW_SETTINGS
@given(ontologies(), st.data())
def test_specializable_monotone_over_and_or(ttl, data):
    kb = load_ttl(ttl)
    r = Reasoner(kb)
    exprs = class_exprs(kb)
    subjects = st.sampled_from(individuals(kb)) | exprs
    for _ in range(6):
        s = data.draw(subjects, label="s")
        a = data.draw(exprs, label="A")
        b = data.draw(exprs, label="B")
        assume(a != b)
        both = And((a, b))
        if r.specializable(s, both):
            assert r.specializable(s, a) and r.specializable(s, b), (s, a, b)
        if r.specializable(s, a):
            assert r.specializable(s, Or((a, b))) and r.specializable(s, Or((b, a))), (s, a, b)
        # normalisation does not change the answer
        assert r.specializable(s, and_of(a, b)) == r.specializable(s, both)
        assert r.specializable(s, and_of(a, a)) == r.specializable(s, a)
        assert r.specializable(s, or_of(a, a)) == r.specializable(s, a)


class CycleProbe(Reasoner):
    """A reasoner that notes when a range or specializability query meets its own unfinished
    computation (a cycle in the TBox), where the cached answers depend on query order."""

    def __init__(self, kb, options=None) -> None:
        super().__init__(kb, options)
        self.cyclic = False
        self._busy: set = set()

    def range_on_class(self, cls, p):
        if (cls, p) in self._range_guard and (cls, p) not in self._range_cache:
            self.cyclic = True
        return super().range_on_class(cls, p)

    def specializable(self, s, d, outer=True):
        key = (s, d, outer)
        if key in self._busy:
            self.cyclic = True
            return super().specializable(s, d, outer)
        self._busy.add(key)
        try:
            return super().specializable(s, d, outer)
        finally:
            self._busy.discard(key)


@pytest.mark.slow
@LAW_SETTINGS
@given(ontologies(), st.data())
def test_specializable_is_independent_of_query_order(ttl, data):
    """Without cycles, caches do not change answers: a fresh reasoner asked in the reverse order
    gives the same results. (With cycles they can, as in the reference: see the xfail below.)"""
    kb = load_ttl(ttl)
    exprs = class_exprs(kb)
    queries = data.draw(st.lists(st.tuples(st.sampled_from(individuals(kb)), exprs), min_size=1, max_size=8))
    r1, r2 = CycleProbe(kb), CycleProbe(kb)
    forward = [r1.specializable(s, d) for s, d in queries]
    backward = [r2.specializable(s, d) for s, d in reversed(queries)][::-1]
    assume(not (r1.cyclic or r2.cyclic))
    assert forward == backward


CYCLIC_RANGES = PREFIXES + """
ex:p0 a owl:ObjectProperty .
ex:p1 a owl:ObjectProperty .
ex:C0 rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:p1 ] ; owl:someValuesFrom ex:C2 ] .
ex:C2 rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p1 ; owl:hasValue ex:i0 ] .
ex:C2 rdfs:subClassOf [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:p0 ] ;
    owl:someValuesFrom [ a owl:Restriction ; owl:onProperty [ owl:inverseOf ex:p0 ] ; owl:someValuesFrom ex:C0 ] ] .
ex:i0 a ex:C2 .
"""


@pytest.mark.xfail(strict=True, reason=(
    "ρ is cached per (class, property) with a Thing placeholder while it is computed, as in the "
    "reference (owl_property_range_cached); in a cyclic TBox a range computed inside the cycle keeps "
    "the placeholder's answer, so ρ(C0, p0) — and i0 ≫ (p0 some C0) — depend on which query came "
    "first. Caching only cycle roots fixes the order but lets range expressions grow without bound "
    "(RecursionError on generated ontologies), so the reference behaviour is kept."))
def test_ranges_in_a_cyclic_tbox_do_not_depend_on_query_order():
    kb = load_ttl(CYCLIC_RANGES)
    i0, p0, p1, c0 = kb.iri("ex:i0"), kb.iri("ex:p0"), kb.iri("ex:p1"), Named(kb.iri("ex:C0"))
    a, b = Some(p0, c0), Some(p1, c0)
    r1, r2 = Reasoner(kb), Reasoner(kb)
    first = r1.specializable(i0, a), r1.specializable(i0, b)
    second = r2.specializable(i0, b), r2.specializable(i0, a)
    assert first == second[::-1]
    assert r1.range_on_class(c0, p0) == r2.range_on_class(c0, p0)


# ---------------------------------------------------------------- determinism

def printed_up_to(kb: KnowledgeBase, subjects) -> list[str]:
    r = Reasoner(kb)
    out = []
    for s in subjects:
        for res in r.unsatisfied_restrictions(s):
            out.append(f"{kb.name(s)} :: {expr_str(kb, res)}")
            out.extend("   " + explanation_str(kb, x) for x in r.up_to(s, res))
    return out


@settings(max_examples=30, deadline=None)
@given(ontologies())
def test_up_to_is_deterministic_generated(ttl):
    a, b = load_ttl(ttl), load_ttl(ttl)
    assert printed_up_to(a, individuals(a)) == printed_up_to(b, individuals(b))


def named_individuals(kb: KnowledgeBase) -> list[int]:
    tb = kb.tbox
    return list(dict.fromkeys(s for s, _, _ in kb.store.match(None, kb.RDF_TYPE, tb.NAMED_INDIVIDUAL)))


def planning_grid(kb: KnowledgeBase) -> list[str]:
    """up-to of the planning fixture's individuals against a grid of expressions, printed."""
    r = Reasoner(kb)
    tp = kb.iri("planning_test:testProperty")
    cs = [Named(kb.iri(c)) for c in PLANNING_CLASSES]
    exprs = cs + [f(c) for c in cs for f in (lambda c: Some(tp, c), lambda c: Only(tp, c),
                                             lambda c: Card(tp, 2, 3, c))]
    exprs += [Some(tp, Value(tp, kb.iri("planning_test:TestContainer_1"))), Or((cs[1], cs[2])), And((cs[0], cs[2]))]
    out = []
    for s in [kb.iri(x) for x in PLANNING_SUBJECTS]:
        for d in exprs:
            out.append(f"{kb.name(s)} :: {expr_str(kb, d)}")
            out.extend("   " + explanation_str(kb, x) for x in r.up_to(s, d))
    return out


@pytest.mark.parametrize("rel, show_all", [
    ("knowrob_planning/owl/planning_test.owl", planning_grid),
    ("knowrob_assembly/owl/assembly_test.owl", lambda kb: printed_up_to(kb, named_individuals(kb))),
], ids=["planning_test", "assembly_test"])
def test_up_to_is_deterministic_fixtures(knowrob_dir, rel, show_all):
    """Two fresh KBs from the same files give the same up-to lists, printed."""
    kbs = [KnowledgeBase.from_files([knowrob_dir / rel], [str(knowrob_dir)]) for _ in range(2)]
    printed = [show_all(kb) for kb in kbs]
    assert sum(1 for line in printed[0] if line.startswith("   ")) >= 10, "too little to compare"
    assert printed[0] == printed[1]


# ---------------------------------------------------------------- the documented exception

def test_satisfied_existential_quirk():
    """The two ways a satisfied ``some`` still explains something (reference §2.3, §2.4)."""
    kb = load_ttl(PREFIXES + """
ex:p a owl:ObjectProperty .
ex:F a owl:Class . ex:Sub rdfs:subClassOf ex:F . ex:Super a owl:Class . ex:F rdfs:subClassOf ex:Super .
ex:s ex:p ex:a .
ex:a a ex:Sub .
ex:t ex:p ex:b, ex:c .
ex:b a ex:F .
ex:c a ex:Super .
""")
    r = Reasoner(kb)
    p, f = kb.iri("ex:p"), Named(kb.iri("ex:F"))
    s, t, c = kb.iri("ex:s"), kb.iri("ex:t"), kb.iri("ex:c")
    d = Some(p, f)
    # a value typed with a strict sub-class is not inner-specializable: a new value is asked for
    assert r.is_instance(s, d)
    assert r.up_to(s, d) == [Specify(s, p, f, 1)]
    # another value that could become F is classified, although t already has an F value
    assert r.is_instance(t, d)
    assert r.up_to(t, d) == [Classify(c, f)]


# ---------------------------------------------------------------- the laws on the planning fixture

@pytest.fixture(scope="module")
def planning_private(knowrob_dir):
    return KnowledgeBase.from_files([knowrob_dir / "knowrob_planning/owl/planning_test.owl"], [str(knowrob_dir)])


PLANNING_CLASSES = ["kr:Container", "kr:Sink", "kr:HumanScaleObject", "kr:SpatialThing",
                    "kr:SpatialThing-Localized", "kr:Dough", "kr:Event"]
PLANNING_SUBJECTS = ["planning_test:TestSomeRestr_1", "planning_test:TestSomeRestr_2",
                     "planning_test:TestContainer_1"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_monotone_over_and_or_planning(planning_private, data):
    kb = planning_private
    r = Reasoner(kb, Options())
    tp = kb.iri("planning_test:testProperty")
    cs = [Named(kb.iri(c)) for c in PLANNING_CLASSES]
    exprs = st.sampled_from(cs) | st.builds(lambda c: Some(tp, c), st.sampled_from(cs)) | \
        st.builds(lambda c: Only(tp, c), st.sampled_from(cs)) | \
        st.builds(lambda lo, c: Card(tp, lo, lo, c), st.integers(0, 3), st.sampled_from(cs))
    s = data.draw(st.sampled_from([kb.iri(x) for x in PLANNING_SUBJECTS]) | st.sampled_from(cs), label="s")
    a, b = data.draw(exprs, label="A"), data.draw(exprs, label="B")
    if r.specializable(s, And((a, b))):
        assert r.specializable(s, a) and r.specializable(s, b)
    if r.specializable(s, a):
        assert r.specializable(s, Or((a, b)))
    if type(s) is int and r.is_instance(s, a) and no_existential(a):
        assert r.up_to(s, a) == []
