"""Reference values of the original reasoner that are not unit tests of the original:
the §2.1 range table and cardinality inference, the §2.4 chain unwrapping, and the up-to
statements behind the first agendas (§4.2 S0, §5.1)."""

from __future__ import annotations

import pytest

from owlassembly.classexpr import And, Card, Named, Or, Some, inv
from owlassembly.reasoning.core import Options, Reasoner
from owlassembly.reasoning.explain import Classify, Specify

from .conftest import World, load_fixture

AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"


def as_set(kb, ranges) -> set:
    """A range tuple as a comparable set: named classes by qname, a union as a frozenset."""
    def norm(x):
        if type(x) is Named:
            return kb.qname(x.id)
        if type(x) is Or:
            assert all(type(m) is Named for m in x.members), x
            return frozenset(kb.qname(m.id) for m in x.members)
        return x
    out = [norm(x) for x in ranges]
    assert len(out) == len(set(out)), f"duplicate ranges in {ranges}"
    return set(out)


def union(*names: str) -> frozenset:
    return frozenset(names)


# ---------------------------------------------------------------- §2.1 range table (airplane)

RANGE_TABLE = [
    ("bt:FrontWingsScrewedOnBody", "needsAffordance",
     {union("battat_toys:BattatBoltAffordance", "battat_toys:PlaneBodyThreadWing"), "knowrob_assembly:Affordance"}),
    ("bt:UpperBodySlideInFrame", "needsAffordance",
     {union("battat_toys:PlaneBodySlideIn", "battat_toys:PlaneMotorGrillSlideInUpper",
            "battat_toys:PlaneRearWingSlideInUpperBody"), "knowrob_assembly:Affordance"}),
    ("bt:BattatPlaneBodyWithoutWindow", "usesConnection", {"battat_toys:UpperBodySlideInFrame"}),
    ("bt:PlaneUpperBodyOnUnderBody", "hasPart",
     {union("battat_toys:PlaneMotorGrill", "battat_toys:PlaneRearWing", "battat_toys:PlaneUnderBody",
            "battat_toys:PlaneUpperBody"), "knowrob_assembly:MechanicalPart"}),
    ("bt:PlaneChassis", "hasAffordance", {"battat_toys:PlaneChassisAffordance"}),
    ("ka:Assemblage", "usesConnection", {"knowrob_assembly:AssemblyConnection"}),
    # cardinality restrictions on a property do not restrict its range
    ("bt:FrontWingsScrewedOnBody", "consumesAffordance", {"knowrob_assembly:Affordance"}),
]


@pytest.mark.parametrize("cls, prop, expected", RANGE_TABLE,
                         ids=[f"rho({c.split(':')[1]},{p})" for c, p, _ in RANGE_TABLE])
def test_range_table_airplane(airplane, cls, prop, expected):
    w = airplane
    got = w.r.range_on_class(w.c(cls), w.i("ka:" + prop))
    assert as_set(w.kb, got) == expected


def test_range_table_toycar_AxleSnapInBack(toycar):
    # the cardinality refinement removes AxleSnapInFFront (AxleSnapInBack consumes exactly 1 FBack)
    w = toycar
    got = w.r.range_on_class(w.c("assembly_parts:AxleSnapInBack"), w.i("ka:needsAffordance"))
    assert as_set(w.kb, got) == {union("assembly_parts:AxleSnapInFBack", "assembly_parts:AxleSnapInM")}


def test_range_of_thing_is_thing(airplane):
    w = airplane
    assert w.r.range_on_class(w.r.THING, w.i("ka:needsAffordance")) == (w.r.THING,)


def test_range_on_subject_without_types_is_thing(airplane):
    w = airplane
    # sim:PlaneUnderBodySideGraspRight_1 has no rdf:type (data defect §6.2 #1)
    x = w.i("sim:PlaneUnderBodySideGraspRight_1")
    assert w.r.types(x) == ()
    assert w.r.range_on_subject(x, w.i("ka:needsAffordance")) == (w.r.THING,)


# ---------------------------------------------------------------- cardinality inference

CARD_TABLE = [
    # consumesAffordance ⊑ needsAffordance: the restriction on the sub-property counts for both
    ("bt:FrontWingsScrewedOnBody", "consumesAffordance", "bt:BattatBoltThreadAffordance", (1, 1)),
    ("bt:FrontWingsScrewedOnBody", "needsAffordance", "bt:BattatBoltThreadAffordance", (1, 1)),
    ("bt:PlaneUpperBodyOnUnderBody", "hasPart", "bt:PlaneUpperBody", (1, 1)),
    # Assemblage ≡ usesConnection exactly 1 AssemblyConnection, inherited
    ("bt:PlaneUpperBodyOnUnderBody", "usesConnection", "ka:AssemblyConnection", (1, 1)),
    ("ka:Assemblage", "usesConnection", "ka:AssemblyConnection", (1, 1)),
    # owl:minQualifiedCardinality 2 is ignored by the reference (§6.2 #6)
    ("ka:AssemblyConnection", "needsAffordance", "ka:AssemblyAffordance", (0, None)),
]


@pytest.mark.parametrize("cls, prop, filler, expected", CARD_TABLE,
                         ids=[f"card({c.split(':')[1]},{p},{f.split(':')[1]})" for c, p, f, _ in CARD_TABLE])
def test_card_on_class_airplane(airplane, cls, prop, filler, expected):
    w = airplane
    assert w.r.card_on_class(w.c(cls), w.i("ka:" + prop), w.c(filler)) == expected


def test_card_on_class_min_qualified_enforced(airplane_kb):
    r = Reasoner(airplane_kb, Options(qualified_minmax="enforce"))
    kb = airplane_kb
    got = r.card_on_class(Named(kb.iri("ka:AssemblyConnection")), kb.iri("ka:needsAffordance"),
                          Named(kb.iri("ka:AssemblyAffordance")))
    assert got == (2, None)


def test_card_sibling_rule_toycar(toycar):
    """max(FFront) = max(AxleSnapInF) − min(FBack) = 1 − 1 = 0 on AxleSnapInBack (§2.1 sibling rule)."""
    w = toycar
    asb, consumes = w.c("assembly_parts:AxleSnapInBack"), w.i("ka:consumesAffordance")
    assert w.r.card_on_class(asb, consumes, w.c("assembly_parts:AxleSnapInFBack")) == (1, 1)
    assert w.r.card_on_class(asb, consumes, w.c("assembly_parts:AxleSnapInF")) == (1, 1)
    assert w.r.card_on_class(asb, consumes, w.c("assembly_parts:AxleSnapInFFront")) == (0, 0)


def test_card_inverse_functional(toycar):
    # hasAffordance is inverse-functional: an affordance belongs to at most one part
    w = toycar
    lo, hi = w.r.card_on_class(w.c("ka:Affordance"), inv(w.i("ka:hasAffordance")), w.r.THING)
    assert (lo, hi) == (0, 1)


def test_decomposable_toycar(toycar):
    w = toycar
    asb, consumes = w.c("assembly_parts:AxleSnapInBack"), w.i("ka:consumesAffordance")
    assert w.r.decomposable(asb, consumes, w.c("assembly_parts:AxleSnapInFBack"), 1)
    assert not w.r.decomposable(asb, consumes, w.c("assembly_parts:AxleSnapInFBack"), 2)
    assert not w.r.decomposable(asb, consumes, w.c("assembly_parts:AxleSnapInFFront"), 1)
    assert w.r.decomposable(asb, consumes, w.c("ka:Affordance"), 5)  # no max information


# ---------------------------------------------------------------- §2.4 chain unwrapping

def test_unwrap_linkedByAssemblage_exactly1(airplane):
    w = airplane
    uses, needs, has = (w.i("ka:" + n) for n in ("usesConnection", "needsAffordance", "hasAffordance"))
    x = w.c("bt:FrontWingsFixedOnBody")
    got = w.r.unwrap_chain(Card(w.i("ka:linkedByAssemblage"), 1, 1, x))
    expected = Some(uses, Some(needs, Some(inv(has), Some(has, Some(inv(needs), Card(inv(uses), 1, 1, x))))))
    assert got == expected


def test_unwrap_linksAssemblage_some(airplane):
    w = airplane
    uses, needs, has = (w.i("ka:" + n) for n in ("usesConnection", "needsAffordance", "hasAffordance"))
    x = w.c("bt:MotorGrillOnUnderBody")
    got = w.r.unwrap_chain(Some(w.i("ka:linksAssemblage"), x))
    assert got == Some(needs, Some(inv(has), Some(has, Some(inv(needs), Some(inv(uses), x)))))


def test_unwrap_hasPart(airplane):
    w = airplane
    uses, needs, has = (w.i("ka:" + n) for n in ("usesConnection", "needsAffordance", "hasAffordance"))
    x = w.c("bt:PlaneUpperBody")
    got = w.r.unwrap_chain(Card(w.i("ka:hasPart"), 1, 1, x))
    assert got == Some(uses, Some(needs, Card(inv(has), 1, 1, x)))


def test_expand_chain_inverse_of_chain(airplane):
    # an inverse of a chain is reversed and inverted element-wise (hasPart⁻ inside linksAssemblage)
    w = airplane
    uses, needs, has = (w.i("ka:" + n) for n in ("usesConnection", "needsAffordance", "hasAffordance"))
    assert w.r.expand_chain(inv(w.i("ka:hasPart"))) == [has, inv(needs), inv(uses)]
    assert w.r.expand_chain(w.i("ka:linkedByAssemblage")) == [uses, needs, inv(has), has, inv(needs), inv(uses)]


# ---------------------------------------------------------------- up-to behind the first agendas

@pytest.fixture(scope="module")
def airplane_private(knowrob_dir):
    return load_fixture(knowrob_dir, AIRPLANE)


def test_initial_up_to_BattatPlaneBodyWithoutWindow(airplane_private):
    """§5.1: the root's unsatisfied restrictions explain into 8 usesConnection specifications."""
    w = World(airplane_private)
    try:
        root = w.fresh("bt:BattatPlaneBodyWithoutWindow")
        uses, needs, has = (w.i("ka:" + n) for n in ("usesConnection", "needsAffordance", "hasAffordance"))

        def chain(x):
            return Some(needs, Some(inv(has), Some(has, Some(inv(needs), Card(inv(uses), 1, 1, w.c(x))))))

        domains = [chain("bt:FrontWingsFixedOnBody"), chain("bt:RearWingFixedOnBody")]
        domains += [Some(needs, Card(inv(has), 1, 1, w.c(x))) for x in
                    ("bt:PlaneMotorGrill", "bt:PlaneRearWing", "bt:PlaneUnderBody", "bt:PlaneUpperBody")]
        domains += [And((w.c("bt:UpperBodySlideInFrame"), Some(w.i("ka:linksAssemblage"),
                                                                 w.c("bt:MotorGrillOnUnderBody")))),
                    w.c("ka:AssemblyConnection")]
        got = [e for res in w.r.unsatisfied_restrictions(root) for e in w.r.up_to(root, res)]
        assert len(got) == 8
        assert set(got) == {Specify(root, uses, d, 1) for d in domains}
    finally:
        w.scratch.cleanup()


def test_initial_up_to_BodyOnChassis_a(toycar):
    """§4.2 S0 / §0: three usesConnection specifications (the reference gives 3 items, the test expects 2)."""
    w = toycar
    root = w.i("assembly_test:BodyOnChassis_a")
    uses, needs, has = (w.i("ka:" + n) for n in ("usesConnection", "needsAffordance", "hasAffordance"))
    got = [e for res in w.r.unsatisfied_restrictions(root) for e in w.r.up_to(root, res)]
    expected = {
        Specify(root, uses, Some(needs, Card(inv(has), 1, 1, w.c("assembly_parts:CarBody"))), 1),
        Specify(root, uses, And((w.c("assembly_parts:ChassisSnapInConnection"),
                                 Some(w.i("ka:linksAssemblage"), w.c("assemblages:ChassisWithAxles")))), 1),
        Specify(root, uses, w.c("ka:AssemblyConnection"), 1),
    }
    assert len(got) == 3 and set(got) == expected


def test_inner_rule_quirk_some_SpatialThing(planning):
    """§2.3 [RUN]: the value TC_1 is a Container ⊑ SpatialThing, but under the inner rule it is not
    specializable to SpatialThing, so up-to asks for a new value."""
    w = planning
    tsr1, tp = w.i("planning_test:TestSomeRestr_1"), w.i("planning_test:testProperty")
    d = Some(tp, w.c("kr:SpatialThing"))
    assert w.r.is_instance(tsr1, d)
    assert w.r.up_to(tsr1, d) == [Specify(tsr1, tp, w.c("kr:SpatialThing"), 1)]


def test_range_check_picks_the_right_affordance_individual(toycar):
    """§2.3: the individual Chassis1AxleSnapInFFront is not ≫ (needsAffordance⁻ some (usesConnection⁻
    some ChassisWithAxles)), its FBack sibling is."""
    w = toycar
    d = Some(inv(w.i("ka:needsAffordance")), Some(inv(w.i("ka:usesConnection")), w.c("assemblages:ChassisWithAxles")))
    assert not w.r.specializable(w.i("assembly_map:Chassis1AxleSnapInFFront"), d)
    assert w.r.specializable(w.i("assembly_map:Chassis1AxleSnapInFBack"), d)


@pytest.mark.parametrize("rule, expected", [("strict", False), ("paper", True)])
def test_abox_rule_on_knowrob(planning_private, rule, expected):
    """owl_specializable_Instance_Cls2 pins the strict rule; the paper's common-subclass rule
    (Sink ⊑ Container ⊓ HumanScaleObject) lets a Container instance become a HumanScaleObject."""
    w = World(planning_private, Options(abox_rule=rule))
    try:
        x = w.fresh("kr:Container")
        hso = w.c("kr:HumanScaleObject")
        assert w.r.specializable(x, hso) is expected
        tc1 = w.i("planning_test:TestContainer_1")
        assert w.r.up_to(tc1, And((w.c("kr:Container"), hso))) == ([Classify(tc1, hso)] if expected else [])
        assert not w.r.specializable(x, w.c("kr:Dough"))  # no common sub-class: both rules agree
    finally:
        w.scratch.cleanup()
