"""Targets within the robot's foot twist: the pelvis turned towards the planted feet.

A person turns the pelvis against a planted foot by up to ~45 degrees (hip rotation); a robot
whose leg yaw joints span less (the H1-2's hip yaw: +-24 degrees) cannot follow such a target
and keep the foot still, so the solver either slides the foot or fights the fidelity terms
for many iterations. Here the targets are made reachable before the solve: on every frame
where a foot is in contact, the pelvis's yaw relative to that foot's heel-to-toe direction is
kept inside the robot's range (:func:`pipeline.retarget.shape.foot_yaw_ranges`, less a
margin) by turning the pelvis about the vertical through the human pelvis joint. Only the
pelvis frame and the hip joints move: the legs end where the human's feet are, and the upper
body keeps its targets (a torso or waist yaw joint takes the twist back).

All angles are yaw about the world vertical (Z-up), radians; foot regions in the order left
heel, left toe, right heel, right toe. The quality metrics are measured against the human's
untouched targets, so whatever the correction costs in fidelity is reported, not hidden.
"""

from __future__ import annotations

import numpy as np

from pipeline.retarget.targets import Targets, targets_from_joints
from pipeline.robots.model import RobotModel
from pipeline.rotations import axis_rotation
from pipeline.skeleton import JOINT_INDEX as J


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def foot_yaws(foot_points: np.ndarray) -> np.ndarray:
    """Yaw (T, 2) of each foot's heel-centroid-to-toe-centroid direction (left, right)."""
    centroids = foot_points.mean(axis=2)  # (T, 4, 3)
    d = centroids[:, 1::2, :2] - centroids[:, 0::2, :2]
    return np.arctan2(d[..., 1], d[..., 0])


def pelvis_twist(root_rot: np.ndarray, foot_points: np.ndarray, contacts: np.ndarray, foot_yaw: np.ndarray,
                 fps: float, margin: float = 0.05, smoothing_s: float = 0.2) -> np.ndarray:
    """The yaw (T,) to add to the pelvis so that every foot in contact (either region) is
    turned against it by no more than ``foot_yaw`` (2, 2) less ``margin`` allows. Per frame
    the smallest correction inside the feet's common interval (its middle where two feet
    allow none); frames without contact interpolate between their neighbours; then a moving
    average over ``smoothing_s`` seconds. ``root_rot`` (T, 3, 3): pelvis frames (columns
    forward, left, up); the pelvis heading is read from its left axis (the hip line), which
    stays horizontal when the person bends forward."""
    frames = len(root_rot)
    pelvis = np.arctan2(-root_rot[:, 0, 1], root_rot[:, 1, 1])  # from the hip line: sound when bent over
    relative = _wrap(foot_yaws(foot_points) - pelvis[:, None])  # (T, 2)
    in_contact = np.asarray(contacts, bool).reshape(frames, 2, 2).any(axis=2)
    low = np.where(in_contact, relative - (foot_yaw[:, 1] - margin), -np.inf).max(axis=1)
    high = np.where(in_contact, relative - (foot_yaw[:, 0] + margin), np.inf).min(axis=1)
    known = in_contact.any(axis=1)  # where low and high are finite
    if not known.any():
        return np.zeros(frames)
    low, high = np.where(known, low, 0.0), np.where(known, high, 0.0)
    delta = np.where(low <= high, np.clip(0.0, low, high), 0.5 * (low + high))
    t = np.arange(frames)
    delta = np.interp(t, t[known], delta[known])
    width = max(1, int(round(smoothing_s * fps)) // 2 * 2 + 1)
    padded = np.pad(delta, width // 2, mode="edge")
    return np.convolve(padded, np.full(width, 1.0 / width), mode="valid")


def twisted(robot: RobotModel, targets: Targets, delta: np.ndarray) -> Targets:
    """``targets`` with the pelvis frame and both hip joints turned by ``delta`` (T,) about the
    vertical through the pelvis joint; keypoints and bones follow."""
    turn = axis_rotation("z", delta)
    joints = targets.joints.copy()
    pelvis = joints[:, J["pelvis"]]
    for hip in (J["left_hip"], J["right_hip"]):
        joints[:, hip] = pelvis + np.einsum("tij,tj->ti", turn, joints[:, hip] - pelvis)
    return targets_from_joints(robot, targets.fps, joints, targets.foot_points, targets.contacts,
                               turn @ targets.root_rot)
