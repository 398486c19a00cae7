# Unitree G1 with all 29 joints, as mjlab trains it, from ../shared/robots/g1_29dof (mjlab 1.6.0's
# g1.xml: no actuators, no heel/toe bodies). Retargeting and export only: without an `actuation`
# section it has no simulation (the learning stages train robots listed in train.robots).
# Point offsets are in the named link's frame (metres); see pipeline/robots/config.py.
name: g1_29dof
mjcf: ${catalog.datasets.robot_g1_29dof.path}
model_dir: ${catalog.datasets.robot_g1_29dof.model_dir}
limit_factor: 0.98
default_root_height: 0.785
velocity_limits:                              # rad/s, mjlab's G1 constants (../shared/robots/README.md)
  default: 37.0                               # 5020 motors: shoulders, elbows, wrist roll; ankles and
                                              # waist roll/pitch (two 5020s each)
  left_hip_pitch_joint: 32.0                  # 7520-14
  right_hip_pitch_joint: 32.0
  left_hip_yaw_joint: 32.0
  right_hip_yaw_joint: 32.0
  waist_yaw_joint: 32.0
  left_hip_roll_joint: 20.0                   # 7520-22
  right_hip_roll_joint: 20.0
  left_knee_joint: 20.0
  right_knee_joint: 20.0
  left_wrist_pitch_joint: 22.0                # 4010
  right_wrist_pitch_joint: 22.0
  left_wrist_yaw_joint: 22.0
  right_wrist_yaw_joint: 22.0
default_pose:                                 # a slight crouch, wrists straight
  left_hip_pitch_joint: -0.15
  left_knee_joint: 0.3
  left_ankle_pitch_joint: -0.15
  right_hip_pitch_joint: -0.15
  right_knee_joint: 0.3
  right_ankle_pitch_joint: -0.15
  left_elbow_joint: 0.3
  right_elbow_joint: 0.3
t_pose:                                       # legs straight, arms out to the side
  left_shoulder_roll_joint: 1.57
  right_shoulder_roll_joint: -1.57
points:
  pelvis: {link: pelvis}
  left_hip: {link: left_hip_roll_link}
  left_knee: {link: left_knee_link}
  left_ankle: {link: left_ankle_pitch_link}
  right_hip: {link: right_hip_roll_link}
  right_knee: {link: right_knee_link}
  right_ankle: {link: right_ankle_pitch_link}
  left_shoulder: {link: left_shoulder_roll_link}
  left_elbow: {link: left_elbow_link}
  left_wrist: {link: left_wrist_roll_link}     # the wrist's first joint (the 23-DoF G1 has no wrist
  right_shoulder: {link: right_shoulder_roll_link}  # joints and uses its hand link instead)
  right_elbow: {link: right_elbow_link}
  right_wrist: {link: right_wrist_roll_link}
  # the sole, as offsets from the ankle-roll links: the same links (and frames) as the 23-DoF
  # model's heel and toe bodies; the foot capsules' bottom (z -0.025 - 0.008) is there too
  left_heel: {link: left_ankle_roll_link, offset: [-0.065841, 0.0, -0.034624]}
  left_toe: {link: left_ankle_roll_link, offset: [0.142362, 0.0, -0.034586]}
  right_heel: {link: right_ankle_roll_link, offset: [-0.065841, 0.0, -0.034624]}
  right_toe: {link: right_ankle_roll_link, offset: [0.142362, 0.0, -0.034586]}
# Links whose rotation is compared with the human's global joint rotations (SMPL-parameter
# sources; pipeline/retarget/orientation.py): SMPL joint: the link that segment ends on.
orientations:
  pelvis: pelvis
  spine3: torso_link
  left_hip: left_hip_yaw_link
  left_knee: left_knee_link
  left_ankle: left_ankle_roll_link
  right_hip: right_hip_yaw_link
  right_knee: right_knee_link
  right_ankle: right_ankle_roll_link
  left_shoulder: left_shoulder_yaw_link
  left_elbow: left_elbow_link
  left_wrist: left_wrist_yaw_link
  right_shoulder: right_shoulder_yaw_link
  right_elbow: right_elbow_link
  right_wrist: right_wrist_yaw_link
keypoints:                                    # SMPL joint: robot point
  pelvis: pelvis
  left_hip: left_hip
  left_knee: left_knee
  left_ankle: left_ankle
  right_hip: right_hip
  right_knee: right_knee
  right_ankle: right_ankle
  left_shoulder: left_shoulder
  left_elbow: left_elbow
  left_wrist: left_wrist
  right_shoulder: right_shoulder
  right_elbow: right_elbow
  right_wrist: right_wrist
bones:                                        # as for the 23-DoF G1 (see g1.yaml)
  - [pelvis, left_hip, pelvis, left_hip]
  - [left_hip, left_knee, left_hip, left_knee]
  - [left_knee, left_ankle, left_knee, left_ankle]
  - [pelvis, right_hip, pelvis, right_hip]
  - [right_hip, right_knee, right_hip, right_knee]
  - [right_knee, right_ankle, right_knee, right_ankle]
  - [pelvis, left_shoulder, pelvis, left_shoulder]
  - [left_shoulder, left_elbow, left_shoulder, left_elbow]
  - [left_elbow, left_wrist, left_elbow, left_wrist]
  - [pelvis, right_shoulder, pelvis, right_shoulder]
  - [right_shoulder, right_elbow, right_shoulder, right_elbow]
  - [right_elbow, right_wrist, right_elbow, right_wrist]
  - [left_ankle, left_foot, left_ankle, left_toe]
  - [right_ankle, right_foot, right_ankle, right_toe]
feet:
  left_heel: left_heel
  left_toe: left_toe
  right_heel: right_heel
  right_toe: right_toe
