"""The authoring format and its compiler: valid input compiles deterministically to Turtle that loads;
every kind of bad input raises LoadError naming the file, the line and the field."""

from __future__ import annotations

import pytest
import rdflib
from models_support import MINI, OA, plan

from owlassembly.authoring import compile_model, compile_model_file, load_model
from owlassembly.authoring.__main__ import main
from owlassembly.classexpr import And, Card, Named, Some
from owlassembly.errors import LoadError
from owlassembly.kb import KnowledgeBase
from owlassembly.models import ASSEMBLY_ONTOLOGY, ontology_catalog, ontology_path, product_path

MINI_NS = "http://example.org/mini#"


def test_mini_compiles_and_loads(product_file, tmp_path):
    out = tmp_path / "mini.ttl"
    compile_model_file(product_file(MINI), out)
    g = rdflib.Graph().parse(out, format="turtle")
    assert (rdflib.URIRef("http://example.org/mini"), rdflib.OWL.imports, rdflib.URIRef(ASSEMBLY_ONTOLOGY)) in g
    kb = KnowledgeBase.from_files([out], catalog=ontology_catalog())
    assert kb.reports[-1].warnings == [] and kb.tbox.unsupported == [] and kb.tbox.problems == []
    tb = kb.tbox
    m = lambda n: kb.iri(MINI_NS + n)
    assert tb.is_subclass(Named(m("RedPeg")), Named(m("Peg")))
    assert tb.is_subclass(Named(m("Holder")), Named(kb.iri(OA + "FixedPart")))
    assert tb.is_subclass(Named(m("Block")), Named(kb.iri(OA + "MobilePart")))
    # affordance individuals <Part>_<Affordance>_<n>, also for affordances inherited from the general class
    affs = {kb.name(o) for o in kb.store.objects(m("Peg_1"), kb.iri(OA + "hasAffordance"))}
    assert affs == {"Peg_1_PegM_1", "Peg_1_PegGrasp_1"}
    # the pre-existing holder connection consumes the block's and the holder's affordance
    consumed = {kb.name(o) for o in kb.store.objects(m("Block_1_InHolder"), kb.iri(OA + "consumesAffordance"))}
    assert consumed == {"Block_1_BlockHolderM_1", "Holder_1_HolderSlotF_1"}
    # requires -> usesConnection exactly 1 (Conn and linksAssemblage some Child)
    rs = [r for r in tb.restrictions(Named(m("BlockWithPegs"))) if type(r) is Card
          and r.prop == kb.iri(OA + "usesConnection") and r.filler != Named(kb.iri(OA + "AssemblyConnection"))]
    assert rs == [Card(kb.iri(OA + "usesConnection"), 1, 1,
                       And((Named(m("RightPegInBlock")), Some(kb.iri(OA + "linksAssemblage"),
                                                              Named(m("BlockWithLeftPeg"))))))]


def test_mini_is_plannable(product_file, tmp_path):
    out = tmp_path / "mini.ttl"
    compile_model_file(product_file(MINI), out)
    kb = KnowledgeBase.from_files([out, ontology_path("agenda")], catalog=ontology_catalog())
    planner, root = plan(kb, MINI_NS + "BlockWithPegs")
    assert planner.gave_up is None and planner.agenda == []
    assert planner.r.unsatisfied_restrictions(root) == ()
    assert len([s for s in planner.steps if s.kind.value == "integrate"]) >= 2


def test_compile_is_deterministic(product_file, tmp_path):
    a = compile_model(product_file(MINI, "a.yaml"))
    b = compile_model(product_file(MINI, "a.yaml"))
    assert a == b
    for name in ("plane", "car"):
        assert compile_model(product_path(name, "yaml")) == compile_model(product_path(name, "yaml"))


def test_compile_without_scene(product_file):
    text = compile_model(product_file(MINI), include_scene=False)
    assert "Peg_1" not in text and "mini:BlockWithPegs" in text


def test_yaml_key_order_decides_the_output_order(product_file):
    text = compile_model(product_file(MINI))
    assert text.index("mini:Block a owl:Class") < text.index("mini:Peg a owl:Class")
    assert text.index("mini:LeftPegInBlock a") < text.index("mini:RightPegInBlock a")


def test_cli_writes_and_checks(product_file, tmp_path, capsys):
    src = product_file(MINI)
    out = tmp_path / "out.ttl"
    assert main([str(src), "-o", str(out)]) == 0
    assert out.read_text(encoding="utf-8") == compile_model(src)
    assert main([str(src), "-o", str(out), "--check"]) == 0
    out.write_text("stale", encoding="utf-8")
    assert main([str(src), "-o", str(out), "--check"]) == 1
    assert main([str(src)]) == 0
    assert capsys.readouterr().out == compile_model(src)
    bad = product_file(MINI.replace("target: BlockWithPegs", "target: Nope"), "bad.yaml")
    assert main([str(bad), "-o", str(tmp_path / "bad.ttl")]) == 1
    assert "bad.yaml:" in capsys.readouterr().err
    assert not (tmp_path / "bad.ttl").exists()


def test_load_model_exposes_the_structure(product_file):
    m = load_model(product_file(MINI))
    assert list(m.parts) == ["Block", "Peg", "RedPeg", "BluePeg", "Holder"]
    assert m.parts["Peg"].abstract and m.index.is_fixed("Holder") and not m.index.is_fixed("RedPeg")
    assert [s.part for s in m.index.slots("LeftPegInBlock")] == ["Block", "Peg"]
    assert m.target == "BlockWithPegs"


# ------------------------------------------------------------------------------ errors
def _sub(old: str, new: str) -> str:
    assert old in MINI, old
    return MINI.replace(old, new, 1)


# id: (modified YAML, field path expected in the message, text expected in the message).
# The expected line is the line marked with "#!" (the marker is a YAML comment).
ERRORS = {
    "unknown-top-level-key": (MINI + "colours: 3  #!\n", "colours", "unknown key 'colours'"),
    "unknown-key-did-you-mean": (_sub("  RedPeg: {parent: Peg}", "  RedPeg: {parent: Peg, colr: 0 0 0 1}  #!"),
                                 "parts.RedPeg.colr", "did you mean 'colour'"),
    "missing-required-key": (_sub("  LeftPegInBlock:\n    kind: slide\n", "  LeftPegInBlock:  #!\n"),
                             "connections.LeftPegInBlock", "missing required key 'kind'"),
    "missing-product-namespace": (_sub("  namespace: http://example.org/mini#\n", "")
                                  .replace("product:", "product:  #!", 1),
                                  "product",
                                  "missing required key 'namespace'"),
    "duplicate-yaml-key": (_sub("  BluePeg: {parent: Peg}", "  BluePeg: {parent: Peg}\n  BluePeg: {parent: Peg}  #!"),
                           "parts.BluePeg", "duplicate key 'BluePeg'"),
    "duplicate-name-across-kinds": (_sub("  BlockOnHolder:\n    connection: BlockInHolder",
                                         "  BlockOnHolder:\n    connection: BlockInHolder\n"
                                         "  Block:  #!\n    connection: BlockInHolder"),
                                    "assemblages.Block", "already used by the part type"),
    "duplicate-generated-name": (_sub("  RedPeg: {parent: Peg}",
                                      "  RedPeg: {parent: Peg}\n  PegAffordance: {parent: Peg}  #!"),
                                 "parts.PegAffordance", "already used by"),
    "duplicate-affordance": (_sub("  BluePeg: {parent: Peg}", "  BluePeg:\n    parent: Peg\n    affordances:\n"
                                  "      - {name: BlockGrasp, grasp: {kind: PinchGrasp, force: 1, opening: 0.01}}  #!"),
                             "parts.BluePeg.affordances[0].name", "duplicate affordance type 'BlockGrasp'"),
    "unknown-affordance-in-consumes": (_sub("    consumes: [BlockHoleLeftF, PegM]",
                                            "    consumes: [BlockHoleLeftF, PegMale]  #!"),
                                       "connections.LeftPegInBlock.consumes[1]",
                                       "unknown affordance type 'PegMale'; did you mean 'PegM'?"),
    "consumed-affordance-no-part-offers": (
        _sub("    consumes: [BlockHoleLeftF, PegM]", "    consumes: [BlockHoleLeftF, PegM, LooseF]  #!")
        .replace("parts:\n", "affordance_types:\n  LooseF: {type: SlideInAffordanceF}\nparts:\n", 1),
        "connections.LeftPegInBlock.consumes[2]", "no part type offers affordance type 'LooseF'"),
    "unknown-connection": (_sub("    connection: LeftPegInBlock", "    connection: LeftPegInBlok  #!"),
                           "assemblages.BlockWithLeftPeg.connection", "unknown connection type 'LeftPegInBlok'"),
    "unknown-required-assemblage": (_sub("    requires: [BlockWithLeftPeg]", "    requires: [BlockWithLeft]  #!"),
                                    "assemblages.BlockWithPegs.requires[0]", "unknown assemblage type 'BlockWithLeft'"),
    "requires-cycle": (_sub("    connection: LeftPegInBlock", "    connection: LeftPegInBlock\n"
                            "    requires: [BlockWithPegs]  #!"),
                       "assemblages.BlockWithLeftPeg.requires[0]", "requires-cycle"),
    "requires-without-shared-part": (
        _sub("    requires: [BlockWithLeftPeg]", "    requires: [BlockWithLeftPeg, RingOnStand]  #!")
        .replace("parts:\n", "parts:\n  Ring:\n    affordances:\n      - {name: RingF, type: SlideInAffordanceF}\n"
                 "      - {name: RingGrasp, grasp: {kind: PinchGrasp, force: 1, opening: 0.01}}\n"
                 "  Stand:\n    parent: FixedPart\n    affordances: [{name: StandPegM, type: SlideInAffordanceM}]\n", 1)
        .replace("connections:\n", "connections:\n  RingInStand:\n    kind: slide\n    holder: true\n"
                 "    consumes: [StandPegM, RingF]\n    transform: {reference: Stand}\n", 1)
        .replace("assemblages:\n", "assemblages:\n  RingOnStand: {connection: RingInStand}\n", 1),
        "assemblages.BlockWithPegs.requires[1]", "can never hold"),
    "parent-without-shared-part": (
        _sub("    connection: BlockInHolder\ntarget", "    connection: BlockInHolder\n  Extra:\n"
             "    extends: BlockWithLeftPeg\n    parents: [BlockOnHolderX]  #!\n  BlockOnHolderX:\n"
             "    connection: RingInStand\ntarget")
        .replace("parts:\n", "parts:\n  Ring:\n    affordances:\n      - {name: RingF, type: SlideInAffordanceF}\n"
                 "      - {name: RingGrasp, grasp: {kind: PinchGrasp, force: 1, opening: 0.01}}\n"
                 "  Stand:\n    parent: FixedPart\n    affordances: [{name: StandPegM, type: SlideInAffordanceM}]\n", 1)
        .replace("connections:\n", "connections:\n  RingInStand:\n    kind: slide\n    holder: true\n"
                 "    consumes: [StandPegM, RingF]\n    transform: {reference: Stand}\n", 1),
        "assemblages.Extra.parents[0]", "cannot be a parent"),
    "reference-not-in-connection": (_sub("    transform: {reference: Block, translation: -0.02 0 0}",
                                         "    transform: {reference: Holder, translation: -0.02 0 0}  #!"),
                                    "connections.LeftPegInBlock.transform.reference", "is not a part of connection"),
    "non-unit-quaternion": (_sub("    transform: {reference: Block, translation: 0.02 0 0}",
                                 "    transform: {reference: Block, quaternion: 0 0 0 2}  #!"),
                            "connections.RightPegInBlock.transform.quaternion", "not a unit quaternion"),
    "translation-needs-three-numbers": (_sub("    Peg_1: {type: RedPeg, pose: 0.3 0.1 0}",
                                             "    Peg_1: {type: RedPeg, pose: 0.3 0.1}  #!"),
                                        "scene.parts.Peg_1.pose", "as 3 numbers, got 2"),
    "translation-not-a-number": (_sub("    Peg_1: {type: RedPeg, pose: 0.3 0.1 0}",
                                      "    Peg_1: {type: RedPeg, pose: 0.3 0.1 x}  #!"),
                                 "scene.parts.Peg_1.pose", "'x' is not a number"),
    "bad-count": (_sub("      - {name: BlockHoleLeftF, type: SlideInAffordanceF}",
                       "      - {name: BlockHoleLeftF, type: SlideInAffordanceF, count: 0}  #!"),
                  "parts.Block.affordances[0].count", "at least 1"),
    "grasp-missing-force": (_sub("      - {name: PegGrasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.02}}",
                                 "      - {name: PegGrasp, grasp: {kind: PinchGrasp, opening: 0.02}}  #!"),
                            "parts.Peg.affordances[1].grasp", "missing required key 'force'"),
    "grasp-kind-unknown": (_sub("      - {name: PegGrasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.02}}",
                                "      - {name: PegGrasp, grasp: {kind: PinchGrip, force: 5, opening: 0.02}}  #!"),
                           "parts.Peg.affordances[1].grasp.kind", "did you mean 'PinchGrasp'"),
    "grasp-type-without-spec": (_sub("      - {name: PegGrasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.02}}",
                                     "      - {name: PegGrasp, type: TopGrasp}  #!"),
                                "parts.Peg.affordances[1]", "has no grasp specification"),
    "unknown-affordance-kind": (_sub("      - {name: HolderSlotF, type: SlideInAffordanceF}",
                                     "      - {name: HolderSlotF, type: SlidingF}  #!"),
                                "parts.Holder.affordances[0].type", "unknown affordance kind 'SlidingF'"),
    "mobile-part-without-grasp": (_sub("      - {name: BlockGrasp, grasp: {kind: [CylindricalGrasp, TopGrasp], "
                                       "force: 10, opening: 0.05}}\n", "").replace("  Block:\n", "  Block:  #!\n", 1),
                                  "parts.Block", "offers no grasping affordance"),
    "part-without-assembly-affordance": (_sub("  RedPeg: {parent: Peg}", "  RedPeg: {parent: Peg}\n  Knob:  #!\n"
                                              "    affordances: [{name: KnobGrasp, grasp: {kind: PinchGrasp, "
                                              "force: 1, opening: 0.01}}]"),
                                         "parts.Knob", "offers no assembly affordance"),
    "unknown-parent-part": (_sub("  RedPeg: {parent: Peg}", "  RedPeg: {parent: Pegg}  #!"),
                            "parts.RedPeg.parent", "unknown parent part type 'Pegg'"),
    "part-hierarchy-cycle": (_sub("  Peg:\n    abstract: true", "  Peg:\n    parent: RedPeg  #!\n    abstract: true"),
                             "parts.Peg.parent", "hierarchy has a cycle: Peg → RedPeg → Peg"),
    "holder-flag-without-fixed-part": (_sub("  LeftPegInBlock:\n    kind: slide\n",
                                            "  LeftPegInBlock:  #!\n    kind: slide\n    holder: true\n"),
                                       "connections.LeftPegInBlock", "consumes no affordance of a fixed part"),
    "fixed-part-in-part-connection": (_sub("  BlockInHolder:\n    kind: slide\n    holder: true\n",
                                           "  BlockInHolder:  #!\n    kind: slide\n"),
                                      "connections.BlockInHolder", "mark it holder: true"),
    "bad-connection-kind": (_sub("  LeftPegInBlock:\n    kind: slide", "  LeftPegInBlock:\n    kind: glue  #!"),
                            "connections.LeftPegInBlock.kind", "unknown connection kind 'glue'"),
    "consumes-listed-twice": (_sub("    consumes: [BlockHoleLeftF, PegM]",
                                   "    consumes: [BlockHoleLeftF, PegM, PegM]  #!"),
                              "connections.LeftPegInBlock.consumes[2]", "listed twice"),
    "connection-and-extends": (_sub("  BlockWithLeftPeg:\n    connection: LeftPegInBlock",
                                    "  BlockWithLeftPeg:  #!\n    connection: LeftPegInBlock\n"
                                    "    extends: BlockOnHolder"),
                               "assemblages.BlockWithLeftPeg", "either 'connection' or 'extends'"),
    "extends-with-general-part": (_sub("  BlockOnHolder:\n    connection: BlockInHolder",
                                       "  BlockOnHolder:\n    connection: BlockInHolder\n  RedPegs:\n"
                                       "    extends: BlockWithPegs\n    parts: [Holder]  #!"),
                                  "assemblages.RedPegs.parts[0]", "can only make its parts more specific"),
    "assemblage-part-not-in-connection": (_sub("  BlockWithLeftPeg:\n    connection: LeftPegInBlock",
                                               "  BlockWithLeftPeg:\n    connection: LeftPegInBlock\n"
                                               "    parts: [Block, Peg, Holder]  #!"),
                                          "assemblages.BlockWithLeftPeg.parts[2]", "offers no affordance that"),
    "unknown-target": (_sub("target: BlockWithPegs", "target: BlockWithPeg  #!"), "target",
                       "unknown assemblage type 'BlockWithPeg'"),
    "bad-namespace": (_sub("  namespace: http://example.org/mini#", "  namespace: example  #!"),
                      "product.namespace", "must be an absolute IRI"),
    "invalid-name": (_sub("  RedPeg: {parent: Peg}", "  Red Peg: {parent: Peg}  #!"),
                     "parts.Red Peg", "is not a valid name"),
    "abstract-part-in-scene": (_sub("    Peg_1: {type: RedPeg, pose: 0.3 0.1 0}",
                                    "    Peg_1: {type: Peg, pose: 0.3 0.1 0}  #!"),
                               "scene.parts.Peg_1.type", "is abstract"),
    "unknown-scene-part-type": (_sub("    Peg_1: {type: RedPeg, pose: 0.3 0.1 0}", "    Peg_1: {type: GreenPeg}  #!"),
                                "scene.parts.Peg_1.type", "unknown part type 'GreenPeg'"),
    "unknown-relative-to": (_sub("relative_to: Holder_1}}", "relative_to: Holder_2}}  #!"),
                            "scene.parts.Block_1.pose.relative_to", "unknown scene part 'Holder_2'"),
    "no-free-affordance": (_sub("    Block_1_InHolder: {type: BlockInHolder, parts: [Block_1, Holder_1]}",
                                "    Block_1_InHolder: {type: BlockInHolder, parts: [Block_1, Holder_1]}\n"
                                "    Again: {type: BlockInHolder, parts: [Block_1, Holder_1]}  #!"),
                           "scene.connections.Again", "free affordance of type 'BlockHolderM'"),
    "scene-connection-type-mismatch": (_sub("    BlockOnHolder_1: {type: BlockOnHolder,",
                                            "    BlockOnHolder_1: {type: BlockWithPegs,")
                                       .replace("connection: Block_1_InHolder, established: true}",
                                                "connection: Block_1_InHolder, established: true}  #!"),
                                       "scene.assemblages.BlockOnHolder_1.connection",
                                       "uses connection type 'RightPegInBlock', but 'Block_1_InHolder' is a"),
    "scene-connection-used-twice": (_sub("connection: Block_1_InHolder, established: true}",
                                            "connection: Block_1_InHolder, established: true}\n"
                                            "    Wrong_1: {type: BlockWithPegs, connection: Block_1_InHolder}  #!"),
                                       "scene.assemblages.Wrong_1.connection", "already used by assemblage"),
    "established-not-boolean": (_sub("established: true}", "established: yes please}  #!"),
                                "scene.assemblages.BlockOnHolder_1.established", "expected true or false"),
}


@pytest.mark.parametrize("case", sorted(ERRORS))
def test_error_names_file_line_and_field(case, product_file):
    text, field, fragment = ERRORS[case]
    marked = [i + 1 for i, line in enumerate(text.splitlines()) if "#!" in line]
    assert len(marked) == 1, "test data: mark exactly one line with #!"
    path = product_file(text, f"{case}.yaml")
    with pytest.raises(LoadError) as ei:
        compile_model(path)
    e = ei.value
    msg = str(e)
    assert e.file == str(path)
    assert e.line == marked[0], msg
    assert msg.startswith(f"{path}:{marked[0]}: {field}"), msg
    assert fragment in msg, msg


def test_malformed_yaml_names_the_line(product_file):
    path = product_file(MINI.replace("  prefix: mini", "  prefix: [mini"))
    with pytest.raises(LoadError) as ei:
        compile_model(path)
    assert ei.value.file == str(path) and ei.value.line is not None
    assert "malformed YAML" in str(ei.value)


def test_missing_and_empty_files(tmp_path, product_file):
    with pytest.raises(LoadError, match="no such file"):
        compile_model(tmp_path / "nope.yaml")
    with pytest.raises(LoadError, match="empty product file"):
        compile_model(product_file(""))
    with pytest.raises(LoadError, match="expected a mapping"):
        compile_model(product_file("- 1\n- 2\n"))


def test_load_error_is_a_value_error(product_file):
    with pytest.raises(ValueError):
        compile_model(product_file(MINI + "bogus: 1\n"))


# ------------------------------------------------------------------------------ more of the format
def _kb_of(path):
    kb = KnowledgeBase.from_files([path], catalog=ontology_catalog())
    assert kb.reports[-1].warnings == [] and kb.tbox.problems == []
    return kb


def _restrictions(kb, cls: str, prop: str):
    return [r for r in kb.tbox.restrictions(Named(kb.iri(MINI_NS + cls)))
            if getattr(r, "prop", None) == kb.iri(OA + prop)]


def test_blocks_become_blocks_affordance_restrictions(product_file, tmp_path):
    text = _sub("    consumes: [BlockHoleLeftF, PegM]\n",
                "    consumes: [BlockHoleLeftF, PegM]\n    blocks: [BlockGrasp]\n")
    out = compile_model_file(product_file(text), tmp_path / "b.ttl")
    kb = _kb_of(out)
    assert _restrictions(kb, "LeftPegInBlock", "blocksAffordance") == [
        Card(kb.iri(OA + "blocksAffordance"), 1, 1, Named(kb.iri(MINI_NS + "BlockGrasp")))]


@pytest.mark.parametrize("blocks,fragment", [("[PegM]", "is consumed, which already blocks it"),
                                             ("[HolderSlotF]", "is not offered by a part of this connection")])
def test_bad_blocks(blocks, fragment, product_file):
    text = _sub("    consumes: [BlockHoleLeftF, PegM]\n",
                f"    consumes: [BlockHoleLeftF, PegM]\n    blocks: {blocks}  #!\n")
    with pytest.raises(LoadError, match=fragment) as ei:
        compile_model(product_file(text))
    assert ei.value.line == text.splitlines().index(f"    blocks: {blocks}  #!") + 1
    assert "connections.LeftPegInBlock.blocks[0]" in str(ei.value)


SHARED = """\
product: {name: Shared, namespace: "http://example.org/shared#", prefix: sh}
affordance_types:
  Thread: {type: ScrewAffordanceM}
  Hole: {type: ScrewAffordanceF}
  LeftHole: {parent: Hole}
  RightHole: {parent: Hole}
parts:
  Bolt:
    affordances: [{name: Thread}, {name: BoltGrasp, grasp: {kind: PinchGrasp, force: 3, opening: 0.01}}]
  Screw:
    affordances: [{name: Thread}, {name: ScrewGrasp, grasp: {kind: PinchGrasp, force: 3, opening: 0.01}}]
  Plate:
    graspable: false
    affordances: [{name: LeftHole}, {name: RightHole}, {name: Pin, type: SlideInAffordanceM, count: 2}]
  Cap:
    affordances:
      - {name: CapHoleF, type: SlideInAffordanceF, count: 2}
      - {name: CapGrasp, grasp: {kind: SphericalGrasp, force: 3, opening: 0.04}}
connections:
  BoltInLeftHole: {kind: screw, consumes: [Thread, LeftHole], transform: {reference: Plate}}
  BoltInRightHole: {kind: screw, consumes: [Thread, RightHole], transform: {reference: Plate}}
  CapOnPins: {kind: snap, consumes: [{type: Pin, count: 2}, {type: CapHoleF, count: 2}], transform: {reference: Cap}}
assemblages:
  LeftFixed: {connection: BoltInLeftHole, parts: [Bolt, Plate]}
  BothFixed: {connection: BoltInRightHole, parts: [Screw, Plate], requires: [LeftFixed]}
  Capped: {connection: CapOnPins, requires: [BothFixed]}
target: Capped
"""


def test_shared_and_general_affordance_types(product_file, tmp_path):
    out = compile_model_file(product_file(SHARED, "shared.yaml"), tmp_path / "shared.ttl")
    kb = _kb_of(out)
    tb = kb.tbox
    sh = lambda n: Named(kb.iri("http://example.org/shared#" + n))
    # a shared affordance type is an affordance of each part type offering it
    assert tb.is_subclass(sh("Thread"), sh("BoltAffordance")) and tb.is_subclass(sh("Thread"), sh("ScrewAffordance"))
    # a general affordance type: the specific ones inherit its kind
    assert tb.is_subclass(sh("LeftHole"), Named(kb.iri(OA + "FemaleScrewingAffordance")))
    # counts: consumes exactly 2, and two pins of one part give one part
    rs = [r for r in tb.restrictions(sh("CapOnPins")) if getattr(r, "prop", None) == kb.iri(OA + "consumesAffordance")]
    assert sorted(r.min for r in rs) == [2, 2]
    parts = [r for r in tb.restrictions(sh("Capped")) if type(r) is Card and r.prop == kb.iri(OA + "hasAtomicPart")]
    assert sorted((kb.name(r.filler.id), r.min) for r in parts) == [("Cap", 1), ("Plate", 1)]


def test_shared_affordance_needs_an_explicit_parts_list(product_file):
    text = SHARED.replace("  LeftFixed: {connection: BoltInLeftHole, parts: [Bolt, Plate]}",
                          "  LeftFixed: {connection: BoltInLeftHole}  #!")
    with pytest.raises(LoadError, match="several part types offer 'Thread'") as ei:
        compile_model(product_file(text))
    assert ei.value.line == 24 and "assemblages.LeftFixed" in str(ei.value)


def test_unknown_offered_affordance(product_file):
    text = SHARED.replace("affordances: [{name: Thread}, {name: BoltGrasp",
                          "affordances: [{name: Thred}, {name: BoltGrasp")
    with pytest.raises(LoadError, match="unknown affordance type 'Thred'; did you mean 'Thread'") as ei:
        compile_model(product_file(text))
    assert ei.value.line == 9 and "parts.Bolt.affordances[0].name" in str(ei.value)
