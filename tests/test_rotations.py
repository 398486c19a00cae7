import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pipeline import rotations as R


@pytest.fixture()
def rng():
    return np.random.default_rng(0)


def test_quaternion_conversions_match_scipy_with_reordering(rng):
    rotvec = rng.normal(size=(200, 3)) * 1.5
    ref = Rotation.from_rotvec(rotvec)
    q = R.rotvec_to_quat(rotvec)
    assert np.allclose(np.abs(np.sum(q * R.xyzw_to_wxyz(ref.as_quat()), -1)), 1.0, atol=1e-12)
    assert np.allclose(R.quat_to_matrix(q), ref.as_matrix(), atol=1e-12)
    assert np.allclose(R.rotvec_to_matrix(rotvec), ref.as_matrix(), atol=1e-12)
    back = R.quat_to_rotvec(R.matrix_to_quat(ref.as_matrix()))
    assert np.allclose(Rotation.from_rotvec(back).as_matrix(), ref.as_matrix(), atol=1e-10)


def test_matrix_to_rotvec_is_scipy_s_rotation_vector_at_every_angle(rng):
    """Angles from 0 to a half turn, tiny ones and the 120-degree switch to the quaternion
    included; the identity gives exactly zero."""
    axes = rng.normal(size=(400, 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    angles = np.concatenate([rng.uniform(0.0, np.pi, 300), 10.0 ** rng.uniform(-12, -3, 60),
                             2 * np.pi / 3 + rng.uniform(-1e-6, 1e-6, 20), np.pi - 10.0 ** rng.uniform(-9, -3, 19),
                             [np.pi]])
    rotvec = axes * angles[:, None]
    matrices = Rotation.from_rotvec(rotvec).as_matrix().reshape(20, 20, 3, 3)
    ours = R.matrix_to_rotvec(matrices).reshape(-1, 3)
    theirs = Rotation.from_matrix(matrices.reshape(-1, 3, 3)).as_rotvec()
    half_turn = np.abs(angles - np.pi) < 1e-6  # a half turn's sign is either
    assert np.allclose(ours[~half_turn], theirs[~half_turn], rtol=1e-9, atol=1e-12)
    assert np.allclose(Rotation.from_rotvec(ours).as_matrix(), matrices.reshape(-1, 3, 3), atol=1e-10)
    assert np.array_equal(R.matrix_to_rotvec(np.eye(3)), np.zeros(3))


def test_wxyz_xyzw_reordering_round_trip(rng):
    q = R.quat_normalize(rng.normal(size=(10, 4)))
    assert np.array_equal(R.xyzw_to_wxyz(R.wxyz_to_xyzw(q)), q)
    assert np.array_equal(R.wxyz_to_xyzw(q)[:, 3], q[:, 0])


def test_rotvec_at_zero_is_exact_identity():
    assert np.array_equal(R.rotvec_to_quat(np.zeros((1, 3))), [[1.0, 0.0, 0.0, 0.0]])
    assert np.allclose(R.quat_to_rotvec(np.array([[1.0, 0, 0, 0]])), 0.0)


def test_euler_order_is_intrinsic_in_listed_order(rng):
    angles = rng.uniform(-np.pi, np.pi, size=(50, 3))
    for order in ("ZYX", "ZXY", "XYZ"):
        ref = Rotation.from_euler(order.upper(), angles).as_matrix()  # upper case = intrinsic
        assert np.allclose(R.euler_to_matrix(angles, order), ref, atol=1e-12)


def test_rotating_by_euler_angles_is_the_product_with_their_matrix(rng):
    """``rotate_by_euler`` (two columns mixed per axis, in place) against products of
    ``axis_rotation`` matrices, for orders of one to four axes (Acclaim dofs may list fewer
    than three; a repeated axis is allowed)."""
    for order in ("x", "zy", "YXZ", "xzxy"):
        angles = rng.uniform(-np.pi, np.pi, size=(30, len(order)))
        start = R.quat_to_matrix(R.quat_normalize(rng.normal(size=(30, 4))))
        product = np.broadcast_to(np.eye(3), (30, 3, 3))
        for k, axis in enumerate(order.lower()):
            product = product @ R.axis_rotation(axis, angles[:, k])
        assert np.allclose(R.euler_to_matrix(angles, order), product, atol=1e-12)
        assert np.allclose(R.rotate_by_euler(start.copy(), angles, order), start @ product, atol=1e-12)


def test_quaternion_multiply_composes_like_matrices(rng):
    a, b = R.quat_normalize(rng.normal(size=(20, 4))), R.quat_normalize(rng.normal(size=(20, 4)))
    assert np.allclose(R.quat_to_matrix(R.quat_multiply(a, b)),
                       R.quat_to_matrix(a) @ R.quat_to_matrix(b), atol=1e-12)
    assert np.allclose(R.quat_multiply(a, R.quat_conjugate(a)), [1, 0, 0, 0], atol=1e-12)


def test_make_continuous_removes_sign_flips(rng):
    q = R.rotvec_to_quat(np.linspace([0, 0, 0], [0, 0, 6.0], 100))
    flipped = q * np.where(rng.random(100) < 0.5, -1.0, 1.0)[:, None]
    fixed = R.quat_make_continuous(flipped)
    assert np.all(np.sum(fixed[1:] * fixed[:-1], -1) > 0)
    assert np.allclose(R.quat_to_matrix(fixed), R.quat_to_matrix(q), atol=1e-12)


def test_times_constant_is_the_matrix_product(rng):
    """Stacks of matrices times one constant matrix, as one 2-D product, against ``matmul``,
    for C-ordered, transposed (non-contiguous) and broadcast stacks."""
    stack = rng.normal(size=(25, 4, 3, 3))
    constant = rng.normal(size=(3, 3))
    for matrices in (stack, np.swapaxes(stack, -1, -2), np.broadcast_to(stack[0, 0], (7, 3, 3))):
        got = R.times_constant(matrices, constant)
        assert got.shape == matrices.shape
        assert np.allclose(got, matrices @ constant, rtol=0, atol=1e-12)
    wide = rng.normal(size=(3, 5))
    got = R.times_constant(stack[..., :2, :], wide)
    assert got.shape == (25, 4, 2, 5)
    assert np.allclose(got, stack[..., :2, :] @ wide, rtol=0, atol=1e-12)


def test_cross_and_dot_are_numpy_s_bit_for_bit_along_either_axis(rng):
    a, b = rng.normal(size=(50, 4, 3)), rng.normal(size=(50, 4, 3))
    assert np.array_equal(R.cross(a, b), np.cross(a, b))
    assert np.array_equal(R.cross(a, b[0, 0]), np.cross(a, b[0, 0]))  # broadcast
    first = R.cross(np.moveaxis(a, -1, 0), np.moveaxis(b, -1, 0), axis=0)
    assert first.shape == (3, 50, 4) and np.array_equal(np.moveaxis(first, 0, -1), np.cross(a, b))
    assert np.array_equal(R.dot(a, b), np.sum(a * b, axis=-1))
    assert np.array_equal(R.dot(np.moveaxis(a, -1, 0), np.moveaxis(b, -1, 0), axis=0), np.sum(a * b, axis=-1))
    with pytest.raises(ValueError, match="axis 0 or -1"):
        R.cross(a, b, axis=1)
    with pytest.raises(ValueError, match="axis 0 or -1"):
        R.dot(a, b, axis=1)


@pytest.mark.parametrize("components", [2, 3, 4])
def test_vector_norm_is_numpy_s_bit_for_bit(rng, components):
    """The written-out norm sums the squares in ``np.linalg.norm``'s order, so the solver's
    results do not move by a rounding when it replaces it; magnitudes far from 1 included."""
    v = rng.normal(size=(60, 7, components)) * 10.0 ** rng.uniform(-8, 8, size=(60, 7, 1))
    assert np.array_equal(R.vector_norm(v), np.linalg.norm(v, axis=-1))
    kept = R.vector_norm(v[0], keepdims=True)
    assert kept.shape == (7, 1) and np.array_equal(kept, np.linalg.norm(v[0], axis=-1, keepdims=True))
    assert np.array_equal(R.vector_norm(v.astype(np.float32)), np.linalg.norm(v.astype(np.float32), axis=-1))
    strided = np.concatenate([v, v], axis=-1)[..., 1:components + 1]  # as quat_to_rotvec's q[..., 1:]
    assert np.array_equal(R.vector_norm(strided), np.linalg.norm(strided, axis=-1))
