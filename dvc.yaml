# The pipeline. Every path comes from the data catalog (composed into params.yaml as `catalog`);
# every parameter from conf/ (composed into params.yaml by `dvc exp run`, see README).
# Stages also depend on the library modules they run, so a code change reruns what it affects.
vars:
  - hydra: --config-path=.. --config-name=params hydra.run.dir=. hydra.output_subdir=null hydra/job_logging=stdout

stages:
  settings:   # robots and sources once, as files the stages depend on (see stages/settings.py)
    cmd: python -m stages.settings ${hydra}
    deps:
      - stages/settings.py
      - stages/_common.py
      - pipeline/io/parquet.py
    params:
      - robots
      - sources
      - train
    outs:
      - ${catalog.datasets.settings.path}
      - ${catalog.datasets.train_settings.path}

  ingest:
    foreach: ${sources}
    do:
      cmd: python -m stages.ingest ${hydra} source=${key}
      deps:
        - ${item.path}
        - stages/ingest.py
        - pipeline/readers
        - pipeline/synthetic
        - pipeline/body_models
        - pipeline/foot_geometry.py
        - conf/skeletons
        - pipeline/config.py
        - pipeline/errors.py
        - pipeline/frames.py
        - pipeline/io
        - pipeline/motion.py
        - pipeline/parallel.py
        - pipeline/rotations.py
        - pipeline/signal.py
        - pipeline/skeleton.py
        - stages/_common.py
      params:
        - ingest
        - sources.${key}
        - body_model
      outs:
        - ${catalog.datasets.human_motion.path}/source=${key}
        - ${catalog.datasets.skeleton_checks.path}/source=${key}
        - ${catalog.datasets.ingest_rejects.path}/source=${key}

  curate:
    foreach: ${sources}
    do:
      cmd: python -m stages.curate ${hydra} source=${key}
      deps:
        - ${catalog.datasets.human_motion.path}/source=${key}
        - ${catalog.datasets.ingest_rejects.path}/source=${key}
        - stages/curate.py
        - pipeline/curation
        - pipeline/body_models
        - pipeline/config.py
        - pipeline/errors.py
        - pipeline/frames.py
        - pipeline/io
        - pipeline/motion.py
        - pipeline/parallel.py
        - pipeline/rotations.py
        - pipeline/signal.py
        - pipeline/skeleton.py
        - stages/_common.py
      params:
        - curation
        - sources.${key}   # a source's own curation settings
        - body_model
      outs:
        - ${catalog.datasets.curated_chunks.path}/source=${key}
        - ${catalog.datasets.chunk_report.path}/source=${key}
        - ${catalog.datasets.curate_rejects.path}/source=${key}
        - ${catalog.datasets.curation_stats.path}/source=${key}

  curation_summary:
    cmd: python -m stages.curation_summary ${hydra}
    deps:
      - ${catalog.datasets.settings.path}/sources.json   # the configured sources: removing one reruns the summary
      - ${catalog.datasets.curation_stats.path}
      - stages/curation_summary.py
      - pipeline/io
      - stages/_common.py
    params:
      - dataset
    metrics:
      - ${catalog.datasets.curation_metrics.path}

  robot_model:   # the fingerprint of the files the robot's model is built from (its XML, its assets)
    foreach: ${robots}
    do:
      cmd: python -m stages.robot_model ${hydra} robot_name=${key}
      deps:
        - ${item.model_dir}   # the folder of the MJCF and every file it loads (the stage checks)
        - stages/robot_model.py
        - pipeline/robots/model_files.py
        - pipeline/robots/model.py
        - pipeline/robots/config.py
        - pipeline/config.py
        - pipeline/io
        - stages/_common.py
      outs:
        - ${catalog.datasets.robot_models.path}/robot=${key}

  shape:
    foreach: ${robots}
    do:
      cmd: python -m stages.shape ${hydra} robot_name=${key}
      deps:
        - ${catalog.datasets.settings.path}/robot=${key}.json
        - ${catalog.datasets.settings.path}/readers.json   # a body is fitted when a source holds SMPL parameters
        - ${item.mjcf}
        - ${catalog.datasets.robot_models.path}/robot=${key}/xml.json   # the MJCF's includes
        - stages/shape.py
        - pipeline/retarget/shape.py
        - pipeline/retarget/body_fit.py
        - pipeline/robots
        - pipeline/body_models
        - pipeline/config.py
        - pipeline/io
        - stages/_common.py
      params:
        - body_model
      outs:
        - ${catalog.datasets.body_shape.path}/robot=${key}

  retarget:
    foreach: ${robots}
    do:
      cmd: python -m stages.retarget ${hydra} robot_name=${key}
      deps:
        - ${catalog.datasets.settings.path}/robot=${key}.json
        - ${catalog.datasets.settings.path}/sources.json   # the configured sources: a removed one's partitions are removed
        - ${item.mjcf}
        - ${catalog.datasets.robot_models.path}/robot=${key}/xml.json   # the MJCF's includes
        - ${catalog.datasets.curated_chunks.path}
        - ${catalog.datasets.body_shape.path}/robot=${key}
        - stages/retarget.py
        - pipeline/retarget
        - pipeline/robots
        - pipeline/body_models
        - pipeline/config.py
        - pipeline/io
        - pipeline/motion.py
        - pipeline/parallel.py
        - pipeline/rotations.py
        - pipeline/errors.py
        - stages/_common.py
      params:
        - retarget
        - body_model
      outs:
        - ${catalog.datasets.retargeted.path}/robot=${key}
        - ${catalog.datasets.retarget_clip_metrics.path}/robot=${key}
        - ${catalog.datasets.retarget_frames.path}/robot=${key}
        - ${catalog.datasets.retarget_rejects.path}/robot=${key}
        - ${catalog.datasets.retarget_stats.path}/robot=${key}
      metrics:   # solver seconds: no stage depends on them
        - ${catalog.datasets.timings.path}/retarget-${key}.json

  export:
    foreach: ${robots}
    do:
      cmd: python -m stages.export --format all --robot ${key} --config params.yaml --out ${catalog.datasets.exports.path}/robot=${key} --timing ${catalog.datasets.timings.path}/export-${key}.json
      deps:
        - ${catalog.datasets.settings.path}/robot=${key}.json
        - ${catalog.datasets.robot_models.path}/robot=${key}/xml.json
        - ${catalog.datasets.settings.path}/sources.json
        - ${item.mjcf}
        - ${catalog.datasets.retargeted.path}/robot=${key}
        - stages/export.py
        - pipeline/export/trainers.py
        - pipeline/robots/layouts.py
        - pipeline/robots/config.py
        - pipeline/simulation/kinematics.py
        - pipeline/io
        - stages/_common.py
      params:
        - export
      outs:
        - ${catalog.datasets.exports.path}/robot=${key}
      metrics:
        - ${catalog.datasets.timings.path}/export-${key}.json

  retarget_summary:
    cmd: python -m stages.retarget_summary ${hydra}
    deps:
      - ${catalog.datasets.settings.path}   # the configured robots and sources
      - ${catalog.datasets.retarget_clip_metrics.path}
      - stages/retarget_summary.py
      - pipeline/retarget/metrics.py
    params:
      - retarget.method
    metrics:
      - ${catalog.datasets.retarget_quality.path}

  motion_library:
    foreach: ${train.robots}
    do:
      cmd: python -m stages.motion_library ${hydra} robot_name=${item}
      deps:
        - ${catalog.datasets.settings.path}/robot=${item}.json
        - ${catalog.datasets.robot_models.path}/robot=${item}/xml.json   # the model its kinematics run on
        - ${catalog.datasets.settings.path}/sources.json
        - ${catalog.datasets.retargeted.path}/robot=${item}
        - stages/motion_library.py
        - pipeline/learning/motion_library.py
        - pipeline/learning/split.py
        - pipeline/learning/config.py
        - pipeline/simulation/kinematics.py
        - pipeline/config.py
        - pipeline/robots/config.py
        - pipeline/io
        - pipeline/rotations.py
        - pipeline/signal.py
        - stages/_common.py
      params:   # train.robots only names the stages: adding a robot leaves the others' alone
        - train.library
        - test_sources
      outs:
        - ${catalog.datasets.motion_library.path}/robot=${item}
        - ${catalog.datasets.motion_clips.path}/robot=${item}

  train_teacher:
    foreach: ${train.robots}
    do:
      cmd: python -m stages.train_policy ${hydra} robot_name=${item} policy=teacher
      deps:
        - ${catalog.datasets.settings.path}/robot=${item}.json
        - ${catalog.datasets.robot_models.path}/robot=${item}
        - ${catalog.datasets.train_settings.path}/training.json   # train, without train.robots and train.evaluation
        - ${catalog.datasets.motion_library.path}/robot=${item}
        - stages/train_policy.py
        - pipeline/learning
        - pipeline/simulation
        - pipeline/robots/config.py
        - pipeline/io
        - stages/_common.py
      outs:
        - ${catalog.datasets.policies.path}/robot=${item}/teacher.pt
        - ${catalog.datasets.training_curves.path}/robot=${item}/part-teacher.parquet
        - ${catalog.datasets.training_stats.path}/robot=${item}/teacher.json
      metrics:
        - ${catalog.datasets.timings.path}/train_teacher-${item}.json

  distill_student:
    foreach: ${train.robots}
    do:
      cmd: python -m stages.train_policy ${hydra} robot_name=${item} policy=student
      deps:
        - ${catalog.datasets.settings.path}/robot=${item}.json
        - ${catalog.datasets.robot_models.path}/robot=${item}
        - ${catalog.datasets.train_settings.path}/training.json
        - ${catalog.datasets.motion_library.path}/robot=${item}
        - ${catalog.datasets.policies.path}/robot=${item}/teacher.pt
        - stages/train_policy.py
        - pipeline/learning
        - pipeline/simulation
        - pipeline/robots/config.py
        - pipeline/io
        - stages/_common.py
      outs:
        - ${catalog.datasets.policies.path}/robot=${item}/student.pt
        - ${catalog.datasets.training_curves.path}/robot=${item}/part-student.parquet
        - ${catalog.datasets.training_stats.path}/robot=${item}/student.json
      metrics:
        - ${catalog.datasets.timings.path}/distill_student-${item}.json

  evaluate_tracking:
    foreach: ${train.robots}
    do:
      cmd: python -m stages.evaluate_tracking ${hydra} robot_name=${item}
      deps:
        - ${catalog.datasets.settings.path}/robot=${item}.json
        - ${catalog.datasets.robot_models.path}/robot=${item}
        - ${catalog.datasets.train_settings.path}/training.json
        - ${catalog.datasets.train_settings.path}/evaluation.json
        - ${catalog.datasets.motion_library.path}/robot=${item}
        - ${catalog.datasets.policies.path}/robot=${item}/teacher.pt
        - ${catalog.datasets.policies.path}/robot=${item}/student.pt
        - stages/evaluate_tracking.py
        - pipeline/learning
        - pipeline/simulation
        - pipeline/robots/config.py
        - pipeline/io
        - stages/_common.py
      outs:
        - ${catalog.datasets.tracking_clips.path}/robot=${item}
        - ${catalog.datasets.tracking_stats.path}/robot=${item}

  tracking_summary:
    cmd: python -m stages.tracking_summary ${hydra}
    deps:
      - ${catalog.datasets.tracking_stats.path}
      - stages/tracking_summary.py
    params:
      - train.robots
    metrics:
      - ${catalog.datasets.tracking_metrics.path}

  previews:
    cmd: python -m stages.previews ${hydra}
    deps:
      - ${catalog.datasets.settings.path}   # the configured robots
      - ${catalog.datasets.robot_models.path}   # the meshes it draws
      - ${catalog.datasets.retargeted.path}
      - ${catalog.datasets.retarget_clip_metrics.path}
      - ${catalog.datasets.curated_chunks.path}
      - ${catalog.datasets.body_shape.path}
      - stages/previews.py
      - pipeline/export/preview.py
      - pipeline/report/clips.py
      - pipeline/retarget
      - pipeline/robots
      - pipeline/body_models
      - pipeline/curation/ground.py
      - pipeline/io
      - pipeline/config.py
      - pipeline/frames.py
      - pipeline/motion.py
      - pipeline/rotations.py
      - pipeline/skeleton.py
      - stages/_common.py
    params:
      - report
      - retarget
      - body_model
    outs:
      - ${catalog.datasets.previews.path}

  report:
    cmd: python -m stages.report ${hydra}
    deps:
      - ${catalog.datasets.curation_metrics.path}
      - ${catalog.datasets.retarget_quality.path}
      - ${catalog.datasets.tracking_metrics.path}
      - ${catalog.datasets.retargeted.path}
      - ${catalog.datasets.retarget_clip_metrics.path}
      - ${catalog.datasets.retarget_frames.path}
      - ${catalog.datasets.motion_clips.path}
      - ${catalog.datasets.tracking_clips.path}
      - ${catalog.datasets.previews.path}
      - stages/report.py
      - pipeline/report
      - pipeline/io
      - pipeline/retarget/metrics.py
      - pipeline/skeleton.py
      - stages/_common.py
    params:
      - report
      - retarget.method
    outs:
      - ${catalog.datasets.report.path}
