"""The curation work unit: the clips of one human-motion shard curated into one shard of kept
chunks and one shard of the chunk report (:func:`curate_shard`), and the units of a source
(:func:`curate_tasks`). A clip that cannot be curated is recorded as a rejection."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from pipeline.body_models import get_body_model
from pipeline.config import build
from pipeline.curation.criteria import CRITERIA
from pipeline.curation.curate import CuratedClip, CurationConfig, curate_clip
from pipeline.curation.planted import label_agreement
from pipeline.errors import map_recording_failures
from pipeline.io import schema
from pipeline.io.parquet import read_table, shard_name, write_table
from pipeline.io.tables import chunk_report_table, chunks_to_table, table_to_motions
from pipeline.motion import HumanMotion


@dataclass(frozen=True)
class CurateTask:
    """Curate the clips of one human-motion shard into a curated shard and a report shard."""

    shard: int
    in_path: str
    curated_path: str
    report_path: str
    config: CurationConfig
    body_model_dir: str | None = None


@dataclass(frozen=True)
class CurateResult:
    """Counts of one shard. ``kept_seconds``: source time covered by kept chunks (overlaps once);
    ``kept_chunk_seconds``: summed kept chunk durations (overlaps twice, what a trainer sees)."""

    shard: int
    clips: int
    frames: int
    seconds: float
    chunks: int
    kept_chunks: int
    kept_frames: int
    kept_seconds: float
    kept_chunk_seconds: float
    rejections: dict[str, int]
    contact_counts: dict[str, int]  # planted labels against the joint-based reference, frames once
    rejects: list[dict[str, str]]


def _curate(motion: HumanMotion, task: CurateTask) -> tuple[CuratedClip, float]:
    """One clip curated (SMPL-parameter clips filtered through their body model) and the source
    time its kept chunks cover (s, overlaps once)."""
    pose = None
    if motion.params is not None:
        gender = motion.params.gender if motion.params.gender in ("male", "female") else "neutral"
        pose = get_body_model(motion.body_model or "anny", task.body_model_dir, gender).pose
    curated = curate_clip(motion, task.config, pose)
    covered = np.zeros(motion.num_frames, dtype=bool)
    for c in curated.chunks:
        covered[c.start:c.start + c.motion.num_frames] |= c.kept
    return curated, covered.sum() / motion.fps


def curate_shard(task: CurateTask) -> CurateResult:
    motions = table_to_motions(read_table(task.in_path, schema.HUMAN_MOTION))
    curated, rejects = map_recording_failures(lambda m: _curate(m, task), motions, "curate",
                                              lambda m: m.source_file)
    chunks = [(c, clip.ground_offset) for clip, _ in curated for c in clip.chunks]
    kept = [(c, g) for c, g in chunks if c.kept]
    write_table(chunks_to_table(kept), task.curated_path, schema.CURATED_CHUNK)
    write_table(chunk_report_table(chunks), task.report_path, schema.CHUNK_REPORT)
    failed = Counter(reason for c, _ in chunks for reason in c.reasons)
    counts: Counter[str] = Counter()
    for clip, _ in curated:
        agreement = label_agreement(clip.labels, clip.planted)
        counts.update({k: agreement[k] for k in ("true_positive", "false_positive", "false_negative")})
    return CurateResult(
        shard=task.shard, clips=len(motions), frames=sum(m.num_frames for m in motions),
        seconds=sum(m.duration_s for m in motions), chunks=len(chunks), kept_chunks=len(kept),
        kept_frames=sum(c.motion.num_frames for c, _ in kept),
        kept_seconds=sum(seconds for _, seconds in curated),
        kept_chunk_seconds=sum(c.motion.duration_s for c, _ in kept),
        rejections={name: failed.get(name, 0) for name in CRITERIA}, contact_counts=dict(counts),
        rejects=rejects,
    )


def curation_config(cfg: DictConfig, source: str) -> CurationConfig:
    """``cfg.curation`` with the source's own ``curation`` settings (if any) merged over it."""
    settings = OmegaConf.merge(cfg.curation, cfg.sources[source].get("curation") or {})
    try:
        return build(CurationConfig, OmegaConf.to_container(settings, resolve=True))
    except ValueError as exc:
        raise ValueError(f"source {source!r}: {exc}") from exc


def curate_tasks(cfg: DictConfig, source: str, inputs: list[Path], curated_dir: Path,
                 report_dir: Path) -> list[CurateTask]:
    """Work units of a source's curation: one per human-motion shard, shard for shard, with
    the source's own ``curation`` settings (if any) merged over ``cfg.curation``."""
    config = curation_config(cfg, source)
    return [CurateTask(shard=i, in_path=str(p), curated_path=str(curated_dir / shard_name(i)),
                       report_path=str(report_dir / shard_name(i)), config=config,
                       body_model_dir=cfg.body_model.model_dir)
            for i, p in enumerate(inputs)]
