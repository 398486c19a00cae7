"""Anny (NAVER, Apache-2.0, data in the wheel): the free default body model for SMPL parameters.

Anny's ``soma`` rig with ``pose_parameterization="local-ref"`` rests in SMPL's T-pose frame (Y-up,
facing +Z, left +X, root at the origin) and takes, bone by bone, rotations expressed like SMPL's
local joint rotations. SMPL joints map to soma bones as below; all other bones (Hips, Neck2,
fingers, eyes, jaw) stay at identity. SMPL ``betas`` have no Anny equivalent: the body shape is
set by Anny phenotypes (``phenotypes``, default 0.5 each: an average adult), and Anny's root sits
at the pelvis, so its pelvis is ``transl`` itself (SMPL-X adds its pelvis offset to ``transl``;
the resulting constant vertical shift is removed by ground estimation).

Foot regions: on the rest mesh of each foot, the 22 lowest vertices behind the ankle joint
(heel) and the 22 lowest vertices ahead of ``toe_margin`` behind the toe-base joint (toe).

Only joints and the 88 foot vertices are computed: bone transforms come from Anny's forward
kinematics (``anny.utils.kinematics``) run on the 24 of the rig's 78 bones they depend on (the
SMPL joints' bones, the feet's, and their ancestors Hips and Neck2), and the foot vertices are
skinned here with Anny's own linear-blend weights, as one weighted sum of the transforms of
the 4 bones they hang on. A test checks joints and vertices against Anny's full forward pass.

The first construction of an Anny model builds a cache under ``$ANNY_CACHE_DIR`` (default
``~/.cache/anny``; minutes and several GB of RAM); :func:`build_cache` does it up front.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np

from pipeline.body_models.base import PosedBody, canonical_global_rotations
from pipeline.frames import to_z_up
from pipeline.motion import SmplParams
from pipeline.rotations import rotvec_to_matrix
from pipeline.skeleton import POINTS_PER_REGION, SMPL_JOINTS

if TYPE_CHECKING:
    import torch

#: SMPL joint -> soma bone whose head is that joint and which takes that joint's rotation.
SMPL_TO_SOMA: dict[str, str] = {
    "pelvis": "Root", "left_hip": "LeftLeg", "right_hip": "RightLeg", "spine1": "Spine1",
    "left_knee": "LeftShin", "right_knee": "RightShin", "spine2": "Spine2",
    "left_ankle": "LeftFoot", "right_ankle": "RightFoot", "spine3": "Chest",
    "left_foot": "LeftToeBase", "right_foot": "RightToeBase", "neck": "Neck1",
    "left_collar": "LeftShoulder", "right_collar": "RightShoulder", "head": "Head",
    "left_shoulder": "LeftArm", "right_shoulder": "RightArm", "left_elbow": "LeftForeArm",
    "right_elbow": "RightForeArm", "left_wrist": "LeftHand", "right_wrist": "RightHand",
}

_ANNY_ARGS = dict(rig="soma", topology="soma", pose_parameterization="local-ref",
                  phenotypes="default")


def build_cache() -> None:
    """Build (or load) Anny's model cache once, outside any worker pool."""
    import anny

    anny.Anny(**_ANNY_ARGS)


@functools.lru_cache(maxsize=8)
def fitted_anny(phenotypes: tuple[tuple[str, float], ...]) -> "AnnyBody":
    """An Anny body with these phenotypes (e.g. fitted to a robot), built once per process."""
    return AnnyBody(dict(phenotypes))


def select_foot_vertices(vertices: np.ndarray, bone_heads: dict[str, np.ndarray],
                         toe_margin: float) -> np.ndarray:
    """Vertex indices (4, 22) [LH, LT, RH, RT] on a rest mesh (V, 3), Y-up, facing +Z."""
    regions = []
    for side, sign in (("Left", 1.0), ("Right", -1.0)):
        ankle, toe = bone_heads[f"{side}Foot"], bone_heads[f"{side}ToeBase"]
        foot = np.flatnonzero((sign * vertices[:, 0] > 0.02) & (vertices[:, 1] < ankle[1]))
        heel = foot[vertices[foot, 2] < ankle[2]]
        front = foot[vertices[foot, 2] > toe[2] - toe_margin]
        for candidates in (heel, front):
            order = np.lexsort((candidates, vertices[candidates, 1]))
            regions.append(np.sort(candidates[order[:POINTS_PER_REGION]]))
    return np.stack(regions)


def skin_weights(bones: torch.Tensor, weights: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Anny's per-vertex skinning (vertex bone indices and weights (V, k), torch) as the bones
    with a nonzero weight on some vertex (U,) and a dense weight matrix (V, U): a handful of
    bones instead of k gathered transforms per vertex (the feet's vertices hang on 4 bones)."""
    import torch

    used = torch.unique(bones[weights != 0])
    column = torch.searchsorted(used, bones).clamp(max=len(used) - 1)  # zero weights add nothing
    dense = torch.zeros((len(bones), len(used)), dtype=weights.dtype)
    return used, dense.scatter_add_(1, column, weights)


def with_ancestors(bones: list[int], parents: list[int]) -> list[int]:
    """``bones`` and all their ancestors (``parents[b]``, negative at the root), sorted."""
    kept: set[int] = set()
    for bone in bones:
        while bone >= 0 and bone not in kept:
            kept.add(bone)
            bone = parents[bone]
    return sorted(kept)


class AnnyBody:
    """Anny soma-rig body posed from SMPL parameters (see module docstring)."""

    name = "anny"

    def __init__(self, phenotypes: dict[str, float] | None = None, toe_margin: float = 0.02,
                 batch_frames: int = 512) -> None:
        import anny
        import torch
        from anny.utils import kinematics

        self._torch, self._kinematics = torch, kinematics
        model = anny.Anny(**_ANNY_ARGS).to(dtype=torch.float32)
        model.eval()
        self._model = model
        self._batch = batch_frames
        labels = list(model.bone_labels)
        self._joint_bones = torch.tensor([labels.index(SMPL_TO_SOMA[j]) for j in SMPL_JOINTS])
        with torch.no_grad():
            inputs = model.get_tensor_inputs(None, phenotypes or None, None, None)
            coeffs = model._get_phenotype_blendshape_coefficients(*inputs[1:])
            self._rest = model.get_rest_model(coeffs)
            rest_pose = model(pose_parameters=None, phenotype_kwargs=phenotypes or None)
        rest_vertices = rest_pose["vertices"][0].numpy().astype(np.float64)
        heads = {b: rest_pose["bone_poses"][0, labels.index(b), :3, 3].numpy()
                 for b in ("LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase")}
        self.foot_vertex_indices = select_foot_vertices(rest_vertices, heads, toe_margin)
        flat = torch.as_tensor(self.foot_vertex_indices.reshape(-1))
        rest_v = self._rest["rest_vertices"][0, flat]
        self._foot_rest = torch.cat([rest_v, torch.ones(len(flat), 1)], dim=-1)
        skin_bones, self._skin_weights = skin_weights(model.vertex_bone_indices[flat],
                                                      model.vertex_bone_weights[flat])
        # posing runs Anny's forward kinematics on the bones it needs only: the joints', those
        # the foot vertices hang on, and their ancestors (a bone's pose depends on nothing
        # else); the fingers, eyes and jaw are left out
        parents = [int(p) for p in model.bone_parents]
        kept = with_ancestors(self._joint_bones.tolist() + skin_bones.tolist(), parents)
        position = {bone: i for i, bone in enumerate(kept)}
        self._chain = kinematics.get_kinematic_chain([-1] + [position[parents[b]]
                                                             for b in kept[1:]])
        self._kept_rest = self._rest["rest_bone_poses"][:, kept]
        self._kept_reference = model.reference_bone_orientations[kept]
        self._kept_joints = torch.tensor([position[b] for b in self._joint_bones.tolist()])
        self._kept_skin = torch.tensor([position[b] for b in skin_bones.tolist()])

    @property
    def phenotype_labels(self) -> list[str]:
        return list(self._model.phenotype_labels)

    def rest_joints(self, phenotypes):
        """Rest-pose SMPL joint positions (22, 3), Y-up, as a differentiable function of a
        phenotype tensor (len(phenotype_labels),) in [0, 1]."""
        torch = self._torch
        model = self._model
        empty = torch.zeros((1, 0), dtype=phenotypes.dtype)
        coeffs = model._get_phenotype_blendshape_coefficients(
            phenotypes[None], torch.zeros((1, len(model.local_change_labels)), dtype=phenotypes.dtype)
            if model.local_change_labels else empty, empty)
        return model.get_rest_model(coeffs)["rest_bone_heads"][0, self._joint_bones]

    def _pose_parameters(self, params: SmplParams, start: int, stop: int) -> torch.Tensor:
        """Anny's delta transforms (frames, kept bones, 4, 4) of frames ``start:stop``: each
        SMPL joint's local rotation on its bone, ``transl`` on the root, identity elsewhere."""
        torch = self._torch
        frames = stop - start
        local = np.ascontiguousarray(rotvec_to_matrix(np.concatenate(
            [params.global_orient[start:stop, None], params.body_pose[start:stop]], axis=1)))
        pose = torch.eye(4).repeat(frames, len(self._kept_reference), 1, 1)
        pose[:, self._kept_joints, :3, :3] = torch.as_tensor(local, dtype=torch.float32)
        pose[:, 0, :3, 3] = torch.as_tensor(np.ascontiguousarray(params.transl[start:stop]),
                                            dtype=torch.float32)
        return pose

    def pose(self, params: SmplParams) -> PosedBody:
        """SMPL joints (T, 22, 3) and foot points (T, 4, 22, 3) in metres, Z-up (turned from
        ``params.up_axis``), and the canonical global joint rotations (T, 22, 4, wxyz), posed
        from SMPL parameters (axis-angle rotations in rad, ``transl`` in m), ``self._batch``
        frames at a time."""
        torch = self._torch
        frames = params.transl.shape[0]
        joints = np.empty((frames, len(SMPL_JOINTS), 3), np.float32)
        feet = np.empty((frames, 4 * POINTS_PER_REGION, 3), np.float32)
        with torch.no_grad():
            for start in range(0, frames, self._batch):
                stop = min(frames, start + self._batch)
                transforms, bone_poses = self._kinematics.forward_kinematic(
                    self._chain, self._kept_rest.expand(stop - start, -1, -1, -1),
                    self._pose_parameters(params, start, stop), self._model.pose_parameterization,
                    self._kept_reference)
                joints[start:stop] = bone_poses[:, self._kept_joints, :3, 3].numpy()
                # linear blend skinning: each foot vertex's blended transform sum_j w_kj T_j
                # (3 x 4, over the bones that weigh on a foot vertex), applied to its rest position
                bones = transforms[:, self._kept_skin, :3, :].reshape(stop - start, -1, 12)
                blended = torch.matmul(self._skin_weights, bones).reshape(stop - start, -1, 3, 4)
                feet[start:stop] = torch.einsum("bkxy,ky->bkx", blended, self._foot_rest).numpy()
        return PosedBody(
            joints=to_z_up(joints, params.up_axis).astype(np.float32),
            foot_points=to_z_up(feet, params.up_axis).reshape(frames, 4, POINTS_PER_REGION, 3)
            .astype(np.float32),
            global_rot=canonical_global_rotations(params),
        )
