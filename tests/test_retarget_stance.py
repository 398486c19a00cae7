"""The targets' stance feet put back at the human's sole heights (pipeline.retarget.stance):
the leg re-bent with its lengths kept, the shift faded in and out, and on a real crouching
recording (CMU 02_10, the H1-2's hardest) the planted target soles at the human's."""

from dataclasses import replace

import numpy as np
import pytest
from omegaconf import OmegaConf

from pipeline.config import build, compose
from pipeline.curation.curate import curate_clip
from pipeline.curation.ground import estimate_ground
from pipeline.curation.shards import curation_config
from pipeline.readers.positional import read_amc_motion
from pipeline.retarget.run import RetargetConfig, Retargeter
from pipeline.retarget.stance import rebend_leg, stance_shift, stand_on_stance_feet
from pipeline.robots.config import RobotConfig
from pipeline.robots.model import load_robot
from pipeline.skeleton import JOINT_INDEX as J


def _legs(frames: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    hip = rng.normal(0.0, 0.3, (frames, 3)) + [0.0, 0.0, 0.9]
    knee = hip + rng.normal(0.0, 1.0, (frames, 3)) * 0.1 + [0.05, 0.0, -0.4]
    ankle = knee + rng.normal(0.0, 1.0, (frames, 3)) * 0.1 + [-0.03, 0.0, -0.4]
    return hip, knee, ankle


def test_a_rebent_leg_keeps_its_lengths_and_its_bending_side():
    hip, knee, ankle = _legs(200)
    thigh, shin = (np.linalg.norm(b - a, axis=-1) for a, b in ((hip, knee), (knee, ankle)))
    goal = ankle + np.random.default_rng(1).uniform(-0.06, 0.06, (200, 1)) * [0.0, 0.0, 1.0]
    forward = np.tile([1.0, 0.0, 0.0], (200, 1))
    new_knee, new_ankle = rebend_leg(hip, knee, ankle, goal, forward)
    assert np.allclose(np.linalg.norm(new_knee - hip, axis=-1), thigh, atol=1e-9)
    assert np.allclose(np.linalg.norm(new_ankle - new_knee, axis=-1), shin, atol=1e-9)
    reach = np.linalg.norm(goal - hip, axis=-1)
    reachable = (reach <= thigh + shin) & (reach >= np.abs(thigh - shin))
    assert reachable.mean() > 0.5 and (~reachable).any()  # both cases occur
    assert np.allclose(new_ankle[reachable], goal[reachable], atol=1e-9)
    # beyond reach: as far as the leg goes, towards the goal
    far = ~reachable & (reach > thigh + shin)
    direction = (goal - hip)[far] / reach[far, None]
    assert far.any() and np.allclose(new_ankle[far], hip[far] + direction * (thigh + shin)[far, None], atol=1e-9)
    # the knee stays on the side of the hip-ankle line it was on
    def side(k, a):
        u = (a - hip) / np.linalg.norm(a - hip, axis=-1, keepdims=True)
        s = k - hip
        return s - np.sum(s * u, -1, keepdims=True) * u
    same_side = np.sum(side(knee, ankle) * side(new_knee, new_ankle), -1)
    bent = (reach < thigh + shin - 1e-3) & (reach > np.abs(thigh - shin) + 1e-3)  # a knee off the line
    assert (same_side[bent] > 0).all() and (same_side > -1e-12).all()
    # no shift, no change
    same_knee, same_ankle = rebend_leg(hip, knee, ankle, ankle, forward)
    assert np.allclose(same_knee, knee, atol=1e-9) and np.allclose(same_ankle, ankle, atol=1e-9)


def test_a_straight_leg_shortened_bends_forward():
    hip = np.array([[0.0, 0.1, 0.9]])
    knee, ankle = hip - [0.0, 0.0, 0.4], hip - [0.0, 0.0, 0.8]
    new_knee, new_ankle = rebend_leg(hip, knee, ankle, ankle + [0.0, 0.0, 0.05], np.array([[1.0, 0.0, 0.0]]))
    assert np.allclose(new_ankle, ankle + [0.0, 0.0, 0.05]) and new_knee[0, 0] > 0.05
    assert np.isclose(np.linalg.norm(new_knee - hip), 0.4) and np.isclose(np.linalg.norm(new_ankle - new_knee), 0.4)
    # a goal nearer the hip than the leg folds: as near as the lengths allow
    short_knee, short_ankle = rebend_leg(hip, knee, knee + [0.35, 0.0, 0.0], hip - [0.0, 0.0, 0.01],
                                         np.array([[1.0, 0.0, 0.0]]))
    assert np.isclose(np.linalg.norm(short_ankle - hip), 0.05) and np.isclose(np.linalg.norm(short_knee - hip), 0.4)


def test_the_shift_holds_on_stance_and_fades_out_linearly():
    frames, blend = 20, 3
    contacts = np.zeros((frames, 2), bool)
    contacts[5:9, 0] = True  # heel on 5..8
    contacts[7:9, 1] = True  # toe joins on 7, 8
    target = np.full((frames, 2), 0.05)
    target[:, 1] = 0.08
    human = np.full((frames, 2), 0.01)
    human[:, 1] = 0.00
    shift = stance_shift(target, human, contacts, blend)
    # heel alone: 0.01 - 0.05; heel and toe: min(0.01, 0.00) - min(0.05, 0.08)
    assert np.allclose(shift[5:7], -0.04) and np.allclose(shift[7:9], -0.05)
    assert np.allclose(shift[[4, 3, 2, 1]], -0.04 * np.array([3, 2, 1, 0]) / 4)
    assert np.allclose(shift[[9, 10, 11, 12]], -0.05 * np.array([3, 2, 1, 0]) / 4)
    assert (shift[:2] == 0).all() and (shift[12:] == 0).all()
    assert (stance_shift(target, human, np.zeros_like(contacts), blend) == 0).all()
    with pytest.raises(ValueError, match="blend_frames"):
        stance_shift(target, human, contacts, -1)


def test_between_close_stances_the_shift_is_blended_continuously():
    """Two stances 4 frames apart with different shifts: no dip to zero, no jump at the
    midpoint; each stance's own frames keep their shift, and a long gap returns to zero."""
    frames, blend = 40, 3
    contacts = np.zeros((frames, 1), bool)
    contacts[2:5] = contacts[9:12] = contacts[30:33] = True
    target, human = np.full((frames, 1), 0.04), np.zeros((frames, 1))
    target[9:12], target[30:33] = 0.01, 0.02
    shift = stance_shift(target, human, contacts, blend)
    assert np.allclose(shift[2:5], -0.04) and np.allclose(shift[9:12], -0.01) and np.allclose(shift[30:33], -0.02)
    gap = shift[4:10]  # from the last frame of one stance to the first of the next
    assert (gap <= -0.01 + 1e-12).all() and (gap >= -0.04 - 1e-12).all()  # between the two shifts
    assert np.all(np.diff(gap) >= -1e-12)  # monotone: from -4 cm to -1 cm, no dip, no step
    assert np.allclose(shift[[12, 13, 14, 15]], -0.01 * np.array([3, 2, 1, 0]) / 4)
    assert (shift[15:27] == 0).all()  # far from either stance: untouched
    assert np.allclose(shift[[26, 27, 28, 29]], -0.02 * np.array([0, 1, 2, 3]) / 4)


def test_legs_far_from_any_stance_are_left_exactly_as_they_were(crouch):
    """stand_on_stance_feet on a real chunk with its contacts cut to one stretch of the left
    foot: only the left leg's knee, ankle, foot and sole points change, only on that stretch
    and its fade, and the right leg and every other joint are bit-identical."""
    chunks, config, robot = crouch
    m, labels = chunks[0].motion, chunks[0].labels
    target = Retargeter(robot, replace(config, stance_blend_s=None)).targets(
        m.joints.astype(np.float64), m.foot_points.astype(np.float64), labels, m.fps)
    contacts = np.zeros_like(labels)
    contacts[40:60, :2] = labels[40:60, :2]
    assert contacts.any()
    human = target.foot_points.copy()
    human[..., 2] = np.minimum(human[..., 2], 0.0) - 0.03  # 3 cm below: every stance frame moves
    forward = np.tile([1.0, 0.0, 0.0], (target.num_frames, 1))
    joints, feet = stand_on_stance_feet(target.joints, target.foot_points, human, contacts, forward, m.fps, 0.1)
    fade = int(round(0.1 * m.fps)) + 1
    window = np.zeros(target.num_frames, bool)
    window[40 - fade + 1:60 + fade - 1] = True
    left = [J["left_knee"], J["left_ankle"], J["left_foot"]]
    others = [k for k in range(22) if k not in left]
    assert np.array_equal(joints[:, others], target.joints[:, others])
    assert np.array_equal(joints[~window], target.joints[~window]) and np.array_equal(feet[~window], target.foot_points[~window])
    assert np.array_equal(feet[:, 2:], target.foot_points[:, 2:])
    stance = contacts.any(axis=1)
    assert (np.abs(joints[stance][:, left] - target.joints[stance][:, left]).max(axis=(1, 2)) > 1e-3).all()
    with pytest.raises(ValueError, match="stance_blend_s"):
        stand_on_stance_feet(target.joints, target.foot_points, human, contacts, forward, m.fps, -0.1)
    with pytest.raises(ValueError, match="stance_blend_s"):
        replace(config, stance_blend_s=-0.1)


@pytest.fixture()
def crouch(motions_dir, options):
    cfg = compose(["dataset=shared"])
    motion = read_amc_motion(motions_dir / "cmu_asfamc" / "02_10.amc", "02_10", options)
    chunks = [c for c in curate_clip(motion, curation_config(cfg, "cmu_asfamc")).chunks if c.kept]
    assert chunks
    config = build(RetargetConfig, OmegaConf.to_container(cfg.retarget, resolve=True))
    robot = load_robot(build(RobotConfig, OmegaConf.to_container(cfg.robots["h1_2"], resolve=True)))
    return chunks, config, robot


@pytest.mark.parametrize("uniform", [False, True], ids=["shape-adapted", "uniform (IK)"])
def test_on_a_real_crouch_the_planted_target_soles_stand_at_the_humans(crouch, uniform):
    chunks, config, robot = crouch
    plain = Retargeter(robot, replace(config, stance_blend_s=None))
    stand = Retargeter(robot, replace(config, stance_blend_s=0.1))
    gaps = {"plain": [], "stance": []}
    for chunk in chunks:
        m = chunk.motion
        joints, feet = m.joints.astype(np.float64), m.foot_points.astype(np.float64)
        human = feet[..., 2].min(axis=-1) - estimate_ground(feet, config.ground_band)  # (T, 4)
        a = plain.targets(joints, feet, chunk.labels, m.fps, uniform=uniform)
        b = stand.targets(joints, feet, chunk.labels, m.fps, uniform=uniform)
        for name, t in (("plain", a), ("stance", b)):
            target = t.foot_points[..., 2].min(axis=-1)
            for regions in ((0, 1), (2, 3)):  # per foot: its lowest planted region
                held = chunk.labels[:, regions]
                on = held.any(axis=1)
                lowest = [np.where(held, h[:, regions], np.inf).min(axis=1)[on] for h in (target, human)]
                gaps[name].append(np.abs(lowest[0] - lowest[1]))
                if name == "stance":  # a foot left off the human's height: its leg is at full reach
                    side = "left" if regions[0] == 0 else "right"
                    off = np.flatnonzero(on)[np.abs(lowest[0] - lowest[1]) > 1e-6]
                    hip, knee, ankle = (t.joints[off, J[f"{side}_{n}"]] for n in ("hip", "knee", "ankle"))
                    reach = np.linalg.norm(ankle - hip, axis=-1)
                    legs = np.linalg.norm(knee - hip, axis=-1) + np.linalg.norm(ankle - knee, axis=-1)
                    assert np.allclose(reach, legs, atol=1e-9), (side, off)
        # the legs keep their (scaled) lengths, the hips and the upper body do not move
        for side in ("left", "right"):
            for u, v in (("hip", "knee"), ("knee", "ankle"), ("ankle", "foot")):
                la, lb = (np.linalg.norm(t.joints[:, J[f"{side}_{v}"]] - t.joints[:, J[f"{side}_{u}"]], axis=-1)
                          for t in (a, b))
                assert np.allclose(la, lb, atol=1e-9), (side, u, v)
        legs = [J[f"{s}_{n}"] for s in ("left", "right") for n in ("knee", "ankle", "foot")]
        rest = [k for k in range(22) if k not in legs]
        assert np.array_equal(a.joints[:, rest], b.joints[:, rest])
    plain_gap, stance_gap = np.concatenate(gaps["plain"]), np.concatenate(gaps["stance"])
    # the widened hips lift a planted target foot off the human's height (a fifth of the stance
    # frames by over 1 cm here, by up to ~5 cm); scaled uniformly (the hips as wide, to the
    # legs, as the human's), the feet stand ...
    if uniform:
        assert (plain_gap > 0.01).mean() < 0.01
    else:
        assert (plain_gap > 0.01).mean() > 0.15 and plain_gap.max() > 0.04
    # ... and the stance targets stand where the human does, but where the leg cannot reach
    assert np.median(stance_gap) < 1e-9 and (stance_gap > 0.01).mean() < 0.01 and stance_gap.max() < 0.015
