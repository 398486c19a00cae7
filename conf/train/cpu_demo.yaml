# Policy learning on CPU in a minute (the `dvc repro` default): one robot, a handful of clips
# (the first `train_clips_per_category` training clips of each motion category), 64 MuJoCo
# environments, a short future horizon, a short training. It shows every learning stage run
# end to end; its probe and success rates are reported, not expected to be good. That PPO on
# this environment learns is checked apart, on a task where PD replay clearly fails
# (tests/test_learning.py, README "The learning check"). Paper-scale settings: train=gpu.
name: cpu_demo
robots: [g1]                  # each gets motion_library / train_teacher / distill_student / evaluate stages
servo_frequency_hz: 20.0      # twice the G1's 10 Hz servos (null: the robot's actuation.natural_frequency_hz): a
                              # few CPU minutes learn to stay up longer with them; train=gpu uses the robot's own
train_clips_per_category: 1
probe_envs: 64                # the learning probe: fixed starts, before and after training
probe_seed: 1

library:
  fps: 50.0                   # = 1 / (env.timestep * env.decimation)
  test_fraction: 0.1
  categories:                 # pipeline/learning/split.py
    horizontal_speed: 0.4     # m/s
    vertical_range: 0.08      # m
    angular_yaw_deg: 45.0
    angular_tilt_deg: 20.0
    foot_lift: 0.25           # m

env:
  num_envs: 64
  timestep: 0.005             # 200 Hz physics
  decimation: 4               # 50 Hz policy
  future_steps: [1, 5, 10]    # control steps ahead in the goal (the paper: 15 frames)
  max_episode_seconds: 4.0
  backend: cpu                # cpu | warp
  device: cpu
  seed: 0
  termination:
    body_error_m: 0.25
    root_height_m: 0.25
  rewards:                    # paper Table 9: weight, and k of exp(-k * error)
    body_position: {weight: 0.5, k: 100.0}
    root_height: {weight: 0.2, k: 100.0}
    body_rotation: {weight: 0.3, k: 10.0}
    body_velocity: {weight: 0.1, k: 0.5}
    body_angular_velocity: {weight: 0.1, k: 0.1}
    power: {weight: -1.0e-5}
    action_rate: {weight: -0.01}   # the paper's -0.2 stops a 4-minute run from moving at all

teacher:                      # PPO (rsl-rl OnPolicyRunner); the actor acts around PD replay
  iterations: 20
  seed: 0
  runner:
    num_steps_per_env: 24
    obs_groups: {actor: [policy], critic: [policy]}
    algorithm:
      class_name: PPO
      num_learning_epochs: 5
      num_mini_batches: 4
      clip_param: 0.2
      gamma: 0.99
      lam: 0.95
      value_loss_coef: 1.0
      entropy_coef: 0.0
      learning_rate: 1.0e-3
      max_grad_norm: 1.0
      schedule: adaptive
      desired_kl: 0.01
    actor:
      class_name: pipeline.learning.models:ReferenceResidualModel
      hidden_dims: [256, 256]
      activation: elu
      obs_normalization: true
      distribution_cfg: {class_name: GaussianDistribution, init_std: 0.3}
    critic:
      class_name: MLPModel
      hidden_dims: [256, 256]
      activation: elu
      obs_normalization: true

student:                      # pelvis-only path follower, distilled from the teacher (DAgger)
  iterations: 10
  seed: 0
  runner:
    num_steps_per_env: 24
    obs_groups: {student: [student], teacher: [policy]}
    algorithm:
      class_name: Distillation
      num_learning_epochs: 2
      gradient_length: 12
      learning_rate: 1.0e-3
      max_grad_norm: 1.0
    student:
      class_name: MLPModel
      hidden_dims: [256, 256]
      activation: elu
      obs_normalization: true
      distribution_cfg: {class_name: GaussianDistribution, init_std: 0.1}
    teacher:                  # must match teacher.runner.actor (its weights are loaded)
      class_name: pipeline.learning.models:ReferenceResidualModel
      hidden_dims: [256, 256]
      activation: elu
      obs_normalization: true
      distribution_cfg: {class_name: GaussianDistribution, init_std: 0.3}

evaluation:
  thresholds: [0.15, 0.5]     # metres (paper 6.3)
  num_envs: 32
  policies: [pd_replay, teacher, student]
