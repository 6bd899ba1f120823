# The table of table.yaml with a pose for everything: each leg has its own socket position on the
# tabletop (one transform per copy), and the bolts wait in a tray (counted scene connections).
# Plan it with: owlassembly plan docs/examples/table_tray.yaml
product: {name: Table, namespace: "http://example.org/products/table_tray#", prefix: tray}
parts:
  Tabletop:
    affordances:
      - {name: TabletopSocketF, type: SlideInAffordanceF, count: 4}
      - {name: TabletopThreadF, type: ScrewAffordanceF, count: 4}
      - {name: TabletopGrasp, grasp: {kind: [PowerGrasp, SideGrasp], force: 40, opening: 0.05}}
  Leg:
    affordances:
      - {name: LegTopM, type: SlideInAffordanceM}
      - {name: LegBoltHoleF, type: ScrewAffordanceF}
      - {name: LegGrasp, grasp: {kind: [CylindricalGrasp, SideGrasp], force: 20, opening: 0.06}}
  Bolt:
    affordances:
      - {name: BoltThreadM, type: [ScrewAffordanceM, SlideInAffordanceM]}
      - {name: BoltGrasp, grasp: {kind: [PinchGrasp, TopGrasp], force: 5, opening: 0.015}}
  BoltTray:
    parent: FixedPart
    affordances:
      - {name: TraySlotF, type: SlideInAffordanceF, count: 4}
connections:
  LegInSocket:
    kind: slide
    consumes: [LegTopM, TabletopSocketF]
    transforms:                      # one per copy: LegInserted1 uses LegInSocket1, ...
      - {reference: Tabletop, translation: 0.5 0.3 0.0}
      - {reference: Tabletop, translation: -0.5 0.3 0.0}
      - {reference: Tabletop, translation: -0.5 -0.3 0.0}
      - {reference: Tabletop, translation: 0.5 -0.3 0.0}
  LegBolted:
    kind: screw
    consumes: [BoltThreadM, LegBoltHoleF, TabletopThreadF]
    transform: {reference: Leg, translation: 0.0 0.0 0.05}
  BoltInTray:
    kind: slide
    holder: true
    consumes: [BoltThreadM, TraySlotF]
    transforms:
      - {reference: BoltTray, translation: -0.03 0.0 0.02}
      - {reference: BoltTray, translation: -0.01 0.0 0.02}
      - {reference: BoltTray, translation: 0.01 0.0 0.02}
      - {reference: BoltTray, translation: 0.03 0.0 0.02}
assemblages:
  LegInserted: {connection: LegInSocket}
  LegFixed: {connection: LegBolted, requires: [LegInserted]}
  Table: {repeat: LegFixed, count: 4}
target: Table
scene:
  parts:
    Tabletop_1: {type: Tabletop, pose: 0.4 0.0 0.0}
    Tray_1: {type: BoltTray, pose: 0.6 0.4 0.0}
    Leg: {type: Leg, count: 4, poses: [0.1 -0.4 0.0, 0.2 -0.4 0.0, 0.3 -0.4 0.0, 0.4 -0.4 0.0]}
    Bolt:
      type: Bolt
      count: 4
      poses:                         # one per copy, in the tray (Bolt_1 in the first slot, ...)
        - {translation: -0.03 0.0 0.02, relative_to: Tray_1}
        - {translation: -0.01 0.0 0.02, relative_to: Tray_1}
        - {translation: 0.01 0.0 0.02, relative_to: Tray_1}
        - {translation: 0.03 0.0 0.02, relative_to: Tray_1}
  connections:
    # Bolt_InTray_i: copy i joins Bolt_i to the tray with BoltInTray copy i
    Bolt_InTray: {type: BoltInTray, parts: [Bolt, Tray_1], count: 4}
