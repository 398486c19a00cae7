"""The robot: an immutable Pinocchio model plus the retargeting correspondences, and the
Pinocchio-based kinematics of named points (positions and world-frame Jacobians).

Configuration vectors are Pinocchio's: ``q = [root position (3, world), root quaternion (4,
xyzw), joint angles (n)]``; velocities ``v = [linear (3), angular (3) in the root frame, joint
rates (n)]``. MuJoCo stores the same root quaternion as wxyz; :func:`mujoco_qpos` converts.
Every MJCF hinge is a degree of freedom (nothing is frozen).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from pipeline.robots.config import RobotConfig
from pipeline.skeleton import FOOT_REGIONS, JOINT_INDEX


def mjcf_path(config: RobotConfig) -> Path:
    """The robot's MJCF file: ``mjcf`` if given, else the ``robot_descriptions`` module's."""
    if config.mjcf:
        path = Path(config.mjcf)
        if not path.is_file():
            raise FileNotFoundError(f"robot {config.name}: MJCF file {path} not found")
        return path
    if config.robot_description:
        module = importlib.import_module(f"robot_descriptions.{config.robot_description}")
        return Path(module.MJCF_PATH)
    raise ValueError(f"robot {config.name}: give `mjcf` or `robot_description`")


@dataclass(frozen=True)
class RobotModel:
    """Immutable robot description. Point ``i`` is attached to Pinocchio joint
    ``point_joint[i]`` at ``point_offset[i]`` (joint frame); ``point_support[i]`` marks the
    velocity coordinates of its kinematic chain (the columns its Jacobian can have), and
    ``point_moves[i]`` those of them that move it (:func:`_point_moves`)."""

    config: RobotConfig
    path: Path
    model: pin.Model
    joint_names: tuple[str, ...]
    lower: np.ndarray  # (n,) limit_factor * MJCF range
    upper: np.ndarray
    velocity_limit: np.ndarray  # (n,) limit_factor * rad/s
    point_names: tuple[str, ...]
    point_joint: np.ndarray
    point_offset: np.ndarray
    point_support: np.ndarray  # (P, nv) bool
    point_moves: np.ndarray  # (P, nv) bool
    keypoint_points: np.ndarray  # (K,) point indices
    keypoint_smpl: np.ndarray  # (K,) SMPL joint indices
    bone_points: np.ndarray  # (B, 2)
    bone_smpl: np.ndarray  # (B, 2)
    foot_points: np.ndarray  # (4,) in FOOT_REGIONS order
    orientation_joint: np.ndarray  # (O,) Pinocchio joint of each compared link
    orientation_smpl: np.ndarray  # (O,) the SMPL joint whose global rotation it is compared with

    @property
    def name(self) -> str:
        return self.config.name

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    def pose_vector(self, joints: dict[str, float]) -> np.ndarray:
        """Joint angles (n,) from a name -> angle mapping (others 0), clipped to the limits."""
        unknown = sorted(set(joints) - set(self.joint_names))
        if unknown:
            raise KeyError(f"robot {self.name}: unknown joints {unknown}")
        q = np.array([joints.get(n, 0.0) for n in self.joint_names], dtype=np.float64)
        return np.clip(q, self.lower, self.upper)

    def configuration(self, root_pos: np.ndarray, root_rot: np.ndarray, joints: np.ndarray) -> np.ndarray:
        """Pinocchio configurations (T, nq) from root positions (T, 3), root rotation matrices
        (T, 3, 3) and joint angles (T, n)."""
        from pipeline.rotations import matrix_to_quat, wxyz_to_xyzw

        return np.concatenate([root_pos, wxyz_to_xyzw(matrix_to_quat(root_rot)), joints], axis=-1)


def _point_support(model: pin.Model, point_joints: np.ndarray) -> np.ndarray:
    """(P, nv) bool: the velocity coordinates of the kinematic chain of each point's joint
    (Pinocchio joint ids ``point_joints``)."""
    chain = np.zeros((len(point_joints), model.nv), dtype=bool)
    for i, joint in enumerate(point_joints):
        for j in model.supports[int(joint)]:
            if j > 0:
                chain[i, model.idx_vs[j]:model.idx_vs[j] + model.nvs[j]] = True
    return chain


def _point_moves(model: pin.Model, point_joints: np.ndarray, offsets: np.ndarray, chain: np.ndarray,
                 lower: np.ndarray, upper: np.ndarray, samples: int = 8,
                 tolerance_m: float = 1e-9) -> np.ndarray:
    """(P, nv) bool: the coordinates of each point's chain that move it: its velocity
    (m per unit of the coordinate) exceeds ``tolerance_m`` at one of ``samples``
    configurations (the root at (0, 0, 1) m, upright; the joints at fixed pseudo-random angles
    within ``lower``/``upper``, rad). A joint's column vanishes on a set of configurations of
    measure zero unless it vanishes everywhere: a joint whose axis runs through every point
    below it (a wrist pitch joint whose only point is at its own origin, an elbow roll whose
    axis runs through that point) moves none of them, and no point term sees it."""
    from pipeline.robots.kinematics import point_jacobians

    data = model.createData()
    rng = np.random.default_rng(0)
    moved = np.zeros_like(chain)
    for _ in range(samples):
        q = np.concatenate([[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], rng.uniform(lower, upper)])
        pin.computeJointJacobians(model, data, q)
        points = np.array([data.oMi[int(j)].act(offset) for j, offset in zip(point_joints, offsets)])
        jac = point_jacobians(np.asarray(data.J)[None], points[None])[0]  # (P, 3, nv)
        moved |= np.abs(jac).max(axis=1) > tolerance_m
    return chain & moved


def _require_mujoco_joints(robot: str, path: Path, names: tuple[str, ...]) -> None:
    """Refuse a model whose joints below the root MuJoCo and Pinocchio read differently:
    Pinocchio's MJCF parser skips parts of a model MuJoCo builds (bodies in ``<attach>``,
    ``<frame>`` or ``<replicate>``, and every tree of the worldbody but the first, such as a
    dummy body some vendors' models carry), and the robot would then be retargeted without
    joints it is simulated with; configurations map joints by position (:func:`mujoco_qpos`), so the
    order must agree too. Compared: the count, and the named joints' order (MuJoCo's parse,
    ``MjSpec``, no compilation): position by position when every joint is named; an unnamed
    joint has no name to compare, so with unnamed joints only the named ones' relative order."""
    import mujoco  # here: importing it reads MUJOCO_GL, which the previews stage checks itself first

    joints = [j.name for j in mujoco.MjSpec.from_file(str(path)).joints if j.type != mujoco.mjtJoint.mjJNT_FREE]
    named = [name for name in joints if name]
    known = set(named)
    if len(joints) == len(names) and [name for name in names if name in known] == named:
        return
    only_mujoco, only_pinocchio = sorted(set(named) - set(names)), sorted(set(names) - set(named))
    difference = (f"MuJoCo's alone: {only_mujoco}; Pinocchio's alone: {only_pinocchio}"
                  if only_mujoco or only_pinocchio else "the same joints in another order")
    raise ValueError(f"robot {robot}: MuJoCo reads {len(joints)} joints below the root of {path}, Pinocchio's MJCF "
                     f"parser {len(names)} ({difference}), so it would be retargeted with other joints than it "
                     f"is simulated with: write the model without the MJCF features Pinocchio's parser skips "
                     f"(<attach>, <frame>, <replicate>, bodies beside the robot's root body)")


def load_robot(config: RobotConfig) -> RobotModel:
    """Build the Pinocchio model (free base) from the MJCF and resolve the correspondences."""
    path = mjcf_path(config)
    try:
        model = pin.buildModelFromMJCF(str(path))
    except (ValueError, RuntimeError) as error:
        raise ValueError(f"robot {config.name}: Pinocchio's MJCF parser cannot read {path}: {error}") from error
    if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
        raise ValueError(f"robot {config.name}: the root body of {path} has no free joint: retargeting and "
                         f"simulation need a floating base, so add <freejoint/> to that body")
    joints = range(2, model.njoints)
    names = tuple(model.names[j] for j in joints)
    unsupported = [model.names[j] for j in joints if model.joints[j].nq != 1]
    if unsupported:
        raise ValueError(f"robot {config.name}: only hinge and slide joints are supported below the root, "
                         f"and {path} has {unsupported}")
    _require_mujoco_joints(config.name, path, names)
    factor = config.limit_factor
    lower = factor * np.asarray(model.lowerPositionLimit[7:], dtype=np.float64)
    upper = factor * np.asarray(model.upperPositionLimit[7:], dtype=np.float64)
    unlimited = [name for name, low, high in zip(names, lower, upper) if not (np.isfinite(low) and np.isfinite(high))]
    if unlimited:
        raise ValueError(f"robot {config.name}: every joint needs a range in the MJCF, and {unlimited} in {path} "
                         f"have none")
    default = config.velocity_limits.get("default")
    unknown = sorted(set(config.velocity_limits) - set(names) - {"default"})
    if unknown:
        raise KeyError(f"robot {config.name}: velocity limits for unknown joints {unknown}")
    missing = [n for n in names if n not in config.velocity_limits and default is None]
    if missing:
        raise KeyError(f"robot {config.name}: no velocity limit for {missing} (and no default)")
    velocity = factor * np.array([config.velocity_limits.get(n, default) for n in names], dtype=np.float64)

    def frame_of(link: str, what: str) -> pin.Frame:
        if not model.existFrame(link):
            raise KeyError(f"robot {config.name}: {what} names link {link!r}, which is not in {path.name}")
        return model.frames[model.getFrameId(link)]

    point_names = tuple(config.points)
    joint_ids, offsets = [], []
    for pname, point in config.points.items():
        frame = frame_of(point.link, f"point {pname!r}")
        joint_ids.append(frame.parentJoint)
        offsets.append(frame.placement.act(np.asarray(point.offset, dtype=np.float64)))
    support = _point_support(model, np.array(joint_ids))
    moves = _point_moves(model, np.array(joint_ids), np.array(offsets), support, lower, upper)

    def point(name: str) -> int:
        if name not in config.points:
            raise KeyError(f"robot {config.name}: unknown point {name!r}; points: {list(config.points)}")
        return point_names.index(name)

    def smpl(name: str) -> int:
        if name not in JOINT_INDEX:
            raise KeyError(f"robot {config.name}: {name!r} is not an SMPL joint")
        return JOINT_INDEX[name]

    def link_joint(smpl_joint: str, link: str) -> int:
        joint = int(frame_of(link, f"orientation of {smpl_joint!r}").parentJoint)
        if joint < 1:
            raise KeyError(f"robot {config.name}: orientation link {link!r} of {smpl_joint!r} is not on the robot")
        return joint

    missing_feet = [r for r in FOOT_REGIONS if r not in config.feet]
    if missing_feet:
        raise KeyError(f"robot {config.name}: feet lack {missing_feet}")
    return RobotModel(
        config=config, path=path, model=model, joint_names=names, lower=lower, upper=upper,
        velocity_limit=velocity, point_names=point_names, point_joint=np.array(joint_ids),
        point_offset=np.array(offsets), point_support=support, point_moves=moves,
        keypoint_points=np.array([point(p) for p in config.keypoints.values()]),
        keypoint_smpl=np.array([smpl(j) for j in config.keypoints]),
        bone_points=np.array([[point(b[2]), point(b[3])] for b in config.bones]),
        bone_smpl=np.array([[smpl(b[0]), smpl(b[1])] for b in config.bones]),
        foot_points=np.array([point(config.feet[r]) for r in FOOT_REGIONS]),
        orientation_joint=np.array([link_joint(j, link) for j, link in config.orientations.items()], dtype=int),
        orientation_smpl=np.array([smpl(j) for j in config.orientations], dtype=int),
    )


def mujoco_qpos(q: np.ndarray) -> np.ndarray:
    """MuJoCo ``qpos`` (root quaternion wxyz) from Pinocchio configurations (xyzw)."""
    return np.concatenate([q[..., :3], q[..., [6, 3, 4, 5]], q[..., 7:]], axis=-1)
