"""Per-frame human targets of one chunk for one robot (Z-up metres, ground at z = 0).

From a curated chunk: (SMPL-parameter chunks) re-posed with the body fitted to the robot, then
every bone scaled to the robot's proportions, the pelvis and the sole placed at the robot's
heights above the hips and below the ankles (:mod:`pipeline.retarget.shape`), then re-grounded with the curation's ground estimator, since
both move the soles. Contact labels are the
human's curated ones. The initial root orientation is the human pelvis frame (x forward, y
towards the left hip, z up along the spine).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from pipeline.curation.ground import estimate_ground
from pipeline.retarget.shape import (
    RobotProportions, bone_scales, human_lengths, place_pelvis, scale_skeleton, sole_offset,
)
from pipeline.retarget.stance import stand_on_stance_feet
from pipeline.robots.model import RobotModel
from pipeline.skeleton import JOINT_INDEX as J


@dataclass(frozen=True)
class Targets:
    fps: float
    joints: np.ndarray  # (T, 22, 3) shape-adapted human joints
    foot_points: np.ndarray  # (T, 4, K, 3)
    contacts: np.ndarray  # (T, 4) bool
    keypoints: np.ndarray  # (T, K, 3)
    bones: np.ndarray  # (T, B, 3)
    root_rot: np.ndarray  # (T, 3, 3) human pelvis frame

    @property
    def num_frames(self) -> int:
        return int(self.joints.shape[0])

    @functools.cached_property
    def bone_units(self) -> np.ndarray:
        """Unit vectors (T, B, 3) of ``bones`` (computed once: the solver reads them every
        evaluation)."""
        return self.bones / np.maximum(np.linalg.norm(self.bones, axis=-1, keepdims=True), 1e-9)


def hip_frames(left_hip: np.ndarray, right_hip: np.ndarray, upward: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) with columns forward, left, up of a pelvis from its hip
    points (..., 3): left along the hips, up ``upward`` (..., 3) made orthogonal to it,
    forward = left x up. The human's and the robot's pelvis frames are both this one."""
    left = left_hip - right_hip
    left /= np.maximum(np.linalg.norm(left, axis=-1, keepdims=True), 1e-9)
    up = upward - np.sum(upward * left, -1, keepdims=True) * left
    up /= np.maximum(np.linalg.norm(up, axis=-1, keepdims=True), 1e-9)
    return np.stack([np.cross(left, up), left, up], axis=-1)


def pelvis_frames(joints: np.ndarray) -> np.ndarray:
    """Rotation matrices (T, 3, 3) with columns forward, left, up of the human pelvis: its
    :func:`hip_frames`, up towards the spine (``spine3`` from the pelvis)."""
    return hip_frames(joints[:, J["left_hip"]], joints[:, J["right_hip"]],
                      joints[:, J["spine3"]] - joints[:, J["pelvis"]])


def make_targets(robot: RobotModel, proportions: RobotProportions, joints: np.ndarray,
                 foot_points: np.ndarray, contacts: np.ndarray, fps: float,
                 ground_band: float = 0.025, uniform: bool = False,
                 stance_blend_s: float | None = None) -> Targets:
    """Targets from a chunk's (already re-posed) joints (T, 22, 3), foot points and contacts.
    ``uniform``: scale every bone by the leg-length ratio instead (no shape adaptation, as for
    the IK baseline). ``stance_blend_s``: the feet in contact moved to the human's sole heights,
    blended over this long (:mod:`pipeline.retarget.stance`; None: not moved), with or without
    ``uniform``."""
    scales, root_scale = bone_scales(human_lengths(joints), proportions)
    if uniform:
        scales = np.full_like(scales, root_scale)
    scaled, feet = scale_skeleton(joints, foot_points, scales, root_scale)
    scaled = place_pelvis(scaled, proportions.pelvis_offset)
    feet[..., 2] += sole_offset(scaled, feet, proportions.ankle_height)
    # the majority level: a kept chunk passed curation's foot-contact criterion at the curated
    # ground, so that is where most of its frames stand (also for a source on platforms)
    ground = estimate_ground(feet, ground_band)
    scaled[..., 2] -= ground
    feet[..., 2] -= ground
    contacts = np.asarray(contacts, bool)
    root_rot = pelvis_frames(scaled)  # the stance correction moves the legs below the hips only
    if stance_blend_s is not None:  # the human's sole heights above its own majority level
        human_feet = foot_points.copy()
        human_feet[..., 2] -= estimate_ground(foot_points, ground_band)
        scaled, feet = stand_on_stance_feet(scaled, feet, human_feet, contacts, root_rot[..., 0], fps, stance_blend_s)
    return targets_from_joints(robot, fps, scaled, feet, contacts, root_rot)


def targets_from_joints(robot: RobotModel, fps: float, joints: np.ndarray, foot_points: np.ndarray,
                        contacts: np.ndarray, root_rot: np.ndarray) -> Targets:
    """Targets whose keypoints and bones are read off the (adapted) joints (T, 22, 3)."""
    a, b = robot.bone_smpl[:, 0], robot.bone_smpl[:, 1]
    return Targets(fps=fps, joints=joints, foot_points=foot_points, contacts=contacts,
                   keypoints=joints[:, robot.keypoint_smpl], bones=joints[:, b] - joints[:, a], root_rot=root_rot)
