"""SMPL-X through the ``smplx`` package, for users who have the licensed model files.

The model files (``SMPLX_NEUTRAL.npz``, ``SMPLX_MALE.npz``, ``SMPLX_FEMALE.npz``) are not
distributed with this pipeline; download them from https://smpl-x.is.tue.mpg.de and point
``body_model.model_dir`` at their folder. Foot regions are exactly the paper's 4 x 22 vertices
(PHUMA Table 6). Hands are flat, face neutral; ``betas`` from the file are used when present.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pipeline.body_models.base import PosedBody, canonical_global_rotations
from pipeline.frames import to_z_up
from pipeline.motion import SmplParams
from pipeline.skeleton import POINTS_PER_REGION

#: PHUMA Table 6, in the canonical region order [left heel, left toe, right heel, right toe].
PAPER_FOOT_VERTICES: tuple[tuple[int, ...], ...] = (
    (8888, 8889, 8891, 8909, 8910, 8911, 8913, 8914, 8915, 8916, 8917, 8918, 8919, 8920, 8921,
     8922, 8923, 8924, 8925, 8929, 8930, 8934),
    (5773, 5781, 5782, 5791, 5793, 5805, 5808, 5816, 5817, 5830, 5831, 5859, 5860, 5906, 5907,
     5908, 5909, 5912, 5914, 5915, 5916, 5917),
    (8676, 8677, 8679, 8697, 8698, 8699, 8701, 8702, 8703, 8704, 8705, 8706, 8707, 8708, 8709,
     8710, 8711, 8712, 8713, 8714, 8715, 8716),
    (8467, 8475, 8476, 8485, 8487, 8499, 8502, 8510, 8511, 8524, 8525, 8553, 8554, 8600, 8601,
     8602, 8603, 8606, 8608, 8609, 8610, 8611),
)

MODEL_URL = "https://smpl-x.is.tue.mpg.de"


class MissingModelFile(FileNotFoundError):
    """A licensed body-model file the user has not installed."""


def model_file(model_dir: str | Path, gender: str) -> Path:
    """Path of the SMPL-X file for ``gender``; raises :class:`MissingModelFile` naming it."""
    path = Path(model_dir) / f"SMPLX_{gender.upper()}.npz"
    if not path.is_file():
        raise MissingModelFile(
            f"SMPL-X model file {path} not found. The SMPL-X body model is licensed and not "
            f"shipped: download it from {MODEL_URL}, place SMPLX_{gender.upper()}.npz in "
            f"{Path(model_dir)} (or set body_model.model_dir), or use body_model=anny.")
    return path


class SmplxBody:
    """SMPL-X posed with the ``smplx`` package; one instance per gender and beta count."""

    name = "smplx"

    def __init__(self, model_dir: str | Path, gender: str = "neutral", num_betas: int = 10,
                 batch_frames: int = 256) -> None:
        import smplx
        import torch

        self._torch = torch
        self._num_betas = num_betas
        self._batch = batch_frames
        self._model = smplx.SMPLX(
            model_path=str(model_file(model_dir, gender)), gender=gender, num_betas=num_betas,
            use_pca=False, flat_hand_mean=True, ext="npz",
        ).eval()
        self._feet = torch.tensor(np.array(PAPER_FOOT_VERTICES).reshape(-1))

    def pose(self, params: SmplParams) -> PosedBody:
        torch = self._torch
        frames = params.transl.shape[0]
        betas = np.zeros(self._num_betas, np.float32)
        if params.betas is not None:
            count = min(self._num_betas, params.betas.shape[-1])
            betas[:count] = params.betas[:count]
        joints = np.empty((frames, 22, 3), np.float32)
        feet = np.empty((frames, 4 * POINTS_PER_REGION, 3), np.float32)
        with torch.no_grad():
            for start in range(0, frames, self._batch):
                stop = min(frames, start + self._batch)
                n = stop - start

                def tensor(a: np.ndarray) -> torch.Tensor:
                    return torch.as_tensor(np.ascontiguousarray(a), dtype=torch.float32)

                out = self._model(
                    betas=tensor(np.broadcast_to(betas, (n, self._num_betas))),
                    global_orient=tensor(params.global_orient[start:stop]),
                    body_pose=tensor(params.body_pose[start:stop].reshape(n, 63)),
                    transl=tensor(params.transl[start:stop]),
                    left_hand_pose=torch.zeros(n, 45), right_hand_pose=torch.zeros(n, 45),
                    jaw_pose=torch.zeros(n, 3), leye_pose=torch.zeros(n, 3),
                    reye_pose=torch.zeros(n, 3), expression=torch.zeros(n, 10),
                )
                joints[start:stop] = out.joints[:, :22].numpy()
                feet[start:stop] = out.vertices[:, self._feet].numpy()
        return PosedBody(
            joints=to_z_up(joints, params.up_axis).astype(np.float32),
            foot_points=to_z_up(feet, params.up_axis).reshape(frames, 4, POINTS_PER_REGION, 3)
            .astype(np.float32),
            global_rot=canonical_global_rotations(params),
        )
