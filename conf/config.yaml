# Composed by Hydra for every stage (`python -m stages.<name> key=value ...`) and by DVC into
# params.yaml (`dvc exp run -S key=value`). Config groups: dataset, curation, body_model, parallel.
defaults:
  - catalog: data_catalog     # the data catalog, as `catalog`
  - dataset: synthetic        # which sources to ingest: synthetic | shared
  - curation: default
  - retarget: default
  - body_model: anny          # anny | smplx
  - parallel: local           # local (dask LocalCluster) | inprocess
  - robot@robots.g1: g1       # every robot retargeted to (add yours: conf/robot/<name>.yaml)
  - robot@robots.h1_2: h1_2
  - robot@robots.g1_29dof: g1_29dof
  - train: cpu_demo          # policy learning: cpu_demo (minutes on CPU) | gpu (MuJoCo Warp, paper scale)
  - _self_
  - override hydra/job_logging: stdout

# The source / robot a stage invocation works on (set by dvc.yaml: source=<name>, robot_name=<name>).
source: null
robot_name: null
policy: null              # the policy a learning stage trains: teacher | student

ingest:
  target_fps: 30.0          # every clip is resampled to this rate
  min_fps: 10.0             # source rates outside [min_fps, max_fps] are rejected
  max_fps: 1000.0
  clips_per_shard: 8
  skeleton_map_dirs: [conf/skeletons]   # add your own dialect maps here (YAML, no code)

export:                     # python -m stages.export and the export@<robot> stages
  formats: [mjlab, holosoma, beyondmimic, protomotions, gmr, phuma]
  fps: 50.0                 # the trainers' rate: mjlab, BeyondMimic and holosoma play a frame per 50 Hz step
  fill: {}                  # joint: angle (rad) of joints a layout conversion (--as-robot) adds; others 0

report:
  clip_pages_per_source: 4  # chunks with a page (and a preview) per robot and source: the worst of each
                            # metric, then evenly spaced ones (null: every chunk)
  clip_list_rows: 200       # rows per table on the clip lists
  preview_seconds: 4.0      # of each chunk (null: all of it)
  preview_fps: 5.0
  preview_size: [320, 240]  # width, height (px)
  preview_mesh_detail: 0.1  # share of each robot mesh's triangles drawn (1.0: the meshes as they are)

hydra:
  run:
    dir: .
  output_subdir: null
