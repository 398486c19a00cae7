"""Termination terms: the episode ends when tracking has failed."""

from __future__ import annotations

import torch

from pipeline.learning.mdp import Reference, State


def mean_body_error(state: State, ref: Reference) -> torch.Tensor:
    """Mean distance (m) between tracked bodies and their reference now (N,)."""
    return torch.linalg.norm(state.body_pos - ref.body_pos[:, 0], dim=-1).mean(-1)


def pelvis_error(state: State, ref: Reference) -> torch.Tensor:
    """Distance (m) between the pelvis and its reference now (N,)."""
    return torch.linalg.norm(state.body_pos[:, 0] - ref.body_pos[:, 0, 0], dim=-1)


def tracking_lost(state: State, ref: Reference, body_error_m: float, root_height_m: float) -> torch.Tensor:
    """True where the mean body error or the root height error exceeds its bound."""
    height = (state.body_pos[:, 0, 2] - ref.body_pos[:, 0, 0, 2]).abs()
    return (mean_body_error(state, ref) > body_error_m) | (height > root_height_m)
