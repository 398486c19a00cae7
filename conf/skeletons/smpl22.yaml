# Arrays already in the SMPL 22-joint order, e.g. HumanML3D new_joints (Y-up, metres, 20 fps).
name: smpl22
format: joint_array
units_to_metres: 1.0
up_axis: y
fps: 20
sole: {ankle_height: 0.07}
joint_names: [pelvis, left_hip, right_hip, spine1, left_knee, right_knee, spine2, left_ankle,
  right_ankle, spine3, left_foot, right_foot, neck, left_collar, right_collar, head,
  left_shoulder, right_shoulder, left_elbow, right_elbow, left_wrist, right_wrist]
joints: {pelvis: pelvis, left_hip: left_hip, right_hip: right_hip, spine1: spine1,
  left_knee: left_knee, right_knee: right_knee, spine2: spine2, left_ankle: left_ankle,
  right_ankle: right_ankle, spine3: spine3, left_foot: left_foot, right_foot: right_foot,
  neck: neck, left_collar: left_collar, right_collar: right_collar, head: head,
  left_shoulder: left_shoulder, right_shoulder: right_shoulder, left_elbow: left_elbow,
  right_elbow: right_elbow, left_wrist: left_wrist, right_wrist: right_wrist}
