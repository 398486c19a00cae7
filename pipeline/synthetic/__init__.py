"""The ``synthetic`` source: procedural human motions with ground truth.

It is the embedded default dataset (``dvc repro`` processes it on a fresh machine) and the
harness that proves curation works: every clip knows its true ground height, the true contact
phases of the four foot regions, and which artifacts were injected where
(:class:`pipeline.motion.SyntheticTruth`). Clips are positional, like a mocap skeleton: the
SMPL joints are generated, and foot points come from the same sole model a positional reader
uses, so the source exercises exactly the positional path.

Everything is deterministic given the seed and the clip spec.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field

import numpy as np

from pipeline.foot_geometry import SoleModel, fit_sole
from pipeline.motion import ArtifactSpan, HumanMotion, SyntheticTruth, validate_motion
from pipeline.synthetic.artifacts import (
    KINDS as ARTIFACT_KINDS,
    ArtifactMagnitudes,
    apply_joint_artifacts,
    height_offset,
    imbalance_offset,
)
from pipeline.synthetic.body import (
    Proportions,
    assemble,
    heading_axes,
    max_pelvis_height,
    smooth_below,
)
from pipeline.synthetic.feet import FootShape, foot_track
from pipeline.synthetic.motions import KINDS as MOTION_KINDS

__all__ = ["ClipSpec", "SyntheticConfig", "clip_specs", "generate", "MOTION_KINDS", "ARTIFACT_KINDS"]


@dataclass(frozen=True)
class ClipSpec:
    """One synthetic clip: its motion kind, length, seed and injected artifact spans (frames)."""

    clip_id: str
    kind: str
    frames: int
    seed: int
    artifacts: tuple[ArtifactSpan, ...] = ()


@dataclass(frozen=True)
class SyntheticConfig:
    """Dataset-level settings (see ``conf/synthetic/default.yaml``)."""

    seed: int = 0
    clips_per_kind: int = 4
    kinds: tuple[str, ...] = tuple(MOTION_KINDS)
    duration_s: tuple[float, float] = (16.0, 24.0)
    fps: float = 30.0
    scale: tuple[float, float] = (0.9, 1.1)
    ground_offset: tuple[float, float] = (-0.05, 0.05)
    artifact_every: int = 2  # every n-th clip gets one artifact (0: none)
    artifacts: tuple[str, ...] = ARTIFACT_KINDS
    artifact_duration_s: float = 7.0
    magnitudes: ArtifactMagnitudes = field(default_factory=ArtifactMagnitudes)


def _rng(*keys: object) -> np.random.Generator:
    return np.random.default_rng([zlib.crc32(repr(k).encode()) for k in keys])


def clip_specs(cfg: SyntheticConfig) -> list[ClipSpec]:
    """The deterministic list of clips of the dataset: ``clips_per_kind`` of each kind; every
    ``artifact_every``-th clip carries one artifact, cycling through ``artifacts``."""
    specs, counter = [], 0
    for kind in cfg.kinds:
        if kind not in MOTION_KINDS:
            raise ValueError(f"unknown synthetic motion kind {kind!r}; known: {sorted(MOTION_KINDS)}")
        for variant in range(cfg.clips_per_kind):
            rng = _rng(cfg.seed, kind, variant)
            frames = int(round(rng.uniform(*cfg.duration_s) * cfg.fps))
            spans: tuple[ArtifactSpan, ...] = ()
            index = len(specs)
            if cfg.artifact_every and cfg.artifacts and index % cfg.artifact_every == cfg.artifact_every - 1:
                art = cfg.artifacts[counter % len(cfg.artifacts)]
                counter += 1
                if art == "height_offset":
                    spans = (ArtifactSpan(art, 0, frames),)
                else:
                    length = min(int(cfg.artifact_duration_s * cfg.fps), frames - int(2 * cfg.fps))
                    start = int(rng.integers(int(cfg.fps), frames - length - int(cfg.fps) + 1))
                    spans = (ArtifactSpan(art, start, start + length),)
            tag = spans[0].kind if spans else "clean"
            specs.append(ClipSpec(f"{kind}_{variant:03d}_{tag}", kind, frames,
                                  int(rng.integers(2**31)), spans))
    return specs


def generate(spec: ClipSpec, cfg: SyntheticConfig, sole: SoleModel) -> HumanMotion:
    """The clip of ``spec``: joints, foot points (from ``sole``) and its ground truth."""
    rng = np.random.default_rng(spec.seed)
    body = Proportions(float(rng.uniform(*cfg.scale)))
    times = np.arange(spec.frames) / cfg.fps
    plan = MOTION_KINDS[spec.kind](rng, times, body, sole.ankle_height)
    shape = FootShape.from_sole(sole, body.ball_forward)
    tracks = [foot_track(plan.stances[f], plan.swings[f], times, shape) for f in (0, 1)]
    ankles, toes = [tr[0] for tr in tracks], [tr[1] for tr in tracks]

    _, left = heading_axes(plan.heading)
    pelvis_xy = plan.pelvis_xy + imbalance_offset(spec.frames, spec.artifacts, cfg.fps, left, rng,
                                                  cfg.magnitudes)
    reach = max_pelvis_height(pelvis_xy, left, ankles, body)
    pelvis_z = smooth_below(np.minimum(plan.pelvis_z, reach), window=int(0.1 * cfg.fps))
    pelvis = np.concatenate([pelvis_xy, pelvis_z[:, None]], axis=-1)
    joints = assemble(pelvis, plan.heading, plan.upper, ankles, toes, body)
    joints = apply_joint_artifacts(joints, spec.artifacts, cfg.fps, rng, cfg.magnitudes)
    ground_z = float(rng.uniform(*cfg.ground_offset)) + height_offset(spec.artifacts, rng,
                                                                       cfg.magnitudes)
    joints[..., 2] += ground_z
    joints = joints.astype(np.float32)
    contacts = np.stack([tracks[0][2], tracks[0][3], tracks[1][2], tracks[1][3]], axis=-1)
    fitted = fit_sole(joints, cfg.fps, sole)
    return validate_motion(HumanMotion(
        clip_id=spec.clip_id, source_file=f"synthetic://{spec.clip_id}", fps=cfg.fps,
        source_fps=cfg.fps, joints=joints, sole=fitted,
        truth=SyntheticTruth(spec.kind, ground_z, contacts, spec.artifacts),
    ))
