"""Foot contact regions for positional sources (BVH, ASF/AMC, joint arrays, synthetic).

Such sources have no mesh, so each foot gets a rigid sole model attached to its ankle and toe
(ball-of-foot) joints. Per frame a foot frame is built from the joints:

* ``x`` = unit(toe - ankle): the foot axis, pointing forward and, in flat stance, down by the
  *flat pitch* angle ``theta0``;
* ``y`` = unit(up x x): lateral, horizontal (the sole model does not roll the foot); when the foot
  axis is near vertical the knee defines it instead;
* ``z`` = x cross y.

In flat stance, ``f = cos(theta0) x + sin(theta0) z`` is horizontal-forward and
``u = -sin(theta0) x + cos(theta0) z`` is vertical. The sole is the plane ``ankle_height`` below
the ankle along ``-u``; each region is an 11 x 2 grid of points on it (22 points, like the
paper's 22 vertices per region):

* heel: centred ``heel_back`` behind the ankle, ``heel_length`` long, ``heel_width`` wide;
* toe: from ``toe_back`` behind to ``toe_forward`` ahead of the toe joint, ``toe_width`` wide.

``theta0`` is estimated per clip and foot as the median foot pitch over stationary frames (feet
are flat while planted); with too few such frames the documented default is used. All lengths
are metres, the frame is Z-up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.skeleton import JOINT_INDEX, POINTS_PER_REGION

_UP = np.array([0.0, 0.0, 1.0])
_ROWS = POINTS_PER_REGION // 2


@dataclass(frozen=True)
class SoleModel:
    """Sole geometry of an adult foot, in metres (defaults fit SMPL-proportioned adults)."""

    ankle_height: float = 0.08
    heel_back: float = 0.025
    heel_length: float = 0.06
    heel_width: float = 0.05
    toe_back: float = 0.03
    toe_forward: float = 0.05
    toe_width: float = 0.07
    default_flat_pitch_deg: float = 25.0
    stance_speed: float = 0.15
    min_stance_frames: int = 5


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def foot_pitch(ankle: np.ndarray, toe: np.ndarray) -> np.ndarray:
    """Angle (rad) by which the ankle->toe axis points below the horizontal, shape (...)."""
    axis = _unit(toe - ankle)
    return np.arcsin(np.clip(-axis[..., 2], -1.0, 1.0))


def estimate_flat_pitch(ankle: np.ndarray, toe: np.ndarray, fps: float, model: SoleModel) -> np.ndarray:
    """Flat-stance pitch ``theta0`` (rad) of each foot from a clip (ankle, toe: (T, F, 3)).

    Stationary frames are those where both the ankle and the toe move slower than
    ``model.stance_speed``; ``theta0`` is the median pitch over them, or the default when fewer
    than ``model.min_stance_frames`` frames qualify.
    """
    pitch = foot_pitch(ankle, toe)
    default = np.deg2rad(model.default_flat_pitch_deg)
    if ankle.shape[0] < 2:
        return np.full(ankle.shape[1], default)
    speed_a = np.linalg.norm(np.gradient(ankle, axis=0), axis=-1) * fps
    speed_t = np.linalg.norm(np.gradient(toe, axis=0), axis=-1) * fps
    still = (speed_a < model.stance_speed) & (speed_t < model.stance_speed)
    out = np.empty(ankle.shape[1])
    for f in range(ankle.shape[1]):
        sel = pitch[still[:, f], f]
        out[f] = np.median(sel) if sel.size >= model.min_stance_frames else default
    return out


def _grid(start: np.ndarray, stop: float | np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray]:
    """Along-foot offsets s (F, 22) and lateral offsets w (22,) of an 11 x 2 point grid."""
    s = np.linspace(0.0, 1.0, _ROWS)
    along = start[..., None] + (np.asarray(stop) - start)[..., None] * s
    along = np.repeat(along, 2, axis=-1)
    lateral = np.tile([-0.5 * width, 0.5 * width], _ROWS)
    return along, lateral


def foot_frames(ankle: np.ndarray, toe: np.ndarray, knee: np.ndarray) -> np.ndarray:
    """Foot frames (..., 3, 3) whose columns are x (foot axis), y (lateral) and z (see the module
    docstring), from ankle, toe and knee positions (..., 3)."""
    x = _unit(toe - ankle)
    lateral = np.cross(_UP, x)
    weak = np.linalg.norm(lateral, axis=-1, keepdims=True) < 0.2
    lateral = np.where(weak, np.cross(knee - ankle, x), lateral)
    y = _unit(lateral)
    return np.stack([x, y, np.cross(x, y)], axis=-1)


def sole_points(
    ankle: np.ndarray, toe: np.ndarray, knee: np.ndarray, flat_pitch: np.ndarray, model: SoleModel
) -> np.ndarray:
    """Heel and toe point sets (T, F, 2, 22, 3) of feet given their joints (each (T, F, 3)).

    ``flat_pitch`` (F,) is ``theta0`` per foot; region 0 is the heel, region 1 the toe.
    """
    frame = foot_frames(ankle, toe, knee)
    x, y, z = frame[..., 0], frame[..., 1], frame[..., 2]
    c, s = np.cos(flat_pitch)[:, None], np.sin(flat_pitch)[:, None]
    forward = c * x + s * z
    up = -s * x + c * z
    sole_origin = ankle - model.ankle_height * up
    ball = np.linalg.norm(toe - ankle, axis=-1) * np.cos(flat_pitch)  # (T, F)

    heel_c = -model.heel_back
    heel_s, heel_w = _grid(np.full_like(ball, heel_c - 0.5 * model.heel_length),
                           heel_c + 0.5 * model.heel_length, model.heel_width)
    toe_s, toe_w = _grid(ball - model.toe_back, ball + model.toe_forward, model.toe_width)

    def place(along: np.ndarray, side: np.ndarray) -> np.ndarray:
        return (sole_origin[..., None, :] + along[..., None] * forward[..., None, :]
                + side[:, None] * y[..., None, :])

    return np.stack([place(heel_s, heel_w), place(toe_s, toe_w)], axis=-3)


_LEFT = [JOINT_INDEX[n] for n in ("left_knee", "left_ankle", "left_foot")]
_RIGHT = [JOINT_INDEX[n] for n in ("right_knee", "right_ankle", "right_foot")]


def _foot_joints(joints: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Knees, ankles and toes (T, 2, 3) of the left and right foot."""
    j = joints.astype(np.float64)
    return (j[:, [_LEFT[0], _RIGHT[0]]], j[:, [_LEFT[1], _RIGHT[1]]], j[:, [_LEFT[2], _RIGHT[2]]])


def foot_points_from_joints(joints: np.ndarray, fps: float, model: SoleModel) -> np.ndarray:
    """Canonical foot point sets (T, 4, 22, 3) [LH, LT, RH, RT] from SMPL joints (T, 22, 3)."""
    knee, ankle, toe = _foot_joints(joints)
    pitch = estimate_flat_pitch(ankle, toe, fps, model)
    points = sole_points(ankle, toe, knee, pitch, model)  # (T, 2 feet, 2 regions, 22, 3)
    return points.reshape(joints.shape[0], 4, POINTS_PER_REGION, 3).astype(np.float32)


def carry_with_feet(points: np.ndarray, joints_before: np.ndarray, joints_after: np.ndarray) -> np.ndarray:
    """Foot points (T, 4, K, 3) moved rigidly with their feet when the joints change from
    ``joints_before`` to ``joints_after`` (both (T, 22, 3)): each foot's points keep their
    coordinates in the foot frame (ankle origin, :func:`foot_frames` axes)."""
    knee0, ankle0, toe0 = _foot_joints(joints_before)
    knee1, ankle1, toe1 = _foot_joints(joints_after)
    frames0, frames1 = foot_frames(ankle0, toe0, knee0), foot_frames(ankle1, toe1, knee1)
    feet = points.reshape(points.shape[0], 2, -1, 3).astype(np.float64)  # regions of a foot together
    # row vectors: local = (p - a0) F0, moved = local F1^T + a1, i.e. p -> a1 + F1 F0^T (p - a0)
    relative = frames0 @ np.swapaxes(frames1, -1, -2)
    moved = (feet - ankle0[:, :, None]) @ relative + ankle1[:, :, None]
    return moved.reshape(points.shape).astype(points.dtype)
