"""The retargeting work unit: the kept chunks of one curated shard retargeted to one robot
(:func:`retarget_shard`): the dataset method on every chunk, the evaluated methods on the first
``evaluate_chunks`` (:func:`evaluation_budgets` spreads a source's budget over its shards), one
robot-motion shard, one per-chunk quality shard and one per-frame quality shard (the dataset
method's) written. A chunk that cannot be retargeted is recorded as a rejection. Solver seconds
are returned, never written into the data tables (they differ from run to run; the stage keeps
them in a timing file)."""

from __future__ import annotations

import dataclasses
from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

from pipeline.body_models import get_body_model
from pipeline.errors import map_recording_failures
from pipeline.io import schema
from pipeline.io.parquet import read_table, write_table
from pipeline.io.tables import (
    frames_values, retarget_frames_table, retarget_metrics_table, robot_motion_table, table_to_motions,
)
from pipeline.motion import HumanMotion
from pipeline.retarget.run import RetargetConfig, RetargetResult, Retargeter
from pipeline.robots.config import RobotConfig
from pipeline.robots.model import load_robot
from pipeline.rotations import matrix_to_quat


@dataclass(frozen=True)
class RetargetTask:
    """Retarget the kept chunks of one curated shard to one robot: the dataset method for every
    chunk, every evaluated method for the first ``evaluate_chunks`` chunks."""

    shard: int
    chunks_path: str
    motion_path: str
    metrics_path: str
    frames_path: str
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


def evaluation_budgets(rows: list[int], budget: int | None) -> list[int | None]:
    """How many chunks of each curated shard of one source (``rows``: its chunk counts, in shard
    order) the evaluated methods run on, when ``budget`` chunks of the source are to be evaluated
    (None: all of every shard): ``min(budget, sum(rows))`` in all, spread over the shards in
    proportion to their sizes (largest remainders, ties to the earlier shard), so that the
    stage's workers share the evaluation instead of the first shard taking all of it."""
    if budget is None:
        return [None] * len(rows)
    total = sum(rows)
    if budget >= total:
        return list(rows)
    shares, remainders = map(list, zip(*(divmod(budget * r, total) for r in rows)))  # exact quotas
    by_remainder = sorted(range(len(rows)), key=lambda i: (-remainders[i], i))
    for i in by_remainder[:budget - sum(shares)]:
        shares[i] += 1
    return shares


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


def _metric_row(motion: HumanMotion, clip_id: str, method: str, result: RetargetResult | None) -> dict:
    """A row of the per-chunk quality table; ``result`` None: the method failed on the chunk."""
    row = {"chunk_id": motion.clip_id, "clip_id": clip_id, "method": method, "failed": result is None,
           "frames": motion.num_frames, "contact_pairs": 0, "skating_pairs": 0, "planted_pairs": 0,
           "iterations": 0, "speed_projection_rad": 0.0, "boosted_contacts": 0}
    if result is not None:
        quality = result.quality.as_dict()
        row.update({name: quality[name] for name in schema.RETARGET_METRICS.names if name in quality})
        row.update(iterations=result.iterations, speed_projection_rad=result.speed_projection_rad,
                   boosted_contacts=result.boosted_contacts)
    return row


def retarget_shard(task: RetargetTask) -> RetargetShardResult:
    table = read_table(task.chunks_path, schema.CURATED_CHUNK)
    motions = table_to_motions(table, id_column="chunk_id")
    meta = table.select(["clip_id", "chunk_index", "start_frame"]).to_pylist()
    contacts = frames_values(table.column("contacts"), 4)
    planted = frames_values(table.column("planted"), 4)
    rt = retargeter(task.robot, task.config)
    seconds: Counter[str] = Counter()
    frames: Counter[str] = Counter()
    metric_rows: list[dict] = []
    frame_rows: list[dict] = []
    evaluated = [m for m in task.config.evaluate if m != task.config.method]

    def retarget_chunk(k: int) -> dict:
        """The dataset row of chunk ``k`` (the dataset method; a failure rejects the chunk), and
        a quality row for every evaluated method, failed or not (a failure is counted)."""
        motion, info = motions[k], meta[k]
        joints, feet = fitted_pose(motion, task.body_fit, task.body_model_dir)

        def run(method: str) -> RetargetResult:
            result = rt.run(method, joints, feet, contacts[k], motion.fps, planted[k], motion.global_rot)
            seconds[method] += result.seconds
            frames[method] += result.quality.frames
            return result

        others = evaluated if task.evaluate_chunks is None or k < task.evaluate_chunks else []
        for method in others:
            done, _ = map_recording_failures(run, [method], "retarget", lambda _: motion.source_file)
            metric_rows.append(_metric_row(motion, info["clip_id"], method, done[0] if done else None))
        try:
            result = run(task.config.method)
        except Exception:
            if task.config.method in task.config.evaluate:
                metric_rows.append(_metric_row(motion, info["clip_id"], task.config.method, None))
            raise
        if task.config.method in task.config.evaluate:
            metric_rows.append(_metric_row(motion, info["clip_id"], task.config.method, result))
        frame_rows.append({"chunk_id": motion.clip_id, "clip_id": info["clip_id"], "method": task.config.method,
                           "frames": result.frames})
        tr = result.trajectory
        return {
            "chunk_id": motion.clip_id, "clip_id": info["clip_id"], "source_file": motion.source_file,
            "chunk_index": info["chunk_index"], "start_frame": info["start_frame"], "method": task.config.method,
            "fps": motion.fps, "num_frames": motion.num_frames, "root_pos": tr.root_pos,
            "root_quat": matrix_to_quat(tr.root_rot), "joint_pos": tr.joints,
            "joint_names": list(rt.robot.joint_names), "contacts": contacts[k],
        }

    motion_rows, rejects = map_recording_failures(retarget_chunk, range(len(motions)), "retarget",
                                                  lambda k: motions[k].source_file)
    write_table(robot_motion_table(motion_rows), task.motion_path, schema.ROBOT_MOTION)
    write_table(retarget_metrics_table(metric_rows), task.metrics_path, schema.RETARGET_METRICS)
    write_table(retarget_frames_table(frame_rows), task.frames_path, schema.RETARGET_FRAMES)
    return RetargetShardResult(task.shard, len(motion_rows), sum(m.num_frames for m in motions),
                               dict(seconds), dict(frames), rejects)
