"""Work units of the stages, one per shard, mapped over the cluster (:mod:`pipeline.parallel`).

Each unit reads its inputs, calls the numerical cores, writes its output shard atomically under a
deterministic name and returns a small summary. Bad inputs never stop a unit: each is recorded as
a rejection row (file, stage, error type, problem) and the unit goes on with the others.
"""

from __future__ import annotations

import dataclasses
import logging
import traceback
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from pipeline.body_models import get_body_model
from pipeline.body_models.smplx_body import model_file
from pipeline.config import build
from pipeline.curation.criteria import CRITERIA
from pipeline.curation.curate import CurationConfig, curate_clip
from pipeline.errors import InputError
from pipeline.foot_geometry import SoleModel
from pipeline.io import schema
from pipeline.io.parquet import read_table, shard_name, write_table
from pipeline.io.tables import frames_values
from pipeline.io.tables import (
    chunk_report_table, chunks_to_table, motions_to_table, retarget_metrics_table, robot_motion_table,
    table_to_motions,
)
from pipeline.motion import HumanMotion
from pipeline.readers import clip_id_for, discover_files, reader_for
from pipeline.readers.options import ReadOptions
from pipeline.readers.skeleton_map import load_skeleton_maps
from pipeline.retarget.run import RetargetConfig, Retargeter
from pipeline.robots.config import RobotConfig
from pipeline.robots.model import load_robot
from pipeline.rotations import matrix_to_quat
from pipeline.synthetic import ClipSpec, SyntheticConfig, clip_specs, generate

log = logging.getLogger(__name__)


def reject_row(stage: str, path: str, exc: BaseException) -> dict[str, str]:
    """A rejection record; unexpected exceptions keep their type and message."""
    if isinstance(exc, InputError):
        return {"source_file": exc.path, "stage": stage, "error_type": "InputError",
                "problem": exc.problem}
    log.warning("%s: unexpected %s while processing %s\n%s", stage, type(exc).__name__, path,
                "".join(traceback.format_exception(exc)))
    return {"source_file": path, "stage": stage, "error_type": type(exc).__name__,
            "problem": str(exc) or type(exc).__name__}


@dataclass(frozen=True)
class IngestTask:
    """Read ``files`` (path, clip id) with ``reader`` -- or generate ``specs`` -- into one shard."""

    shard: int
    out_path: str
    reader: str
    files: tuple[tuple[str, str], ...] = ()
    options: ReadOptions = field(default_factory=ReadOptions)
    specs: tuple[ClipSpec, ...] = ()
    synthetic: SyntheticConfig | None = None
    sole: SoleModel = field(default_factory=SoleModel)


@dataclass(frozen=True)
class IngestResult:
    """Counts of one shard: canonical ``frames`` (at the target rate) and ``source_frames``
    (at the sources' own rates)."""

    shard: int
    clips: int
    frames: int
    source_frames: int
    seconds: float
    rejects: list[dict[str, str]]


def ingest_shard(task: IngestTask) -> IngestResult:
    motions: list[HumanMotion] = []
    rejects: list[dict[str, str]] = []
    if task.synthetic is not None:
        for spec in task.specs:
            try:
                motions.append(generate(spec, task.synthetic, task.sole))
            except Exception as exc:  # noqa: BLE001 - recorded, the shard goes on
                rejects.append(reject_row("ingest", f"synthetic://{spec.clip_id}", exc))
    else:
        read = reader_for(task.reader)
        for path, clip_id in task.files:
            try:
                motions.append(read(Path(path), clip_id, task.options))
            except Exception as exc:  # noqa: BLE001 - recorded, the shard goes on
                rejects.append(reject_row("ingest", path, exc))
    write_table(motions_to_table(motions), task.out_path, schema.HUMAN_MOTION)
    return IngestResult(
        task.shard, len(motions), sum(m.num_frames for m in motions),
        sum(int(round((m.num_frames - 1) * m.source_fps / m.fps)) + 1 for m in motions),
        sum(m.duration_s for m in motions), rejects)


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
    rejects: list[dict[str, str]]


def curate_shard(task: CurateTask) -> CurateResult:
    motions = table_to_motions(read_table(task.in_path, schema.HUMAN_MOTION))
    chunks, rejects = [], []
    covered_seconds = 0.0
    for motion in motions:
        try:
            pose = None
            if motion.params is not None:
                gender = motion.params.gender if motion.params.gender in ("male", "female") else "neutral"
                pose = get_body_model(motion.body_model or "anny", task.body_model_dir, gender).pose
            curated = curate_clip(motion, task.config, pose)
            chunks.extend((c, curated.ground_offset) for c in curated.chunks)
            covered = np.zeros(motion.num_frames, dtype=bool)
            for c in curated.chunks:
                covered[c.start:c.start + c.motion.num_frames] |= c.kept
            covered_seconds += covered.sum() / motion.fps
        except Exception as exc:  # noqa: BLE001 - recorded, the shard goes on
            rejects.append(reject_row("curate", motion.source_file, exc))
    kept = [(c, g) for c, g in chunks if c.kept]
    write_table(chunks_to_table(kept), task.curated_path, schema.CURATED_CHUNK)
    write_table(chunk_report_table(chunks), task.report_path, schema.CHUNK_REPORT)
    failed = Counter(reason for c, _ in chunks for reason in c.reasons)
    return CurateResult(
        shard=task.shard, clips=len(motions), frames=sum(m.num_frames for m in motions),
        seconds=sum(m.duration_s for m in motions), chunks=len(chunks), kept_chunks=len(kept),
        kept_frames=sum(c.motion.num_frames for c, _ in kept), kept_seconds=covered_seconds,
        kept_chunk_seconds=sum(c.motion.duration_s for c, _ in kept),
        rejections={name: failed.get(name, 0) for name in CRITERIA}, rejects=rejects,
    )


def _shards(items: list, size: int) -> list[list]:
    return [items[i:i + size] for i in range(0, len(items), size)] or [[]]


def ingest_tasks(cfg: DictConfig, source: str, out_dir: Path) -> list[IngestTask]:
    """Work units of a configured source (the composed config, see ``conf/``): its files, or
    its synthetic clip specs, in shards of ``ingest.clips_per_shard``, written to ``out_dir``."""
    src = OmegaConf.to_container(cfg.sources[source], resolve=True)
    read = dict(src["read"])
    reader = read.pop("reader")
    per_shard = int(cfg.ingest.clips_per_shard)
    if reader == "synthetic":
        generator = dict(src["generator"])
        sole = build(SoleModel, generator.pop("sole", {}))
        synthetic = build(SyntheticConfig, generator)
        return [IngestTask(shard=i, out_path=str(out_dir / shard_name(i)), reader=reader,
                           specs=tuple(part), synthetic=synthetic, sole=sole)
                for i, part in enumerate(_shards(clip_specs(synthetic), per_shard))]
    body = OmegaConf.to_container(cfg.body_model, resolve=True)
    if reader == "smpl_params" and body["name"] == "smplx":
        model_file(body["model_dir"], "neutral")  # fail now, naming the missing file
    options = ReadOptions(
        target_fps=float(cfg.ingest.target_fps), min_fps=float(cfg.ingest.min_fps),
        max_fps=float(cfg.ingest.max_fps), fps=read.get("fps"),
        skeleton_map=read.get("skeleton_map", "auto"),
        skeleton_maps=load_skeleton_maps(list(cfg.ingest.skeleton_map_dirs)),
        body_model=body["name"], body_model_dir=body["model_dir"], up_axis=read.get("up_axis"),
    )
    root = Path(src["path"])
    files = [(str(p), clip_id_for(root, p)) for p in discover_files(root, reader)]
    return [IngestTask(shard=i, out_path=str(out_dir / shard_name(i)), reader=reader,
                       files=tuple(part), options=options)
            for i, part in enumerate(_shards(files, per_shard))]


def curate_tasks(cfg: DictConfig, inputs: list[Path], curated_dir: Path,
                 report_dir: Path) -> list[CurateTask]:
    """Work units of a source's curation: one per human-motion shard, shard for shard."""
    config = build(CurationConfig, OmegaConf.to_container(cfg.curation, resolve=True))
    return [CurateTask(shard=i, in_path=str(p), curated_path=str(curated_dir / shard_name(i)),
                       report_path=str(report_dir / shard_name(i)), config=config,
                       body_model_dir=cfg.body_model.model_dir)
            for i, p in enumerate(inputs)]


@dataclass(frozen=True)
class RetargetTask:
    """Retarget the kept chunks of one curated shard to one robot: the dataset method for every
    chunk, every evaluated method for the first ``evaluate_chunks`` chunks."""

    shard: int
    chunks_path: str
    motion_path: str
    metrics_path: str
    robot: RobotConfig
    config: RetargetConfig
    body_fit: dict[str, Any] | None = None
    body_model_dir: str | None = None
    evaluate_chunks: int | None = None


@dataclass(frozen=True)
class RetargetShardResult:
    shard: int
    chunks: int
    frames: int
    seconds: dict[str, float]
    frames_by_method: dict[str, int]
    rejects: list[dict[str, str]]


_RETARGETERS: dict[str, Retargeter] = {}


def retargeter(robot: RobotConfig, config: RetargetConfig) -> Retargeter:
    """The process's retargeter for this robot and configuration (built once)."""
    key = repr((robot, config))
    if key not in _RETARGETERS:
        _RETARGETERS[key] = Retargeter(load_robot(robot), config)
    return _RETARGETERS[key]


def fitted_pose(motion: HumanMotion, fit: dict[str, Any] | None, model_dir: str | None):
    """Joints and foot points of a curated chunk, re-posed with the body fitted to the robot
    when the chunk has SMPL parameters and a fit exists."""
    if motion.params is None or fit is None or fit.get("body_model") != motion.body_model:
        return motion.joints.astype(np.float64), motion.foot_points.astype(np.float64)
    if fit["body_model"] == "anny":
        from pipeline.body_models.anny_body import fitted_anny

        posed = fitted_anny(tuple(sorted(fit["phenotypes"].items()))).pose(motion.params)
    else:
        params = dataclasses.replace(motion.params, betas=np.asarray(fit["betas"]))
        posed = get_body_model("smplx", model_dir, "neutral", len(fit["betas"])).pose(params)
    return posed.joints.astype(np.float64), posed.foot_points.astype(np.float64)


def retarget_shard(task: RetargetTask) -> RetargetShardResult:
    table = read_table(task.chunks_path, schema.CURATED_CHUNK)
    motions = table_to_motions(table, id_column="chunk_id")
    meta = table.select(["clip_id", "chunk_index", "start_frame"]).to_pylist()
    contacts = frames_values(table.column("contacts"), 4)
    rt = retargeter(task.robot, task.config)
    motion_rows, metric_rows, rejects = [], [], []
    seconds: Counter[str] = Counter()
    frames: Counter[str] = Counter()
    for k, (motion, info, labels) in enumerate(zip(motions, meta, contacts)):
        methods = [task.config.method]
        if task.evaluate_chunks is None or k < task.evaluate_chunks:
            methods += [m for m in task.config.evaluate if m != task.config.method]
        try:
            joints, feet = fitted_pose(motion, task.body_fit, task.body_model_dir)
            for method in methods:
                result = rt.run(method, joints, feet, labels, motion.fps)
                seconds[method] += result.seconds
                frames[method] += result.quality.frames
                if method in task.config.evaluate:
                    metric_rows.append({"chunk_id": motion.clip_id, "clip_id": info["clip_id"],
                                        "method": method, **result.quality.as_dict(),
                                        "solver_seconds": result.seconds, "iterations": result.iterations})
                if method == task.config.method:
                    tr = result.trajectory
                    motion_rows.append({
                        "chunk_id": motion.clip_id, "clip_id": info["clip_id"],
                        "source_file": motion.source_file, "chunk_index": info["chunk_index"],
                        "start_frame": info["start_frame"], "method": method, "fps": motion.fps,
                        "num_frames": motion.num_frames, "root_pos": tr.root_pos,
                        "root_quat": matrix_to_quat(tr.root_rot), "joint_pos": tr.joints,
                        "joint_names": list(rt.robot.joint_names), "contacts": labels,
                    })
        except Exception as exc:  # noqa: BLE001 - recorded, the shard goes on
            rejects.append(reject_row("retarget", motion.source_file, exc))
    for row in metric_rows:
        for key in ("contact_pairs", "skating_pairs"):
            row[key] = int(row[key])
    write_table(robot_motion_table(motion_rows), task.motion_path, schema.ROBOT_MOTION)
    write_table(retarget_metrics_table([{k: r[k] for k in schema.RETARGET_METRICS.names} for r in metric_rows]),
                task.metrics_path, schema.RETARGET_METRICS)
    return RetargetShardResult(task.shard, len(motion_rows), sum(m.num_frames for m in motions),
                               dict(seconds), dict(frames), rejects)
