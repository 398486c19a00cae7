"""The canonical human skeleton: the 22 SMPL body joints and the four foot contact regions."""

from __future__ import annotations

#: SMPL / SMPL-X body joints 0..21, in the SMPL order used by every canonical array.
SMPL_JOINTS: tuple[str, ...] = (
    "pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2",
    "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot", "neck", "left_collar",
    "right_collar", "head", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
    "left_wrist", "right_wrist",
)

#: Parent of each SMPL joint (-1 for the pelvis).
SMPL_PARENTS: tuple[int, ...] = (
    -1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19,
)

NUM_JOINTS = len(SMPL_JOINTS)
JOINT_INDEX: dict[str, int] = {name: i for i, name in enumerate(SMPL_JOINTS)}

#: Foot contact regions, in the order of every (..., 4) contact array: left heel, left toe,
#: right heel, right toe (the paper's LH, LT, RH, RT).
FOOT_REGIONS: tuple[str, ...] = ("left_heel", "left_toe", "right_heel", "right_toe")
NUM_REGIONS = len(FOOT_REGIONS)

#: Points per foot region in every canonical foot point set (the paper's 22 vertices per region).
POINTS_PER_REGION = 22

PELVIS = JOINT_INDEX["pelvis"]
SPINE1 = JOINT_INDEX["spine1"]
#: Joints whose ground projections span the base of support (paper Table 7).
BASE_OF_SUPPORT_JOINTS: tuple[int, ...] = (
    JOINT_INDEX["left_ankle"], JOINT_INDEX["right_ankle"],
    JOINT_INDEX["left_foot"], JOINT_INDEX["right_foot"],
)
