# A desk written from docs/authoring.md alone (issue 14 audit): a top with four identical legs, each
# pegged into a hole and fixed with a screw through the leg into the top.
product: {name: Desk, namespace: "http://example.com/desk#", prefix: desk}
parts:
  Top:
    affordances:
      - {name: HoleF, type: SlideInAffordanceF, count: 4}
      - {name: NutF, type: ScrewAffordanceF, count: 4}
      - {name: TopGrip, grasp: {kind: [PowerGrasp, TopGrasp], force: 30, opening: 0.08}}
  Leg:
    affordances:
      - {name: PegM, type: SlideInAffordanceM}
      - {name: CrossHoleF, type: ScrewAffordanceF}
      - {name: LegGrip, grasp: {kind: CylindricalGrasp, force: 15, opening: 0.05}}
  Screw:
    affordances:
      - {name: ScrewM, type: ScrewAffordanceM}
      - {name: ScrewGrip, grasp: {kind: PinchGrasp, force: 4, opening: 0.01}}
connections:
  PegInHole: {kind: slide, consumes: [PegM, HoleF], transform: {reference: Top}}
  LegScrewed: {kind: screw, consumes: [ScrewM, CrossHoleF, NutF], transform: {reference: Top}}
assemblages:
  LegOn: {connection: PegInHole}
  LegSecured: {connection: LegScrewed, requires: [LegOn]}
  Desk: {repeat: LegSecured, count: 4}
target: Desk
scene:
  parts:
    Top_1: {type: Top, pose: 0.5 0 0}
    Leg: {type: Leg, count: 4, pose: 0.2 0.3 0}
    Screw: {type: Screw, count: 4}
