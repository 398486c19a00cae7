"""The robot's foot twist range, and targets kept inside it (pipeline.retarget.twist)."""

import mujoco
import numpy as np
import pytest

from pipeline.config import build, compose
from pipeline.retarget.shape import robot_proportions
from pipeline.retarget.targets import Targets
from pipeline.retarget.twist import foot_yaws, pelvis_twist, twisted
from pipeline.robots.config import RobotConfig
from pipeline.robots.model import load_robot, mujoco_qpos
from pipeline.rotations import axis_rotation
from pipeline.skeleton import JOINT_INDEX as J


@pytest.fixture(scope="module", params=["g1", "h1_2"])
def robot(request):
    return load_robot(build(RobotConfig, compose([]).robots[request.param]))


def _yaw(rot: np.ndarray) -> np.ndarray:
    return np.arctan2(rot[..., 1, 0], rot[..., 0, 0])


def test_foot_yaw_range_is_where_mujoco_turns_the_foot_at_the_hip_yaw_limits(robot):
    """Measured by Pinocchio Jacobians; checked by MuJoCo's forward kinematics with each hip
    yaw joint at its bounds (the foot link's heading)."""
    ranges = robot_proportions(robot).foot_yaw
    mj = mujoco.MjModel.from_xml_path(str(robot.path))
    data = mujoco.MjData(mj)
    pose = robot.pose_vector(robot.config.t_pose)
    for side, name in enumerate(("left", "right")):
        hip = robot.joint_names.index(f"{name}_hip_yaw_joint")
        foot = mj.body(robot.config.points[f"{name}_heel"].link).id
        for end, bound in enumerate((robot.lower[hip], robot.upper[hip])):
            joints = pose.copy()
            joints[hip] = bound
            q = robot.configuration(np.array([[0.0, 0.0, 1.0]]), np.eye(3)[None], joints[None])
            data.qpos[:] = mujoco_qpos(q)[0]
            mujoco.mj_kinematics(mj, data)
            heading = _yaw(data.xmat[foot].reshape(3, 3))
            assert ranges[side, end] == pytest.approx(heading, abs=1e-3)
    hips = [robot.joint_names.index(f"{s}_hip_yaw_joint") for s in ("left", "right")]
    span = np.stack([robot.lower[hips], robot.upper[hips]], axis=1)  # the MJCF ranges x 0.98
    tilt = {"g1": 0.02, "h1_2": 1e-3}[robot.name]  # the G1's hip yaw axis leans ~10 degrees
    assert np.all(np.abs(np.abs(ranges) - np.abs(span)) <= tilt)


def _turning(frames=60, turn_deg=60.0):
    """A person standing with both feet planted straight ahead while the pelvis turns from 0 to
    ``turn_deg`` about the vertical (Z-up, metres)."""
    yaw = np.radians(np.linspace(0.0, turn_deg, frames))
    rot = axis_rotation("z", yaw)
    joints = np.zeros((frames, 22, 3))
    joints[:, J["pelvis"]] = [0.0, 0.0, 0.9]
    for name, y in (("left_hip", 0.1), ("right_hip", -0.1)):
        joints[:, J[name]] = joints[:, J["pelvis"]] + np.einsum("tij,j->ti", rot, [0.0, y, -0.08])
    feet = np.zeros((frames, 4, 3, 3))
    for region, (x, y) in enumerate(((-0.05, 0.1), (0.15, 0.1), (-0.05, -0.1), (0.15, -0.1))):
        feet[:, region, :, 0], feet[:, region, :, 1] = x, y
    contacts = np.ones((frames, 4), bool)
    return Targets(fps=30.0, joints=joints, foot_points=feet, contacts=contacts, keypoints=joints[:, :1],
                   bones=np.zeros((frames, 0, 3)), root_rot=rot), yaw


def test_the_pelvis_turns_back_into_the_feet_range_and_only_beyond_it():
    targets, yaw = _turning()
    limit = 0.42
    ranges = np.array([[-limit, limit], [-limit, limit]])
    delta = pelvis_twist(targets.root_rot, targets.foot_points, targets.contacts, ranges, fps=30.0, margin=0.0,
                         smoothing_s=0.0)
    relative = foot_yaws(targets.foot_points) - (yaw + delta)[:, None]
    assert np.all(np.abs(relative) <= limit + 1e-9)
    inside = yaw <= limit
    assert np.all(delta[inside] == 0.0)  # nothing moves while the robot can follow
    assert delta[-1] == pytest.approx(limit - yaw[-1])  # beyond, the smallest turn back
    free = pelvis_twist(targets.root_rot, targets.foot_points, np.zeros_like(targets.contacts), ranges, fps=30.0)
    assert np.all(free == 0.0)  # no planted foot, nothing to keep


def test_twisting_moves_the_pelvis_frame_and_hips_only():
    class Robot:  # the two index arrays twisted() reads
        keypoint_smpl = np.array([J["pelvis"], J["left_hip"], J["right_hip"], J["left_knee"]])
        bone_smpl = np.array([[J["pelvis"], J["left_hip"]], [J["left_hip"], J["left_knee"]]])

    targets, yaw = _turning()
    delta = np.full(len(yaw), -0.3)
    out = twisted(Robot(), targets, delta)
    assert np.allclose(_yaw(out.root_rot), yaw - 0.3)
    pelvis = out.joints[:, J["pelvis"]]
    assert np.allclose(pelvis, targets.joints[:, J["pelvis"]])
    for hip in ("left_hip", "right_hip"):
        before = targets.joints[:, J[hip]] - pelvis
        after = out.joints[:, J[hip]] - pelvis
        assert np.allclose(np.linalg.norm(after, axis=1), np.linalg.norm(before, axis=1))
        assert np.allclose(after[:, 2], before[:, 2])
        assert np.allclose(np.arctan2(after[:, 1], after[:, 0]) - np.arctan2(before[:, 1], before[:, 0]),
                           -0.3)
    untouched = [k for k in range(22) if k not in (J["left_hip"], J["right_hip"])]
    assert np.array_equal(out.joints[:, untouched], targets.joints[:, untouched])
    assert np.allclose(out.keypoints, out.joints[:, Robot.keypoint_smpl])
    assert np.allclose(out.bones[:, 0], out.joints[:, J["left_hip"]] - pelvis)


def test_feet_turned_apart_beyond_the_range_get_the_middle_and_free_frames_interpolate():
    """Left foot turned out 40 degrees and right foot in 40 degrees from the pelvis: no pelvis
    heading serves both with +-24 degrees (the H1-2), so the middle one (0) is taken; with only
    the left foot planted the pelvis turns 40 - 24 = 16 degrees towards it; frames with no
    planted foot interpolate between their neighbours."""
    targets, _ = _turning(frames=30, turn_deg=0.0)
    feet = targets.foot_points.copy()
    for foot, yaw in ((0, np.radians(40.0)), (1, np.radians(-40.0))):
        heel, toe = feet[:, 2 * foot].mean(axis=1), feet[:, 2 * foot + 1].mean(axis=1)
        length = np.linalg.norm(toe - heel, axis=-1)[:, None]
        feet[:, 2 * foot + 1, :, :2] = (heel[:, :2] + length * [np.cos(yaw), np.sin(yaw)])[:, None]
    contacts = np.ones((30, 4), bool)
    contacts[10:20, 2:] = False  # right foot lifted
    contacts[20:25] = False  # both lifted
    limit = np.radians(24.0)
    delta = pelvis_twist(targets.root_rot, feet, contacts, np.array([[-limit, limit], [-limit, limit]]), fps=30.0,
                         margin=0.0, smoothing_s=0.0)
    assert np.allclose(delta[:10], 0.0, atol=1e-9)
    assert np.allclose(delta[10:20], np.radians(16.0), atol=1e-6)
    assert np.allclose(delta[25:], 0.0, atol=1e-9)
    assert np.all(np.diff(delta[19:26]) <= 1e-12) and delta[22] > 0.0  # interpolated back down
