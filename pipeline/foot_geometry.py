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
are flat while planted); with too few such frames the documented default is used. Curation may
then move each region down by a per-clip offset (:mod:`pipeline.curation.sole_calibration`).
A clip's :class:`Sole` (the model, ``theta0`` per foot, the offsets) makes its foot points a
pure function of its joints: the tables store the sole, not the 264 numbers per frame, and a
clip derives its points when they are first read (:class:`pipeline.motion.HumanMotion`). All
lengths are metres, the frame is Z-up.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from pipeline.rotations import cross, dot
from pipeline.skeleton import JOINT_INDEX, NUM_REGIONS, POINTS_PER_REGION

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


def _grid(model: SoleModel) -> tuple[np.ndarray, np.ndarray]:
    """Along-foot offsets (2, 22) from each region's base point (heel: the sole origin below the
    ankle; toe: the ball, ``ball`` ahead of it) and lateral offsets (2, 22) of the two regions'
    11 x 2 point grids (m)."""
    rows = np.repeat(np.linspace(0.0, 1.0, _ROWS), 2)
    heel_start = -model.heel_back - 0.5 * model.heel_length
    along = np.stack([heel_start + model.heel_length * rows,
                      -model.toe_back + (model.toe_back + model.toe_forward) * rows])
    lateral = np.stack([np.tile([-0.5 * model.heel_width, 0.5 * model.heel_width], _ROWS),
                        np.tile([-0.5 * model.toe_width, 0.5 * model.toe_width], _ROWS)])
    return along, lateral


def foot_axes(
    ankle: np.ndarray, toe: np.ndarray, knee: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The foot frame's axes x (foot axis), y (lateral) and z (see the module docstring) of feet
    given by ankle, toe and knee positions (3, ...), **component first**, each (3, ...); and the
    ankle-to-toe length (...). Component-first arrays make every step one operation over all
    frames with a long inner loop, where (..., 3) arrays loop over three numbers at a time."""
    axis = toe - ankle
    length = np.sqrt(dot(axis, axis, axis=0))
    x = axis / np.maximum(length, 1e-12)
    lateral = np.stack([-x[1], x[0], np.zeros_like(x[0])])  # up x x: horizontal
    norm = np.sqrt(dot(lateral, lateral, axis=0))
    weak = norm < 0.2  # foot axis near vertical: the knee gives the lateral direction
    if weak.any():
        lateral[:, weak] = cross(knee[:, weak] - ankle[:, weak], x[:, weak], axis=0)
        norm = np.sqrt(dot(lateral, lateral, axis=0))
    y = lateral / np.maximum(norm, 1e-12)
    return x, y, cross(x, y, axis=0), length


def sole_points(
    ankle: np.ndarray, toe: np.ndarray, knee: np.ndarray, flat_pitch: np.ndarray, offsets: np.ndarray,
    model: SoleModel,
) -> np.ndarray:
    """Heel and toe point sets (T, F, 2, 22, 3) float32 of feet given their joints, each
    **component first and foot first**, (3, F, T) float64 with frames innermost (as
    :func:`foot_joints` gives them: numpy lays a result out as its operands are, so every array
    here keeps long inner loops over frames).

    ``flat_pitch`` (F,) is ``theta0`` per foot; ``offsets`` (F, 2) m move each region's points
    down; region 0 is the heel, region 1 the toe. The foot frames and each region's base point
    are computed in float64, each point ``base + along * forward + lateral * y`` in float32 in
    place (half the bytes of float64 temporaries, for the 264 numbers per frame that make the
    bulk of the work), frame by frame: a frame's points do not depend on the other frames, bit
    for bit.
    """
    x, y, z, length = foot_axes(ankle, toe, knee)
    c, s = np.cos(flat_pitch)[:, None], np.sin(flat_pitch)[:, None]
    forward = c * x + s * z
    origin = ankle - model.ankle_height * (c * z - s * x)  # the sole, ankle_height below along -up
    ball = origin + (length * c) * forward  # under the toe joint
    along, lateral = _grid(model)
    origin[2] -= offsets[:, 0, None]
    ball[2] -= offsets[:, 1, None]
    forward, y = forward.astype(np.float32), y.astype(np.float32)
    out = np.empty((2, POINTS_PER_REGION, 3) + ankle.shape[1:], np.float32)  # (region, point, xyz, F, T)
    spread = np.empty_like(out[0])
    for region, base in enumerate((origin, ball)):
        np.multiply(along[region, :, None, None, None].astype(np.float32), forward, out=out[region])
        out[region] += base.astype(np.float32)
        np.multiply(lateral[region, :, None, None, None].astype(np.float32), y, out=spread)
        out[region] += spread
    return np.ascontiguousarray(out.transpose(4, 3, 0, 1, 2))


_FEET = np.array([[JOINT_INDEX[f"{side}_{joint}"] for side in ("left", "right")]
                  for joint in ("knee", "ankle", "foot")])


def foot_joints(joints: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Knees, ankles and toes of the left and right foot of SMPL joints (T, 22, 3), each
    component first and foot first: (3, 2, T) float64, frames innermost (views of one C-ordered
    array)."""
    feet = np.ascontiguousarray(joints[:, _FEET].transpose(3, 1, 2, 0), dtype=np.float64)  # (3, 3 joints, 2, T)
    return feet[:, 0], feet[:, 1], feet[:, 2]


@dataclass(frozen=True)
class Sole:
    """The sole of one clip: the ``model``, the flat pitch ``theta0`` (rad) of each foot
    (``flat_pitch`` (2,): left, right) and how far each region's points are moved down
    (``offsets`` (4,) m, LH, LT, RH, RT; 0 for a region not calibrated)."""

    model: SoleModel
    flat_pitch: np.ndarray
    offsets: np.ndarray = field(default_factory=lambda: np.zeros(NUM_REGIONS))

    def calibrated(self, offsets: np.ndarray) -> Sole:
        """The sole with its regions moved down by ``offsets`` (4,) m more (NaN: a region not
        calibrated, not moved)."""
        return dataclasses.replace(self, offsets=self.offsets + np.nan_to_num(np.asarray(offsets, np.float64)))

    def points(self, joints: np.ndarray) -> np.ndarray:
        """Foot point sets (T, 4, 22, 3) float32 [LH, LT, RH, RT] of SMPL joints (T, 22, 3)
        (Z-up, metres), frame by frame."""
        knee, ankle, toe = foot_joints(joints)
        points = sole_points(ankle, toe, knee, self.flat_pitch, self.offsets.reshape(2, 2), self.model)
        return points.reshape(joints.shape[0], NUM_REGIONS, POINTS_PER_REGION, 3)


def fit_sole(joints: np.ndarray, fps: float, model: SoleModel) -> Sole:
    """The sole of a clip of SMPL joints (T, 22, 3) at ``fps``: ``model`` with each foot's flat
    pitch estimated from the clip (:func:`estimate_flat_pitch`), no offsets."""
    _, ankle, toe = foot_joints(joints)
    return Sole(model, estimate_flat_pitch(ankle.T, toe.T, fps, model))
