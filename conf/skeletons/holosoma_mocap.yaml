# holosoma-retargeting demo mocap arrays (T, 53, 3): Z-up, metres, captured at 120 Hz
# (inferred from joint speeds; the source does not state it).
name: holosoma_mocap
format: joint_array
units_to_metres: 1.0
up_axis: z
fps: 120
sole: {ankle_height: 0.08}
joint_names: [Hips, Spine, Spine1, Neck, Head, LeftShoulder, LeftArm, LeftForeArm, LeftHand,
  LeftHandThumb1, LeftHandThumb2, LeftHandThumb3, LeftHandIndex1, LeftHandIndex2, LeftHandIndex3,
  LeftHandMiddle1, LeftHandMiddle2, LeftHandMiddle3, LeftHandRing1, LeftHandRing2, LeftHandRing3,
  LeftHandPinky1, LeftHandPinky2, LeftHandPinky3, RightShoulder, RightArm, RightForeArm, RightHand,
  RightHandThumb1, RightHandThumb2, RightHandThumb3, RightHandIndex1, RightHandIndex2,
  RightHandIndex3, RightHandMiddle1, RightHandMiddle2, RightHandMiddle3, RightHandRing1,
  RightHandRing2, RightHandRing3, RightHandPinky1, RightHandPinky2, RightHandPinky3, LeftUpLeg,
  LeftLeg, LeftFoot, LeftToeBase, RightUpLeg, RightLeg, RightFoot, RightToeBase, LeftFootMod,
  RightFootMod]
joints:
  pelvis: Hips
  left_hip: LeftUpLeg
  right_hip: RightUpLeg
  spine1: Spine
  left_knee: LeftLeg
  right_knee: RightLeg
  spine2: {Spine: 0.4, Spine1: 0.6}
  left_ankle: LeftFoot
  right_ankle: RightFoot
  spine3: Spine1
  left_foot: LeftToeBase
  right_foot: RightToeBase
  neck: Neck
  left_collar: {LeftShoulder: 0.5, LeftArm: 0.5}
  right_collar: {RightShoulder: 0.5, RightArm: 0.5}
  head: Head
  left_shoulder: LeftArm
  right_shoulder: RightArm
  left_elbow: LeftForeArm
  right_elbow: RightForeArm
  left_wrist: LeftHand
  right_wrist: RightHand
