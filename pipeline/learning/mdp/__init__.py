"""The tracking MDP as engine-independent tensor code (torch, any device).

``observations``, ``rewards`` and ``terminations`` are small named functions of a
:class:`State` (the robot now) and a :class:`Reference` (the motion to track), so the same terms
run on the CPU MuJoCo environment and on MuJoCo Warp.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass
class State:
    """Robot state of every environment (world frame, Z-up; quaternions wxyz)."""

    body_pos: torch.Tensor  # (N, B, 3); body 0 is the root
    body_quat: torch.Tensor  # (N, B, 4)
    body_lin_vel: torch.Tensor  # (N, B, 3)
    body_ang_vel: torch.Tensor  # (N, B, 3)
    joint_pos: torch.Tensor  # (N, n)
    joint_vel: torch.Tensor  # (N, n)
    joint_torque: torch.Tensor  # (N, n)
    action: torch.Tensor  # (N, n) this step's action
    last_action: torch.Tensor  # (N, n)


@dataclass
class Reference:
    """Reference states of every environment for the next ``K`` control steps (index 0: now)."""

    body_pos: torch.Tensor  # (N, K, B, 3)
    body_quat: torch.Tensor  # (N, K, B, 4)
    body_lin_vel: torch.Tensor  # (N, K, B, 3)
    body_ang_vel: torch.Tensor  # (N, K, B, 3)
    joint_pos: torch.Tensor  # (N, K, n)
    time: torch.Tensor  # (N, K) seconds ahead
