"""The per-link orientation error: rest alignment and twist (pipeline.retarget.orientation)."""

import numpy as np
import pytest

from pipeline.config import build, compose
from pipeline.retarget.orientation import link_orientation_errors, rest_rotations
from pipeline.robots.config import RobotConfig
from pipeline.robots.kinematics import Kinematics
from pipeline.robots.model import load_robot
from pipeline.rotations import axis_rotation
from pipeline.skeleton import SMPL_JOINTS


@pytest.fixture(scope="module", params=["g1_29dof", "h1_2"])
def robot(request):
    robot = load_robot(build(RobotConfig, compose([]).robots[request.param]))
    return robot, Kinematics(robot)


def _errors(robot, kin, joints, human):
    q = robot.configuration(np.array([[0.0, 0.0, 1.0]]), np.eye(3)[None], joints[None])
    _, links = kin.points_and_rotations(q, robot.orientation_joint)
    return link_orientation_errors(links, rest_rotations(robot, kin), human[None])[0]


def _arms_out_forearms_forward(robot):
    """The human pose the robot's t_pose shows (Z-up, facing +X): arms out along the shoulder
    line, elbows bent 90 degrees so that the forearms and hands point forward; as canonical
    global rotations (identity = the rest T-pose) of the robot's compared links."""
    human = np.tile(np.eye(3), (len(robot.orientation_smpl), 1, 1))
    for k, smpl in enumerate(robot.orientation_smpl):
        name = SMPL_JOINTS[smpl]
        if name.endswith(("_elbow", "_wrist")):
            human[k] = axis_rotation("z", np.array(-np.pi / 2 if name.startswith("left") else np.pi / 2))
    return human


def test_the_robot_s_t_pose_matches_the_human_pose_it_shows(robot):
    robot, kin = robot
    errors = _errors(robot, kin, robot.pose_vector(robot.config.t_pose), _arms_out_forearms_forward(robot))
    assert errors.max() < 6.0  # the robots' upper arms sit up to ~5 degrees off the shoulder line


def test_a_forearm_twist_shows_in_the_link_error(robot):
    """Rolling the left forearm (the wrist's roll joint, or the H1-2's elbow roll) by 0.5 rad
    moves no keypoint of the wrist; the link error of the hand sees it as 28.6 degrees."""
    robot, kin = robot
    joint = {"g1_29dof": "left_wrist_roll_joint", "h1_2": "left_elbow_roll_joint"}[robot.name]
    human = _arms_out_forearms_forward(robot)
    pose = robot.pose_vector(robot.config.t_pose)
    base = _errors(robot, kin, pose, human)
    pose[robot.joint_names.index(joint)] += 0.5
    twisted = _errors(robot, kin, pose, human)
    hand = [SMPL_JOINTS[s] for s in robot.orientation_smpl].index("left_wrist")
    assert base[hand] < 6.0
    # the rotation distance obeys the triangle inequality: within base of the twist itself
    assert abs(twisted[hand] - np.degrees(0.5)) <= base[hand] + 1e-6
    assert twisted[hand] > 20.0
    others = [k for k, s in enumerate(robot.orientation_smpl) if not SMPL_JOINTS[s].startswith("left_")
              or SMPL_JOINTS[s] in ("left_hip", "left_knee", "left_ankle", "left_shoulder")]
    assert np.allclose(twisted[others], base[others], atol=1e-6)


def test_a_bent_knee_matches_the_human_shin_turned_backwards(robot):
    """Away from the rest pose: the robot's left knee flexed 0.5 rad (positive flexes on both
    MJCFs) against a human whose left shin and foot turn 0.5 rad about the left axis (+Y): the
    shin swings back (-X), as a flexing knee does. The sign is checked: the opposite turn is a
    full rad off."""
    robot, kin = robot
    pose = robot.pose_vector(robot.config.t_pose)
    pose[robot.joint_names.index("left_knee_joint")] += 0.5
    names = [SMPL_JOINTS[s] for s in robot.orientation_smpl]
    for angle, expected in ((0.5, 0.0), (-0.5, np.degrees(1.0))):
        human = _arms_out_forearms_forward(robot)
        for joint in ("left_knee", "left_ankle"):
            human[names.index(joint)] = axis_rotation("y", np.array(angle))
        errors = _errors(robot, kin, pose, human)
        shin = errors[names.index("left_knee")]
        assert shin == pytest.approx(expected, abs=1.0)
        if angle > 0:
            assert errors.max() < 6.0
