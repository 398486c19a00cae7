"""Per-link orientation error against the human's global joint rotations (SMPL-parameter sources).

The bone-direction angle of the fidelity metric cannot see a segment's twist about its own
axis (a forearm rolled palm-up, a thigh turned in). Where a source carries joint rotations,
each configured robot link (``orientations`` in the robot config: SMPL joint -> link) is
compared with the human's global rotation of that joint, both *rest-aligned*:

* the human's canonical global rotation ``H_k(t)`` (Z-up world, relative to the canonical rest
  T-pose: facing +X, left +Y, arms along the shoulder line, legs down, feet flat forward;
  :func:`pipeline.body_models.base.canonical_global_rotations`);
* the robot link's world rotation ``L_k(t)`` relative to its rotation in that same rest
  posture, ``D_k = L_k(t) R_k^T``, where ``R_k`` is the link's rotation at the robot's
  ``t_pose`` (root upright, facing +X), turned by the smallest rotation that lays the robot's
  bone from that joint along the rest T-pose's direction (:data:`REST_DIRECTIONS`): the G1's
  and H1-2's elbows bend the forearm 90 degrees forward at their zero, beyond their range to
  straighten. A wrist link takes its forearm's correction.

The error of link ``k`` at frame ``t`` is the angle of ``D_k(t)^T H_k(t)`` (degrees).
"""

from __future__ import annotations

import numpy as np

from pipeline.robots.kinematics import Kinematics
from pipeline.robots.model import RobotModel
from pipeline.rotations import rotvec_to_matrix
from pipeline.skeleton import SMPL_JOINTS, SMPL_PARENTS

#: Bone directions of the canonical rest T-pose (Z-up, facing +X, left +Y) by the SMPL joint
#: the bone starts at; links not listed rest as the robot's t_pose holds them (pelvis, torso,
#: feet flat forward) or take their parent's correction (wrists).
REST_DIRECTIONS: dict[str, tuple[float, float, float]] = {
    "left_hip": (0.0, 0.0, -1.0), "right_hip": (0.0, 0.0, -1.0),
    "left_knee": (0.0, 0.0, -1.0), "right_knee": (0.0, 0.0, -1.0),
    "left_shoulder": (0.0, 1.0, 0.0), "right_shoulder": (0.0, -1.0, 0.0),
    "left_elbow": (0.0, 1.0, 0.0), "right_elbow": (0.0, -1.0, 0.0),
}
_INHERITS = {"left_wrist": "left_elbow", "right_wrist": "right_elbow"}


def _aligning(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation (3, 3) taking unit vector ``a`` onto unit vector ``b`` (a half turn
    about an axis perpendicular to ``a`` when they are opposite)."""
    axis = np.cross(a, b)
    s = float(np.linalg.norm(axis))
    if s < 1e-9:
        axis, s = np.cross(a, np.eye(3)[int(np.argmin(np.abs(a)))]), 0.0
    return rotvec_to_matrix(axis / np.linalg.norm(axis) * np.arctan2(s, float(a @ b)))


def rest_rotations(robot: RobotModel, kin: Kinematics) -> np.ndarray:
    """``R_k`` (O, 3, 3): each compared link's world rotation in the rest T-pose (see module)."""
    q = robot.configuration(np.array([[0.0, 0.0, robot.config.default_root_height]]), np.eye(3)[None],
                            robot.pose_vector(robot.config.t_pose)[None])
    points, links = (v[0] for v in kin.points_and_rotations(q, robot.orientation_joint))
    compared = {SMPL_JOINTS[s] for s in robot.orientation_smpl}
    corrections: dict[str, np.ndarray] = {}
    for joint, direction in REST_DIRECTIONS.items():
        if joint not in compared and not any(_INHERITS.get(c) == joint for c in compared):
            continue
        bones = [k for k, (h0, h1) in enumerate(robot.bone_smpl)
                 if SMPL_JOINTS[h0] == joint and SMPL_PARENTS[h1] == h0]  # down the limb
        if len(bones) != 1:
            raise KeyError(f"robot {robot.name}: the orientation of {joint!r} needs exactly one configured bone "
                           f"from it down its limb, found {len(bones)}")
        a, b = robot.bone_points[bones[0]]
        bone = points[b] - points[a]
        corrections[joint] = _aligning(bone / np.linalg.norm(bone), np.asarray(direction))
    out = np.empty_like(links)
    for k, smpl in enumerate(robot.orientation_smpl):
        name = SMPL_JOINTS[smpl]
        out[k] = corrections.get(_INHERITS.get(name, name), np.eye(3)) @ links[k]
    return out


def link_orientation_errors(links: np.ndarray, rest: np.ndarray, human: np.ndarray) -> np.ndarray:
    """Angles (T, O) in degrees between each robot link's rest-aligned rotation ``L R^T``
    (``links`` (T, O, 3, 3) world rotations, ``rest`` (O, 3, 3)) and the human's global
    rotation ``human`` (T, O, 3, 3)."""
    delta = links @ np.swapaxes(rest, -1, -2)
    trace = np.einsum("toij,toij->to", delta, human)  # trace(delta^T human)
    return np.degrees(np.arccos(np.clip(0.5 * (trace - 1.0), -1.0, 1.0)))
