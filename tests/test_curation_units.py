"""Each curation step on hand-made inputs with known answers."""

import numpy as np
import pytest

from pipeline.curation.base_of_support import support_distance
from pipeline.curation.chunking import chunk_bounds
from pipeline.curation.contacts import (ContactConfig, contact_labels, contact_scores, region_centroids, slow_regions,
                                       touching)
from pipeline.curation.criteria import Thresholds, chunk_measures, frame_measures
from pipeline.curation.filtering import FilterConfig, filter_params
from pipeline.curation.ground import estimate_ground
from pipeline.motion import SmplParams
from pipeline.rotations import quat_to_matrix, rotvec_to_matrix, rotvec_to_quat
from pipeline.skeleton import BASE_OF_SUPPORT_JOINTS, PELVIS, SPINE1


@pytest.mark.parametrize("frames,expected", [
    (29, []), (30, [30]), (134, [134]), (135, [120, 30]), (224, [120, 119]), (240, [120, 120, 30]),
])
def test_chunk_lengths_match_the_reference_rule(frames, expected):
    bounds = chunk_bounds(frames, 120, 15, 30)
    assert [b - a for a, b in bounds] == expected
    assert all(a == 105 * k for k, (a, _) in enumerate(bounds))


def _feet_at(heights: np.ndarray) -> np.ndarray:
    """Foot points (T, 4, 22, 3): every point of a frame at that frame's height."""
    feet = np.zeros((len(heights), 4, 22, 3))
    feet[..., 2] = heights[:, None, None]
    return feet


def test_ground_estimate_is_unbiased_on_clean_contacts():
    rng = np.random.default_rng(1)
    g = 0.137
    stance = np.full(300, g)
    swing = g + rng.uniform(0.0, 0.2, 200)  # feet in the air
    heights = np.concatenate([stance, swing])
    assert abs(estimate_ground(_feet_at(heights)) - g) < 1e-9
    noisy = np.concatenate([g + rng.normal(0.0, 0.004, 300), swing])
    assert abs(estimate_ground(_feet_at(noisy)) - g) < 0.002


def test_ground_estimate_follows_the_majority_level():
    heights = np.concatenate([np.full(400, 0.0), np.full(100, -0.12)])  # a short sunk segment
    assert abs(estimate_ground(_feet_at(heights))) < 1e-9


def test_the_lowest_level_is_the_floor_under_platforms():
    """A climb: 30% of frames on the floor (0.05), 50% on a box top (0.52), 10% on a higher
    one (1.0), the rest moving between them. The majority is the box; ``lowest`` finds the
    floor and ignores a few stray low frames (under 10% of the box's votes)."""
    rng = np.random.default_rng(0)
    heights = np.concatenate([0.05 + rng.normal(0, 0.003, 300), 0.52 + rng.normal(0, 0.003, 500),
                              np.full(100, 1.0), rng.uniform(0.1, 0.45, 100), np.full(10, -0.2)])
    feet = _feet_at(heights)
    assert abs(estimate_ground(feet) - 0.52) < 0.003
    assert abs(estimate_ground(feet, level="lowest") - 0.05) < 0.003
    with pytest.raises(ValueError, match="ground level"):
        estimate_ground(feet, level="highest")
    broad = np.concatenate([rng.uniform(0.03, 0.07, 300), 0.52 + rng.normal(0, 0.003, 500)])
    assert abs(estimate_ground(_feet_at(broad), level="lowest") - 0.05) < 0.005  # a broad floor: its middle


def test_a_misspelt_ground_level_is_refused_naming_the_source():
    from omegaconf import OmegaConf

    from pipeline.config import compose
    from pipeline.curation.shards import curation_config

    cfg = compose(["dataset=shared"])
    OmegaConf.update(cfg, "sources.holosoma_climb.curation", {"ground_level": "lowst"}, force_add=True)
    with pytest.raises(ValueError, match="holosoma_climb.*lowst"):
        curation_config(cfg, "holosoma_climb")


def test_contact_scores_and_labels():
    feet = np.zeros((6, 4, 22, 3))
    feet[0, 0, :, 2] = 0.0          # planted
    feet[1, 0, 5:11, 2] = 0.02      # half in band, the lowest point on the ground
    feet[1, 0, 11:, 2] = 0.05
    feet[2, 0, :, 2] = 0.015        # lifted 1.5 cm: within the 2 cm tolerance
    feet[3, 0, :, 2] = 0.024        # lifted 2.4 cm: scored (in the band), not planted
    feet[4, 0, :, 2] = -0.05        # sunk: no score (points below the band), but on the ground: planted
    feet[5, 0, :, 2] = 0.0
    feet[:, 1:, :, 2] = 0.3
    scores = contact_scores(feet, 0.025)
    assert np.allclose(scores[:, 0], [1.0, 0.5, 1.0, 1.0, 0.0, 1.0])
    assert np.all(scores[:, 1:] == 0)
    def labels_of(points):
        return contact_labels(touching(points, ContactConfig()), slow_regions(points, 30.0, ContactConfig()))

    labels = labels_of(feet)
    assert labels[:, 0].tolist() == [True, True, True, False, True, True]
    assert not labels[:, 1:].any()
    # on the ground but sliding: planted below 10 cm/s, not above
    for speed, planted in ((0.05, True), (0.3, False)):
        sliding = np.zeros((10, 4, 22, 3))
        sliding[..., 0] = speed * np.arange(10)[:, None, None] / 30.0
        assert labels_of(sliding).all() == planted


def test_planted_labels_from_the_joints_alone():
    """The independent reference: a foot is planted while its ankle / toe joint is within 2 cm of
    its stance height and slow; the sole model and the ground estimate play no part."""
    from pipeline.curation.planted import PlantedConfig, label_agreement, planted_labels, stance_heights

    fps, frames = 30.0, 90
    joints = np.zeros((frames, 22, 3))
    joints[:, :, 2] = 1.0  # everything high, then the feet:
    t = np.arange(frames) / fps
    ankle_l, toe_l = 7, 10
    joints[:, ankle_l, 2] = 0.4 + 0.08  # floor at 0.4 (any offset): ankle 8 cm, toe 3 cm above it
    joints[:, toe_l, 2] = 0.4 + 0.03
    swing = (t > 1.0) & (t < 2.0)
    joints[swing, ankle_l, 2] += 0.15 * np.sin(np.pi * (t[swing] - 1.0))  # a step: up and forward
    joints[swing, toe_l, 2] += 0.15 * np.sin(np.pi * (t[swing] - 1.0))
    joints[:, [ankle_l, toe_l], 0] = np.clip(t - 1.0, 0.0, 1.0)[:, None] * 0.5
    stance = stance_heights(joints, fps, PlantedConfig())
    assert np.allclose(stance[:2], [0.48, 0.43])
    planted = planted_labels(joints, fps, PlantedConfig())
    assert planted[t < 0.95, 0].all() and planted[t > 2.05, 0].all() and not planted[(t > 1.1) & (t < 1.9), 0].any()
    assert planted[:, 1].tolist() == planted[:, 0].tolist()
    # the right foot never stands (always moving): no stance height, never planted
    joints[:, 8, 0] = t
    moving = planted_labels(joints, fps, PlantedConfig())
    assert np.isnan(stance_heights(joints, fps, PlantedConfig())[2]) and not moving[:, 2].any()
    agreement = label_agreement(planted[:, 0], planted[:, 0] & (t < 2.5))
    assert agreement["recall"] == 1.0 and agreement["precision"] < 1.0 and agreement["false_negative"] == 0
    assert label_agreement(moving[:, 2], moving[:, 2])["f1"] is None  # nothing to agree on


def test_base_of_support_distance():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])[None].repeat(4, 0)
    points = np.array([[0.5, 0.5], [2.0, 0.5], [-1.0, -1.0], [0.0, 0.5]])
    assert np.allclose(support_distance(points, square), [0.0, 1.0, np.sqrt(2), 0.0])
    line = np.array([[0, 0], [1, 0], [2, 0], [3, 0.0]])[None]  # degenerate: collinear feet
    assert np.allclose(support_distance(np.array([[1.5, 0.3]]), line), 0.3)


def test_region_centroids_are_the_mean_of_each_region_s_points(motions_dir, options):
    """On a real clip's sole points (float32, as stored) and on float64 mesh-like points."""
    from pipeline.readers.positional import read_bvh_motion

    feet = read_bvh_motion(motions_dir / "cmu_bvh" / "131_03.bvh", "131_03", options).foot_points
    got = region_centroids(feet)
    assert got.dtype == np.float64 and got.shape == feet.shape[:2] + (3,)
    assert np.abs(got - feet.astype(np.float64).mean(axis=-2)).max() < 1e-6
    scattered = np.random.default_rng(5).normal(size=(7, 4, 13, 3))
    assert np.allclose(region_centroids(scattered), scattered.mean(axis=-2), rtol=0, atol=1e-14)
    assert np.allclose(region_centroids(scattered[..., ::2, :]), scattered[..., ::2, :].mean(axis=-2), rtol=0,
                       atol=1e-14)


def _hull_distance(point: np.ndarray, corners: np.ndarray) -> float:
    """Distance of a 2-D point to the convex hull of ``corners`` by scipy's hull: 0 inside (all
    facet inequalities hold), else the distance to the nearest hull edge."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(corners)
    if np.all(hull.equations[:, :2] @ point + hull.equations[:, 2] <= 1e-12):
        return 0.0
    best = np.inf
    for i, j in hull.simplices:
        a, b = corners[i], corners[j]
        t = np.clip((point - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(point - (a + t * (b - a)))))
    return best


def test_base_of_support_distance_matches_scipy_s_hull_on_a_real_clip(motions_dir, options):
    """The feet of a real clip as the hulls, its pelvis and spine points and points scattered
    around the feet (inside and outside), all at once (several points per frame share a hull)."""
    from pipeline.readers.positional import read_bvh_motion

    joints = read_bvh_motion(motions_dir / "cmu_bvh" / "131_03.bvh", "131_03", options).joints[::4].astype(np.float64)
    support = joints[:, list(BASE_OF_SUPPORT_JOINTS), :2]
    scattered = support.mean(axis=1) + np.random.default_rng(3).normal(0.0, 0.15, (joints.shape[0], 2))
    points = np.stack([joints[:, PELVIS, :2], joints[:, SPINE1, :2], scattered])
    got = support_distance(points, support)
    assert got.shape == (3, joints.shape[0])
    expected = np.array([[_hull_distance(points[n, t], support[t]) for t in range(joints.shape[0])] for n in range(3)])
    assert (expected[2] == 0.0).any() and (expected[2] > 0.0).any()  # both cases are tested
    assert np.allclose(got, expected, atol=1e-9)
    assert np.array_equal(support_distance(points[0], support), got[0])

def _clip(frames=120, fps=30.0):
    joints = np.zeros((frames, 22, 3))
    joints[:, BASE_OF_SUPPORT_JOINTS, :2] = [[0.0, 0.1], [0.0, -0.1], [0.15, 0.1], [0.15, -0.1]]
    joints[:, PELVIS] = [0.05, 0.0, 0.9]
    joints[:, SPINE1] = [0.05, 0.0, 1.0]
    feet = np.zeros((frames, 4, 22, 3))
    return joints, feet, np.ones((frames, 4), np.float32), np.ones((frames, 4), bool), fps


def _measures(joints, feet, scores, labels, fps):
    return chunk_measures(frame_measures(joints, feet, scores, labels, labels, fps), 0, len(joints))


def test_each_criterion_on_a_hand_made_chunk():
    joints, feet, scores, labels, fps = _clip()
    base = _measures(joints, feet, scores, labels, fps)
    assert base["root_jerk"] == 0 and base["foot_contact"] == 1.0
    assert base["pelvis_bos"] == 0 and base["spine1_bos"] == 0 and base["foot_skating"] == 0
    assert all(Thresholds().passes(base).values())

    t = np.arange(120) / fps
    jerky = joints.copy()
    jerky[:, PELVIS, 0] += 10.0 * t**3  # third derivative 60 m/s^3 everywhere
    m = _measures(jerky, feet, scores, labels, fps)
    assert np.isclose(m["root_jerk"], 60.0) and not Thresholds().passes(m)["root_jerk"]

    low = joints.copy()
    low[:60, PELVIS, 2] = 0.55
    m = _measures(low, feet, scores, labels, fps)
    assert np.isclose(m["pelvis_min_height"], 0.55) and not Thresholds().passes(m)["pelvis_min_height"]
    high = joints.copy()
    high[-1, PELVIS, 2] = 1.6
    assert not Thresholds().passes(_measures(high, feet, scores, labels, fps))["pelvis_max_height"]

    off = joints.copy()
    off[:, PELVIS, 0] = 0.15 + 0.08  # 8 cm ahead of the toes
    off[:, SPINE1, 0] = 0.15 + 0.10
    m = _measures(off, feet, scores, labels, fps)
    assert np.isclose(m["pelvis_bos"], 0.08) and np.isclose(m["spine1_bos"], 0.10)
    verdict = Thresholds().passes(m)
    assert not verdict["pelvis_bos"] and verdict["spine1_bos"]

    half = scores.copy()
    half[:, :] = 0.5
    m = _measures(joints, feet, half, labels, fps)
    assert np.isclose(m["foot_contact"], 0.5) and not Thresholds().passes(m)["foot_contact"]

    sliding = feet.copy()
    sliding[..., 0] += 0.3 * t[:, None, None]  # planted regions moving at 0.3 m/s
    assert np.isclose(_measures(joints, sliding, scores, labels, fps)["foot_skating"], 0.3)


def test_parameter_filter_treats_rotations_as_rotations():
    """A body part spinning through pi: filtering axis-angle components would fold the motion
    back at the wrap; the quaternion filter keeps it on the spin."""
    frames = 150
    angle = np.linspace(0.0, 2.0 * np.pi, frames)
    pose = np.zeros((frames, 21, 3))
    pose[:, 0, 1] = angle
    rotvec = rotvec_to_quat(pose)
    params = SmplParams(np.zeros((frames, 3)), np.zeros((frames, 3)), pose, None, "neutral", "y")
    out = filter_params(params, 30.0, FilterConfig())
    err = np.linalg.norm(rotvec_to_matrix(out.body_pose[:, 0]) - quat_to_matrix(rotvec[:, 0]), axis=(1, 2))
    assert err[10:-10].max() < 1e-3


def test_holosoma_s_floor_is_under_its_boxes(motions_dir, skeleton_maps):
    """On the real climbing clips the majority level is a box top in three of five clips (0.43,
    0.47 and 0.96 m above the floor); the lowest level is the floor in all five (within 5 cm of
    the clip's lowest foot points)."""
    from pipeline.curation.ground import lowest_points
    from pipeline.readers.options import ReadOptions
    from pipeline.readers.positional import read_joint_array_motion

    options = ReadOptions(skeleton_maps=skeleton_maps, skeleton_map="holosoma_mocap", fps=120)
    clips = sorted((motions_dir / "holosoma_climb").glob("*/*.npy"))
    assert len(clips) == 5
    raised = []
    for path in clips:
        feet = read_joint_array_motion(path, path.stem, options).foot_points
        floor = estimate_ground(feet, level="lowest")
        assert abs(floor - np.percentile(lowest_points(feet), 1)) < 0.05
        raised.append(round(estimate_ground(feet) - floor, 2))
    assert raised == pytest.approx([0.47, 0.96, 0.0, 0.43, 0.0], abs=0.02)  # seq_0 .. seq_4


def _standing_feet(frames=90, region_heights=(0.0, 0.0, 0.0, 0.0)):
    """Still foot points (T, 4, 22, 3): each region a 22-point patch tilted by 1 cm along its
    length, its lowest point at the region's height."""
    feet = np.zeros((frames, 4, 22, 3))
    feet[..., 0] = np.linspace(0.0, 0.1, 22)
    feet[..., 1] = np.arange(4)[:, None] * 0.1
    feet[..., 2] = np.asarray(region_heights)[None, :, None] + np.linspace(0.0, 0.01, 22)
    return feet


def test_sole_calibration_moves_each_region_to_where_it_stands():
    """Each region moves by the median of its lowest point over its slow frames near the ground:
    not by its centroid (the patches are tilted), not by frames that are fast in the source
    points (``slow`` comes from them), within +-max_shift, and not at all (NaN) with too few stances."""
    from pipeline.curation.sole_calibration import SoleCalibrationConfig, stance_offsets

    cfg = SoleCalibrationConfig()

    def slow(points):
        return slow_regions(points, 30.0, ContactConfig())

    heights = (0.0, 0.004, 0.018, -0.012)
    feet = _standing_feet(region_heights=heights)
    feet[:20, 2, :, 2] += 0.03  # a minority of higher stances: the median, not the mean, ignores them
    offsets = stance_offsets(feet, slow(feet), cfg)
    assert offsets == pytest.approx(heights, abs=1e-9)
    # the heights are measured above the ground it is given
    assert stance_offsets(feet + np.array([0.0, 0.0, 0.3]), slow(feet), cfg, ground=0.3) == pytest.approx(heights, abs=1e-6)
    # speeds come from the source points: here those slide in the first 60 frames, whose
    # (filtered) points stand 2 cm higher than the last 30
    source = _standing_feet()
    source[:60, ..., 0] += np.arange(60)[:, None, None] * 0.01  # 30 cm/s
    split = _standing_feet(region_heights=(0.02,) * 4)
    split[60:, ..., 2] -= 0.02
    assert stance_offsets(split, slow(source), cfg) == pytest.approx([0.0] * 4, abs=1e-9)
    # beyond the window (a raised platform, a floating artifact) nothing moves; within it, the
    # shift stops at max_shift either way
    assert np.isnan(stance_offsets(_standing_feet(region_heights=(0.10,) * 4), slow(_standing_feet()), cfg)).all()
    assert stance_offsets(_standing_feet(region_heights=(0.035, -0.035, 0.035, -0.035)), slow(_standing_feet()),
                          cfg) == pytest.approx([cfg.max_shift, -cfg.max_shift] * 2)
    # too few stance frames: NaN (a calibrated sole moves such a region by nothing:
    # tests/test_foot_geometry.py)
    few = _standing_feet(frames=cfg.min_frames - 1, region_heights=(0.02,) * 4)
    assert np.isnan(stance_offsets(few, slow(few), cfg)).all()


def test_curation_grounds_and_calibrates_the_sole_it_stores():
    """End to end on synthetic clips whose floor is not at z = 0: each chunk's foot points are
    the filtered clip's moved down by the estimated ground and by its region's calibration
    offset, and measured again, every calibrated region then stands at z = 0."""
    from pipeline.curation.curate import CurationConfig, curate_clip
    from pipeline.curation.filtering import filter_motion
    from pipeline.curation.sole_calibration import stance_offsets
    from pipeline.foot_geometry import SoleModel
    from pipeline.synthetic import SyntheticConfig, clip_specs, generate

    cfg = CurationConfig()
    synth = SyntheticConfig(clips_per_kind=1)
    calibrated = 0
    for spec in clip_specs(synth)[:3]:
        motion = generate(spec, synth, SoleModel())
        clip = curate_clip(motion, cfg)
        assert abs(clip.ground_offset) > 0.005
        filtered = filter_motion(motion, cfg.filter)
        expected = filtered.foot_points.astype(np.float64)
        expected[..., 2] -= clip.ground_offset + np.nan_to_num(clip.sole_offsets)[:, None]
        for chunk in clip.chunks:
            got = chunk.motion.foot_points
            assert np.allclose(got, expected[chunk.start:chunk.start + len(got)], atol=2e-6)
        finite = np.isfinite(clip.sole_offsets)
        calibrated += finite.sum()
        again = stance_offsets(expected, slow_regions(motion.foot_points, motion.fps, cfg.contact), cfg.sole_calibration)
        assert np.allclose(again[finite], 0.0, atol=1e-6)
    assert calibrated >= 8


def test_sole_calibration_finds_the_climbing_clips_raised_right_foot(motions_dir, skeleton_maps):
    """holosoma's mocap skeleton stands its right foot 1-2 cm above the ground on the floor, and
    higher than its left, by 5 mm at least on average, in every clip (the sole model's adult defaults do not fit it): uncalibrated, the labels miss 13% of the
    frames the joints alone call planted; calibrated, the right regions move down by 1-2.5 cm and
    the labels' recall against that independent reference exceeds 0.97. Body-model clips are not
    calibrated (``sole_offsets`` is None)."""
    import dataclasses

    from pipeline.curation.curate import CurationConfig, curate_clip
    from pipeline.curation.planted import label_agreement
    from pipeline.curation.sole_calibration import SoleCalibrationConfig
    from pipeline.readers.options import ReadOptions
    from pipeline.readers.positional import read_joint_array_motion

    options = ReadOptions(skeleton_maps=skeleton_maps, skeleton_map="holosoma_mocap", fps=120)
    clips = sorted((motions_dir / "holosoma_climb").glob("*/*.npy"))
    assert len(clips) == 5
    calibrated = CurationConfig(ground_level="lowest")
    plain = dataclasses.replace(calibrated, sole_calibration=SoleCalibrationConfig(enabled=False))
    counts = {"plain": np.zeros(3), "calibrated": np.zeros(3)}
    offsets = []
    for path in clips:
        motion = read_joint_array_motion(path, path.stem, options)
        for name, cfg in (("plain", plain), ("calibrated", calibrated)):
            clip = curate_clip(motion, cfg)
            agreement = label_agreement(clip.labels, clip.planted)
            counts[name] += [agreement["true_positive"], agreement["false_positive"], agreement["false_negative"]]
            if name == "plain":
                assert clip.sole_offsets is None
            else:
                offsets.append(clip.sole_offsets)
    # points without a sole (mesh vertices; here left unfiltered, which needs no body model) stay
    unfiltered = dataclasses.replace(calibrated, filter=dataclasses.replace(calibrated.filter, min_frames=10**9))
    mesh = curate_clip(motion.replace(sole=None, body_model="anny"), unfiltered)
    first = mesh.chunks[0].motion
    assert mesh.sole_offsets is None and first.sole is None
    assert np.array_equal(first.foot_points[..., :2], motion.foot_points[:first.num_frames, ..., :2])
    assert np.allclose(first.foot_points[..., 2], motion.foot_points[:first.num_frames, ..., 2] - mesh.ground_offset,
                       atol=1e-6)  # grounded, not calibrated
    offsets = np.array(offsets)  # (clips, 4) LH, LT, RH, RT
    right_above_left = offsets[:, 2:] - offsets[:, :2]  # heel and toe
    assert np.all(right_above_left >= -0.002) and np.all(right_above_left.mean(axis=1) >= 0.005), offsets.round(3)
    assert np.all(offsets[:, 2:] >= 0.009) and np.all(offsets[:, 2:] <= 0.025), offsets.round(3)
    recall = {k: tp / (tp + fn) for k, (tp, fp, fn) in counts.items()}
    precision = {k: tp / (tp + fp) for k, (tp, fp, fn) in counts.items()}
    assert recall["plain"] < 0.90 and recall["calibrated"] > 0.97, recall
    assert precision["calibrated"] > 0.95, precision
