catalog:
  roots:
    shared: ../shared
    data: data/synthetic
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
      curation:
        ground_level: lowest
    robot_g1:
      description: Unitree G1, 23 DoF (wrist joints removed), MJCF with meshes.
      model_dir: ../shared/robots/g1
      path: ../shared/robots/g1/custom.xml
      format: mjcf
      license: Apache-2.0 (PHUMA repository); meshes by Unitree
    robot_g1_29dof:
      description: Unitree G1, all 29 DoF, as mjlab trains it (mjlab 1.6.0 g1.xml;
        no actuators, no heel/toe bodies).
      model_dir: ../shared/robots/g1_29dof
      path: ../shared/robots/g1_29dof/g1.xml
      format: mjcf
      license: Apache-2.0 (mjlab); meshes by Unitree
    robot_h1_2:
      description: Unitree H1-2 without hands, 27 DoF, MJCF with meshes.
      model_dir: ../shared/robots/h1_2
      path: ../shared/robots/h1_2/custom.xml
      format: mjcf
      license: Apache-2.0 (PHUMA repository); meshes by Unitree
    settings:
      description: A fingerprint of the resolved settings of every robot (robot=<name>.json)
        and of the configured sources (sources.json) and the readers they use (readers.json);
        the stages read their settings from the composed configuration and depend
        on these files rather than declaring the settings as DVC parameters (stages/settings.py
        says why).
      path: data/synthetic/settings
      format: json
      license: Apache-2.0 (this project)
    train_settings:
      description: The same fingerprint of the training settings, train.robots left
        out (training.json, without the evaluation settings; evaluation.json, train.evaluation),
        apart from the robots' and sources' so that a training setting does not rerun
        the stages over every robot.
      path: data/synthetic/train_settings
      format: json
      license: Apache-2.0 (this project)
    human_motion:
      description: Canonical human motion, one row per clip (ingest output).
      path: data/synthetic/human_motion
      format: parquet
      schema: human_motion
      schema_version: 2
      license: inherits the source's
    skeleton_checks:
      description: What the skeleton checks found and calibrated for every clip of
        a positional source (one row per clip and check).
      path: data/synthetic/skeleton_checks
      format: parquet
      schema: skeleton_checks
      schema_version: 1
      license: inherits the source's
    ingest_rejects:
      description: Input files the ingest stage rejected, with the reason.
      path: data/synthetic/rejects/ingest
      format: parquet
      schema: rejects
      schema_version: 1
      license: inherits the source's
    curated_chunks:
      description: Curated 4 s chunks that passed all filters, one row per chunk.
      path: data/synthetic/curated
      format: parquet
      schema: curated_chunk
      schema_version: 4
      license: inherits the source's
    chunk_report:
      description: Every chunk, kept or rejected, with measured values and pass/fail
        per criterion.
      path: data/synthetic/chunk_report
      format: parquet
      schema: chunk_report
      schema_version: 2
      license: inherits the source's
    curate_rejects:
      description: Clips the curation stage could not process, with the reason.
      path: data/synthetic/rejects/curate
      format: parquet
      schema: rejects
      schema_version: 1
      license: inherits the source's
    curation_stats:
      description: Per-source curation statistics (inputs of metrics/curation.json).
      path: data/synthetic/curation_stats
      format: json
      license: inherits the source's
    curation_metrics:
      description: Curation summary per source (clips, hours, chunks, kept, rejections).
      path: metrics/curation.json
      format: json
      license: inherits the source's
    robot_models:
      description: The fingerprint of each robot's MuJoCo model (robot=<name>/xml.json,
        the sha256 of the MJCF and its includes; robot=<name>/assets.json, of its
        mesh, skin, height-field and texture files); the shape fit, retargeting, export
        and motion library depend on the first, training, evaluation and the previews
        on both (stages/robot_model.py).
      path: data/synthetic/robot_models
      format: json
      license: Apache-2.0 (this project)
    body_shape:
      description: Human body fitted to each robot's proportions (SINK shape adaptation),
        per robot.
      path: data/synthetic/shape
      format: json
      license: inherits the robot's
    retargeted:
      description: PhySINK robot motion, one row per chunk (hive partitions robot=/source=).
      path: data/synthetic/retargeted
      format: parquet
      schema: robot_motion
      schema_version: 1
      license: inherits the source's and the robot's
    retarget_clip_metrics:
      description: Per-chunk retargeting quality of every method (hive partitions
        robot=/source=).
      path: data/synthetic/retarget_metrics
      format: parquet
      schema: retarget_metrics
      schema_version: 6
      license: inherits the source's
    retarget_frames:
      description: Per-frame quality of the dataset method's chunks (foot heights
        and speeds of the adapted human and the robot, labels, the frames each metric
        counts as failing; hive partitions robot=/source=).
      path: data/synthetic/retarget_frames
      format: parquet
      schema: retarget_frames
      schema_version: 1
      license: inherits the source's
    retarget_rejects:
      description: Chunks the retargeting stage could not process, with the reason.
      path: data/synthetic/rejects/retarget
      format: parquet
      schema: rejects
      schema_version: 1
      license: inherits the source's
    retarget_stats:
      description: Per robot and source aggregates (inputs of metrics/retarget_quality.json).
      path: data/synthetic/retarget_stats
      format: json
      license: inherits the source's
    retarget_quality:
      description: Retargeting quality per robot and method (the paper's Table 2 metrics).
      path: metrics/retarget_quality.json
      format: json
      license: inherits the source's
    timings:
      description: Wall-clock figures of the stages that measure them (solver and
        training seconds, frames/s per core); no stage depends on them, so a rerun
        that changes only a timing reruns nothing else.
      path: metrics/timing
      format: json
    motion_library:
      description: Reference motions of each trained robot at the control rate (MuJoCo
        kinematics).
      path: data/synthetic/motion_library
      format: npz
    motion_clips:
      description: Clips of each motion library with their split and motion category.
      path: data/synthetic/motion_clips
      format: parquet
      schema: motion_clips
      schema_version: 1
    policies:
      description: Trained checkpoints (rsl-rl state dicts) of the teacher and the
        student.
      path: data/synthetic/policies
      format: torch
    training_curves:
      path: data/synthetic/training_curves
      format: parquet
      schema: training_curve
      schema_version: 1
    training_stats:
      description: Per policy, the learning probe before and after training and the
        environment steps.
      path: data/synthetic/training_stats
      format: json
    tracking_clips:
      description: Per-clip tracking results of every policy on every test set, one
        row per success threshold.
      path: data/synthetic/tracking
      format: parquet
      schema: tracking
      schema_version: 2
    tracking_stats:
      path: data/synthetic/tracking_stats
      format: json
    tracking_metrics:
      path: metrics/tracking.json
      format: json
    exports:
      description: The retargeted dataset in trainers' formats (mjlab, holosoma, BeyondMimic
        CSV, ProtoMotions, GMR, PHUMA), one folder per robot and format with a manifest.
      path: data/synthetic/exports
      format: mixed
      license: inherits the source's and the robot's
    previews:
      description: GIFs of a few retargeted chunks per source and robot (MuJoCo offscreen
        rendering).
      path: data/synthetic/previews
      format: gif
    report:
      description: The static HTML report built from the metrics and tables.
      path: data/synthetic/report
      format: html
sources:
  synthetic:
    generator:
      seed: 0
      clips_per_kind: 2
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
test_sources: []
curation:
  filter:
    root_cutoff_hz: 3.0
    pose_cutoff_hz: 6.0
    order: 4
    min_frames: 15
  ground_band: 0.025
  ground_level: majority
  contact:
    band: 0.025
    min_score: 0.5
    height_tolerance: 0.0175
    speed_max: 0.1
  sole_calibration:
    enabled: true
    window: 0.04
    max_shift: 0.03
    min_frames: 15
  planted:
    height_tolerance: 0.02
    speed_max: 0.1
    stance_percentile: 10.0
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
retarget:
  method: physink
  evaluate:
  - ik
  - sink
  - sink_feasibility
  - sink_feasibility_ground
  - physink
  max_eval_chunks: 24
  ground_band: 0.025
  stance_blend_s: null
  fidelity:
    keypoint: 1.0
    posture: 0.02
    bone_vector: 1.0
    bone_direction: 0.3
    smooth_root: 1.0
    smooth_rotation: 0.1
    smooth_joint: 0.02
  methods:
    sink: {}
    sink_feasibility:
      limits: true
      feasibility_velocity: 1000.0
    sink_feasibility_ground:
      limits: true
      feasibility_velocity: 1000.0
      ground: 100.0
    physink:
      limits: true
      twist: true
      feasibility_velocity: 1000.0
      ground: 100.0
      skate: 2000.0
      penetration: 100.0
  solver:
    max_iterations: 8
    frame_iterations: 2
    tolerance: 0.003
    predict_ratio: 0.97
    damping: 0.001
    irls_epsilon_m: 0.01
    skate_epsilon_m: 0.002
    max_retries: 8
    backtracks: 1
    max_step: 1.0
    hinge_margin: 0.1
    hinge_margin_m: 0.005
    ground_touch_m: 0.0175
    contact_rounds: 2
    contact_iterations: 2
    contact_slack_m: 0.0075
    contact_boost: 30.0
    pin_bounds: null
  ik:
    posture_cost: 0.01
    iterations: 4
    dt: 0.1
    damping: 0.001
    solver: daqp
body_model:
  name: anny
  model_dir: null
parallel:
  workers: 2
  scheduler_address: null
  memory_limit: auto
  progress: true
robots:
  g1:
    name: g1
    mjcf: ../shared/robots/g1/custom.xml
    model_dir: ../shared/robots/g1
    limit_factor: 0.98
    default_root_height: 0.785
    velocity_limits:
      default: 37.0
      left_hip_pitch_joint: 32.0
      left_hip_roll_joint: 32.0
      left_hip_yaw_joint: 32.0
      left_knee_joint: 20.0
      right_hip_pitch_joint: 32.0
      right_hip_roll_joint: 32.0
      right_hip_yaw_joint: 32.0
      right_knee_joint: 20.0
      waist_yaw_joint: 32.0
    default_pose:
      left_hip_pitch_joint: -0.15
      left_knee_joint: 0.3
      left_ankle_pitch_joint: -0.15
      right_hip_pitch_joint: -0.15
      right_knee_joint: 0.3
      right_ankle_pitch_joint: -0.15
      left_elbow_joint: 0.3
      right_elbow_joint: 0.3
    t_pose:
      left_shoulder_roll_joint: 1.57
      right_shoulder_roll_joint: -1.57
    points:
      pelvis:
        link: pelvis
      left_hip:
        link: left_hip_roll_link
      left_knee:
        link: left_knee_link
      left_ankle:
        link: left_ankle_pitch_link
      right_hip:
        link: right_hip_roll_link
      right_knee:
        link: right_knee_link
      right_ankle:
        link: right_ankle_pitch_link
      left_shoulder:
        link: left_shoulder_roll_link
      left_elbow:
        link: left_elbow_link
      left_wrist:
        link: left_wrist_yaw_link
      right_shoulder:
        link: right_shoulder_roll_link
      right_elbow:
        link: right_elbow_link
      right_wrist:
        link: right_wrist_yaw_link
      left_heel:
        link: left_ankle_roll_link
        offset:
        - -0.065841
        - 0.0
        - -0.034624
      left_toe:
        link: left_ankle_roll_link
        offset:
        - 0.142362
        - 0.0
        - -0.034586
      right_heel:
        link: right_ankle_roll_link
        offset:
        - -0.065841
        - 0.0
        - -0.034624
      right_toe:
        link: right_ankle_roll_link
        offset:
        - 0.142362
        - 0.0
        - -0.034586
    orientations:
      pelvis: pelvis
      spine3: torso_link
      left_hip: left_hip_yaw_link
      left_knee: left_knee_link
      left_ankle: left_ankle_roll_link
      right_hip: right_hip_yaw_link
      right_knee: right_knee_link
      right_ankle: right_ankle_roll_link
      left_shoulder: left_shoulder_yaw_link
      left_elbow: left_elbow_link
      left_wrist: left_wrist_yaw_link
      right_shoulder: right_shoulder_yaw_link
      right_elbow: right_elbow_link
      right_wrist: right_wrist_yaw_link
    keypoints:
      pelvis: pelvis
      left_hip: left_hip
      left_knee: left_knee
      left_ankle: left_ankle
      right_hip: right_hip
      right_knee: right_knee
      right_ankle: right_ankle
      left_shoulder: left_shoulder
      left_elbow: left_elbow
      left_wrist: left_wrist
      right_shoulder: right_shoulder
      right_elbow: right_elbow
      right_wrist: right_wrist
    bones:
    - - pelvis
      - left_hip
      - pelvis
      - left_hip
    - - left_hip
      - left_knee
      - left_hip
      - left_knee
    - - left_knee
      - left_ankle
      - left_knee
      - left_ankle
    - - pelvis
      - right_hip
      - pelvis
      - right_hip
    - - right_hip
      - right_knee
      - right_hip
      - right_knee
    - - right_knee
      - right_ankle
      - right_knee
      - right_ankle
    - - pelvis
      - left_shoulder
      - pelvis
      - left_shoulder
    - - left_shoulder
      - left_elbow
      - left_shoulder
      - left_elbow
    - - left_elbow
      - left_wrist
      - left_elbow
      - left_wrist
    - - pelvis
      - right_shoulder
      - pelvis
      - right_shoulder
    - - right_shoulder
      - right_elbow
      - right_shoulder
      - right_elbow
    - - right_elbow
      - right_wrist
      - right_elbow
      - right_wrist
    - - left_ankle
      - left_foot
      - left_ankle
      - left_toe
    - - right_ankle
      - right_foot
      - right_ankle
      - right_toe
    feet:
      left_heel: left_heel
      left_toe: left_toe
      right_heel: right_heel
      right_toe: right_toe
    actuation:
      natural_frequency_hz: 10.0
      damping_ratio: 2.0
      action_scale: 0.25
      armature:
        '*_hip_pitch_joint': 0.01017752
        '*_hip_yaw_joint': 0.01017752
        waist_yaw_joint: 0.01017752
        '*_hip_roll_joint': 0.025101925
        '*_knee_joint': 0.025101925
        '*_ankle_*_joint': 0.00721945
        waist_roll_joint: 0.00721945
        waist_pitch_joint: 0.00721945
        '*': 0.003609725
  h1_2:
    name: h1_2
    mjcf: ../shared/robots/h1_2/custom.xml
    model_dir: ../shared/robots/h1_2
    limit_factor: 0.98
    default_root_height: 1.02
    pin_bounds: true
    velocity_limits:
      default: 31.4
      left_hip_yaw_joint: 23.0
      left_hip_pitch_joint: 23.0
      left_hip_roll_joint: 23.0
      left_knee_joint: 14.0
      left_ankle_pitch_joint: 9.0
      left_ankle_roll_joint: 9.0
      right_hip_yaw_joint: 23.0
      right_hip_pitch_joint: 23.0
      right_hip_roll_joint: 23.0
      right_knee_joint: 14.0
      right_ankle_pitch_joint: 9.0
      right_ankle_roll_joint: 9.0
      torso_joint: 23.0
      left_shoulder_pitch_joint: 9.0
      left_shoulder_roll_joint: 9.0
      left_shoulder_yaw_joint: 20.0
      left_elbow_pitch_joint: 20.0
      right_shoulder_pitch_joint: 9.0
      right_shoulder_roll_joint: 9.0
      right_shoulder_yaw_joint: 20.0
      right_elbow_pitch_joint: 20.0
    default_pose:
      left_hip_pitch_joint: -0.15
      left_knee_joint: 0.3
      left_ankle_pitch_joint: -0.15
      right_hip_pitch_joint: -0.15
      right_knee_joint: 0.3
      right_ankle_pitch_joint: -0.15
      left_elbow_pitch_joint: 0.3
      right_elbow_pitch_joint: 0.3
    t_pose:
      left_shoulder_roll_joint: 1.57
      right_shoulder_roll_joint: -1.57
    points:
      pelvis:
        link: pelvis
      left_hip:
        link: left_hip_roll_link
      left_knee:
        link: left_knee_link
      left_ankle:
        link: left_ankle_pitch_link
      right_hip:
        link: right_hip_roll_link
      right_knee:
        link: right_knee_link
      right_ankle:
        link: right_ankle_pitch_link
      left_shoulder:
        link: left_shoulder_roll_link
        offset:
        - -0.0342
        - 0.0
        - 0.0
      left_elbow:
        link: left_elbow_pitch_link
        offset:
        - 0.0
        - -0.0329
        - 0.0
      left_wrist:
        link: left_wrist_pitch_link
      right_shoulder:
        link: right_shoulder_roll_link
        offset:
        - -0.0342
        - 0.0
        - 0.0
      right_elbow:
        link: right_elbow_pitch_link
        offset:
        - 0.0
        - 0.0329
        - 0.0
      right_wrist:
        link: right_wrist_pitch_link
      left_heel:
        link: left_ankle_roll_link
        offset:
        - -0.0835
        - 0.0
        - -0.04433
      left_toe:
        link: left_ankle_roll_link
        offset:
        - 0.1715
        - 0.0
        - -0.04433
      right_heel:
        link: right_ankle_roll_link
        offset:
        - -0.0835
        - 0.0
        - -0.04433
      right_toe:
        link: right_ankle_roll_link
        offset:
        - 0.1715
        - 0.0
        - -0.04433
    orientations:
      pelvis: pelvis
      spine3: torso_link
      left_hip: left_hip_roll_link
      left_knee: left_knee_link
      left_ankle: left_ankle_roll_link
      right_hip: right_hip_roll_link
      right_knee: right_knee_link
      right_ankle: right_ankle_roll_link
      left_shoulder: left_shoulder_yaw_link
      left_elbow: left_elbow_roll_link
      left_wrist: left_wrist_yaw_link
      right_shoulder: right_shoulder_yaw_link
      right_elbow: right_elbow_roll_link
      right_wrist: right_wrist_yaw_link
    keypoints:
      pelvis: pelvis
      left_hip: left_hip
      left_knee: left_knee
      left_ankle: left_ankle
      right_hip: right_hip
      right_knee: right_knee
      right_ankle: right_ankle
      left_shoulder: left_shoulder
      left_elbow: left_elbow
      left_wrist: left_wrist
      right_shoulder: right_shoulder
      right_elbow: right_elbow
      right_wrist: right_wrist
    bones:
    - - pelvis
      - left_hip
      - pelvis
      - left_hip
    - - left_hip
      - left_knee
      - left_hip
      - left_knee
    - - left_knee
      - left_ankle
      - left_knee
      - left_ankle
    - - pelvis
      - right_hip
      - pelvis
      - right_hip
    - - right_hip
      - right_knee
      - right_hip
      - right_knee
    - - right_knee
      - right_ankle
      - right_knee
      - right_ankle
    - - pelvis
      - left_shoulder
      - pelvis
      - left_shoulder
    - - left_shoulder
      - left_elbow
      - left_shoulder
      - left_elbow
    - - left_elbow
      - left_wrist
      - left_elbow
      - left_wrist
    - - pelvis
      - right_shoulder
      - pelvis
      - right_shoulder
    - - right_shoulder
      - right_elbow
      - right_shoulder
      - right_elbow
    - - right_elbow
      - right_wrist
      - right_elbow
      - right_wrist
    - - left_ankle
      - left_foot
      - left_ankle
      - left_toe
    - - right_ankle
      - right_foot
      - right_ankle
      - right_toe
    feet:
      left_heel: left_heel
      left_toe: left_toe
      right_heel: right_heel
      right_toe: right_toe
    actuation:
      natural_frequency_hz: 10.0
      damping_ratio: 2.0
      action_scale: 0.25
      armature:
        '*_hip_*_joint': 0.0507
        torso_joint: 0.0507
        '*_knee_joint': 0.076
        '*_ankle_*_joint': 0.0101
        '*_shoulder_pitch_joint': 0.0253
        '*_shoulder_roll_joint': 0.0253
        '*_shoulder_yaw_joint': 0.0101
        '*_elbow_*_joint': 0.0101
        '*_wrist_*_joint': 0.0051
  g1_29dof:
    name: g1_29dof
    mjcf: ../shared/robots/g1_29dof/g1.xml
    model_dir: ../shared/robots/g1_29dof
    limit_factor: 0.98
    default_root_height: 0.785
    velocity_limits:
      default: 37.0
      left_hip_pitch_joint: 32.0
      right_hip_pitch_joint: 32.0
      left_hip_yaw_joint: 32.0
      right_hip_yaw_joint: 32.0
      waist_yaw_joint: 32.0
      left_hip_roll_joint: 20.0
      right_hip_roll_joint: 20.0
      left_knee_joint: 20.0
      right_knee_joint: 20.0
      left_wrist_pitch_joint: 22.0
      right_wrist_pitch_joint: 22.0
      left_wrist_yaw_joint: 22.0
      right_wrist_yaw_joint: 22.0
    default_pose:
      left_hip_pitch_joint: -0.15
      left_knee_joint: 0.3
      left_ankle_pitch_joint: -0.15
      right_hip_pitch_joint: -0.15
      right_knee_joint: 0.3
      right_ankle_pitch_joint: -0.15
      left_elbow_joint: 0.3
      right_elbow_joint: 0.3
    t_pose:
      left_shoulder_roll_joint: 1.57
      right_shoulder_roll_joint: -1.57
    points:
      pelvis:
        link: pelvis
      left_hip:
        link: left_hip_roll_link
      left_knee:
        link: left_knee_link
      left_ankle:
        link: left_ankle_pitch_link
      right_hip:
        link: right_hip_roll_link
      right_knee:
        link: right_knee_link
      right_ankle:
        link: right_ankle_pitch_link
      left_shoulder:
        link: left_shoulder_roll_link
      left_elbow:
        link: left_elbow_link
      left_wrist:
        link: left_wrist_roll_link
      right_shoulder:
        link: right_shoulder_roll_link
      right_elbow:
        link: right_elbow_link
      right_wrist:
        link: right_wrist_roll_link
      left_heel:
        link: left_ankle_roll_link
        offset:
        - -0.065841
        - 0.0
        - -0.034624
      left_toe:
        link: left_ankle_roll_link
        offset:
        - 0.142362
        - 0.0
        - -0.034586
      right_heel:
        link: right_ankle_roll_link
        offset:
        - -0.065841
        - 0.0
        - -0.034624
      right_toe:
        link: right_ankle_roll_link
        offset:
        - 0.142362
        - 0.0
        - -0.034586
    orientations:
      pelvis: pelvis
      spine3: torso_link
      left_hip: left_hip_yaw_link
      left_knee: left_knee_link
      left_ankle: left_ankle_roll_link
      right_hip: right_hip_yaw_link
      right_knee: right_knee_link
      right_ankle: right_ankle_roll_link
      left_shoulder: left_shoulder_yaw_link
      left_elbow: left_elbow_link
      left_wrist: left_wrist_yaw_link
      right_shoulder: right_shoulder_yaw_link
      right_elbow: right_elbow_link
      right_wrist: right_wrist_yaw_link
    keypoints:
      pelvis: pelvis
      left_hip: left_hip
      left_knee: left_knee
      left_ankle: left_ankle
      right_hip: right_hip
      right_knee: right_knee
      right_ankle: right_ankle
      left_shoulder: left_shoulder
      left_elbow: left_elbow
      left_wrist: left_wrist
      right_shoulder: right_shoulder
      right_elbow: right_elbow
      right_wrist: right_wrist
    bones:
    - - pelvis
      - left_hip
      - pelvis
      - left_hip
    - - left_hip
      - left_knee
      - left_hip
      - left_knee
    - - left_knee
      - left_ankle
      - left_knee
      - left_ankle
    - - pelvis
      - right_hip
      - pelvis
      - right_hip
    - - right_hip
      - right_knee
      - right_hip
      - right_knee
    - - right_knee
      - right_ankle
      - right_knee
      - right_ankle
    - - pelvis
      - left_shoulder
      - pelvis
      - left_shoulder
    - - left_shoulder
      - left_elbow
      - left_shoulder
      - left_elbow
    - - left_elbow
      - left_wrist
      - left_elbow
      - left_wrist
    - - pelvis
      - right_shoulder
      - pelvis
      - right_shoulder
    - - right_shoulder
      - right_elbow
      - right_shoulder
      - right_elbow
    - - right_elbow
      - right_wrist
      - right_elbow
      - right_wrist
    - - left_ankle
      - left_foot
      - left_ankle
      - left_toe
    - - right_ankle
      - right_foot
      - right_ankle
      - right_toe
    feet:
      left_heel: left_heel
      left_toe: left_toe
      right_heel: right_heel
      right_toe: right_toe
train:
  name: cpu_demo
  robots:
  - g1
  servo_frequency_hz: 20.0
  train_clips_per_category: 1
  probe_envs: 64
  probe_seed: 1
  library:
    fps: 50.0
    test_fraction: 0.1
    categories:
      horizontal_speed: 0.4
      vertical_range: 0.08
      angular_yaw_deg: 45.0
      angular_tilt_deg: 20.0
      foot_lift: 0.25
  env:
    num_envs: 64
    timestep: 0.005
    decimation: 4
    future_steps:
    - 1
    - 5
    - 10
    max_episode_seconds: 4.0
    backend: cpu
    device: cpu
    seed: 0
    termination:
      body_error_m: 0.25
      root_height_m: 0.25
    rewards:
      body_position:
        weight: 0.5
        k: 100.0
      root_height:
        weight: 0.2
        k: 100.0
      body_rotation:
        weight: 0.3
        k: 10.0
      body_velocity:
        weight: 0.1
        k: 0.5
      body_angular_velocity:
        weight: 0.1
        k: 0.1
      power:
        weight: -1.0e-05
      action_rate:
        weight: -0.01
  teacher:
    iterations: 20
    seed: 0
    runner:
      num_steps_per_env: 24
      obs_groups:
        actor:
        - policy
        critic:
        - policy
      algorithm:
        class_name: PPO
        num_learning_epochs: 5
        num_mini_batches: 4
        clip_param: 0.2
        gamma: 0.99
        lam: 0.95
        value_loss_coef: 1.0
        entropy_coef: 0.0
        learning_rate: 0.001
        max_grad_norm: 1.0
        schedule: adaptive
        desired_kl: 0.01
      actor:
        class_name: pipeline.learning.models:ReferenceResidualModel
        hidden_dims:
        - 256
        - 256
        activation: elu
        obs_normalization: true
        distribution_cfg:
          class_name: GaussianDistribution
          init_std: 0.3
      critic:
        class_name: MLPModel
        hidden_dims:
        - 256
        - 256
        activation: elu
        obs_normalization: true
  student:
    iterations: 10
    seed: 0
    runner:
      num_steps_per_env: 24
      obs_groups:
        student:
        - student
        teacher:
        - policy
      algorithm:
        class_name: Distillation
        num_learning_epochs: 2
        gradient_length: 12
        learning_rate: 0.001
        max_grad_norm: 1.0
      student:
        class_name: MLPModel
        hidden_dims:
        - 256
        - 256
        activation: elu
        obs_normalization: true
        distribution_cfg:
          class_name: GaussianDistribution
          init_std: 0.1
      teacher:
        class_name: pipeline.learning.models:ReferenceResidualModel
        hidden_dims:
        - 256
        - 256
        activation: elu
        obs_normalization: true
        distribution_cfg:
          class_name: GaussianDistribution
          init_std: 0.3
  evaluation:
    thresholds:
    - 0.15
    - 0.5
    num_envs: 32
    policies:
    - pd_replay
    - teacher
    - student
source: null
robot_name: null
policy: null
ingest:
  target_fps: 30.0
  min_fps: 10.0
  max_fps: 1000.0
  clips_per_shard: 8
  skeleton_map_dirs:
  - conf/skeletons
export:
  formats:
  - mjlab
  - holosoma
  - beyondmimic
  - protomotions
  - gmr
  - phuma
  fps: 50.0
  fill: {}
report:
  clip_pages_per_source: 4
  clip_list_rows: 200
  preview_seconds: 4.0
  preview_fps: 5.0
  preview_size:
  - 320
  - 240
  preview_mesh_detail: 0.1
