# CMU BVH conversions with "MotionBuilder-friendly" joint names (e.g. cmu_bvh/01_01, 12_01).
name: cmu_motionbuilder
format: bvh
units_to_metres: 0.056444   # CMU units: (1 / 0.45) inch
up_axis: y
sole: {ankle_height: 0.09}
# LHipJoint separates this dialect from LAFAN1, which uses the same limb names.
match: [LHipJoint, RHipJoint, LowerBack]
joints:
  pelvis: Hips
  left_hip: LeftUpLeg
  right_hip: RightUpLeg
  spine1: Spine
  left_knee: LeftLeg
  right_knee: RightLeg
  spine2: Spine1
  left_ankle: LeftFoot
  right_ankle: RightFoot
  spine3: {Spine1: 0.67, Neck1: 0.33}
  left_foot: LeftToeBase
  right_foot: RightToeBase
  neck: Neck1
  left_collar: {LeftShoulder: 0.5, LeftArm: 0.5}
  right_collar: {RightShoulder: 0.5, RightArm: 0.5}
  head: Head
  left_shoulder: LeftArm
  right_shoulder: RightArm
  left_elbow: LeftForeArm
  right_elbow: RightForeArm
  left_wrist: LeftHand
  right_wrist: RightHand
