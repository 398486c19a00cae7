"""Per-bone scaling of the human skeleton to a robot's proportions (pipeline.retarget.shape), on
a real clip: the rebuilt skeleton against the rule written out bone by bone."""

import numpy as np
import pytest

from pipeline.retarget.shape import GROUPS, human_lengths, scale_skeleton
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
