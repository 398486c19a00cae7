# Paper-scale training on MuJoCo Warp (mujoco-warp, one CUDA GPU): `dvc exp run -S train=gpu`.
# The paper's PPO settings (Table 10) where rsl-rl has them: 8192 environments, 15 future frames,
# gamma 0.99, lambda 0.95, clip 0.2, 5 epochs x 4 mini-batches, adaptive learning rate (KL 0.01),
# value coefficient 1, initial log-std -2.9 (init_std 0.055), critic MLP 4 x 1024. The paper's
# transformer actor is not in rsl-rl: the actor here is an MLP (4 x 1024). Expect days, not
# minutes (the paper trains for about 2 days on one GPU); every clip of the training split.
defaults:
  - cpu_demo
  - _self_

name: gpu
robots: [g1, h1_2]
train_clips_per_category: null
servo_frequency_hz: null      # the robot's own servos (G1: 10 Hz)
library:
  fps: 50.0
env:
  num_envs: 8192
  future_steps: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]
  max_episode_seconds: 10.0
  backend: warp
  device: cuda:0
  rewards:
    action_rate: {weight: -0.2}   # paper Table 9
teacher:
  iterations: 30000
  runner:
    num_steps_per_env: 24
    algorithm:
      learning_rate: 1.0e-4
    actor:
      hidden_dims: [1024, 1024, 1024, 1024]
      distribution_cfg: {class_name: GaussianDistribution, init_std: 0.055}
    critic:
      hidden_dims: [1024, 1024, 1024, 1024]
student:
  iterations: 5000
  runner:
    student:
      hidden_dims: [1024, 1024, 1024, 1024]
    teacher:
      hidden_dims: [1024, 1024, 1024, 1024]
      distribution_cfg: {class_name: GaussianDistribution, init_std: 0.055}
evaluation:
  num_envs: 1024
