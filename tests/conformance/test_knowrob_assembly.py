"""The reasoning tests of the paper-era ``knowrob_assembly.plt`` (toy car, reference §4.2).

The original runs its tests in file order on one knowledge base that the tests change:
``assembly_assert_connections`` asserts one connection per assemblage, ``assembly_assert_affordances``
the consumed affordances, and ``retract_some_facts`` removes all four link properties again. Here each
of those states is its own module-scoped knowledge base (``initial``, ``connected``, ``afforded``), so
the tests do not depend on their order. The specializability tests of the original run after
``retract_some_facts``; the file has no linksAssemblage / needsAffordance / usesConnection /
consumesAffordance triples, so that state is the initial one (checked by a test below).

Names are the original ones with ``test_``; the repeated names ``assembly_axis_inconsistencies``
and ``assembly_PorscheBody1ChassisSnapInF_not_specializable1`` get ``_a`` / ``_b``. The agenda tests
(``assembly_toycar_step*``) belong to the planner suite, not here.

Restrictions built with ``owl_restriction_assert`` in the original are RDF nodes, so the full outer
specializability rule (with rule 0) applies to them: ``Reasoner.specializable(s, d)``.
"""

from __future__ import annotations

import pytest

from owlassembly.classexpr import And, Card, Or, Some, inv

from .conftest import TOYCAR, World, load_fixture

KA = "ka:"
PARTS = "assembly_parts:"
ASM = "assemblages:"
TEST = "assembly_test:"
MAP = "assembly_map:"

LINK_PROPERTIES = ("linksAssemblage", "needsAffordance", "usesConnection", "consumesAffordance")

# assemblage -> (connection class, child assemblages) as in `assembly_assert_connections`
CONNECTIONS = {
    "AxleWithLeftWheel1": ("WheelSnapInOnLeft", []),
    "AxleWithLeftWheel2": ("WheelSnapInOnLeft", []),
    "AxleWithWheels1": ("WheelSnapInOnRight", ["AxleWithLeftWheel1"]),
    "AxleWithWheels2": ("WheelSnapInOnRight", ["AxleWithLeftWheel2"]),
    "ChassisWithFrontAxle1": ("AxleSnapInFront", ["AxleWithWheels1"]),
    "ChassisWithAxles1": ("AxleSnapInBack", ["AxleWithWheels1", "ChassisWithFrontAxle1"]),
    "BodyOnChassis1": ("ChassisSnapInConnection", ["ChassisWithAxles1"]),
}
# assemblage -> consumed affordances as in `assembly_assert_affordances`
AFFORDANCES = {
    "AxleWithLeftWheel1": ["Axle1WheelSnapInMLeft", "Wheel1SnapInF"],
    "AxleWithLeftWheel2": ["Axle2WheelSnapInMLeft", "Wheel3SnapInF"],
    "AxleWithWheels1": ["Axle1WheelSnapInMRight", "Wheel2SnapInF"],
    "AxleWithWheels2": ["Axle2WheelSnapInMRight", "Wheel4SnapInF"],
    "ChassisWithFrontAxle1": ["Axle1SnapInM", "Chassis1AxleSnapInFFront"],
    "ChassisWithAxles1": ["Axle2SnapInM", "Chassis1AxleSnapInFBack"],
    "BodyOnChassis1": ["Chassis1BodySnapInM", "PorscheBody1ChassisSnapInF"],
}


def p(w, local: str) -> int:
    return w.i(KA + local)


def assert_connections(w: World) -> None:
    uses, links = p(w, "usesConnection"), p(w, "linksAssemblage")
    for asm, (conn_cls, children) in CONNECTIONS.items():
        conn = w.scratch.individual(PARTS + conn_cls)
        w.scratch.add(w.i(TEST + asm), uses, conn)
        for child in children:
            w.scratch.add(conn, links, w.i(TEST + child))


def assert_affordances(w: World) -> None:
    consumes = p(w, "consumesAffordance")
    for asm, affs in AFFORDANCES.items():
        conn = only_connection(w, asm)
        for aff in affs:
            w.scratch.add(conn, consumes, w.i(MAP + aff))


def only_connection(w: World, asm: str) -> int:
    conns = list(w.kb.store.objects(w.i(TEST + asm), p(w, "usesConnection")))
    assert len(conns) == 1, f"{asm} should use exactly one connection, has {conns}"
    return conns[0]


@pytest.fixture(scope="module")
def initial(toycar_private):
    return World(toycar_private)


@pytest.fixture(scope="module")
def connected(knowrob_dir):
    w = World(load_fixture(knowrob_dir, TOYCAR))
    assert_connections(w)
    return w


@pytest.fixture(scope="module")
def afforded(knowrob_dir):
    w = World(load_fixture(knowrob_dir, TOYCAR))
    assert_connections(w)
    assert_affordances(w)
    return w


def unsatisfied(w: World, individual: int) -> tuple:
    return w.r.unsatisfied_restrictions(individual)


def exactly1(w: World, prop: str, filler) -> Card:
    return Card(p(w, prop), 1, 1, filler)


# ---------------------------------------------------------------- expected usesConnection restrictions

def uses_restriction(w: World, asm_class: str) -> Card:
    links = p(w, "linksAssemblage")

    def lk(cls):
        return Some(links, w.c(ASM + cls))

    filler = {
        "AxleWithLeftWheel": w.c(PARTS + "WheelSnapInOnLeft"),
        "AxleWithWheels": And((w.c(PARTS + "WheelSnapInOnRight"), lk("AxleWithLeftWheel"))),
        "ChassisWithFrontAxle": And((w.c(PARTS + "AxleSnapInFront"), lk("AxleWithWheels"))),
        "ChassisWithAxles": And((w.c(PARTS + "AxleSnapInBack"), lk("AxleWithWheels"),
                                 lk("ChassisWithFrontAxle"))),
        "BodyOnChassis": And((w.c(PARTS + "ChassisSnapInConnection"), lk("ChassisWithAxles"))),
    }[asm_class]
    return exactly1(w, "usesConnection", filler)


USES = [
    ("assembly_AxleWithLeftWheel_uses_connection", "AxleWithLeftWheel", ["AxleWithLeftWheel1", "AxleWithLeftWheel2"]),
    ("assembly_AxleWithWheels_uses_connection", "AxleWithWheels", ["AxleWithWheels1", "AxleWithWheels2"]),
    ("assembly_ChassisWithFrontAxle_uses_connection", "ChassisWithFrontAxle", ["ChassisWithFrontAxle1"]),
    ("assembly_ChassisWithAxles_uses_connection", "ChassisWithAxles", ["ChassisWithAxles1"]),
    ("assembly_BodyOnChassis_uses_connection", "BodyOnChassis", ["BodyOnChassis1"]),
]

# connection affordance pairs per assemblage class (`test_*_needsAffordance` of the original)
NEEDS = [
    ("assembly_AxleWithLeftWheel_needsAffordance", ("WheelSnapInM", "WheelSnapInF"),
     ["AxleWithLeftWheel1", "AxleWithLeftWheel2"]),
    ("assembly_AxleWithWheels_needsAffordance", ("WheelSnapInM", "WheelSnapInF"),
     ["AxleWithWheels1", "AxleWithWheels2"]),
    ("assembly_ChassisWithFrontAxle_needsAffordance", ("AxleSnapInM", "AxleSnapInF"), ["ChassisWithFrontAxle1"]),
    ("assembly_ChassisWithAxles_needsAffordance", ("AxleSnapInM", "AxleSnapInF"), ["ChassisWithAxles1"]),
    ("assembly_BodyOnChassis_needsAffordance", ("BodyChassisSnapInM", "BodyChassisSnapInF"), ["BodyOnChassis1"]),
]


def _ids(cases):
    return [c[0] for c in cases]


# ---------------------------------------------------------------- fixture facts (not ★, cheap)

def test_assembly_axle_dae_type(initial):
    w = initial
    assert w.r.is_instance(w.i(PARTS + "AxleDAE"), w.c("ps:ReferenceShapeData"))


def test_assembly_axle_side_grasp_type1(initial):
    w = initial
    assert w.r.is_instance(w.i(MAP + "Axle1SideGrasp"), w.c(PARTS + "AxleSideGrasp"))


def test_assembly_axle_side_grasp_type2(initial):
    w = initial
    affs = w.r.values(w.i(MAP + "Axle1"), p(w, "hasAffordance"))
    assert any(w.r.is_instance(a, w.c(PARTS + "AxleSideGrasp")) for a in affs)


# ---------------------------------------------------------------- parts are consistent

@pytest.mark.parametrize("part, cls", [
    pytest.param("Axle1", "Axle", id="assembly_axis_inconsistencies_a"),
    pytest.param("Wheel1", "Wheel", id="assembly_axis_inconsistencies_b"),
    pytest.param("Chassis1", "Chassis", id="assembly_chassis_inconsistencies"),
    pytest.param("PorscheBody1", "PorscheBody", id="assembly_porsche_inconsistencies"),
])
def test_part_inconsistencies(initial, part, cls):
    w = initial
    x = w.i(MAP + part)
    assert w.r.is_instance(x, w.c(PARTS + cls))
    assert unsatisfied(w, x) == ()


def test_retracted_state_is_the_initial_state(initial):
    """The specializability tests run after `retract_some_facts` in the original."""
    w = initial
    for prop in LINK_PROPERTIES:
        assert not any(True for _ in w.kb.store.match(None, p(w, prop), None)), prop


# ---------------------------------------------------------------- usesConnection before / after

@pytest.mark.parametrize("name, asm_class, individuals", USES, ids=[n + "1" for n in _ids(USES)])
def test_uses_connection1(initial, name, asm_class, individuals):
    w = initial
    expected = uses_restriction(w, asm_class)
    for asm in individuals:
        assert expected in unsatisfied(w, w.i(TEST + asm)), asm


@pytest.mark.parametrize("name, asm_class, individuals", USES, ids=[n + "2" for n in _ids(USES)])
def test_uses_connection2(connected, name, asm_class, individuals):
    # explicit linksAssemblage triples to the named children count
    w = connected
    expected = uses_restriction(w, asm_class)
    for asm in individuals:
        x = w.i(TEST + asm)
        assert w.r.satisfies(x, expected), asm
        assert expected not in unsatisfied(w, x), asm


# ---------------------------------------------------------------- consumesAffordance before / after

@pytest.mark.parametrize("name, affs, individuals", NEEDS, ids=[n + "1" for n in _ids(NEEDS)])
def test_needsAffordance1(connected, name, affs, individuals):
    w = connected
    for asm in individuals:
        conn = only_connection(w, asm)
        got = unsatisfied(w, conn)
        for aff in affs:
            assert exactly1(w, "consumesAffordance", w.c(PARTS + aff)) in got, (asm, aff)


@pytest.mark.parametrize("name, affs, individuals", NEEDS, ids=[n + "2" for n in _ids(NEEDS)])
def test_needsAffordance2(afforded, name, affs, individuals):
    # stronger than the original (which only requires that not *both* stay unsatisfied)
    w = afforded
    for asm in individuals:
        conn = only_connection(w, asm)
        got = unsatisfied(w, conn)
        for aff in affs:
            assert exactly1(w, "consumesAffordance", w.c(PARTS + aff)) not in got, (asm, aff)


@pytest.mark.parametrize("asm", list(CONNECTIONS), ids=[
    "specified_AxleWithLeftWheel1", "specified_AxleWithLeftWheel2", "specified_AxleWithWheels1",
    "specified_AxleWithWheels2", "specified_ChassisWithFrontAxle", "specified_ChassisWithAxles",
    "specified_BodyOnChassis"])
def test_specified(afforded, asm):
    # hasPart (usesConnection ∘ needsAffordance ∘ hasAffordance⁻) is evaluated through the chain
    w = afforded
    assert unsatisfied(w, w.i(TEST + asm)) == ()


def test_specified_hasPart_through_chain(afforded):
    w = afforded
    parts = set(w.r.values(w.i(TEST + "AxleWithLeftWheel1"), p(w, "hasPart")))
    assert parts == {w.i(MAP + "Axle1"), w.i(MAP + "Wheel1")}


# ---------------------------------------------------------------- specializability (after retract)

def test_owl_most_specific_specializations5(initial):
    w = initial
    c = w.c(PARTS + "ChassisSnapInConnection")
    assert w.r.tbox.most_specific([c]) == [c]


def needs_inv_uses_inv_cwa(w: World):
    """needsAffordance⁻ some (usesConnection⁻ some ChassisWithAxles)"""
    return Some(inv(p(w, "needsAffordance")),
                Some(inv(p(w, "usesConnection")), w.c(ASM + "ChassisWithAxles")))


def test_assembly_PorscheBody1SideGrasp_not_specializable1(initial):
    w = initial
    assert not w.r.specializable(w.i(MAP + "PorscheBody1SideGrasp"), w.c(PARTS + "AxleSnapInAffordance"))


def test_assembly_PorscheBody1SideGrasp_not_specializable2(initial):
    # ChassisWithAxles uses only AxleSnapInBack, which needs only AxleSnapInAffordance
    w = initial
    assert not w.r.specializable(w.i(MAP + "PorscheBody1SideGrasp"), needs_inv_uses_inv_cwa(w))


def test_assembly_AxleSnapInBack_needsAffordance_domain(initial):
    # the original's membership check is vacuous (unbound variable); here both members are checked
    w = initial
    ranges = w.r.range_on_class(w.c(PARTS + "AxleSnapInBack"), p(w, "needsAffordance"))
    first = ranges[0]
    assert type(first) is Or
    assert set(first.members) == {w.c(PARTS + "AxleSnapInFBack"), w.c(PARTS + "AxleSnapInM")}
    assert len(first.members) == 2


def test_assembly_Chassis1AxleSnapInFBack_specializable(initial):
    w = initial
    assert w.r.specializable(w.i(MAP + "Chassis1AxleSnapInFBack"), needs_inv_uses_inv_cwa(w))


def test_assembly_Chassis1AxleSnapInFFront_not_specializable(initial):
    # AxleSnapInFFront is not in range(AxleSnapInBack, needsAffordance) after the cardinality refinement
    w = initial
    assert not w.r.specializable(w.c(PARTS + "AxleSnapInFFront"), needs_inv_uses_inv_cwa(w))


def chassis_snap_restriction(w: World):
    """needsAffordance some (hasAffordance⁻ exactly 1 CarBody)"""
    return Some(p(w, "needsAffordance"), Card(inv(p(w, "hasAffordance")), 1, 1, w.c(PARTS + "CarBody")))


def test_assembly_ChassisSnapInConnection_specializable1(initial):
    w = initial
    assert w.r.specializable(w.c(PARTS + "ChassisSnapInConnection"), chassis_snap_restriction(w))


def test_assembly_ChassisSnapInConnection_specializable2(toycar):
    w = toycar
    conn = w.fresh(PARTS + "ChassisSnapInConnection")
    assert w.r.specializable(conn, chassis_snap_restriction(w))


def test_assembly_PorscheBody1ChassisSnapInF_not_specializable1_a(initial):
    # PorscheBody can only have CarBody affordances, no AxleSnapInAffordance
    w = initial
    d = Some(p(w, "hasAffordance"), needs_inv_uses_inv_cwa(w))
    assert not w.r.specializable(w.c(PARTS + "PorscheBody"), d)


def test_assembly_PorscheBody1ChassisSnapInF_not_specializable1_b(initial):
    w = initial
    d = Some(inv(p(w, "hasAffordance")), Some(p(w, "hasAffordance"), needs_inv_uses_inv_cwa(w)))
    assert not w.r.specializable(w.i(MAP + "PorscheBody1ChassisSnapInF"), d)
