"""The paper's metrics on hand-made robot motions with answers computed by hand."""

import dataclasses

import numpy as np
import pytest

from pipeline.config import build, compose
from pipeline.retarget.metrics import aggregate, clip_quality, name_parts, part_names
from pipeline.retarget.targets import Targets
from pipeline.robots.config import RobotConfig
from pipeline.robots.model import load_robot


@pytest.fixture(scope="module")
def robot():
    return load_robot(build(RobotConfig, compose([]).robots.g1))


def _case(robot, frames=10):
    """Robot points that match their targets exactly, feet on the ground, all in contact."""
    rng = np.random.default_rng(0)
    points = rng.normal(size=(frames, len(robot.point_names), 3))
    points[:, robot.foot_points] = points[0, robot.foot_points] * [1.0, 1.0, 0.0]  # planted
    keypoints = points[:, robot.keypoint_points].copy()
    bones = points[:, robot.bone_points[:, 1]] - points[:, robot.bone_points[:, 0]]
    targets = Targets(30.0, np.zeros((frames, 22, 3)), np.zeros((frames, 4, 22, 3)),
                      np.ones((frames, 4), bool), keypoints, bones, np.tile(np.eye(3), (frames, 1, 1)))
    joints = np.zeros((frames, robot.num_joints))
    return points, targets, joints, np.zeros((frames, 3))


def test_perfect_motion_scores_100_everywhere(robot):
    points, targets, joints, root = _case(robot)
    q, frames = clip_quality(robot, targets, points, joints, root)
    assert (q.motion_fidelity, q.joint_feasibility, q.non_floating, q.non_penetration, q.non_skating) == \
        (100.0, 100.0, 100.0, 100.0, 100.0)
    assert q.mpjpe_cm == 0.0 and q.contact_pairs == 40 and q.skating_pairs == 36
    for mask in (frames.fidelity_fails, frames.feasibility_fails, frames.floating_fails, frames.penetration_fails,
                 frames.skating_fails):
        assert not mask.any()


def test_fidelity_needs_position_and_orientation(robot):
    points, targets, joints, root = _case(robot)
    points[2:5] += np.array([0.12, 0.0, 0.0])  # frames 2-4: every point 12 cm off, no rotation
    q, frames = clip_quality(robot, targets, points, joints, root)
    assert q.motion_fidelity == 70.0 and np.isclose(q.mpjpe_cm, 0.3 * 12.0)
    assert list(np.flatnonzero(frames.fidelity_fails)) == [2, 3, 4] and np.allclose(frames.keypoint_error_m[2:5], 0.12)
    assert np.isclose(q.mpjpe_root_relative_cm, 0.0)  # a pure translation
    # frame 7: every human bone turned around, keypoints untouched: it fails on orientation alone
    bones = targets.bones.copy()
    bones[7] *= -1.0
    q, frames = clip_quality(robot, dataclasses.replace(targets, bones=bones), points, joints, root)
    assert q.motion_fidelity == 60.0 and np.isclose(q.mpjpe_cm, 0.3 * 12.0)
    assert np.isclose(q.orientation_error_deg, 180.0 / 10)
    # a small turn of every bone (3 degrees, under the 10-degree criterion) changes nothing
    c, s = np.cos(np.radians(3.0)), np.sin(np.radians(3.0))
    bones = targets.bones.copy()
    bones[7] = bones[7] @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]).T
    q, frames = clip_quality(robot, dataclasses.replace(targets, bones=bones), points, joints, root)
    assert q.motion_fidelity == 70.0 and 0.0 < q.orientation_error_deg < 0.3


def test_feasibility_counts_positions_and_speeds(robot):
    points, targets, joints, root = _case(robot)
    joints[3, 0] = robot.upper[0] + 0.01  # beyond 98% of the range on frame 3
    joints[6:, 1] = np.arange(4) * (robot.velocity_limit[1] / 30.0) * 1.5  # too fast from frame 6 on
    q, frames = clip_quality(robot, targets, points, joints, root)
    # frame 3 (position), frames 2 and 3 (speed into / out of the bad frame 3), 6..9 (speed)
    bad = {2, 3, 6, 7, 8, 9}
    assert np.isclose(q.joint_feasibility, 100.0 * (10 - len(bad)) / 10)
    assert set(np.flatnonzero(frames.feasibility_fails)) == bad


def test_contact_metrics_use_the_human_labels(robot):
    points, targets, joints, root = _case(robot)
    feet = robot.foot_points
    points[0, feet[0], 2] = 0.02    # 2 cm above: floating
    points[1, feet[1], 2] = -0.02   # 2 cm below: penetrating
    points[2, feet[2], 2] = 0.008   # within tolerance: fine
    points[5:, feet[3], 0] += np.arange(5) * 0.01  # region 3 slides at 0.3 m/s from frame 5
    contacts = targets.contacts.copy()
    contacts[8:, :] = False  # frames 8-9 are in the air: nothing counts there
    targets = Targets(targets.fps, targets.joints, targets.foot_points, contacts, targets.keypoints,
                      targets.bones, targets.root_rot)
    q, frames = clip_quality(robot, targets, points, joints, root)
    assert q.contact_pairs == 32
    assert np.isclose(q.non_floating, 100 * 31 / 32) and np.isclose(q.non_penetration, 100 * 31 / 32)
    # pairs (t, t+1) both in contact: t = 0..6, 4 regions = 28; region 3 slides on t = 5, 6
    assert q.skating_pairs == 28 and np.isclose(q.non_skating, 100 * 26 / 28)
    # the same failures frame by frame: (0, LH) floats, (1, LT) sinks, region 3 slides from frame 5 to 7
    assert [tuple(i) for i in np.argwhere(frames.floating_fails)] == [(0, 0)]
    assert [tuple(i) for i in np.argwhere(frames.penetration_fails)] == [(1, 1)]
    assert [tuple(i) for i in np.argwhere(frames.skating_fails)] == [(5, 3), (6, 3)]
    assert np.isclose(frames.robot_foot_height[0, 0], 0.02) and np.isclose(frames.robot_foot_speed[6, 3], 0.3)
    # every contact frame, lift-off (frame 7) included, central differences: region 3 moves at
    # 0.15 m/s on frame 5 (half a step), 0.3 m/s on frames 6 and 7
    assert np.isclose(q.non_skating_all_contact, 100 * 29 / 32)
    assert np.isnan(q.non_floating_planted) and q.planted_pairs == 0  # no independent labels given
    # independent labels that disagree with the solver's: region 0 planted on frames 0-9, nothing else
    planted = np.zeros((10, 4), bool)
    planted[:, 0] = True
    points[9, feet[0], 2] = 0.05  # a frame the solver's labels call airborne, the reference planted
    q, frames = clip_quality(robot, targets, points, joints, root, planted)
    assert q.planted_pairs == 10 and np.isclose(q.non_floating_planted, 100 * 8 / 10)  # frames 0 and 9
    assert np.isclose(q.non_penetration_planted, 100.0) and np.isclose(q.non_skating_planted, 100.0)
    assert np.isclose(q.non_floating, 100 * 31 / 32)  # the headline still uses the solver's labels
    # the independent labels catch sinking and sliding too: region 0 sinks 2 cm on frame 3 and
    # slides 1 cm per frame from frame 7 (central differences: 0.15 m/s on frame 6, 0.3 after)
    points[3, feet[0], 2] = -0.02
    points[7:, feet[0], 0] += 0.01 * np.arange(1, 4)
    q, _ = clip_quality(robot, targets, points, joints, root, planted)
    assert np.isclose(q.non_penetration_planted, 100 * 9 / 10)
    assert np.isclose(q.non_skating_planted, 100 * 6 / 10)  # frames 6-9 slide


def test_aggregation_weights_frames_and_pairs():
    base = {"mpjpe_root_relative_cm": 1.0, "orientation_error_deg": 1.0, "joint_jerk": 0.0,
            "non_skating_all_contact": float("nan"), "non_floating_planted": float("nan"),
            "non_penetration_planted": float("nan"), "non_skating_planted": float("nan"), "planted_pairs": 0}
    rows = [{**base, "frames": 10, "contact_pairs": 0, "skating_pairs": 0, "motion_fidelity": 100.0,
             "joint_feasibility": 100.0, "non_floating": float("nan"), "non_penetration": float("nan"),
             "non_skating": float("nan"), "mpjpe_cm": 1.0},
            {**base, "frames": 30, "contact_pairs": 40, "skating_pairs": 20, "motion_fidelity": 50.0,
             "joint_feasibility": 100.0, "non_floating": 90.0, "non_penetration": 100.0,
             "non_skating": 80.0, "mpjpe_cm": 3.0, "non_floating_planted": 75.0, "planted_pairs": 8}]
    a = aggregate(rows)
    assert a["motion_fidelity"] == 62.5 and a["non_floating"] == 90.0 and a["mpjpe_cm"] == 2.5
    assert a["clips"] == 2 and a["frames"] == 40 and a["failed_clips"] == 0
    assert a["non_floating_planted"] == 75.0 and a["planted_pairs"] == 8
    # a chunk the method failed on counts: its 40 frames fail fidelity and feasibility
    failed = {**base, "failed": True, "frames": 40, "contact_pairs": 0, "skating_pairs": 0,
              **{k: float("nan") for k in ("motion_fidelity", "joint_feasibility", "non_floating",
                                          "non_penetration", "non_skating", "mpjpe_cm")}}
    b = aggregate(rows + [failed])
    assert b["failed_clips"] == 1 and b["clips"] == 3 and b["frames"] == 80
    assert b["motion_fidelity"] == 100 * (10 + 15) / 80 and b["joint_feasibility"] == 50.0
    assert b["non_floating"] == 90.0  # its contact pairs are unknown


def test_per_keypoint_and_per_bone_errors_make_the_means(robot):
    """One keypoint off by 5 cm on every frame and one bone turned by 90 degrees on half of
    them: the clip's per-keypoint errors are 5 cm there and 0 elsewhere, its per-bone angles 45
    degrees there, and their means are the clip's MPJPE and orientation error. Pooled over
    clips they are frame-weighted (a failed chunk has none) and named in the robot's order."""
    points, targets, joints, root = _case(robot)
    keypoint, bone = 3, 5
    moved = points.copy()
    moved[:, robot.keypoint_points[keypoint], 1] += 0.05
    start, end = robot.bone_points[bone]
    along = targets.bone_units[:5, bone]
    normal = np.cross(along, [0.0, 0.0, 1.0])
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    q, _ = clip_quality(robot, targets, points, joints, root)
    assert q.keypoint_error_cm == (0.0,) * len(robot.keypoint_points) and q.bone_angle_deg == pytest.approx(
        (0.0,) * len(robot.bone_points), abs=1e-5)
    turned = points.copy()
    length = np.linalg.norm(targets.bones[:5, bone], axis=-1, keepdims=True)
    turned[:5, end] = turned[:5, start] + length * normal
    q, _ = clip_quality(robot, targets, turned, joints, root)
    assert q.bone_angle_deg[bone] == pytest.approx(45.0, abs=1e-6)
    assert np.mean(q.bone_angle_deg) == pytest.approx(q.orientation_error_deg, abs=1e-9)
    q, _ = clip_quality(robot, targets, moved, joints, root)
    expected = np.zeros(len(robot.keypoint_points))
    expected[keypoint] = 5.0
    assert np.allclose(q.keypoint_error_cm, expected, atol=1e-9)
    assert np.mean(q.keypoint_error_cm) == pytest.approx(q.mpjpe_cm, abs=1e-9)
    rows = [{"frames": 10, "keypoint_error_cm": [1.0, 2.0], "bone_angle_deg": [4.0]},
            {"frames": 30, "keypoint_error_cm": np.array([3.0, 2.0]), "bone_angle_deg": np.array([8.0])},
            {"frames": 20, "keypoint_error_cm": [np.nan, 5.0], "bone_angle_deg": [np.nan]},  # one value unknown
            {"frames": 50, "failed": True, "keypoint_error_cm": None, "bone_angle_deg": None}]
    pooled = aggregate(rows)
    assert pooled["keypoint_error_cm"] == [2.5, 3.0] and pooled["bone_angle_deg"] == [7.0]
    names = {"keypoint_error_cm": ["pelvis", "left_hip"], "bone_angle_deg": ["pelvis-left_hip"]}
    named = name_parts(pooled, names)
    assert named["keypoint_error_cm"] == {"pelvis": 2.5, "left_hip": 3.0} and named["bone_angle_deg"] == {"pelvis-left_hip": 7.0}
    with pytest.raises(ValueError, match=r"keypoint_error_cm: 2 values for the configured 1 \(pelvis\).*retarget again"):
        name_parts(pooled, {**names, "keypoint_error_cm": ["pelvis"]})


def test_part_names_follow_the_config_and_tell_bones_of_one_human_pair_apart(robot):
    names = part_names(robot.config)
    assert names["keypoint_error_cm"] == list(robot.config.keypoints)
    assert names["bone_angle_deg"][0] == "-".join(robot.config.bones[0][:2]) and len(set(names["bone_angle_deg"])) == len(robot.config.bones)
    twice = dataclasses.replace(robot.config, bones=(*robot.config.bones, ("pelvis", "left_hip", "pelvis", "left_knee")))
    bones = part_names(twice)["bone_angle_deg"]
    assert len(set(bones)) == len(bones) and bones[-1] == "pelvis-left_hip (pelvis-left_knee)"
