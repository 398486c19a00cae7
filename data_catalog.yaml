# Data catalog: the single source of truth for every dataset the pipeline reads or writes.
#
# Each entry: path (relative to the repository root), format, schema and schema version for
# tables, licence, and for sources the reader and its options. Paths may use the roots below and
# environment variables (OmegaConf interpolation, e.g. ${oc.env:PHUMA_SHARED,../shared}); stages
# take every path from here. Tables are hive-partitioned: <path>/source=<name>/part-NNNNN.parquet.
# Each dataset profile (`dataset=synthetic | shared | ...`) writes its own tree under data/<profile>,
# so switching profiles never mixes one profile's partitions into another's.
#
# Hydra composes this file into the config as `catalog` (conf/catalog/data_catalog.yaml is a
# link to it), so `python -m stages.<stage> catalog.roots.shared=/my/data` works too.
roots:
  shared: ${oc.env:PHUMA_SHARED,../shared}
  data: data/${...dataset}        # one tree per dataset profile (data/synthetic, data/shared, ...)
  metrics: metrics

datasets:
  # ---------------------------------------------------------------- sources (inputs)
  synthetic:
    description: Procedural human motions with ground truth (the embedded default data).
    path: pipeline/synthetic            # the generator is the data
    format: procedural
    license: Apache-2.0 (this project)
    read: {reader: synthetic}
  cmu_bvh:
    description: CMU mocap BVH conversions (3dsMax- and MotionBuilder-friendly joint names).
    path: ${...roots.shared}/motions/cmu_bvh
    format: bvh
    license: CMU Graphics Lab Motion Capture Database terms (research and products; no resale)
    read: {reader: bvh, skeleton_map: auto}
  cmu_asfamc:
    description: CMU mocap in the original Acclaim ASF/AMC format (120 Hz).
    path: ${...roots.shared}/motions/cmu_asfamc
    format: asf_amc
    license: CMU Graphics Lab Motion Capture Database terms (research and products; no resale)
    read: {reader: asf_amc, skeleton_map: auto, fps: 120}
  phuma_smplx:
    description: SMPL-X parameters in the PHUMA layout (N, 69), Y-up, 30 fps.
    path: ${...roots.shared}/motions/phuma_smplx
    format: smplx_params
    license: research use only (motion derived from a research dataset)
    read: {reader: smpl_params, fps: 30}
  humanml3d:
    description: HumanML3D SMPL joint positions (T, 22, 3), Y-up, 20 fps.
    path: ${...roots.shared}/motions/humanml3d
    format: joint_array
    license: research use only (AMASS-derived)
    read: {reader: joint_array, skeleton_map: smpl22, fps: 20}
  holosoma_climb:
    description: holosoma climbing mocap (T, 53, 3), Z-up, 120 Hz (inferred).
    path: ${...roots.shared}/motions/holosoma_climb
    format: joint_array
    license: Apache-2.0 (holosoma-retargeting 0.1.0)
    read: {reader: joint_array, skeleton_map: holosoma_mocap, fps: 120}
    # the person climbs boxes and stands on them most of each clip: the ground is the floor
    # under them, not the majority level (pipeline/curation/ground.py)
    curation: {ground_level: lowest}

  # ---------------------------------------------------------------- robots
  # A robot's model: its MJCF (path) and the folder that holds the MJCF and every file it includes
  # or loads (model_dir), which robot_model@<robot> depends on (it refuses a model with a file
  # outside it: DVC would not see that file's edits).
  robot_g1:
    description: Unitree G1, 23 DoF (wrist joints removed), MJCF with meshes.
    model_dir: ${...roots.shared}/robots/g1
    path: ${.model_dir}/custom.xml
    format: mjcf
    license: Apache-2.0 (PHUMA repository); meshes by Unitree
  robot_g1_29dof:
    description: Unitree G1, all 29 DoF, as mjlab trains it (mjlab 1.6.0 g1.xml; no actuators, no heel/toe bodies).
    model_dir: ${...roots.shared}/robots/g1_29dof
    path: ${.model_dir}/g1.xml
    format: mjcf
    license: Apache-2.0 (mjlab); meshes by Unitree
  robot_h1_2:
    description: Unitree H1-2 without hands, 27 DoF, MJCF with meshes.
    model_dir: ${...roots.shared}/robots/h1_2
    path: ${.model_dir}/custom.xml
    format: mjcf
    license: Apache-2.0 (PHUMA repository); meshes by Unitree

  # ---------------------------------------------------------------- pipeline tables (outputs)
  settings:
    description: A fingerprint of the resolved settings of every robot (robot=<name>.json) and of the configured sources (sources.json) and the readers they use (readers.json); the stages read their settings from the composed configuration and depend on these files rather than declaring the settings as DVC parameters (stages/settings.py says why).
    path: ${...roots.data}/settings
    format: json
    license: Apache-2.0 (this project)
  train_settings:
    description: The same fingerprint of the training settings, train.robots left out (training.json, without the evaluation settings; evaluation.json, train.evaluation), apart from the robots' and sources' so that a training setting does not rerun the stages over every robot.
    path: ${...roots.data}/train_settings
    format: json
    license: Apache-2.0 (this project)
  human_motion:
    description: Canonical human motion, one row per clip (ingest output).
    path: ${...roots.data}/human_motion
    format: parquet
    schema: human_motion
    schema_version: 2
    license: inherits the source's
  skeleton_checks:
    description: What the skeleton checks found and calibrated for every clip of a positional source (one row per clip and check).
    path: ${...roots.data}/skeleton_checks
    format: parquet
    schema: skeleton_checks
    schema_version: 1
    license: inherits the source's
  ingest_rejects:
    description: Input files the ingest stage rejected, with the reason.
    path: ${...roots.data}/rejects/ingest
    format: parquet
    schema: rejects
    schema_version: 1
    license: inherits the source's
  curated_chunks:
    description: Curated 4 s chunks that passed all filters, one row per chunk.
    path: ${...roots.data}/curated
    format: parquet
    schema: curated_chunk
    schema_version: 4
    license: inherits the source's
  chunk_report:
    description: Every chunk, kept or rejected, with measured values and pass/fail per criterion.
    path: ${...roots.data}/chunk_report
    format: parquet
    schema: chunk_report
    schema_version: 2
    license: inherits the source's
  curate_rejects:
    description: Clips the curation stage could not process, with the reason.
    path: ${...roots.data}/rejects/curate
    format: parquet
    schema: rejects
    schema_version: 1
    license: inherits the source's
  curation_stats:
    description: Per-source curation statistics (inputs of metrics/curation.json).
    path: ${...roots.data}/curation_stats
    format: json
    license: inherits the source's
  curation_metrics:
    description: Curation summary per source (clips, hours, chunks, kept, rejections).
    path: ${...roots.metrics}/curation.json
    format: json
    license: inherits the source's
  robot_models:
    description: The fingerprint of each robot's MuJoCo model (robot=<name>/xml.json, the sha256 of the MJCF and its includes; robot=<name>/assets.json, of its mesh, skin, height-field and texture files); the shape fit, retargeting, export and motion library depend on the first, training, evaluation and the previews on both (stages/robot_model.py).
    path: ${...roots.data}/robot_models
    format: json
    license: Apache-2.0 (this project)
  body_shape:
    description: Human body fitted to each robot's proportions (SINK shape adaptation), per robot.
    path: ${...roots.data}/shape
    format: json
    license: inherits the robot's
  retargeted:
    description: PhySINK robot motion, one row per chunk (hive partitions robot=/source=).
    path: ${...roots.data}/retargeted
    format: parquet
    schema: robot_motion
    schema_version: 1
    license: inherits the source's and the robot's
  retarget_clip_metrics:
    description: Per-chunk retargeting quality of every method (hive partitions robot=/source=).
    path: ${...roots.data}/retarget_metrics
    format: parquet
    schema: retarget_metrics
    schema_version: 6
    license: inherits the source's
  retarget_frames:
    description: Per-frame quality of the dataset method's chunks (foot heights and speeds of the adapted human and the robot, labels, the frames each metric counts as failing; hive partitions robot=/source=).
    path: ${...roots.data}/retarget_frames
    format: parquet
    schema: retarget_frames
    schema_version: 1
    license: inherits the source's
  retarget_rejects:
    description: Chunks the retargeting stage could not process, with the reason.
    path: ${...roots.data}/rejects/retarget
    format: parquet
    schema: rejects
    schema_version: 1
    license: inherits the source's
  retarget_stats:
    description: Per robot and source aggregates (inputs of metrics/retarget_quality.json).
    path: ${...roots.data}/retarget_stats
    format: json
    license: inherits the source's
  retarget_quality:
    description: Retargeting quality per robot and method (the paper's Table 2 metrics).
    path: ${...roots.metrics}/retarget_quality.json
    format: json
    license: inherits the source's
  timings:
    description: Wall-clock figures of the stages that measure them (solver and training seconds, frames/s per core); no stage depends on them, so a rerun that changes only a timing reruns nothing else.
    path: ${...roots.metrics}/timing
    format: json

  # ---------------------------------------------------------------- policy learning (outputs)
  motion_library:
    description: Reference motions of each trained robot at the control rate (MuJoCo kinematics).
    path: ${...roots.data}/motion_library
    format: npz
  motion_clips:
    description: Clips of each motion library with their split and motion category.
    path: ${...roots.data}/motion_clips
    format: parquet
    schema: motion_clips
    schema_version: 1
  policies:
    description: Trained checkpoints (rsl-rl state dicts) of the teacher and the student.
    path: ${...roots.data}/policies
    format: torch
  training_curves:
    path: ${...roots.data}/training_curves
    format: parquet
    schema: training_curve
    schema_version: 1
  training_stats:
    description: Per policy, the learning probe before and after training and the environment steps.
    path: ${...roots.data}/training_stats
    format: json
  tracking_clips:
    description: Per-clip tracking results of every policy on every test set, one row per success threshold.
    path: ${...roots.data}/tracking
    format: parquet
    schema: tracking
    schema_version: 2
  tracking_stats:
    path: ${...roots.data}/tracking_stats
    format: json
  tracking_metrics:
    path: ${...roots.metrics}/tracking.json
    format: json

  exports:
    description: The retargeted dataset in trainers' formats (mjlab, holosoma, BeyondMimic CSV, ProtoMotions, GMR, PHUMA), one folder per robot and format with a manifest.
    path: ${...roots.data}/exports
    format: mixed
    license: inherits the source's and the robot's

  # ---------------------------------------------------------------- looking at the results
  previews:
    description: GIFs of a few retargeted chunks per source and robot (MuJoCo offscreen rendering).
    path: ${...roots.data}/previews
    format: gif
  report:
    description: The static HTML report built from the metrics and tables.
    path: ${...roots.data}/report
    format: html
