# Unitree H1-2 without hands (27 DoF), from ../shared/robots/h1_2.
# Point offsets are in the named link's frame (metres); see pipeline/robots/config.py.
name: h1_2
mjcf: ${catalog.datasets.robot_h1_2.path}     # or: robot_description: h1_2_mj_description
model_dir: ${catalog.datasets.robot_h1_2.model_dir}
limit_factor: 0.98
default_root_height: 1.02
pin_bounds: true                              # the solver pins joints at their bounds (narrow ankle-roll and hip-yaw ranges)
velocity_limits:                              # rad/s
  default: 31.4
  left_hip_yaw_joint: 23.0
  left_hip_pitch_joint: 23.0
  left_hip_roll_joint: 23.0
  left_knee_joint: 14.0
  left_ankle_pitch_joint: 9.0
  left_ankle_roll_joint: 9.0
  right_hip_yaw_joint: 23.0
  right_hip_pitch_joint: 23.0
  right_hip_roll_joint: 23.0
  right_knee_joint: 14.0
  right_ankle_pitch_joint: 9.0
  right_ankle_roll_joint: 9.0
  torso_joint: 23.0
  left_shoulder_pitch_joint: 9.0
  left_shoulder_roll_joint: 9.0
  left_shoulder_yaw_joint: 20.0
  left_elbow_pitch_joint: 20.0
  right_shoulder_pitch_joint: 9.0
  right_shoulder_roll_joint: 9.0
  right_shoulder_yaw_joint: 20.0
  right_elbow_pitch_joint: 20.0
default_pose:
  left_hip_pitch_joint: -0.15
  left_knee_joint: 0.3
  left_ankle_pitch_joint: -0.15
  right_hip_pitch_joint: -0.15
  right_knee_joint: 0.3
  right_ankle_pitch_joint: -0.15
  left_elbow_pitch_joint: 0.3
  right_elbow_pitch_joint: 0.3
t_pose:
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
  left_shoulder: {link: left_shoulder_roll_link, offset: [-0.0342, 0.0, 0.0]}
  left_elbow: {link: left_elbow_pitch_link, offset: [0.0, -0.0329, 0.0]}
  left_wrist: {link: left_wrist_pitch_link}
  right_shoulder: {link: right_shoulder_roll_link, offset: [-0.0342, 0.0, 0.0]}
  right_elbow: {link: right_elbow_pitch_link, offset: [0.0, 0.0329, 0.0]}
  right_wrist: {link: right_wrist_pitch_link}
  left_heel: {link: left_ankle_roll_link, offset: [-0.0835, 0.0, -0.04433]}
  left_toe: {link: left_ankle_roll_link, offset: [0.1715, 0.0, -0.04433]}
  right_heel: {link: right_ankle_roll_link, offset: [-0.0835, 0.0, -0.04433]}
  right_toe: {link: right_ankle_roll_link, offset: [0.1715, 0.0, -0.04433]}
# Links whose rotation is compared with the human's global joint rotations (SMPL-parameter
# sources; pipeline/retarget/orientation.py): SMPL joint: the link that segment ends on.
orientations:
  pelvis: pelvis
  spine3: torso_link
  left_hip: left_hip_roll_link
  left_knee: left_knee_link
  left_ankle: left_ankle_roll_link
  right_hip: right_hip_roll_link
  right_knee: right_knee_link
  right_ankle: right_ankle_roll_link
  left_shoulder: left_shoulder_yaw_link
  left_elbow: left_elbow_roll_link
  left_wrist: left_wrist_yaw_link
  right_shoulder: right_shoulder_yaw_link
  right_elbow: right_elbow_roll_link
  right_wrist: right_wrist_yaw_link
keypoints:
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
# [human parent, human child, robot parent, robot child]; arm-root bones start at the pelvis (see g1.yaml).
bones:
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
# Simulation (pipeline/robots/config.py: ActuationConfig). The H1-2's rotor inertias are not
# published with its model: these are chosen so that the 10 Hz design rule gives the stiffnesses
# commonly used for it (hips and torso ~200 N m/rad, knees ~300, ankles ~40, shoulders ~100,
# elbows ~40, wrists ~20). Replace them with measured values where you have them.
actuation:
  natural_frequency_hz: 10.0
  damping_ratio: 2.0
  action_scale: 0.25
  armature:
    "*_hip_*_joint": 0.0507
    torso_joint: 0.0507
    "*_knee_joint": 0.0760
    "*_ankle_*_joint": 0.0101
    "*_shoulder_pitch_joint": 0.0253
    "*_shoulder_roll_joint": 0.0253
    "*_shoulder_yaw_joint": 0.0101
    "*_elbow_*_joint": 0.0101
    "*_wrist_*_joint": 0.0051
