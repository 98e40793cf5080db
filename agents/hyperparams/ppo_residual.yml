# Residual PPO on each task's analytic reference (agents/hybrid.py): the agent's action times
# residual_scale is added to the reference's; the observation gains the reference's action.
# Otherwise the settings of ppo.yml, with a smaller initial exploration (log_std_init -1.5).
Parafoil9DOF-HeightLoss-v0: &defaults
  n_timesteps: 500000
  n_envs: 64
  policy: MlpPolicy
  train_on: benchmark
  residual_scale: 0.3
  # the air data relative to the sensors' wind estimate (air_data: estimated, as plain PPO; the default
  # reads the environment's steady wind): 85.58 s on validation against 85.08, within the 1 % fixed before
  # the runs were scored; landing inherits it (docs/TRAINING.md)
  env_kwargs: {frame_skip: 5, air_data: estimated}
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 128
  batch_size: 2048
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.5}
  eval_freq: 100000
  n_eval_episodes: 16

Parafoil9DOF-LandingZone-v0:
  <<: *defaults
  # the inherited air data: 41.02 m on validation against 40.76, within the 1 % fixed before the runs
  # were scored (docs/TRAINING.md)

Parafoil9DOF-Heading-v0:
  <<: *defaults
  # full authority (residual_scale 1.0, was 0.3) with plain PPO heading's design (128 x 128, the learning rate
  # falling linearly to 0, the precision term at weight 2, the four conditions) and 1.5M steps: 6.499 deg on
  # validation against 6.942, the mean of five seeds (docs/TRAINING.md)
  n_timesteps: 1500000
  train_on: conditions
  residual_scale: 1.0
  env_kwargs: {frame_skip: 5, air_data: estimated, reward_weights: {precision: 2.0}}
  gamma: 0.98
  learning_rate: lin_3.0e-4
  policy_kwargs: {net_arch: [128, 128], log_std_init: -1.5}
