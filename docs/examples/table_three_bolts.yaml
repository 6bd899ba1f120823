# The table of table.yaml with only three bolts: the fourth leg cannot be fixed, so planning ends
# incomplete (exit 3) and names the missing bolt.
product: {name: Table, namespace: "http://example.org/products/table#", prefix: table}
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
      - {name: BoltThreadM, type: ScrewAffordanceM}
      - {name: BoltGrasp, grasp: {kind: [PinchGrasp, TopGrasp], force: 5, opening: 0.015}}
connections:
  LegInSocket:
    kind: slide
    consumes: [LegTopM, TabletopSocketF]
    transform: {reference: Tabletop}
  LegBolted:
    kind: screw
    consumes: [BoltThreadM, LegBoltHoleF, TabletopThreadF]
    transform: {reference: Tabletop}
assemblages:
  LegInserted: {connection: LegInSocket}
  LegFixed: {connection: LegBolted, requires: [LegInserted]}
  Table: {repeat: LegFixed, count: 4}
target: Table
scene:
  parts:
    Tabletop_1: {type: Tabletop}
    Leg: {type: Leg, count: 4}
    Bolt: {type: Bolt, count: 3}
