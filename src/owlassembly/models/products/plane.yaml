# A toy plane after the Battat airplane of the paper's experiments (paper §7; reference report §1.3):
# chassis, bottom wing, under body, upper body, motor grill, propeller, top wing, window, rear wing,
# two front wheels, two rear wheels, five bolts and two nuts, plus holders. Parts are slid together
# first and fixed with bolts and nuts afterwards. The top wing is a general class (TopWing) with two
# variants, StraightWing and BacksweptWing; assemblages require the general class. The target,
# ToyPlane, is the last step, so every part of the plane is in it or in its sub-assemblages (the
# propeller goes on before the upper body, the rear wing is bolted last).
#
# Differences to KnowRob's battat_toys.owl, on purpose: every grasp affordance has a grasp
# specification, every part can be grasped, left/right features are distinct affordance types,
# and every "requires" link shares a part with its sub-assemblage (so it can be satisfied).
#
# Regenerate the Turtle next to this file with
#   python -m owlassembly.authoring src/owlassembly/models/products/plane.yaml -o src/owlassembly/models/products/plane.ttl

product:
  name: ToyPlane
  label: toy plane
  comment: A toy airplane for children, made of 20 plastic parts that are slid together and fixed with bolts and nuts.
  namespace: http://owlassembly.org/products/plane#
  prefix: plane
  version: "1.0"

parts:
  # ------------------------------------------------------------------ grouping classes
  PlanePart:
    abstract: true
    comment: A part of the toy plane.
  PlaneFastener:
    abstract: true
    comment: A bolt or nut that fixes parts of the toy plane.
  PlaneHolder:
    parent: FixedPart
    abstract: true
    comment: A holder on the table that keeps a part in place.

  # ------------------------------------------------------------------ plane parts
  Chassis:
    parent: PlanePart
    colour: 0.8 0.1 0.1 1.0
    cad: package://owlassembly_models/plane/Chassis.stl
    affordances:
      - name: ChassisSlideInBottomWingM
        type: SlideInAffordanceM
        comment: The tongue the bottom wing slides onto; it is also a side grasp, which the bottom wing then blocks.
        grasp: {kind: [PinchGrasp, SideGrasp], force: 12, opening: 0.03, contact: 0.035 0.0 0.0,
                pregrasp: 0.035 0.08 0.0 0.0 0.0 -0.7071068 0.7071068}
      - {name: ChassisSlideInUnderBodyM, type: SlideInAffordanceM}
      - {name: ChassisSlideInWheelMLeft, type: SlideInAffordanceM, comment: The left front axle stub.}
      - {name: ChassisSlideInWheelMRight, type: SlideInAffordanceM, comment: The right front axle stub.}
      - {name: ChassisThreadWheelLeft, type: ScrewAffordanceM, comment: The thread at the end of the left axle stub.}
      - {name: ChassisThreadWheelRight, type: ScrewAffordanceM, comment: The thread at the end of the right axle stub.}
      - {name: ChassisSlideInHolderM, type: SlideInAffordanceM}
      - name: ChassisTopGrasp
        grasp: {kind: [CylindricalGrasp, TopGrasp], force: 15, opening: 0.035, contact: -0.02 0.0 0.01,
                pregrasp: -0.02 0.0 0.1 0.0 0.7071068 0.0 0.7071068}

  BottomWing:
    parent: PlanePart
    colour: 0.1 0.3 0.8 1.0
    cad: package://owlassembly_models/plane/BottomWing.stl
    affordances:
      - {name: BottomWingSlideInChassisF, type: SlideInAffordanceF}
      - {name: BottomWingSlideInUnderBodyM, type: SlideInAffordanceM}
      - {name: BottomWingSlideInHolderF, type: SlideInAffordanceF}
      - name: BottomWingGraspLeft
        grasp: {kind: [PinchGrasp, SideGrasp], force: 10, opening: 0.02, contact: 0.0 0.09 0.0,
                pregrasp: 0.0 0.16 0.0 0.0 0.0 -0.7071068 0.7071068}
      - name: BottomWingGraspRight
        grasp: {kind: [PinchGrasp, SideGrasp], force: 10, opening: 0.02, contact: 0.0 -0.09 0.0,
                pregrasp: 0.0 -0.16 0.0 0.0 0.0 0.7071068 0.7071068}

  UnderBody:
    parent: PlanePart
    colour: 0.95 0.8 0.1 1.0
    cad: package://owlassembly_models/plane/UnderBody.stl
    affordances:
      - {name: UnderBodySlideInChassisF, type: SlideInAffordanceF}
      - {name: UnderBodySlideInBottomWingF, type: SlideInAffordanceF}
      - {name: UnderBodySlideInRearWingF, type: SlideInAffordanceF}
      - {name: UnderBodySlideInMotorGrillF, type: SlideInAffordanceF}
      - {name: UnderBodySlideInUpperBodyM, type: SlideInAffordanceM}
      - name: UnderBodyGrasp
        grasp: {kind: [CylindricalGrasp, TopGrasp], force: 14, opening: 0.05, contact: 0.0 0.0 0.02,
                pregrasp: 0.0 0.0 0.12 0.0 0.7071068 0.0 0.7071068}

  UpperBody:
    parent: PlanePart
    colour: 0.95 0.8 0.1 1.0
    cad: package://owlassembly_models/plane/UpperBody.stl
    affordances:
      - {name: UpperBodySlideInUnderBodyF, type: SlideInAffordanceF}
      - {name: UpperBodySlideInMotorGrillF, type: SlideInAffordanceF}
      - {name: UpperBodySlideInRearWingM, type: SlideInAffordanceM}
      - {name: UpperBodySlideInTopWingF, type: SlideInAffordanceF}
      - {name: UpperBodySlideInWindowF, type: SlideInAffordanceF}
      - {name: UpperBodyThreadWing, type: ScrewAffordanceF}
      - {name: UpperBodyBoltHoleRear, type: ScrewAffordanceF, comment: The hole at the back of the upper body the bolt of the rear wing goes through.}
      - {name: UpperBodyThreadWindow, type: ScrewAffordanceF}
      - name: UpperBodyGraspLeft
        grasp: {kind: [PinchGrasp, SideGrasp], force: 12, opening: 0.045, contact: 0.0 0.02 0.01,
                pregrasp: 0.0 0.1 0.01 0.0 0.0 -0.7071068 0.7071068}
      - name: UpperBodyGraspRight
        grasp: {kind: [PinchGrasp, SideGrasp], force: 12, opening: 0.045, contact: 0.0 -0.02 0.01,
                pregrasp: 0.0 -0.1 0.01 0.0 0.0 0.7071068 0.7071068}

  MotorGrill:
    parent: PlanePart
    colour: 0.2 0.2 0.2 1.0
    cad: package://owlassembly_models/plane/MotorGrill.stl
    affordances:
      - {name: MotorGrillSlideInUnderBodyM, type: SlideInAffordanceM}
      - {name: MotorGrillSlideInUpperBodyM, type: SlideInAffordanceM}
      - {name: MotorGrillSlideInPropellerF, type: SlideInAffordanceF}
      - {name: MotorGrillThread, type: ScrewAffordanceF}
      - name: MotorGrillGrasp
        grasp: {kind: [TripodGrasp, TopGrasp], force: 8, opening: 0.04, contact: 0.0 0.0 0.015,
                pregrasp: 0.0 0.0 0.1 0.0 0.7071068 0.0 0.7071068}

  Propeller:
    parent: PlanePart
    colour: 0.1 0.6 0.2 1.0
    cad: package://owlassembly_models/plane/Propeller.stl
    affordances:
      - {name: PropellerSlideInMotorGrillM, type: SlideInAffordanceM}
      - name: PropellerGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 6, opening: 0.015, contact: 0.0 0.0 0.005,
                pregrasp: 0.0 0.0 0.08 0.0 0.7071068 0.0 0.7071068}

  TopWing:
    parent: PlanePart
    abstract: true
    comment: The top wing; any of its variants fits the upper body.
    affordances:
      - {name: TopWingSlideInUpperBodyM, type: SlideInAffordanceM}
      - {name: TopWingSlideInWindowF, type: SlideInAffordanceF}
      - {name: TopWingSlideInHolderF, type: SlideInAffordanceF}
      - name: TopWingGraspLeft
        grasp: {kind: [PinchGrasp, SideGrasp], force: 10, opening: 0.02, contact: 0.0 0.1 0.0,
                pregrasp: 0.0 0.17 0.0 0.0 0.0 -0.7071068 0.7071068}
      - name: TopWingGraspRight
        grasp: {kind: [PinchGrasp, SideGrasp], force: 10, opening: 0.02, contact: 0.0 -0.1 0.0,
                pregrasp: 0.0 -0.17 0.0 0.0 0.0 0.7071068 0.7071068}
  StraightWing:
    parent: TopWing
    comment: A top wing with straight leading edges.
    colour: 0.1 0.3 0.8 1.0
    cad: package://owlassembly_models/plane/StraightWing.stl
  BacksweptWing:
    parent: TopWing
    comment: A top wing swept back at 20 degrees.
    colour: 0.1 0.3 0.8 1.0
    cad: package://owlassembly_models/plane/BacksweptWing.stl

  Window:
    parent: PlanePart
    colour: 0.7 0.9 1.0 0.6
    cad: package://owlassembly_models/plane/Window.stl
    affordances:
      - {name: WindowSlideInUpperBodyM, type: SlideInAffordanceM}
      - {name: WindowSlideInTopWingM, type: SlideInAffordanceM}
      - {name: WindowSlideInHolderF, type: SlideInAffordanceF}
      - name: WindowGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 5, opening: 0.025, contact: 0.0 0.0 0.01,
                pregrasp: 0.0 0.0 0.08 0.0 0.7071068 0.0 0.7071068}

  RearWing:
    parent: PlanePart
    colour: 0.1 0.3 0.8 1.0
    cad: package://owlassembly_models/plane/RearWing.stl
    affordances:
      - name: RearWingSlideInUnderBodyM
        type: SlideInAffordanceM
        comment: The tongue that slides into the under body; it is also a side grasp, which the under body then blocks.
        grasp: {kind: [PinchGrasp, SideGrasp], force: 10, opening: 0.02, contact: 0.03 0.0 0.0,
                pregrasp: 0.03 0.08 0.0 0.0 0.0 -0.7071068 0.7071068}
      - {name: RearWingSlideInUpperBodyF, type: SlideInAffordanceF}
      - {name: RearWingSlideInWheelFLeft, type: SlideInAffordanceF}
      - {name: RearWingSlideInWheelFRight, type: SlideInAffordanceF}
      - {name: RearWingThreadWheels, type: ScrewAffordanceF, comment: The threaded hole of the bolt that holds the rear wheels.}
      - {name: RearWingThreadBody, type: ScrewAffordanceF}
      - {name: RearWingSlideInHolderM, type: SlideInAffordanceM}
      - name: RearWingTopGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 10, opening: 0.02, contact: -0.02 0.0 0.01,
                pregrasp: -0.02 0.0 0.1 0.0 0.7071068 0.0 0.7071068}

  FrontWheel:
    parent: PlanePart
    colour: 0.1 0.1 0.1 1.0
    cad: package://owlassembly_models/plane/FrontWheel.stl
    affordances:
      - {name: FrontWheelSlideInChassisF, type: SlideInAffordanceF}
      - name: FrontWheelGrasp
        grasp: {kind: [CylindricalGrasp, TopGrasp], force: 8, opening: 0.03, contact: 0.0 0.0 0.0,
                pregrasp: 0.0 0.0 0.08 0.0 0.7071068 0.0 0.7071068}

  RearWheel:
    parent: PlanePart
    colour: 0.1 0.1 0.1 1.0
    cad: package://owlassembly_models/plane/RearWheel.stl
    affordances:
      - {name: RearWheelSlideInWingM, type: SlideInAffordanceM}
      - name: RearWheelGrasp
        grasp: {kind: [CylindricalGrasp, TopGrasp], force: 6, opening: 0.025, contact: 0.0 0.0 0.0,
                pregrasp: 0.0 0.0 0.08 0.0 0.7071068 0.0 0.7071068}

  Bolt:
    parent: PlaneFastener
    colour: 0.9 0.9 0.9 1.0
    cad: package://owlassembly_models/plane/Bolt.stl
    affordances:
      - name: BoltThread
        type: [ScrewAffordanceM, SlideInAffordanceM]
        comment: The thread; it also slides into a slot of the bolt holder, so a bolt in the holder has no free thread.
      - name: BoltHeadGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 5, opening: 0.012, contact: 0.0 0.0 0.012,
                pregrasp: 0.0 0.0 0.06 0.0 0.7071068 0.0 0.7071068}

  Nut:
    parent: PlaneFastener
    colour: 0.9 0.9 0.9 1.0
    cad: package://owlassembly_models/plane/Nut.stl
    affordances:
      - {name: NutThread, type: ScrewAffordanceF}
      - name: NutGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 5, opening: 0.015, contact: 0.0 0.0 0.005,
                pregrasp: 0.0 0.0 0.06 0.0 0.7071068 0.0 0.7071068}

  # ------------------------------------------------------------------ holders
  BoltHolder:
    parent: PlaneHolder
    cad: package://owlassembly_models/plane/BoltHolder.stl
    affordances:
      - {name: BoltHolderSlotF, type: SlideInAffordanceF, count: 5}
  HorizontalHolder:
    parent: PlaneHolder
    comment: Holds the chassis and the rear wing while the body is built around them.
    cad: package://owlassembly_models/plane/HorizontalHolder.stl
    affordances:
      - {name: HorizontalHolderChassisSlotF, type: SlideInAffordanceF}
      - {name: HorizontalHolderRearWingSlotF, type: SlideInAffordanceF}
  BottomWingHolder:
    parent: PlaneHolder
    cad: package://owlassembly_models/plane/BottomWingHolder.stl
    affordances:
      - {name: BottomWingHolderPegM, type: SlideInAffordanceM}
  TopWingHolder:
    parent: PlaneHolder
    cad: package://owlassembly_models/plane/TopWingHolder.stl
    affordances:
      - {name: TopWingHolderPegM, type: SlideInAffordanceM}
  WindowHolder:
    parent: PlaneHolder
    cad: package://owlassembly_models/plane/WindowHolder.stl
    affordances:
      - {name: WindowHolderPegM, type: SlideInAffordanceM}

connections:
  # ------------------------------------------------------------------ wheels on the rear wing
  RearLeftWheelSlideInWing:
    kind: slide
    consumes: [RearWingSlideInWheelFLeft, RearWheelSlideInWingM]
    transform: {reference: RearWing, translation: 0.0 0.035 -0.012, quaternion: 0.0 0.0 0.0 1.0}
  RearRightWheelSlideInWing:
    kind: slide
    consumes: [RearWingSlideInWheelFRight, RearWheelSlideInWingM]
    transform: {reference: RearWing, translation: 0.0 -0.035 -0.012, quaternion: 0.0 0.0 1.0 0.0}
  RearWheelsScrewedOnWing:
    kind: screw
    consumes: [BoltThread, RearWingThreadWheels]
    transform: {reference: RearWing, translation: 0.0 0.045 -0.012, quaternion: 0.7071068 0.0 0.0 0.7071068}

  # ------------------------------------------------------------------ chassis, bottom wing, front wheels
  BottomWingSlideInChassis:
    kind: slide
    consumes: [ChassisSlideInBottomWingM, BottomWingSlideInChassisF]
    transform: {reference: Chassis, translation: 0.035 0.005 -0.004, quaternion: 0.0 0.0 0.7071068 0.7071068}
  FrontLeftWheelSlideInChassis:
    kind: slide
    consumes: [ChassisSlideInWheelMLeft, FrontWheelSlideInChassisF]
    transform: {reference: Chassis, translation: 0.03 0.045 -0.01, quaternion: 0.0 0.0 0.0 1.0}
  FrontRightWheelSlideInChassis:
    kind: slide
    consumes: [ChassisSlideInWheelMRight, FrontWheelSlideInChassisF]
    transform: {reference: Chassis, translation: 0.03 -0.045 -0.01, quaternion: 0.0 0.0 1.0 0.0}
  FrontLeftWheelNutOnChassis:
    kind: screw
    consumes: [NutThread, ChassisThreadWheelLeft]
    transform: {reference: Chassis, translation: 0.03 0.056 -0.01, quaternion: 0.7071068 0.0 0.0 0.7071068}
  FrontRightWheelNutOnChassis:
    kind: screw
    consumes: [NutThread, ChassisThreadWheelRight]
    transform: {reference: Chassis, translation: 0.03 -0.056 -0.01, quaternion: -0.7071068 0.0 0.0 0.7071068}

  # ------------------------------------------------------------------ body
  UnderBodySlideInFrame:
    kind: slide
    comment: The under body slides over the chassis and takes the bottom wing and the rear wing.
    consumes: [ChassisSlideInUnderBodyM, UnderBodySlideInChassisF, BottomWingSlideInUnderBodyM,
               UnderBodySlideInBottomWingF, RearWingSlideInUnderBodyM, UnderBodySlideInRearWingF]
    transform: {reference: Chassis, translation: 0.0 0.0 0.012, quaternion: 0.0 0.0 0.0 1.0}
  MotorGrillSlideInUnderBody:
    kind: slide
    consumes: [MotorGrillSlideInUnderBodyM, UnderBodySlideInMotorGrillF]
    transform: {reference: UnderBody, translation: 0.075 0.0 0.005, quaternion: 0.0 0.0 0.0 1.0}
  UpperBodySlideInFrame:
    kind: slide
    comment: The upper body slides onto the under body, the motor grill and the rear wing.
    consumes: [UnderBodySlideInUpperBodyM, UpperBodySlideInUnderBodyF, MotorGrillSlideInUpperBodyM,
               UpperBodySlideInMotorGrillF, RearWingSlideInUpperBodyF, UpperBodySlideInRearWingM]
    transform: {reference: UnderBody, translation: 0.0 0.0 0.021, quaternion: 0.0 0.0 0.0 1.0}
  RearWingScrewedOnBody:
    kind: screw
    comment: A bolt through the upper body into the rear wing.
    consumes: [BoltThread, UpperBodyBoltHoleRear, RearWingThreadBody]
    transform: {reference: RearWing, translation: 0.01 0.0 0.012, quaternion: 0.0 0.0 0.0 1.0}
  TopWingSlideInBody:
    kind: slide
    consumes: [TopWingSlideInUpperBodyM, UpperBodySlideInTopWingF]
    transform: {reference: UpperBody, translation: 0.02 0.0 0.018, quaternion: 0.0 0.0 0.7071068 0.7071068}
  TopWingScrewedOnBody:
    kind: screw
    consumes: [BoltThread, UpperBodyThreadWing]
    transform: {reference: UpperBody, translation: 0.02 0.0 0.03, quaternion: 0.0 0.0 0.0 1.0}
  WindowSlideInBody:
    kind: slide
    comment: The window slides between the upper body and the top wing.
    consumes: [WindowSlideInUpperBodyM, UpperBodySlideInWindowF, WindowSlideInTopWingM, TopWingSlideInWindowF]
    transform: {reference: UpperBody, translation: -0.01 0.0 0.025, quaternion: 0.0 0.0 0.0 1.0}
  WindowScrewedOnBody:
    kind: screw
    consumes: [BoltThread, UpperBodyThreadWindow]
    transform: {reference: UpperBody, translation: -0.03 0.0 0.03, quaternion: 0.0 0.0 0.0 1.0}
  PropellerSlideInMotorGrill:
    kind: slide
    consumes: [PropellerSlideInMotorGrillM, MotorGrillSlideInPropellerF]
    transform: {reference: MotorGrill, translation: 0.015 0.0 0.0, quaternion: 0.0 0.7071068 0.0 0.7071068}
  PropellerScrewedOnMotorGrill:
    kind: screw
    consumes: [BoltThread, MotorGrillThread]
    transform: {reference: MotorGrill, translation: 0.025 0.0 0.0, quaternion: 0.0 0.7071068 0.0 0.7071068}

  # ------------------------------------------------------------------ holders (not part of the product)
  BoltInHolderSlot1:
    kind: slide
    holder: true
    consumes: [BoltThread, BoltHolderSlotF]
    transform: {reference: BoltHolder, translation: -0.04 0.0 0.0185, quaternion: 0.7071068 0.0 0.7071068 0.0}
  BoltInHolderSlot2:
    kind: slide
    holder: true
    consumes: [BoltThread, BoltHolderSlotF]
    transform: {reference: BoltHolder, translation: -0.02 0.0 0.0185, quaternion: 0.7071068 0.0 0.7071068 0.0}
  BoltInHolderSlot3:
    kind: slide
    holder: true
    consumes: [BoltThread, BoltHolderSlotF]
    transform: {reference: BoltHolder, translation: 0.0 0.0 0.0185, quaternion: 0.7071068 0.0 0.7071068 0.0}
  BoltInHolderSlot4:
    kind: slide
    holder: true
    consumes: [BoltThread, BoltHolderSlotF]
    transform: {reference: BoltHolder, translation: 0.02 0.0 0.0185, quaternion: 0.7071068 0.0 0.7071068 0.0}
  BoltInHolderSlot5:
    kind: slide
    holder: true
    consumes: [BoltThread, BoltHolderSlotF]
    transform: {reference: BoltHolder, translation: 0.04 0.0 0.0185, quaternion: 0.7071068 0.0 0.7071068 0.0}
  ChassisSlideInHorizontalHolder:
    kind: slide
    holder: true
    consumes: [ChassisSlideInHolderM, HorizontalHolderChassisSlotF]
    transform: {reference: HorizontalHolder, translation: 0.05 0.0 0.03, quaternion: 0.7071068 0.0 0.0 -0.7071068}
  RearWingSlideInHorizontalHolder:
    kind: slide
    holder: true
    consumes: [RearWingSlideInHolderM, HorizontalHolderRearWingSlotF]
    transform: {reference: HorizontalHolder, translation: -0.06 0.0 0.03, quaternion: 0.0 0.0 0.0 1.0}
  BottomWingOnHolderPeg:
    kind: slide
    holder: true
    consumes: [BottomWingSlideInHolderF, BottomWingHolderPegM]
    transform: {reference: BottomWingHolder, translation: 0.0 0.0 0.02, quaternion: 0.0 0.0 0.0 1.0}
  TopWingOnHolderPeg:
    kind: slide
    holder: true
    consumes: [TopWingSlideInHolderF, TopWingHolderPegM]
    transform: {reference: TopWingHolder, translation: 0.0 0.0 0.02, quaternion: 0.0 0.0 0.0 1.0}
  WindowOnHolderPeg:
    kind: slide
    holder: true
    consumes: [WindowSlideInHolderF, WindowHolderPegM]
    transform: {reference: WindowHolder, translation: 0.0 0.0 0.015, quaternion: 0.0 0.0 0.0 1.0}

assemblages:
  # ------------------------------------------------------------------ rear wing with wheels
  RearWingWithLeftWheel:
    connection: RearLeftWheelSlideInWing
  RearWingWithWheels:
    connection: RearRightWheelSlideInWing
    requires: [RearWingWithLeftWheel]
  RearWingWithFixedWheels:
    connection: RearWheelsScrewedOnWing
    requires: [RearWingWithWheels]

  # ------------------------------------------------------------------ chassis with bottom wing and front wheels
  BottomWingOnChassis:
    connection: BottomWingSlideInChassis
  FrontLeftWheelOnChassis:
    connection: FrontLeftWheelSlideInChassis
    requires: [BottomWingOnChassis]
  FrontWheelsOnChassis:
    connection: FrontRightWheelSlideInChassis
    requires: [FrontLeftWheelOnChassis]
  FrontLeftWheelFixedOnChassis:
    connection: FrontLeftWheelNutOnChassis
    requires: [FrontWheelsOnChassis]
  FrontWheelsFixedOnChassis:
    connection: FrontRightWheelNutOnChassis
    requires: [FrontLeftWheelFixedOnChassis]

  # ------------------------------------------------------------------ body
  UnderBodyOnFrame:
    connection: UnderBodySlideInFrame
    requires: [FrontWheelsFixedOnChassis, RearWingWithFixedWheels]
  MotorGrillOnUnderBody:
    connection: MotorGrillSlideInUnderBody
    requires: [UnderBodyOnFrame]
  PropellerOnMotorGrill:
    connection: PropellerSlideInMotorGrill
    requires: [MotorGrillOnUnderBody]
  PropellerFixedOnMotorGrill:
    connection: PropellerScrewedOnMotorGrill
    requires: [PropellerOnMotorGrill]
  UpperBodyOnUnderBody:
    connection: UpperBodySlideInFrame
    requires: [PropellerFixedOnMotorGrill]
  TopWingOnBody:
    connection: TopWingSlideInBody
    requires: [UpperBodyOnUnderBody]
  TopWingFixedOnBody:
    connection: TopWingScrewedOnBody
    requires: [TopWingOnBody]
  WindowOnBody:
    connection: WindowSlideInBody
    requires: [TopWingFixedOnBody]
  WindowFixedOnBody:
    connection: WindowScrewedOnBody
    requires: [WindowOnBody]
  RearWingFixedOnBody:
    connection: RearWingScrewedOnBody
    requires: [WindowFixedOnBody]

  # ------------------------------------------------------------------ goals
  PlaneBody:
    extends: UpperBodyOnUnderBody
    parents: [TopWingFixedOnBody]
    comment: >-
      The body with the propeller and the top wing fixed, without window and rear-wing bolt; a goal in the
      middle of the tree, named by the assemblage built on it (parents:, like KnowRob's BattatPlaneBody).
  ToyPlane:
    extends: RearWingFixedOnBody
    comment: The finished toy plane, the last step (the rear wing bolted to the body); every part is in it.

  # ------------------------------------------------------------------ parts on holders (not part of the product)
  ChassisOnHorizontalHolder:
    connection: ChassisSlideInHorizontalHolder
  RearWingOnHorizontalHolder:
    connection: RearWingSlideInHorizontalHolder
  BottomWingOnHolder:
    connection: BottomWingOnHolderPeg
  TopWingOnHolder:
    connection: TopWingOnHolderPeg
  WindowOnHolder:
    connection: WindowOnHolderPeg

target: ToyPlane

scene:
  parts:
    # holders, in the world frame (the table)
    BoltHolder_1: {type: BoltHolder, pose: 0.55 0.3 0.0}
    HorizontalHolder_1: {type: HorizontalHolder, pose: 0.5 0.0 0.0}
    BottomWingHolder_1: {type: BottomWingHolder, pose: 0.65 -0.28 0.0}
    TopWingHolder_1: {type: TopWingHolder, pose: {translation: 0.35 -0.3 0.0, quaternion: 0.0 0.0 0.7071068 0.7071068}}
    WindowHolder_1: {type: WindowHolder, pose: 0.3 0.32 0.0}
    # parts on holders
    Chassis_1: {type: Chassis, pose: {translation: 0.05 0.0 0.03, quaternion: 0.7071068 0.0 0.0 -0.7071068, relative_to: HorizontalHolder_1}}
    RearWing_1: {type: RearWing, pose: {translation: -0.06 0.0 0.03, relative_to: HorizontalHolder_1}}
    BottomWing_1: {type: BottomWing, pose: {translation: 0.0 0.0 0.02, relative_to: BottomWingHolder_1}}
    StraightWing_1: {type: StraightWing, pose: {translation: 0.0 0.0 0.02, relative_to: TopWingHolder_1}}
    Window_1: {type: Window, pose: {translation: 0.0 0.0 0.015, relative_to: WindowHolder_1}}
    # bolts in the bolt holder
    Bolt_1: {type: Bolt, pose: {translation: -0.04 0.0 0.0185, quaternion: 0.7071068 0.0 0.7071068 0.0, relative_to: BoltHolder_1}}
    Bolt_2: {type: Bolt, pose: {translation: -0.02 0.0 0.0185, quaternion: 0.7071068 0.0 0.7071068 0.0, relative_to: BoltHolder_1}}
    Bolt_3: {type: Bolt, pose: {translation: 0.0 0.0 0.0185, quaternion: 0.7071068 0.0 0.7071068 0.0, relative_to: BoltHolder_1}}
    Bolt_4: {type: Bolt, pose: {translation: 0.02 0.0 0.0185, quaternion: 0.7071068 0.0 0.7071068 0.0, relative_to: BoltHolder_1}}
    Bolt_5: {type: Bolt, pose: {translation: 0.04 0.0 0.0185, quaternion: 0.7071068 0.0 0.7071068 0.0, relative_to: BoltHolder_1}}
    # scattered parts
    UnderBody_1: {type: UnderBody, pose: {translation: 0.42 -0.15 0.02, quaternion: 0.0 0.0 0.3826834 0.9238795}}
    UpperBody_1: {type: UpperBody, pose: {translation: 0.62 0.12 0.02, quaternion: 0.0 0.0 -0.3826834 0.9238795}}
    MotorGrill_1: {type: MotorGrill, pose: 0.72 -0.05 0.015}
    Propeller_1: {type: Propeller, pose: 0.75 0.08 0.005}
    FrontWheel_1: {type: FrontWheel, pose: 0.3 -0.12 0.01}
    FrontWheel_2: {type: FrontWheel, pose: 0.33 -0.12 0.01}
    RearWheel_1: {type: RearWheel, pose: 0.3 0.12 0.008}
    RearWheel_2: {type: RearWheel, pose: 0.33 0.12 0.008}
    Nut_1: {type: Nut, pose: 0.45 0.22 0.003}
    Nut_2: {type: Nut, pose: 0.47 0.22 0.003}
  connections:
    Chassis_1_OnHolder: {type: ChassisSlideInHorizontalHolder, parts: [Chassis_1, HorizontalHolder_1]}
    RearWing_1_OnHolder: {type: RearWingSlideInHorizontalHolder, parts: [RearWing_1, HorizontalHolder_1]}
    BottomWing_1_OnHolder: {type: BottomWingOnHolderPeg, parts: [BottomWing_1, BottomWingHolder_1]}
    StraightWing_1_OnHolder: {type: TopWingOnHolderPeg, parts: [StraightWing_1, TopWingHolder_1]}
    Window_1_OnHolder: {type: WindowOnHolderPeg, parts: [Window_1, WindowHolder_1]}
    Bolt_1_InHolder: {type: BoltInHolderSlot1, parts: [Bolt_1, BoltHolder_1]}
    Bolt_2_InHolder: {type: BoltInHolderSlot2, parts: [Bolt_2, BoltHolder_1]}
    Bolt_3_InHolder: {type: BoltInHolderSlot3, parts: [Bolt_3, BoltHolder_1]}
    Bolt_4_InHolder: {type: BoltInHolderSlot4, parts: [Bolt_4, BoltHolder_1]}
    Bolt_5_InHolder: {type: BoltInHolderSlot5, parts: [Bolt_5, BoltHolder_1]}
