"""World-frame conventions and the one conversion between them.

The pipeline's canonical world frame is **Z-up, metres**, the frame of MuJoCo and the robots:
a body in its rest pose faces +X with its left side towards +Y.

SMPL, SMPL-X, Anny, BVH (CMU, LAFAN1), Acclaim ASF/AMC and HumanML3D data are **Y-up**: the rest
pose faces +Z with the left side towards +X. The proper rotation ``(x, y, z) -> (z, x, y)`` maps
that frame onto ours (forward +Z -> +X, left +X -> +Y, up +Y -> +Z). Readers call
:func:`to_z_up` once, at the edge; nothing downstream sees another frame.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

UpAxis = Literal["y", "z"]

#: Rotation taking Y-up vectors (SMPL convention) to Z-up vectors (robot convention).
Y_UP_TO_Z_UP = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def up_rotation(up_axis: UpAxis) -> np.ndarray:
    """The rotation (3, 3) that maps a frame with the given up axis onto the Z-up world frame."""
    if up_axis == "z":
        return np.eye(3)
    if up_axis == "y":
        return Y_UP_TO_Z_UP
    raise ValueError(f"unsupported up axis {up_axis!r}; expected 'y' or 'z'")


def to_z_up(points: np.ndarray, up_axis: UpAxis) -> np.ndarray:
    """Points (..., 3) expressed in the Z-up world frame."""
    return np.asarray(points) @ up_rotation(up_axis).T


def rotations_to_z_up(matrices: np.ndarray, up_axis: UpAxis) -> np.ndarray:
    """World-frame rotation matrices (..., 3, 3) re-expressed in the Z-up frame (``C R C^T``).

    A global joint rotation relative to the Y-up rest pose becomes the same physical rotation
    relative to the Z-up rest pose.
    """
    c = up_rotation(up_axis)
    return c @ np.asarray(matrices) @ c.T
