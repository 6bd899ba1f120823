# A toy car with snap-in connections (after KnowRob's toy-car test world, reference report §1.6).
# Two axles, each carrying two wheels (the AxleWithWheels sub-assemblage is built twice), a seat
# and a body; the body is a general class with two variants. The chassis starts on a holder.
#
# Regenerate the Turtle next to this file with
#   python -m owlassembly.authoring src/owlassembly/models/products/car.yaml -o src/owlassembly/models/products/car.ttl

product:
  name: ToyCar
  label: toy car
  comment: A toy car made of a chassis, two axles, four wheels, a seat and a body, put together with snap-in connections.
  namespace: http://owlassembly.org/products/car#
  prefix: car
  version: "1.0"

parts:
  CarPart:
    abstract: true
    comment: A part of the toy car.

  Chassis:
    parent: CarPart
    colour: 0.54 0.81 0.94 1.0
    cad: package://owlassembly_models/car/Chassis.stl
    affordances:
      - {name: ChassisFrontAxleSnapInF, type: SnapInAffordanceF, comment: The clip holding the front axle.}
      - {name: ChassisBackAxleSnapInF, type: SnapInAffordanceF, comment: The clip holding the back axle.}
      - {name: ChassisSeatSnapInF, type: SnapInAffordanceF}
      - {name: ChassisBodySnapInM, type: SnapInAffordanceM}
      - {name: ChassisHolderSlideInM, type: SlideInAffordanceM, comment: The rail that slides into the chassis holder.}
      - name: ChassisSideGrasp
        grasp: {kind: [PinchGrasp, SideGrasp], force: 15, opening: 0.06, contact: 0.0 0.03 0.01,
                pregrasp: 0.0 0.1 0.01 0.0 0.0 0.7071068 0.7071068}

  Axle:
    parent: CarPart
    colour: 0.2 0.2 0.2 1.0
    cad: package://owlassembly_models/car/Axle.stl
    affordances:
      - {name: AxleSnapInM, type: SnapInAffordanceM}
      - {name: AxleWheelSnapInMLeft, type: SnapInAffordanceM, comment: The left end of the axle.}
      - {name: AxleWheelSnapInMRight, type: SnapInAffordanceM, comment: The right end of the axle.}
      - name: AxleGrasp
        grasp: {kind: [CylindricalGrasp, TopGrasp], force: 8, opening: 0.02, contact: 0.0 0.0 0.0,
                pregrasp: 0.0 0.0 0.08 0.0 0.7071068 0.0 0.7071068}

  Wheel:
    parent: CarPart
    colour: 0.1 0.1 0.1 1.0
    cad: package://owlassembly_models/car/Wheel.stl
    affordances:
      - {name: WheelSnapInF, type: SnapInAffordanceF, comment: The hub the axle end snaps into.}
      - name: WheelGrasp
        grasp: {kind: [CylindricalGrasp, TopGrasp], force: 10, opening: 0.045, contact: 0.0 0.0 0.0,
                pregrasp: 0.0 0.0 0.08 0.0 0.7071068 0.0 0.7071068}

  CarBody:
    parent: CarPart
    abstract: true
    comment: The car body; any of its variants fits the chassis.
    affordances:
      - {name: BodySnapInF, type: SnapInAffordanceF}
      - name: BodyTopGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 12, opening: 0.07, contact: 0.0 0.0 0.03,
                pregrasp: 0.0 0.0 0.12 0.0 0.7071068 0.0 0.7071068}

  CoupeBody:
    parent: CarBody
    colour: 0.8 0.1 0.1 1.0
    cad: package://owlassembly_models/car/CoupeBody.stl

  CabrioBody:
    parent: CarBody
    colour: 0.1 0.3 0.8 1.0
    cad: package://owlassembly_models/car/CabrioBody.stl

  Seat:
    parent: CarPart
    colour: 0.9 0.9 0.9 1.0
    cad: package://owlassembly_models/car/Seat.stl
    affordances:
      - {name: SeatSnapInM, type: SnapInAffordanceM}
      - name: SeatGrasp
        grasp: {kind: [PinchGrasp, TopGrasp], force: 6, opening: 0.03, contact: 0.0 0.0 0.015,
                pregrasp: 0.0 0.0 0.08 0.0 0.7071068 0.0 0.7071068}

  ChassisHolder:
    parent: FixedPart
    comment: A fixture on the table that holds the chassis while the car is assembled.
    cad: package://owlassembly_models/car/ChassisHolder.stl
    affordances:
      - {name: HolderChassisSlotF, type: SlideInAffordanceF}

connections:
  WheelSnapInOnLeft:
    kind: snap
    consumes: [AxleWheelSnapInMLeft, WheelSnapInF]
    transform: {reference: Axle, translation: -0.04 0.0 0.0, quaternion: 0.0 0.0 0.0 1.0}
  WheelSnapInOnRight:
    kind: snap
    consumes: [AxleWheelSnapInMRight, WheelSnapInF]
    transform: {reference: Axle, translation: 0.04 0.0 0.0, quaternion: 0.0 0.0 1.0 0.0}
  AxleSnapInFront:
    kind: snap
    consumes: [ChassisFrontAxleSnapInF, AxleSnapInM]
    transform: {reference: Chassis, translation: 0.0 0.045 -0.01, quaternion: 0.0 0.0 0.0 1.0}
  AxleSnapInBack:
    kind: snap
    consumes: [ChassisBackAxleSnapInF, AxleSnapInM]
    transform: {reference: Chassis, translation: 0.0 -0.045 -0.01, quaternion: 0.0 0.0 0.0 1.0}
  SeatSnapIn:
    kind: snap
    consumes: [ChassisSeatSnapInF, SeatSnapInM]
    transform: {reference: Chassis, translation: 0.0 -0.01 0.015, quaternion: 0.0 0.0 0.0 1.0}
  BodySnapIn:
    kind: snap
    consumes: [ChassisBodySnapInM, BodySnapInF]
    transform: {reference: Chassis, translation: 0.0 0.0 0.02, quaternion: 0.0 0.0 0.0 1.0}
  ChassisSlideInHolder:
    kind: slide
    holder: true
    consumes: [ChassisHolderSlideInM, HolderChassisSlotF]
    transform: {reference: ChassisHolder, translation: 0.0 0.0 0.03, quaternion: 0.0 0.0 0.0 1.0}

assemblages:
  AxleWithLeftWheel:
    connection: WheelSnapInOnLeft
  AxleWithWheels:
    connection: WheelSnapInOnRight
    requires: [AxleWithLeftWheel]
  ChassisWithFrontAxle:
    connection: AxleSnapInFront
    requires: [AxleWithWheels]
  ChassisWithAxles:
    connection: AxleSnapInBack
    requires: [AxleWithWheels, ChassisWithFrontAxle]
  ChassisWithSeat:
    connection: SeatSnapIn
    requires: [ChassisWithAxles]
  ToyCar:
    connection: BodySnapIn
    requires: [ChassisWithSeat]
    comment: The finished car, with any body.
  ChassisOnHolder:
    connection: ChassisSlideInHolder
    comment: The chassis held by its fixture (not part of the product).

target: ToyCar

scene:
  parts:
    ChassisHolder_1: {type: ChassisHolder, pose: {translation: 0.5 0.0 0.0}}
    Chassis_1: {type: Chassis, pose: {translation: 0.0 0.0 0.03, relative_to: ChassisHolder_1}}
    Axle_1: {type: Axle, pose: {translation: 0.35 0.25 0.01, quaternion: 0.0 0.0 0.7071068 0.7071068}}
    Axle_2: {type: Axle, pose: {translation: 0.4 0.25 0.01, quaternion: 0.0 0.0 0.7071068 0.7071068}}
    Wheel_1: {type: Wheel, pose: 0.3 -0.2 0.01}
    Wheel_2: {type: Wheel, pose: 0.35 -0.2 0.01}
    Wheel_3: {type: Wheel, pose: 0.4 -0.2 0.01}
    Wheel_4: {type: Wheel, pose: 0.45 -0.2 0.01}
    Seat_1: {type: Seat, pose: 0.6 0.25 0.01}
    CoupeBody_1: {type: CoupeBody, pose: 0.7 -0.25 0.02}
    CabrioBody_1: {type: CabrioBody, pose: 0.7 0.25 0.02}
  connections:
    ChassisSlideInHolder_1: {type: ChassisSlideInHolder, parts: [Chassis_1, ChassisHolder_1]}
  assemblages:
    ChassisOnHolder_1: {type: ChassisOnHolder, connection: ChassisSlideInHolder_1, established: true}
