"""Shape adaptation (SINK): the human body made to the robot's proportions.

Robot proportions are measured on the robot's ``t_pose`` (arms out, legs straight). The human
side is adapted in two steps:

1. **Body model fit** (SMPL-parameter sources only), once per robot and body model: Anny
   phenotypes (or SMPL-X betas) minimising the squared differences between the body's rest bone
   lengths and the robot's (:func:`fit_body_shape`). Chunks are re-posed with the fitted body and
   re-grounded.
2. **Per-bone scaling** (every source; the only adaptation a skeleton-only source allows): each
   SMPL bone is scaled to the robot's length of the bone group it belongs to, and the pelvis
   trajectory by the leg-length ratio, so that planted feet stay planted
   (:func:`scale_skeleton`). After step 1 these scales are close to 1.

Scale groups (robot length / human length): hip offset, thigh, shin (also the foot), upper arm,
forearm, and the torso (pelvis to shoulder; also spine, neck, head and collars). Left and right
use their own lengths.

3. **Pelvis placement**: a robot's pelvis keypoint (its pelvis link, or a point on it) sits
   elsewhere relative to its hip joints than SMPL's pelvis relative to SMPL's: higher (G1 13
   cm, H1-2 16 cm, against 9 cm for an adult; the robots' hips are also much wider), and on
   some robots in front of or behind them. Scaling bones keeps the human's, so the robot could only match its pelvis
   by crouching or leaning. The human pelvis is therefore placed at the robot's offset from the
   hips' midpoint (forward, left, up), in the human pelvis frame (:func:`place_pelvis`); the
   bones from the pelvis follow.
4. **Foot twist**: how far each robot foot can turn about the vertical relative to its pelvis
   (the yaw joints of the leg, such as a hip yaw, at their limits; :func:`foot_yaw_ranges`).
   Humans turn a planted foot against the pelvis by up to ~45 degrees; the H1-2 allows 24
   (the G1 155). :mod:`pipeline.retarget.twist` keeps the targets inside this range.
5. **Ankle height**: a human ankle joint sits higher above its sole (8-9 cm, still 6 cm after
   scaling to a G1) than a robot's ankle keypoint above its sole points (3.5 cm on the G1).
   Matched as they are, the robot's sole would hover that difference above the ground wherever
   no contact term pulls it down (and the ground and keypoint terms fight where one does). The
   human's sole is therefore placed at the robot's ankle height below the ankle before the
   chunk is re-grounded: the whole body comes down by the difference, its pose unchanged
   (:func:`sole_offset`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.robots.kinematics import Kinematics
from pipeline.robots.model import RobotModel
from pipeline.skeleton import JOINT_INDEX as J
from pipeline.skeleton import FOOT_REGIONS, SMPL_JOINTS, SMPL_PARENTS

#: Robot point pairs and human joint pairs measuring each scale group.
GROUPS: dict[str, tuple[str, str]] = {
    "left_hip_offset": ("pelvis", "left_hip"), "right_hip_offset": ("pelvis", "right_hip"),
    "left_thigh": ("left_hip", "left_knee"), "right_thigh": ("right_hip", "right_knee"),
    "left_shin": ("left_knee", "left_ankle"), "right_shin": ("right_knee", "right_ankle"),
    "left_torso": ("pelvis", "left_shoulder"), "right_torso": ("pelvis", "right_shoulder"),
    "left_upper_arm": ("left_shoulder", "left_elbow"), "right_upper_arm": ("right_shoulder", "right_elbow"),
    "left_forearm": ("left_elbow", "left_wrist"), "right_forearm": ("right_elbow", "right_wrist"),
}

#: Scale group of the bone ending at each SMPL joint (joint 0, the pelvis, has no bone).
BONE_GROUP: dict[str, str] = {
    "left_hip": "left_hip_offset", "right_hip": "right_hip_offset",
    "left_knee": "left_thigh", "right_knee": "right_thigh",
    "left_ankle": "left_shin", "right_ankle": "right_shin",
    "left_foot": "left_shin", "right_foot": "right_shin",
    "spine1": "torso", "spine2": "torso", "spine3": "torso", "neck": "torso", "head": "torso",
    "left_collar": "left_torso", "right_collar": "right_torso",
    "left_shoulder": "left_torso", "right_shoulder": "right_torso",
    "left_elbow": "left_upper_arm", "right_elbow": "right_upper_arm",
    "left_wrist": "left_forearm", "right_wrist": "right_forearm",
}


#: (G, 2) SMPL joint indices of each scale group's ends, in the order of ``GROUPS``.
_GROUP_ENDS = np.array([[J[a], J[b]] for a, b in GROUPS.values()])
_PARENTS = np.array(SMPL_PARENTS)


def _depth(k: int) -> int:
    """Joint ``k``'s depth in the SMPL tree (the pelvis: 0)."""
    return 0 if k == 0 else 1 + _depth(SMPL_PARENTS[k])


#: The SMPL joints below the pelvis grouped by their depth in the tree, shallowest first.
_LEVELS = [np.array([k for k in range(1, len(SMPL_PARENTS)) if _depth(k) == d])
           for d in range(1, 1 + max(_depth(k) for k in range(len(SMPL_PARENTS))))]
#: The ankle each foot region of ``FOOT_REGIONS`` moves with.
_REGION_ANKLES = np.array([J[region.split("_")[0] + "_ankle"] for region in FOOT_REGIONS])


@dataclass(frozen=True)
class RobotProportions:
    """Lengths (m) of the scale groups on the robot's t-pose, its leg length, the offset of its
    pelvis keypoint from the midpoint of its hip keypoints (m, (3,): forward, left, up in the
    robot's pelvis frame, :func:`pelvis_frame`), the height of its ankle keypoints above
    their lowest sole point (m, the mean of both feet), and the yaw range of each foot's
    heel-to-toe direction relative to the pelvis forward axis (rad, (2, 2): left, right x
    lower, upper)."""

    lengths: dict[str, float]
    pelvis_offset: np.ndarray
    ankle_height: float
    foot_yaw: np.ndarray

    @property
    def leg(self) -> float:
        return 0.5 * sum(self.lengths[f"{s}_thigh"] + self.lengths[f"{s}_shin"] for s in ("left", "right"))


def robot_proportions(robot: RobotModel) -> RobotProportions:
    """Group lengths measured by forward kinematics on ``t_pose``."""
    kin = Kinematics(robot)
    q = robot.configuration(np.array([[0.0, 0.0, robot.config.default_root_height]]),
                            np.eye(3)[None], robot.pose_vector(robot.config.t_pose)[None])
    points = kin.points(q)[0]
    index = {name: i for i, name in enumerate(robot.point_names)}
    robot_points = {smpl: index[point] for smpl, point in robot.config.keypoints.items()}
    lengths = {g: float(np.linalg.norm(points[robot_points[b]] - points[robot_points[a]]))
               for g, (a, b) in GROUPS.items()}
    feet = points[robot.foot_points].reshape(2, 2, 3)  # [left heel, left toe], [right heel, right toe]
    ankles = np.array([points[robot_points[f"{side}_ankle"]] for side in ("left", "right")])
    ankle_height = float(np.mean(ankles[:, 2] - feet[..., 2].min(axis=1)))
    left_hip, right_hip = points[robot_points["left_hip"]], points[robot_points["right_hip"]]
    pelvis_offset = pelvis_frame(left_hip, right_hip).T @ (points[robot_points["pelvis"]] - 0.5 * (left_hip + right_hip))
    return RobotProportions(lengths, pelvis_offset, ankle_height, foot_yaw_ranges(robot, kin, q))


def pelvis_frame(left_hip: np.ndarray, right_hip: np.ndarray) -> np.ndarray:
    """The robot's pelvis frame (3, 3; columns forward, left, up) on its t-pose, built as the
    human's is (:func:`pipeline.retarget.targets.hip_frames`), up towards the world's vertical
    (the root stands upright): whatever axes the robot's root link has."""
    from pipeline.retarget.targets import hip_frames

    return hip_frames(left_hip, right_hip, np.array([0.0, 0.0, 1.0]))


def foot_yaw_ranges(robot: RobotModel, kin: Kinematics, q: np.ndarray) -> np.ndarray:
    """Yaw range (2, 2) (rad; left, right x lower, upper) of each foot's heel-to-toe direction
    about the world vertical, relative to the root's forward axis, from configuration ``q`` (1,
    nq) with the root upright and facing +X: the leg joints that turn the foot about the vertical (yaw rate
    of at least 0.7 rad per rad by the point Jacobians; a hip yaw is near 1, pitch and roll
    joints near 0) are set to the bounds that turn it furthest each way, and the foot's yaw is
    read by forward kinematics."""
    points, jac = kin.points_and_jacobians(q)
    out = np.empty((2, 2))
    for side in range(2):
        heel, toe = robot.foot_points[2 * side], robot.foot_points[2 * side + 1]
        d = points[0, toe, :2] - points[0, heel, :2]
        dd = jac[0, toe, :2, 6:] - jac[0, heel, :2, 6:]  # (2, n) over the joints
        rate = (d[0] * dd[1] - d[1] * dd[0]) / max(float(d @ d), 1e-12)
        yaw_joints = np.abs(rate) >= 0.7
        for end, direction in enumerate((-1.0, 1.0)):
            turned = q.copy()
            bounds = np.where(direction * rate > 0, robot.upper, robot.lower)
            turned[0, 7:][yaw_joints] = bounds[yaw_joints]
            feet = kin.points(turned)[0]
            heading = feet[toe, :2] - feet[heel, :2]
            out[side, end] = np.arctan2(heading[1], heading[0])
    return out


def human_lengths(joints: np.ndarray) -> dict[str, float]:
    """Median group lengths (m) over the frames of a clip's joints (T, 22, 3)."""
    lengths = np.linalg.norm(joints[:, _GROUP_ENDS[:, 1]] - joints[:, _GROUP_ENDS[:, 0]], axis=-1)  # (T, G)
    return dict(zip(GROUPS, np.median(lengths, axis=0).tolist()))


def bone_scales(human: dict[str, float], robot: RobotProportions) -> tuple[np.ndarray, float]:
    """Scale of the bone ending at each SMPL joint (22,) and of the pelvis trajectory."""
    ratio = {g: robot.lengths[g] / max(human[g], 1e-6) for g in GROUPS}
    ratio["torso"] = 0.5 * (ratio["left_torso"] + ratio["right_torso"])
    scales = np.ones(len(SMPL_JOINTS))
    for name, group in BONE_GROUP.items():
        scales[J[name]] = ratio[group]
    human_leg = 0.5 * sum(human[f"{s}_thigh"] + human[f"{s}_shin"] for s in ("left", "right"))
    return scales, robot.leg / max(human_leg, 1e-6)


def place_pelvis(joints: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """Joints (T, 22, 3) with the pelvis at ``offset`` (3,: forward, left, up; m) from the hips'
    midpoint in the pelvis frame (the frame of :func:`pipeline.retarget.targets.pelvis_frames`:
    columns forward, left, up)."""
    from pipeline.retarget.targets import pelvis_frames

    out = joints.copy()
    mid = 0.5 * (joints[:, J["left_hip"]] + joints[:, J["right_hip"]])
    frames = pelvis_frames(joints)
    forward, left, up = offset
    out[:, J["pelvis"]] = mid + (forward * frames[..., 0] + left * frames[..., 1] + up * frames[..., 2])
    return out


def sole_offset(joints: np.ndarray, foot_points: np.ndarray, ankle_height: float) -> float:
    """How far (m) the human's ankles sit above their soles beyond ``ankle_height``: the median
    over frames and feet of (ankle height - the lowest point of that foot's regions) minus it.
    Raising the foot points by this much puts the human sole where the robot's would be."""
    lowest = foot_points[..., 2].min(axis=-1).reshape(len(joints), 2, 2).min(axis=-1)  # (T, 2 feet)
    ankles = joints[:, [J["left_ankle"], J["right_ankle"]], 2]
    return float(np.median(ankles - lowest)) - ankle_height


def scale_skeleton(joints: np.ndarray, foot_points: np.ndarray, scales: np.ndarray,
                   root_scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Joints (T, 22, 3) rebuilt from the scaled pelvis outwards with bone ``k`` scaled by
    ``scales[k]``; foot points (T, 4, K, 3) follow their ankle and scale with the shin. The
    pelvis trajectory is scaled about the origin (ground z = 0 stays at 0)."""
    out = np.empty_like(joints, dtype=np.float64)
    out[:, 0] = root_scale * joints[:, 0]
    for level in _LEVELS:  # the joints of one tree depth at once, their parents already placed
        parents = _PARENTS[level]
        out[:, level] = out[:, parents] + scales[level, None] * (joints[:, level] - joints[:, parents])
    # each region's points as one row of numbers (T, 4, 3K), its ankle tiled along it: whole
    # rows at a time, where broadcasting over the last axis (3) would loop three numbers at a time
    frames, regions, count = foot_points.shape[:3]
    ankles = _REGION_ANKLES
    rel = foot_points.reshape(frames, regions, count * 3) - np.tile(joints[:, ankles], (1, 1, count))
    feet = np.tile(out[:, ankles], (1, 1, count)) + scales[ankles, None] * rel
    return out, feet.reshape(foot_points.shape)
