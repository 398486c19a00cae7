"""A procedural human body (Z-up, metres): proportions, leg inverse kinematics, upper body.

The body is an SMPL-proportioned adult scaled by ``scale`` (1.0 is about 1.75 m tall). Frames:
the body's heading ``psi`` gives forward ``f = (cos psi, sin psi, 0)`` and left
``l = (-sin psi, cos psi, 0)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.rotations import cross, dot
from pipeline.skeleton import JOINT_INDEX, NUM_JOINTS


@dataclass(frozen=True)
class Proportions:
    """Segment lengths (m) of a body of the given scale."""

    scale: float = 1.0

    def __getattr__(self, name: str) -> float:
        base = _BASE_LENGTHS.get(name)
        if base is None:
            raise AttributeError(name)
        return base * self.scale


_BASE_LENGTHS = {
    "hip_lateral": 0.085, "hip_drop": 0.08, "thigh": 0.40, "shin": 0.40, "spine1": 0.11,
    "spine2": 0.13, "spine3": 0.055, "neck": 0.21, "head": 0.10, "collar_lateral": 0.07,
    "collar_up": 0.09, "shoulder_lateral": 0.11, "upper_arm": 0.27, "forearm": 0.25,
    "ball_forward": 0.13,
}


def heading_axes(psi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forward and left unit vectors (T, 3) of headings ``psi`` (rad)."""
    zero = np.zeros_like(psi)
    forward = np.stack([np.cos(psi), np.sin(psi), zero], -1)
    left = np.stack([-np.sin(psi), np.cos(psi), zero], -1)
    return forward, left


def rotate_about(v: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues rotation of vectors v (T, 3) about unit axes (T, 3) by angles (T,)."""
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    return v * c + cross(axis, v) * s + axis * dot(axis, v)[..., None] * (1 - c)


def knee_positions(hip: np.ndarray, ankle: np.ndarray, bend_dir: np.ndarray, thigh: float,
                   shin: float) -> np.ndarray:
    """Two-bone inverse kinematics: knees (T, 3) for hips and ankles (T, 3), bending towards
    ``bend_dir`` (T, 3). Targets out of reach give a straight leg pointing at the target."""
    axis = ankle - hip
    dist = np.linalg.norm(axis, axis=-1, keepdims=True)
    e = axis / np.maximum(dist, 1e-9)
    d = np.clip(dist, abs(thigh - shin) + 1e-6, thigh + shin - 1e-6)
    along = (thigh**2 - shin**2 + d**2) / (2 * d)
    radius = np.sqrt(np.maximum(thigh**2 - along**2, 0.0))
    n = bend_dir - e * dot(bend_dir, e)[..., None]
    n = n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-9)
    return hip + along * e + radius * n


def max_pelvis_height(pelvis_xy: np.ndarray, left: np.ndarray, ankles: list[np.ndarray],
                      body: Proportions, margin: float = 0.995) -> np.ndarray:
    """Highest pelvis (T,) at which both hips still reach their ankles (legs at ``margin`` of
    full extension)."""
    reach = margin * (body.thigh + body.shin)
    limit = np.full(pelvis_xy.shape[0], np.inf)
    for ankle, side in zip(ankles, (1.0, -1.0)):
        hip_xy = pelvis_xy + side * body.hip_lateral * left[:, :2]
        horiz = np.linalg.norm(hip_xy - ankle[:, :2], axis=-1)
        vertical = np.sqrt(np.maximum(reach**2 - horiz**2, 0.0))
        limit = np.minimum(limit, ankle[:, 2] + vertical + body.hip_drop)
    return limit


def smooth_below(height: np.ndarray, window: int) -> np.ndarray:
    """A smooth curve never above ``height``: a running minimum, then a running mean, both over
    ``2 * window + 1`` samples (each mean only averages minima that include the sample itself)."""
    if window <= 0:
        return height
    padded = np.pad(height, window, mode="edge")
    stack = np.lib.stride_tricks.sliding_window_view(padded, 2 * window + 1)
    eroded = np.pad(stack.min(axis=-1), window, mode="edge")
    return np.lib.stride_tricks.sliding_window_view(eroded, 2 * window + 1).mean(axis=-1)


@dataclass
class UpperBody:
    """Per-frame upper-body controls (all (T,) radians unless noted).

    ``lean``: forward pitch of the torso; ``roll``: sideways tilt; ``twist``: torso yaw relative
    to the heading; ``shoulder_flex`` / ``shoulder_abduct`` / ``elbow_flex``: (T, 2) for the left
    and right arm (flexion swings the arm forward, abduction out to the side).
    """

    lean: np.ndarray
    roll: np.ndarray
    twist: np.ndarray
    shoulder_flex: np.ndarray
    shoulder_abduct: np.ndarray
    elbow_flex: np.ndarray

    @staticmethod
    def neutral(frames: int) -> UpperBody:
        z = np.zeros(frames)
        arms = np.zeros((frames, 2))
        return UpperBody(z, z.copy(), z.copy(), arms.copy(), np.full((frames, 2), 0.12),
                         np.full((frames, 2), 0.25))


def assemble(pelvis: np.ndarray, heading: np.ndarray, upper: UpperBody, ankles: list[np.ndarray],
             toes: list[np.ndarray], body: Proportions) -> np.ndarray:
    """SMPL joints (T, 22, 3) from the pelvis, heading, upper-body controls and foot joints."""
    frames = pelvis.shape[0]
    joints = np.empty((frames, NUM_JOINTS, 3))
    forward, left = heading_axes(heading)
    up = np.broadcast_to([0.0, 0.0, 1.0], (frames, 3))
    j = JOINT_INDEX
    joints[:, j["pelvis"]] = pelvis
    hips = [pelvis + side * body.hip_lateral * left - body.hip_drop * up for side in (1.0, -1.0)]
    for k, side in enumerate(("left", "right")):
        bend = forward + 0.6 * (toes[k] - ankles[k]) / body.ball_forward
        joints[:, j[f"{side}_hip"]] = hips[k]
        joints[:, j[f"{side}_knee"]] = knee_positions(hips[k], ankles[k], bend, body.thigh, body.shin)
        joints[:, j[f"{side}_ankle"]] = ankles[k]
        joints[:, j[f"{side}_foot"]] = toes[k]
    # torso frame: heading + twist, then lean (about left) and roll (about forward)
    t_fwd, t_left = heading_axes(heading + upper.twist)
    t_up = rotate_about(up.copy(), t_left, upper.lean)
    t_fwd = rotate_about(t_fwd, t_left, upper.lean)
    t_up = rotate_about(t_up, t_fwd, upper.roll)
    t_left = cross(t_up, t_fwd)
    spine1 = pelvis + body.spine1 * t_up
    spine2 = spine1 + body.spine2 * t_up
    spine3 = spine2 + body.spine3 * t_up
    neck = spine3 + body.neck * t_up
    joints[:, j["spine1"]], joints[:, j["spine2"]], joints[:, j["spine3"]] = spine1, spine2, spine3
    joints[:, j["neck"]] = neck
    joints[:, j["head"]] = neck + body.head * t_up + 0.02 * body.scale * t_fwd
    for k, (side, sign) in enumerate((("left", 1.0), ("right", -1.0))):
        collar = spine3 + sign * body.collar_lateral * t_left + body.collar_up * t_up
        shoulder = collar + sign * body.shoulder_lateral * t_left
        # arm hanging down, swung forward (flexion about the lateral axis) and out (abduction)
        arm = rotate_about(-t_up, t_left, -upper.shoulder_flex[:, k])
        arm = rotate_about(arm, t_fwd, sign * upper.shoulder_abduct[:, k])
        hinge = cross(arm, t_left)
        hinge = np.where(np.linalg.norm(hinge, axis=-1, keepdims=True) < 1e-6, t_fwd, hinge)
        hinge = hinge / np.linalg.norm(hinge, axis=-1, keepdims=True)
        forearm = rotate_about(arm, cross(arm, hinge), upper.elbow_flex[:, k])
        elbow = shoulder + body.upper_arm * arm
        joints[:, j[f"{side}_collar"]] = collar
        joints[:, j[f"{side}_shoulder"]] = shoulder
        joints[:, j[f"{side}_elbow"]] = elbow
        joints[:, j[f"{side}_wrist"]] = elbow + body.forearm * forearm
    return joints
