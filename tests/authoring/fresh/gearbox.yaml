# A gearbox written from docs/authoring.md alone (issue 14 audit): gear on shaft, shaft into the
# housing (held by a stand), cover snapped on, two screws.
product: {name: Gearbox, namespace: "http://example.com/gearbox#", prefix: gb}
parts:
  Housing:
    affordances:
      - {name: BearingF, type: SlideInAffordanceF}
      - {name: RimM, type: SnapInAffordanceM}
      - {name: ThreadF, type: ScrewAffordanceF, count: 2}
      - {name: FootM, type: SlideInAffordanceM}
      - {name: HousingGrip, grasp: {kind: [PowerGrasp, SideGrasp], force: 30, opening: 0.1}}
  Shaft:
    affordances:
      - {name: ShaftEndM, type: SlideInAffordanceM}
      - {name: ShaftSplineM, type: SlideInAffordanceM}
      - {name: ShaftGrip, grasp: {kind: CylindricalGrasp, force: 10, opening: 0.02}}
  Gear:
    affordances:
      - {name: GearBoreF, type: SlideInAffordanceF}
      - {name: GearGrip, grasp: {kind: [PinchGrasp, TopGrasp], force: 8, opening: 0.04}}
  Cover:
    affordances:
      - {name: CoverRimF, type: SnapInAffordanceF}
      - {name: CoverHoleF, type: ScrewAffordanceF, count: 2}
      - {name: CoverGrip, grasp: {kind: TopGrasp, force: 10, opening: 0.09}}
  Screw:
    affordances:
      - {name: ScrewM, type: ScrewAffordanceM}
      - {name: ScrewGrip, grasp: {kind: PinchGrasp, force: 3, opening: 0.008}}
  Stand:
    parent: FixedPart
    affordances:
      - {name: StandSlotF, type: SlideInAffordanceF}
connections:
  GearOnShaft: {kind: slide, consumes: [GearBoreF, ShaftSplineM], transform: {reference: Shaft}}
  ShaftInHousing: {kind: slide, consumes: [ShaftEndM, BearingF], transform: {reference: Housing}}
  CoverOnHousing: {kind: snap, consumes: [CoverRimF, RimM], transform: {reference: Housing}}
  CoverScrewed: {kind: screw, consumes: [ScrewM, CoverHoleF, ThreadF], transform: {reference: Housing}}
  HousingOnStand: {kind: slide, holder: true, consumes: [FootM, StandSlotF], transform: {reference: Stand}}
assemblages:
  GearShaft: {connection: GearOnShaft}
  ShaftMounted: {connection: ShaftInHousing, requires: [GearShaft]}
  Covered: {connection: CoverOnHousing, requires: [ShaftMounted]}
  OneScrew: {connection: CoverScrewed, requires: [Covered]}
  Gearbox: {connection: CoverScrewed, requires: [OneScrew]}
  HousingHeld: {connection: HousingOnStand}
target: Gearbox
scene:
  parts:
    Stand_1: {type: Stand}
    Housing_1: {type: Housing, pose: {translation: 0 0 0.05, relative_to: Stand_1}}
    Shaft_1: {type: Shaft}
    Gear_1: {type: Gear}
    Cover_1: {type: Cover}
    Screw: {type: Screw, count: 2}
  connections:
    Housing_1_OnStand: {type: HousingOnStand, parts: [Housing_1, Stand_1]}
  assemblages:
    Housing_1_Held: {type: HousingHeld, connection: Housing_1_OnStand}
