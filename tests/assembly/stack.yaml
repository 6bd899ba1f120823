product:
  name: Stack
  namespace: http://example.org/stack#
  prefix: stack
parts:
  Block:
    affordances:
      - {name: BlockTopF, type: SlideInAffordanceF}
      - {name: BlockBottomM, type: SlideInAffordanceM}
      - {name: BlockGrasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.04}}
connections:
  BlockOnBlock:
    kind: slide
    consumes: [BlockTopF, BlockBottomM]
    transform: {reference: Block, translation: 0 0 0.05}
assemblages:
  TwoBlocks:
    connection: BlockOnBlock
    parts: [{type: Block, count: 2}]
target: TwoBlocks
scene:
  parts:
    Block_1: {type: Block, pose: 0 0 0}
    Block_2: {type: Block, pose: 0.2 0 0}
