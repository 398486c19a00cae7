"""Quaternion helpers on torch tensors (wxyz, any leading dimensions)."""

from __future__ import annotations

import torch


def conjugate(q: torch.Tensor) -> torch.Tensor:
    return torch.cat([q[..., :1], -q[..., 1:]], dim=-1)


def multiply(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    aw, ax, ay, az = a.unbind(-1)
    bw, bx, by, bz = b.unbind(-1)
    return torch.stack([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                        aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw], dim=-1)


def rotate(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotate vectors v (..., 3) by unit quaternions q (..., 4)."""
    w, xyz = q[..., :1], q[..., 1:]
    t = 2.0 * torch.cross(xyz, v, dim=-1)
    return v + w * t + torch.cross(xyz, t, dim=-1)


def rotate_inverse(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    return rotate(conjugate(q), v)


def to_6d(q: torch.Tensor) -> torch.Tensor:
    """The first two columns of the rotation matrix (..., 6)."""
    x = rotate(q, torch.tensor([1.0, 0.0, 0.0], dtype=q.dtype, device=q.device).expand(q.shape[:-1] + (3,)))
    y = rotate(q, torch.tensor([0.0, 1.0, 0.0], dtype=q.dtype, device=q.device).expand(q.shape[:-1] + (3,)))
    return torch.cat([x, y], dim=-1)


def angle(q: torch.Tensor) -> torch.Tensor:
    """Rotation angle (rad, in [0, pi]) of unit quaternions."""
    return 2.0 * torch.atan2(torch.linalg.norm(q[..., 1:], dim=-1), q[..., 0].abs())


def heading(q: torch.Tensor) -> torch.Tensor:
    """Yaw-only quaternions (..., 4) of the given orientations."""
    x = rotate(q, torch.tensor([1.0, 0.0, 0.0], dtype=q.dtype, device=q.device).expand(q.shape[:-1] + (3,)))
    yaw = torch.atan2(x[..., 1], x[..., 0])
    zero = torch.zeros_like(yaw)
    return torch.stack([torch.cos(0.5 * yaw), zero, zero, torch.sin(0.5 * yaw)], dim=-1)
