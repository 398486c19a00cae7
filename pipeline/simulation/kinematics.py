"""MuJoCo kinematics of robot trajectories: which bodies are tracked, and every body's world pose
along a trajectory. World frame, Z-up, metres; quaternions wxyz (MuJoCo's order); ``qpos`` is
MuJoCo's (root position, root quaternion wxyz, hinge angles in the model's joint order)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from pipeline.rotations import quat_conjugate, quat_make_continuous, quat_multiply, quat_to_rotvec
from pipeline.signal import resample_positions, resample_quaternions


def tracked_bodies(model) -> list[int]:
    """MuJoCo ids of the robot's bodies with mass (the world and massless marker bodies excluded):
    the bodies that tracking rewards, observations and previews use."""
    return [b for b in range(1, model.nbody) if model.body_mass[b] > 1e-6]


def all_bodies(model) -> list[int]:
    """MuJoCo ids of every body but the world, in MuJoCo's body order (depth-first), as trainers
    such as mjlab expect them."""
    return list(range(1, model.nbody))


def body_poses(model, data, qpos: np.ndarray, bodies: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """World positions (T, B, 3) and orientations (T, B, 4, wxyz) of ``bodies`` along the
    trajectory ``qpos`` (T, nq), one ``mj_kinematics`` per frame on the workspace ``data``."""
    import mujoco

    bodies = list(bodies)
    pos = np.empty((len(qpos), len(bodies), 3))
    quat = np.empty((len(qpos), len(bodies), 4))
    for t, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        pos[t], quat[t] = data.xpos[bodies], data.xquat[bodies]
    return pos, quat


def angular_velocity(quat: np.ndarray, fps: float, local: bool) -> np.ndarray:
    """Angular velocities (T, ..., 3) of wxyz quaternion trajectories by central differences:
    world frame (``log(q[t+1] q[t-1]^-1)``) or body frame (``log(q[t-1]^-1 q[t+1])``)."""
    q = quat_make_continuous(quat, axis=0)
    padded = np.concatenate([q[:1], q, q[-1:]], axis=0)
    before, after = padded[:-2], padded[2:]
    delta = quat_multiply(quat_conjugate(before), after) if local else quat_multiply(after, quat_conjugate(before))
    span = np.full(len(q), 2.0)
    span[0] = span[-1] = 1.0
    return quat_to_rotvec(delta) * (fps / span).reshape((-1,) + (1,) * (q.ndim - 1))


def resampled_qpos(root_pos: np.ndarray, root_quat: np.ndarray, joints: np.ndarray, fps_in: float,
                   fps_out: float) -> np.ndarray:
    """MuJoCo ``qpos`` (T, 7 + n) of one clip at ``fps_out``: root position (Z-up, m) and joint
    angles (rad) resampled linearly from ``fps_in``, the root quaternion (wxyz) by nlerp."""
    return np.concatenate([resample_positions(root_pos, fps_in, fps_out),
                           resample_quaternions(root_quat, fps_in, fps_out),
                           resample_positions(joints, fps_in, fps_out)], axis=1)


def reference_states(model, data, root_pos: np.ndarray, root_quat: np.ndarray, joints: np.ndarray,
                   fps_in: float, fps_out: float, bodies: list[int]) -> dict[str, np.ndarray]:
    """The states of one clip at ``fps_out``: root pose and joint angles (T, ...) resampled from
    ``fps_in`` (positions linearly, rotations by nlerp), every body in ``bodies`` by MuJoCo's
    kinematics, velocities by central differences: ``qpos``, ``qvel`` (MuJoCo's convention: root
    linear velocity in the world frame, root angular velocity in the root frame), ``body_pos``,
    ``body_quat`` (wxyz), ``body_lin_vel`` and ``body_ang_vel`` (world frame). Root quaternions
    are wxyz; positions Z-up metres."""
    qpos = resampled_qpos(root_pos, root_quat, joints, fps_in, fps_out)
    pos, quat, q = qpos[:, :3], qpos[:, 3:7], qpos[:, 7:]
    body_pos, body_quat = body_poses(model, data, qpos, bodies)

    def rate(x: np.ndarray) -> np.ndarray:  # central differences, one-sided at the ends
        return np.gradient(x, axis=0) * fps_out if len(x) > 1 else np.zeros_like(x)

    qvel = np.concatenate([rate(pos), angular_velocity(quat, fps_out, local=True), rate(q)], axis=1)
    return {"qpos": qpos, "qvel": qvel, "body_pos": body_pos, "body_quat": body_quat,
            "body_lin_vel": rate(body_pos), "body_ang_vel": angular_velocity(body_quat, fps_out, local=False)}
