import numpy as np

from pipeline.foot_geometry import SoleModel, fit_sole, foot_pitch
from pipeline.rotations import axis_rotation
from pipeline.skeleton import JOINT_INDEX as J


def standing_joints(frames: int = 40, pitch_deg: float = 20.0) -> np.ndarray:
    """Joints of a still figure facing +X with flat feet pitched ``pitch_deg`` (ankle->toe)."""
    j = np.zeros((frames, 22, 3))
    drop = 0.13 * np.tan(np.deg2rad(pitch_deg))
    for side, y in (("left", 0.1), ("right", -0.1)):
        j[:, J[f"{side}_hip"]] = [0.0, y, 0.85]
        j[:, J[f"{side}_knee"]] = [0.02, y, 0.45]
        j[:, J[f"{side}_ankle"]] = [0.0, y, 0.08]
        j[:, J[f"{side}_foot"]] = [0.13, y, 0.08 - drop]
    j[:, J["pelvis"]] = [0.0, 0.0, 0.93]
    return j


def test_flat_feet_give_a_flat_sole_at_the_ground():
    joints = standing_joints(pitch_deg=20.0)
    feet = fit_sole(joints, 30.0, SoleModel(ankle_height=0.08)).points(joints)
    assert np.allclose(feet[..., 2], 0.0, atol=1e-6)  # the sole lies ankle_height below
    heel, toe = feet[:, 0], feet[:, 1]
    assert heel[..., 0].mean() < 0.0 < 0.13 < toe[..., 0].max()  # heel behind, toe ahead
    assert np.allclose(feet[:, 0:2, :, 1].mean(), 0.1) and np.allclose(feet[:, 2:4, :, 1].mean(), -0.1)


def test_flat_pitch_is_estimated_from_still_frames():
    joints = standing_joints(pitch_deg=12.0)
    assert np.allclose(foot_pitch(joints[:, J["left_ankle"]], joints[:, J["left_foot"]]), np.deg2rad(12))
    sole = fit_sole(joints, 30.0, SoleModel(default_flat_pitch_deg=40.0))
    assert np.allclose(sole.flat_pitch, np.deg2rad(12))
    feet = sole.points(joints)
    assert np.allclose(feet[..., 2], 0.0, atol=1e-6)


def test_foot_points_move_rigidly_with_the_feet():
    """A clip's sole is fitted once; on moved joints it gives the points moved with the feet."""
    joints = standing_joints()
    sole = fit_sole(joints, 30.0, SoleModel())
    feet = sole.points(joints)
    moved = joints.copy()
    turn = axis_rotation("z", np.array(0.7))
    moved[:] = joints @ turn.T + np.array([0.3, -0.2, 0.05])  # the whole body turns and moves
    assert np.allclose(sole.points(moved), feet @ turn.T + np.array([0.3, -0.2, 0.05]), atol=1e-6)
    assert np.array_equal(sole.points(moved[5:9]), sole.points(moved)[5:9])  # frame by frame


def test_calibrated_sole_moves_each_region_down_by_its_offset():
    joints = standing_joints()
    sole = fit_sole(joints, 30.0, SoleModel())
    feet = sole.points(joints)
    offsets = np.array([0.01, -0.004, np.nan, 0.02])
    moved = sole.calibrated(offsets).points(joints)
    assert np.allclose(feet[..., 2] - moved[..., 2], np.array([0.01, -0.004, 0.0, 0.02])[:, None], atol=1e-7)
    assert np.array_equal(moved[..., :2], feet[..., :2])  # only heights change
    assert np.array_equal(sole.offsets, np.zeros(4))  # the fitted sole is not changed


def _points_by_the_rule(joints: np.ndarray, sole) -> np.ndarray:
    """The sole model's points written out foot by foot and frame by frame (module docstring)."""
    m = sole.model
    rows = np.linspace(0.0, 1.0, 11)
    out = np.empty((joints.shape[0], 4, 22, 3))
    for t in range(joints.shape[0]):
        for foot, side in enumerate(("left", "right")):
            knee, ankle, toe = (joints[t, J[f"{side}_{n}"]].astype(np.float64) for n in ("knee", "ankle", "foot"))
            x = (toe - ankle) / np.linalg.norm(toe - ankle)
            lateral = np.cross([0.0, 0.0, 1.0], x)
            if np.linalg.norm(lateral) < 0.2:
                lateral = np.cross(knee - ankle, x)
            y = lateral / np.linalg.norm(lateral)
            z = np.cross(x, y)
            theta = sole.flat_pitch[foot]
            forward = np.cos(theta) * x + np.sin(theta) * z
            origin = ankle - m.ankle_height * (-np.sin(theta) * x + np.cos(theta) * z)
            ball = origin + np.linalg.norm(toe - ankle) * np.cos(theta) * forward
            heel_along = -m.heel_back - 0.5 * m.heel_length + m.heel_length * rows
            toe_along = -m.toe_back + (m.toe_back + m.toe_forward) * rows
            for region, (base, along, width) in enumerate(((origin, heel_along, m.heel_width),
                                                           (ball, toe_along, m.toe_width))):
                for row in range(11):
                    for edge, side_offset in enumerate((-0.5 * width, 0.5 * width)):
                        point = base + along[row] * forward + side_offset * y
                        point[2] -= sole.offsets[2 * foot + region]
                        out[t, 2 * foot + region, 2 * row + edge] = point
    return out


def test_sole_points_are_the_sole_model_written_out_frame_by_frame(motions_dir, options):
    """On a real clip, and on frames whose foot points straight down (the knee gives the lateral
    direction there), with a calibrated sole: the vectorised points equal the rule."""
    from pipeline.readers.positional import read_bvh_motion

    motion = read_bvh_motion(motions_dir / "cmu_bvh" / "131_03.bvh", "131_03", options)
    joints = motion.joints[::10].copy()
    for n in range(3):  # left toe straight below, right toe straight above the ankle
        joints[n, J["left_foot"]] = joints[n, J["left_ankle"]] - [0.001 * n, 0.0, 0.12]
        joints[n, J["right_foot"]] = joints[n, J["right_ankle"]] + [0.0, 0.002 * n, 0.1]
    sole = motion.sole.calibrated(np.array([0.004, -0.002, 0.0, 0.007]))
    got = sole.points(joints)
    assert got.dtype == np.float32 and got.shape == (joints.shape[0], 4, 22, 3)
    assert np.abs(got - _points_by_the_rule(joints, sole)).max() < 2e-6
    assert np.array_equal(sole.points(joints[1:4]), got[1:4])  # frame by frame, bit for bit,
    assert np.array_equal(sole.points(joints[3:]), got[3:])  # with and without near-vertical feet
