"""Per-bone scaling of the human skeleton to a robot's proportions (pipeline.retarget.shape), on
a real clip: the rebuilt skeleton against the rule written out bone by bone."""

import dataclasses

import numpy as np
import pytest

from pipeline.retarget.shape import GROUPS, human_lengths, place_pelvis, scale_skeleton
from pipeline.skeleton import FOOT_REGIONS, SMPL_PARENTS
from pipeline.skeleton import JOINT_INDEX as J


@pytest.fixture(scope="module")
def clip(motions_dir, skeleton_maps):
    """Joints (T, 22, 3) and foot points (T, 4, 22, 3) of a real CMU BVH clip (Z-up, m)."""
    from pipeline.readers.options import ReadOptions
    from pipeline.readers.positional import read_bvh_motion

    motion = read_bvh_motion(motions_dir / "cmu_bvh" / "131_03.bvh", "131_03", ReadOptions(skeleton_maps=skeleton_maps))
    return motion.joints[::5], motion.foot_points[::5]


def test_human_lengths_are_each_group_s_median_over_the_frames(clip):
    joints, _ = clip
    lengths = human_lengths(joints)
    assert list(lengths) == list(GROUPS)
    for group, (a, b) in GROUPS.items():
        per_frame = [float(np.linalg.norm(frame[J[b]] - frame[J[a]])) for frame in joints.astype(np.float64)]
        assert lengths[group] == pytest.approx(float(np.median(per_frame)), rel=1e-6)
    assert 0.3 < lengths["left_thigh"] < 0.6 and 0.15 < lengths["left_forearm"] < 0.35  # an adult, in metres


def test_scaled_skeleton_is_every_bone_scaled_from_the_scaled_pelvis_out(clip):
    """Bone ``k`` (joint k less its parent) is ``scales[k]`` times the human's, the pelvis is
    ``root_scale`` times its trajectory, and each foot region's points keep their offsets from
    their ankle scaled by the ankle bone's scale, in float64 from float32 input (to a micrometre:
    the input's differences are float32)."""
    joints, feet = clip
    rng = np.random.default_rng(3)
    scales, root_scale = rng.uniform(0.6, 1.4, len(SMPL_PARENTS)), 0.8
    out, out_feet = scale_skeleton(joints, feet, scales, root_scale)
    assert out.dtype == out_feet.dtype == np.float64 and out.shape == joints.shape and out_feet.shape == feet.shape
    human = joints.astype(np.float64)
    assert np.allclose(out[:, 0], root_scale * human[:, 0], rtol=0, atol=1e-6)
    for k in range(1, len(SMPL_PARENTS)):
        p = SMPL_PARENTS[k]
        assert np.allclose(out[:, k] - out[:, p], scales[k] * (human[:, k] - human[:, p]), rtol=0, atol=1e-6), k
    for region, side in enumerate(("left", "left", "right", "right")):  # FOOT_REGIONS' order
        ankle = J[f"{side}_ankle"]
        expected = out[:, None, ankle] + scales[ankle] * (feet[:, region] - joints[:, None, ankle])
        assert np.allclose(out_feet[:, region], expected, rtol=0, atol=1e-6), FOOT_REGIONS[region]


def test_the_pelvis_is_placed_at_the_robot_s_offset_in_the_human_pelvis_frame(clip):
    """The pelvis at (forward, left, up) from the hips' midpoint along the frame's columns (the
    frame from the hips and the spine: forward is left x up): on the clip turned about the
    vertical by any heading, the placed pelvis turns with it; an offset with no forward or left
    part is the up axis alone, to the last bit. Every other joint stays."""
    from pipeline.retarget.targets import pelvis_frames

    joints = clip[0].astype(np.float64)
    offset = np.array([-0.04, 0.01, 0.15])
    placed = place_pelvis(joints, offset)
    frames = pelvis_frames(joints)
    mid = 0.5 * (joints[:, J["left_hip"]] + joints[:, J["right_hip"]])
    assert np.allclose(np.einsum("tji,tj->ti", frames, placed[:, J["pelvis"]] - mid), offset, rtol=0, atol=1e-12)
    assert np.array_equal(np.delete(placed, J["pelvis"], axis=1), np.delete(joints, J["pelvis"], axis=1))
    feet = joints[:, [J["left_foot"], J["right_foot"]]] - joints[:, [J["left_ankle"], J["right_ankle"]]]
    assert np.mean(np.einsum("ti,tfi->tf", frames[..., 0], feet) > 0) > 0.95  # forward: where the toes point
    turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90 degrees about z
    turned = place_pelvis(joints @ turn.T, offset)
    assert np.allclose(turned[:, J["pelvis"]], placed[:, J["pelvis"]] @ turn.T, rtol=0, atol=1e-12)
    up_only = place_pelvis(joints, np.array([0.0, 0.0, 0.15]))
    assert up_only[:, J["pelvis"]].tobytes() == (mid + 0.15 * frames[..., 2]).tobytes()


def test_the_robot_s_pelvis_offset_is_measured_in_its_own_pelvis_frame():
    """The shipped G1's pelvis point sits 0.133165 m straight above its hips' midpoint; with the
    point moved 3 cm forward and 1 cm left on the pelvis link, the offset is (0.03, 0.01,
    0.133165) m (forward, left, up)."""
    from pipeline.config import build, compose
    from pipeline.retarget.shape import robot_proportions
    from pipeline.robots.config import RobotConfig
    from pipeline.robots.model import load_robot

    config = build(RobotConfig, compose([]).robots.g1)
    assert robot_proportions(load_robot(config)).pelvis_offset.tolist() == [0.0, 0.0, pytest.approx(0.133165)]
    points = {**config.points, "pelvis": dataclasses.replace(config.points["pelvis"], offset=(0.03, 0.01, 0.0))}
    moved = robot_proportions(load_robot(dataclasses.replace(config, points=points)))
    assert np.allclose(moved.pelvis_offset, [0.03, 0.01, 0.133165], rtol=0, atol=1e-9)


@pytest.mark.parametrize("heading", [0.0, 0.5 * np.pi, -2.0])
def test_the_robot_s_pelvis_frame_comes_from_its_hips_not_its_root_axes(heading):
    """A robot whose hips lie along another axis than its root link's y (a y-forward model, or
    any heading) gets the frame turned with them: forward, left, up as the human's."""
    from pipeline.retarget.shape import pelvis_frame

    c, s = np.cos(heading), np.sin(heading)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    frame = pelvis_frame(turn @ [0.01, 0.09, -0.1], turn @ [0.01, -0.09, -0.1])
    assert np.allclose(frame, turn, rtol=0, atol=1e-12)
