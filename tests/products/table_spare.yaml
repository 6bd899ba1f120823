# The table of table.yaml, with spare parts and decoys in the scene: two spare bolts and a spare
# leg lie on the bench, next to a knob, a wood screw and a shelf board that belong to something else.
#
# A table: a tabletop with four identical legs. Each leg slides into its own socket of the
# tabletop and is then fixed by its own bolt, which goes through the leg into a threaded hole of
# the tabletop (a screw connection over three parts). The tabletop lies upside down on a holder;
# the bolts wait in a bolt holder (their threads are in its slots, so a bolt is taken out first).

product:
  name: TableSpare
  label: table
  comment: A tabletop with four legs, each slid into a socket and fixed with a bolt; spare parts and decoys in the scene.
  namespace: http://example.org/products/table_spare#
  prefix: table_spare
  version: "1.0"

parts:
  TablePart:
    abstract: true
    comment: A part of the table.

  Tabletop:
    parent: TablePart
    colour: 0.6 0.4 0.2 1.0
    affordances:
      - {name: TabletopSocket1F, type: SlideInAffordanceF, comment: The socket of the first leg.}
      - {name: TabletopSocket2F, type: SlideInAffordanceF}
      - {name: TabletopSocket3F, type: SlideInAffordanceF}
      - {name: TabletopSocket4F, type: SlideInAffordanceF}
      - {name: TabletopThread1, type: ScrewAffordanceF, comment: The threaded hole next to the first socket.}
      - {name: TabletopThread2, type: ScrewAffordanceF}
      - {name: TabletopThread3, type: ScrewAffordanceF}
      - {name: TabletopThread4, type: ScrewAffordanceF}
      - {name: TabletopHolderM, type: SlideInAffordanceM, comment: The edge that sits in the tabletop holder.}
      - name: TabletopEdgeGrasp
        grasp: {kind: [PowerGrasp, SideGrasp], force: 40, opening: 0.05, contact: 0.4 0.0 0.0}

  Leg:
    parent: TablePart
    colour: 0.6 0.4 0.2 1.0
    affordances:
      - {name: LegTopM, type: SlideInAffordanceM, comment: The top end of the leg that slides into a socket.}
      - {name: LegBoltHoleF, type: ScrewAffordanceF, comment: The hole across the top of the leg the bolt goes through.}
      - name: LegGrasp
        grasp: {kind: [CylindricalGrasp, SideGrasp], force: 20, opening: 0.06, contact: 0.0 0.0 0.3}

  Bolt:
    parent: TablePart
    colour: 0.8 0.8 0.8 1.0
    affordances:
      - name: BoltThread
        type: [ScrewAffordanceM, SlideInAffordanceM]
        comment: The thread; it also slides into a slot of the bolt holder.
      - name: BoltHeadGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 5, opening: 0.015, contact: 0.0 0.0 0.04}

  # ------------------------------------------------------------------ decoys (other products)
  Knob:
    comment: A drawer knob; nothing of the table takes it.
    affordances:
      - {name: KnobScrewM, type: ScrewAffordanceM}
      - name: KnobGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 4, opening: 0.03}
  WoodScrew:
    comment: A wood screw; its thread is not a bolt thread.
    affordances:
      - {name: WoodScrewThread, type: ScrewAffordanceM}
      - name: WoodScrewHeadGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 4, opening: 0.01}
  Shelf:
    comment: A shelf board with a socket of its own.
    affordances:
      - {name: ShelfPinHoleF, type: SlideInAffordanceF, count: 2}
      - {name: ShelfThreadF, type: ScrewAffordanceF}
      - name: ShelfEdgeGrasp
        grasp: {kind: [PowerGrasp, SideGrasp], force: 20, opening: 0.03}

  TabletopHolder:
    parent: FixedPart
    comment: A fixture that holds the tabletop upside down.
    affordances:
      - {name: TabletopHolderSlotF, type: SlideInAffordanceF}

  BoltHolder:
    parent: FixedPart
    comment: A tray with four slots for bolts.
    affordances:
      - {name: BoltHolderSlotF, type: SlideInAffordanceF, count: 4}

connections:
  Leg1InSocket:
    kind: slide
    consumes: [LegTopM, TabletopSocket1F]
    transform: {reference: Tabletop, translation: 0.5 0.3 0.0}
  Leg2InSocket:
    kind: slide
    consumes: [LegTopM, TabletopSocket2F]
    transform: {reference: Tabletop, translation: -0.5 0.3 0.0}
  Leg3InSocket:
    kind: slide
    consumes: [LegTopM, TabletopSocket3F]
    transform: {reference: Tabletop, translation: -0.5 -0.3 0.0}
  Leg4InSocket:
    kind: slide
    consumes: [LegTopM, TabletopSocket4F]
    transform: {reference: Tabletop, translation: 0.5 -0.3 0.0}
  Leg1Bolted:
    kind: screw
    consumes: [BoltThread, LegBoltHoleF, TabletopThread1]
    transform: {reference: Tabletop, translation: 0.5 0.34 0.02, quaternion: 0.7071068 0.0 0.0 0.7071068}
  Leg2Bolted:
    kind: screw
    consumes: [BoltThread, LegBoltHoleF, TabletopThread2]
    transform: {reference: Tabletop, translation: -0.5 0.34 0.02, quaternion: 0.7071068 0.0 0.0 0.7071068}
  Leg3Bolted:
    kind: screw
    consumes: [BoltThread, LegBoltHoleF, TabletopThread3]
    transform: {reference: Tabletop, translation: -0.5 -0.34 0.02, quaternion: -0.7071068 0.0 0.0 0.7071068}
  Leg4Bolted:
    kind: screw
    consumes: [BoltThread, LegBoltHoleF, TabletopThread4]
    transform: {reference: Tabletop, translation: 0.5 -0.34 0.02, quaternion: -0.7071068 0.0 0.0 0.7071068}
  TabletopInHolder:
    kind: slide
    holder: true
    consumes: [TabletopHolderM, TabletopHolderSlotF]
    transform: {reference: TabletopHolder, translation: 0.0 0.0 0.05}
  BoltInHolderSlot1:
    kind: slide
    holder: true
    consumes: [BoltThread, BoltHolderSlotF]
    transform: {reference: BoltHolder, translation: -0.03 0.0 0.02}
  BoltInHolderSlot2:
    kind: slide
    holder: true
    consumes: [BoltThread, BoltHolderSlotF]
    transform: {reference: BoltHolder, translation: -0.01 0.0 0.02}
  BoltInHolderSlot3:
    kind: slide
    holder: true
    consumes: [BoltThread, BoltHolderSlotF]
    transform: {reference: BoltHolder, translation: 0.01 0.0 0.02}
  BoltInHolderSlot4:
    kind: slide
    holder: true
    consumes: [BoltThread, BoltHolderSlotF]
    transform: {reference: BoltHolder, translation: 0.03 0.0 0.02}

assemblages:
  TabletopWithLeg1:
    connection: Leg1InSocket
  TabletopWithLeg2:
    connection: Leg2InSocket
  TabletopWithLeg3:
    connection: Leg3InSocket
  TabletopWithLeg4:
    connection: Leg4InSocket
  TabletopWithLeg1Fixed:
    connection: Leg1Bolted
    requires: [TabletopWithLeg1]
  TabletopWithLeg2Fixed:
    connection: Leg2Bolted
    requires: [TabletopWithLeg2]
  TabletopWithLeg3Fixed:
    connection: Leg3Bolted
    requires: [TabletopWithLeg3]
  Table:
    connection: Leg4Bolted
    requires: [TabletopWithLeg4, TabletopWithLeg1Fixed, TabletopWithLeg2Fixed, TabletopWithLeg3Fixed]
    comment: The finished table; its last step bolts the fourth leg, after the other three are fixed.
  TabletopOnHolder:
    connection: TabletopInHolder
    comment: The tabletop held by its fixture (not part of the product).

target: Table

scene:
  parts:
    TabletopHolder_1: {type: TabletopHolder, pose: 0.0 0.0 0.0}
    BoltHolder_1: {type: BoltHolder, pose: 0.8 0.5 0.0}
    Tabletop_1: {type: Tabletop, pose: {translation: 0.0 0.0 0.05, quaternion: 1.0 0.0 0.0 0.0, relative_to: TabletopHolder_1}}
    Leg_1: {type: Leg, pose: {translation: 1.0 -0.4 0.03, quaternion: 0.0 0.7071068 0.0 0.7071068}}
    Leg_2: {type: Leg, pose: {translation: 1.0 -0.3 0.03, quaternion: 0.0 0.7071068 0.0 0.7071068}}
    Leg_3: {type: Leg, pose: {translation: 1.0 -0.2 0.03, quaternion: 0.0 0.7071068 0.0 0.7071068}}
    Leg_4: {type: Leg, pose: {translation: 1.0 -0.1 0.03, quaternion: 0.0 0.7071068 0.0 0.7071068}}
    Bolt_1: {type: Bolt, pose: {translation: -0.03 0.0 0.02, relative_to: BoltHolder_1}}
    Bolt_2: {type: Bolt, pose: {translation: -0.01 0.0 0.02, relative_to: BoltHolder_1}}
    Bolt_3: {type: Bolt, pose: {translation: 0.01 0.0 0.02, relative_to: BoltHolder_1}}
    Bolt_4: {type: Bolt, pose: {translation: 0.03 0.0 0.02, relative_to: BoltHolder_1}}
    # spares
    Leg_5: {type: Leg, pose: {translation: 1.0 0.0 0.03, quaternion: 0.0 0.7071068 0.0 0.7071068}}
    Bolt_5: {type: Bolt, pose: 0.7 0.6 0.005}
    Bolt_6: {type: Bolt, pose: 0.72 0.6 0.005}
    # decoys
    Knob_1: {type: Knob, pose: 0.6 -0.6 0.01}
    Knob_2: {type: Knob, pose: 0.62 -0.6 0.01}
    WoodScrew_1: {type: WoodScrew, pose: 0.65 0.6 0.005}
    WoodScrew_2: {type: WoodScrew, pose: 0.67 0.6 0.005}
    Shelf_1: {type: Shelf, pose: -0.8 0.0 0.01}
  connections:
    Tabletop_1_OnHolder: {type: TabletopInHolder, parts: [Tabletop_1, TabletopHolder_1]}
    Bolt_1_InHolder: {type: BoltInHolderSlot1, parts: [Bolt_1, BoltHolder_1]}
    Bolt_2_InHolder: {type: BoltInHolderSlot2, parts: [Bolt_2, BoltHolder_1]}
    Bolt_3_InHolder: {type: BoltInHolderSlot3, parts: [Bolt_3, BoltHolder_1]}
    Bolt_4_InHolder: {type: BoltInHolderSlot4, parts: [Bolt_4, BoltHolder_1]}
  assemblages:
    TabletopOnHolder_1: {type: TabletopOnHolder, connection: Tabletop_1_OnHolder, established: true}
