"""The bundled products (plane, car): up to date with their YAML, loadable, free of KnowRob's data
defects (reference report §6.2), and plannable to completion with the default strategy."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
from models_support import CAR, OA, PLANE, load_product, plan

from owlassembly.authoring import compile_model, load_model
from owlassembly.classexpr import Card, Named, Only, Value
from owlassembly.models import ASSEMBLY_ONTOLOGY, PRODUCTS, ontology_path, product_path

OWL_NI = "http://www.w3.org/2002/07/owl#NamedIndividual"

# name: (part types, concrete part types, connection types, holder connection types, assemblage types,
#        scene parts, scene affordances, scene connections, scene assemblages, target)
EXPECTED = {
    "plane": (23, 19, 28, 10, 25, 25, 85, 10, 0, "ToyPlane"),
    "car": (9, 7, 7, 1, 7, 11, 29, 1, 1, "ToyCar"),
}


@pytest.fixture(scope="module", params=sorted(PRODUCTS))
def product(request):
    return request.param, load_product(request.param)


def ns_of(name: str) -> str:
    return PRODUCTS[name]


def own(kb, ns: str, ids) -> list[int]:
    return [x for x in ids if kb.terms.is_iri(x) and kb.text(x).startswith(ns)]


def classes_under(kb, ns: str, cls: str) -> list[int]:
    tb = kb.tbox
    root = Named(kb.iri(cls))
    return [c for c in own(kb, ns, tb.named_classes) if c != root.id and tb.is_subclass(Named(c), root)]


def instances(kb, ns: str, cls: str) -> list[int]:
    """Named individuals of the product whose asserted type is a sub-class of cls."""
    tb = kb.tbox
    root = Named(kb.iri(cls))
    out = []
    for x in own(kb, ns, kb.store.subjects(kb.RDF_TYPE, kb.iri(OWL_NI))):
        if any(tb.is_subclass(Named(t), root) for t in kb.store.objects(x, kb.RDF_TYPE) if kb.terms.is_iri(t)):
            out.append(x)
    return out


@pytest.mark.parametrize("name", sorted(PRODUCTS))
def test_bundled_turtle_is_up_to_date(name):
    """The .ttl next to the YAML is exactly what the compiler makes of it (regenerate if this fails)."""
    text = Path(product_path(name)).read_text(encoding="utf-8")
    assert compile_model(product_path(name, "yaml")) == text


def test_loads_without_warnings(product):
    name, kb = product
    rep = kb.reports[-1]
    assert rep.warnings == [] and rep.unresolved_imports == []
    assert ASSEMBLY_ONTOLOGY in rep.ontologies
    assert kb.tbox.unsupported == [] and kb.tbox.problems == []


def test_counts(product):
    name, kb = product
    ns = ns_of(name)
    parts, concrete, conns, holders, assems, sparts, saffs, sconns, sassems, target = EXPECTED[name]
    part_types = [c for c in classes_under(kb, ns, OA + "AtomicPart")]
    assert len(part_types) == parts
    m = load_model(product_path(name, "yaml"))
    assert sum(1 for p in m.parts.values() if not p.abstract) == concrete
    assert len(classes_under(kb, ns, OA + "AssemblyConnection")) == conns
    assert len(classes_under(kb, ns, OA + "HolderConnection")) == holders
    assert len(classes_under(kb, ns, OA + "Assemblage")) == assems
    assert len(instances(kb, ns, OA + "AtomicPart")) == sparts
    assert len(instances(kb, ns, OA + "Affordance")) == saffs
    assert len(instances(kb, ns, OA + "AssemblyConnection")) == sconns
    assert len(instances(kb, ns, OA + "Assemblage")) == sassems
    onto = kb.iri(ns.rstrip("#"))
    assert kb.store.first_object(onto, kb.iri(OA + "targetAssemblage")) == kb.iri(ns + target)


def test_plane_has_the_battat_parts(plane_kb):
    kb = plane_kb
    counts = Counter()
    for x in instances(kb, PLANE, OA + "MobilePart"):
        for t in kb.store.objects(x, kb.RDF_TYPE):
            if kb.terms.is_iri(t) and kb.text(t).startswith(PLANE):
                counts[kb.name(t)] += 1
    assert counts == {"Chassis": 1, "BottomWing": 1, "UnderBody": 1, "UpperBody": 1, "MotorGrill": 1,
                      "Propeller": 1, "StraightWing": 1, "Window": 1, "RearWing": 1, "FrontWheel": 2,
                      "RearWheel": 2, "Bolt": 5, "Nut": 2}


def test_has_atomic_part_chain_present(product):
    _, kb = product
    p = lambda n: kb.iri(OA + n)
    assert kb.tbox.chain(p("hasAtomicPart")) == (p("usesConnection"), p("needsAffordance"), ~p("hasAffordance"))


def _restrictions(kb, cls: int, prop: str, kind):
    pid = kb.iri(OA + prop)
    return [r for r in kb.tbox.restrictions(Named(cls)) if type(r) is kind and r.prop == pid]


def test_every_scene_part_has_the_affordances_its_class_requires(product):
    """hasAffordance exactly n C on the part's classes ⇒ n explicit hasAffordance values of type C."""
    name, kb = product
    tb, st = kb.tbox, kb.store
    has_aff = kb.iri(OA + "hasAffordance")
    checked = 0
    for x in instances(kb, ns_of(name), OA + "AtomicPart"):
        values = list(st.objects(x, has_aff))
        assert values, kb.name(x)
        for t in st.objects(x, kb.RDF_TYPE):
            if not kb.terms.is_iri(t) or t == kb.iri(OWL_NI):
                continue
            for r in _restrictions(kb, t, "hasAffordance", Card):
                n = sum(1 for v in values
                        if any(tb.is_subclass(Named(vt), r.filler) for vt in st.objects(v, kb.RDF_TYPE)))
                assert r.min <= n and (r.max is None or n <= r.max), (kb.name(x), r)
                checked += 1
            for r in _restrictions(kb, t, "hasAffordance", Only):
                for v in values:
                    assert any(tb.is_subclass(Named(vt), r.filler) for vt in st.objects(v, kb.RDF_TYPE)), kb.name(v)
    assert checked > 20


def test_every_affordance_belongs_to_one_part(product):
    name, kb = product
    has_aff = kb.iri(OA + "hasAffordance")
    owners = Counter(o for _, _, o in kb.store.match(None, has_aff, None))
    affs = instances(kb, ns_of(name), OA + "Affordance")
    assert set(owners) == set(affs)
    assert set(owners.values()) == {1}


def test_every_individual_is_typed(product):
    """No untyped individual (reference §6.2 #1): every named individual has a class of its own."""
    name, kb = product
    for x in own(kb, ns_of(name), kb.store.subjects(kb.RDF_TYPE, kb.iri(OWL_NI))):
        types = [t for t in kb.store.objects(x, kb.RDF_TYPE) if t != kb.iri(OWL_NI)]
        assert types, kb.name(x)
    # and every object of hasAffordance / consumesAffordance / usesConnection is a typed named individual
    for p in ("hasAffordance", "consumesAffordance", "usesConnection", "hasPose"):
        for _, _, o in kb.store.match(None, kb.iri(OA + p), None):
            assert kb.iri(OWL_NI) in set(kb.store.objects(o, kb.RDF_TYPE)), (p, kb.name(o))


def test_every_grasp_affordance_class_has_a_grasp_specification(product):
    """reference §6.2 #1: KnowRob's PlaneUpperBodySideGraspRight has no graspAt."""
    name, kb = product
    tb, st = kb.tbox, kb.store
    grasps = classes_under(kb, ns_of(name), OA + "GraspingAffordance")
    assert grasps
    spec_cls = kb.iri(OA + "GraspSpecification")
    for g in grasps:
        values = [r for r in tb.restrictions(Named(g)) if type(r) is Value and r.prop == kb.iri(OA + "graspAt")]
        assert len(values) == 1, kb.name(g)
        spec = values[0].value
        assert spec_cls in set(st.objects(spec, kb.RDF_TYPE))
        for p in ("graspForce", "gripperOpening"):
            lit = kb.terms.term(st.first_object(spec, kb.iri(OA + p)))
            assert lit.datatype.endswith("#double") and float(lit.lexical) > 0


def test_every_mobile_part_type_can_be_grasped(product):
    """reference §6.2 #4: KnowRob's rear wheels have no grasp affordance."""
    name, kb = product
    tb = kb.tbox
    grasp = Named(kb.iri(OA + "GraspingAffordance"))
    for x in instances(kb, ns_of(name), OA + "MobilePart"):
        affs = list(kb.store.objects(x, kb.iri(OA + "hasAffordance")))
        assert any(tb.is_subclass(Named(t), grasp) for a in affs for t in kb.store.objects(a, kb.RDF_TYPE)), \
            kb.name(x)


def test_connection_classes_follow_the_knowrob_pattern(product):
    """consumes exactly 1 affordance classes (offered by some part class), needsAffordance only,
    usesTransform value T with T : (relativeTo exactly 1 RefPartClass) (reference §1.3)."""
    name, kb = product
    tb, st = kb.tbox, kb.store
    ns = ns_of(name)
    offered = {r.filler for c in classes_under(kb, ns, OA + "AtomicPart")
               for r in _restrictions(kb, c, "hasAffordance", Card)}
    for c in classes_under(kb, ns, OA + "AssemblyConnection"):
        consumes = [r for r in _restrictions(kb, c, "consumesAffordance", Card)]
        assert len(consumes) >= 2
        for r in consumes:
            assert r.filler in offered, (kb.name(c), r)
            assert tb.is_subclass(r.filler, Named(kb.iri(OA + "AssemblyAffordance")))
        assert len(_restrictions(kb, c, "needsAffordance", Only)) == 1
        transforms = _restrictions(kb, c, "usesTransform", Value)
        assert len(transforms) == 1
        t = transforms[0].value
        assert st.first_object(t, kb.iri(OA + "translation")) is not None
        q = kb.terms.term(st.first_object(t, kb.iri(OA + "quaternion"))).lexical
        assert abs(sum(float(v) ** 2 for v in q.split()) - 1.0) < 1e-3
        refs = [tb.expr(x) for x in st.objects(t, kb.RDF_TYPE) if kb.terms.is_bnode(x)]
        assert len(refs) == 1 and type(refs[0]) is Card and refs[0].prop == kb.iri(OA + "relativeTo")
        assert tb.is_subclass(refs[0].filler, Named(kb.iri(OA + "AtomicPart")))
        part_or_holder = {kb.name(x) for x in (kb.iri(OA + "PartConnection"), kb.iri(OA + "HolderConnection"))
                          if tb.is_subclass(Named(c), Named(x))}
        assert len(part_or_holder) == 1, kb.name(c)


def test_assemblage_classes_follow_the_knowrob_pattern(product):
    name, kb = product
    tb = kb.tbox
    for a in classes_under(kb, ns_of(name), OA + "Assemblage"):
        uses = _restrictions(kb, a, "usesConnection", Card)
        # the inherited Assemblage ≡ usesConnection exactly 1 AssemblyConnection plus the own one
        assert len(uses) >= 2, kb.name(a)
        assert _restrictions(kb, a, "usesConnection", Only)
        assert _restrictions(kb, a, "hasAtomicPart", Card)
        assert _restrictions(kb, a, "hasAtomicPart", Only)
        assert tb.is_subclass(Named(a), Named(kb.iri(OA + "Assemblage")))


def test_plane_variant_through_a_general_class(plane_kb):
    """TopWingOnBody requires the general TopWing; the scene has a StraightWing (paper §7)."""
    kb = plane_kb
    tb = kb.tbox
    top = kb.iri(PLANE + "TopWing")
    parts = [r.filler for r in _restrictions(kb, kb.iri(PLANE + "TopWingOnBody"), "hasAtomicPart", Card)]
    assert Named(top) in parts
    for v in ("StraightWing", "BacksweptWing"):
        assert tb.is_subclass(Named(kb.iri(PLANE + v)), Named(top))
    assert not instances(kb, PLANE, PLANE + "BacksweptWing")
    assert len(instances(kb, PLANE, PLANE + "StraightWing")) == 1


def test_plane_bolts_start_in_the_bolt_holder(plane_kb):
    """Every bolt thread is consumed by a holder connection without assemblage (reference §1.5)."""
    kb = plane_kb
    st, tb = kb.store, kb.tbox
    consumes = kb.iri(OA + "consumesAffordance")
    threads = [x for x in instances(kb, PLANE, PLANE + "BoltThread")]
    assert len(threads) == 5
    for t in threads:
        conns = list(st.subjects(consumes, t))
        assert len(conns) == 1
        types = [x for x in st.objects(conns[0], kb.RDF_TYPE) if x != kb.iri(OWL_NI)]
        assert all(tb.is_subclass(Named(x), Named(kb.iri(OA + "HolderConnection"))) for x in types)
        assert not list(st.subjects(kb.iri(OA + "usesConnection"), conns[0]))


def test_car_chassis_starts_on_an_established_holder_assemblage(car_kb):
    kb = car_kb
    a = kb.iri(CAR + "ChassisOnHolder_1")
    lit = kb.terms.term(kb.store.first_object(a, kb.iri(OA + "assemblageEstablished")))
    assert (lit.lexical, lit.datatype.rsplit("#", 1)[1]) == ("true", "boolean")
    assert kb.store.first_object(a, kb.iri(OA + "usesConnection")) == kb.iri(CAR + "ChassisSlideInHolder_1")


# ------------------------------------------------------------------------------ planning
GOALS = {  # product, goal class: (assemblages incl. the goal, detach steps)
    ("plane", "ToyPlane"): (18, 5),
    ("plane", "PlaneBody"): (15, 3),
    ("plane", "RearWingWithFixedWheels"): (3, 1),
    ("car", "ToyCar"): (8, 0),
}


@pytest.mark.parametrize("name,goal", sorted(GOALS))
def test_plans_to_completion(name, goal):
    """The default strategy (KnowRob's AgendaStrategy_1) plans the goal until the agenda is empty, and
    every created assemblage and connection then satisfies all its restrictions."""
    kb = load_product(name, ontology_path("agenda"))
    planner, root = plan(kb, ns_of(name) + goal)
    assert planner.gave_up is None and planner.agenda == []
    r = planner.r
    A, C = Named(kb.iri(OA + "Assemblage")), Named(kb.iri(OA + "AssemblyConnection"))
    assemblages = [x for x in [root, *planner.created] if r.is_instance(x, A)]
    connections = [x for x in planner.created if r.is_instance(x, C)]
    n_assemblages, n_detach = GOALS[(name, goal)]
    assert len(assemblages) == n_assemblages == len(connections)
    for x in assemblages + connections:
        assert r.unsatisfied_restrictions(x) == (), kb.name(x)
    assert sum(1 for s in planner.steps if s.kind.value == "detach") == n_detach
    # each bolt / nut / part is used by at most one connection (consumes is inverse-functional)
    consumed = Counter(o for x in connections for o in kb.store.objects(x, kb.iri(OA + "consumesAffordance")))
    assert set(consumed.values()) == {1}
