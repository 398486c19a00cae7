"""Observation terms (paper Table 8), expressed in the robot's root frame so that they do not
depend on where the robot is or which way it faces. ``bodies`` index the tracked bodies used."""

from __future__ import annotations

import torch

from pipeline.learning.mdp import Reference, State
from pipeline.learning.mdp import quaternions as Q


def _root(state: State):
    return state.body_pos[:, :1], state.body_quat[:, :1]


def proprioception(state: State) -> torch.Tensor:
    """Root height; body positions, 6D rotations, linear and angular velocities in the root
    frame; joint positions and velocities; the action applied at the last step."""
    pos, quat = _root(state)
    rel = Q.rotate_inverse(quat, state.body_pos[:, 1:] - pos)
    rot = Q.to_6d(Q.multiply(Q.conjugate(quat), state.body_quat))
    lin = Q.rotate_inverse(quat, state.body_lin_vel)
    ang = Q.rotate_inverse(quat, state.body_ang_vel)
    n = state.body_pos.shape[0]
    return torch.cat([pos[:, 0, 2:3], rel.reshape(n, -1), rot.reshape(n, -1), lin.reshape(n, -1),
                      ang.reshape(n, -1), state.joint_pos, state.joint_vel, state.action], dim=-1)


def full_goal(state: State, ref: Reference) -> torch.Tensor:
    """For every future step: reference body positions relative to the robot's bodies (root
    frame), relative to the reference root (its frame), their rotations likewise (6D), the
    reference joint angles relative to the robot's, and the time ahead."""
    pos, quat = _root(state)
    n, k = ref.body_pos.shape[:2]
    q = quat[:, None]
    rel_pos = Q.rotate_inverse(q, ref.body_pos - state.body_pos[:, None])
    ref_root_pos, ref_root_quat = ref.body_pos[:, :, :1], ref.body_quat[:, :, :1]
    abs_pos = Q.rotate_inverse(ref_root_quat, ref.body_pos - ref_root_pos)
    rel_rot = Q.to_6d(Q.multiply(Q.conjugate(state.body_quat[:, None]), ref.body_quat))
    abs_rot = Q.to_6d(Q.multiply(Q.conjugate(ref_root_quat), ref.body_quat))
    rel_joint = ref.joint_pos - state.joint_pos[:, None]
    return torch.cat([rel_pos.reshape(n, -1), abs_pos.reshape(n, -1), rel_rot.reshape(n, -1),
                      abs_rot.reshape(n, -1), rel_joint.reshape(n, -1), ref.time], dim=-1)


def pelvis_goal(state: State, ref: Reference) -> torch.Tensor:
    """For every future step: the reference pelvis position (root frame) and rotation (6D)
    relative to the robot's, the reference pelvis height, and the time ahead."""
    pos, quat = _root(state)
    n = ref.body_pos.shape[0]
    rel_pos = Q.rotate_inverse(quat, ref.body_pos[:, :, 0] - pos)
    rel_rot = Q.to_6d(Q.multiply(Q.conjugate(quat), ref.body_quat[:, :, 0]))
    return torch.cat([rel_pos.reshape(n, -1), rel_rot.reshape(n, -1), ref.body_pos[:, :, 0, 2], ref.time], dim=-1)
