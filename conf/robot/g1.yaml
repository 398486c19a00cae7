# Unitree G1 (23 DoF: the 29-DoF G1 without its 6 wrist joints), from ../shared/robots/g1.
# Point offsets are in the named link's frame (metres); see pipeline/robots/config.py.
name: g1
mjcf: ${catalog.datasets.robot_g1.path}       # or: robot_description: g1_mj_description
model_dir: ${catalog.datasets.robot_g1.model_dir}   # robot_model@<robot> depends on this folder
limit_factor: 0.98
default_root_height: 0.785
velocity_limits:                              # rad/s
  default: 37.0
  left_hip_pitch_joint: 32.0
  left_hip_roll_joint: 32.0
  left_hip_yaw_joint: 32.0
  left_knee_joint: 20.0
  right_hip_pitch_joint: 32.0
  right_hip_roll_joint: 32.0
  right_hip_yaw_joint: 32.0
  right_knee_joint: 20.0
  waist_yaw_joint: 32.0
default_pose:                                 # a slight crouch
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
  left_wrist: {link: left_wrist_yaw_link}
  right_shoulder: {link: right_shoulder_roll_link}
  right_elbow: {link: right_elbow_link}
  right_wrist: {link: right_wrist_yaw_link}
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
# [human parent, human child, robot parent, robot child]. The arm-root bones start at the robot's
# pelvis (the reference starts them at torso_link): then every bone end is also a keypoint, so the
# bone and keypoint targets agree.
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
# Simulation (pipeline/robots/config.py: ActuationConfig). Reflected rotor inertias of the G1's
# motors (kg m^2): 7520-14 for hip pitch/yaw and waist yaw, 7520-22 for hip roll and knee, 5020
# for the arms; ankles and waist roll/pitch are driven by two 5020s through a linkage.
actuation:
  natural_frequency_hz: 10.0
  damping_ratio: 2.0
  action_scale: 0.25
  armature:
    "*_hip_pitch_joint": 0.010177520
    "*_hip_yaw_joint": 0.010177520
    waist_yaw_joint: 0.010177520
    "*_hip_roll_joint": 0.025101925
    "*_knee_joint": 0.025101925
    "*_ankle_*_joint": 0.00721945
    waist_roll_joint: 0.00721945
    waist_pitch_joint: 0.00721945
    "*": 0.003609725
