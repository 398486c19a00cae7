"""The interface every body model implements, and the parts they share.

A body model turns SMPL-family parameters (:class:`pipeline.motion.SmplParams`) into the
canonical per-frame quantities: the 22 SMPL joint positions, the 4 x 22 foot-region points and
each joint's global rotation, all in the Z-up world frame.

Body models work in their native Y-up model frame (rest pose facing +Z, left +X). The parameters'
world frame is the source's (``params.up_axis``): for SMPL-X, Motion-X and PHUMA files it equals
the model frame (Y-up); AMASS's root orientation already stands the body up in a Z-up world.
:func:`pipeline.frames.to_z_up` converts positions and
:func:`canonical_global_rotations` rotations, once, inside each model's ``pose``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pipeline.frames import up_rotation
from pipeline.motion import SmplParams
from pipeline.rotations import matrix_to_quat, rotvec_to_matrix
from pipeline.skeleton import SMPL_PARENTS


@dataclass(frozen=True)
class PosedBody:
    """Body model output, Z-up metres: joints (T, 22, 3), foot_points (T, 4, 22, 3),
    global_rot (T, 22, 4) wxyz relative to the canonical rest pose (T-pose facing +X)."""

    joints: np.ndarray
    foot_points: np.ndarray
    global_rot: np.ndarray


class BodyModel(Protocol):
    name: str

    def pose(self, params: SmplParams) -> PosedBody:
        """Pose the body for every frame of ``params``."""


def smpl_global_rotations(global_orient: np.ndarray, body_pose: np.ndarray) -> np.ndarray:
    """World rotations (T, 22, 3, 3) of the SMPL joints: ``G_k = G_parent(k) @ R_k``."""
    local = rotvec_to_matrix(np.concatenate([global_orient[:, None], body_pose], axis=1))
    world = np.empty_like(local)
    for k, parent in enumerate(SMPL_PARENTS):
        world[:, k] = local[:, k] if parent < 0 else world[:, parent] @ local[:, k]
    return world


def canonical_global_rotations(params: SmplParams) -> np.ndarray:
    """Global joint rotations (T, 22, 4) wxyz in the Z-up world, relative to the canonical rest
    pose: ``C_w G C_y^T`` with ``G`` from :func:`smpl_global_rotations`, ``C_w`` the params'
    world frame -> Z-up and ``C_y`` the Y-up model frame -> Z-up (shared by every body model,
    since SMPL, SMPL-X and Anny's soma rig all rest in the same T-pose frame)."""
    world = smpl_global_rotations(params.global_orient, params.body_pose)
    c_world, c_model = up_rotation(params.up_axis), up_rotation("y")
    return matrix_to_quat(c_world @ world @ c_model.T).astype(np.float32)
