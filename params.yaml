catalog:
  roots:
    shared: ../shared
    data: data
    metrics: metrics
  datasets:
    synthetic:
      description: Procedural human motions with ground truth (the embedded default
        data).
      path: pipeline/synthetic
      format: procedural
      license: Apache-2.0 (this project)
      read:
        reader: synthetic
    cmu_bvh:
      description: CMU mocap BVH conversions (3dsMax- and MotionBuilder-friendly joint
        names).
      path: ../shared/motions/cmu_bvh
      format: bvh
      license: CMU Graphics Lab Motion Capture Database terms (research and products;
        no resale)
      read:
        reader: bvh
        skeleton_map: auto
    cmu_asfamc:
      description: CMU mocap in the original Acclaim ASF/AMC format (120 Hz).
      path: ../shared/motions/cmu_asfamc
      format: asf_amc
      license: CMU Graphics Lab Motion Capture Database terms (research and products;
        no resale)
      read:
        reader: asf_amc
        skeleton_map: auto
        fps: 120
    phuma_smplx:
      description: SMPL-X parameters in the PHUMA layout (N, 69), Y-up, 30 fps.
      path: ../shared/motions/phuma_smplx
      format: smplx_params
      license: research use only (motion derived from a research dataset)
      read:
        reader: smpl_params
        fps: 30
    humanml3d:
      description: HumanML3D SMPL joint positions (T, 22, 3), Y-up, 20 fps.
      path: ../shared/motions/humanml3d
      format: joint_array
      license: research use only (AMASS-derived)
      read:
        reader: joint_array
        skeleton_map: smpl22
        fps: 20
    holosoma_climb:
      description: holosoma climbing mocap (T, 53, 3), Z-up, 120 Hz (inferred).
      path: ../shared/motions/holosoma_climb
      format: joint_array
      license: Apache-2.0 (holosoma-retargeting 0.1.0)
      read:
        reader: joint_array
        skeleton_map: holosoma_mocap
        fps: 120
    human_motion:
      description: Canonical human motion, one row per clip (ingest output).
      path: data/human_motion
      format: parquet
      schema: human_motion
      schema_version: 1
      license: inherits the source's
    ingest_rejects:
      description: Input files the ingest stage rejected, with the reason.
      path: data/rejects/ingest
      format: parquet
      schema: rejects
      schema_version: 1
      license: inherits the source's
    curated_chunks:
      description: Curated 4 s chunks that passed all filters, one row per chunk.
      path: data/curated
      format: parquet
      schema: curated_chunk
      schema_version: 1
      license: inherits the source's
    chunk_report:
      description: Every chunk, kept or rejected, with measured values and pass/fail
        per criterion.
      path: data/chunk_report
      format: parquet
      schema: chunk_report
      schema_version: 1
      license: inherits the source's
    curate_rejects:
      description: Clips the curation stage could not process, with the reason.
      path: data/rejects/curate
      format: parquet
      schema: rejects
      schema_version: 1
      license: inherits the source's
    curation_stats:
      description: Per-source curation statistics (inputs of metrics/curation.json).
      path: data/curation_stats
      format: json
      license: inherits the source's
    curation_metrics:
      description: Curation summary per source (clips, hours, chunks, kept, rejections).
      path: metrics/curation.json
      format: json
      license: inherits the source's
sources:
  synthetic:
    generator:
      seed: 0
      clips_per_kind: 4
      kinds:
      - walk
      - run
      - turn
      - jump
      - squat
      - kick
      - reach
      - stand
      duration_s:
      - 16.0
      - 24.0
      fps: 30.0
      scale:
      - 0.9
      - 1.1
      ground_offset:
      - -0.05
      - 0.05
      artifact_every: 2
      artifacts:
      - jitter
      - float
      - penetrate
      - imbalance
      - skate
      - height_offset
      artifact_duration_s: 7.0
      magnitudes:
        jitter_root: 0.05
        jitter_joint: 0.015
        float_height:
        - 0.1
        - 0.2
        penetrate_depth:
        - 0.18
        - 0.3
        imbalance_shift:
        - 0.18
        - 0.28
        skate_amplitude: 0.1
        skate_frequency: 0.8
        height_offset:
        - 0.2
        - 0.5
        ramp_s: 0.25
      sole:
        ankle_height: 0.08
    catalog: synthetic
    path: pipeline/synthetic
    read:
      reader: synthetic
dataset: synthetic
curation:
  filter:
    root_cutoff_hz: 3.0
    pose_cutoff_hz: 6.0
    order: 4
    min_frames: 15
  ground_band: 0.025
  contact:
    band: 0.025
    min_score: 0.5
    height_tolerance: 0.01
  chunking:
    seconds: 4.0
    overlap_s: 0.5
    min_s: 1.0
  thresholds:
    root_jerk_max: 50.0
    foot_contact_min: 0.6
    pelvis_height_min: 0.6
    pelvis_height_max: 1.5
    pelvis_bos_max: 0.06
    spine1_bos_max: 0.11
body_model:
  name: anny
  model_dir: null
parallel:
  workers: 2
  scheduler_address: null
  memory_limit: auto
  progress: true
source: null
ingest:
  target_fps: 30.0
  min_fps: 10.0
  max_fps: 1000.0
  clips_per_shard: 8
  skeleton_map_dirs:
  - conf/skeletons
