"""Low-pass noise filtering (paper 4.1.2): zero-phase 4th-order Butterworth, applied per clip.

* Root translation at ``root_cutoff_hz`` (3 Hz), global orientation and body pose at
  ``pose_cutoff_hz`` (6 Hz), at the clip's rate (30 Hz).
* SMPL-parameter clips: ``transl`` is filtered as a position signal; ``global_orient`` and every
  ``body_pose`` joint are filtered as sign-continuous quaternions
  (:func:`pipeline.signal.lowpass_quaternions`), never as raw axis-angle components; the body
  is then re-posed from the filtered parameters.
* Positional clips: the pelvis trajectory is the root translation; the other joints are filtered
  relative to the pelvis, ``LP_root(pelvis) + LP_pose(j - pelvis)``, and the foot points are
  the clip's sole on the filtered joints (:class:`pipeline.foot_geometry.Sole`), so the sole
  keeps its shape and stays where the feet are.
* Clips of ``min_frames`` frames or fewer are returned unfiltered (too short to pad).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from pipeline.body_models.base import PosedBody
from pipeline.motion import HumanMotion, SmplParams
from pipeline.rotations import quat_to_rotvec, rotvec_to_quat
from pipeline.signal import lowpass, lowpass_quaternions
from pipeline.skeleton import PELVIS

PoseFn = Callable[[SmplParams], PosedBody]


@dataclass(frozen=True)
class FilterConfig:
    root_cutoff_hz: float = 3.0
    pose_cutoff_hz: float = 6.0
    order: int = 4
    min_frames: int = 15


def filter_params(params: SmplParams, fps: float, cfg: FilterConfig) -> SmplParams:
    """SMPL parameters with translation and rotations low-passed (see module docstring)."""
    rot = np.concatenate([params.global_orient[:, None], params.body_pose], axis=1)
    rot = quat_to_rotvec(lowpass_quaternions(rotvec_to_quat(rot), cfg.pose_cutoff_hz, fps, cfg.order))
    return SmplParams(
        transl=lowpass(params.transl, cfg.root_cutoff_hz, fps, cfg.order),
        global_orient=rot[:, 0], body_pose=rot[:, 1:], betas=params.betas,
        gender=params.gender, up_axis=params.up_axis,
    )


def filter_points(points: np.ndarray, pelvis: np.ndarray, fps: float, cfg: FilterConfig) -> np.ndarray:
    """Points (T, ..., 3) filtered as pelvis trajectory (root cutoff) + pelvis-relative offsets
    (pose cutoff)."""
    shape = points.shape
    rel = (points - pelvis.reshape((shape[0],) + (1,) * (len(shape) - 2) + (3,))).reshape(shape[0], -1)
    root = lowpass(pelvis, cfg.root_cutoff_hz, fps, cfg.order)
    rel = lowpass(rel, cfg.pose_cutoff_hz, fps, cfg.order).reshape(shape)
    return rel + root.reshape((shape[0],) + (1,) * (len(shape) - 2) + (3,))


def filter_motion(motion: HumanMotion, cfg: FilterConfig, pose_fn: PoseFn | None = None) -> HumanMotion:
    """The clip low-passed. SMPL-parameter clips need ``pose_fn`` (the body model that posed
    them) to re-pose; positional clips are filtered point-wise."""
    if motion.num_frames <= cfg.min_frames:
        return motion
    if motion.params is not None:
        if pose_fn is None:
            raise ValueError(f"{motion.source_file}: filtering SMPL parameters needs the body model")
        params = filter_params(motion.params, motion.fps, cfg)
        posed = pose_fn(params)
        return motion.replace(joints=posed.joints, mesh_points=posed.foot_points,
                              global_rot=posed.global_rot, params=params)
    if motion.sole is None:
        raise ValueError(f"{motion.source_file}: a positional clip needs its sole model to be filtered")
    pelvis = motion.joints[:, PELVIS].astype(np.float64)
    global_rot = motion.global_rot
    if global_rot is not None:
        global_rot = lowpass_quaternions(global_rot, cfg.pose_cutoff_hz, motion.fps, cfg.order)
        global_rot = global_rot.astype(np.float32)
    joints = filter_points(motion.joints, pelvis, motion.fps, cfg).astype(np.float32)
    return motion.replace(joints=joints, global_rot=global_rot)  # the sole follows the joints
