"""Physics-aware curation of one clip (paper 4.1.2): filter, ground, contacts, chunk and filter.

:func:`curate_clip` is a pure function of a canonical clip and a :class:`CurationConfig`; the
curation stage maps it over clips and writes the results.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from pipeline.curation.chunking import chunk_bounds
from pipeline.curation.contacts import ContactConfig, contact_labels, contact_scores, slow_regions, touching
from pipeline.curation.criteria import Thresholds, chunk_measures, frame_measures
from pipeline.curation.filtering import FilterConfig, PoseFn, filter_motion
from pipeline.curation.ground import LEVELS, estimate_ground
from pipeline.curation.planted import PlantedConfig, planted_labels
from pipeline.curation.sole_calibration import SoleCalibrationConfig, stance_offsets
from pipeline.foot_geometry import Sole
from pipeline.motion import HumanMotion


@dataclass(frozen=True)
class ChunkingConfig:
    seconds: float = 4.0
    overlap_s: float = 0.5
    min_s: float = 1.0

    def frames(self, fps: float) -> tuple[int, int, int]:
        return (int(round(self.seconds * fps)), int(round(self.overlap_s * fps)),
                int(round(self.min_s * fps)))


@dataclass(frozen=True)
class CurationConfig:
    filter: FilterConfig = field(default_factory=FilterConfig)
    ground_band: float = 0.025
    ground_level: str = "majority"
    contact: ContactConfig = field(default_factory=ContactConfig)
    sole_calibration: SoleCalibrationConfig = field(default_factory=SoleCalibrationConfig)
    chunking: ChunkingConfig = field(default_factory=ChunkingConfig)
    thresholds: Thresholds = field(default_factory=Thresholds)
    planted: PlantedConfig = field(default_factory=PlantedConfig)

    def __post_init__(self) -> None:
        if self.ground_level not in LEVELS:
            raise ValueError(f"curation.ground_level {self.ground_level!r}: expected one of {LEVELS}")


@dataclass(frozen=True)
class Chunk:
    """One chunk of a curated clip: its motion (ground at z = 0), contacts and verdicts."""

    chunk_id: str
    index: int
    start: int
    motion: HumanMotion
    scores: np.ndarray  # (T, 4) float32
    labels: np.ndarray  # (T, 4) bool: planted, by the sole model (pipeline.curation.contacts)
    planted: np.ndarray  # (T, 4) bool: planted, from the joints alone (pipeline.curation.planted)
    sole_offsets: np.ndarray | None  # (4,) m: the clip's sole calibration (None: not calibrated)
    measures: dict[str, float]
    passed: dict[str, bool]

    @property
    def kept(self) -> bool:
        return all(self.passed.values())

    @property
    def reasons(self) -> list[str]:
        return [name for name, ok in self.passed.items() if not ok]


@dataclass(frozen=True)
class CuratedClip:
    """A clip's chunks and, over the whole clip (frames once), its contact labels and the
    independent planted labels they are validated against; ``sole_offsets`` (4,) m: how far
    each region's points were moved down by the sole calibration (NaN: too few stances; ``None``:
    not calibrated, as mesh vertices never are). The chunks' foot points are the calibrated ones."""

    ground_offset: float
    sole_offsets: np.ndarray | None
    chunks: list[Chunk]
    labels: np.ndarray  # (T, 4) bool
    planted: np.ndarray  # (T, 4) bool


def shift_to_ground(motion: HumanMotion, ground: float, sole: Sole | None = None) -> HumanMotion:
    """The clip translated by ``-ground`` vertically (joints, foot points and SMPL ``transl``
    along the source frame's up axis, which maps onto z); a sole-model clip takes ``sole`` (its
    calibrated sole) too, and its foot points are the new sole on the moved joints."""
    params = motion.params
    if params is not None:
        transl = params.transl.copy()
        transl[:, "xyz".index(params.up_axis)] -= ground
        params = dataclasses.replace(params, transl=transl)
    joints = motion.joints.copy()
    joints[..., 2] -= ground
    if motion.sole is not None:
        return motion.replace(joints=joints, params=params, sole=motion.sole if sole is None else sole)
    feet = motion.foot_points.copy()
    feet[..., 2] -= ground
    return motion.replace(joints=joints, mesh_points=feet, params=params)


def curate_clip(motion: HumanMotion, cfg: CurationConfig, pose_fn: PoseFn | None = None) -> CuratedClip:
    """Filter, ground-align, calibrate the sole (sole-model sources), label contacts, cut into
    chunks and test each chunk."""
    filtered = filter_motion(motion, cfg.filter, pose_fn)
    ground = estimate_ground(filtered.foot_points, cfg.ground_band, level=cfg.ground_level)
    # speeds before the low-pass, which would smear a landing foot's speed into its first stance frames
    slow = slow_regions(motion.foot_points, motion.fps, cfg.contact)
    offsets = None
    sole = filtered.sole
    if sole is not None and cfg.sole_calibration.enabled:
        offsets = stance_offsets(filtered.foot_points, slow, cfg.sole_calibration, ground)
        sole = sole.calibrated(offsets)
    aligned = shift_to_ground(filtered, ground, sole)
    scores = contact_scores(aligned.foot_points, cfg.contact.band)
    touch = touching(aligned.foot_points, cfg.contact)
    labels = contact_labels(touch, slow)
    planted = planted_labels(motion.joints, motion.fps, cfg.planted)
    frames = frame_measures(aligned.joints, aligned.foot_points, scores, labels, touch, aligned.fps)
    size, overlap, min_frames = cfg.chunking.frames(aligned.fps)
    chunks = []
    for index, (start, stop) in enumerate(chunk_bounds(aligned.num_frames, size, overlap, min_frames)):
        measures = chunk_measures(frames, start, stop)
        chunks.append(Chunk(
            chunk_id=f"{motion.clip_id}/chunk_{index:04d}", index=index, start=start,
            motion=aligned.slice(start, stop), scores=scores[start:stop],
            labels=labels[start:stop], planted=planted[start:stop], sole_offsets=offsets, measures=measures,
            passed=cfg.thresholds.passes(measures),
        ))
    return CuratedClip(ground_offset=ground, sole_offsets=offsets, chunks=chunks, labels=labels, planted=planted)
