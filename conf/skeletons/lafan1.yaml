# Ubisoft LAFAN1 BVH files (centimetres, Y-up, 30 fps, 22 joints with 6 channels each).
name: lafan1
format: bvh
units_to_metres: 0.01
up_axis: y
sole: {ankle_height: 0.08}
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
  spine3: Spine2
  left_foot: LeftToe
  right_foot: RightToe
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
