# A small gearbox: a gear is pushed onto a shaft, the shaft goes into the bearing of the housing,
# the cover slides onto the housing and is fixed by two identical screws, each screwed into one of
# the cover's two threaded holes. The housing stands in a holder.

product:
  name: Gearbox
  label: gearbox
  comment: A housing, a shaft with a gear and a cover fixed by two screws.
  namespace: http://example.org/products/gearbox#
  prefix: gearbox
  version: "1.0"

parts:
  Housing:
    colour: 0.3 0.3 0.35 1.0
    affordances:
      - {name: HousingBearingF, type: SlideInAffordanceF, comment: The bearing that takes the shaft.}
      - {name: HousingCoverM, type: SlideInAffordanceM, comment: The rim the cover slides onto.}
      - {name: HousingHolderM, type: SlideInAffordanceM}
      - name: HousingGrasp
        grasp: {kind: [PowerGrasp, SideGrasp], force: 30, opening: 0.09, contact: 0.0 0.05 0.02}
  Shaft:
    colour: 0.7 0.7 0.7 1.0
    affordances:
      - {name: ShaftBearingM, type: SlideInAffordanceM}
      - {name: ShaftGearSeatM, type: SlideInAffordanceM, comment: The keyed seat of the gear.}
      - name: ShaftGrasp
        grasp: {kind: [CylindricalGrasp, TopGrasp], force: 10, opening: 0.015}
  Gear:
    colour: 0.8 0.6 0.1 1.0
    affordances:
      - {name: GearBoreF, type: SlideInAffordanceF}
      - name: GearGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 8, opening: 0.05, contact: 0.0 0.0 0.005}
  Cover:
    colour: 0.3 0.3 0.35 1.0
    affordances:
      - {name: CoverHousingF, type: SlideInAffordanceF}
      - {name: CoverThread1, type: ScrewAffordanceF, comment: The left threaded hole.}
      - {name: CoverThread2, type: ScrewAffordanceF, comment: The right threaded hole.}
      - name: CoverGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 12, opening: 0.1, contact: 0.0 0.0 0.01}
  Screw:
    colour: 0.9 0.9 0.9 1.0
    affordances:
      - {name: ScrewThread, type: ScrewAffordanceM}
      - name: ScrewHeadGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 4, opening: 0.008, contact: 0.0 0.0 0.01}
  HousingHolder:
    parent: FixedPart
    affordances:
      - {name: HousingHolderSlotF, type: SlideInAffordanceF}

connections:
  GearOnShaftSeat:
    kind: slide
    consumes: [ShaftGearSeatM, GearBoreF]
    transform: {reference: Shaft, translation: 0.0 0.0 0.04}
  ShaftInBearing:
    kind: slide
    consumes: [ShaftBearingM, HousingBearingF]
    transform: {reference: Housing, translation: 0.0 0.0 0.02}
  CoverOnRim:
    kind: slide
    consumes: [HousingCoverM, CoverHousingF]
    transform: {reference: Housing, translation: 0.0 0.0 0.08}
  Screw1InCover:
    kind: screw
    consumes: [ScrewThread, CoverThread1]
    transform: {reference: Cover, translation: -0.04 0.0 0.005}
  Screw2InCover:
    kind: screw
    consumes: [ScrewThread, CoverThread2]
    transform: {reference: Cover, translation: 0.04 0.0 0.005}
  HousingInHolder:
    kind: slide
    holder: true
    consumes: [HousingHolderM, HousingHolderSlotF]
    transform: {reference: HousingHolder, translation: 0.0 0.0 0.03}

assemblages:
  GearOnShaft:
    connection: GearOnShaftSeat
  ShaftInHousing:
    connection: ShaftInBearing
    requires: [GearOnShaft]
  CoverOnHousing:
    connection: CoverOnRim
    requires: [ShaftInHousing]
  CoverWithOneScrew:
    connection: Screw1InCover
    requires: [CoverOnHousing]
  Gearbox:
    connection: Screw2InCover
    requires: [CoverWithOneScrew]
    comment: The closed gearbox, its cover fixed by both screws.
  HousingOnHolder:
    connection: HousingInHolder

target: Gearbox

scene:
  parts:
    HousingHolder_1: {type: HousingHolder, pose: 0.4 0.0 0.0}
    Housing_1: {type: Housing, pose: {translation: 0.0 0.0 0.03, relative_to: HousingHolder_1}}
    Shaft_1: {type: Shaft, pose: {translation: 0.2 0.2 0.01, quaternion: 0.0 0.7071068 0.0 0.7071068}}
    Gear_1: {type: Gear, pose: 0.25 0.25 0.005}
    Cover_1: {type: Cover, pose: 0.3 -0.2 0.01}
    Screw_1: {type: Screw, pose: 0.5 0.2 0.003}
    Screw_2: {type: Screw, pose: 0.52 0.2 0.003}
  connections:
    Housing_1_OnHolder: {type: HousingInHolder, parts: [Housing_1, HousingHolder_1]}
  assemblages:
    HousingOnHolder_1: {type: HousingOnHolder, connection: Housing_1_OnHolder, established: true}
