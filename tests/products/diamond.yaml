# Sub-assemblages in a diamond: a post goes into a base (D); a left arm (B) and a right arm (C)
# each slide onto the post, so both require D; a crossbar joins the two arm ends (A), so A
# requires B and C. D is shared: both arms must sit on the same post in the same base.

product:
  name: Diamond
  label: diamond frame
  namespace: http://example.org/products/diamond#
  prefix: diamond

parts:
  Base:
    affordances:
      - {name: BaseSocketF, type: SlideInAffordanceF}
      - {name: BaseGrasp, grasp: {kind: [PowerGrasp, SideGrasp], force: 20, opening: 0.08}}
  Post:
    affordances:
      - {name: PostFootM, type: SlideInAffordanceM}
      - {name: PostLeftM, type: SlideInAffordanceM}
      - {name: PostRightM, type: SlideInAffordanceM}
      - {name: PostGrasp, grasp: {kind: CylindricalGrasp, force: 10, opening: 0.03}}
  LeftArm:
    affordances:
      - {name: LeftArmPostF, type: SlideInAffordanceF}
      - {name: LeftArmEndM, type: SlideInAffordanceM}
      - {name: LeftArmGrasp, grasp: {kind: PinchGrasp, force: 6, opening: 0.02}}
  RightArm:
    affordances:
      - {name: RightArmPostF, type: SlideInAffordanceF}
      - {name: RightArmEndM, type: SlideInAffordanceM}
      - {name: RightArmGrasp, grasp: {kind: PinchGrasp, force: 6, opening: 0.02}}
  Crossbar:
    affordances:
      - {name: CrossbarLeftF, type: SlideInAffordanceF}
      - {name: CrossbarRightF, type: SlideInAffordanceF}
      - {name: CrossbarGrasp, grasp: {kind: [PinchGrasp, TopGrasp], force: 6, opening: 0.02}}

connections:
  PostInBase:
    kind: slide
    consumes: [PostFootM, BaseSocketF]
    transform: {reference: Base, translation: 0 0 0.02}
  LeftArmOnPost:
    kind: slide
    consumes: [PostLeftM, LeftArmPostF]
    transform: {reference: Post, translation: -0.03 0 0.1}
  RightArmOnPost:
    kind: slide
    consumes: [PostRightM, RightArmPostF]
    transform: {reference: Post, translation: 0.03 0 0.1}
  CrossbarOnArms:
    kind: slide
    consumes: [LeftArmEndM, CrossbarLeftF, RightArmEndM, CrossbarRightF]
    transform: {reference: Crossbar, translation: 0 0 -0.05}

assemblages:
  PostOnBase:          # D
    connection: PostInBase
  LeftArmOnFrame:      # B
    connection: LeftArmOnPost
    requires: [PostOnBase]
  RightArmOnFrame:     # C
    connection: RightArmOnPost
    requires: [PostOnBase]
  Frame:               # A
    connection: CrossbarOnArms
    requires: [LeftArmOnFrame, RightArmOnFrame]
    comment: The finished frame.

target: Frame

scene:
  parts:
    Base_1: {type: Base, pose: 0.5 0 0}
    Post_1: {type: Post, pose: 0.3 0.1 0.01}
    LeftArm_1: {type: LeftArm, pose: 0.3 0.2 0.01}
    RightArm_1: {type: RightArm, pose: 0.3 0.3 0.01}
    Crossbar_1: {type: Crossbar, pose: 0.4 0.3 0.01}
