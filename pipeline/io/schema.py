"""Versioned Arrow schemas of every table the pipeline writes (one per stage boundary).

Each schema carries ``phuma.schema`` and ``phuma.schema_version`` in its metadata; every file
is checked against its schema when written and when read (:func:`check_schema`). Per-frame
arrays are stored one row per clip or chunk as ``list<fixed_size_list<float32, n>>`` (frames x
values of one frame, C order), so ``np.stack(df.joints[i]).reshape(-1, 22, 3)`` recovers them.
A positional source's foot points are not stored: its ``sole`` column gives them from the joints
(``pipeline.io.tables.table_to_motions`` derives them; ``foot_points`` is null in such rows).
The ``source`` (and later ``robot``) columns are hive partitions (``source=<name>/``), not
stored in the files.

Frames and units everywhere: Z-up, metres, radians; quaternions wxyz; the four foot regions in
the order left heel, left toe, right heel, right toe.
"""

from __future__ import annotations

import dataclasses

import pyarrow as pa

from pipeline.curation.criteria import CRITERIA
from pipeline.foot_geometry import SoleModel
from pipeline.skeleton import NUM_JOINTS, NUM_REGIONS, POINTS_PER_REGION

HUMAN_MOTION_VERSION = 2
CURATED_CHUNK_VERSION = 4
CHUNK_REPORT_VERSION = 2
REJECTS_VERSION = 1
ROBOT_MOTION_VERSION = 1
RETARGET_METRICS_VERSION = 6
MOTION_CLIPS_VERSION = 1
TRACKING_VERSION = 2
TRAINING_CURVE_VERSION = 1
SKELETON_CHECKS_VERSION = 1
RETARGET_FRAMES_VERSION = 1


def frames_of(width: int, value: pa.DataType = pa.float32()) -> pa.DataType:
    """Type of a per-frame array column: a list (frames) of fixed-size lists (values)."""
    return pa.list_(pa.list_(value, width))


_ARTIFACT = pa.struct([("kind", pa.string()), ("start", pa.int32()), ("stop", pa.int32())])

#: A positional source's sole (pipeline.foot_geometry.Sole): the sole model's fields (m, deg,
#: m/s, frames), each foot's flat pitch (rad; left, right) and the offset each region's points
#: are moved down by (m; LH, LT, RH, RT; 0 where not calibrated: ``sole_offsets_m`` of a chunk
#: says what the calibration measured, NaN for too few stances). Its foot points are
#: ``Sole.points(joints)``, derived on read (pipeline.io.tables.table_to_motions); null for
#: body-model sources.
SOLE = pa.field("sole", pa.struct(
    [pa.field(f.name, pa.int32() if f.type in ("int", int) else pa.float64(), nullable=False)
     for f in dataclasses.fields(SoleModel)]
    # plain lists (2 and 4 values): Parquet does not read fixed-size lists back under a null struct
    + [pa.field("flat_pitch_rad", pa.list_(pa.float64()), nullable=False),
       pa.field("offsets_m", pa.list_(pa.float64()), nullable=False)]))

#: Columns of one canonical human motion (shared by clips and chunks).
MOTION_FIELDS: list[pa.Field] = [
    pa.field("source_file", pa.string(), nullable=False),
    pa.field("fps", pa.float64(), nullable=False),
    pa.field("source_fps", pa.float64(), nullable=False),
    pa.field("num_frames", pa.int32(), nullable=False),
    pa.field("joints", frames_of(NUM_JOINTS * 3), nullable=False),
    # mesh vertices (body-model sources); null where the clip's sole gives them
    pa.field("foot_points", frames_of(NUM_REGIONS * POINTS_PER_REGION * 3)),
    SOLE,
    pa.field("global_rot", frames_of(NUM_JOINTS * 4)),
    pa.field("body_model", pa.string()),
    pa.field("smpl_transl", frames_of(3)),
    pa.field("smpl_global_orient", frames_of(3)),
    pa.field("smpl_body_pose", frames_of(63)),
    pa.field("smpl_betas", pa.list_(pa.float32())),
    pa.field("smpl_gender", pa.string()),
    pa.field("smpl_up_axis", pa.string()),
    pa.field("motion_kind", pa.string()),
    pa.field("gt_ground_z", pa.float64()),
    pa.field("gt_contacts", frames_of(NUM_REGIONS, pa.bool_())),
    pa.field("gt_artifacts", pa.list_(_ARTIFACT)),
]


def _schema(name: str, version: int, fields: list[pa.Field]) -> pa.Schema:
    return pa.schema(fields, metadata={"phuma.schema": name, "phuma.schema_version": str(version)})


HUMAN_MOTION = _schema("human_motion", HUMAN_MOTION_VERSION, [
    pa.field("clip_id", pa.string(), nullable=False), *MOTION_FIELDS,
])

#: How far curation's sole calibration moved each region's foot points down (m; LH, LT, RH, RT;
#: pipeline.curation.sole_calibration): NaN for a region with too few stances to calibrate,
#: null for a clip not calibrated (mesh vertices, or calibration disabled).
SOLE_OFFSETS = pa.field("sole_offsets_m", pa.list_(pa.float32(), NUM_REGIONS))

CURATED_CHUNK = _schema("curated_chunk", CURATED_CHUNK_VERSION, [
    pa.field("chunk_id", pa.string(), nullable=False),
    pa.field("clip_id", pa.string(), nullable=False),
    pa.field("chunk_index", pa.int32(), nullable=False),
    pa.field("start_frame", pa.int32(), nullable=False),
    pa.field("ground_offset_m", pa.float64(), nullable=False),
    SOLE_OFFSETS,
    *MOTION_FIELDS,
    pa.field("contact_scores", frames_of(NUM_REGIONS), nullable=False),
    pa.field("contacts", frames_of(NUM_REGIONS, pa.bool_()), nullable=False),  # planted, by the sole model
    # planted, from the joints alone (pipeline.curation.planted): the independent reference
    pa.field("planted", frames_of(NUM_REGIONS, pa.bool_()), nullable=False),
])

#: Measured statistics of each chunk (see :mod:`pipeline.curation.criteria`).
MEASURES = CRITERIA + ("foot_skating", "contact_fraction")

CHUNK_REPORT = _schema("chunk_report", CHUNK_REPORT_VERSION, [
    pa.field("chunk_id", pa.string(), nullable=False),
    pa.field("clip_id", pa.string(), nullable=False),
    pa.field("source_file", pa.string(), nullable=False),
    pa.field("chunk_index", pa.int32(), nullable=False),
    pa.field("start_frame", pa.int32(), nullable=False),
    pa.field("num_frames", pa.int32(), nullable=False),
    pa.field("duration_s", pa.float64(), nullable=False),
    pa.field("ground_offset_m", pa.float64(), nullable=False),
    SOLE_OFFSETS,
    *[pa.field(m, pa.float64(), nullable=False) for m in MEASURES],
    *[pa.field(f"pass_{c}", pa.bool_(), nullable=False) for c in CRITERIA],
    pa.field("kept", pa.bool_(), nullable=False),
    pa.field("reject_reasons", pa.string(), nullable=False),
    pa.field("motion_kind", pa.string()),
    pa.field("gt_artifacts", pa.list_(_ARTIFACT)),
])

#: What the skeleton checks found for each clip of a positional source, one row per check
#: (pipeline.readers.skeleton_checks); severity ok | warning | calibrated (refused clips are rejects).
SKELETON_CHECKS = _schema("skeleton_checks", SKELETON_CHECKS_VERSION, [
    pa.field("clip_id", pa.string(), nullable=False),
    pa.field("source_file", pa.string(), nullable=False),
    pa.field("check", pa.string(), nullable=False),
    pa.field("severity", pa.string(), nullable=False),
    pa.field("value", pa.float64(), nullable=False),
    pa.field("message", pa.string(), nullable=False),
])

REJECTS = _schema("rejects", REJECTS_VERSION, [
    pa.field("source_file", pa.string(), nullable=False),
    pa.field("stage", pa.string(), nullable=False),
    pa.field("error_type", pa.string(), nullable=False),
    pa.field("problem", pa.string(), nullable=False),
])

ROBOT_MOTION = _schema("robot_motion", ROBOT_MOTION_VERSION, [
    pa.field("chunk_id", pa.string(), nullable=False),
    pa.field("clip_id", pa.string(), nullable=False),
    pa.field("source_file", pa.string(), nullable=False),
    pa.field("chunk_index", pa.int32(), nullable=False),
    pa.field("start_frame", pa.int32(), nullable=False),
    pa.field("method", pa.string(), nullable=False),
    pa.field("fps", pa.float64(), nullable=False),
    pa.field("num_frames", pa.int32(), nullable=False),
    pa.field("root_pos", frames_of(3), nullable=False),      # pelvis position, world, m
    pa.field("root_quat", frames_of(4), nullable=False),     # pelvis orientation, wxyz
    pa.field("joint_pos", pa.list_(pa.list_(pa.float32())), nullable=False),  # rad, joint_names order
    pa.field("joint_names", pa.list_(pa.string()), nullable=False),
    pa.field("contacts", frames_of(NUM_REGIONS, pa.bool_()), nullable=False),  # the human's labels
])

#: Per-chunk quality columns (see :mod:`pipeline.retarget.metrics`).
QUALITY = ("motion_fidelity", "joint_feasibility", "non_floating", "non_penetration",
           "non_skating", "non_skating_all_contact", "non_floating_planted", "non_penetration_planted",
           "non_skating_planted", "mpjpe_cm", "mpjpe_root_relative_cm", "orientation_error_deg",
           "link_orientation_error_deg", "joint_jerk", "root_jerk")

RETARGET_METRICS = _schema("retarget_metrics", RETARGET_METRICS_VERSION, [
    pa.field("chunk_id", pa.string(), nullable=False),
    pa.field("clip_id", pa.string(), nullable=False),
    pa.field("method", pa.string(), nullable=False),
    pa.field("failed", pa.bool_(), nullable=False),  # the method could not retarget the chunk
    pa.field("frames", pa.int32(), nullable=False),
    pa.field("contact_pairs", pa.int32(), nullable=False),
    pa.field("skating_pairs", pa.int32(), nullable=False),
    pa.field("planted_pairs", pa.int32(), nullable=False),  # independent planted (frame, region) pairs
    *[pa.field(q, pa.float64()) for q in QUALITY],
    # per keypoint and per bone in the robot's configured order, means over the chunk's frames
    # (cm, degrees; null where the method failed): what the mean errors above are made of
    pa.field("keypoint_error_cm", pa.list_(pa.float64())),
    pa.field("bone_angle_deg", pa.list_(pa.float64())),
    pa.field("iterations", pa.int32(), nullable=False),  # solver iterations (deterministic)
    pa.field("speed_projection_rad", pa.float64(), nullable=False),  # largest joint change by the final speed projection
    pa.field("boosted_contacts", pa.int32(), nullable=False),  # contact pairs whose ground weight the contact continuation boosted
])

#: Per-frame quality of the dataset method's chunks (pipeline.retarget.metrics.FrameQuality): foot
#: heights above the ground and horizontal speeds (m, m/s) of the adapted human and of the robot,
#: the labels, and the frames (or frame, region pairs) each headline metric counts as failing.
RETARGET_FRAMES = _schema("retarget_frames", RETARGET_FRAMES_VERSION, [
    pa.field("chunk_id", pa.string(), nullable=False),
    pa.field("clip_id", pa.string(), nullable=False),
    pa.field("method", pa.string(), nullable=False),
    pa.field("fps", pa.float64(), nullable=False),
    pa.field("num_frames", pa.int32(), nullable=False),
    pa.field("keypoint_error_m", frames_of(1), nullable=False),
    pa.field("orientation_error_deg", frames_of(1), nullable=False),
    *[pa.field(name, frames_of(NUM_REGIONS), nullable=False)
      for name in ("human_foot_height", "human_foot_speed", "robot_foot_height", "robot_foot_speed")],
    pa.field("contacts", frames_of(NUM_REGIONS, pa.bool_()), nullable=False),
    pa.field("planted", frames_of(NUM_REGIONS, pa.bool_()), nullable=False),
    pa.field("fidelity_fails", frames_of(1, pa.bool_()), nullable=False),
    pa.field("feasibility_fails", frames_of(1, pa.bool_()), nullable=False),
    *[pa.field(f"{name}_fails", frames_of(NUM_REGIONS, pa.bool_()), nullable=False)
      for name in ("floating", "penetration", "skating")],
])

#: Clips of a robot's motion library: split (train | held_out | test_source), motion category
#: (stationary | angular | vertical | horizontal) and the features that decided it.
MOTION_CLIPS = _schema("motion_clips", MOTION_CLIPS_VERSION, [
    pa.field("chunk_id", pa.string(), nullable=False),
    pa.field("clip_id", pa.string(), nullable=False),
    pa.field("clip_source", pa.string(), nullable=False),
    pa.field("split", pa.string(), nullable=False),
    pa.field("category", pa.string(), nullable=False),
    pa.field("frames", pa.int32(), nullable=False),  # at the control rate
    pa.field("seconds", pa.float64(), nullable=False),
    pa.field("horizontal_speed", pa.float64(), nullable=False),  # m/s
    pa.field("vertical_range", pa.float64(), nullable=False),  # m
    pa.field("yaw_change_deg", pa.float64(), nullable=False),
    pa.field("tilt_range_deg", pa.float64(), nullable=False),
    pa.field("foot_lift", pa.float64(), nullable=False),  # m
])

#: Per-clip tracking results of one policy on one test set (pipeline.learning.evaluate), one row per
#: clip and success threshold (a long table: any ``train.evaluation.thresholds`` fit it).
TRACKING = _schema("tracking", TRACKING_VERSION, [
    pa.field("policy", pa.string(), nullable=False),
    pa.field("test_set", pa.string(), nullable=False),
    pa.field("chunk_id", pa.string(), nullable=False),
    pa.field("clip_id", pa.string(), nullable=False),
    pa.field("clip_source", pa.string(), nullable=False),
    pa.field("split", pa.string(), nullable=False),
    pa.field("category", pa.string(), nullable=False),
    pa.field("criterion", pa.string(), nullable=False),  # body | pelvis
    pa.field("clip_steps", pa.int32(), nullable=False),
    pa.field("evaluated_steps", pa.int32(), nullable=False),
    pa.field("body_error_mean", pa.float64(), nullable=False),  # m
    pa.field("body_error_max", pa.float64(), nullable=False),
    pa.field("pelvis_error_mean", pa.float64(), nullable=False),
    pa.field("pelvis_error_max", pa.float64(), nullable=False),
    pa.field("threshold_m", pa.float64(), nullable=False),
    pa.field("failure_step", pa.int32(), nullable=False),  # first step at or over the threshold; -1: never
    pa.field("success", pa.bool_(), nullable=False),
])

#: Per training iteration of one policy: the episodes that ended in it.
TRAINING_CURVE = _schema("training_curve", TRAINING_CURVE_VERSION, [
    pa.field("policy", pa.string(), nullable=False),
    pa.field("iteration", pa.int64(), nullable=False),
    pa.field("episodes", pa.int64(), nullable=False),
    pa.field("mean_episode_return", pa.float64(), nullable=False),
    pa.field("mean_episode_length", pa.float64(), nullable=False),  # control steps
    pa.field("lost_fraction", pa.float64(), nullable=False),
])

SCHEMAS = {s.metadata[b"phuma.schema"].decode(): s for s in (
    HUMAN_MOTION, CURATED_CHUNK, CHUNK_REPORT, REJECTS, ROBOT_MOTION, RETARGET_METRICS, MOTION_CLIPS,
    TRACKING, TRAINING_CURVE, SKELETON_CHECKS, RETARGET_FRAMES)}


class SchemaError(ValueError):
    pass


def check_schema(schema: pa.Schema, expected: pa.Schema, where: str) -> None:
    """Raise :class:`SchemaError` unless ``schema`` has exactly the expected fields and version."""
    meta = schema.metadata or {}
    want = expected.metadata
    if meta.get(b"phuma.schema") != want[b"phuma.schema"] or \
            meta.get(b"phuma.schema_version") != want[b"phuma.schema_version"]:
        raise SchemaError(f"{where}: schema {meta.get(b'phuma.schema')!r} version "
                          f"{meta.get(b'phuma.schema_version')!r}, expected "
                          f"{want[b'phuma.schema']!r} version {want[b'phuma.schema_version']!r}")
    got = [(f.name, f.type) for f in schema if f.name not in ("source", "robot")]
    exp = [(f.name, f.type) for f in expected]
    if got != exp:
        raise SchemaError(f"{where}: columns {got} differ from schema {expected.metadata[b'phuma.schema']!r} "
                          f"{exp}")
