"""Rotation conversions, vectorised over any leading dimensions.

Conventions used everywhere in the pipeline:

* Quaternions are **wxyz** (scalar first), as in MuJoCo and Pinocchio's ``coeffs`` reordered.
  scipy uses xyzw: convert with :func:`wxyz_to_xyzw` / :func:`xyzw_to_wxyz` at the edges only.
* Rotation matrices act on column vectors: ``v_world = R @ v_local``.
* Rotation vectors (axis-angle) are ``axis * angle`` in radians, as in SMPL / SMPL-X parameters.
* Euler angles follow the BVH / Acclaim convention: for an axis sequence ``"ZYX"`` the matrix is
  ``Rz(a0) @ Ry(a1) @ Rx(a2)``, i.e. intrinsic rotations applied in the listed order.
"""

from __future__ import annotations

import numpy as np

_EPS = 1e-12


def vector_norm(v: np.ndarray, keepdims: bool = False) -> np.ndarray:
    """Euclidean norms of real float32 or float64 vectors along the last axis, for vectors of
    one to seven components (the solver's 2, 3 and 4): ``np.linalg.norm(v, axis=-1)`` bit for
    bit, the squares summed first to last as numpy sums fewer than eight (checked for the
    installed numpy by ``tests/test_rotations.py``; from eight on numpy sums pairwise). Written
    out, it skips the row-by-row reduction numpy runs along so short a last axis, which costs
    more than the arithmetic on arrays of many vectors."""
    v = np.asarray(v)
    squares = v[..., 0] * v[..., 0]
    for k in range(1, v.shape[-1]):
        squares += v[..., k] * v[..., k]
    out = np.sqrt(squares)
    return out[..., None] if keepdims else out


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(vector_norm(v, keepdims=True), _EPS)


_AXIS = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}


def axis_rotation(axis: str, angle: np.ndarray) -> np.ndarray:
    """Matrices (..., 3, 3) of right-handed rotations by ``angle`` (radians) about x, y or z."""
    if axis not in _AXIS:
        raise ValueError(f"unknown rotation axis {axis!r}; expected 'x', 'y' or 'z'")
    angle = np.asarray(angle, dtype=np.float64)
    i, j = _AXIS[axis]
    k = 3 - i - j
    out = np.zeros(angle.shape + (3, 3))
    c, s = np.cos(angle), np.sin(angle)
    out[..., k, k] = 1.0
    out[..., i, i] = c
    out[..., j, j] = c
    out[..., i, j] = -s
    out[..., j, i] = s
    return out


def euler_to_matrix(angles: np.ndarray, order: str) -> np.ndarray:
    """Matrices (..., 3, 3) from Euler angles (..., len(order)) in radians.

    ``order`` lists the axes as they appear in a BVH ``CHANNELS`` line or an Acclaim ``axis``/``dof``
    field, e.g. ``"ZYX"``; the result is ``R_order[0] @ R_order[1] @ ...``.
    """
    angles = np.asarray(angles, dtype=np.float64)
    out = np.zeros(angles.shape[:-1] + (3, 3))
    out[..., [0, 1, 2], [0, 1, 2]] = 1.0
    return rotate_by_euler(out, angles, order)


def rotate_by_euler(matrices: np.ndarray, angles: np.ndarray, order: str) -> np.ndarray:
    """``matrices @ euler_to_matrix(angles, order)`` for float64 matrices (..., 3, 3), computed in
    place and returned: each axis rotation mixes two columns (``M @ R_x(a)`` turns columns y and
    z), so no 3 x 3 product is formed."""
    if matrices.dtype != np.float64:
        raise TypeError(f"rotate_by_euler turns float64 matrices in place, not {matrices.dtype}")
    angles = np.asarray(angles, dtype=np.float64)
    if angles.shape[-1] != len(order):
        raise ValueError(f"{angles.shape[-1]} angles given for axis order {order!r}")
    unknown = sorted(set(order.lower()) - set(_AXIS))
    if unknown:
        raise ValueError(f"unknown rotation axis {unknown[0]!r} in {order!r}; expected 'x', 'y' or 'z'")
    for k, axis in enumerate(order.lower()):
        i, j = _AXIS[axis]
        c, s = np.cos(angles[..., k, None]), np.sin(angles[..., k, None])
        first, second = matrices[..., i].copy(), matrices[..., j]
        matrices[..., i] = c * first + s * second
        matrices[..., j] = c * second - s * first
    return matrices


def rotate_vector(matrices: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``matrices @ vector`` for matrices (..., 3, 3) and one vector (3,), as a sum of scaled
    columns (several times faster than ``matmul``'s loop over small matrices)."""
    return matrices[..., 0] * vector[0] + matrices[..., 1] * vector[1] + matrices[..., 2] * vector[2]


def _components(v: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three components of vectors whose components lie along ``axis`` (0 or -1), as views."""
    if axis not in (0, -1):
        raise ValueError(f"vector components along axis 0 or -1, not {axis}")
    return (v[0], v[1], v[2]) if axis == 0 else (v[..., 0], v[..., 1], v[..., 2])


def cross(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    """Cross products of 3-vectors whose components lie along ``axis`` (-1: (..., 3), as
    ``np.cross``, bit for bit; 0: component first, (3, ...)), broadcast. Written out, it skips
    the axis moves ``np.cross`` makes on every call, which cost more than the products on
    arrays of a few thousand vectors."""
    (a0, a1, a2), (b0, b1, b2) = (_components(v, axis) for v in (a, b))
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=axis)


def dot(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    """Dot products of 3-vectors whose components lie along ``axis`` (-1 or 0, as in
    :func:`cross`), summed in ``np.sum``'s order (bit for bit)."""
    (a0, a1, a2), (b0, b1, b2) = (_components(v, axis) for v in (a, b))
    return a0 * b0 + a1 * b1 + a2 * b2


def times_constant(matrices: np.ndarray, constant: np.ndarray) -> np.ndarray:
    """``matrices @ constant`` for matrices (..., k, 3) and one (3, n) matrix, as one 2-D product
    over all rows (``matmul`` with a broadcast constant loops over the small matrices)."""
    matrices = np.asarray(matrices)
    rows = np.ascontiguousarray(matrices).reshape(-1, matrices.shape[-1])
    return (rows @ constant).reshape(matrices.shape[:-1] + (constant.shape[-1],))


def matrix_to_euler(matrix: np.ndarray, order: str) -> np.ndarray:
    """Euler angles (..., 3) in radians with ``euler_to_matrix(angles, order) == matrix``
    (``order`` of three distinct axes, as in a BVH ``CHANNELS`` line)."""
    import warnings

    from scipy.spatial.transform import Rotation

    flat = np.asarray(matrix, dtype=np.float64).reshape(-1, 3, 3)
    with warnings.catch_warnings():  # at gimbal lock the angles still give the matrix back
        warnings.filterwarnings("ignore", message="Gimbal lock detected")
        angles = Rotation.from_matrix(flat).as_euler(order.upper())  # upper case: intrinsic, R = R0 R1 R2
    return angles.reshape(np.shape(matrix)[:-2] + (3,))


def rotvec_to_matrix(rotvec: np.ndarray) -> np.ndarray:
    """Rodrigues' formula: matrices (..., 3, 3) from rotation vectors (..., 3) in radians."""
    return quat_to_matrix(rotvec_to_quat(rotvec))


def matrix_to_rotvec(matrix: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3), angle in [0, pi] (rad), of rotation matrices (..., 3, 3):
    ``angle = atan2(|v|, (trace - 1) / 2)`` with ``v`` the skew part (``sin(angle)`` times the
    axis), as accurate as :func:`matrix_to_quat` then :func:`quat_to_rotvec` and several times
    faster. Near a half turn the skew part vanishes and loses the axis, so rotations of more
    than 120 degrees go through the quaternion."""
    m = np.asarray(matrix, dtype=np.float64)
    skew = 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]],
                          axis=-1)
    cos = 0.5 * (m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2] - 1.0)
    sin = vector_norm(skew)
    angle = np.arctan2(sin, cos)
    small = sin < 1e-9
    out = skew * np.where(small, 1.0, angle / np.where(small, 1.0, sin))[..., None]
    far = cos < -0.5
    if far.any():
        out[far] = quat_to_rotvec(matrix_to_quat(m[far]))
    return out


def rotvec_to_quat(rotvec: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) wxyz from rotation vectors (..., 3); exact and NaN-free at 0."""
    rotvec = np.asarray(rotvec, dtype=np.float64)
    angle = vector_norm(rotvec, keepdims=True)
    half = 0.5 * angle
    # sin(half)/angle, with its Taylor expansion near zero
    small = angle < 1e-6
    scale = np.where(small, 0.5 - angle**2 / 48.0, np.sin(half) / np.where(small, 1.0, angle))
    return np.concatenate([np.cos(half), rotvec * scale], axis=-1)


def quat_to_rotvec(quat: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) with angle in [0, pi] from quaternions (..., 4) wxyz."""
    q = quat_normalize(np.asarray(quat, dtype=np.float64))
    q = np.where(q[..., :1] < 0.0, -q, q)
    w, xyz = q[..., :1], q[..., 1:]
    sin_half = vector_norm(xyz, keepdims=True)
    angle = 2.0 * np.arctan2(sin_half, w)
    small = sin_half < 1e-9
    scale = np.where(small, 2.0 / np.maximum(w, _EPS), angle / np.where(small, 1.0, sin_half))
    return xyz * scale


def quat_normalize(quat: np.ndarray) -> np.ndarray:
    """Quaternions scaled to unit norm."""
    return _unit(np.asarray(quat, dtype=np.float64))


def quat_to_matrix(quat: np.ndarray) -> np.ndarray:
    """Matrices (..., 3, 3) from quaternions (..., 4) wxyz (normalised first)."""
    w, x, y, z = np.moveaxis(quat_normalize(quat), -1, 0)
    out = np.empty(w.shape + (3, 3))
    out[..., 0, 0], out[..., 0, 1], out[..., 0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    out[..., 1, 0], out[..., 1, 1], out[..., 1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    out[..., 2, 0], out[..., 2, 1], out[..., 2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    return out


def matrix_to_quat(matrix: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) wxyz with w >= 0 from rotation matrices (..., 3, 3).

    Uses the numerically stable branch per element (largest diagonal term), vectorised.
    """
    m = np.asarray(matrix, dtype=np.float64)
    shape = m.shape[:-2]
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = m.reshape(-1, 9).T
    trace = m00 + m11 + m22
    candidates = np.empty((4, 4, trace.size))  # branch, component, element
    candidates[0] = (1 + trace, m21 - m12, m02 - m20, m10 - m01)
    candidates[1] = (m21 - m12, 1 + m00 - m11 - m22, m01 + m10, m02 + m20)
    candidates[2] = (m02 - m20, m01 + m10, 1 - m00 + m11 - m22, m12 + m21)
    candidates[3] = (m10 - m01, m02 + m20, m12 + m21, 1 - m00 - m11 + m22)
    best = np.argmax(np.stack([trace, m00, m11, m22]), axis=0)
    q = candidates[best, :, np.arange(trace.size)]  # (N, 4)
    q /= vector_norm(q, keepdims=True)
    q = np.where(q[:, :1] < 0.0, -q, q)
    return q.reshape(shape + (4,))


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a * b`` of wxyz quaternions (the rotation ``b`` then ``a``)."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a, dtype=np.float64), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, dtype=np.float64), -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_conjugate(quat: np.ndarray) -> np.ndarray:
    """Inverse of unit wxyz quaternions."""
    return np.asarray(quat, dtype=np.float64) * np.array([1.0, -1.0, -1.0, -1.0])


def quat_make_continuous(quat: np.ndarray, axis: int = 0) -> np.ndarray:
    """Flip quaternion signs along ``axis`` (time) so consecutive samples lie in one hemisphere.

    ``q`` and ``-q`` are the same rotation; component-wise filtering or interpolation is only
    meaningful once neighbouring samples agree in sign.
    """
    q = np.moveaxis(np.array(quat, dtype=np.float64), axis, 0)
    if q.shape[0] > 1:
        flips = np.sum(q[1:] * q[:-1], axis=-1) < 0.0
        sign = np.where(np.cumsum(flips, axis=0) % 2 == 1, -1.0, 1.0)
        q[1:] *= sign[..., None]
    return np.moveaxis(q, 0, axis)


def wxyz_to_xyzw(quat: np.ndarray) -> np.ndarray:
    """Reorder wxyz (MuJoCo, this pipeline) to xyzw (scipy, PHUMA release files)."""
    return np.asarray(quat)[..., [1, 2, 3, 0]]


def xyzw_to_wxyz(quat: np.ndarray) -> np.ndarray:
    """Reorder xyzw (scipy, PHUMA release files) to wxyz (MuJoCo, this pipeline)."""
    return np.asarray(quat)[..., [3, 0, 1, 2]]
