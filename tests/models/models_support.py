"""Constants and the small example product shared by the tests of tests/models."""

from __future__ import annotations

import textwrap

from owlassembly.kb import KnowledgeBase
from owlassembly.models import AGENDA_NS, ASSEMBLY_NS, ontology_catalog, product_path

OA = ASSEMBLY_NS
OAG = AGENDA_NS
PLANE = "http://owlassembly.org/products/plane#"
CAR = "http://owlassembly.org/products/car#"

#: A small valid product used by the compiler tests: a block on a holder that takes two pegs
#: (the pegs are a general class with two variants), the second peg after the first.
MINI = textwrap.dedent("""\
    product:
      name: Mini
      namespace: http://example.org/mini#
      prefix: mini
    parts:
      Block:
        colour: 0.5 0.5 0.5 1
        affordances:
          - {name: BlockHoleLeftF, type: SlideInAffordanceF}
          - {name: BlockHoleRightF, type: SlideInAffordanceF}
          - {name: BlockHolderM, type: SlideInAffordanceM}
          - {name: BlockGrasp, grasp: {kind: [CylindricalGrasp, TopGrasp], force: 10, opening: 0.05}}
      Peg:
        abstract: true
        affordances:
          - {name: PegM, type: SlideInAffordanceM}
          - {name: PegGrasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.02}}
      RedPeg: {parent: Peg}
      BluePeg: {parent: Peg}
      Holder:
        parent: FixedPart
        affordances:
          - {name: HolderSlotF, type: SlideInAffordanceF}
    connections:
      LeftPegInBlock:
        kind: slide
        consumes: [BlockHoleLeftF, PegM]
        transform: {reference: Block, translation: -0.02 0 0}
      RightPegInBlock:
        kind: slide
        consumes: [BlockHoleRightF, PegM]
        transform: {reference: Block, translation: 0.02 0 0}
      BlockInHolder:
        kind: slide
        holder: true
        consumes: [BlockHolderM, HolderSlotF]
        transform: {reference: Holder}
    assemblages:
      BlockWithLeftPeg:
        connection: LeftPegInBlock
      BlockWithPegs:
        connection: RightPegInBlock
        requires: [BlockWithLeftPeg]
      BlockOnHolder:
        connection: BlockInHolder
    target: BlockWithPegs
    scene:
      parts:
        Holder_1: {type: Holder, pose: 0.5 0 0}
        Block_1: {type: Block, pose: {translation: 0 0 0.02, relative_to: Holder_1}}
        Peg_1: {type: RedPeg, pose: 0.3 0.1 0}
        Peg_2: {type: BluePeg, pose: 0.3 0.2 0}
      connections:
        Block_1_InHolder: {type: BlockInHolder, parts: [Block_1, Holder_1]}
      assemblages:
        BlockOnHolder_1: {type: BlockOnHolder, connection: Block_1_InHolder, established: true}
    """)


def load_default_strategy(kb, iri: str = AGENDA_NS + "DefaultAssemblyStrategy"):
    """The bundled default strategy (now part of the library)."""
    from owlassembly.agenda import load_owlassembly_strategy
    return load_owlassembly_strategy(kb, iri)


def plan(kb, goal_class: str, max_steps: int = 1000):
    """Instantiate goal_class (a full IRI) and plan with the default strategy until the agenda is empty.
    Returns (planner, goal individual)."""
    from owlassembly.agenda import Planner

    planner = Planner(kb, load_default_strategy(kb))
    goal = kb.terms.iri(goal_class + "_goal")
    kb.store.add(goal, kb.RDF_TYPE, kb.iri(goal_class))
    kb.store.add(goal, kb.RDF_TYPE, kb.terms.iri("http://www.w3.org/2002/07/owl#NamedIndividual"))
    planner.start(goal)
    planner.run(max_steps)
    return planner, goal


def load_product(name: str, *extra: str) -> KnowledgeBase:
    kb = KnowledgeBase.from_files([product_path(name), *extra], catalog=ontology_catalog())
    for pfx, ns in (("oa", OA), ("oag", OAG), ("plane", PLANE), ("car", CAR)):
        kb.prefixes[pfx] = ns
    return kb
