# A small gearbox: a gear is pushed onto a shaft, the shaft goes into the bearing of the housing,
# the cover slides onto the housing and is fixed by two identical screws. The housing stands in a
# holder. Plan it with: owlassembly plan docs/examples/gearbox.yaml
product: {name: Gearbox, namespace: "http://example.org/products/gearbox#", prefix: gb}
parts:
  Housing:
    affordances:
      - {name: HousingBearingF, type: SlideInAffordanceF}
      - {name: HousingRimM, type: SlideInAffordanceM}
      - {name: HousingFootM, type: SlideInAffordanceM}
      - {name: HousingGrasp, grasp: {kind: [PowerGrasp, SideGrasp], force: 30, opening: 0.09}}
  Shaft:
    affordances:
      - {name: ShaftEndM, type: SlideInAffordanceM}
      - {name: ShaftSeatM, type: SlideInAffordanceM}
      - {name: ShaftGrasp, grasp: {kind: [CylindricalGrasp, TopGrasp], force: 10, opening: 0.015}}
  Gear:
    affordances:
      - {name: GearBoreF, type: SlideInAffordanceF}
      - {name: GearGrasp, grasp: {kind: [PinchGrasp, TopGrasp], force: 8, opening: 0.05}}
  Cover:
    affordances:
      - {name: CoverRimF, type: SlideInAffordanceF}
      - {name: CoverThreadF, type: ScrewAffordanceF, count: 2}
      - {name: CoverGrasp, grasp: {kind: [PinchGrasp, TopGrasp], force: 12, opening: 0.1}}
  Screw:
    affordances:
      - {name: ScrewThreadM, type: ScrewAffordanceM}
      - {name: ScrewGrasp, grasp: {kind: [PinchGrasp, TopGrasp], force: 4, opening: 0.008}}
  HousingHolder:
    parent: FixedPart
    affordances:
      - {name: HolderSlotF, type: SlideInAffordanceF}
connections:
  GearOnShaft: {kind: slide, consumes: [ShaftSeatM, GearBoreF], transform: {reference: Shaft, translation: 0 0 0.04}}
  ShaftInBearing: {kind: slide, consumes: [ShaftEndM, HousingBearingF], transform: {reference: Housing}}
  CoverOnRim: {kind: slide, consumes: [HousingRimM, CoverRimF], transform: {reference: Housing, translation: 0 0 0.08}}
  ScrewInCover: {kind: screw, consumes: [ScrewThreadM, CoverThreadF], transform: {reference: Cover}}
  HousingInHolder:
    kind: slide
    holder: true
    consumes: [HousingFootM, HolderSlotF]
    transform: {reference: HousingHolder, translation: 0 0 0.03}
assemblages:
  ShaftWithGear: {connection: GearOnShaft}
  ShaftInHousing: {connection: ShaftInBearing, requires: [ShaftWithGear]}
  CoverOnHousing: {connection: CoverOnRim, requires: [ShaftInHousing]}
  CoverWithOneScrew: {connection: ScrewInCover, requires: [CoverOnHousing]}
  Gearbox: {connection: ScrewInCover, requires: [CoverWithOneScrew]}
  HousingOnHolder: {connection: HousingInHolder}
target: Gearbox
scene:
  parts:
    HousingHolder_1: {type: HousingHolder, pose: 0.4 0.0 0.0}
    Housing_1: {type: Housing, pose: {translation: 0 0 0.03, relative_to: HousingHolder_1}}
    Shaft_1: {type: Shaft, pose: 0.2 0.2 0.01}
    Gear_1: {type: Gear, pose: 0.25 0.25 0.005}
    Cover_1: {type: Cover, pose: 0.3 -0.2 0.01}
    Screw: {type: Screw, count: 2, pose: 0.5 0.2 0.003}
  connections:
    Housing_1_InHolder: {type: HousingInHolder, parts: [Housing_1, HousingHolder_1]}
  assemblages:
    HousingOnHolder_1: {type: HousingOnHolder, connection: Housing_1_InHolder, established: true}
