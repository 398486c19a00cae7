"""Conversions between the canonical objects and their Arrow tables (the stage boundaries).

A sole-model clip's foot points are stored as its sole and derived on read: bit for bit what
the stage that wrote the table held, on the same machine and numpy build (float32 joints are
stored exactly, the sole in float64; another CPU's vectorised sin, cos and matmul may differ in
the last bit).
"""

from __future__ import annotations

import dataclasses
from typing import Iterable, Sequence

import numpy as np
import pyarrow as pa

from pipeline.curation.criteria import CRITERIA
from pipeline.curation.curate import Chunk
from pipeline.foot_geometry import Sole, SoleModel
from pipeline.io import schema as S
from pipeline.motion import ArtifactSpan, HumanMotion, SmplParams, SyntheticTruth
from pipeline.skeleton import NUM_JOINTS, NUM_REGIONS, POINTS_PER_REGION


def frames_column(arrays: Sequence[np.ndarray | None], width: int,
                  value: pa.DataType = pa.float32()) -> pa.Array:
    """A ``list<fixed_size_list<value, width>>`` column; ``None`` entries are nulls."""
    lengths = np.array([0 if a is None else a.shape[0] for a in arrays], dtype=np.int64)
    offsets = pa.array(np.concatenate([[0], np.cumsum(lengths)]).astype(np.int32))
    dtype = np.bool_ if value == pa.bool_() else np.float32
    parts = [np.asarray(a, dtype=dtype).reshape(-1) for a in arrays if a is not None]
    flat = np.concatenate(parts) if parts else np.zeros(0, dtype)
    if flat.size != lengths.sum() * width:
        raise ValueError(f"arrays do not have {width} values per frame")
    values = pa.FixedSizeListArray.from_arrays(pa.array(flat, type=value), width)
    mask = pa.array([a is None for a in arrays]) if any(a is None for a in arrays) else None
    return pa.ListArray.from_arrays(offsets, values, mask=mask)


def frames_values(column: pa.ChunkedArray | pa.Array, width: int) -> list[np.ndarray | None]:
    """Inverse of :func:`frames_column`: per-row arrays (T, width), ``None`` for nulls."""
    arr = column.combine_chunks() if isinstance(column, pa.ChunkedArray) else column
    offsets = arr.offsets.to_numpy()
    child = arr.values
    flat = child.values.to_numpy(zero_copy_only=False)[child.offset * width:]
    valid = arr.is_valid().to_numpy(zero_copy_only=False)
    table = flat.reshape(-1, width) if flat.size else flat.reshape(0, width)
    return [table[offsets[i]:offsets[i + 1]] if valid[i] else None for i in range(len(arr))]


def _artifacts_column(truths: Sequence[SyntheticTruth | None]) -> pa.Array:
    return pa.array(
        [None if t is None else [{"kind": a.kind, "start": a.start, "stop": a.stop} for a in t.artifacts]
         for t in truths], type=pa.list_(S._ARTIFACT))


def _sole_column(soles: Sequence[Sole | None]) -> pa.Array:
    """The :data:`pipeline.io.schema.SOLE` column, null for mesh points."""
    def row(sole: Sole) -> dict:
        return {**dataclasses.asdict(sole.model), "flat_pitch_rad": sole.flat_pitch.tolist(),
                "offsets_m": sole.offsets.tolist()}

    return pa.array([None if s is None else row(s) for s in soles], S.SOLE.type)


def _sole(row: dict | None, where: str) -> Sole | None:
    """The :class:`Sole` of a ``sole`` column's row (``None`` for a null); ``where`` names the
    row in the error for a malformed one."""
    if row is None:
        return None
    model = SoleModel(**{k: v for k, v in row.items() if k not in ("flat_pitch_rad", "offsets_m")})
    pitch, offsets = np.array(row["flat_pitch_rad"], np.float64), np.array(row["offsets_m"], np.float64)
    if pitch.shape != (2,) or offsets.shape != (NUM_REGIONS,):
        raise ValueError(f"{where}: its sole has {pitch.size} flat pitches and {offsets.size} offsets, "
                         f"expected 2 and {NUM_REGIONS}")
    return Sole(model, pitch, offsets)


def motion_columns(motions: Sequence[HumanMotion]) -> dict[str, pa.Array]:
    """Columns of :data:`pipeline.io.schema.MOTION_FIELDS` for a list of motions."""
    params = [m.params for m in motions]
    truths = [m.truth for m in motions]

    def param(name: str) -> list[np.ndarray | None]:
        return [None if p is None else getattr(p, name) for p in params]

    return {
        "source_file": pa.array([m.source_file for m in motions], pa.string()),
        "fps": pa.array([m.fps for m in motions], pa.float64()),
        "source_fps": pa.array([m.source_fps for m in motions], pa.float64()),
        "num_frames": pa.array([m.num_frames for m in motions], pa.int32()),
        "joints": frames_column([m.joints for m in motions], NUM_JOINTS * 3),
        "foot_points": frames_column([m.mesh_points for m in motions],
                                     NUM_REGIONS * POINTS_PER_REGION * 3),
        "sole": _sole_column([m.sole for m in motions]),
        "global_rot": frames_column([m.global_rot for m in motions], NUM_JOINTS * 4),
        "body_model": pa.array([m.body_model for m in motions], pa.string()),
        "smpl_transl": frames_column(param("transl"), 3),
        "smpl_global_orient": frames_column(param("global_orient"), 3),
        "smpl_body_pose": frames_column(param("body_pose"), 63),
        "smpl_betas": pa.array([None if p is None or p.betas is None else np.asarray(p.betas, np.float32)
                                for p in params], pa.list_(pa.float32())),
        "smpl_gender": pa.array([None if p is None else p.gender for p in params], pa.string()),
        "smpl_up_axis": pa.array([None if p is None else p.up_axis for p in params], pa.string()),
        "motion_kind": pa.array([None if t is None else t.motion_kind for t in truths], pa.string()),
        "gt_ground_z": pa.array([None if t is None else t.ground_z for t in truths], pa.float64()),
        "gt_contacts": frames_column([None if t is None else t.contacts for t in truths],
                                     NUM_REGIONS, pa.bool_()),
        "gt_artifacts": _artifacts_column(truths),
    }


def _table(columns: dict[str, pa.Array], schema: pa.Schema) -> pa.Table:
    return pa.Table.from_arrays([columns[f.name] for f in schema], schema=schema)


def motions_to_table(motions: Sequence[HumanMotion]) -> pa.Table:
    """Human-motion table (:data:`pipeline.io.schema.HUMAN_MOTION`), one row per clip."""
    columns = motion_columns(motions)
    columns["clip_id"] = pa.array([m.clip_id for m in motions], pa.string())
    return _table(columns, S.HUMAN_MOTION)


def table_to_motions(table: pa.Table, id_column: str = "clip_id") -> list[HumanMotion]:
    """Motions of a human-motion or curated-chunk table (the chunk id becomes the clip id)."""
    col = {name: table.column(name) for name in table.column_names}
    joints = frames_values(col["joints"], NUM_JOINTS * 3)
    feet = frames_values(col["foot_points"], NUM_REGIONS * POINTS_PER_REGION * 3)
    rot = frames_values(col["global_rot"], NUM_JOINTS * 4)
    transl = frames_values(col["smpl_transl"], 3)
    orient = frames_values(col["smpl_global_orient"], 3)
    pose = frames_values(col["smpl_body_pose"], 63)
    contacts = frames_values(col["gt_contacts"], NUM_REGIONS)
    plain = {k: col[k].to_pylist() for k in (id_column, "source_file", "fps", "source_fps",
                                             "body_model", "smpl_betas", "smpl_gender",
                                             "smpl_up_axis", "motion_kind", "gt_ground_z",
                                             "gt_artifacts", "sole")}
    out = []
    for i in range(table.num_rows):
        t = joints[i].shape[0]
        params = None
        if transl[i] is not None:
            betas = plain["smpl_betas"][i]
            params = SmplParams(transl[i].astype(np.float64), orient[i].astype(np.float64),
                                pose[i].reshape(t, 21, 3).astype(np.float64),
                                None if betas is None else np.asarray(betas, np.float64),
                                plain["smpl_gender"][i], plain["smpl_up_axis"][i])
        truth = None
        if plain["motion_kind"][i] is not None:
            truth = SyntheticTruth(
                plain["motion_kind"][i], plain["gt_ground_z"][i], contacts[i],
                tuple(ArtifactSpan(a["kind"], a["start"], a["stop"]) for a in plain["gt_artifacts"][i] or []))
        clip_joints = joints[i].reshape(t, NUM_JOINTS, 3)
        where = f"{plain['source_file'][i]}: row {plain[id_column][i]!r}"
        sole = _sole(plain["sole"][i], where)
        # a sole's points are derived by HumanMotion, which refuses a row with neither
        clip_feet = None if sole is not None or feet[i] is None else feet[i].reshape(t, NUM_REGIONS, POINTS_PER_REGION, 3)
        out.append(HumanMotion(
            clip_id=plain[id_column][i], source_file=plain["source_file"][i], fps=plain["fps"][i],
            source_fps=plain["source_fps"][i], joints=clip_joints, mesh_points=clip_feet, sole=sole,
            global_rot=None if rot[i] is None else rot[i].reshape(t, NUM_JOINTS, 4),
            params=params, body_model=plain["body_model"][i], truth=truth,
        ))
    return out


def _sole_offsets_column(chunks: Sequence[Chunk]) -> pa.Array:
    return pa.array([None if c.sole_offsets is None else c.sole_offsets.astype(np.float32) for c in chunks],
                    S.SOLE_OFFSETS.type)


def chunks_to_table(chunks: Sequence[tuple[Chunk, float]]) -> pa.Table:
    """Curated-chunk table (:data:`pipeline.io.schema.CURATED_CHUNK`) of (chunk, ground) pairs."""
    columns = motion_columns([c.motion for c, _ in chunks])
    columns.update({
        "sole_offsets_m": _sole_offsets_column([c for c, _ in chunks]),
        "chunk_id": pa.array([c.chunk_id for c, _ in chunks], pa.string()),
        "clip_id": pa.array([c.motion.clip_id for c, _ in chunks], pa.string()),
        "chunk_index": pa.array([c.index for c, _ in chunks], pa.int32()),
        "start_frame": pa.array([c.start for c, _ in chunks], pa.int32()),
        "ground_offset_m": pa.array([g for _, g in chunks], pa.float64()),
        "contact_scores": frames_column([c.scores for c, _ in chunks], NUM_REGIONS),
        "contacts": frames_column([c.labels for c, _ in chunks], NUM_REGIONS, pa.bool_()),
        "planted": frames_column([c.planted for c, _ in chunks], NUM_REGIONS, pa.bool_()),
    })
    return _table(columns, S.CURATED_CHUNK)


def chunk_report_table(chunks: Sequence[tuple[Chunk, float]]) -> pa.Table:
    """Chunk-report table (:data:`pipeline.io.schema.CHUNK_REPORT`): every chunk, kept or not,
    with its measured statistics and the verdict of each criterion."""
    motions = [c.motion for c, _ in chunks]
    columns: dict[str, pa.Array] = {
        "chunk_id": pa.array([c.chunk_id for c, _ in chunks], pa.string()),
        "clip_id": pa.array([m.clip_id for m in motions], pa.string()),
        "source_file": pa.array([m.source_file for m in motions], pa.string()),
        "chunk_index": pa.array([c.index for c, _ in chunks], pa.int32()),
        "start_frame": pa.array([c.start for c, _ in chunks], pa.int32()),
        "num_frames": pa.array([m.num_frames for m in motions], pa.int32()),
        "duration_s": pa.array([m.duration_s for m in motions], pa.float64()),
        "ground_offset_m": pa.array([g for _, g in chunks], pa.float64()),
        "sole_offsets_m": _sole_offsets_column([c for c, _ in chunks]),
        "kept": pa.array([c.kept for c, _ in chunks], pa.bool_()),
        "reject_reasons": pa.array([",".join(c.reasons) for c, _ in chunks], pa.string()),
        "motion_kind": pa.array([None if m.truth is None else m.truth.motion_kind for m in motions],
                                pa.string()),
        "gt_artifacts": _artifacts_column([m.truth for m in motions]),
    }
    for name in S.MEASURES:
        columns[name] = pa.array([c.measures[name] for c, _ in chunks], pa.float64())
    for name in CRITERIA:
        columns[f"pass_{name}"] = pa.array([c.passed[name] for c, _ in chunks], pa.bool_())
    return _table(columns, S.CHUNK_REPORT)


def skeleton_checks_table(motions: Sequence[HumanMotion]) -> pa.Table:
    """Skeleton-check table (:data:`pipeline.io.schema.SKELETON_CHECKS`): every finding of every
    motion, one row each."""
    rows = [{"clip_id": m.clip_id, "source_file": m.source_file, "check": f.check, "severity": f.severity,
             "value": float(f.value), "message": f.message} for m in motions for f in m.checks]
    return pa.Table.from_pylist(rows, schema=S.SKELETON_CHECKS) if rows else S.SKELETON_CHECKS.empty_table()


def rejects_table(rows: Iterable[dict[str, str]]) -> pa.Table:
    """Rejected-input table (:data:`pipeline.io.schema.REJECTS`)."""
    rows = list(rows)
    return pa.Table.from_pylist(rows, schema=S.REJECTS) if rows else S.REJECTS.empty_table()


def robot_motion_table(rows: Sequence[dict]) -> pa.Table:
    """Robot-motion table (:data:`pipeline.io.schema.ROBOT_MOTION`) from per-chunk dicts with
    the schema's columns (per-frame arrays as numpy arrays)."""
    columns: dict[str, pa.Array] = {
        name: pa.array([r[name] for r in rows], S.ROBOT_MOTION.field(name).type)
        for name in ("chunk_id", "clip_id", "source_file", "chunk_index", "start_frame", "method",
                     "fps", "num_frames", "joint_names")
    }
    columns["root_pos"] = frames_column([r["root_pos"] for r in rows], 3)
    columns["root_quat"] = frames_column([r["root_quat"] for r in rows], 4)
    columns["contacts"] = frames_column([r["contacts"] for r in rows], NUM_REGIONS, pa.bool_())
    joints = [np.asarray(r["joint_pos"], np.float32) for r in rows]
    widths = {j.shape[1] for j in joints}
    if len(widths) > 1:
        raise ValueError(f"one robot per table: joint counts {sorted(widths)}")
    width = widths.pop() if widths else 0
    frames = sum(len(j) for j in joints)
    flat = np.concatenate([j.reshape(-1) for j in joints]) if joints else np.zeros(0, np.float32)
    inner = pa.ListArray.from_arrays(pa.array((np.arange(frames + 1) * width).astype(np.int32)),
                                     pa.array(flat))
    outer = np.concatenate([[0], np.cumsum([len(j) for j in joints])]).astype(np.int32)
    columns["joint_pos"] = pa.ListArray.from_arrays(pa.array(outer), inner)
    return _table(columns, S.ROBOT_MOTION)


def retarget_metrics_table(rows: Sequence[dict]) -> pa.Table:
    """Per-chunk retargeting quality (:data:`pipeline.io.schema.RETARGET_METRICS`)."""
    return pa.Table.from_pylist(list(rows), schema=S.RETARGET_METRICS) if rows else \
        S.RETARGET_METRICS.empty_table()


def retarget_frames_table(rows: Sequence[dict]) -> pa.Table:
    """Per-frame retargeting quality (:data:`pipeline.io.schema.RETARGET_FRAMES`) from dicts with
    ``chunk_id``, ``clip_id``, ``method`` and ``frames`` (a
    :class:`pipeline.retarget.metrics.FrameQuality`)."""
    columns: dict[str, pa.Array] = {
        "chunk_id": pa.array([r["chunk_id"] for r in rows], pa.string()),
        "clip_id": pa.array([r["clip_id"] for r in rows], pa.string()),
        "method": pa.array([r["method"] for r in rows], pa.string()),
        "fps": pa.array([r["frames"].fps for r in rows], pa.float64()),
        "num_frames": pa.array([len(r["frames"].contacts) for r in rows], pa.int32()),
    }
    for field in S.RETARGET_FRAMES:
        if field.name not in columns:
            width = field.type.value_type.list_size
            values = [getattr(r["frames"], field.name).reshape(-1, width) for r in rows]
            columns[field.name] = frames_column(values, width, field.type.value_type.value_type)
    return _table(columns, S.RETARGET_FRAMES)
