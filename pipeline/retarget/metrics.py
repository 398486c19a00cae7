"""Retargeting quality: the paper's metrics (PHUMA 4.1.3 / Table 2), computed exactly as below,
and the same foot metrics against labels the solver never saw.

Against the shape-adapted human targets. Choices the paper leaves open are stated here.

* **Motion fidelity %**: frames whose mean keypoint position error is < 10 cm **and** whose mean
  per-link orientation error is < 10 degrees. The orientation error of a link is the angle
  between the robot bone and the human bone it is matched to (the configured bones), which is
  defined for every source, including skeleton-only ones.
* **Joint feasibility %**: frames where every joint angle is within ``limit_factor`` (98%) of its
  range (``lower <= q <= upper`` with the scaled bounds, 1e-9 rad tolerance) and every joint speed
  ``|q[t+1] - q[t]| * fps`` (the last frame takes the previous speed) is within 98% of its limit.
* **Non-floating % / non-penetration %** (headline): over (frame, region) pairs with a human
  contact label (the curated planted labels the solver grounded and anti-skated on), the share
  whose robot sole point is at most 1 cm above / at most 1 cm below the ground.
* **Non-skating %** (headline): over (frame, region) pairs in contact at t and t+1, the share
  whose robot sole point moves horizontally slower than 10 cm/s (forward differences).

Beside the headline, figures the solver did not optimise:

* ``non_skating_all_contact``: over every contact (frame, region) pair, lift-off frames
  included, the robot sole point's horizontal speed by central differences < 10 cm/s;
* ``non_floating_planted``, ``non_penetration_planted``, ``non_skating_planted``: the same foot
  metrics (skating by central differences, every frame) on the **independent** planted labels
  computed from the human's joints alone (:mod:`pipeline.curation.planted`), with
  ``planted_pairs`` the (frame, region) pairs behind them.

* ``link_orientation_error_deg`` (SMPL-parameter sources; NaN for others): the mean angle
  between each configured robot link's rotation and the human's global joint rotation,
  rest-aligned (:mod:`pipeline.retarget.orientation`); unlike the bone angle it sees a
  segment's twist.

Also: **MPJPE** (cm): mean keypoint error, global and root-relative (both sides minus their
pelvis); **smoothness**: mean joint jerk |d^3 q / dt^3| (rad/s^3) and mean root jerk (m/s^3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.curation.planted import horizontal_speed
from pipeline.retarget.targets import Targets
from pipeline.robots.config import RobotConfig
from pipeline.robots.model import RobotModel

#: What the dataset method must reach on every robot (issues 3 and 10), percent: the paper's
#: metrics on the solver's contact labels, and the foot metrics on the independent planted labels.
QUALITY_GOALS = {"motion_fidelity": 95.0, "joint_feasibility": 100.0, "non_floating": 99.9,
                 "non_penetration": 99.0, "non_skating": 95.0}
PLANTED_GOALS = {"non_floating_planted": 99.0, "non_penetration_planted": 99.0, "non_skating_planted": 95.0}

FIDELITY_POSITION_M = 0.10
FIDELITY_ANGLE_DEG = 10.0
CONTACT_TOLERANCE_M = 0.01
SKATING_SPEED_MS = 0.10


@dataclass(frozen=True)
class ClipQuality:
    frames: int
    motion_fidelity: float
    joint_feasibility: float
    non_floating: float
    non_penetration: float
    non_skating: float
    contact_pairs: int
    skating_pairs: int
    non_skating_all_contact: float
    non_floating_planted: float
    non_penetration_planted: float
    non_skating_planted: float
    planted_pairs: int
    mpjpe_cm: float
    mpjpe_root_relative_cm: float
    orientation_error_deg: float
    link_orientation_error_deg: float
    joint_jerk: float
    root_jerk: float
    keypoint_error_cm: tuple[float, ...]  # per keypoint (the robot's keypoints' order), mean over frames
    bone_angle_deg: tuple[float, ...]  # per bone (the robot's bones' order), mean over frames

    def as_dict(self) -> dict[str, float | tuple[float, ...]]:
        return dict(self.__dict__)


def _percent(mask: np.ndarray) -> float:
    return float(100.0 * mask.mean()) if mask.size else float("nan")


@dataclass(frozen=True)
class FrameQuality:
    """Per-frame series of one retargeted chunk behind its :class:`ClipQuality` (the four foot
    regions in the order left heel, left toe, right heel, right toe; heights above the ground
    z = 0 and horizontal speeds in the world frame, m and m/s, speeds by central differences).
    The ``*_fails`` masks mark what each headline metric counts as a failure: a frame
    (fidelity, feasibility) or a (frame, region) pair (floating, penetration, skating; skating
    marks frame t when the pair (t, t + 1) slides)."""

    fps: float
    keypoint_error_m: np.ndarray  # (T,) mean keypoint position error
    orientation_error_deg: np.ndarray  # (T,) mean bone angle error
    human_foot_height: np.ndarray  # (T, 4) lowest point of each region of the adapted human
    human_foot_speed: np.ndarray  # (T, 4) each region's centroid
    robot_foot_height: np.ndarray  # (T, 4) the robot's sole points
    robot_foot_speed: np.ndarray  # (T, 4)
    contacts: np.ndarray  # (T, 4) the human's labels (the solver's)
    planted: np.ndarray  # (T, 4) the independent labels (all False without them)
    fidelity_fails: np.ndarray  # (T,)
    feasibility_fails: np.ndarray  # (T,)
    floating_fails: np.ndarray  # (T, 4)
    penetration_fails: np.ndarray  # (T, 4)
    skating_fails: np.ndarray  # (T, 4)


def frame_quality(robot: RobotModel, targets: Targets, points: np.ndarray, joints: np.ndarray,
                  planted: np.ndarray | None = None) -> tuple[FrameQuality, dict[str, np.ndarray]]:
    """Per-frame quality of one retargeted chunk (robot ``points`` (T, P, 3), joint angles (T, n))
    and the samples the clip figures pool (pairs of the headline and independent foot metrics)."""
    fps = targets.fps
    kp = points[:, robot.keypoint_points]
    err = np.linalg.norm(kp - targets.keypoints, axis=-1)  # (T, K)
    bone = points[:, robot.bone_points[:, 1]] - points[:, robot.bone_points[:, 0]]
    u = bone / np.maximum(np.linalg.norm(bone, axis=-1, keepdims=True), 1e-9)
    angle = np.degrees(np.arccos(np.clip(np.sum(u * targets.bone_units, -1), -1.0, 1.0)))  # (T, B)
    fidelity = (err.mean(1) < FIDELITY_POSITION_M) & (angle.mean(1) < FIDELITY_ANGLE_DEG)

    tol = 1e-9
    inside = np.all((joints >= robot.lower - tol) & (joints <= robot.upper + tol), axis=1)
    speed = np.abs(np.diff(joints, axis=0)) * fps
    speed = np.concatenate([speed, speed[-1:]], axis=0) if len(speed) else np.zeros_like(joints)
    slow = np.all(speed <= robot.velocity_limit + tol, axis=1)

    feet = points[:, robot.foot_points]  # (T, 4, 3)
    contact = np.asarray(targets.contacts, bool)
    height = feet[..., 2]
    both = contact[:-1] & contact[1:]
    slide = np.linalg.norm(np.diff(feet[..., :2], axis=0), axis=-1) * fps  # (T - 1, 4)
    central = horizontal_speed(feet, fps)  # (T, 4)
    planted = np.zeros_like(contact) if planted is None else np.asarray(planted, bool)
    skating = np.zeros_like(contact)
    skating[:-1] = both & (slide >= SKATING_SPEED_MS)
    frames = FrameQuality(
        fps=float(fps), keypoint_error_m=err.mean(1), orientation_error_deg=angle.mean(1),
        human_foot_height=targets.foot_points[..., 2].min(axis=2),
        human_foot_speed=horizontal_speed(targets.foot_points.mean(axis=2), fps),
        robot_foot_height=height, robot_foot_speed=central, contacts=contact, planted=planted,
        fidelity_fails=~fidelity, feasibility_fails=~(inside & slow),
        floating_fails=contact & (height > CONTACT_TOLERANCE_M),
        penetration_fails=contact & (height < -CONTACT_TOLERANCE_M), skating_fails=skating)
    samples = {"keypoint_error": err, "angle": angle, "contact_height": height[contact], "slide": slide[both],
               "contact_speed": central[contact], "planted_height": height[planted],
               "planted_speed": central[planted]}
    return frames, samples


def clip_quality(robot: RobotModel, targets: Targets, points: np.ndarray, joints: np.ndarray,
                 root_pos: np.ndarray, planted: np.ndarray | None = None,
                 link_errors: np.ndarray | None = None) -> tuple[ClipQuality, FrameQuality]:
    """Quality of one retargeted chunk: robot ``points`` (T, P, 3) of its motion, joint angles
    (T, n) and root positions (T, 3); ``planted`` (T, 4): the independent planted labels (the
    ``*_planted`` figures are NaN without them); ``link_errors`` (T, O): per-link orientation
    errors in degrees (:func:`pipeline.retarget.orientation.link_orientation_errors`; NaN
    without them). Returns the clip's figures and the per-frame series behind them."""
    fps = targets.fps
    frames, samples = frame_quality(robot, targets, points, joints, planted)
    err = samples["keypoint_error"]
    kp = points[:, robot.keypoint_points]
    pelvis_idx = int(np.flatnonzero(robot.keypoint_smpl == 0)[0])
    rel = np.linalg.norm((kp - kp[:, pelvis_idx:pelvis_idx + 1])
                         - (targets.keypoints - targets.keypoints[:, pelvis_idx:pelvis_idx + 1]), axis=-1)
    z, planted_z = samples["contact_height"], samples["planted_height"]
    q3 = np.diff(joints, n=3, axis=0) * fps**3
    r3 = np.diff(root_pos, n=3, axis=0) * fps**3
    quality = ClipQuality(
        frames=int(len(joints)),
        motion_fidelity=_percent(~frames.fidelity_fails),
        joint_feasibility=_percent(~frames.feasibility_fails),
        non_floating=_percent(z <= CONTACT_TOLERANCE_M),
        non_penetration=_percent(z >= -CONTACT_TOLERANCE_M),
        non_skating=_percent(samples["slide"] < SKATING_SPEED_MS),
        contact_pairs=int(z.size), skating_pairs=int(samples["slide"].size),
        non_skating_all_contact=_percent(samples["contact_speed"] < SKATING_SPEED_MS),
        non_floating_planted=_percent(planted_z <= CONTACT_TOLERANCE_M),
        non_penetration_planted=_percent(planted_z >= -CONTACT_TOLERANCE_M),
        non_skating_planted=_percent(samples["planted_speed"] < SKATING_SPEED_MS),
        planted_pairs=int(planted_z.size),
        mpjpe_cm=float(100.0 * err.mean()), mpjpe_root_relative_cm=float(100.0 * rel.mean()),
        orientation_error_deg=float(samples["angle"].mean()),
        link_orientation_error_deg=float(np.mean(link_errors)) if link_errors is not None else float("nan"),
        joint_jerk=float(np.abs(q3).mean()) if q3.size else 0.0,
        root_jerk=float(np.linalg.norm(r3, axis=-1).mean()) if r3.size else 0.0,
        keypoint_error_cm=tuple((100.0 * err.mean(axis=0)).tolist()),
        bone_angle_deg=tuple(samples["angle"].mean(axis=0).tolist()),
    )
    return quality, frames


#: Per-clip figures with one value per keypoint or bone (the robot's order), pooled part by part
#: and weighted by frames: where the mean errors of :data:`WEIGHTS` come from.
PER_PART = ("keypoint_error_cm", "bone_angle_deg")

#: How each per-clip figure is weighted when clips are pooled: by frames, or by the (frame,
#: region) pairs it was measured on.
WEIGHTS = {
    "motion_fidelity": "frames", "joint_feasibility": "frames", "mpjpe_cm": "frames",
    "mpjpe_root_relative_cm": "frames", "orientation_error_deg": "frames", "joint_jerk": "frames",
    "link_orientation_error_deg": "frames",
    "non_floating": "contact_pairs", "non_penetration": "contact_pairs",
    "non_skating_all_contact": "contact_pairs", "non_skating": "skating_pairs",
    "non_floating_planted": "planted_pairs", "non_penetration_planted": "planted_pairs",
    "non_skating_planted": "planted_pairs",
}


Figures = dict[str, float | list[float]]


def part_names(config: RobotConfig) -> dict[str, list[str]]:
    """The names of the :data:`PER_PART` values of a robot, in its configured order: its
    keypoints (SMPL joints), and its bones as ``human parent-human child`` (with the robot's
    points as well where two bones share a human pair)."""
    pairs = [f"{b[0]}-{b[1]}" for b in config.bones]
    bones = [pair if pairs.count(pair) == 1 else f"{pair} ({b[2]}-{b[3]})" for pair, b in zip(pairs, config.bones)]
    return {"keypoint_error_cm": list(config.keypoints), "bone_angle_deg": bones}


def name_parts(figures: Figures, names: dict[str, list[str]]) -> dict[str, float | dict[str, float]]:
    """``figures`` (from :func:`aggregate`) with the :data:`PER_PART` lists made dicts by
    ``names`` (:func:`part_names`). A list of another length than its names is an error: the
    table was written for another robot configuration (rerun the retargeting)."""
    out: dict[str, float | dict[str, float]] = {}
    for key, value in figures.items():
        if key in names:
            if len(value) != len(names[key]):
                raise ValueError(f"{key}: {len(value)} values for the configured {len(names[key])} "
                                 f"({', '.join(names[key])}): the quality table is of another robot "
                                 f"configuration, retarget again")
            value = dict(zip(names[key], value))
        out[key] = value
    return out


def aggregate(rows: list[dict]) -> Figures:
    """Dataset figures from per-clip rows, each weighted as :data:`WEIGHTS` says (so every
    frame or contact pair counts once), and the per-keypoint and per-bone means of
    :data:`PER_PART` (lists, frame-weighted, when the rows have them). A row with ``failed`` set (the method could not
    retarget the chunk) counts its frames as failing every percentage metric; ``clips`` and
    ``failed_clips`` count the rows."""
    if not rows:
        return {}
    failed = np.array([bool(r.get("failed", False)) for r in rows])
    out: Figures = {}
    for key, weight in WEIGHTS.items():
        values = np.array([r.get(key, np.nan) for r in rows], dtype=np.float64)
        weights = np.array([r.get(weight, 0) for r in rows], dtype=np.float64)
        if key == "motion_fidelity" or key == "joint_feasibility":
            values = np.where(failed, 0.0, values)  # a failed chunk is no motion at all
        keep = (weights > 0) & np.isfinite(values)
        out[key] = float(np.average(values[keep], weights=weights[keep])) if keep.any() else float("nan")
    for key in PER_PART:  # failed chunks have none (they count in the percentages above)
        parts = [(np.asarray(r[key], np.float64), r["frames"]) for r, fail in zip(rows, failed)
                 if not fail and r.get(key) is not None and len(r[key])]
        if parts:
            values = np.stack([p for p, _ in parts])
            weights = np.where(np.isfinite(values), np.array([w for _, w in parts], np.float64)[:, None], 0.0)
            total = weights.sum(axis=0)
            pooled = np.where(total > 0, (weights * np.nan_to_num(values)).sum(axis=0) / np.maximum(total, 1e-300),
                              np.nan)
            out[key] = pooled.tolist()
    out["clips"] = len(rows)
    out["failed_clips"] = int(failed.sum())
    out["frames"] = int(sum(r["frames"] for r in rows))
    out["planted_pairs"] = int(sum(r.get("planted_pairs", 0) for r in rows))
    return out
