"""Reward terms (paper Table 9). Tracking terms are ``exp(-k * error)`` of the mean over tracked
bodies of a squared error, against the reference at the current step; regularisers are
penalties (their weights are negative in the configuration)."""

from __future__ import annotations

import torch

from pipeline.learning.mdp import Reference, State
from pipeline.learning.mdp import quaternions as Q


def body_position(state: State, ref: Reference, k: float) -> torch.Tensor:
    err = ((state.body_pos - ref.body_pos[:, 0]) ** 2).sum(-1).mean(-1)
    return torch.exp(-k * err)


def root_height(state: State, ref: Reference, k: float) -> torch.Tensor:
    return torch.exp(-k * (state.body_pos[:, 0, 2] - ref.body_pos[:, 0, 0, 2]) ** 2)


def body_rotation(state: State, ref: Reference, k: float) -> torch.Tensor:
    diff = Q.multiply(Q.conjugate(state.body_quat), ref.body_quat[:, 0])
    return torch.exp(-k * (Q.angle(diff) ** 2).mean(-1))


def body_velocity(state: State, ref: Reference, k: float) -> torch.Tensor:
    return torch.exp(-k * ((state.body_lin_vel - ref.body_lin_vel[:, 0]) ** 2).sum(-1).mean(-1))


def body_angular_velocity(state: State, ref: Reference, k: float) -> torch.Tensor:
    return torch.exp(-k * ((state.body_ang_vel - ref.body_ang_vel[:, 0]) ** 2).sum(-1).mean(-1))


def power(state: State, ref: Reference) -> torch.Tensor:
    """Mechanical power |tau * qdot| summed over joints (W)."""
    return (state.joint_torque * state.joint_vel).abs().sum(-1)


def action_rate(state: State, ref: Reference) -> torch.Tensor:
    return ((state.action - state.last_action) ** 2).sum(-1)


TERMS = {"body_position": body_position, "root_height": root_height, "body_rotation": body_rotation,
         "body_velocity": body_velocity, "body_angular_velocity": body_angular_velocity,
         "power": power, "action_rate": action_rate}
