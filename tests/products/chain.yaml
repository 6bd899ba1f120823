# A deep chain: six blocks Block0 ... Block5, each stacked on the one before. Every assemblage
# requires the previous one, so the stack is built bottom-up; Block0 sits on a base plate.

product:
  name: Chain
  label: block chain
  namespace: http://example.org/products/chain#
  prefix: chain

parts:
  Block0:
    affordances:
      - {name: Block0TopF, type: SlideInAffordanceF}
      - {name: Block0PlateM, type: SlideInAffordanceM}
      - {name: Block0Grasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.04}}
  Block1:
    affordances:
      - {name: Block1BottomM, type: SlideInAffordanceM}
      - {name: Block1TopF, type: SlideInAffordanceF}
      - {name: Block1Grasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.04}}
  Block2:
    affordances:
      - {name: Block2BottomM, type: SlideInAffordanceM}
      - {name: Block2TopF, type: SlideInAffordanceF}
      - {name: Block2Grasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.04}}
  Block3:
    affordances:
      - {name: Block3BottomM, type: SlideInAffordanceM}
      - {name: Block3TopF, type: SlideInAffordanceF}
      - {name: Block3Grasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.04}}
  Block4:
    affordances:
      - {name: Block4BottomM, type: SlideInAffordanceM}
      - {name: Block4TopF, type: SlideInAffordanceF}
      - {name: Block4Grasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.04}}
  Block5:
    affordances:
      - {name: Block5BottomM, type: SlideInAffordanceM}
      - {name: Block5Grasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.04}}
  BasePlate:
    parent: FixedPart
    affordances:
      - {name: BasePlateSlotF, type: SlideInAffordanceF}

connections:
  Block1OnBlock0:
    kind: slide
    consumes: [Block1BottomM, Block0TopF]
    transform: {reference: Block0, translation: 0 0 0.05}
  Block2OnBlock1:
    kind: slide
    consumes: [Block2BottomM, Block1TopF]
    transform: {reference: Block1, translation: 0 0 0.05}
  Block3OnBlock2:
    kind: slide
    consumes: [Block3BottomM, Block2TopF]
    transform: {reference: Block2, translation: 0 0 0.05}
  Block4OnBlock3:
    kind: slide
    consumes: [Block4BottomM, Block3TopF]
    transform: {reference: Block3, translation: 0 0 0.05}
  Block5OnBlock4:
    kind: slide
    consumes: [Block5BottomM, Block4TopF]
    transform: {reference: Block4, translation: 0 0 0.05}
  Block0OnPlate:
    kind: slide
    holder: true
    consumes: [Block0PlateM, BasePlateSlotF]
    transform: {reference: BasePlate, translation: 0 0 0.01}

assemblages:
  Stack1:
    connection: Block1OnBlock0
  Stack2:
    connection: Block2OnBlock1
    requires: [Stack1]
  Stack3:
    connection: Block3OnBlock2
    requires: [Stack2]
  Stack4:
    connection: Block4OnBlock3
    requires: [Stack3]
  Stack5:
    connection: Block5OnBlock4
    requires: [Stack4]
    comment: All six blocks stacked.
  Block0OnBasePlate:
    connection: Block0OnPlate

target: Stack5

scene:
  parts:
    BasePlate_1: {type: BasePlate, pose: 0.5 0 0}
    Block0_1: {type: Block0, pose: {translation: 0 0 0.01, relative_to: BasePlate_1}}
    Block1_1: {type: Block1, pose: 0.2 0.1 0}
    Block2_1: {type: Block2, pose: 0.2 0.2 0}
    Block3_1: {type: Block3, pose: 0.2 0.3 0}
    Block4_1: {type: Block4, pose: 0.3 0.1 0}
    Block5_1: {type: Block5, pose: 0.3 0.2 0}
  connections:
    Block0_1_OnPlate: {type: Block0OnPlate, parts: [Block0_1, BasePlate_1]}
  assemblages:
    Block0OnBasePlate_1: {type: Block0OnBasePlate, connection: Block0_1_OnPlate, established: true}
