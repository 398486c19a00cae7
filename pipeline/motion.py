"""The canonical human motion: what every reader produces and every later step consumes.

All positions are in the Z-up world frame in metres (see :mod:`pipeline.frames`); rotations are
wxyz quaternions; arrays are indexed by frame first. Before curation the ground is wherever the
source put it; curation shifts every clip so that the estimated ground is at ``z = 0``.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from pipeline.errors import InputError
from pipeline.foot_geometry import Sole
from pipeline.frames import UpAxis
from pipeline.skeleton import NUM_JOINTS, NUM_REGIONS, POINTS_PER_REGION


@dataclass(frozen=True)
class SmplParams:
    """SMPL-family pose parameters in the **source's own frame**, kept to re-pose a body model.

    ``transl`` (T, 3) metres, ``global_orient`` (T, 3) and ``body_pose`` (T, 21, 3) rotation
    vectors in radians (SMPL joint order 1..21), ``betas`` (B,) or ``None``. ``up_axis`` names the
    source frame's vertical axis ("y" for SMPL-X/Motion-X/PHUMA files, "z" for AMASS).
    """

    transl: np.ndarray
    global_orient: np.ndarray
    body_pose: np.ndarray
    betas: np.ndarray | None
    gender: str
    up_axis: UpAxis

    def slice(self, start: int, stop: int) -> SmplParams:
        return dataclasses.replace(
            self, transl=self.transl[start:stop], global_orient=self.global_orient[start:stop],
            body_pose=self.body_pose[start:stop],
        )


@dataclass(frozen=True)
class ArtifactSpan:
    """An artifact injected into a synthetic clip over frames ``[start, stop)``."""

    kind: str
    start: int
    stop: int


@dataclass(frozen=True)
class SyntheticTruth:
    """Ground truth that only the synthetic source knows.

    ``ground_z``: true ground height (m, Z-up) before curation; ``contacts`` (T, 4) bool: true
    contact phases of the four foot regions; ``artifacts``: what was injected where.
    """

    motion_kind: str
    ground_z: float
    contacts: np.ndarray
    artifacts: tuple[ArtifactSpan, ...]

    def slice(self, start: int, stop: int) -> SyntheticTruth:
        spans = tuple(
            ArtifactSpan(a.kind, max(a.start, start) - start, min(a.stop, stop) - start)
            for a in self.artifacts if a.start < stop and a.stop > start
        )
        return dataclasses.replace(self, contacts=self.contacts[start:stop], artifacts=spans)


@dataclass(frozen=True)
class HumanMotion:
    """One clip of human motion in the canonical representation.

    * ``joints`` (T, 22, 3) float32: SMPL body joint positions (:data:`pipeline.skeleton.SMPL_JOINTS`).
    * ``foot_points`` (T, 4, 22, 3) float32 (a property): point sets of the four foot regions
      (:data:`pipeline.skeleton.FOOT_REGIONS`): ``mesh_points``, the mesh vertices of a
      body-model source, or for a positional source ``sole.points(joints)``, derived when first
      read (a step that never reads them, such as writing the clip, never derives them).
    * ``sole``: a positional source's sole (:class:`pipeline.foot_geometry.Sole`), ``None`` for
      mesh vertices; a clip has either ``mesh_points`` or a sole. The tables store the sole
      instead of the points.
    * ``global_rot`` (T, 22, 4) float32 wxyz or ``None``: each joint's world rotation relative to
      the canonical rest pose (T-pose facing +X), where the source has rotations.
    * ``params``: the SMPL-family parameters the joints were posed from, if any, and
      ``body_model``: the body model that posed them ("anny", "smplx") or ``None``.
    * ``checks``: what the skeleton checks found and calibrated when a positional source was
      read (:mod:`pipeline.readers.skeleton_checks`); ingest records them in the
      ``skeleton_checks`` table, they are not part of the stored motion.
    """

    clip_id: str
    source_file: str
    fps: float
    source_fps: float
    joints: np.ndarray
    mesh_points: np.ndarray | None = None
    global_rot: np.ndarray | None = None
    params: SmplParams | None = None
    body_model: str | None = None
    truth: SyntheticTruth | None = None
    sole: Sole | None = None
    checks: tuple = ()

    def __post_init__(self) -> None:
        if (self.mesh_points is None) == (self.sole is None):
            given = "both mesh foot points and a sole" if self.sole is not None else "neither foot points nor a sole"
            raise ValueError(f"{self.source_file}: clip {self.clip_id} has {given} (it needs one of them)")

    @functools.cached_property
    def foot_points(self) -> np.ndarray:
        """Point sets (T, 4, 22, 3) float32 of the four foot regions (see the class docstring)."""
        return self.mesh_points if self.sole is None else self.sole.points(self.joints)

    @property
    def num_frames(self) -> int:
        return int(self.joints.shape[0])

    @property
    def duration_s(self) -> float:
        return self.num_frames / self.fps

    def replace(self, **changes: object) -> HumanMotion:
        """A copy with ``changes``. A sole-model clip's foot points follow its joints and sole
        (``mesh_points`` cannot be given); a clip that drops its sole keeps the points it had as
        mesh points, and one that takes a sole drops its mesh points."""
        if changes.get("sole", self.sole) is not None:
            if changes.get("mesh_points") is not None:
                raise ValueError(f"{self.source_file}: clip {self.clip_id}'s foot points come from its sole model")
            changes["mesh_points"] = None
        elif self.sole is not None:
            changes.setdefault("mesh_points", self.foot_points)
        out = dataclasses.replace(self, **changes)
        if out.sole is not None and not {"joints", "sole"} & changes.keys():
            out._share_points(self, slice(None))
        return out

    def slice(self, start: int, stop: int) -> HumanMotion:
        """Frames ``[start, stop)`` of every per-frame array."""
        out = dataclasses.replace(
            self,
            joints=self.joints[start:stop],
            mesh_points=None if self.mesh_points is None else self.mesh_points[start:stop],
            global_rot=None if self.global_rot is None else self.global_rot[start:stop],
            params=None if self.params is None else self.params.slice(start, stop),
            truth=None if self.truth is None else self.truth.slice(start, stop),
        )
        if out.sole is not None:
            out._share_points(self, slice(start, stop))
        return out

    def _share_points(self, other: HumanMotion, frames: slice) -> None:
        """Take ``other``'s derived sole points of ``frames``, if it has derived them (a frame's
        points depend on that frame's joints alone, bit for bit, so they are the ones this clip
        would derive)."""
        derived = other.__dict__.get("foot_points")
        if derived is not None:
            self.__dict__["foot_points"] = derived[frames]


def validate_motion(motion: HumanMotion) -> HumanMotion:
    """Check shapes and values; raise :class:`InputError` naming the file and the problem."""
    path = motion.source_file
    t = motion.num_frames
    if motion.joints.shape != (t, NUM_JOINTS, 3):
        raise InputError(path, f"joints have shape {motion.joints.shape}, expected ({t}, 22, 3)")
    expected_feet = (t, NUM_REGIONS, POINTS_PER_REGION, 3)
    if motion.mesh_points is not None and motion.mesh_points.shape != expected_feet:
        raise InputError(path, f"foot points have shape {motion.mesh_points.shape}, "
                               f"expected {expected_feet}")
    if t < 2:
        raise InputError(path, f"clip has {t} frame(s) at {motion.fps:g} Hz; at least 2 are needed")
    bad = ~np.isfinite(motion.joints).all(axis=(1, 2))
    if bad.any():
        frames = np.flatnonzero(bad)
        raise InputError(path, f"{bad.sum()} frame(s) with NaN/inf joint positions "
                               f"(first at frame {frames[0]})")
    if motion.mesh_points is not None and not np.isfinite(motion.mesh_points).all():
        raise InputError(path, "NaN/inf in foot points")  # a sole's points are finite where the joints are
    return motion
